"""The Ground control dock on a satellite scene (a raster with RPCs, no fiducials, no camera):
open it, pick 6 GCPs (scan and map, guided through the current RPC), watch the residuals of the
RPC as given and after refinement, Refine RPC, Orthorectify.  Scene: tests/synthetic/satellite.py
(vendor RPC of the push-broom model, 1200 × 800 px, a known shift of (3.0, 2.1) px)."""

from __future__ import annotations

import json
import os
import time

import numpy as np
from osgeo import gdal
from qgis.core import QgsCoordinateReferenceSystem, QgsProject, QgsRasterLayer

from core.geodesy import transformer
from tests.qgis.test_docks_support import close_docks
from tests.synthetic.satellite import measured_gcps, true_bias, vendor_rpc, write_flat_dem, write_rpc_raster

W, H = 1200, 800
UTM = "EPSG:32634"


def _wait(app, dock, timeout_s=180.0):
    t0 = time.time()
    while dock._task is not None and time.time() - t0 < timeout_s:
        app.processEvents()
        time.sleep(0.01)
    assert dock._task is None, "the task did not finish"


def test_rpc_scene_six_gcps_refine_orthorectify(
    qgis_app, qgis_iface, qgis_new_project, provider_loaded, tmp_path
):
    from rpc_ortho.ui import create_docks
    from rpc_ortho.ui.gcp_dock import ALG_ORTHO, ALG_REFINE

    rpc = vendor_rpc(W, H)
    scan = write_rpc_raster(str(tmp_path / "scene.tif"), rpc, texture=True)
    dem_path = write_flat_dem(str(tmp_path / "dem.tif"), rpc, 500.0, UTM)
    rng = np.random.default_rng(5)
    corr = true_bias("shift", W, H)
    lon, lat, _h, col, row = measured_gcps(rpc, corr, 6, rng, noise_px=0.3)
    h = np.full(6, 500.0)  # on the flat DEM: the true ground points at 500 m
    lon, lat = rpc.pixel_to_ground(*corr.invert(col, row), h)
    x, y = transformer("EPSG:4326", UTM).transform(lon, lat)

    session, stack, fid, gcp = create_docks(qgis_iface)
    gcp.open_reports = False
    try:
        fid.open_scan(scan)
        assert session.rpc_active and session.rpc is not None  # no fiducials, no camera needed
        assert gcp.refineButton.isVisibleTo(gcp) and not gcp.rpcButton.isVisibleTo(gcp)
        dem = QgsRasterLayer(dem_path, "dem")
        QgsProject.instance().addMapLayer(dem)
        gcp.demCombo.setLayer(dem)
        gcp.crsWidget.setCrs(QgsCoordinateReferenceSystem(UTM))
        gcp.heightsCombo.setCurrentIndex(gcp.heightsCombo.findData("ellipsoidal"))  # the DEM's are
        for i in range(6):
            if i == 0:  # scan first, then map
                gid = gcp.place_on_scan(col[i], row[i])
                gcp.place_on_ground(x[i], y[i])
            else:  # map first: guided picking predicts the scan position through the RPC
                gid = gcp.place_on_ground(x[i], y[i])
                pred = gcp._predicted_pixel
                assert pred is not None
                # after the first GCP the shift is already estimated: the prediction is within noise
                assert np.hypot(pred[0] - col[i], pred[1] - row[i]) < 2.0, (i, pred, col[i], row[i])
                gcp.place_on_scan(col[i], row[i])
            assert session.gcp(gid)["z"] == 500.0  # Z from the DEM
        live = session.rpc_live
        assert live is not None and live.result is not None
        vendor_rms = np.sqrt(np.mean([v.length_px**2 for v in live.vendor.values()]))
        assert 3.0 < vendor_rms < 4.5  # the shift (3.0, 2.1) px before refinement
        assert live.result.fit_rms_after_px < 0.8
        text = gcp.rmsLabel.text()
        assert "RPC as given: RMS" in text and "refined (shift)" in text and "leave-one-out" in text
        # on the scan: the RPC as given (grey) and the refined residual (red) at every GCP
        bands = gcp.canvas._items.get("residuals", [])
        assert len(bands) == 12
        assert sum(b.strokeColor().name() == "#969696" for b in bands) == 6
        # the table shows the refined residuals
        r = gcp.residual_records()
        assert max(v.length_px for v in r.values()) < 1.2

        assert gcp.run_algorithm(ALG_REFINE)
        csv = gcp._temp_csv
        assert csv and os.path.exists(csv)  # the session's GCPs for the algorithm
        _wait(qgis_app, gcp)
        assert not os.path.exists(csv) and gcp._temp_csv is None  # removed when the task ends
        vrt = gcp.last_results.get("OUTPUT")
        assert vrt == os.path.join(str(tmp_path), "scene_refined.vrt") and os.path.exists(vrt), (
            gcp.saveLabel.text()
        )
        doc = json.load(open(gcp.last_results["REPORT_JSON"]))
        est = (
            doc["refinement"]["correction"]["col"]["shift_px"],
            doc["refinement"]["correction"]["row"]["shift_px"],
        )
        assert abs(est[0] - 3.0) < 0.5 and abs(est[1] - 2.1) < 0.5
        assert doc["refinement"]["n_fit"] == 6 and doc["refined_rpc"]["gdal_max_px"] <= 1e-3
        assert gcp.rpc_raster() == vrt
        # pressing Refine again replaces the dock's own output (kept as .bak), no refusal
        assert gcp.run_algorithm(ALG_REFINE)
        _wait(qgis_app, gcp)
        assert gcp.last_results.get("OUTPUT") == vrt, gcp.saveLabel.text()

        assert gcp.run_algorithm(ALG_ORTHO)
        _wait(qgis_app, gcp)
        ortho = gcp.last_results.get("OUTPUT")
        assert ortho == os.path.join(str(tmp_path), "scene_ortho.tif") and os.path.exists(ortho), (
            gcp.saveLabel.text()
        )
        ds = gdal.Open(ortho)
        assert ds.GetRasterBand(1).ReadAsArray().max() > 0
        ds = None
        # the project beside the scene keeps the GCPs and the refinement choices
        proj = json.load(open(session.project_path))
        assert len(proj["gcps"]) == 6
    finally:
        close_docks(fid, gcp)
        QgsProject.instance().removeAllMapLayers()


