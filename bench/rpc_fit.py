"""Bench: RPC fit time and fidelity (issue 3).

For a 40 × 40 × 10 image-side grid on an archive photo (152 mm, 230 mm film at 20 µm,
1:20 000 over 100–400 m, EOV), at orders 1/2/3, without distortion, with a ±7 µm
cubic-form curve and with the ±7 µm RC-10-like r⁵ curve, prints:

* median time of the terrain-independent fit alone (grid + projections + least squares)
  and of fit + validation on the independent check grid, over --runs runs;
* fidelity on the check grid (RMS and max px; the check grid is offset half a step and
  extends 5 % past the image and the height range) and inside the image only;
* the closed-form (published) error;
* baselines measured in the same run: one rigorous projection of the grid, and one SVD
  least-squares solve of the 16 000 × 39 system; the target (< 0.2 s for the 3rd-order
  fit) and the ratio time / target.

Run:  .venv/bin/python bench/rpc_fit.py [--runs 7]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
import warnings

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from core.geodesy import ProjectedFrame  # noqa: E402
from core.rpc_fit import check_grid_error, fit_rpc_closed_form, fit_rpc_terrain_independent  # noqa: E402
from tests.core.test_rpc_sensors import HEIGHT_RANGE, archive_photo, archive_sensor  # noqa: E402

TARGET_S = 0.2
GRID = (40, 40, 10)


def run_times(fn, runs: int) -> list:
    fn()  # warm-up (pyproj caches, imports)
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return times


def median_time(fn, runs: int) -> float:
    return statistics.median(run_times(fn, runs))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7)
    args = ap.parse_args()
    warnings.simplefilter("ignore")

    sensor = archive_sensor("none")
    cols = np.linspace(0, sensor.width, GRID[0])
    rows = np.linspace(0, sensor.height, GRID[1])
    hs = np.linspace(*HEIGHT_RANGE, GRID[2])
    C, R, Hh = (a.ravel() for a in np.meshgrid(cols, rows, hs, indexing="ij"))
    lon, lat = sensor.pixel_to_ground(C, R, Hh)
    t_proj = median_time(lambda: sensor.ground_to_pixel(lon, lat, Hh), args.runs)
    a = np.random.default_rng(0).normal(size=(C.size, 39))
    b = np.random.default_rng(1).normal(size=C.size)
    t_svd = median_time(lambda: np.linalg.lstsq(a, b, rcond=None), args.runs)
    print(f"machine: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}")
    print(f"baseline: rigorous ground→pixel of {C.size} points {t_proj * 1000:.1f} ms; "
          f"one SVD solve {C.size}×39 {t_svd * 1000:.1f} ms")  # fmt: skip
    print()
    head = (
        f"{'distortion':<11}{'order':>5}{'fit s':>9}{'min s':>8}{'fit+chk s':>11}{'ratio':>7}"
        f"{'chk RMS px':>12}{'chk max px':>12}{'in-img max':>12}{'min D':>7}{'iter':>5}"
    )
    print(head)
    print("-" * len(head))
    for kind in ("none", "cubic", "realistic"):
        s = archive_sensor(kind)
        for order in (1, 2, 3):
            times = run_times(
                lambda s=s, o=order: fit_rpc_terrain_independent(s, HEIGHT_RANGE, o, GRID, validate=False),
                args.runs,
            )
            t_fit, t_min = statistics.median(times), min(times)
            t_all = median_time(
                lambda s=s, o=order: fit_rpc_terrain_independent(s, HEIGHT_RANGE, o, GRID), args.runs
            )
            f = fit_rpc_terrain_independent(s, HEIGHT_RANGE, order, GRID)
            inside = check_grid_error(f.rpc, s, HEIGHT_RANGE, GRID, extension=0.0)
            ratio = f"{t_fit / TARGET_S:6.2f}" if order == 3 else "      "
            print(
                f"{kind:<11}{order:>5}{t_fit:>9.3f}{t_min:>8.3f}{t_all:>11.3f}{ratio:>7}{f.rms_px:>12.2e}"
                f"{f.max_px:>12.2e}{inside['max_px']:>12.2e}{f.min_denominator:>7.2f}{f.iterations:>5}"
            )
    print()
    for kind in ("none", "cubic"):
        photo = archive_photo(kind)
        cf = fit_rpc_closed_form(photo, ProjectedFrame("EPSG:23700"), HEIGHT_RANGE)
        print(f"closed form (published, 1st order, scales 1), distortion {kind}: "
              f"check RMS {cf.rms_px:.3f} px, max {cf.max_px:.3f} px")  # fmt: skip
    print()
    print(f"target: 3rd-order terrain-independent fit < {TARGET_S} s (median); 'ratio' = fit s / target "
          "(< 1 meets it).")  # fmt: skip
    print("'fit s': median of the fit alone; 'min s': fastest run (least disturbed by other load);")
    print("'fit+chk s': median of fit plus validation on the check grid.")
    print("'in-img max': check grid restricted to the image and the height range.")
    print("'realistic' = RC-10-like r⁵ curve: a cubic (RPC00B) cannot represent its r⁵ term; its max is "
          "the representability floor, not a fitting defect.")  # fmt: skip


if __name__ == "__main__":
    main()
