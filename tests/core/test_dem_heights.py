"""Heights done by us (core/ortho/dem_heights.py): ellipsoidal RPCs on orthometric DEMs.

The truth is an independent per-pixel computation: for each output pixel centre, its
longitude/latitude (PROJ), the DEM height H there (bilinear on the DEM cell centres, as
GDAL's RPC_DEMINTERPOLATION=bilinear), the geoid N there (EGM96 through PROJ, or the
synthetic EGM2008-like field's own formula), and the RPC evaluated at (lon, lat, H + N).
The orthophoto is the warped "coordinate image" (tests/core/test_ortho.py), so every output
pixel holds the source position GDAL's warper used.  Compared at every row, with 1, 2 and
8 warp threads.  GDAL's own vertical shift (RPC_DEM_SRS …+5773, the old path) is shown
to leave part of the rows unshifted with several threads (GDAL 3.6.2) while ours does not.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pyproj
import pytest
from osgeo import gdal, osr

import core.ortho as ortho
from core.errors import InputError
from core.geodesy import HeightConverter
from core.ortho import dem_heights
from tests.core.test_ortho import make_scene

W, H = 400, 380  # the scan (px); GSD 1 m, 1:30 000, c = 152.4 mm (tests/core/test_ortho.py)

EOV_NO_EPSG = (
    "+proj=somerc +lat_0=47.1443937222222 +lon_0=19.0485717777778 +k_0=0.99993 +x_0=650000 "
    "+y_0=200000 +ellps=GRS67 +towgs84=52.17,-71.82,-14.9,0,0,0,0 +units=m +no_defs +type=crs"
)


def synthetic_n(lon, lat):
    """The synthetic EGM2008-like undulation (m): linear in lon/lat, so that any bilinear
    interpolation of its grid reproduces it exactly."""
    return 38.0 + 2.5 * (np.asarray(lon) - 19.0) - 1.5 * (np.asarray(lat) - 47.5)


def write_geoid_grid(path: str) -> str:
    """A small geoid grid GeoTIFF (0.05° nodes, lon 18…20.5, lat 46.5…48.5, EPSG:4326)."""
    step = 0.05
    lons = 18.0 + step * np.arange(51)
    lats = 48.5 - step * np.arange(41)
    lo, la = np.meshgrid(lons, lats)
    ds = gdal.GetDriverByName("GTiff").Create(path, lons.size, lats.size, 1, gdal.GDT_Float32)
    # pixel-is-area: node (i, j) at the centre of pixel (i, j)
    ds.SetGeoTransform((lons[0] - step / 2, step, 0.0, lats[0] + step / 2, 0.0, -step))
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(4326)
    ds.SetProjection(srs.ExportToWkt())
    ds.GetRasterBand(1).WriteArray(synthetic_n(lo, la).astype(np.float32))
    ds = None
    return path


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    try:
        HeightConverter("egm96_15.gtx")
    except InputError as exc:  # pragma: no cover - proj-data missing
        pytest.skip(str(exc))
    sc = make_scene(str(tmp_path_factory.mktemp("heights")), width=W, height=H, coordinate_bands=True)
    folder = sc["folder"]
    sc["grid"] = write_geoid_grid(os.path.join(folder, "egm08_test.tif"))
    ds = gdal.Open(sc["dem"])
    # the same DEM in a CRS without an EPSG code (EOV as a PROJ string)
    sc["dem_noepsg"] = os.path.join(folder, "dem_noepsg.tif")
    gdal.Translate(sc["dem_noepsg"], ds, outputSRS=EOV_NO_EPSG)
    # reprojected to UTM 34N (-et path: its cells are not output grid cells)
    sc["dem_utm"] = os.path.join(folder, "dem_utm.tif")
    gdal.Warp(sc["dem_utm"], ds, dstSRS="EPSG:32634", resampleAlg="bilinear", xRes=10, yRes=10)
    return sc


def _bilinear(dem_path: str, lon, lat) -> np.ndarray:
    """H at (lon, lat) as GDAL's RPC DEM bilinear does it: on the cell centres."""
    ds = gdal.Open(dem_path)
    srs = ds.GetSpatialRef()
    crs = pyproj.CRS.from_wkt(srs.ExportToWkt(["FORMAT=WKT2_2019"]))
    x, y = pyproj.Transformer.from_crs("EPSG:4326", crs, always_xy=True).transform(lon, lat)
    inv = gdal.InvGeoTransform(ds.GetGeoTransform())
    u = inv[0] + inv[1] * x + inv[2] * y - 0.5
    v = inv[3] + inv[4] * x + inv[5] * y - 0.5
    a = ds.GetRasterBand(1).ReadAsArray().astype(float)
    i = np.clip(np.floor(u).astype(int), 0, a.shape[1] - 2)
    j = np.clip(np.floor(v).astype(int), 0, a.shape[0] - 2)
    fu, fv = u - i, v - j
    return (a[j, i] * (1 - fu) + a[j, i + 1] * fu) * (1 - fv) + (
        a[j + 1, i] * (1 - fu) + a[j + 1, i + 1] * fu
    ) * fv


