"""One QGIS session driven as a user would (offscreen): the whole add-GCPs-and-regenerate loop.

Camera loaded from the library (the Processing camera.json), fiducials and GCPs placed by
simulated mouse clicks on the scan canvas and on the main map canvas (Web Mercator, the GCPs
in EOV), the dock's buttons pressed, the QGIS tasks waited for; one GCP added by clicks, both
actions pressed again; a cancel pressed while Orthorectify is still checking its inputs.

Truth: tests.synthetic.frame_scene's synthetic photo (fiducial/GCP pixels, ground coordinates, its true camera
at the check points) and GDAL's own RPC transformer reading the written VRT.
"""

from __future__ import annotations

import json
import os
import time

import numpy as np
import pytest
from osgeo import gdal
from pyproj import Transformer
from qgis.core import QgsApplication, QgsCoordinateReferenceSystem, QgsProject, QgsRasterLayer
from qgis.gui import QgsMapToolPan

from tests.qgis.test_docks_support import click_map_point, prepare_canvas, write_scene_files

EOV = "EPSG:23700"
WEB = "EPSG:3857"


def _wait(app, dock, timeout_s=900.0):
    t0 = time.time()
    while dock._task is not None and time.time() - t0 < timeout_s:
        app.processEvents()
        time.sleep(0.01)
    assert dock._task is None, "the task did not finish"


def _read(path):
    with open(path, "rb") as f:
        return f.read()


def _rpc_check_rms_px(vrt, scene):
    """RMS (px) of GDAL's RPC transformer of `vrt` against the scene's true camera at the check points."""
    from core.geodesy import ProjectedFrame

    frame = ProjectedFrame(scene.crs)
    ds = gdal.Open(vrt)
    err = []
    for p in scene.check_points:
        lon, lat, h = frame.to_geodetic(p.x, p.y, p.z)
        tr = gdal.Transformer(ds, None, ["METHOD=RPC", f"RPC_HEIGHT={float(h):.4f}"])
        ok, q = tr.TransformPoint(1, float(lon), float(lat), 0.0)
        assert ok
        err.append(np.hypot(q[0] - p.true_col, q[1] - p.true_row))
    return float(np.sqrt(np.mean(np.square(err))))


