"""core/project/rpc_refinement.py + core/report/refinement.py: a raster with a vendor-like RPC,
GCPs in a projected CRS with orthometric heights → the refined VRT (checked through GDAL) and
its report."""

from __future__ import annotations

import json
import os
import re

import numpy as np
import pytest
from osgeo import gdal

from core.errors import InputError, RpcError
from core.geodesy import HeightConverter, transformer
from core.project.document import ControlPoint
from core.project.rpc_refinement import gcp_ground, refine_raster, refined_vrt_path
from core.report.refinement import write_refinement_report
from core.rpc import io as rpc_io
from tests.core.test_rpc_refine import H, W, gcps, truth, vendor_rpc  # noqa: F401  (fixture)
from tests.synthetic.satellite import write_rpc_raster

GEOID = "egm96_15.gtx"


@pytest.fixture()
def scene(tmp_path, vendor_rpc):  # noqa: F811
    """scene.tif (RPC in its TIFF tag) and 10 GCPs: UTM 34N x/y, EGM96 orthometric heights,
    two check points; the truth is the affine bias of test_rpc_refine."""
    path = write_rpc_raster(str(tmp_path / "scene.tif"), vendor_rpc)
    rng = np.random.default_rng(11)
    lon, lat, h, col, row = gcps(vendor_rpc, truth("affine"), 10, rng)
    x, y = transformer("EPSG:4326", "EPSG:32634").transform(lon, lat)
    H_orth = HeightConverter(GEOID).ellipsoidal_to_orthometric(lon, lat, h)
    pts = [
        ControlPoint(id=f"G{i}", col=col[i], row=row[i], x=x[i], y=y[i], z=float(H_orth[i]), check=i >= 8)
        for i in range(10)
    ]
    return {"path": path, "gcps": pts, "h_ell": h, "folder": str(tmp_path)}


def test_refined_vrt_and_report(scene):
    ground = gcp_ground(scene["gcps"], "EPSG:32634", "orthometric", GEOID)
    np.testing.assert_allclose(ground.h, scene["h_ell"], atol=1e-6)  # the geoid conversion
    html_path = os.path.join(scene["folder"], "refine.html")
    json_path = os.path.join(scene["folder"], "refine.json")
    payload = refine_raster(scene["path"], ground, "affine", report_paths=(("REPORT_HTML", html_path),))
    vrt = payload["outputs"]["refined_vrt"]
    assert vrt == refined_vrt_path(scene["path"]) and vrt.endswith("scene_refined.vrt")
    assert payload["refined_rpc"]["gdal_max_px"] <= 1e-3
    r = payload["refinement"]
    assert r["n_fit"] == 8 and r["n_check"] == 2
    assert r["fit_rms_before_px"] > 2.0 and r["fit_rms_after_px"] < 0.6
    assert r["check_rms_after_px"] < 1.2
    # GDAL reads the refined VRT: the check points land within the noise of their measurement
    for p, g in zip(r["points"], scene["gcps"]):
        if p["role"] != "check":
            continue
        tr2 = gdal.Transformer(gdal.Open(vrt), None, ["METHOD=RPC", f"RPC_HEIGHT={p['h_m']!r}"])
        (pt,), _ = tr2.TransformPoints(1, [(p["lon_deg"], p["lat_deg"])])
        c, rr = pt[0], pt[1]
        assert np.hypot(c - g.col, rr - g.row) < 1.5
    mode = rpc_io.read_height_mode(vrt)  # a vendor RPC: ellipsoidal, the GCPs' geoid recorded
    assert (mode.mode, mode.geoid_grid) == ("ellipsoidal", GEOID)
    clean = write_refinement_report(payload, json_path, html_path)
    doc = json.load(open(json_path))
    assert doc["refinement"]["correction"]["model"] == "affine"
    text = open(html_path, encoding="utf-8").read()
    assert "RPC as given" in text and "refined RPC" in text and text.count("<svg") == 2
    # every number in the page is the JSON's
    for key, shown in re.findall(r'data-key="([^"]+)">([^<]*)<', text):
        v = clean
        for part in key.split("."):
            v = v[int(part)] if isinstance(v, list) else v[part]
        if v is not None and not isinstance(v, str):
            digits = len(shown.split(".")[1]) if "." in shown else 0
            assert float(shown) == pytest.approx(float(v), abs=0.51 * 10**-digits), key


def test_orthometric_heights_need_a_geoid(scene):
    with pytest.raises(InputError, match="name the geoid"):
        gcp_ground(scene["gcps"], "EPSG:32634", "orthometric", None)
    # a vertical CRS does the same as the grid
    g2 = gcp_ground(scene["gcps"], "EPSG:32634", "orthometric", "EPSG:5773")
    np.testing.assert_allclose(g2.h, scene["h_ell"], atol=0.05)


