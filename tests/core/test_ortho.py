"""core/ortho/ against GDAL itself: synthetic frame-photo RPCs over a DEM with relief.

The truth is GDAL: the exact GenImgProjTransformer (what the plain ``gdalwarp -rpc -to
RPC_DEM=…`` uses for every pixel), and the real warper run on a "coordinate image" whose
bands hold each pixel's own column and row, so the warped values *are* the source
coordinates the warper used (bilinear resampling reproduces a linear field exactly).
"""

from __future__ import annotations

import dataclasses
import math
import os

import numpy as np
import pytest
from osgeo import gdal, osr

import core.ortho as ortho
from core import OrientationError
from core.errors import InputError
from core.ortho import approx as ortho_approx
from core.ortho import verify, warp

LON0, LAT0 = 19.05, 47.50  # Budapest; EOV (EPSG:23700) target


def frame_rpc(
    width: int,
    height: int,
    gsd_m: float,
    scale: float,
    focal_mm: float = 152.4,
    h0: float = 200.0,
    kappa_deg: float = 3.0,
    tilt: tuple[float, float] = (0.012, -0.008),
    lon0: float = LON0,
    lat0: float = LAT0,
) -> dict:
    """GDAL RPC metadata of a near-vertical frame photo (a rational function of first order,
    which is what a pinhole camera is) with a small tilt, a rotation κ and a weak quadratic
    term; flying height above HEIGHT_OFF = focal × scale."""
    d = focal_mm / 1000.0 * scale
    mx = 111320.0 * math.cos(math.radians(lat0))
    my = 110574.0
    long_scale = width / 2 * gsd_m / mx * 1.15
    lat_scale = height / 2 * gsd_m / my * 1.15
    h_scale = 150.0
    kx = long_scale * mx / (gsd_m * width / 2)
    ky = lat_scale * my / (gsd_m * height / 2)
    k = math.radians(kappa_deg)
    a1, a2 = kx * math.cos(k), ky * math.sin(k)
    b1, b2 = kx * math.sin(k), -ky * math.cos(k)
    num_s = [0.0] * 20
    num_l = [0.0] * 20
    den = [0.0] * 20
    den[0], den[1], den[2], den[3] = 1.0, tilt[0], tilt[1], -h_scale / d
    num_s[1], num_s[2], num_s[7] = a1, a2, 0.004
    num_l[1], num_l[2], num_l[8] = b1, b2, -0.003

    def fmt(c):
        return " ".join(f"{v:.15e}" for v in c)

    return {
        "LINE_OFF": f"{height / 2 - 0.5}",
        "SAMP_OFF": f"{width / 2 - 0.5}",
        "LAT_OFF": f"{lat0}",
        "LONG_OFF": f"{lon0}",
        "HEIGHT_OFF": f"{h0}",
        "LINE_SCALE": f"{height / 2}",
        "SAMP_SCALE": f"{width / 2}",
        "LAT_SCALE": f"{lat_scale}",
        "LONG_SCALE": f"{long_scale}",
        "HEIGHT_SCALE": f"{h_scale}",
        "LINE_NUM_COEFF": fmt(num_l),
        "LINE_DEN_COEFF": fmt(den),
        "SAMP_NUM_COEFF": fmt(num_s),
        "SAMP_DEN_COEFF": fmt(den),
        "ERR_BIAS": "0.5",
        "ERR_RAND": "0.1",
    }


def write_dem(
    path: str,
    centre_xy: tuple[float, float],
    half_size_m: float,
    cell_m: float = 10.0,
    h0: float = 200.0,
    relief_m: float = 60.0,
    epsg: int = 23700,
    keep: str = "all",
) -> str:
    """A DEM with real relief (hills and a valley) in EPSG:`epsg`; ``keep="west"`` writes
    only its western 55 % (the rest nodata) to make a DEM that misses part of a footprint."""
    n = int(2 * half_size_m / cell_m)
    x = centre_xy[0] - half_size_m + (np.arange(n) + 0.5) * cell_m
    y = centre_xy[1] + half_size_m - (np.arange(n) + 0.5) * cell_m
    xx, yy = np.meshgrid(x - centre_xy[0], y - centre_xy[1])
    s = half_size_m
    z = (
        h0
        + relief_m * 0.5 * np.sin(xx / s * 2.3) * np.cos(yy / s * 1.7)
        + relief_m * np.exp(-((xx - 0.3 * s) ** 2 + (yy + 0.2 * s) ** 2) / (0.2 * s) ** 2)
        - 0.4 * relief_m * np.exp(-((xx + 0.4 * s) ** 2) / (0.1 * s) ** 2)
    ).astype(np.float32)
    if keep == "west":
        z[:, int(0.55 * n) :] = -9999.0
    ds = gdal.GetDriverByName("GTiff").Create(
        path, n, n, 1, gdal.GDT_Float32, ["TILED=YES", "COMPRESS=DEFLATE"]
    )
    ds.SetGeoTransform((centre_xy[0] - half_size_m, cell_m, 0.0, centre_xy[1] + half_size_m, 0.0, -cell_m))
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(epsg)
    ds.SetProjection(srs.ExportToWkt())
    band = ds.GetRasterBand(1)
    band.SetNoDataValue(-9999.0)
    band.WriteArray(z)
    ds = None
    return path


