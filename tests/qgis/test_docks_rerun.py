"""The Ground control dock's actions pressed again (the add-GCPs-and-regenerate loop): the dock's own
outputs of this project are replaced with the previous version kept as .bak, any other file never,
and a failure says what failed."""

from __future__ import annotations

import os
import stat
import time

import pytest
from osgeo import gdal
from qgis.core import QgsApplication, QgsProject

from tests.qgis.test_docks_support import close_docks, docks_on_scene


def _wait(app, dock, timeout_s=300.0):
    t0 = time.time()
    while dock._task is not None and time.time() - t0 < timeout_s:
        app.processEvents()
        time.sleep(0.01)
    assert dock._task is None, "the task did not finish"


def _csv(path, gcps):
    with open(path, "w") as f:
        f.write("id,col,row,x,y,z,check\n")
        for p in gcps:
            f.write(f"{p.id},{p.col},{p.row},{p.x},{p.y},{p.z},0\n")
    return path


def _read(path):
    with open(path, "rb") as f:
        return f.read()


def _run(app, gcp, alg_id):
    assert gcp.run_algorithm(alg_id), gcp.saveLabel.text()
    _wait(app, gcp)
    out = gcp.last_results.get("OUTPUT")
    assert out and os.path.exists(out), gcp.saveLabel.text()
    assert "finished" in gcp.saveLabel.text(), gcp.saveLabel.text()
    return out


@pytest.fixture
def dock_scene(qgis_app, qgis_iface, qgis_new_project, provider_loaded, tmp_path):
    from rpc_ortho.ui.gcp_dock import ALG_ORTHO, ALG_RPC

    reg = QgsApplication.processingRegistry()
    if reg.algorithmById(ALG_RPC) is None or reg.algorithmById(ALG_ORTHO) is None:
        pytest.skip("the provider's algorithms are not registered")
    scene, scan, session, stack, fid, gcp = docks_on_scene(qgis_iface, str(tmp_path))
    yield scene, scan, session, gcp
    close_docks(fid, gcp)
    QgsProject.instance().removeAllMapLayers()


def test_generate_and_orthorectify_twice_replace_the_docks_own_outputs(qgis_app, dock_scene, tmp_path):
    from rpc_ortho.ui.gcp_dock import ALG_ORTHO, ALG_RPC

    scene, scan, session, gcp = dock_scene
    assert gcp.import_points(_csv(str(tmp_path / "first.csv"), scene.gcps[:-1])) == len(scene.gcps) - 1
    vrt = _run(qgis_app, gcp, ALG_RPC)
    assert vrt == os.path.splitext(scan)[0] + ".vrt"
    ortho = _run(qgis_app, gcp, ALG_ORTHO)
    assert ortho == os.path.splitext(scan)[0] + "_ortho.tif"
    vrt1, ortho1 = _read(vrt), _read(ortho)
    rpc1 = gdal.Open(vrt).GetMetadata("RPC")

    # add a GCP, generate again, orthorectify again: both replaced, the previous ones kept as .bak
    assert gcp.import_points(_csv(str(tmp_path / "more.csv"), scene.gcps[-1:])) == 1
    assert _run(qgis_app, gcp, ALG_RPC) == vrt
    assert _read(vrt + ".bak") == vrt1
    assert gdal.Open(vrt).GetMetadata("RPC") != rpc1, "the VRT carries the new RPCs"
    assert _read(vrt) != vrt1
    assert _run(qgis_app, gcp, ALG_ORTHO) == ortho
    assert _read(ortho + ".bak") == ortho1
    assert _read(ortho) != ortho1, "the orthophoto was made from the new RPCs"
    sources = [lyr.source() for lyr in QgsProject.instance().mapLayers().values()]
    assert sources.count(vrt) == 1 and sources.count(ortho) == 1, sources  # reloaded, not duplicated


def test_files_not_made_by_the_dock_are_never_replaced(qgis_app, dock_scene, tmp_path):
    from rpc_ortho.ui.gcp_dock import ALG_ORTHO, ALG_RPC

    scene, scan, session, gcp = dock_scene
    assert gcp.import_points(_csv(str(tmp_path / "g.csv"), scene.gcps)) == len(scene.gcps)
    vrt = os.path.splitext(scan)[0] + ".vrt"
    ortho = os.path.splitext(scan)[0] + "_ortho.tif"
    # someone else's VRT (no RPCORTHO_PROJECT naming this project): refused, untouched
    gdal.Translate(vrt, scan, format="VRT")
    theirs = _read(vrt)
    assert gcp.run_algorithm(ALG_RPC) is False
    assert "was not written by RPC Ortho for this project" in gcp.saveLabel.text()
    assert _read(vrt) == theirs and not os.path.exists(vrt + ".bak")
    os.remove(vrt)
    _run(qgis_app, gcp, ALG_RPC)
    with open(ortho, "wb") as f:
        f.write(b"someone else's orthophoto")
    assert gcp.run_algorithm(ALG_ORTHO) is False
    assert "was not written by RPC Ortho for this project" in gcp.saveLabel.text()
    assert _read(ortho) == b"someone else's orthophoto"
    os.remove(ortho)
    # a failure says what failed: our own orthophoto made read-only is not replaced
    _run(qgis_app, gcp, ALG_ORTHO)
    os.chmod(ortho, stat.S_IRUSR)
    before = _read(ortho)
    assert gcp.run_algorithm(ALG_ORTHO)
    _wait(qgis_app, gcp)
    msg = gcp.saveLabel.text()
    assert "failed" in msg and "exists and is read-only" in msg, msg
    assert _read(ortho) == before


def test_gcp_export_never_replaces_the_scan_project_or_dem(qgis_app, dock_scene, tmp_path):
    scene, scan, session, gcp = dock_scene
    assert gcp.import_points(_csv(str(tmp_path / "g.csv"), scene.gcps)) == len(scene.gcps)
    session.autosave()
    dem = gcp.dem_layer().source()
    for victim in (scan, session.project_path, dem, os.path.join(os.path.dirname(scan), ".", "scan.tif")):
        before = _read(victim)
        assert gcp.export_points(victim) == ""
        assert "is the same file as the" in gcp.saveLabel.text(), gcp.saveLabel.text()
        assert _read(victim) == before
    out = str(tmp_path / "gcps.points")
    assert gcp.export_points(out) == out and os.path.exists(out)