def test_a_vertical_crs_whose_grid_is_not_installed_names_the_grid(scene):
    """EPSG:3855 (EGM2008) without us_nga_egm08_25.tif: PROJ falls back to a ballpark (N = 0),
    which was reported as 'GCP(s) 1, 2, … lie outside the geoid': now the missing grid is named."""
    import pyproj

    comp = pyproj.crs.CompoundCRS("c", [pyproj.CRS("EPSG:4326"), pyproj.CRS("EPSG:3855")])
    if pyproj.transformer.TransformerGroup(comp, pyproj.CRS("EPSG:4979"), always_xy=True).best_available:
        pytest.skip("the EGM2008 grid is installed here")
    with pytest.raises(InputError, match="needs the PROJ grid .*us_nga_egm08_25.tif.*not installed"):
        gcp_ground(scene["gcps"], "EPSG:32634", "orthometric", "EPSG:3855")


def test_no_height_no_crs_and_no_rpcs(scene, tmp_path):
    pts = scene["gcps"]
    pts[3].z = None
    with pytest.raises(InputError, match="G3 have no height"):
        gcp_ground(pts, "EPSG:32634", "ellipsoidal")
    pts[3].z = 100.0
    with pytest.raises(InputError, match="GCP CRS"):
        gcp_ground(pts, None, "ellipsoidal")
    plain = str(tmp_path / "plain.tif")
    gdal.GetDriverByName("GTiff").Create(plain, 100, 100, 1, gdal.GDT_Byte)
    ground = gcp_ground(pts, "EPSG:32634", "ellipsoidal")
    with pytest.raises(RpcError, match="has no RPCs GDAL reads"):
        refine_raster(plain, ground, "shift")


def test_output_never_replaces_the_input(scene):
    ground = gcp_ground(scene["gcps"], "EPSG:32634", "orthometric", GEOID)
    with pytest.raises(InputError, match="same file as the INPUT"):
        refine_raster(scene["path"], ground, "shift", output_path=scene["path"])
    vrt = refine_raster(scene["path"], ground, "shift")["outputs"]["refined_vrt"]
    with pytest.raises(RpcError, match="already exists"):
        refine_raster(scene["path"], ground, "shift")
    with pytest.raises(InputError, match="same file as the INPUT"):
        refine_raster(vrt, ground, "shift", output_path=vrt)
    assert os.path.getsize(scene["path"]) > 0


def test_ground_coordinates_in_any_crs_per_point(scene):
    """GCPs each in their own CRS (a CSV's crs column): the same lon/lat as all in one CRS."""
    one = gcp_ground(scene["gcps"], "EPSG:32634", "orthometric", GEOID)
    to_wgs = transformer("EPSG:32634", "EPSG:4326")
    to_eov = transformer("EPSG:32634", "EPSG:23700")
    for i, g in enumerate(scene["gcps"]):
        if i % 3 == 1:
            g.x, g.y = to_wgs.transform(g.x, g.y)
            g.crs = "EPSG:4326"
        elif i % 3 == 2:
            g.x, g.y = to_eov.transform(g.x, g.y)
            g.crs = "EPSG:23700"
    mixed = gcp_ground(scene["gcps"], "EPSG:32634", "orthometric", GEOID)
    np.testing.assert_allclose(mixed.lon, one.lon, atol=1e-9)
    np.testing.assert_allclose(mixed.lat, one.lat, atol=1e-9)
    np.testing.assert_allclose(mixed.h, one.h, atol=1e-6)


@pytest.mark.parametrize("kind", ["rpb", "rpc_txt", "vrt"])
def test_any_rpc_raster_gdal_reads(kind, tmp_path, vendor_rpc):  # noqa: F811
    """The RPC in an .RPB or _RPC.TXT sidecar (plain GeoTIFF), or in a VRT: the refined VRT's
    RPC is the refined one through GDAL, not the sidecar's."""
    tif = str(tmp_path / "plain.tif")
    ds = gdal.GetDriverByName("GTiff").Create(tif, W, H, 1, gdal.GDT_Byte, ["TILED=YES", "SPARSE_OK=YES"])
    ds = None  # noqa: F841
    if kind == "rpb":
        rpc_io.write_rpb(tif, vendor_rpc)
        src = tif
    elif kind == "rpc_txt":
        rpc_io.write_rpc_txt(tif, vendor_rpc)
        src = tif
    else:
        src = rpc_io.write_vrt(tif, vendor_rpc, out_path=str(tmp_path / "vendor.vrt"))
    rng = np.random.default_rng(2)
    lon, lat, h, col, row = gcps(vendor_rpc, truth("shift"), 6, rng)
    pts = [ControlPoint(id=str(i), col=col[i], row=row[i], x=lon[i], y=lat[i], z=h[i]) for i in range(6)]
    ground = gcp_ground(pts, "EPSG:4326", "ellipsoidal")
    payload = refine_raster(src, ground, "shift")
    vrt = payload["outputs"]["refined_vrt"]
    assert payload["refined_rpc"]["gdal_max_px"] <= 1e-3
    ds = gdal.Open(vrt)
    tr = gdal.Transformer(ds, None, ["METHOD=RPC", "RPC_HEIGHT=500"])
    (pt,), _ = tr.TransformPoints(1, [(lon[0], lat[0])])
    c0, r0 = vendor_rpc.ground_to_pixel(lon[0], lat[0], 500.0)
    assert pt[0] - float(c0) == pytest.approx(
        payload["refinement"]["correction"]["col"]["shift_px"], abs=1e-3
    )
    assert pt[1] - float(r0) == pytest.approx(
        payload["refinement"]["correction"]["row"]["shift_px"], abs=1e-3
    )
