"""Bench: RPC fit time and fidelity (issue 3).

For a 40 × 40 × 10 image-side grid on an archive photo (152 mm, 230 mm film at 20 µm,
1:20 000 over 100–400 m, EOV), at orders 1/2/3, without distortion, with a ±7 µm
cubic-form curve and with the ±7 µm RC-10-like r⁵ curve, prints:

* median time of the terrain-independent fit alone (grid + projections + least squares)
  with the linearized solution only (``refine=False``) and with the default nonlinear
  refinement of the true residuals (Levenberg–Marquardt, run only when the linearized fit
  is not already exact to 0.001 px at the fit points), and of fit + validation on the
  check grid, over --runs;
* fidelity on the check grid (RMS and max px; offset half a step, extending 5 % past the
  image and the height range) and inside the image only, linearized and refined;
* the closed-form (published) error;
* baselines measured in the same run: one rigorous projection of the grid, and one SVD
  least-squares solve of the 16 000 × 39 system; the target (< 0.2 s for the 3rd-order
  fit) and the ratio time / target.

``--sweep`` adds the distortion-curve survey behind core/rpc/fit.py's docstring: inside-image
max error at 3rd order, linearized and refined, for the r⁵ shape at several amplitudes, for
±7 µm curves with more or less r⁵ content, and for tests.synthetic.frame_scene's camera, with the size of the
r⁵ term (|k3|·150⁵ µm) and whether the 0.01 px bar is met.

Run:  .venv/bin/python bench/rpc_fit.py [--runs 7] [--sweep]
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

from core.frame.sensor import FrameSensor  # noqa: E402
from core.geodesy import ProjectedFrame  # noqa: E402
from core.rpc.fit import check_grid_error, fit_rpc_closed_form, fit_rpc_terrain_independent  # noqa: E402
from tests.core.test_rpc_sensors import (  # noqa: E402
    HEIGHT_RANGE,
    archive_photo,
    archive_sensor,
    r5_term_um,
    rpc00b_can_reach,
    scene_sensor,
    shaped_distortion,
)

TARGET_S = 0.2
GRID = (40, 40, 10)
BAR = 0.01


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


def inside_and_check(sensor, height_range, refine: bool):
    f = fit_rpc_terrain_independent(sensor, height_range, 3, GRID, refine=refine)
    inside = check_grid_error(f.rpc, sensor, height_range, GRID, extension=0.0)
    return f, inside


def sweep() -> None:
    print()
    print("Distortion survey, 3rd order, EOV 1:20 000 unless noted; 'in-img' = check grid inside the")
    print("image and the height range (corners included); bar 0.01 px.")
    head = (
        f"{'curve':<40}{'r5 µm':>7}{'px µm':>6}{'lin max':>9}{'lin RMS':>9}{'ref max':>9}{'ref RMS':>9}"
        f"{'chk max':>9}{'bar':>5}"
    )
    print(head)
    print("-" * len(head))
    cases = []
    for amp in (0.5, 1.0, 3.0, 5.0, 7.0, 10.0):
        cases.append((f"t-1.9t3+0.6t5 ±{amp:g} µm", shaped_distortion(amp, (1.0, -1.9, 0.6)), 20.0))
    for shape in ((1.0, -1.6, 0.4), (1.0, -1.3, 0.2), (1.0, -1.15, 0.1), (1.0, -1.1, 0.075),
                  (1.0, -1.05, 0.05), (1.0, -1.03, 0.03)):  # fmt: skip
        name = f"t{shape[1]:+g}t3{shape[2]:+g}t5 ±7 µm"
        cases.append((name, shaped_distortion(7.0, shape), 20.0))
    for pixel_um in (20.0, 40.0):
        cases.append(
            (f"t-1.9t3+0.6t5 ±7 µm, {pixel_um:g} µm scan", shaped_distortion(7.0, (1.0, -1.9, 0.6)), pixel_um)
        )
    for name, dist, pixel_um in cases:
        photo = archive_photo("realistic", pixel_um=pixel_um)
        photo.camera.distortion = dist
        s = FrameSensor(photo, ProjectedFrame("EPSG:23700"))
        _, lin = inside_and_check(s, HEIGHT_RANGE, False)
        f, ref = inside_and_check(s, HEIGHT_RANGE, True)
        ok = "yes" if ref["max_px"] <= BAR else "no"
        print(
            f"{name:<40}{r5_term_um(dist):>7.2f}{pixel_um:>6.0f}{lin['max_px']:>9.4f}{lin['rms_px']:>9.4f}"
            f"{ref['max_px']:>9.4f}{ref['rms_px']:>9.4f}{f.max_px:>9.4f}{ok:>5}",
            flush=True,
        )
    for pixel_um in (100.0, 50.0, 20.0):
        s, scene, hr = scene_sensor(pixel_um)
        _, lin = inside_and_check(s, hr, False)
        f, ref = inside_and_check(s, hr, True)
        ok = "yes" if ref["max_px"] <= BAR else "no"
        name = "tests.synthetic.frame_scene camera (±4 µm), 1:10 000"
        print(
            f"{name:<40}{r5_term_um(s.photo.camera.distortion):>7.2f}{pixel_um:>6.0f}{lin['max_px']:>9.4f}"
            f"{lin['rms_px']:>9.4f}{ref['max_px']:>9.4f}{ref['rms_px']:>9.4f}{f.max_px:>9.4f}{ok:>5}",
            flush=True,
        )
    print(
        "'r5 µm' = |k3|·(150 mm)⁵, the r⁵ term's size; 'px µm' = scan pixel; lin/ref = linearized / refined;"
    )
    print("'chk max' = refined, on the check grid extending 5 % past the image.")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--sweep", action="store_true", help="also run the distortion-curve survey")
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
        f"{'distortion':<11}{'order':>5}{'lin s':>7}{'ref s':>7}{'ref min':>8}{'fit+chk':>8}{'ratio':>6}"
        f"{'lin max':>10}{'lin RMS':>10}{'chk max':>10}{'chk RMS':>10}{'in max':>10}{'in RMS':>10}"
        f"{'minD':>6}{'LM it':>6}"
    )
    print(head)
    print("-" * len(head))
    for kind in ("none", "cubic", "realistic"):
        s = archive_sensor(kind)
        for order in (1, 2, 3):
            t_lin = median_time(
                lambda s=s, o=order: fit_rpc_terrain_independent(
                    s, HEIGHT_RANGE, o, GRID, validate=False, refine=False
                ),
                args.runs,
            )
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
                f"{kind:<11}{order:>5}{t_lin:>7.3f}{t_fit:>7.3f}{t_min:>8.3f}{t_all:>8.3f}{ratio:>6}"
                f"{f.linear_max_px:>10.2e}{f.linear_rms_px:>10.2e}{f.max_px:>10.2e}{f.rms_px:>10.2e}"
                f"{inside['max_px']:>10.2e}{inside['rms_px']:>10.2e}{f.min_denominator:>6.2f}"
                f"{f.refine_iterations if f.refined else 0:>6}",
                flush=True,
            )
    print()
    for kind in ("none", "cubic"):
        photo = archive_photo(kind)
        cf = fit_rpc_closed_form(photo, ProjectedFrame("EPSG:23700"), HEIGHT_RANGE)
        print(f"closed form (published, 1st order, scales 1), distortion {kind}: "
              f"check RMS {cf.rms_px:.3f} px, max {cf.max_px:.3f} px")  # fmt: skip
    print()
    # the floor, decided exactly: is there ANY RPC00B within ε at 8 × 8 × 6 in-image points?
    for kind in ("none", "cubic", "weak_r5", "realistic"):
        s = archive_sensor(kind)
        cert = {eps: rpc00b_can_reach(s, eps) for eps in (0.01, 0.03)}
        words = ", ".join(
            f"within {eps} px: {'yes' if all(c.values()) else 'NO (no RPC00B can)'}"
            for eps, c in cert.items()
        )
        print(f"LP certificate, distortion {kind:9s}: {words}")
    print()
    print(f"target: 3rd-order terrain-independent fit < {TARGET_S} s (median); 'ratio' = ref s / target "
          "(< 1 meets it).")  # fmt: skip
    print("'lin s': median of the fit alone, linearized only (refine=False); 'ref s': the default fit")
    print("(refinement included when it runs); 'ref min': its fastest run (least disturbed by other load);")
    print("'fit+chk': median of the default fit plus validation on the check grid.")
    print("'lin max/RMS': check grid, linearized solution; 'chk max/RMS': check grid, as returned;")
    print("'in max/RMS': as returned, check grid restricted to the image and the height range;")
    print("'LM it': Levenberg–Marquardt iterations when the refinement was kept (0: not run or not kept).")
    print("'realistic' = RC-10-like r⁵ curve: RPC00B (cubic/cubic in lon, lat, h) cannot follow its r⁵ term;")
    print("the refinement lowers the error, but the LP certificate above proves that no RPC00B at all")
    print("comes within 0.03 px of it, so the 0.01 px bar is out of reach of the format (see also --sweep).")
    if args.sweep:
        sweep()


if __name__ == "__main__":
    main()
