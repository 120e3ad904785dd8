"""The orthophoto row of the accuracy table (core/ortho/accuracy.py) against an independent
computation: each check point's measured scan pixel intersected with the DEM by iterating
the RPC's own inverse (core.rpc.model.RpcModel.pixel_to_ground) on the DEM's analytic surface (a
plane, which GDAL's bilinear DEM interpolation reproduces exactly), then EOV through PROJ —
no GDAL RPC_DEM transformer in the truth.  The report's JSON and HTML carry the row."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pyproj
import pytest
from osgeo import gdal, osr

import core.ortho as ortho
from core import report as rp
from core.ortho.accuracy import ortho_check_points, ortho_row_source
from core.project.orientation import orientation_report, solve_project
from core.rpc import io as rpc_io
from core.rpc.fit import fit_rpc_terrain_independent
from tests.core.test_orientation import synthetic_project

SLOPE = (0.02, -0.015)  # the DEM plane's gradient (m/m): east, north


def plane(xc, yc, z0):
    return lambda x, y: z0 + SLOPE[0] * (np.asarray(x) - xc) + SLOPE[1] * (np.asarray(y) - yc)


def write_plane_dem(path, x, y, f, cell=20.0, margin=1500.0) -> str:
    x0, y1 = math.floor((min(x) - margin) / cell) * cell, math.ceil((max(y) + margin) / cell) * cell
    nx = int((max(x) + margin - x0) / cell) + 1
    ny = int((y1 - (min(y) - margin)) / cell) + 1
    cx = x0 + (np.arange(nx) + 0.5) * cell
    cy = y1 - (np.arange(ny) + 0.5) * cell
    xx, yy = np.meshgrid(cx, cy)
    ds = gdal.GetDriverByName("GTiff").Create(path, nx, ny, 1, gdal.GDT_Float64)
    ds.SetGeoTransform((x0, cell, 0.0, y1, 0.0, -cell))
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(23700)
    ds.SetProjection(srs.ExportToWkt())
    ds.GetRasterBand(1).WriteArray(f(xx, yy))
    ds = None
    return path


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    folder = tmp_path_factory.mktemp("ortho_row")
    photo, project = synthetic_project(43, flying_height_m=2500.0, noise_px=0.3, n_gcps=10, n_checks=5)
    project.settings.frame = "projected"
    sol = solve_project(project)
    z = [g.z for g in sol.gcps]
    fit = fit_rpc_terrain_independent(sol.sensor(), (min(z) - 80.0, max(z) + 80.0), order=3)
    scan = str(folder / "scan.tif")
    gdal.GetDriverByName("GTiff").Create(scan, photo.width, photo.height, 1, gdal.GDT_Byte, ["SPARSE_OK=YES"])
    vrt = rpc_io.write_vrt(scan, fit.rpc)
    xs, ys = [g.x for g in project.gcps], [g.y for g in project.gcps]
    f = plane(float(np.mean(xs)), float(np.mean(ys)), float(np.mean(z)))
    dem = write_plane_dem(str(folder / "dem.tif"), xs, ys, f)
    plan = ortho.plan_orthorectify(
        vrt, dem, str(folder / "ortho.tif"), "EPSG:23700", error_threshold_px=0.05, verify=False
    )
    report = rp.report_from_orientation(orientation_report(sol), project)
    rp.add_rpc_residuals(report, fit.rpc, sol.frame, sol.gcps, crs=sol.object_crs)
    return {"project": project, "plan": plan, "vrt": vrt, "f": f, "report": report, "folder": folder}


def independent_placement(vrt, f, col, row):
    """Measured pixel → ground on the DEM surface by fixed-point iteration of h."""
    rpc = rpc_io.read_rpc(vrt)
    to_eov = pyproj.Transformer.from_crs("EPSG:4326", "EPSG:23700", always_xy=True)
    h = np.full(len(col), rpc.height_off)
    for _ in range(60):
        lon, lat = rpc.pixel_to_ground(col, row, h)
        x, y = to_eov.transform(lon, lat)
        h_new = f(x, y)
        if np.max(np.abs(h_new - h)) < 1e-6:
            break
        h = h_new
    return np.asarray(x), np.asarray(y)


def test_ortho_row_equals_an_independent_placement(setup):
    project, plan = setup["project"], setup["plan"]
    meas = ortho_check_points(plan, project)
    checks = [g for g in project.gcps if g.check]
    assert meas["count"] == len(checks) == 5 and not meas["failed"]
    x, y = independent_placement(
        setup["vrt"], setup["f"], np.array([g.col for g in checks]), np.array([g.row for g in checks])
    )
    for p, g, xi, yi in zip(meas["points"], checks, x, y):
        assert p["id"] == g.id
        assert p["dx_m"] == pytest.approx(xi - g.x, abs=0.001)
        assert p["dy_m"] == pytest.approx(yi - g.y, abs=0.001)
    # the DEM is not the check points' terrain: the row shows real displacement (metres)
    assert 0.05 < meas["rms_m"] < 50.0


def test_report_json_and_html_carry_the_ortho_row(setup):
    project, plan, report = setup["project"], setup["plan"], setup["report"]
    meas = ortho_check_points(plan, project)
    rp.set_ortho_accuracy(report, meas, ortho_row_source(meas, plan.output_path))
    json_path, html_path = str(setup["folder"] / "r.json"), str(setup["folder"] / "r.html")
    rp.write_report(report, json_path, html_path)
    with open(json_path, encoding="utf-8") as f:
        row = json.load(f)["accuracy"]["ortho"]
    checks = [g for g in project.gcps if g.check]
    x, y = independent_placement(
        setup["vrt"], setup["f"], np.array([g.col for g in checks]), np.array([g.row for g in checks])
    )
    dx = x - np.array([g.x for g in checks])
    dy = y - np.array([g.y for g in checks])
    rx, ry = math.sqrt(np.mean(dx**2)), math.sqrt(np.mean(dy**2))
    assert row["count"] == 5
    assert row["rmse_x_m"] == pytest.approx(rx, abs=0.001)
    assert row["rmse_y_m"] == pytest.approx(ry, abs=0.001)
    assert row["rmse_r_m"] == pytest.approx(math.hypot(rx, ry), abs=0.001)
    assert row["accuracy_r95_m"] == pytest.approx(1.7308 * math.hypot(rx, ry), abs=0.01)
    with open(html_path, encoding="utf-8") as f:
        page = f.read()
    cells = dict(re.findall(r'data-key="([^"]+)">([^<]*)<', page))
    for k in ("rmse_x_m", "rmse_y_m", "rms_m", "accuracy_r95_m"):
        assert float(cells[f"accuracy.ortho.{k}"]) == pytest.approx(row[k], abs=6e-4)
    assert "RPC_DEM" in page  # the row says how it was measured
