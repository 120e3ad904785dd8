"""Orthorectify fills the accuracy report's orthophoto row (processing.run on the synthetic
scene of tests/synthetic/frame_scene.py): Generate RPC VRT writes the VRT and its report, Orthorectify finds
the project through the VRT's RPCORTHO_PROJECT, places each check point's measured scan pixel
through the RPC and the DEM, and updates the JSON and the HTML.  The truth is independent of
GDAL's RPC_DEM transformer: the RPC's own inverse iterated on the DEM (bilinear on the cell
centres, as GDAL interpolates it)."""

from __future__ import annotations

import json
import math
import os
import re

import numpy as np
import pyproj
import pytest

from core.project import document as pj
from core.rpc import io as rpc_io
from tests.core.test_dem_heights import _bilinear


@pytest.fixture(scope="module")
def files(write_scene_project, tmp_path_factory):
    return write_scene_project(str(tmp_path_factory.mktemp("ortho_report")), pixel_size_um=200.0)


def independent(vrt, dem, project):
    rpc = rpc_io.read_rpc(vrt)
    checks = [g for g in project.gcps if g.check and g.enabled]
    col = np.array([g.col for g in checks])
    row = np.array([g.row for g in checks])
    h = np.full(len(checks), rpc.height_off)
    for _ in range(100):
        lon, lat = rpc.pixel_to_ground(col, row, h)
        h_new = _bilinear(dem, lon, lat)
        if np.max(np.abs(h_new - h)) < 1e-7:
            break
        h = h_new
    x, y = pyproj.Transformer.from_crs("EPSG:4326", project.object_crs, always_xy=True).transform(lon, lat)
    return checks, np.asarray(x) - [g.x for g in checks], np.asarray(y) - [g.y for g in checks]


def test_orthorectify_updates_the_report_with_the_orthophoto_row(provider_loaded, files):
    import processing

    scene, paths = files
    gen = processing.run("rpcortho:generaterpcvrt", {"PROJECT": paths["project"], "OUTPUT": ""})
    vrt, report_json = gen["OUTPUT"], gen["REPORT_JSON"]
    with open(report_json, encoding="utf-8") as f:
        before = json.load(f)
    assert before["accuracy"]["ortho"] is None
    out = os.path.join(os.path.dirname(vrt), "ortho_row.tif")
    res = processing.run(
        "rpcortho:orthorectify",
        {"INPUT": vrt, "DEM": paths["dem"], "TARGET_CRS": scene.crs, "OUTPUT": out, "OVERVIEWS": False},
    )
    assert res["REPORT_JSON"] == report_json
    assert res["REPORT_HTML"] == gen["REPORT_HTML"]
    project = pj.load(paths["project"])
    checks, dx, dy = independent(vrt, paths["dem"], project)
    assert res["ORTHO_CHECK_POINTS"] == len(checks) > 0
    rx, ry = math.sqrt(np.mean(dx**2)), math.sqrt(np.mean(dy**2))
    assert res["ORTHO_RMS_M"] == pytest.approx(math.hypot(rx, ry), abs=0.002)
    with open(report_json, encoding="utf-8") as f:
        after = json.load(f)
    row = after["accuracy"]["ortho"]
    assert row["count"] == len(checks)
    assert row["rmse_x_m"] == pytest.approx(rx, abs=0.002)
    assert row["rmse_y_m"] == pytest.approx(ry, abs=0.002)
    assert row["accuracy_r95_m"] == pytest.approx(1.7308 * math.hypot(rx, ry), abs=0.004)
    by_id = {c["id"]: c for c in after["check_points"]}
    for g, a, b in zip(checks, dx, dy):
        assert by_id[g.id]["ortho_dx_m"] == pytest.approx(-a, abs=0.002)  # surveyed − ortho
        assert by_id[g.id]["ortho_dy_m"] == pytest.approx(-b, abs=0.002)
    assert after["orthophoto"]["path"] == out and after["orthophoto"]["height_mode"] == "consistent"
    # the rest of the report is kept
    assert after["accuracy"]["rigorous"] == before["accuracy"]["rigorous"]
    html = os.path.splitext(report_json)[0][: -len("_report")] + "_report.html"
    with open(html, encoding="utf-8") as f:
        cells = dict(re.findall(r'data-key="([^"]+)">([^<]*)<', f.read()))
    assert float(cells["accuracy.ortho.rms_m"]) == pytest.approx(row["rmse_r_m"], abs=6e-4)


@pytest.mark.parametrize("frame", ["enu", "projected"])
def test_generate_report_rpc_rows_equal_gdal_on_the_written_vrt(
    provider_loaded, write_scene_project, tmp_path, frame
):
    """`RPC model at GCPs` (and RPC_RMS_M, the check points' RPC residuals) equal GDAL's RPC
    transformer evaluating the written VRT at the GCPs (object CRS → lon/lat by PROJ, h = z),
    within 0.01 px — with the ENU frame too (it read 1e5–1e6 px there)."""
    import processing
    from osgeo import gdal

    scene, paths = write_scene_project(str(tmp_path), pixel_size_um=200.0)
    project = pj.load(paths["project"])
    project.settings.frame = frame
    pj.save(project, paths["project"])
    res = processing.run("rpcortho:generaterpcvrt", {"PROJECT": paths["project"], "OUTPUT": ""})
    with open(res["REPORT_JSON"], encoding="utf-8") as f:
        report = json.load(f)
    to_ll = pyproj.Transformer.from_crs(project.object_crs, "EPSG:4326", always_xy=True)
    tr = gdal.Transformer(gdal.Open(res["OUTPUT"]), None, ["METHOD=RPC"])
    for key, pts in (
        ("rpc", [g for g in project.gcps if g.enabled and not g.check]),
        ("rpc_checks", [g for g in project.gcps if g.enabled and g.check]),
    ):
        lon, lat = to_ll.transform([g.x for g in pts], [g.y for g in pts])
        out, ok = tr.TransformPoints(1, [(a, b, g.z) for a, b, g in zip(lon, lat, pts)])
        assert all(ok)
        d = np.asarray(out)[:, :2] - [[g.col, g.row] for g in pts]
        gdal_rms = float(np.sqrt(np.mean(np.sum(d**2, axis=1))))
        row = report["accuracy"][key]
        assert row["count"] == len(pts)
        assert abs(row["rms_px"] - gdal_rms) <= 0.01, (key, row["rms_px"], gdal_rms)
        assert row["rms_m"] < 5.0
    assert res["RPC_RMS_M"] == pytest.approx(report["accuracy"]["rpc"]["rms_m"])
    assert report["exterior"]["frame"] == frame