def reference(plan: ortho.OrthoPlan, dem_path: str, n_of) -> tuple[np.ndarray, np.ndarray]:
    """The exact source (col, row) of every output pixel centre: RPC(lon, lat, H + N)."""
    w, h = plan.size
    gt = plan.geotransform
    ii, jj = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    x, y = gt[0] + ii * gt[1], gt[3] + jj * gt[5]
    lon, lat = pyproj.Transformer.from_crs("EPSG:23700", "EPSG:4326", always_xy=True).transform(x, y)
    hgt = _bilinear(dem_path, lon, lat) + n_of(lon, lat)
    tr = gdal.Transformer(gdal.Open(plan.source_path), None, ["METHOD=RPC"])
    pts = np.column_stack([lon.ravel(), lat.ravel(), hgt.ravel()])
    out, ok = tr.TransformPoints(1, pts)
    out = np.asarray(out, float)
    out[~np.asarray(ok, bool)] = np.nan
    return out[:, 0].reshape(h, w), out[:, 1].reshape(h, w)


def warp(plan: ortho.OrthoPlan, threads: int, name: str) -> tuple[np.ndarray, np.ndarray]:
    """The real warp (core.ortho.run_orthorectify) of the coordinate image."""
    plan.threads = threads  # not clamped to this machine's CPUs: the warper's own chunking
    plan.resampling = "bilinear"
    plan.nodata = -1.0
    plan.overviews = False
    plan.output_path = os.path.join(os.path.dirname(plan.output_path), name)
    ortho.run_orthorectify(plan)
    ds = gdal.Open(plan.output_path)
    return ds.GetRasterBand(1).ReadAsArray(), ds.GetRasterBand(2).ReadAsArray()


def row_errors(c, r, c_ref, r_ref, width=None, height=None) -> np.ndarray:
    """Max |Δ| (px) per output row over the interior pixels (NaN: no such pixel in the row)."""
    width, height = width or W, height or H
    valid = (c > 1) & (r > 1) & (c < width - 1) & (r < height - 1) & np.isfinite(c_ref)
    d = np.where(valid, np.hypot(c - c_ref, r - r_ref), np.nan)
    with np.errstate(all="ignore"):
        return np.array([np.nanmax(row) if np.isfinite(row).any() else np.nan for row in d])


def _plan(scene, dem, **kw):
    kw.setdefault("resampling", "bilinear")  # what warp() warps the coordinate image with
    return ortho.plan_orthorectify(
        scene["src"],
        dem,
        os.path.join(scene["folder"], "o.tif"),
        "EPSG:23700",
        height_mode="ellipsoidal",
        **kw,
    )


def egm96_n(lon, lat):
    return HeightConverter("egm96_15.gtx").geoid_undulation(lon, lat)


CASES = {
    "egm96": ("dem", dict(dem_heights="orthometric", geoid="egm96_15.gtx"), egm96_n),
    "egm2008_test_grid": ("dem", dict(dem_heights="orthometric", geoid="grid"), synthetic_n),
    "no_epsg_code": ("dem_noepsg", dict(dem_heights="orthometric", geoid="egm96_15.gtx"), egm96_n),
    "utm": ("dem_utm", dict(dem_heights="orthometric", geoid="egm96_15.gtx"), egm96_n),
}


