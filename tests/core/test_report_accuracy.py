"""The accuracy report's figures against independent computations (issue: honest reports).

* "RPC model at GCPs" equals GDAL's own RPC transformer evaluating the written VRT at the
  GCPs, in the ENU frame as in the projected one;
* per-axis RMSE_x, RMSE_y, RMSE_r and the 95 % horizontal accuracy as the ASPRS
  Positional Accuracy Standards define them, recomputed here from the per-point columns;
* the camera centre in the object CRS and in geographic coordinates.
"""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest
from osgeo import gdal

from core import report as rp
from core.geodesy import transformer
from core.project.orientation import orientation_report, solve_project
from core.rpc import io as rpc_io
from core.rpc.fit import fit_rpc_terrain_independent
from tests.core.test_orientation import synthetic_project


def _gdal_pixels(vrt: str, lon, lat, h) -> np.ndarray:
    ds = gdal.Open(vrt)
    tr = gdal.Transformer(ds, None, ["METHOD=RPC"])
    out, ok = tr.TransformPoints(1, [(float(a), float(b), float(c)) for a, b, c in zip(lon, lat, h)])
    assert all(ok)
    return np.asarray(out)[:, :2]


def _report_for(frame: str, tmp_path, seed: int = 31):
    photo, project = synthetic_project(seed, flying_height_m=3000.0, noise_px=0.3, n_gcps=10, n_checks=4)
    project.settings.frame = frame
    sol = solve_project(project)
    z = [g.z for g in sol.gcps]
    fit = fit_rpc_terrain_independent(sol.sensor(), (min(z) - 50.0, max(z) + 50.0), order=3)
    scan = str(tmp_path / f"scan_{frame}.tif")
    gdal.GetDriverByName("GTiff").Create(scan, photo.width, photo.height, 1, gdal.GDT_Byte, ["SPARSE_OK=YES"])
    vrt = rpc_io.write_vrt(scan, fit.rpc)
    report = rp.report_from_orientation(orientation_report(sol), project)
    rp.add_rpc_residuals(report, fit.rpc, sol.frame, sol.gcps, crs=sol.object_crs)
    return sol, fit, vrt, report


@pytest.mark.parametrize("frame", ["enu", "projected"])
def test_rpc_rms_at_gcps_equals_gdal_evaluating_the_written_vrt(frame, tmp_path):
    sol, fit, vrt, report = _report_for(frame, tmp_path)
    adjusted = [g for g in sol.gcps if g.enabled and not g.check]
    x = np.array([g.x for g in adjusted])
    y = np.array([g.y for g in adjusted])
    z = np.array([g.z for g in adjusted])
    # the GCPs through the same object CRS → geodetic chain as the RPC's ground (the frame)
    lon, lat, h = sol.frame.to_geodetic(*sol.frame.from_crs(x, y, z, sol.object_crs))
    pix = _gdal_pixels(vrt, lon, lat, h)
    meas = np.array([[g.col, g.row] for g in adjusted])
    gdal_rms_px = float(np.sqrt(np.mean(np.sum((pix - meas) ** 2, axis=1))))
    row = report["accuracy"]["rpc"]
    assert row["count"] == len(adjusted)
    assert abs(row["rms_px"] - gdal_rms_px) <= 0.01
    # and the RPC reproduces the rigorous model there (a fit within 0.01 px of it)
    assert abs(row["rms_px"] - report["accuracy"]["rigorous"]["rms_px"]) <= 0.02
    assert row["rms_m"] < 2.0  # metres, like the rigorous row — not hundreds of kilometres
    by_id = {p["id"]: p for p in report["gcps"]}
    for g, p in zip(adjusted, pix):
        assert by_id[g.id]["rpc_dcol_px"] == pytest.approx(p[0] - g.col, abs=0.01)
        assert by_id[g.id]["rpc_drow_px"] == pytest.approx(p[1] - g.row, abs=0.01)


def _html_values(html_text: str) -> dict:
    return {k: v for k, v in re.findall(r'data-key="([^"]+)">([^<]*)<', html_text)}


def test_per_axis_rmse_and_95_percent_accuracy_in_json_and_html(tmp_path):
    sol, fit, vrt, report = _report_for("enu", tmp_path, seed=37)
    json_path, html_path = str(tmp_path / "r.json"), str(tmp_path / "r.html")
    rp.write_report(report, json_path, html_path)
    with open(json_path, encoding="utf-8") as f:
        saved = json.load(f)
    with open(html_path, encoding="utf-8") as f:
        page = _html_values(f.read())
    res = sol.resection
    checks = {
        "rigorous": [(r.dx_m, r.dy_m) for r in res.residuals],
        "rigorous_checks": [(r.dx_m, r.dy_m) for r in res.checks],
    }
    assert len(checks["rigorous_checks"]) == 4
    for key, d in checks.items():
        d = np.asarray(d)
        rx, ry = math.sqrt(np.mean(d[:, 0] ** 2)), math.sqrt(np.mean(d[:, 1] ** 2))
        row = saved["accuracy"][key]
        assert row["rmse_x_m"] == pytest.approx(rx, rel=1e-12)
        assert row["rmse_y_m"] == pytest.approx(ry, rel=1e-12)
        assert row["rmse_r_m"] == pytest.approx(math.hypot(rx, ry), rel=1e-12)
        assert row["accuracy_r95_m"] == pytest.approx(1.7308 * math.hypot(rx, ry), rel=1e-12)
        for k in ("rmse_x_m", "rmse_y_m", "rms_m", "accuracy_r95_m"):
            assert float(page[f"accuracy.{key}.{k}"]) == pytest.approx(row[k], abs=6e-4)
    # the RPC at the check points: GDAL's transformer on the VRT, measured pixel → ground
    assert saved["accuracy"]["rpc_checks"]["count"] == 4
    assert "1.7308" in saved["accuracy_formula"]
    assert "published table" not in open(html_path, encoding="utf-8").read()


def test_camera_centre_in_the_object_crs_and_geographic(tmp_path):
    sol, _, _, report = _report_for("enu", tmp_path, seed=41)
    eo = report["exterior"]
    assert eo["frame"] == "enu" and eo["object_crs"] == sol.object_crs.name
    assert eo["crs"].startswith("local ENU frame")  # what x0_m/y0_m/z0_m are in
    assert set(eo["frame_origin"]) == {"lon_deg", "lat_deg", "h_m"}
    cc, cg = eo["centre_in_object_crs"], eo["centre_geographic"]
    lon, lat = transformer(sol.object_crs, "EPSG:4326").transform(cc["x_m"], cc["y_m"])
    assert cg["lon_deg"] == pytest.approx(lon, abs=1e-7)  # PROJ's EOV pipeline: ~0.4 mm round trip
    assert cg["lat_deg"] == pytest.approx(lat, abs=1e-7)
    assert cg["h_m"] == pytest.approx(cc["z_m"], abs=1e-6)
    # the ENU coordinates are not the object CRS's: the camera is ~ 3 km above the origin
    assert abs(eo["z0_m"] - (cg["h_m"] - eo["frame_origin"]["h_m"])) < 5.0
    assert "ENU" in eo["angles_frame"]
    page = rp.render_html(report)
    assert 'data-key="exterior.centre_geographic.lat_deg"' in page