def test_the_dock_orthorectify_updates_the_report(
    qgis_app, qgis_iface, qgis_new_project, provider_loaded, tmp_path
):
    """The Ground control dock: GCPs and check points, Generate RPC VRT, Orthorectify — the
    report beside the VRT gets its orthophoto row from the dock's own run."""
    from qgis.core import QgsProject
    from rpc_ortho.ui.gcp_dock import ALG_ORTHO, ALG_RPC

    from tests.qgis.test_docks_actions import _wait
    from tests.qgis.test_docks_support import close_docks, docks_on_scene

    scene, scan, session, stack, fid, gcp = docks_on_scene(qgis_iface, str(tmp_path))
    try:
        csv = os.path.join(str(tmp_path), "gcps.csv")
        with open(csv, "w") as f:
            f.write("id,col,row,x,y,z,check\n")
            for p, k in [(p, 0) for p in scene.gcps] + [(p, 1) for p in scene.check_points]:
                f.write(f"{p.id},{p.col},{p.row},{p.x},{p.y},{p.z},{k}\n")
        n_checks = len(scene.check_points)
        assert n_checks > 0
        assert gcp.import_points(csv) == len(scene.gcps) + n_checks
        assert gcp.run_algorithm(ALG_RPC)
        _wait(qgis_app, gcp)
        vrt = gcp.last_results.get("OUTPUT")
        report_json = gcp.last_results.get("REPORT_JSON")
        assert vrt and report_json and os.path.exists(report_json), gcp.saveLabel.text()
        assert gcp.run_algorithm(ALG_ORTHO)
        _wait(qgis_app, gcp)
        assert gcp.last_results.get("ORTHO_CHECK_POINTS") == n_checks, gcp.saveLabel.text()
        assert gcp.last_results.get("REPORT_JSON") == report_json
        with open(report_json, encoding="utf-8") as f:
            row = json.load(f)["accuracy"]["ortho"]
        assert row["count"] == n_checks
        assert row["rmse_r_m"] == pytest.approx(gcp.last_results["ORTHO_RMS_M"])
        assert row["rmse_r_m"] < 5.0
    finally:
        close_docks(fid, gcp)
        QgsProject.instance().removeAllMapLayers()


def test_satellite_rpc_on_a_dem_of_unknown_datum_warns_and_declared_orthometric_does_not(
    provider_loaded, tmp_path
):
    """Processing: a native-ellipsoidal (satellite-style) RPC raster on a DEM without a
    vertical CRS logs the warning with N and the displacement; DEM_HEIGHTS = orthometric
    (GEOID egm96_15.gtx) gives the geoid-corrected plan, without the warning."""
    import processing
    from osgeo import gdal
    from qgis.core import QgsProcessingContext, QgsProcessingFeedback

    from core.rpc.io import HeightMode
    from tests.core.test_ortho import make_scene

    sc = make_scene(str(tmp_path), width=300, height=280)
    vrt = str(tmp_path / "satellite.vrt")
    ds = gdal.Translate(vrt, sc["src"], format="VRT")
    ds.SetMetadata(gdal.Open(sc["src"]).GetMetadata("RPC"), "RPC")
    for k, v in HeightMode("ellipsoidal", native=True).to_metadata().items():
        ds.SetMetadataItem(k, v)
    ds = None

    class Recorder(QgsProcessingFeedback):
        def __init__(self):
            super().__init__()
            self.warnings, self.infos = [], []

        def pushWarning(self, text):
            self.warnings.append(text)

        def pushInfo(self, text):
            self.infos.append(text)

    def run(**kw):
        fb = Recorder()
        params = {"INPUT": vrt, "DEM": sc["dem"], "TARGET_CRS": "EPSG:23700", "OVERVIEWS": False}
        params.update(kw)
        processing.run("rpcortho:orthorectify", params, context=QgsProcessingContext(), feedback=fb)
        return fb

    fb = run(OUTPUT=str(tmp_path / "o1.tif"))
    warn = [w for w in fb.warnings if "vertical datum is unknown" in w]
    assert len(warn) == 1 and "px of the scan" in warn[0] and "N = 4" in warn[0], fb.warnings
    fb = run(OUTPUT=str(tmp_path / "o2.tif"), DEM_HEIGHTS=2, GEOID="egm96_15.gtx")
    assert not [w for w in fb.warnings if "vertical datum" in w]
    assert any("DEM made ellipsoidal by us" in i for i in fb.infos)
    # the footprint moves with the geoid's relief displacement (the 44 m of N): other extents
    a, b = gdal.Open(str(tmp_path / "o1.tif")), gdal.Open(str(tmp_path / "o2.tif"))
    ext = [(d.GetGeoTransform()[0], d.GetGeoTransform()[3], d.RasterXSize, d.RasterYSize) for d in (a, b)]
    assert ext[0] != ext[1]