def test_a_user_session_fiducials_gcps_generate_orthorectify_add_a_gcp_and_again(
    qgis_app, qgis_iface, qgis_canvas, provider_loaded, make_docks, tmp_path, monkeypatch
):
    from rpc_ortho.ui.gcp_dock import ALG_ORTHO, ALG_RPC

    reg = QgsApplication.processingRegistry()
    if reg.algorithmById(ALG_RPC) is None or reg.algorithmById(ALG_ORTHO) is None:
        pytest.skip("the provider's algorithms are not registered")
    lib = str(tmp_path / "cameras")
    monkeypatch.setenv("RPC_ORTHO_CAMERA_LIBRARY", lib)
    os.makedirs(tmp_path / "photo")
    scene, scan, dem_path = write_scene_files(str(tmp_path / "photo"), n_gcps=7, n_checks=6)
    session, stack, fid, gcp = make_docks()
    gcp.open_reports = False
    errors = []
    for dock in (fid, gcp):
        shown = dock._message

        def record(text, error=False, shown=shown):
            if error:
                errors.append(text)
            shown(text, error)

        monkeypatch.setattr(dock, "_message", record)

    # --- Fiducials dock: open the scan, load the camera file of the Processing algorithm, click the marks
    assert fid.open_scan(scan)
    os.makedirs(lib)
    with open(os.path.join(lib, "RC-10 synthetic.json"), "w", encoding="utf-8") as f:
        json.dump(scene.camera.to_dict(), f)
    fid.refresh_library()
    fid.libraryCombo.setCurrentIndex(fid.libraryCombo.findText("RC-10 synthetic"))
    fid.loadCameraButton.click()
    assert session.camera["focal_mm"] == scene.camera.focal_mm
    assert fid.placeCheck.isChecked()
    for k in scene.camera.fiducials_mm:
        fid.select_mark(k)
        col, row = scene.fiducials_px[k]
        click_map_point(fid.canvas, col, -row, map_units_per_px=0.01)
    assert len(session.fiducials) == 8 and session.interior is not None
    assert session.interior.rms_px < 1.0

    # --- Ground control dock: DEM, CRS; each GCP clicked on the scan, then on the main map
    dem = QgsRasterLayer(dem_path, "dem")
    QgsProject.instance().addMapLayer(dem)
    gcp.demCombo.setLayer(dem)
    gcp.crsWidget.setCrs(QgsCoordinateReferenceSystem(EOV))
    canvas = qgis_canvas
    canvas.setDestinationCrs(QgsCoordinateReferenceSystem(WEB))
    prepare_canvas(canvas)
    pan = QgsMapToolPan(canvas)
    canvas.setMapTool(pan)
    to_web = Transformer.from_crs(EOV, WEB, always_xy=True)

    def click_gcp(p):
        n = len(session.gcps)
        gcp.pickScanButton.setChecked(True)
        click_map_point(gcp.canvas, p.col, -p.row, map_units_per_px=0.01)
        assert canvas.mapTool() is gcp.map_tool  # the scan click armed the map
        click_map_point(canvas, *to_web.transform(p.x, p.y), map_units_per_px=0.01)
        assert canvas.mapTool() is pan  # one ground click, then the user's tool again
        assert len(session.gcps) == n + 1
        g = session.gcps[-1]
        assert abs(g["col"] - p.col) <= 0.01 and abs(g["row"] - p.row) <= 0.01
        assert abs(g["x"] - p.x) < 0.02 and abs(g["y"] - p.y) < 0.02 and g["z_source"] == "dem:dem"

    first, last = scene.gcps[:-1], scene.gcps[-1]
    for p in first:
        click_gcp(p)
    assert session.resection is not None, session.resection_error

    # --- Generate RPC VRT, Orthorectify
    gcp.rpcButton.click()
    _wait(qgis_app, gcp)
    assert "finished" in gcp.saveLabel.text(), gcp.saveLabel.text()
    vrt = gcp.last_results["OUTPUT"]
    assert vrt == os.path.splitext(scan)[0] + ".vrt"
    vrt1, rpc1 = _read(vrt), gdal.Open(vrt).GetMetadata("RPC")
    rms1 = _rpc_check_rms_px(vrt, scene)
    assert rms1 < 0.8, rms1
    gcp.orthoButton.click()
    _wait(qgis_app, gcp)
    assert "finished" in gcp.saveLabel.text(), gcp.saveLabel.text()
    ortho = gcp.last_results["OUTPUT"]
    assert ortho == os.path.splitext(scan)[0] + "_ortho.tif"
    ortho1 = _read(ortho)

    # --- one more GCP by clicks; Generate again: the VRT replaced (previous one kept as .bak)
    click_gcp(last)
    gcp.rpcButton.click()
    _wait(qgis_app, gcp)
    assert "finished" in gcp.saveLabel.text(), gcp.saveLabel.text()
    assert gcp.last_results["OUTPUT"] == vrt
    assert _read(vrt + ".bak") == vrt1 and _read(vrt) != vrt1
    rpc2 = gdal.Open(vrt).GetMetadata("RPC")
    assert rpc2 != rpc1, "the VRT carries the new RPCs"
    assert _rpc_check_rms_px(vrt, scene) < 0.8

    assert errors == [], errors
    # --- Orthorectify pressed and cancelled at once (while it checks its inputs): nothing changes
    gcp.orthoButton.click()
    assert gcp.cancelButton.isEnabled()
    gcp.cancelButton.click()
    _wait(qgis_app, gcp)
    text = gcp.saveLabel.text()
    assert "cancelled: Cancelled: no orthophoto was written" in text and "failed" not in text, text
    assert _read(ortho) == ortho1
    # --- Orthorectify again: replaced, made from the new RPCs (previous one kept as .bak)
    gcp.orthoButton.click()
    _wait(qgis_app, gcp)
    assert "finished" in gcp.saveLabel.text(), gcp.saveLabel.text()
    assert gcp.last_results["OUTPUT"] == ortho
    assert _read(ortho + ".bak") == ortho1 and _read(ortho) != ortho1

    folder = os.path.dirname(scan)
    assert not [n for n in os.listdir(folder) if ".part" in n or n.startswith(".")], os.listdir(folder)
    sources = [lyr.source() for lyr in QgsProject.instance().mapLayers().values()]
    assert sources.count(vrt) == 1 and sources.count(ortho) == 1, sources
    assert errors == [], errors
    QgsProject.instance().removeAllMapLayers()
