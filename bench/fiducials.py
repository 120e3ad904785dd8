"""Benchmark: fiducial detection and snapping (core/frame/fiducials) on synthetic scans.

Three parts, figures printed:

* ``--scans N`` (default 200) — detection statistics over N random scans of
  tests/synthetic/scans.py (the three cameras, the 8 turns/mirrorings, pixel sizes 12–25 µm,
  i.e. 9 600–20 000 px square, dust, scratches, blur, grain, ~4 % damaged and ~8 % cut-off
  marks). The scans are rendered on demand — only the overview and the windows the detector
  reads — so no 17 000² file is needed for the statistic. Printed: undamaged marks found,
  position RMS / max against the truth, unflagged errors > 1 px, wrong ids (unambiguous
  layouts), damaged marks flagged.
* the same scans — snap from a click up to 15 px away (uniform in the disk) on every
  undamaged mark: RMS / max error and refusals.
* ``--full K`` (default 3) — K full-size scans (17 000 × 17 000 px, 14 µm) written as tiled
  DEFLATE GeoTIFFs with overviews under bench/output/ (reused when present), detected through
  GDAL (``GdalScan``): seconds per scan (wall and CPU) and the share of the scan read at full
  resolution; then the batch interior orientation of each (core.project.batch_interior_orientation,
  what rpcortho:detectfiducials runs: detection, IO fit, project written) with the camera's
  marks per id (``fiducial_mark`` + ``fiducial_marks``).

    .venv/bin/python bench/fiducials.py                 # all (tens of minutes on the shared machine)
    .venv/bin/python bench/fiducials.py --scans 40 --full 1
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from core.frame.fiducials import GdalScan, MarkSpec, detect_fiducials, render_template, snap_to_mark  # noqa: E402
from tests.synthetic.scans import mark_spec_dict, random_scan  # noqa: E402


def _specs(scan):
    return {k: MarkSpec.from_dict(mark_spec_dict(v)) for k, v in scan.marks.items()}


def _truth_id(scan, det, mark_id):
    c, r, _ = det.matrix @ np.array([*scan.layout_mm[mark_id], 1.0])
    return min(scan.truth, key=lambda k: math.hypot(scan.truth[k][0] - c, scan.truth[k][1] - r))


def detection_statistics(n: int, first_seed: int = 1000, snap: bool = True) -> None:
    total = found = bad = wrong_id = damaged = damaged_flagged = 0
    errors, snap_errors, snap_refused, seconds = [], [], 0, []
    for seed in range(first_seed, first_seed + n):
        scan = random_scan(seed)
        t0 = time.perf_counter()
        det = detect_fiducials(scan, scan.layout_mm, _specs(scan))
        seconds.append(time.perf_counter() - t0)
        for m in det.marks:
            j = _truth_id(scan, det, m.id)
            err = math.hypot(m.col - scan.truth[j][0], m.row - scan.truth[j][1]) if m.ok else float("nan")
            if scan.damage.get(j):
                damaged += 1
                damaged_flagged += not m.ok
            else:
                total += 1
                found += m.ok
                if m.ok:
                    errors.append(err)
            if m.ok and err > 1.0:
                bad += 1
                print(f"  unflagged error {err:.2f} px: scan {seed} mark {m.id}", flush=True)
            if m.ok and j != m.id and not det.ambiguous:
                wrong_id += 1
        rng = np.random.default_rng(seed)
        for k, (c, r) in scan.truth.items():
            if scan.damage.get(k) or not snap:
                continue
            tpl = render_template(_specs(scan)[k], 1000 / scan.pixel_size_um)
            a, d = rng.uniform(0, 2 * math.pi), 15.0 * math.sqrt(rng.uniform())
            res = snap_to_mark(scan, c + d * math.cos(a), r + d * math.sin(a), tpl)
            if res.ok:
                snap_errors.append(math.hypot(res.col - c, res.row - r))
            else:
                snap_refused += 1
        if (seed - first_seed + 1) % 10 == 0:
            e = np.array(errors)
            print(
                f"  {seed - first_seed + 1} scans: {found}/{total} undamaged found, RMS "
                f"{math.sqrt(np.mean(e**2)):.3f} px, max {e.max():.3f} px, unflagged > 1 px {bad}, "
                f"wrong ids {wrong_id}, damaged {damaged} (flagged {damaged_flagged})",
                flush=True,
            )
    e, s = np.array(errors), np.array(snap_errors or [float("nan")])
    print(
        f"detection over {n} scans: {found}/{total} undamaged marks found ({100 * found / total:.2f} %), "
        f"RMS {math.sqrt(np.mean(e**2)):.3f} px, max {e.max():.3f} px, unflagged errors > 1 px: {bad}, "
        f"wrong ids: {wrong_id}; damaged marks: {damaged}, of them flagged {damaged_flagged} "
        f"(the others within 1 px); detection time (synthetic rendering included) "
        f"median {np.median(seconds):.2f} s"
    )
    print(
        f"snap from ≤ 15 px: {len(s)} marks, RMS {math.sqrt(np.mean(s**2)):.3f} px, max {s.max():.3f} px, "
        f"refused {snap_refused}"
    )


def scan_camera(scan) -> str:
    return "/".join(sorted({v[0] for v in scan.marks.values()}))


def full_size(k: int, size_px: int = 17000, pixel_size_um: float = 14.0) -> None:
    out = os.path.join(ROOT, "bench", "output", "fiducials")
    os.makedirs(out, exist_ok=True)
    for i in range(k):
        scan = random_scan(500 + i, pixel_size_um=pixel_size_um, size_px=size_px, damage_rate=0.0)
        path = os.path.join(out, f"scan_{size_px}_{i}.tif")
        if not os.path.exists(path):
            t0 = time.perf_counter()
            scan.write_geotiff(path + ".part.tif")
            os.replace(path + ".part.tif", path)
            print(f"  wrote {path} in {time.perf_counter() - t0:.0f} s", flush=True)
        t0, c0 = time.perf_counter(), time.process_time()
        src = GdalScan(path)
        det = detect_fiducials(src, scan.layout_mm, _specs(scan), pixel_size_um=pixel_size_um)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        errs = [
            math.hypot(
                m.col - scan.truth[_truth_id(scan, det, m.id)][0],
                m.row - scan.truth[_truth_id(scan, det, m.id)][1],
            )
            for m in det.good
        ]
        share = src.full_reads_px / (src.width * src.height)
        print(
            f"full size {src.width} × {src.height} ({scan_camera(scan)}): {wall:.2f} s wall, "
            f"{cpu:.2f} s CPU, "
            f"load {os.getloadavg()[0]:.1f}, {len(det.good)}/{len(det.marks)} marks, "
            f"max error {max(errs):.3f} px, overview 1/{det.overview_factor:g}, "
            f"full resolution read {share:.3%} of the scan",
            flush=True,
        )
        src.close()
    # the batch interior orientation of that folder (what rpcortho:detectfiducials runs per scan:
    # detection, IO fit, the project written beside each scan)
    from core.project import CameraCalibration, batch_interior_orientation, scans_in

    camera = CameraCalibration(focal_mm=152.0, fiducials_mm=dict(scan.layout_mm))
    paths = [p for p in scans_in(out) if os.path.basename(p).startswith(f"scan_{size_px}_")][:k]
    for path in paths:  # the camera's marks per id (fiducial_mark + fiducial_marks)
        i = int(os.path.splitext(path)[0].rsplit("_", 1)[1])
        s = random_scan(500 + i, pixel_size_um=pixel_size_um, size_px=size_px, damage_rate=0.0)
        row = batch_interior_orientation([path], camera, _specs(s), pixel_size_um, replace_manual=True)[0]
        print(
            f"batch IO {row['scan']}: {row['status']}, {row['marks_found']}/{row['marks_total']} marks, "
            f"RMS {row['rms_px']} px, {row['seconds']} s (flagged: {row.get('flagged') or 'none'})",
            flush=True,
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scans", type=int, default=200)
    ap.add_argument("--full", type=int, default=3)
    ap.add_argument("--first-seed", type=int, default=1000, help="seed of the first random scan")
    ap.add_argument("--no-snap", action="store_true", help="detection statistic only")
    args = ap.parse_args()
    if args.full:
        full_size(args.full)
    if args.scans:
        detection_statistics(args.scans, args.first_seed, not args.no_snap)


if __name__ == "__main__":
    main()