def eov(lon: float, lat: float) -> tuple[float, float]:
    src, dst = osr.SpatialReference(), osr.SpatialReference()
    src.ImportFromEPSG(4326)
    dst.ImportFromEPSG(23700)
    for s in (src, dst):
        s.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    x, y, _ = osr.CoordinateTransformation(src, dst).TransformPoint(lon, lat)
    return x, y


def make_scene(
    folder: str,
    width: int = 700,
    height: int = 660,
    gsd_m: float = 1.0,
    scale: float = 30000.0,
    dem_keep: str = "all",
    coordinate_bands: bool = False,
) -> dict:
    """A raster with frame RPCs (texture, or the coordinate image) and a DEM under it."""
    os.makedirs(folder, exist_ok=True)
    src = os.path.join(folder, "coords.tif" if coordinate_bands else "scan.tif")
    if coordinate_bands:
        ds = gdal.GetDriverByName("GTiff").Create(src, width, height, 2, gdal.GDT_Float64, ["TILED=YES"])
        cc, rr = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
        ds.GetRasterBand(1).WriteArray(cc)
        ds.GetRasterBand(2).WriteArray(rr)
    else:
        ds = gdal.GetDriverByName("GTiff").Create(src, width, height, 1, gdal.GDT_Byte, ["TILED=YES"])
        cc, rr = np.meshgrid(np.arange(width), np.arange(height))
        tex = 128 + 60 * np.sin(cc / 7.0) * np.cos(rr / 11.0) + 50 * ((cc // 40 + rr // 40) % 2)
        ds.GetRasterBand(1).WriteArray(np.clip(tex, 1, 255).astype(np.uint8))
    ds.SetMetadata(frame_rpc(width, height, gsd_m, scale), "RPC")
    ds = None
    centre = eov(LON0, LAT0)
    half = 0.75 * max(width, height) * gsd_m + 100.0
    dem = write_dem(os.path.join(folder, f"dem_{dem_keep}.tif"), centre, half, keep=dem_keep)
    return {"src": src, "dem": dem, "centre": centre, "folder": folder}


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    return make_scene(str(tmp_path_factory.mktemp("ortho")))


@pytest.fixture(scope="module")
def coord_scene(tmp_path_factory):
    return make_scene(str(tmp_path_factory.mktemp("ortho_coords")), coordinate_bands=True)


def _plan(scene, out="ortho.tif", **kw):
    kw.setdefault("target_crs", "EPSG:23700")
    return ortho.plan_orthorectify(scene["src"], scene["dem"], os.path.join(scene["folder"], out), **kw)


def _no_per_pixel(monkeypatch) -> None:
    """The per-pixel method (core/ortho/pixelmap.py, the default for nearest-neighbour
    resampling) stepped aside, so that the DEM grid and GDAL's -et, which serve the other
    resamplings, are tested as the plan chooses them."""
    from core.ortho import pixelmap

    monkeypatch.setattr(pixelmap, "pixel_map_unavailable", lambda plan, src: "it is switched off by the test")


@pytest.fixture
def no_per_pixel(monkeypatch):
    _no_per_pixel(monkeypatch)


# --- plan: GSD, footprint, options, command ------------------------------------------------


def test_gsd_estimate_matches_the_camera(scene):
    plan = _plan(scene)
    # The synthetic camera has 1.0 m pixels at HEIGHT_OFF; EOV's scale factor near Budapest
    # is ≈ 0.99993…1.0001, and the RPC's degree→metre conversion is spherical (≈ 0.3 %).
    assert plan.gsd_m == pytest.approx(1.0, rel=0.01)
    assert plan.resolution_m == pytest.approx(round(plan.gsd_m, 2))


def test_footprint_bounds_contain_all_valid_pixels(scene):
    plan = _plan(scene)
    xmin, ymin, xmax, ymax = plan.bounds
    w, h = plan.size
    assert 600 < w < 900 and 560 < h < 860
    # every source pixel lands inside the bounds (exact transformer, DEM heights)
    tr = gdal.Transformer(
        gdal.Open(scene["src"]), None, ["METHOD=RPC", f"DST_SRS={plan.target_wkt}", *plan.transformer_options]
    )
    pts = [(c, r, 0) for c in np.linspace(0, 700, 15) for r in np.linspace(0, 660, 15)]
    out, ok = tr.TransformPoints(0, pts)
    out = np.asarray(out)[np.asarray(ok, bool)]
    assert len(out) == len(pts)
    assert (out[:, 0] >= xmin).all() and (out[:, 0] <= xmax).all()
    assert (out[:, 1] >= ymin).all() and (out[:, 1] <= ymax).all()


def test_the_automatic_extent_is_a_multiple_of_the_largest_overview_factor(scene):
    """The footprint's extent (rounded out to the resolution) is widened on the right and at the
    bottom by fewer pixels than the largest overview factor, so every overview level halves the
    one above exactly; the top-left corner (the grid's origin) stays; not with overviews off or
    an extent the user gave."""
    from core.ortho import warp

    plan = _plan(scene)
    bare = _plan(scene, overviews=False)
    w, h = plan.size
    levels = warp._overview_levels(w, h)
    assert levels and w % levels[-1] == 0 and h % levels[-1] == 0
    bw, bh = bare.size
    assert 0 <= w - bw < levels[-1] and 0 <= h - bh < levels[-1] and (w, h) != (bw, bh)
    assert plan.bounds[0] == bare.bounds[0] and plan.bounds[3] == bare.bounds[3]
    assert any(n.startswith("extent: the footprint's widened") for n in plan.notes)
    given = _plan(scene, bounds=bare.bounds)
    assert given.size == bare.size


def test_transformer_options_for_each_height_mode():
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(23700)
    assert ortho.transformer_options("d.tif", srs, "consistent") == [
        "RPC_DEM=d.tif",
        "RPC_DEMINTERPOLATION=bilinear",
    ]
    # ellipsoidal: the DEM given holds ellipsoidal heights (core/ortho/dem_heights.py made them), so
    # GDAL is told to shift nothing — its own vertical shift is never used (GDAL 3.6.2 threads)
    ell = ortho.transformer_options("d.tif", srs, "ellipsoidal")
    assert "RPC_DEM_APPLY_VDATUM_SHIFT=FALSE" in ell and not any("RPC_DEM_SRS" in o for o in ell)
    compound = osr.SpatialReference()
    compound.SetFromUserInput("EPSG:23700+5773")
    assert "RPC_DEM_APPLY_VDATUM_SHIFT=FALSE" in ortho.transformer_options("d.tif", compound, "consistent")
    assert "RPC_DEM_MISSING_VALUE=150.000" in ortho.transformer_options("d.tif", srs, "consistent", 150.0)
    with pytest.raises(InputError):
        ortho.transformer_options("d.tif", srs, "orthometric")


def test_ellipsoidal_mode_moves_the_ground_by_the_geoid(scene):
    """With the DEM declared orthometric on EGM96 the plan's DEM holds H + N (N ≈ +43.8 m
    near Budapest): the image point of a ground point moves by N·r/D."""
    src = gdal.Open(scene["src"])
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(23700)
    x, y = scene["centre"]
    pts = [(x + 300.0, y + 200.0, 0.0)]
    res = {}
    for mode in ortho.HEIGHT_MODES:
        plan = _plan(scene, height_mode=mode, dem_heights="orthometric", geoid="egm96_15.gtx")
        tr = gdal.Transformer(
            src, None, ["METHOD=RPC", f"DST_SRS={srs.ExportToWkt()}", *plan.transformer_options]
        )
        (p,), ok = tr.TransformPoints(1, pts)
        assert ok[0]
        res[mode] = np.array(p[:2])
    shift_px = np.hypot(*(res["ellipsoidal"] - res["consistent"]))
    d = 0.1524 * 30000.0
    r = math.hypot(300.0, 200.0)
    assert shift_px == pytest.approx(43.8 * r / d, rel=0.1)  # ≈ 3.4 px


def test_gdalwarp_command_line_is_complete(scene):
    plan = _plan(scene)
    cmd = plan.gdalwarp_command()
    for piece in (
        "gdalwarp -rpc",
        f"-to RPC_DEM={scene['dem']}",
        "RPC_DEMINTERPOLATION=bilinear",
        "-t_srs EPSG:23700",
        "-te ",
        "-tr ",
        f"-et {plan.error_threshold_px:g}",
        "-multi",
        "NUM_THREADS=",
        f"-wm {ortho.DEFAULT_WARP_MEMORY_MB}",
        "COMPRESS=DEFLATE",
        "TILED=YES",
        scene["src"],
    ):
        assert piece in cmd


# --- the approximation error threshold ------------------------------------------------------


def test_default_uses_the_dem_grid_on_the_dem_cell_lines(scene, no_per_pixel):
    """DEM and output in EOV: the default plan evaluates the exact transform at nodes whose
    lines pass through the DEM cell centres (where GDAL's bilinear DEM has its kinks) and
    measures the deviation of the warp's own transformer from the exact one."""
    plan = _plan(scene)
    assert plan.method == "dem-grid" and plan.error_threshold_px == 0.0
    g = plan.grid.layout
    dem = gdal.Open(scene["dem"])
    dgt = dem.GetGeoTransform()
    res = plan.resolution_m
    for step, off, origin, dem_origin, cell in (
        (g.x_step_px, g.x_offset_px, plan.bounds[0], dgt[0], dgt[1]),
        (g.y_step_px, g.y_offset_px, -plan.bounds[3], -dgt[3], -dgt[5]),
    ):
        assert step <= ortho.GRID_STEP_LADDER_PX[0] and off <= 0.0
        # DEM centre lines, in output pixels, fall on node lines
        centres = ((dem_origin + (np.arange(5) + 10.5) * cell) - origin) / res
        k = (centres - off) / step
        assert np.abs(k - np.round(k)).max() < 1e-6
    dev = plan.deviation
    assert dev["method"] == "dem-grid" and dev["points"] > 10000
    assert ortho.deviation_acceptable(dev) and dev["max_px"] <= ortho.MAX_DEVIATION_PX
    assert dev["rms_px"] < dev["max_px"]


def _half_step_off(g):
    """The same node spacing shifted by half a step: the nodes no longer on the DEM's kink lines."""
    return dataclasses.replace(
        g,
        x_offset_px=g.x_offset_px - g.x_step_px / 2,
        y_offset_px=g.y_offset_px - g.y_step_px / 2,
        nx=g.nx + 1,
        ny=g.ny + 1,
    )


def test_dem_grid_off_the_cell_lines_is_visibly_worse(scene, no_per_pixel):
    """The measurement can fail: the same nodes shifted by half a step (no longer on the
    DEM's kink lines) deviate several times more."""
    plan = _plan(scene)
    good = plan.deviation["max_px"]
    plan.grid = ortho.compute_dem_grid(plan, gdal.Open(scene["src"]), _half_step_off(plan.grid.layout))
    shifted = ortho.grid_deviation(plan)["max_px"]
    assert shifted > 3 * good


def _reprojected_dem(scene, epsg: int) -> str:
    out = os.path.join(scene["folder"], f"dem_{epsg}.tif")
    if not os.path.exists(out):
        gdal.Warp(out, scene["dem"], dstSRS=f"EPSG:{epsg}", resampleAlg="bilinear")
    return out


def test_dem_in_another_crs_falls_back_to_a_verified_threshold(scene, no_per_pixel):
    """A DEM in Web Mercator: its cell lines are not output grid lines, so the plan uses
    GDAL's approximate transformer with the largest threshold whose measured maximum
    deviation is ≤ 0.05 px."""
    dem = _reprojected_dem(scene, 3857)
    plan = ortho.plan_orthorectify(
        scene["src"], dem, os.path.join(scene["folder"], "o3857.tif"), "EPSG:23700"
    )
    assert plan.method == "approx" and plan.grid is None
    assert 0 < plan.error_threshold_px <= ortho.DEFAULT_ERROR_THRESHOLD_PX
    dev = plan.deviation
    assert ortho.deviation_acceptable(dev) and dev["max_px"] <= ortho.MAX_DEVIATION_PX
    assert dev["rms_px"] < dev["p999_px"] <= dev["max_px"]
    assert dev["points"] > 10000
    assert any("approximate transformer" in n for n in plan.notes)


def test_chunk_widths_halve_the_output_width():
    assert ortho.chunk_widths(18559) == [18559, 9280, 4640, 2320]
    assert ortho.chunk_widths(700) == [700]


def test_replayed_approximation_detects_a_coarse_threshold(scene):
    """The replay must not be a check that cannot fail: at -et 0.5 px it reports deviations
    far above 0.05 px (the midpoint test misses the DEM's kinks: up to several pixels)."""
    plan = _plan(scene, error_threshold_px=0.5)
    assert plan.method == "approx"
    assert plan.deviation["max_px"] > 10 * ortho.MAX_DEVIATION_PX


def _warp_coordinates(scene, plan, et):
    out = os.path.join(scene["folder"], f"coords_et{et}.tif")
    kw = plan.warp_options_kwargs()
    kw.update(errorThreshold=et, resampleAlg="bilinear", dstNodata=-1, creationOptions=["TILED=YES"])
    kw.pop("dstAlpha")
    ds = gdal.Warp(out, scene["src"], options=gdal.WarpOptions(**kw))
    return ds.GetRasterBand(1).ReadAsArray(), ds.GetRasterBand(2).ReadAsArray()


def _valid(c0, r0, *more):
    v = (c0 > 1) & (r0 > 1) & (c0 < 699) & (r0 < 659)
    for c in more:
        v &= c > 0
    return v


def test_real_grid_warper_matches_the_exact_warp_everywhere(coord_scene, no_per_pixel):
    """The warped coordinate image gives the source position GDAL's warper used for each
    output pixel: through the DEM grid, every interior pixel of the whole output is within
    the bound of the exact (-et 0) warp, and the plan's measured deviation is what the real
    warper does."""
    plan = _plan(coord_scene)
    assert plan.method == "dem-grid"
    c0, r0 = _warp_coordinates(coord_scene, plan, 0.0)
    w, h = plan.size
    ds = gdal.GetDriverByName("MEM").Create("", w, h, 2, gdal.GDT_Float32)
    ds.SetGeoTransform(plan.geotransform)
    ds.SetProjection(plan.target_wkt)
    for b in (1, 2):
        ds.GetRasterBand(b).SetNoDataValue(-1)
    plan.nodata = -1
    assert warp._grid_warp_into(ds, plan, resampling="bilinear") is not None
    assert not ds.GetMetadata("GEOLOCATION")  # removed again
    c1, r1 = ds.GetRasterBand(1).ReadAsArray(), ds.GetRasterBand(2).ReadAsArray()
    valid = _valid(c0, r0, c1, r1)
    assert valid.sum() > 300000
    dev = np.hypot(c1 - c0, r1 - r0)[valid]
    assert dev.max() <= ortho.MAX_DEVIATION_PX
    assert dev.max() == pytest.approx(plan.deviation["max_px"], rel=1.0, abs=0.01)
    # a grid that misses the kink lines is measurably worse in the real warper too
    plan.grid = ortho.compute_dem_grid(plan, gdal.Open(coord_scene["src"]), _half_step_off(plan.grid.layout))
    warp._grid_warp_into(ds, plan, resampling="bilinear")
    c2, r2 = ds.GetRasterBand(1).ReadAsArray(), ds.GetRasterBand(2).ReadAsArray()
    v2 = valid & _valid(c0, r0, c2, r2)
    assert np.hypot(c2 - c0, r2 - r0)[v2].max() > 3 * dev.max()


def test_real_approximate_warper_stays_within_the_bound(coord_scene):
    """The fallback: with the threshold chosen on sampled rows, 99.9 % of the whole output
    is within 0.05 px of the exact warp and none beyond 0.1 px, and the replay of
    GDALApproxTransform in core/ortho/ is what the warper does, pixel for pixel."""
    plan = _plan(coord_scene, error_threshold_px=0.05, verify=False)
    et, sampled = ortho.choose_error_threshold(plan)
    assert 0 < et and sampled["max_px"] <= ortho.MAX_DEVIATION_PX
    c0, r0 = _warp_coordinates(coord_scene, plan, 0.0)
    c1, r1 = _warp_coordinates(coord_scene, plan, plan.error_threshold_px)
    # interior pixels only (bilinear needs both neighbours; edges mix in nodata)
    valid = _valid(c0, r0, c1, r1)
    assert valid.sum() > 300000
    dev = np.hypot(c1 - c0, r1 - r0)[valid]
    assert np.percentile(dev, 99.9) <= ortho.MAX_DEVIATION_PX
    assert dev.max() <= 2 * ortho.MAX_DEVIATION_PX
    w, h = plan.size
    rows = verify._exact_rows(plan, gdal.Open(coord_scene["src"]), h)
    xs = np.arange(w) + 0.5
    for j in range(0, h, 7):
        exact, ok, inside = rows[j]
        approx = ortho_approx._approx_row(xs, exact, plan.error_threshold_px)
        v = valid[j]
        if not v.any():
            continue
        assert np.abs(approx[v, 0] - c1[j][v]).max() < 1e-3
        assert np.abs(approx[v, 1] - r1[j][v]).max() < 1e-3
    # the exact warp itself equals the exact transformer
    src = gdal.Open(coord_scene["src"])
    dst = gdal.GetDriverByName("MEM").Create("", 1, 1)
    dst.SetGeoTransform(plan.geotransform)
    dst.SetProjection(plan.target_wkt)
    tr = gdal.Transformer(src, dst, ["METHOD=RPC", *plan.transformer_options])
    rows, cols = np.nonzero(valid)
    pick = np.linspace(0, len(rows) - 1, 200).astype(int)
    pts = [(cols[i] + 0.5, rows[i] + 0.5, 0.0) for i in pick]
    out, _ = tr.TransformPoints(1, pts)
    out = np.asarray(out)
    assert np.abs(out[:, 0] - c0[rows[pick], cols[pick]]).max() < 1e-3
    assert np.abs(out[:, 1] - r0[rows[pick], cols[pick]]).max() < 1e-3
    # a coarse threshold is visibly worse (the measurement can fail), and the replay of
    # GDAL's algorithm in core/ortho/ sees the same deviations as the real warper
    for et in (0.5, 0.05):
        c2, r2 = _warp_coordinates(coord_scene, plan, et)
        real = np.hypot(c2 - c0, r2 - r0)[valid & (c2 > 0)].max()
        plan.error_threshold_px = et
        replay = ortho.approximation_deviation(plan, rows=120)["max_px"]
        assert real > ortho.MAX_DEVIATION_PX
        assert 0.6 < replay / real < 1.5


def test_both_methods_make_the_same_bands_nodata_and_alpha(scene):
    """The DEM grid creates the output itself; it must make what gdalwarp makes with the
    logged -dstnodata / -dstalpha (here both asked)."""
    out = {}
    for et in (None, 0.02):
        plan = _plan(scene, out=f"nd_alpha_{et}.tif", nodata=7, alpha=True, error_threshold_px=et)
        ortho.run_orthorectify(plan)
        ds = gdal.Open(plan.output_path)
        out[plan.method] = (
            ds.RasterCount,
            ds.GetRasterBand(1).GetNoDataValue(),
            ds.GetRasterBand(2).GetColorInterpretation(),
            ds.GetRasterBand(1).DataType,
        )
    assert out["dem-grid"] == out["approx"] == (2, 7.0, gdal.GCI_AlphaBand, gdal.GDT_Byte)


# --- the run ---------------------------------------------------------------------------------


def test_run_writes_a_tiled_compressed_geotiff_with_overviews(scene):
    plan = _plan(scene)
    fractions = []
    res = ortho.run_orthorectify(plan, progress=lambda f, m: fractions.append(f) or True)
    ds = gdal.Open(res.output_path)
    assert (ds.RasterXSize, ds.RasterYSize) == plan.size
    assert ds.GetGeoTransform() == pytest.approx(plan.geotransform)
    srs = ds.GetSpatialRef()
    assert srs.GetAuthorityCode(None) == "23700"
    band = ds.GetRasterBand(1)
    assert band.GetBlockSize() == [512, 512]
    assert ds.GetMetadata("IMAGE_STRUCTURE").get("COMPRESSION") == "DEFLATE"
    assert band.GetOverviewCount() >= 1
    assert band.GetNoDataValue() == 0
    arr = band.ReadAsArray()
    assert 0.5 < (arr > 0).mean() < 1.0
    assert fractions and fractions[-1] == 1.0 and all(0 <= f <= 1 for f in fractions)
    assert not [f for f in os.listdir(scene["folder"]) if ".part" in f]


def test_ortho_matches_the_plain_exact_warp(scene):
    """Our fast warp against gdalwarp's exact path on the same grid: near-identical pixels."""
    plan = _plan(scene, out="fast.tif", resampling="near", overviews=False)
    ortho.run_orthorectify(plan)
    kw = plan.warp_options_kwargs()
    kw.update(errorThreshold=0.0, multithread=False, warpOptions=[])
    exact = gdal.Warp(
        os.path.join(scene["folder"], "exact.tif"), scene["src"], options=gdal.WarpOptions(**kw)
    )
    a = gdal.Open(plan.output_path).ReadAsArray()
    b = exact.ReadAsArray()
    both = (a > 0) & (b > 0)
    assert both.sum() > 300000
    assert (a[both] == b[both]).mean() > 0.97


def test_cog_option(scene):
    plan = _plan(scene, out="cog.tif", cog=True)
    ortho.run_orthorectify(plan)
    ds = gdal.Open(plan.output_path)
    assert ds.GetMetadata("IMAGE_STRUCTURE").get("LAYOUT") == "COG"
    assert ds.GetRasterBand(1).GetOverviewCount() >= 1


def test_cancel_leaves_nothing_at_the_final_path(scene):
    out = os.path.join(scene["folder"], "cancelled.tif")
    plan = _plan(scene, out="cancelled.tif")
    calls = []

    def progress(f, m):
        calls.append(f)
        return f < 0.2

    with pytest.raises(ortho.WarpCancelledError, match="cancelled"):
        ortho.run_orthorectify(plan, progress=progress)
    assert not os.path.exists(out)
    assert not [f for f in os.listdir(scene["folder"]) if ".part" in f]
    assert any(f >= 0.2 for f in calls) and max(calls) < 1.0


def test_cancel_keeps_an_existing_output(scene):
    out = os.path.join(scene["folder"], "existing.tif")
    with open(out, "wb") as f:
        f.write(b"previous result")
    plan = _plan(scene, out="existing.tif")
    with pytest.raises(ortho.WarpCancelledError):
        ortho.run_orthorectify(plan, progress=lambda f, m: f < 0.3)
    with open(out, "rb") as f:
        assert f.read() == b"previous result"


def _vsimem_files() -> list:
    return [n for n in (gdal.ReadDirRecursive("/vsimem/") or []) if "rpcortho" in n]


@pytest.mark.parametrize("case", ["per-pixel", "dem-grid", "approx", "explicit-et"])
def test_planning_reports_progress_and_cancels_at_any_moment(scene, case, monkeypatch):
    """Regression (issue 10 §5, issue 12): the planning (checks, footprint, exact nodes,
    verification on whole rows) took seconds with no progress and ignored cancel. Now the
    fraction moves through it, and a cancel at any call stops it at that call."""
    kw = {}
    dem = scene["dem"]
    if case in ("dem-grid", "approx"):
        _no_per_pixel(monkeypatch)
    if case == "approx":
        dem = _reprojected_dem(scene, 3857)  # not the target's grid: the verified -et ladder
    if case == "explicit-et":
        kw["error_threshold_px"] = 0.05  # verified on whole rows
    out = os.path.join(scene["folder"], f"planned_{case}.tif")

    def plan(progress):
        return ortho.plan_orthorectify(scene["src"], dem, out, "EPSG:23700", progress=progress, **kw)

    calls = []
    p = plan(lambda f, m: calls.append(f) or True)
    assert p.method == {"per-pixel": "per-pixel", "dem-grid": "dem-grid"}.get(case, "approx")
    assert calls[0] == 0.0 and calls[-1] == 1.0
    assert all(b >= a for a, b in zip(calls, calls[1:])), "progress never goes back"
    # it moves during the work, not only at the ends: rows and node batches report
    inner = sorted({round(f, 3) for f in calls if 0.1 < f < 0.99})
    assert len(calls) >= 30 and len(inner) >= 10, (len(calls), inner[:5])
    n = len(calls)
    assert not _vsimem_files()
    for stop_at in sorted({1, 2, n // 3, (2 * n) // 3, n}):
        seen = []

        def progress(f, m, seen=seen, stop_at=stop_at):
            seen.append(f)
            return len(seen) < stop_at

        with pytest.raises(ortho.WarpCancelledError, match="cancelled"):
            plan(progress)
        assert len(seen) == stop_at, "stopped at the first call that said cancel"
        assert not os.path.exists(out)
        assert not [f for f in os.listdir(scene["folder"]) if ".part" in f]
        assert not _vsimem_files(), "no in-memory files of the DEM grid left"


def test_planning_without_progress_is_unchanged(scene):
    """Without a progress callback the plan is the same (ticks are no-ops)."""
    a = _plan(scene, out="same.tif")
    b = _plan(scene, out="same.tif", progress=lambda f, m: True)
    assert a.method == b.method and a.deviation == b.deviation and a.bounds == b.bounds


# --- bad inputs ------------------------------------------------------------------------------


def test_raster_without_rpcs(scene, tmp_path):
    plain = str(tmp_path / "plain.tif")
    gdal.GetDriverByName("GTiff").Create(plain, 10, 10, 1)
    with pytest.raises(InputError, match="raster has no RPC metadata"):
        ortho.plan_orthorectify(plain, scene["dem"], str(tmp_path / "o.tif"), "EPSG:23700")


def test_dem_missing_part_of_the_footprint(tmp_path):
    sc = make_scene(str(tmp_path), dem_keep="west")
    with pytest.raises(InputError) as e:
        _plan(sc)
    msg = str(e.value)
    assert "the DEM covers" in msg and "% of the image footprint" in msg
    pct = float(msg.split("the DEM covers ")[1].split(" %")[0])
    assert 35 < pct < 75
    missing = msg.split("missing: ")[1]
    assert "east" in missing and "north-west" not in missing and "west edge" not in missing
    assert "constant height" in msg
    # fall back to a constant height only when asked
    plan = _plan(sc, dem_missing_height_m=200.0)
    assert "RPC_DEM_MISSING_VALUE=200.000" in plan.transformer_options
    assert any("constant height" in n for n in plan.notes)


def test_output_in_a_missing_folder(scene, tmp_path):
    with pytest.raises(InputError, match="does not exist"):
        ortho.plan_orthorectify(
            scene["src"], scene["dem"], str(tmp_path / "no" / "such" / "o.tif"), "EPSG:23700"
        )


@pytest.mark.parametrize("crs", ["EPSG:4978", "+proj=airy +lat_0=47 +lon_0=19 +datum=WGS84 +units=m"])
def test_target_crs_without_inverse(scene, crs):
    with pytest.raises(InputError, match="geocentric|no inverse"):
        _plan(scene, target_crs=crs)


def test_unknown_crs_and_out_of_range_parameters(scene):
    with pytest.raises(InputError, match="unknown CRS"):
        _plan(scene, target_crs="EPSG:999999")
    with pytest.raises(InputError, match="threshold"):
        _plan(scene, error_threshold_px=5.0)
    with pytest.raises(InputError, match="resampling"):
        _plan(scene, resampling="magic")
    assert issubclass(ortho.WarpCancelledError, OrientationError)


def _number_after(msg: str, before: str) -> float:
    return float(msg.split(before, 1)[1].split()[0].rstrip(",)"))


def test_a_resolution_in_the_wrong_unit_is_refused_naming_the_mistake(scene):
    """The scene's GSD is 1.0 m (test_gsd_estimate_matches_the_camera).  1e-6 (a pixel of
    ≈ 0.1 m given in degrees) for EOV, in metres, is a millionth of it; 1.0 (a metre given
    for EPSG:4326, in degrees) is ≈ 1e5 GSDs.  Both are refused in the planner, before any
    footprint or warp, with the value, the unit, the GSD in metres and the likely mistake."""
    with pytest.raises(InputError) as e:
        _plan(scene, resolution_m=1e-6)
    msg = str(e.value)
    assert "the resolution 1e-06 metre is 1e+06 times finer than the scan's GSD" in msg
    assert _number_after(msg, "≈ ") == pytest.approx(1.0, rel=0.01)  # metres on the ground
    assert "did you give degrees?" in msg and "or 0 for the GSD" in msg
    assert _number_after(msg, "between ") == pytest.approx(0.01, rel=0.01)
    assert _number_after(msg, " and ") == pytest.approx(1000.0, rel=0.01)

    with pytest.raises(InputError) as e:
        _plan(scene, target_crs="EPSG:4326", resolution_m=1.0)
    msg = str(e.value)
    assert "the resolution 1 degree is" in msg and "times coarser than the scan's GSD" in msg
    # the GSD in degrees: 1 m over a degree's length (lat 47.5°: 111.32 km × √cos φ of the area)
    gsd_deg = _number_after(msg, "GSD (")
    assert gsd_deg == pytest.approx(1.0 / (111_320.0 * math.sqrt(math.cos(math.radians(47.5)))), rel=0.02)
    assert _number_after(msg, "≈ ") == pytest.approx(1.0, rel=0.02)
    assert "did you give metres?" in msg and "geographic, its resolution's unit is the degree" in msg


def test_resolutions_within_the_bounds_are_planned(scene):
    """GSD/50 and GSD × 500 are odd but legitimate: planned (on a small extent)."""
    x, y = scene["centre"]
    fine = _plan(
        scene, resolution_m=0.02, bounds=(x - 5, y - 5, x + 5, y + 5), error_threshold_px=0.05, verify=False
    )
    assert fine.size == (500, 500)
    coarse = _plan(scene, resolution_m=500.0, error_threshold_px=0.05, verify=False)
    assert coarse.resolution_m == 500.0 and max(coarse.size) <= 3


def test_height_mode_recorded_by_rpc_io_is_used(scene, tmp_path):
    """A raster whose metadata says its RPCs are ellipsoidal (core/rpc/io.HeightMode) is
    orthorectified with the DEM taken as orthometric on the recorded geoid grid (made
    ellipsoidal by core/ortho/dem_heights.py), unless the caller says otherwise."""
    from core.rpc.io import HeightMode

    vrt = str(tmp_path / "ellipsoidal.vrt")
    ds = gdal.Translate(vrt, scene["src"], format="VRT")
    ds.SetMetadata(gdal.Open(scene["src"]).GetMetadata("RPC"), "RPC")
    for k, v in HeightMode("ellipsoidal", "egm96_15.gtx").to_metadata().items():
        ds.SetMetadataItem(k, v)
    ds = None
    plan = ortho.plan_orthorectify(
        vrt, scene["dem"], str(tmp_path / "o.tif"), "EPSG:23700", error_threshold_px=0.05
    )
    assert plan.height_mode == "ellipsoidal"
    assert plan.dem_heights.kind == "orthometric" and plan.dem_heights.geoid == "egm96_15.gtx"
    assert f"RPC_DEM={plan.height_dem.path}" in plan.transformer_options
    assert not any("RPC_DEM_SRS" in o for o in plan.transformer_options)
    assert any("recorded in the RPC raster's metadata" in n for n in plan.notes)
    plan = ortho.plan_orthorectify(
        vrt,
        scene["dem"],
        str(tmp_path / "o.tif"),
        "EPSG:23700",
        height_mode="consistent",
        error_threshold_px=0.05,
    )
    assert plan.height_mode == "consistent" and not any("RPC_DEM_SRS" in o for o in plan.transformer_options)