@pytest.mark.parametrize("case", list(CASES))
def test_orthophoto_equals_the_exact_reference_at_every_row_with_1_2_8_threads(scene, case):
    dem_key, kw, n_of = CASES[case]
    kw = dict(kw)
    if kw.get("geoid") == "grid":
        kw["geoid"] = scene["grid"]
    plan = _plan(scene, scene[dem_key], **kw)
    assert plan.height_dem is not None and plan.height_dem.path.startswith("/vsimem/")
    assert "RPC_DEM_APPLY_VDATUM_SHIFT=FALSE" in plan.transformer_options
    assert not any(o.startswith("RPC_DEM_SRS") for o in plan.transformer_options)
    if case in ("egm96", "egm2008_test_grid"):
        assert plan.method == "dem-grid"  # our DEM keeps the DEM's own cell lines
    if case == "utm":
        assert plan.method == "approx"
    c_ref, r_ref = reference(plan, scene[dem_key], n_of)
    for threads in (1, 2, 8):
        c, r = warp(plan, threads, f"o_{case}_{threads}.tif")
        err = row_errors(c, r, c_ref, r_ref)
        rows = np.isfinite(err)
        assert rows.sum() > 0.8 * len(err), (case, threads)
        assert np.nanmax(err) <= 0.05, (case, threads, np.nanargmax(err), np.nanmax(err))
    # and the geoid matters here: without it the rows are off by pixels
    c_ell, r_ell = reference(plan, scene[dem_key], lambda lon, lat: 0.0 * lon)
    assert np.nanmax(row_errors(c, r, c_ell, r_ell)) > 1.0


def test_gdal_vertical_shift_with_threads_is_what_we_avoid(scene):
    """The old path: GDAL's own vertical shift (RPC_DEM_SRS=EPSG:32634+5773) in the
    multi-threaded -et warp.  Single-threaded it matches the reference; with several threads
    GDAL 3.6.2 leaves rows unshifted (measured: the lower half).  Ours matches everywhere."""
    plan = _plan(scene, scene["dem_utm"], dem_heights="orthometric", geoid="egm96_15.gtx")
    c_ref, r_ref = reference(plan, scene["dem_utm"], egm96_n)
    old = [o for o in plan.transformer_options if not o.startswith(("RPC_DEM=", "RPC_DEM_APPLY"))]
    plan.transformer_options = [f"RPC_DEM={scene['dem_utm']}", *old, "RPC_DEM_SRS=EPSG:32634+5773"]
    plan.height_dem = None
    err = {}
    for threads in (1, 2):
        c, r = warp(plan, threads, f"o_old_{threads}.tif")
        err[threads] = row_errors(c, r, c_ref, r_ref)
    assert np.nanmax(err[1]) <= 0.05
    if gdal.VersionInfo() == "3060200":
        bad = np.flatnonzero(err[2] > 0.5)
        assert bad.size > 0.2 * np.isfinite(err[2]).sum(), np.nanmax(err[2])


def test_dem_declared_orthometric_by_its_compound_crs(scene, tmp_path):
    """A DEM whose CRS says "EOV + EGM96 height" is read as orthometric on EGM96 (no
    declaration needed); the same DEM without the vertical part is of unknown datum."""
    dem = str(tmp_path / "dem_compound.tif")
    gdal.Translate(dem, scene["dem"], outputSRS="EPSG:23700+5773")
    plan = _plan(scene, dem)
    assert plan.dem_heights.kind == "orthometric" and "EGM96" in dem_heights.geoid_label(
        plan.dem_heights.geoid
    )
    assert not plan.warnings
    ref = _plan(scene, scene["dem"], dem_heights="orthometric", geoid="egm96_15.gtx")
    a = gdal.Open(plan.height_dem.path).ReadAsArray()
    b = gdal.Open(ref.height_dem.path).ReadAsArray()
    assert a.shape == b.shape and np.nanmax(np.abs(a - b)) < 0.01  # PROJ: the same EGM96 grid


