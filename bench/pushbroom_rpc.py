"""Benchmark: push-broom LOS model and its RPCs on the synthetic IRS-1C LISS-III scene.

Run:  .venv/bin/python bench/pushbroom_rpc.py

Prints (1) the LOS round trip image → ground → image on a dense grid over the whole scene
and a wide height range; (2) for RPC orders 1, 2, 3 the published-style table (mean, RMSE,
max of line and sample differences RPC − LOS at independent check points) and the reverse
RPC's error in metres; (3) timings of the LOS forward and inverse against the RPC's own
evaluation of the same points in the same run (the ratio is what replacing the LOS by the RPC buys).
"""

from __future__ import annotations

import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

import numpy as np  # noqa: E402

from core.rpc.reverse import fit_and_validate  # noqa: E402
from tests.synthetic.pushbroom_scene import synthetic_liss3_model  # noqa: E402

HEIGHTS = (-100.0, 1500.0)


def timed(fn, *args):
    t0 = time.perf_counter()
    out = fn(*args)
    return out, time.perf_counter() - t0


def main() -> None:
    model = synthetic_liss3_model()
    period_ms = model.line_period_s * 1e3
    print(f"scene: {model.name}, {model.width} × {model.height} px, line period {period_ms:.4f} ms")
    gsd = model.ground_sample_distance_m(0.0)
    print(f"GSD at the centre: {gsd[0]:.3f} m across, {gsd[1]:.3f} m along track")

    col, row, h = (
        a.ravel()
        for a in np.meshgrid(
            np.linspace(0, model.width, 61), np.linspace(0, model.height, 41), np.linspace(-500, 9000, 8)
        )
    )
    (lon, lat), t_fwd = timed(model.pixel_to_ground, col, row, h)
    (c2, r2), t_inv = timed(model.ground_to_pixel, lon, lat, h)
    err = np.hypot(c2 - col, r2 - row)
    print(
        f"LOS round trip over {col.size} points, h −500…9000 m: max {np.nanmax(err):.2e} px, "
        f"NaN {int(np.isnan(err).sum())}"
    )

    for order in (1, 2, 3):
        res, t_fit = timed(fit_and_validate, model, HEIGHTS, order)
        rep = res["report"]
        f, r = rep["forward"], rep["reverse"]
        print(f"order {order} ({rep['check_points']} check points, fit+validate {t_fit:.2f} s):")
        for axis in ("line", "sample"):
            s = f[axis]
            print(f"   {axis:6s} mean {s['mean']:+.2e} px  RMSE {s['rmse']:.2e} px  max {s['max']:.2e} px")
        s = r["horizontal"]
        print(f"   reverse horizontal RMSE {s['rmse']:.2e} m  max {s['max']:.2e} m")
    rpc = res["rpc_fit"].rpc
    _, t_rpc = timed(rpc.ground_to_pixel, lon, lat, h)
    _, t_rpc_inv = timed(rpc.pixel_to_ground, col, row, h)
    n = col.size
    print(
        f"timing per 1e5 points: LOS forward {t_fwd / n * 1e5:.3f} s, LOS inverse {t_inv / n * 1e5:.3f} s, "
        f"RPC ground→image {t_rpc / n * 1e5:.4f} s (LOS inverse / RPC = {t_inv / t_rpc:.0f}×), "
        f"RPC image→ground {t_rpc_inv / n * 1e5:.4f} s (LOS forward / RPC = {t_fwd / t_rpc_inv:.1f}×)"
    )


if __name__ == "__main__":
    main()
