"""The Ground control dock's action buttons run the provider's algorithms as tasks and add the results."""

from __future__ import annotations

import os
import time

import pytest
from osgeo import gdal
from qgis.core import QgsApplication, QgsProject

from tests.qgis.test_docks_support import close_docks, docks_on_scene, write_gcp_csv


def _wait(app, dock, timeout_s=180.0):
    t0 = time.time()
    while dock._task is not None and time.time() - t0 < timeout_s:
        app.processEvents()
        time.sleep(0.01)
    assert dock._task is None, "the task did not finish"


def test_generate_rpc_vrt_and_orthorectify_from_the_dock(
    qgis_app, qgis_iface, qgis_new_project, provider_loaded, tmp_path
):
    from rpc_ortho.ui.gcp_dock import ALG_ORTHO, ALG_RPC

    if QgsApplication.processingRegistry().algorithmById(ALG_RPC) is None:
        pytest.skip("rpcortho:generaterpcvrt is not registered yet")
    scene, scan, session, stack, fid, gcp = docks_on_scene(qgis_iface, str(tmp_path))
    try:
        csv = write_gcp_csv(os.path.join(str(tmp_path), "gcps.csv"), scene)
        assert gcp.import_points(csv) == len(scene.gcps)
        assert session.resection is not None

        assert gcp.run_algorithm(ALG_ORTHO) is False  # no RPC raster yet: a message, no task
        assert "RPC VRT first" in gcp.saveLabel.text()

        assert gcp.run_algorithm(ALG_RPC)
        assert gcp.cancelButton.isEnabled()
        _wait(qgis_app, gcp)
        vrt = gcp.last_results.get("OUTPUT")
        assert vrt and os.path.exists(vrt), gcp.saveLabel.text()
        ds = gdal.Open(vrt)
        assert ds.GetMetadata("RPC"), "the VRT carries RPCs"
        ds = None
        names = {lyr.source() for lyr in QgsProject.instance().mapLayers().values()}
        assert vrt in names

        if QgsApplication.processingRegistry().algorithmById(ALG_ORTHO) is None:
            return
        assert gcp.run_algorithm(ALG_ORTHO)
        _wait(qgis_app, gcp)
        ortho = gcp.last_results.get("OUTPUT")
        assert ortho and os.path.exists(ortho), gcp.saveLabel.text()
        assert ortho == os.path.splitext(scan)[0] + "_ortho.tif"
        names = {lyr.source() for lyr in QgsProject.instance().mapLayers().values()}
        assert ortho in names
    finally:
        close_docks(fid, gcp)
        QgsProject.instance().removeAllMapLayers()