def test_unknown_vertical_datum_warns_with_the_error_it_could_cause(scene, tmp_path):
    """A satellite-style RPC (ellipsoidal by construction) on a DEM without a vertical CRS:
    the heights are used as they are and the plan warns with N and the displacement."""
    from core.rpc.io import HeightMode

    vrt = str(tmp_path / "satellite.vrt")
    ds = gdal.Translate(vrt, scene["src"], format="VRT")
    ds.SetMetadata(gdal.Open(scene["src"]).GetMetadata("RPC"), "RPC")
    for k, v in HeightMode("ellipsoidal", native=True).to_metadata().items():
        ds.SetMetadataItem(k, v)
    ds = None
    plan = ortho.plan_orthorectify(vrt, scene["dem"], str(tmp_path / "o.tif"), "EPSG:23700")
    assert plan.height_mode == "ellipsoidal" and plan.dem_heights.kind == "unknown"
    assert plan.height_dem is None
    assert len(plan.warnings) == 1 and "vertical datum is unknown" in plan.warnings[0]
    est = plan.geoid_error
    n = egm96_n(19.05, 47.5)
    assert est["n_min_m"] == pytest.approx(n, abs=0.5) and est["max_abs_n_m"] == pytest.approx(n, abs=0.5)
    # the displacement: N · r / D at the footprint's corners (D = 0.1524 × 30 000 m)
    r = math.hypot(W / 2, H / 2)
    assert est["max_shift_px"] == pytest.approx(n * r / (0.1524 * 30000.0), rel=0.25)
    assert f"{est['max_shift_px']:.1f} px" in plan.warnings[0]
    # declared orthometric: the geoid-corrected result, no warning
    plan2 = ortho.plan_orthorectify(
        vrt, scene["dem"], str(tmp_path / "o.tif"), "EPSG:23700", dem_heights="orthometric"
    )
    assert not plan2.warnings and plan2.dem_heights.geoid == dem_heights.DEFAULT_GEOID
    c_ref, r_ref = reference(plan2, scene["dem"], egm96_n)
    c, r = warp(plan2, 2, "o_sat_ortho.tif")
    assert np.nanmax(row_errors(c, r, c_ref, r_ref)) <= 0.05


def test_the_temporary_dem_is_released_with_the_plan(scene):
    plan = _plan(scene, scene["dem"], dem_heights="orthometric", geoid="egm96_15.gtx")
    path = plan.height_dem.path
    assert gdal.VSIStatL(path) is not None
    del plan
    import gc

    gc.collect()
    assert gdal.VSIStatL(path) is None


def test_bad_geoid_and_grid_outside_the_area(scene, tmp_path):
    with pytest.raises(InputError, match="grid file name or path"):
        _plan(
            scene, scene["dem"], dem_heights="orthometric", geoid="egm96_15.gtx +step +proj=affine +zoff=100"
        )
    with pytest.raises(InputError, match="neither a grid file"):
        _plan(scene, scene["dem"], dem_heights="orthometric", geoid="EPSG:23700")
    small = str(tmp_path / "far_geoid.tif")
    ds = gdal.GetDriverByName("GTiff").Create(small, 4, 4, 1, gdal.GDT_Float32)
    ds.SetGeoTransform((10.0, 0.1, 0.0, 40.0, 0.0, -0.1))
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(4326)
    ds.SetProjection(srs.ExportToWkt())
    ds.GetRasterBand(1).Fill(10.0)
    ds = None
    with pytest.raises(InputError, match="does not cover"):
        _plan(scene, scene["dem"], dem_heights="orthometric", geoid=small)


