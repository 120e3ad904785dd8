"""Benchmark: the planning phase of Orthorectify alone (core/ortho/planner.plan_orthorectify).

The planning (checks, footprint, the method's nodes and its verification on whole rows) is timed
in this process, after one warm-up plan, ``--repeat`` times per DEM case, on the data of
bench/ortho.py (generated there when missing: ``make_data``).  Printed per case: CPU time
(``time.process_time``: both threads of the planning) min and median, wall, the method chosen and,
for the per-pixel method, who evaluated its nodes and their agreement with GDAL's transformer.
The machine is shared: compare CPU times, and several runs.

    .venv/bin/python bench/ortho_plan.py --size 6000x5700
    .venv/bin/python bench/ortho_plan.py --size 17698x16880 --repeat 2
    .venv/bin/python bench/ortho_plan.py --size 6000x5700 --dems aligned --profile
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import statistics
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.join(ROOT, "bench"))

from ortho import DEM_CASES, TARGET, make_data  # noqa: E402  (bench/ortho.py)

import core.ortho as ortho  # noqa: E402


def _data(folder: str, width: int, height: int, cases: list[str]) -> tuple[str, dict]:
    vrt = os.path.join(folder, f"in_{width}x{height}.vrt")
    name = f"dem_{width}x{height}"
    dems = {c: os.path.join(folder, name + ("" if c == "aligned" else f"_{c}") + ".tif") for c in cases}
    if not os.path.exists(vrt) or not all(os.path.exists(p) for p in dems.values()):
        data = make_data(folder, width, height, cases)
        return data["vrt"], data["dems"]
    return vrt, dems


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--size", default="6000x5700", help="scan size WIDTHxHEIGHT (default 6000x5700)")
    ap.add_argument("--dems", default=",".join(DEM_CASES), help=f"DEM cases, of {', '.join(DEM_CASES)}")
    ap.add_argument("--data-dir", default=os.path.join(ROOT, "bench", "output"), help="where the data are")
    ap.add_argument("--repeat", type=int, default=3, help="timed plans per case (default 3)")
    ap.add_argument("--profile", action="store_true", help="cProfile the last plan of each case")
    args = ap.parse_args()
    width, height = (int(v) for v in args.size.lower().split("x"))
    cases = [c for c in args.dems.split(",") if c]
    vrt, dems = _data(args.data_dir, width, height, cases)
    out = os.path.join(args.data_dir, "plan_bench.tif")
    for case in cases:
        ortho.plan_orthorectify(vrt, dems[case], out, TARGET)  # warm-up: imports, GDAL, PROJ caches
        cpu, wall = [], []
        prof = cProfile.Profile() if args.profile else None
        for k in range(args.repeat):
            if prof is not None and k == args.repeat - 1:
                prof.enable()
            c0, w0 = time.process_time(), time.perf_counter()
            plan = ortho.plan_orthorectify(vrt, dems[case], out, TARGET)
            cpu.append(time.process_time() - c0)
            wall.append(time.perf_counter() - w0)
        checks = plan.pixel_map.checks if plan.pixel_map is not None else {}
        nodes = checks.get("node_evaluation", "")
        if nodes == "RPC Ortho":
            nodes += (
                f" (= GDAL's to {checks['node_check_max_px']:.1g} px at {checks['node_check_points']} nodes)"
            )
        elif nodes:
            nodes += f" ({checks['node_reason']})"
        print(
            f"{width}x{height} {case:8s} plan CPU min {min(cpu):.3f} s, "
            f"median {statistics.median(cpu):.3f} s; wall median {statistics.median(wall):.3f} s; "
            f"{plan.method}"
            + (f", nodes every {plan.pixel_map.step_px} px by {nodes}" if nodes else "")
            + (f"; max {plan.deviation['max_px']:.4f} px" if plan.deviation else "")
        )
        if prof is not None:
            prof.disable()
            pstats.Stats(prof).sort_stats("cumulative").print_stats(25)


if __name__ == "__main__":
    main()
