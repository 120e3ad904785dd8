"""`qgis_process` (Debian 12: /usr/bin/qgis_process.bin) runs the batch algorithms from a shell:
Batch RPC VRTs on a small synthetic block with a broken row, Orthorectify on each VRT, then
Mosaic orthophotos (INPUTS repeated, as qgis_process takes a list). Set-up as in
test_qgis_process.py (scripts/demo.py: a temporary profile with the plugin enabled)."""

from __future__ import annotations

import json
import os
import subprocess

import pytest
from osgeo import gdal

from core.rpc import io as rpc_io
from scripts.demo import QGIS_PROCESS, qgis_process_env, run_qgis_process
from tests.synthetic import block as bk

pytestmark = pytest.mark.skipif(not os.path.exists(QGIS_PROCESS), reason="qgis_process.bin is not installed")


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    return qgis_process_env(str(tmp_path_factory.mktemp("qgis_process_batch")))


def test_batch_rpc_orthorectify_and_mosaic_from_a_shell(env, tmp_path):
    photos = bk.build_block(1, 3)
    files = bk.write_block(photos, str(tmp_path / "block"))
    with open(files["table"], "a", encoding="utf-8") as f:
        f.write("photos/p09.tif,575000,5262000,1700,0,0,0,,,,hpr\n")  # unknown convention
    out = tmp_path / "vrts"
    res = run_qgis_process(
        env,
        "rpcortho:batchrpc",
        {
            "TABLE": files["table"],
            "CAMERA": files["camera"],
            "CRS": bk.CRS,
            "ANGLES": 0,
            "HEIGHTS": 0,
            "FRAME": 1,  # the projected frame of the truth (the block is Cartesian UTM)
            "PIXEL_SIZE_UM": bk.PIXEL_UM,
            "HEIGHT_MIN": bk.TERRAIN_M[0],
            "HEIGHT_MAX": bk.TERRAIN_M[1],
            "OUTPUT_FOLDER": str(out),
        },
    )["results"]
    assert res["SUCCEEDED"] == 3 and res["FAILED"] == 1
    vrts = sorted(str(out / f"p0{i}.vrt") for i in (1, 2, 3))
    assert sorted(res["VRTS"]) == vrts
    for vrt, p in zip(vrts, photos):
        # refraction on (the default): the RPC vs the vacuum truth differs by refraction only (< 0.1 px)
        assert rpc_io.verify_with_gdal(vrt, p, bk.TERRAIN_M, n_points=200, inverse=False)["max_px"] < 0.1
    report = os.path.splitext(files["table"])[0] + "_batch_report.json"
    assert res["REPORT_JSON"] == report
    doc = json.load(open(report, encoding="utf-8"))
    (f,) = doc["failures"]
    assert (f["line"], f["photo"], f["field"]) == (5, "photos/p09.tif", "convention")
    assert "unknown angle convention 'hpr'" in f["reason"]
    dem = bk.write_dem(str(tmp_path / "dem.tif"), photos)
    orthos = []
    for vrt in vrts:
        o = vrt[:-4] + "_ortho.tif"
        run_qgis_process(
            env,
            "rpcortho:orthorectify",
            {"INPUT": vrt, "DEM": dem, "TARGET_CRS": bk.CRS, "RESOLUTION": 4.0, "OUTPUT": o},
        )
        orthos.append(o)
    mosaic = str(tmp_path / "mosaic.vrt")
    args = [QGIS_PROCESS, "--json", "run", "rpcortho:mosaicorthophotos", "--"]
    args += [f"INPUTS={o}" for o in orthos] + [f"OUTPUT={mosaic}"]
    run = subprocess.run(args, env=env, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    m = json.loads(run.stdout[run.stdout.find("{") :])["results"]
    assert m["OUTPUT"] == mosaic and m["COUNT"] == 3
    ds = gdal.Open(mosaic)
    assert ds is not None and ds.RasterCount == gdal.Open(orthos[0]).RasterCount
