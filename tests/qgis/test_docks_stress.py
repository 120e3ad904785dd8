"""The Ground control dock's two actions many times in one QGIS session, and a dock closed while
its task runs.

The dock runs the provider's algorithms as QgsProcessingAlgRunnerTasks: prepareAlgorithm in the
main thread, processAlgorithm in a worker thread, while the main thread keeps turning the event
loop (here: `_wait`, like QGIS's own loop). What the two threads share must be thread-safe and
must outlive the task."""

from __future__ import annotations

import gc
import hashlib
import os
import time

import pytest
from osgeo import gdal
from qgis.core import QgsApplication, QgsProject

from tests.qgis.test_docks_support import close_docks, docks_on_scene, write_gcp_csv

ROUNDS = 20


def _turn(app, until, timeout_s=300.0):
    t0 = time.time()
    while not until() and time.time() - t0 < timeout_s:
        app.processEvents()
        time.sleep(0.002)
    return until()


def _wait(app, dock):
    assert _turn(app, lambda: dock._task is None), "the task did not finish"


def _tasks_done(app):
    """Until the task manager has no task left (finished tasks are deleted with deleteLater)."""
    return _turn(app, lambda: QgsApplication.taskManager().count() == 0)


def _docks_on_scene(qgis_iface, folder):
    """Docks with a small synthetic scene (460 × 460 px scan), its camera, marks, DEM and GCPs."""
    reg = QgsApplication.processingRegistry()
    if any(reg.algorithmById(a) is None for a in ("rpcortho:generaterpcvrt", "rpcortho:orthorectify")):
        pytest.skip("the rpcortho algorithms are not registered")
    scene, scan, _session, _stack, fid, gcp = docks_on_scene(qgis_iface, folder, pixel_size_um=500.0)
    assert gcp.import_points(write_gcp_csv(os.path.join(folder, "gcps.csv"), scene)) == len(scene.gcps)
    return fid, gcp, scan


def _pixels_md5(path):
    ds = gdal.Open(path)
    data = ds.ReadRaster()
    gt = ds.GetGeoTransform()
    ds = None
    return hashlib.md5(data).hexdigest(), gt


def test_dock_actions_many_times_in_one_session(
    qgis_app, qgis_iface, qgis_new_project, provider_loaded, tmp_path
):
    """Generate RPC VRT then Orthorectify, ROUNDS times: every round succeeds, the orthophoto is
    the same pixels every time, and no task is left behind."""
    from rpc_ortho.ui.gcp_dock import ALG_ORTHO, ALG_RPC

    fid, gcp, scan = _docks_on_scene(qgis_iface, str(tmp_path))
    try:
        first = None
        for i in range(ROUNDS):
            assert gcp.run_algorithm(ALG_RPC), gcp.saveLabel.text()
            _wait(qgis_app, gcp)
            vrt = gcp.last_results.get("OUTPUT")
            assert vrt and os.path.exists(vrt), f"round {i}: {gcp.saveLabel.text()}"
            assert gcp.run_algorithm(ALG_ORTHO), gcp.saveLabel.text()
            _wait(qgis_app, gcp)
            ortho = gcp.last_results.get("OUTPUT")
            assert ortho == os.path.splitext(scan)[0] + "_ortho.tif", f"round {i}: {gcp.saveLabel.text()}"
            got = _pixels_md5(ortho)
            first = first or got
            assert got == first, f"round {i}: a different orthophoto"
        assert _tasks_done(qgis_app)
    finally:
        close_docks(fid, gcp)
        QgsProject.instance().removeAllMapLayers()


def test_closing_the_docks_while_orthorectify_runs(
    qgis_app, qgis_iface, qgis_new_project, provider_loaded, tmp_path
):
    """The docks are closed (as by unloading the plugin) right after Orthorectify was pressed and
    their Python objects are collected: the task must still have a live context and feedback
    (it crashed QGIS when they were the dock's), ends cancelled, and writes no orthophoto."""
    from rpc_ortho.ui.gcp_dock import ALG_ORTHO, ALG_RPC

    fid, gcp, scan = _docks_on_scene(qgis_iface, str(tmp_path))
    ortho = os.path.splitext(scan)[0] + "_ortho.tif"
    try:
        assert gcp.run_algorithm(ALG_RPC), gcp.saveLabel.text()
        _wait(qgis_app, gcp)
        assert gcp.run_algorithm(ALG_ORTHO), gcp.saveLabel.text()
    finally:
        close_docks(fid, gcp)
    del fid, gcp
    gc.collect()
    assert _tasks_done(qgis_app), "the task did not end"
    gc.collect()
    assert not os.path.exists(ortho), "a cancelled Orthorectify wrote the orthophoto"
    QgsProject.instance().removeAllMapLayers()


def test_raster_layers_are_resolved_in_the_main_thread_only(
    qgis_app, qgis_iface, qgis_new_project, provider_loaded, tmp_path, monkeypatch
):
    """The cause the fix removes, asserted directly (the crash itself is intermittent): every
    `parameterAsRasterLayer` of a dock action runs in the main thread, where the project's
    layers live. On 2030606 Generate RPC VRT and Orthorectify resolved INPUT/RAW and DEM in the
    task's worker thread, handing it the project's own QgsRasterLayer objects."""
    import threading

    from qgis.core import QgsProcessingAlgorithm
    from rpc_ortho.ui.gcp_dock import ALG_ORTHO, ALG_RPC

    calls = []
    original = QgsProcessingAlgorithm.parameterAsRasterLayer

    def recording(self, parameters, name, context):
        calls.append((self.name(), name, threading.current_thread() is threading.main_thread()))
        return original(self, parameters, name, context)

    monkeypatch.setattr(QgsProcessingAlgorithm, "parameterAsRasterLayer", recording)
    fid, gcp, scan = _docks_on_scene(qgis_iface, str(tmp_path))
    try:
        for alg in (ALG_RPC, ALG_ORTHO):
            assert gcp.run_algorithm(alg), gcp.saveLabel.text()
            _wait(qgis_app, gcp)
            assert gcp.last_results.get("OUTPUT"), gcp.saveLabel.text()
        assert _tasks_done(qgis_app)
    finally:
        close_docks(fid, gcp)
        QgsProject.instance().removeAllMapLayers()
    names = {(a, p) for a, p, _ in calls}
    assert ("orthorectify", "INPUT") in names and ("orthorectify", "DEM") in names, calls
    assert [c for c in calls if not c[2]] == [], calls
