"""`make demo`: a synthetic archive photo → orientation → RPCs → orthophoto, end to end.

    python -m scripts.demo OUT_DIR [--pixel-size-um 100] [--scale 10000]

1. builds the example scene (tests/synthetic/frame_scene.py): a 230 mm film scanned at 100 µm (2300 px),
   photo scale 1:10 000, over a DEM with 200 m of relief; fiducials and GCPs measured
   with noise; check points kept out of the adjustment;
2. writes the orientation project beside the raw scan;
3. runs `rpcortho:generaterpcvrt` and `rpcortho:orthorectify` through `qgis_process`
   (Debian 12: /usr/bin/qgis_process.bin) with the plugin found through QGIS_PLUGINPATH
   and enabled in a temporary QGIS profile;
4. measures the check points on the orthophoto (matching against the known ground
   texture), adds the third row to the report and prints the accuracy table and where
   the ortho, the report and the residual picture are.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
QGIS_PROCESS = "/usr/bin/qgis_process.bin"
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)


def qgis_process_env(work_dir: str) -> dict:
    """Environment for qgis_process with the plugin linked as `rpc_ortho` and a temporary profile.

    QGIS 3.22's qgis_process has no --profile option: QGIS_CUSTOM_CONFIG_PATH points it
    at a fresh settings folder (HOME too, so nothing touches the user's profile), and
    `plugins enable rpc_ortho` enables the plugin there.
    """
    plugins = os.path.join(work_dir, "plugins")
    profile = os.path.join(work_dir, "profile")
    runtime = os.path.join(work_dir, "runtime")
    for d in (plugins, profile, runtime):
        os.makedirs(d, exist_ok=True)
    os.chmod(runtime, 0o700)
    link = os.path.join(plugins, "rpc_ortho")
    if not os.path.lexists(link):
        os.symlink(ROOT, link)
    env = dict(os.environ)
    env.update(
        QT_QPA_PLATFORM="offscreen",
        XDG_RUNTIME_DIR=runtime,
        QGIS_PLUGINPATH=plugins,
        QGIS_CUSTOM_CONFIG_PATH=profile,
        HOME=profile,
        PYTHONDONTWRITEBYTECODE="1",
    )
    env.pop("PYTHONPATH", None)
    out = subprocess.run(
        [QGIS_PROCESS, "plugins", "enable", "rpc_ortho"], env=env, capture_output=True, text=True, timeout=300
    )
    if out.returncode != 0:
        raise RuntimeError(f"qgis_process could not enable rpc_ortho:\n{out.stdout}\n{out.stderr}")
    return env


def run_qgis_process(env: dict, algorithm: str, params: dict, timeout: float = 1800) -> dict:
    """`qgis_process.bin --json run ALG -- K=V …`; returns the parsed JSON (raises on failure)."""
    args = [QGIS_PROCESS, "--json", "run", algorithm, "--"]
    args += [f"{k}={v}" for k, v in params.items() if v is not None]
    out = subprocess.run(args, env=env, capture_output=True, text=True, timeout=timeout)
    text = out.stdout
    start = text.find("{")
    if out.returncode != 0 or start < 0:
        raise RuntimeError(
            f"qgis_process {algorithm} failed (exit {out.returncode}):\n"
            f"{out.stdout[-4000:]}\n{out.stderr[-4000:]}"
        )
    return json.loads(text[start:])


def has_algorithm(env: dict, algorithm: str) -> bool:
    out = subprocess.run(
        [QGIS_PROCESS, "help", algorithm], env=env, capture_output=True, text=True, timeout=300
    )
    return out.returncode == 0


def orthorectify_params(raster: str, dem: str, output: str, crs: str = "EPSG:23700") -> dict:
    """Parameters of `rpcortho:orthorectify` for the demo: the exact DEM, bilinear, defaults otherwise."""
    return {"INPUT": raster, "DEM": dem, "TARGET_CRS": crs, "RESAMPLING": 1, "OUTPUT": output}


def gdalinfo_summary(path: str) -> dict:
    from osgeo import gdal

    info = gdal.Info(path, format="json")
    band = info["bands"][0]
    return {
        "crs": (info.get("coordinateSystem") or {}).get("wkt", "").split('"')[1:2],
        "geotransform": info.get("geoTransform"),
        "size": info.get("size"),
        "overviews": [o["size"] for o in band.get("overviews", [])],
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out_dir")
    ap.add_argument("--pixel-size-um", type=float, default=100.0, help="scan pixel size (µm); 100 → 2300 px")
    ap.add_argument("--scale", type=float, default=10000.0, help="photo scale number S of 1:S")
    args = ap.parse_args(argv)

    from core import report as rp
    from tests.synthetic import frame_scene as sc

    out = os.path.abspath(args.out_dir)
    os.makedirs(out, exist_ok=True)
    t0 = time.time()
    print(f">> building the example scene in {out} (scan {args.pixel_size_um:g} µm, 1:{args.scale:.0f})")
    scene = sc.build_scene(pixel_size_um=args.pixel_size_um, photo_scale=args.scale)
    paths = sc.write_scene(scene, out)
    project = sc.write_project(scene, paths)
    print(
        f"   raw scan {scene.width} × {scene.height} px, {len(scene.gcps)} GCPs, "
        f"{len(scene.check_points)} check points, nominal GSD {scene.gsd_m:.2f} m  ({time.time() - t0:.1f} s)"
    )

    work = tempfile.mkdtemp(prefix="rpc_ortho_demo_")
    try:
        env = qgis_process_env(work)
        vrt = os.path.join(out, "scan.vrt")
        html = os.path.join(out, "report.html")
        js = os.path.join(out, "report.json")
        t1 = time.time()
        print(">> qgis_process run rpcortho:generaterpcvrt")
        res = run_qgis_process(
            env,
            "rpcortho:generaterpcvrt",
            {"PROJECT": project, "OUTPUT": vrt, "OVERWRITE": "true", "REPORT_HTML": html, "REPORT_JSON": js},
        )["results"]
        print(f"   {time.time() - t1:.1f} s; RPC check grid max {res['CHECK_GRID_MAX_PX']:.4f} px")
        ortho = os.path.join(out, "ortho.tif")
        t2 = time.time()
        if has_algorithm(env, "rpcortho:orthorectify"):
            print(">> qgis_process run rpcortho:orthorectify")
            run_qgis_process(
                env, "rpcortho:orthorectify", orthorectify_params(vrt, paths["dem"], ortho, scene.crs)
            )
            how = "rpcortho:orthorectify"
        else:
            from osgeo import gdal

            print(
                ">> rpcortho:orthorectify is not available yet: warping with gdal.Warp -rpc RPC_DEM instead"
            )
            gdal.Warp(
                ortho,
                vrt,
                dstSRS=scene.crs,
                xRes=scene.gsd_m,
                yRes=scene.gsd_m,
                rpc=True,
                transformerOptions=[f"RPC_DEM={paths['dem']}"],
                resampleAlg="bilinear",
                creationOptions=["TILED=YES", "COMPRESS=DEFLATE"],
                dstAlpha=True,
            )
            ds = gdal.Open(ortho, gdal.GA_Update)
            ds.BuildOverviews("AVERAGE", [2, 4, 8])
            ds = None
            how = "gdal.Warp (fallback)"
        print(f"   {time.time() - t2:.1f} s")
    finally:
        shutil.rmtree(work, ignore_errors=True)

    with open(js, encoding="utf-8") as f:
        report = json.load(f)
    meas = sc.measure_ortho_check_points(ortho, scene)
    rp.set_ortho_accuracy(report, meas, f"{meas['count']} check points matched on {os.path.basename(ortho)}")
    svg = os.path.join(out, "report_residuals.svg")
    rp.write_report(report, js, html, svg)
    info = gdalinfo_summary(ortho)

    print()
    print(rp.format_accuracy_table(report))  # titled "Positional accuracy (per-axis RMSE, ASPRS)"
    geo = report.get("geometry") or {}
    if geo:
        print(f"object frame: {geo.get('frame_label') or geo.get('frame')}")
        cost = geo.get("flat_frame_cost")
        if cost:
            print(f"  flat frame's cost: up to {cost['max_m']:.3f} m = {cost['max_gsd']:.2f} GSD")
        refr = geo.get("refraction")
        if refr:
            print(
                f"atmospheric refraction: K {refr['k_urad']:.1f} µrad, {refr['edge_um']:.1f} µm = "
                f"{refr['edge_px']:.3f} px at the image corner, "
                + ("corrected" if refr["applied"] else "not corrected")
            )
    print()
    print(
        f"orthophoto   {ortho}  ({how}; {info['size'][0]} × {info['size'][1]} px, "
        f"CRS {info['crs'][0] if info['crs'] else '?'}, overviews {info['overviews']})"
    )
    print(f"report       {html}")
    print(f"JSON report  {js}")
    print(f"residuals    {svg}")
    print(f"truth ortho  {paths['truth_ortho']}")
    print(f"total {time.time() - t0:.1f} s")
    ok = meas["rms_gsd"] <= 0.5
    print(f"check-point RMS {meas['rms_gsd']:.3f} GSD: {'within' if ok else 'OUTSIDE'} the 0.5 GSD bar")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