def test_session_on_an_rpc_scene_live_residuals_and_unused_gcps(qgis_app, tmp_path):
    """The session alone: the RPC's residuals from the first GCP, the refinement from enough GCPs,
    a GCP outside the image named as not used; a frame scan (no RPC) stays a frame scan."""
    from rpc_ortho.ui.session import OrientationSession

    rpc = vendor_rpc(W, H)
    scan = write_rpc_raster(str(tmp_path / "scene.tif"), rpc)
    rng = np.random.default_rng(9)
    corr = true_bias("shift_drift", W, H)
    lon, lat, h, col, row = measured_gcps(rpc, corr, 8, rng)
    x, y = transformer("EPSG:4326", UTM).transform(lon, lat)
    s = OrientationSession()
    s.autosave_enabled = False
    s.open_scan(scan, W, H, default_crs=UTM)
    assert s.rpc_active
    s.autosave_enabled = False
    s.rpc_heights, s.refine_model = "ellipsoidal", "shift_drift"
    s.insert_gcp({"id": "A", "col": col[0], "row": row[0], "x": x[0], "y": y[0], "z": h[0]})
    assert s.rpc_live.result is None and "RPC as given: RMS" in s.rpc_live.text  # 1 GCP: drift needs 2
    assert "not refined" in s.rpc_live.text and s.rpc_live.vendor["A"].length_px > 2.0
    for i in range(1, 8):
        s.insert_gcp({"id": f"G{i}", "col": col[i], "row": row[i], "x": x[i], "y": y[i], "z": h[i]})
    s.insert_gcp({"id": "OUT", "col": W + 30.0, "row": 10.0, "x": x[0], "y": y[0], "z": h[0]})
    live = s.rpc_live
    assert live.result is not None and live.result.n_fit == 8 and live.result.n_excluded == 1
    assert "not used (outside the image or the RPC's validity box): OUT" in live.text
    assert max(v.length_px for k, v in live.residuals.items() if k != "OUT") < 1.5
    # the prediction for a ground point goes through the refined model
    pred = s.predict_gcp_pixel(x[3], y[3], h[3])
    assert np.hypot(pred[0] - col[3], pred[1] - row[3]) < 1.5
    plain = str(tmp_path / "frame.tif")
    gdal.GetDriverByName("GTiff").Create(plain, 100, 100, 1, gdal.GDT_Byte)
    s.open_scan(plain, 100, 100)
    assert not s.rpc_active and s.rpc is None and s.rpc_live is None
