"""Benchmark: our Orthorectify (core/ortho.py) against the plain published command.

    gdalwarp -rpc -to RPC_DEM=dem.tif -t_srs EPSG:23700 in.vrt out.tif

on a 17 698 × 16 880 8-bit scan of a synthetic 1:6 000 vertical frame photo (12.5 µm pixels,
c = 152.4 mm, GSD ≈ 0.075 m) over a 10 m DEM with 60 m of relief, EOV target.  Both run in
subprocesses in the same run, one after the other; the script prints the wall-time ratio,
each one's peak RSS (getrusage of the child) and the geometric deviation between them,
measured through the transformers: at every pixel of sample rows of our output grid, the
source position the plain command uses (exact GenImgProjTransformer, -et 0) against the one
GDAL's approximate transformer gives at our threshold (its algorithm replayed on the row,
for every chunk width the warper may use).

Targets (issue 4): ≥ 15× faster at ≤ 0.05 px deviation, peak RSS ≤ 1 GB.

    .venv/bin/python bench/ortho.py                 # full size (the plain run takes minutes)
    .venv/bin/python bench/ortho.py --size 4000x3800  # quick run

Data are generated under bench/output/ (git-ignored) and reused when present.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

import numpy as np  # noqa: E402
from osgeo import gdal  # noqa: E402

from core import ortho  # noqa: E402
from tests.core.test_ortho import eov, frame_rpc, write_dem  # noqa: E402  (the same synthetic camera)

CPU_SECONDS: dict = {}  # user + system CPU seconds of each child, by its argument list
GSD_M = 0.075
SCALE = 6000.0
TARGET = "EPSG:23700"


def make_data(folder: str, width: int, height: int) -> dict:
    """The scan (tiled 8-bit GTiff, synthetic texture), in.vrt with the RPCs, dem.tif."""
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
    vrt = os.path.join(folder, "in.vrt")
    v = gdal.Translate(vrt, scan, format="VRT")
    v.SetMetadata(frame_rpc(width, height, GSD_M, SCALE), "RPC")
    v = None
    centre = eov(19.05, 47.50)
    half = 0.75 * max(width, height) * GSD_M + 100.0
    dem = write_dem(os.path.join(folder, "dem.tif"), centre, half, cell_m=10.0, relief_m=60.0)
    return {"vrt": vrt, "dem": dem, "folder": folder}


def run_ours(vrt: str, dem: str, out: str, et: str = "auto") -> None:
    """Child process: plan (checks, GSD, footprint, -et choice and verification) and warp."""
    t0 = time.perf_counter()
    plan = ortho.plan_orthorectify(
        vrt, dem, out, TARGET, error_threshold_px=None if et == "auto" else float(et)
    )
    t1 = time.perf_counter()
    res = ortho.run_orthorectify(plan)
    t2 = time.perf_counter()
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(
        "RESULT "
        + json.dumps(
            {
                "plan_s": t1 - t0,
                "warp_s": t2 - t1,
                "rss_mb": rss_mb,
                "et": plan.error_threshold_px,
                "method": plan.method,
                "deviation": plan.deviation,
                "size": list(res.size),
                "resolution_m": plan.resolution_m,
                "threads": plan.threads,
                "command": plan.gdalwarp_command(),
            }
        )
    )


def timed_child(args: list[str], cwd: str) -> tuple[float, float, str]:
    """Run a child; wall time (s), its peak RSS (MB, from a wrapper's RUSAGE_CHILDREN) and stdout;
    its CPU time goes to CPU_SECONDS (on a shared machine the CPU ratio is the steadier figure)."""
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
    CPU_SECONDS[tuple(args)] = cpu
    return wall, rss_kb / 1024.0, p.stdout


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--size", default="17698x16880", help="scan size WIDTHxHEIGHT (default 17698x16880)")
    ap.add_argument("--rows", type=int, default=64, help="sample rows for the deviation (default 64)")
    ap.add_argument("--data-dir", default=os.path.join(ROOT, "bench", "output"), help="where the data go")
    ap.add_argument("--published-et", type=float, default=0.0, help="also run ours at this -et (0 = skip)")
    ap.add_argument("--worker", nargs=4, metavar=("VRT", "DEM", "OUT", "ET"), help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.worker:
        run_ours(*a.worker)
        return
    width, height = (int(v) for v in a.size.lower().split("x"))
    folder = a.data_dir
    data = make_data(folder, width, height)
    for name in ("out.tif", "ours.tif"):
        if os.path.exists(os.path.join(folder, name)):
            os.remove(os.path.join(folder, name))
    print(
        f"scan {width} × {height} px, GSD {GSD_M} m, 1:{SCALE:.0f}, DEM 10 m, target {TARGET}; "
        f"{os.cpu_count()} CPUs"
    )

    runs = [("ours (default)", "auto")]
    if a.published_et > 0:
        runs.append((f"ours -et {a.published_et:g}", str(a.published_et)))
    results = []
    for label, et in runs:
        out_path = os.path.join(folder, "ours.tif")
        wall, rss, out = timed_child(
            [sys.executable, os.path.abspath(__file__), "--worker", data["vrt"], data["dem"], out_path, et],
            folder,
        )
        r = json.loads([line for line in out.splitlines() if line.startswith("RESULT ")][-1][7:])
        r["cpu_s"] = list(CPU_SECONDS.values())[-1]
        results.append((label, wall, rss, r))
        print(
            f"{label}: {wall:7.1f} s wall (plan {r['plan_s']:.1f} s, warp + overviews {r['warp_s']:.1f} s), "
            f"CPU {r['cpu_s']:.1f} s, peak RSS {rss:5.0f} MB, -et {r['et']:g} px, "
            f"{r['size'][0]} × {r['size'][1]} px at "
            f"{r['resolution_m']} m, {r['threads']} threads",
            flush=True,
        )
    print("       " + results[0][3]["command"])

    plain = ["gdalwarp", "-rpc", "-to", "RPC_DEM=dem.tif", "-t_srs", TARGET, "in.vrt", "out.tif"]
    print("plain: " + " ".join(plain) + "  (running…)", flush=True)
    t_plain, rss_plain, _ = timed_child(plain, folder)
    cpu_plain = CPU_SECONDS[tuple(plain)]
    pds = gdal.Open(os.path.join(folder, "out.tif"))
    print(
        f"plain: {t_plain:7.1f} s wall, CPU {cpu_plain:.1f} s, peak RSS {rss_plain:5.0f} MB, "
        f"{pds.RasterXSize} × {pds.RasterYSize} px at {pds.GetGeoTransform()[1]:.4f} m"
    )
    pds = None

    # deviation through the transformers, on many whole rows of our output grid: the plain
    # command uses the exact transformer at every pixel; ours, the DEM-grid transformer (exact
    # nodes on the DEM cell lines, bilinear between them) or GDAL's approximation at -et
    plan = ortho.plan_orthorectify(
        data["vrt"],
        data["dem"],
        os.path.join(folder, "dev.tif"),
        TARGET,
        error_threshold_px=0.05,
        verify=False,
    )
    src_ds = gdal.Open(data["vrt"])
    rows_data = ortho._exact_rows(plan, src_ds, a.rows)
    grid_plan = None
    for label, wall, rss, r in results:
        if r["method"] == "dem-grid":
            if grid_plan is None:
                grid_plan = ortho.plan_orthorectify(
                    data["vrt"], data["dem"], os.path.join(folder, "dev.tif"), TARGET
                )
                assert grid_plan.method == "dem-grid" and grid_plan.size == plan.size
            dev = ortho._grid_deviation(grid_plan, rows_data)
            how = f"DEM grid, {dev['nodes']} nodes every {dev['grid_step_px'][0]:.2f} px"
        else:
            dev = ortho._deviation(rows_data, plan.size[0], r["et"])
            how = f"-et {r['et']:g}, all chunk widths"
        ratio = t_plain / wall
        yes = {True: "yes", False: "NO"}
        print(
            f"{label}: RATIO plain/ours = {ratio:.1f}× wall (≥ 15×: {yes[ratio >= 15]}), "
            f"{cpu_plain / r['cpu_s']:.1f}× CPU; deviation from the plain "
            f"(exact) transform at {dev['points']} pixels ({dev['rows']} rows × all columns; {how}): "
            f"max {dev['max_px']:.4f} px (≤ 0.05: {yes[dev['max_px'] <= 0.05]}), "
            f"p99.9 {dev['p999_px']:.4f} px (≤ 0.05: {yes[dev['p999_px'] <= 0.05]}), "
            f"RMS {dev['rms_px']:.4f} px "
            f"(source px); peak RSS {rss:.0f} MB vs plain {rss_plain:.0f} MB (≤ 1024: {yes[rss <= 1024]})"
        )


if __name__ == "__main__":
    main()