def test_egm2008_vertical_crs_through_a_proj_data_grid(scene, tmp_path):
    """A DEM whose CRS is "EOV + EGM2008 height" (EPSG:23700+3855): PROJ converts it with the
    grid us_nga_egm08_25.tif — here the synthetic one, found through PROJ_DATA (a child
    process, so that this process's PROJ search paths stay as they are) — and the orthophoto
    matches the reference at every row with 1, 2 and 8 threads.  Without the grid the plan
    refuses (PROJ's ballpark would silently use N = 0)."""
    import subprocess
    import sys

    from core.geodesy import proj_search_paths
    from tests.conftest import ROOT

    dem = str(tmp_path / "dem_egm2008.tif")
    gdal.Translate(dem, scene["dem"], outputSRS="EPSG:23700+3855")
    with pytest.raises(InputError, match="us_nga_egm08_25.tif"):
        _plan(scene, dem)
    grids = tmp_path / "proj"
    grids.mkdir()
    write_geoid_grid(str(grids / "us_nga_egm08_25.tif"))
    script = f"""
import numpy as np
from tests.core import test_dem_heights as t
scene = {{"src": {scene["src"]!r}, "folder": {str(tmp_path)!r}}}
plan = t._plan(scene, {dem!r})
assert plan.dem_heights.kind == "orthometric", plan.dem_heights
assert "EGM2008" in t.dem_heights.geoid_label(plan.dem_heights.geoid)
c_ref, r_ref = t.reference(plan, {scene["dem"]!r}, t.synthetic_n)
worst = 0.0
for threads in (1, 2, 8):
    c, r = t.warp(plan, threads, f"o_egm2008_{{threads}}.tif")
    err = t.row_errors(c, r, c_ref, r_ref)
    assert np.isfinite(err).sum() > 0.8 * len(err)
    worst = max(worst, float(np.nanmax(err)))
print("MAX", worst)
"""
    # PROJ's own data (proj.db) after the synthetic grid's folder
    data = [
        d for d in (*proj_search_paths(), "/usr/share/proj") if os.path.isfile(os.path.join(d, "proj.db"))
    ]
    assert data, proj_search_paths()
    env = dict(os.environ, PROJ_DATA=os.pathsep.join([str(grids), data[0]]))
    res = subprocess.run([sys.executable, "-c", script], cwd=ROOT, env=env, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr[-2000:]
    worst = float(res.stdout.split("MAX")[-1])
    assert worst <= 0.05


def test_cancel_while_making_the_heights_leaves_no_temporary_dem(scene):
    def ours():
        return sorted(n for n in (gdal.ReadDir("/vsimem/") or []) if n.startswith("rpcortho_dem_h_"))

    before = ours()
    seen = []

    def progress(fraction, message):
        seen.append(message)
        return "ellipsoidal heights" not in message

    with pytest.raises(ortho.WarpCancelledError):
        _plan(scene, scene["dem"], dem_heights="orthometric", geoid="egm96_15.gtx", progress=progress)
    assert any("ellipsoidal heights" in m for m in seen)
    import gc

    gc.collect()
    assert ours() == before


def test_the_lattice_of_n_is_checked_against_proj_and_dropped_when_off(scene, monkeypatch):
    """N by PROJ on a lattice of cell centres (bilinear between) equals PROJ at every cell
    within LATTICE_TOLERANCE_M; with a tolerance nothing meets, every cell is done by PROJ."""
    ds = gdal.Open(scene["dem_utm"])
    heights = dem_heights.DemHeights("orthometric", "egm96_15.gtx", "test")
    info = {}
    path = dem_heights.ellipsoidal_dem(ds, heights, info=info, lattice_m=60.0)
    lat = gdal.Open(path).ReadAsArray().astype(float)
    assert info["lattice_step_cells"] == 6 and info["max_interpolation_error_m"] <= 1e-3
    monkeypatch.setattr(dem_heights, "LATTICE_TOLERANCE_M", -1.0)
    info2 = {}
    path2 = dem_heights.ellipsoidal_dem(ds, heights, info=info2, lattice_m=60.0)
    assert info2["lattice_step_cells"] == 1
    full = gdal.Open(path2).ReadAsArray().astype(float)
    valid = full > -1000
    assert np.abs(lat - full)[valid].max() < 1e-3  # float32 storage: ~1e-5 m
    dem_heights.release(path)
    dem_heights.release(path2)
