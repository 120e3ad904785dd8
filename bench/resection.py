"""Benchmark: median time of a 20-GCP space resection (target < 5 ms).

Run:  .venv/bin/python bench/resection.py [--runs 200]

Times `core.frame.resection.resect_photo` (pixels → image mm → ideal, automatic initial values,
LM adjustment, full statistics) and the low-level `resect`, on synthetic photos from
tests/synthetic/__init__.py with 0.5 px noise. As a baseline in the same run it times
scipy.optimize.least_squares (MINPACK LM, finite-difference Jacobian) on the same
problem from the same initial values, and checks both reach the same centre.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

import numpy as np  # noqa: E402
from scipy.optimize import least_squares  # noqa: E402

from core.frame.exterior import ExteriorOrientation, ground_to_image  # noqa: E402
from core.frame.resection import GroundControlPoint, _initial_similarity, resect, resect_photo  # noqa: E402
from tests.synthetic import gcps_for, random_frame_photo  # noqa: E402

TARGET_MS = 5.0


def median_ms(fn, runs: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1000.0 * statistics.median(times)


def time_photo(k: int, rng: np.random.Generator, runs: int) -> tuple[float, float, float]:
    """Median ms of resect_photo, resect and the scipy baseline on one random photo."""
    photo = random_frame_photo(
        rng,
        focal_mm=152.0,
        flying_height_m=float(rng.uniform(1000, 6000)),
        scan_rotation_deg=90 * k,
        with_distortion=True,
    )
    g = gcps_for(photo, 20, rng, noise_px=0.5)
    gcps = [
        GroundControlPoint(str(i), g["col"][j], g["row"][j], g["x"][j], g["y"][j], g["z"][j])
        for j, i in enumerate(g["ids"])
    ]
    cam, io = photo.camera, photo.interior
    res = resect_photo(cam, io, gcps, width=photo.width, height=photo.height)
    t_photo = median_ms(lambda: resect_photo(cam, io, gcps, width=photo.width, height=photo.height), runs)

    xi, eta = photo.pixel_to_ideal(g["col"], g["row"])
    img = np.column_stack([xi, eta])
    gnd = np.column_stack([g["x"], g["y"], g["z"]])
    c, pp = cam.focal_mm, cam.principal_point_mm
    t_low = median_ms(lambda: resect(img, gnd, c, pp), runs)

    origin = gnd.mean(axis=0)
    p0 = _initial_similarity(img, gnd - origin, c, pp)

    def fun(p):
        x, y = ground_to_image(ExteriorOrientation.from_array(p), c, pp, *(gnd - origin).T)
        return np.concatenate([x - img[:, 0], y - img[:, 1]])

    def baseline():
        return least_squares(fun, p0, method="lm", xtol=1e-12, ftol=1e-12)

    diff = np.max(np.abs(baseline().x[:3] + origin - res.exterior.centre))
    if diff > 1e-3:
        print(f"warning: photo {k}: the scipy baseline's centre differs by {diff:.3e} m")
    t_scipy = median_ms(baseline, max(20, runs // 4))
    return t_photo, t_low, t_scipy


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=200, help="timed runs per photo")
    ap.add_argument("--photos", type=int, default=5, help="different random photos")
    args = ap.parse_args()

    rng = np.random.default_rng(42)
    times = np.array([time_photo(k, rng, args.runs) for k in range(args.photos)])
    m_photo, m_low, m_scipy = np.median(times, axis=0)
    verdict = "PASS" if m_photo < TARGET_MS else "FAIL"
    print(f"20-GCP space resection, median of {args.runs} runs x {args.photos} photos:")
    print(
        f"  resect_photo (pixels -> EO + statistics): {m_photo:.2f} ms; ratio to the {TARGET_MS:g} ms target "
        f"{m_photo / TARGET_MS:.2f} ({verdict})"
    )
    print(f"  resect (ideal mm -> EO + statistics):     {m_low:.2f} ms; ratio {m_low / TARGET_MS:.2f}")
    print(
        f"  baseline scipy least_squares LM (EO only, numeric Jacobian): {m_scipy:.2f} ms; "
        f"resect / baseline {m_low / m_scipy:.2f}"
    )
    print(f"  load average now: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
