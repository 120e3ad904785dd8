"""`qgis_process` (Debian 12: /usr/bin/qgis_process.bin) runs both algorithms from a shell.

The plugin is found through QGIS_PLUGINPATH (a folder with an `rpc_ortho` symlink to
the checkout) and enabled in a temporary profile (QGIS_CUSTOM_CONFIG_PATH, 3.22 has no
--profile option) — the same set-up `make demo` uses (scripts/demo.py).
"""

from __future__ import annotations

import json
import os
import subprocess

import pytest
from osgeo import gdal

from scripts.demo import QGIS_PROCESS, has_algorithm, orthorectify_params, qgis_process_env, run_qgis_process
from tests.synthetic import frame_scene as sc

pytestmark = pytest.mark.skipif(not os.path.exists(QGIS_PROCESS), reason="qgis_process.bin is not installed")


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    return qgis_process_env(str(tmp_path_factory.mktemp("qgis_process")))


@pytest.fixture(scope="module")
def scene_files(write_scene_project, tmp_path_factory):
    return write_scene_project(str(tmp_path_factory.mktemp("qp_scene")), pixel_size_um=250.0)


def test_plugin_enabled_in_temporary_profile(env):
    out = subprocess.run([QGIS_PROCESS, "plugins"], env=env, capture_output=True, text=True, timeout=300)
    assert "* rpc_ortho" in out.stdout, out.stdout
    listing = subprocess.run([QGIS_PROCESS, "list"], env=env, capture_output=True, text=True, timeout=300)
    assert "rpcortho:generaterpcvrt" in listing.stdout
    # enabled in the temporary profile, not in the user's
    ini = os.path.join(env["QGIS_CUSTOM_CONFIG_PATH"], "profiles", "default", "QGIS", "QGIS3.ini")
    with open(ini, encoding="utf-8") as f:
        assert "rpc_ortho=true" in f.read()


def test_generate_then_orthorectify_from_a_shell(env, scene_files, tmp_path):
    scene, paths = scene_files
    vrt = str(tmp_path / "scan.vrt")
    html = str(tmp_path / "report.html")
    res = run_qgis_process(
        env,
        "rpcortho:generaterpcvrt",
        {"PROJECT": paths["project"], "OUTPUT": vrt, "REPORT_HTML": html},
    )["results"]
    assert os.path.exists(vrt) and os.path.exists(html)
    assert res["OUTPUT"] == vrt
    assert gdal.Open(vrt).GetMetadata("RPC")["SAMP_OFF"]
    assert 0 < res["RIGOROUS_RMS_M"] < 3 * scene.gsd_m
    if not has_algorithm(env, "rpcortho:orthorectify"):
        pytest.fail("rpcortho:orthorectify is not registered")
    ortho = str(tmp_path / "ortho.tif")
    out = run_qgis_process(env, "rpcortho:orthorectify", orthorectify_params(vrt, paths["dem"], ortho))
    assert os.path.exists(ortho), json.dumps(out)[:2000]
    ds = gdal.Open(ortho)
    assert ds.GetSpatialRef() is not None and ds.GetSpatialRef().GetName() == "HD72 / EOV"
    meas = sc.measure_ortho_check_points(ortho, scene)
    assert meas["count"] >= 15
    assert meas["rms_gsd"] <= 0.5, meas


def test_bad_input_exits_with_the_message(env, tmp_path):
    args = [QGIS_PROCESS, "run", "rpcortho:generaterpcvrt", "--", "OUTPUT=" + str(tmp_path / "x.vrt")]
    out = subprocess.run(args, env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode != 0
    assert "orientation project" in out.stdout + out.stderr
