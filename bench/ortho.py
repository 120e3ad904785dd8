"""Benchmark: our Orthorectify (core/ortho/) against the plain command and an expert's pipeline.

In one run, for each DEM case, three products on the same output grid (our plan's extent and
resolution, EOV target), each in a subprocess, one after the other:

* **plain** — the published command, exact transform at every pixel (GDAL's default -et 0
  with RPC_DEM), single-threaded, GDAL's default creation options::

      gdalwarp -rpc -to RPC_DEM=dem.tif -t_srs EPSG:23700 -te … -tr 0.075 0.075 in.vrt plain.tif

* **expert** — what a GDAL expert types for speed: ``-multi -wo NUM_THREADS=ALL_CPUS -et 0.05``
  (GDAL's approximate transformer, error not bounded by anything but the midpoint test), the
  same creation options as ours (TILED, 512 px blocks, DEFLATE, PREDICTOR=2, …), then
  ``gdaladdo -r average`` for the same overview levels;
* **ours** — plan (checks, footprint, the method's choice and its verification on whole rows)
  and warp + overviews, as Orthorectify runs it.

DEM cases (``--dems``): ``aligned`` (north-up grid in the target CRS, EOV 10 m), ``4326``
(the same DEM warped to EPSG:4326) and ``utm`` (warped to UTM 34N, EPSG:32634: another
projected CRS, its cell lines oblique to the output's).  The scan is a synthetic 1:6 000
vertical frame photo (12.5 µm pixels, c = 152.4 mm, GSD ≈ 0.075 m) over 60 m of relief.

Printed per case: wall and CPU time (user + system of the child) of each, the ratios plain/ours
and expert/ours, peak RSS (getrusage of the child), and the geometric deviation of each from the
exact transform the plain command uses, measured through the transformers on ``--rows`` whole
rows of the output grid (every pixel centre): GDAL's approximate transformer replayed on the row
for every chunk width the warper may use (expert: -et 0.05; ours when it chose an -et), or the
DEM-grid transformer itself (ours when it chose the DEM grid).  The machine's load moves the
times (shared machine: several runs disagree by 10–30 %); CPU ratios are the steadier figure.

Targets (issue 12): ours ≥ 10× faster (wall) than plain and never slower than expert, at max
deviation ≤ 0.05 px, peak RSS ≤ 1 GB, for each DEM case, at 6000 × 5700 and at full size.

    .venv/bin/python bench/ortho.py --size 3000x2850          # quick (minutes)
    .venv/bin/python bench/ortho.py --size 6000x5700
    .venv/bin/python bench/ortho.py                            # full size 17698x16880 (hours)

Data are generated under bench/output/ (git-ignored) and reused when present.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

import numpy as np  # noqa: E402
from osgeo import gdal  # noqa: E402

import core.ortho as ortho  # noqa: E402
from core.ortho import approx, demgrid, pixelmap, verify, warp  # noqa: E402

GSD_M = 0.075
SCALE = 6000.0
TARGET = "EPSG:23700"
DEM_CASES = {"aligned": None, "4326": "EPSG:4326", "utm": "EPSG:32634"}
EXPERT_ET_PX = 0.05


def make_data(folder: str, width: int, height: int, cases: list[str]) -> dict:
    """The scan (tiled 8-bit GTiff, synthetic texture), in.vrt with the RPCs, and a DEM per case."""
    # the same synthetic camera as the tests; imported here, not in the timed worker (pytest)
    from tests.core.test_ortho import eov, frame_rpc, write_dem

    os.makedirs(folder, exist_ok=True)
    scan = os.path.join(folder, f"scan_{width}x{height}.tif")
    ds = gdal.Open(scan) if os.path.exists(scan) else None
    if ds is None or (ds.RasterXSize, ds.RasterYSize) != (width, height):
        ds = None
        t0 = time.perf_counter()
        ds = gdal.GetDriverByName("GTiff").Create(
            scan, width, height, 1, gdal.GDT_Byte, ["TILED=YES", "BLOCKXSIZE=256", "BLOCKYSIZE=256"]
        )
        band = ds.GetRasterBand(1)
        rng = np.random.default_rng(1)
        cols = np.arange(width, dtype=np.float32)
        fx = np.sin(cols / 37.0) * 40 + np.sin(cols / 5.3) * 15
        for r0 in range(0, height, 512):
            rows = np.arange(r0, min(r0 + 512, height), dtype=np.float32)[:, None]
            tex = 120 + fx[None, :] * np.cos(rows / 23.0) + 30 * np.sin((cols[None, :] + rows) / 91.0)
            tex += rng.normal(0, 12, tex.shape).astype(np.float32)
            band.WriteArray(np.clip(tex, 1, 255).astype(np.uint8), 0, r0)
        ds = None
        print(f"generated {scan} in {time.perf_counter() - t0:.1f} s")
    ds = None
    vrt = os.path.join(folder, f"in_{width}x{height}.vrt")
    v = gdal.Translate(vrt, scan, format="VRT")
    v.SetMetadata(frame_rpc(width, height, GSD_M, SCALE), "RPC")
    v = None
    centre = eov(19.05, 47.50)
    half = 0.75 * max(width, height) * GSD_M + 100.0
    aligned = write_dem(
        os.path.join(folder, f"dem_{width}x{height}.tif"), centre, half, cell_m=10.0, relief_m=60.0
    )
    dems = {}
    for case in cases:
        crs = DEM_CASES[case]
        if crs is None:
            dems[case] = aligned
            continue
        path = os.path.join(folder, f"dem_{width}x{height}_{case}.tif")
        ds = gdal.Warp(
            path,
            aligned,
            dstSRS=crs,
            resampleAlg="bilinear",
            creationOptions=["TILED=YES", "COMPRESS=DEFLATE"],
        )
        if ds is None:
            raise SystemExit(f"cannot warp the DEM to {crs}: {gdal.GetLastErrorMsg()}")
        ds = None
        dems[case] = path
    return {"vrt": vrt, "dems": dems, "folder": folder}


def _force_exact() -> None:
    """Every fast method's measured deviation replaced by 1 px (the measurements themselves run):
    the plan falls back to the exact transform as when nothing verifies (--forced-exact)."""
    real_pixel, real_grid, real_et = pixelmap.pixel_map_deviation, demgrid._grid_deviation, approx._deviation
    pixelmap.pixel_map_deviation = lambda p, rows: {**real_pixel(p, rows), "max_px": 1.0}
    demgrid._grid_deviation = lambda p, rows: {**real_grid(p, rows), "max_px": 1.0}
    approx._deviation = lambda rows, w, et: {**real_et(rows, w, et), "max_px": 1.0}


def run_ours(vrt: str, dem: str, out: str) -> None:
    """Child process: plan (checks, GSD, footprint, the method's choice and verification) and warp."""
    if os.environ.get("RPCORTHO_BENCH_FORCE_EXACT"):
        _force_exact()
    t0 = time.perf_counter()
    plan = ortho.plan_orthorectify(vrt, dem, out, TARGET)
    t1 = time.perf_counter()
    res = ortho.run_orthorectify(plan)
    t2 = time.perf_counter()
    print(
        "RESULT "
        + json.dumps(
            {
                "plan_s": t1 - t0,
                "warp_s": t2 - t1,
                "et": plan.error_threshold_px,
                "method": plan.method,
                "reason": plan.method_reason,
                "verifications": plan.verifications,
                "deviation": plan.deviation,
                "size": list(res.size),
                "bounds": list(plan.bounds),
                "resolution_m": plan.resolution_m,
                "threads": plan.threads,
                "creation_options": plan.creation_options(),
                "overview_levels": warp._overview_levels(*plan.size) if plan.overviews else [],
                "command": plan.gdalwarp_command(),
            }
        )
    )


def timed_child(args: list[str], cwd: str) -> tuple[float, float, float, str]:
    """Run a child: wall time (s), CPU time (user + system, s), peak RSS (MB) and stdout (the
    CPU time and RSS from a wrapper's RUSAGE_CHILDREN)."""
    wrapper = (
        "import resource, subprocess, sys; p = subprocess.run(sys.argv[1:], capture_output=True, text=True);"
        "sys.stdout.write(p.stdout); sys.stderr.write(p.stderr[-2000:]);"
        "r = resource.getrusage(resource.RUSAGE_CHILDREN); print('RSS_KB', r.ru_maxrss);"
        "print('CPU_S', r.ru_utime + r.ru_stime); sys.exit(p.returncode)"
    )
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", wrapper, *args], cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(f"failed: {' '.join(args)}\n{p.stdout}\n{p.stderr}")
    rss_kb = [float(line.split()[1]) for line in p.stdout.splitlines() if line.startswith("RSS_KB")][-1]
    cpu = [float(line.split()[1]) for line in p.stdout.splitlines() if line.startswith("CPU_S")][-1]
    return wall, cpu, rss_kb / 1024.0, p.stdout


def _grid_args(r: dict) -> list[str]:
    xmin, ymin, xmax, ymax = r["bounds"]
    res = f"{r['resolution_m']:.10g}"
    return ["-t_srs", TARGET, "-te", *(f"{v:.6f}" for v in (xmin, ymin, xmax, ymax)), "-tr", res, res]


def _deviations(data: dict, dem: str, r: dict, rows: int) -> tuple[dict, dict]:
    """(expert's, ours) deviation from the exact transform on ``rows`` whole output rows."""
    folder = data["folder"]
    plan = ortho.plan_orthorectify(
        data["vrt"],
        dem,
        os.path.join(folder, "dev.tif"),
        TARGET,
        error_threshold_px=EXPERT_ET_PX,
        verify=False,
    )
    assert plan.size == tuple(r["size"]), (plan.size, r["size"])
    src_ds = gdal.Open(data["vrt"])
    rows_data = verify._exact_rows(plan, src_ds, rows)
    w = plan.size[0]
    expert = approx._deviation(rows_data, w, EXPERT_ET_PX)
    if r["method"] in ("dem-grid", "per-pixel"):
        ours_plan = ortho.plan_orthorectify(data["vrt"], dem, os.path.join(folder, "dev.tif"), TARGET)
        assert ours_plan.method == r["method"] and ours_plan.size == plan.size
        if r["method"] == "dem-grid":
            ours = demgrid._grid_deviation(ours_plan, rows_data)
        else:
            ours = pixelmap.pixel_map_deviation(ours_plan, rows_data)
    else:
        ours = approx._deviation(rows_data, w, r["et"])
    return expert, ours


def _ours_args(data: dict, dem: str) -> list[str]:
    """The timed child that plans and runs ours (run_ours) into ours.tif."""
    return [
        sys.executable,
        os.path.abspath(__file__),
        "--worker",
        data["vrt"],
        dem,
        os.path.join(data["folder"], "ours.tif"),
    ]


def _result(text: str) -> dict:
    """The child's last RESULT line."""
    return json.loads([line for line in text.splitlines() if line.startswith("RESULT ")][-1][7:])


def bench_case(data: dict, case: str, rows: int) -> dict:
    folder = data["folder"]
    dem = data["dems"][case]
    for name in ("plain.tif", "expert.tif", "ours.tif"):
        p = os.path.join(folder, name)
        if os.path.exists(p):
            os.remove(p)
    out = {}
    wall, cpu, rss, text = timed_child(_ours_args(data, dem), folder)
    r = _result(text)
    out["ours"] = {"wall": wall, "cpu": cpu, "rss": rss, **r}
    grid = _grid_args(r)
    plain = ["gdalwarp", "-q", "-rpc", "-to", f"RPC_DEM={dem}", *grid, data["vrt"], "plain.tif"]
    wall, cpu, rss, _ = timed_child(plain, folder)
    out["plain"] = {"wall": wall, "cpu": cpu, "rss": rss, "command": " ".join(plain)}
    expert = [
        "gdalwarp",
        "-q",
        "-rpc",
        "-to",
        f"RPC_DEM={dem}",
        *grid,
        "-multi",
        "-wo",
        "NUM_THREADS=ALL_CPUS",
    ]
    expert += ["-et", f"{EXPERT_ET_PX:g}"]
    for co in r["creation_options"]:
        expert += ["-co", co]
    expert += [data["vrt"], "expert.tif"]
    w1, c1, rss1, _ = timed_child(expert, folder)
    addo = ["gdaladdo", "-q", "-r", "average", "expert.tif", *(str(v) for v in r["overview_levels"])]
    w2, c2, rss2, _ = timed_child(addo, folder) if r["overview_levels"] else (0.0, 0.0, 0.0, "")
    out["expert"] = {
        "wall": w1 + w2,
        "cpu": c1 + c2,
        "rss": max(rss1, rss2),
        "command": " ".join(expert) + " && " + " ".join(addo),
    }
    dev_expert, dev_ours = _deviations(data, dem, r, rows)
    out["expert"]["deviation"] = dev_expert
    out["ours"]["measured"] = dev_ours
    return out


def forced_exact_case(data: dict, case: str) -> None:
    """Issue 12: when no fast method verifies, ours (the planning's failed measurements, then the
    exact warp with our creation options and overviews) against the plain exact command."""
    folder, dem = data["folder"], data["dems"][case]
    os.environ["RPCORTHO_BENCH_FORCE_EXACT"] = "1"
    try:
        wall, cpu, rss, text = timed_child(_ours_args(data, dem), folder)
    finally:
        del os.environ["RPCORTHO_BENCH_FORCE_EXACT"]
    r = _result(text)
    plain = ["gdalwarp", "-q", "-rpc", "-to", f"RPC_DEM={dem}", *_grid_args(r), data["vrt"], "plain.tif"]
    if os.path.exists(os.path.join(folder, "plain.tif")):
        os.remove(os.path.join(folder, "plain.tif"))
    pw, pc, _, _ = timed_child(plain, folder)
    print(
        f"\n== DEM {case}, every fast method forced to fail: ours {r['method']} -et {r['et']:g}; "
        f"{r['reason']}"
    )
    print(
        f"   plain {pw:.1f} s wall {pc:.1f} s CPU; ours {wall:.1f} s wall {cpu:.1f} s CPU "
        f"(plan {r['plan_s']:.1f} s)"
    )
    print(
        f"   RATIO ours/plain {wall / pw:.2f}× wall (≤ 1.1: {'yes' if wall / pw <= 1.1 else 'NO'}), "
        f"{cpu / pc:.2f}× CPU"
    )


def report(case: str, o: dict) -> None:
    ours, plain, expert = o["ours"], o["plain"], o["expert"]
    yes = {True: "yes", False: "NO"}
    w, h = ours["size"]
    print(f"\n== DEM {case}: output {w} × {h} px at {ours['resolution_m']} m, {ours['threads']} threads")
    print(
        f"   ours: {ours['method']} (-et {ours['et']:g}), {ours['verifications']} candidate(s) measured; "
        f"{ours['reason']}"
    )
    print(f"   ours: {ours['command']}")
    print(f"   plain: {plain['command']}")
    print(f"   expert: {expert['command']}")
    print(f"   {'':8}{'wall s':>9}{'CPU s':>9}{'RSS MB':>9}  max dev px (rows × all columns)")
    dev_o, dev_e = ours["measured"], expert["deviation"]
    print(
        f"   {'plain':8}{plain['wall']:9.1f}{plain['cpu']:9.1f}{plain['rss']:9.0f}  0 (the exact transform)"
    )
    print(
        f"   {'expert':8}{expert['wall']:9.1f}{expert['cpu']:9.1f}{expert['rss']:9.0f}  "
        f"{dev_e['max_px']:.4f} (≤ 0.05: {yes[dev_e['max_px'] <= 0.05]}; {dev_e['rows']} rows)"
    )
    print(
        f"   {'ours':8}{ours['wall']:9.1f}{ours['cpu']:9.1f}{ours['rss']:9.0f}  "
        f"{dev_o['max_px']:.4f} (≤ 0.05: {yes[dev_o['max_px'] <= 0.05]}; {dev_o['rows']} rows); "
        f"plan {ours['plan_s']:.1f} s + warp and overviews {ours['warp_s']:.1f} s"
    )
    rp, re_ = plain["wall"] / ours["wall"], expert["wall"] / ours["wall"]
    print(
        f"   RATIO plain/ours {rp:.1f}× wall (≥ 10×: {yes[rp >= 10]}), "
        f"{plain['cpu'] / ours['cpu']:.1f}× CPU; "
        f"expert/ours {re_:.2f}× wall (≥ 1: {yes[re_ >= 1]}), {expert['cpu'] / ours['cpu']:.2f}× CPU; "
        f"ours peak RSS ≤ 1024 MB: {yes[ours['rss'] <= 1024]}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--size", default="17698x16880", help="scan size WIDTHxHEIGHT (default 17698x16880)")
    ap.add_argument("--rows", type=int, default=64, help="whole output rows for the deviations (default 64)")
    ap.add_argument("--dems", default=",".join(DEM_CASES), help=f"DEM cases, of {', '.join(DEM_CASES)}")
    ap.add_argument("--data-dir", default=os.path.join(ROOT, "bench", "output"), help="where the data go")
    ap.add_argument(
        "--forced-exact",
        action="store_true",
        help="only plain and ours with every fast method failing its verification (overhead ≤ 1.1×)",
    )
    ap.add_argument("--worker", nargs=3, metavar=("VRT", "DEM", "OUT"), help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.worker:
        run_ours(*a.worker)
        return
    width, height = (int(v) for v in a.size.lower().split("x"))
    cases = [c.strip() for c in a.dems.split(",") if c.strip()]
    unknown = [c for c in cases if c not in DEM_CASES]
    if unknown:
        raise SystemExit(f"unknown DEM case(s) {unknown}: use {', '.join(DEM_CASES)}")
    data = make_data(a.data_dir, width, height, cases)
    print(
        f"scan {width} × {height} px, GSD {GSD_M} m, 1:{SCALE:.0f}, DEM 10 m (60 m relief), target {TARGET}; "
        f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f} (shared machine: times are noisy)",
        flush=True,
    )
    for case in cases:
        if a.forced_exact:
            forced_exact_case(data, case)
        else:
            report(case, bench_case(data, case, a.rows))
        sys.stdout.flush()


if __name__ == "__main__":
    main()
