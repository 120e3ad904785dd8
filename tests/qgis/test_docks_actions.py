"""The Ground control dock's action buttons run the provider's algorithms as tasks and add the results."""

from __future__ import annotations

import os
import time

import pytest
from osgeo import gdal
from qgis.core import QgsApplication, QgsCoordinateReferenceSystem, QgsProject, QgsRasterLayer

from tests.qgis.test_docks_support import camera_state, close_docks, write_gcp_csv, write_scene_files


def _wait(app, dock, timeout_s=180.0):
    t0 = time.time()
    while dock._task is not None and time.time() - t0 < timeout_s:
        app.processEvents()
        time.sleep(0.01)
    assert dock._task is None, "the task did not finish"


def test_generate_rpc_vrt_and_orthorectify_from_the_dock(
    qgis_app, qgis_iface, qgis_new_project, provider_loaded, tmp_path
):
    from rpc_ortho.ui import create_docks
    from rpc_ortho.ui.gcp_dock import ALG_ORTHO, ALG_RPC

    if QgsApplication.processingRegistry().algorithmById(ALG_RPC) is None:
        pytest.skip("rpcortho:generaterpcvrt is not registered yet")
    scene, scan, dem_path = write_scene_files(str(tmp_path))
    session, stack, fid, gcp = create_docks(qgis_iface)
    gcp.open_reports = False
    try:
        fid.open_scan(scan)
        fid._camera_edit("camera", lambda s: s.__setitem__("camera", camera_state(scene)))
        fid._camera_edit(
            "marks", lambda s: s.__setitem__("fiducials", {k: list(v) for k, v in scene.fiducials_px.items()})
        )
        dem = QgsRasterLayer(dem_path, "dem")
        QgsProject.instance().addMapLayer(dem)
        gcp.demCombo.setLayer(dem)
        gcp.crsWidget.setCrs(QgsCoordinateReferenceSystem(scene.crs))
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
