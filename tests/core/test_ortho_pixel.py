"""core/ortho/pixelmap.py + pixelwarp.py (issue 12): the per-pixel method against GDAL itself.

The truth is the published command's exact warp (``gdalwarp -rpc -to RPC_DEM=… -et 0 -r near``)
and GDAL's exact RPC transformer — never our own formulas: the coordinate image (each source
pixel holds its own centre's column and row) warped by both says which source pixel each
output pixel took; DEMs aligned with the target, in EPSG:4326 and in UTM (oblique cell lines).
Branches of the method's choice are forced and their logged reason checked."""

from __future__ import annotations

import os

import numpy as np
import pytest
from osgeo import gdal

import core.ortho as ortho
from core.ortho import pixelmap, verify
from core.ortho.inputs import _srs, _transform
from tests.core.test_ortho import _reprojected_dem, make_scene

DEMS = (None, 4326, 32634)


@pytest.fixture(scope="module")
def coord_scene(tmp_path_factory):
    return make_scene(str(tmp_path_factory.mktemp("pixel_coords")), coordinate_bands=True)


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    return make_scene(str(tmp_path_factory.mktemp("pixel")))


def _dem(scene, epsg):
    return scene["dem"] if epsg is None else _reprojected_dem(scene, epsg)


def _plan(scene, epsg=None, out="pixel.tif", **kw):
    return ortho.plan_orthorectify(
        scene["src"], _dem(scene, epsg), os.path.join(scene["folder"], out), "EPSG:23700", **kw
    )


def _geometry_note(plan) -> str:
    notes = [n for n in plan.notes if n.startswith("geometry:")]
    assert len(notes) == 1, plan.notes
    return notes[0]


@pytest.mark.parametrize("epsg", DEMS)
def test_positions_match_gdal_s_exact_transformer_at_random_pixels(scene, epsg):
    """Our source position of output pixels anywhere (random, not the verification's rows or
    cell centres) against GDAL's exact RPC + DEM transformer: within twice the interpolation
    budget (PIXEL_MAP_TARGET_PX = 0.01 px, a fifth of the advertised bound)."""
    plan = _plan(scene, epsg, out=f"pos_{epsg}.tif")
    assert plan.method == "per-pixel" and plan.error_threshold_px == 0.0
    pm = plan.pixel_map
    w, h = plan.size
    rng = np.random.default_rng(7)
    xs, ys = rng.integers(0, w, 3000), rng.integers(0, h, 3000)
    exact, ok = _transform(
        verify._output_transformer(plan, gdal.Open(scene["src"])), 1, np.column_stack([xs + 0.5, ys + 0.5])
    )
    ours = np.array([[a[0, 0] for a in pm.coords(int(x), int(y), 1, 1)] for x, y in zip(xs, ys)])
    both = ok & (ours[:, 2] > 0)
    assert both.sum() > 2500 and not (ok & ~(ours[:, 2] > 0)).any()
    d = np.hypot(ours[both, 0] - exact[both, 0], ours[both, 1] - exact[both, 1])
    assert d.max() <= pixelmap.PIXEL_MAP_TARGET_PX * 2
    assert plan.deviation["max_px"] <= pixelmap.PIXEL_MAP_TARGET_PX * 2


@pytest.mark.parametrize("epsg", DEMS)
def test_warp_takes_the_source_pixels_of_the_exact_warp(coord_scene, epsg):
    """The orthophoto of the coordinate image by our per-pixel warp against the published
    command's exact warp (-et 0, -r near) on the same grid: the same source pixel (and the same
    valid pixels) everywhere except where the exact position is within twice the interpolation
    budget (PIXEL_MAP_TARGET_PX) of a pixel edge, a tie that so small a difference can flip."""
    plan = _plan(coord_scene, epsg, out=f"cw_{epsg}.tif", nodata=-1.0, overviews=False)
    assert plan.method == "per-pixel"
    ortho.run_orthorectify(plan)
    ours = gdal.Open(plan.output_path).ReadAsArray()
    ref_path = os.path.join(coord_scene["folder"], f"cw_ref_{epsg}.tif")
    kw = plan.warp_options_kwargs()
    kw.update(errorThreshold=0.0, creationOptions=["TILED=YES"], multithread=False)
    ref = gdal.Warp(ref_path, coord_scene["src"], options=gdal.WarpOptions(**kw)).ReadAsArray()
    valid_ours, valid_ref = ours[0] != -1, ref[0] != -1
    assert valid_ref.sum() > 300000
    differ = (valid_ours != valid_ref) | (valid_ref & ((ours[0] != ref[0]) | (ours[1] != ref[1])))
    assert 0 < differ.sum() < 0.01 * valid_ref.sum()
    # where they differ (the pixel taken, or nodata at the image's edge), the exact position
    # is within twice the interpolation budget of a pixel edge: a tie, not a misplacement
    j, i = np.nonzero(differ)
    tr = verify._output_transformer(plan, gdal.Open(coord_scene["src"]))
    exact, ok = _transform(tr, 1, np.column_stack([i + 0.5, j + 0.5]))
    assert ok.all()
    edge = np.abs(exact - np.round(exact)).min(axis=1)
    assert edge.max() <= 2 * pixelmap.PIXEL_MAP_TARGET_PX


def test_planning_never_costs_more_than_the_exact_rows_and_the_lattice(scene, monkeypatch):
    """One map built at the spacing that verifies (the error goes with the spacing squared, so
    the spacing jumps there), one set of exact sample rows; the reason names the measured
    bound."""
    built: list = []
    real = pixelmap.build_pixel_map
    monkeypatch.setattr(
        pixelmap, "build_pixel_map", lambda p, s, step: built.append(step) or real(p, s, step)
    )
    rows: list = []
    real_rows = verify._exact_rows
    monkeypatch.setattr(pixelmap, "_exact_rows", lambda p, s, n: rows.append(n) or real_rows(p, s, n))
    plan = _plan(scene, 4326, out="cost.tif")
    assert plan.method == "per-pixel" and len(rows) == 1 and len(built) <= 3
    assert built[0] == pixelmap.PIXEL_MAP_STEP_PX and plan.pixel_map.step_px == built[-1]
    note = _geometry_note(plan)
    assert "the exact RPC + DEM transform at every output pixel" in note
    assert f"nodes every {plan.pixel_map.step_px} px" in note and "lattice-cell centres" in note


def test_another_resampling_uses_the_other_methods_with_the_reason(scene):
    plan = _plan(scene, out="bil.tif", resampling="bilinear")
    assert plan.method == "dem-grid"
    note = _geometry_note(plan)
    assert "not per pixel because the resampling is bilinear" in note


def test_a_dem_with_holes_under_the_output_is_named(scene, tmp_path):
    """A DEM cell without data under the output grid (not under the image): GDAL's rules for
    it are not replicated, so the per-pixel method steps aside and says why."""
    path = str(tmp_path / "dem_hole.tif")
    ds = gdal.Translate(path, scene["dem"])
    band = ds.GetRasterBand(1)
    z = band.ReadAsArray()
    z[0:3, 0:3] = band.GetNoDataValue()  # the DEM's corner: under the output's corner only
    band.WriteArray(z)
    ds = None
    plan = ortho.plan_orthorectify(scene["src"], path, str(tmp_path / "o.tif"), "EPSG:23700")
    note = _geometry_note(plan)
    if plan.method == "per-pixel":  # the corner is outside the window the output needs
        assert plan.pixel_map.dem.min() > -9999
    else:
        assert "cells without data under the output" in note


def test_a_failing_verification_falls_back_with_the_true_reason(scene, monkeypatch):
    real = pixelmap.pixel_map_deviation
    monkeypatch.setattr(pixelmap, "pixel_map_deviation", lambda p, rows: {**real(p, rows), "max_px": 0.2})
    plan = _plan(scene, 4326, out="fail.tif")
    assert plan.method == "approx" and plan.pixel_map is None
    note = _geometry_note(plan)
    assert "not per pixel because the per-pixel exact positions did not verify (max 0.2000 px" in note


def test_cancel_while_building_the_map(scene):
    seen = []

    def progress(f, msg):
        seen.append(msg)
        return msg != "the per-pixel map"

    with pytest.raises(ortho.WarpCancelledError, match="cancelled"):
        _plan(scene, 4326, out="cancel.tif", progress=progress)
    assert seen[-1] == "the per-pixel map"


def test_cancel_while_warping_leaves_nothing(scene):
    plan = _plan(scene, 32634, out="cancel_warp.tif")
    assert plan.method == "per-pixel"
    with pytest.raises(ortho.WarpCancelledError):
        ortho.run_orthorectify(plan, progress=lambda f, m: f < 0.3)
    assert not os.path.exists(plan.output_path)
    assert not [n for n in os.listdir(scene["folder"]) if n.startswith(".cancel_warp")]


@pytest.mark.parametrize("side", ["west", "south"])
def test_a_dem_ending_in_the_footprint_s_outer_half_cell(scene, tmp_path, side):
    """A DEM cut so that its edge lies a quarter cell beyond the footprint's edge: the scan's
    edge pixels fall in the DEM's outer half cell, where GDAL 3.6 still gives heights by its own
    rules (extrapolated on the west and north, the nearest cell on the east and south:
    core/ortho/demedge.py).  The per-pixel method replicates them: it is chosen, verified with
    no pixel transformed by one and not the other, and equals GDAL's exact transformer there.
    Before, those pixels were off the DEM for it and the method fell back (mismatches)."""
    full = _plan(scene, out=f"edge_full_{side}.tif")
    fx0, fy0, fx1, fy1 = footprint = ortho.footprint_bounds(
        gdal.Open(scene["src"]), _srs(full.target_wkt), full.transformer_options
    )
    gt = gdal.Open(scene["dem"]).GetGeoTransform()
    cell = gt[1]
    x0, y0, x1, y1 = fx0 - 40 * cell, fy0 - 40 * cell, fx1 + 40 * cell, fy1 + 40 * cell
    if side == "west":
        x0 = fx0 - 0.25 * cell
    else:
        y0 = fy0 - 0.25 * cell
    dem = str(tmp_path / f"dem_{side}.tif")
    assert gdal.Warp(
        dem, scene["dem"], outputBounds=(x0, y0, x1, y1), xRes=cell, yRes=cell, resampleAlg="bilinear"
    )
    plan = ortho.plan_orthorectify(
        scene["src"], dem, os.path.join(scene["folder"], f"edge_{side}.tif"), "EPSG:23700", bounds=footprint
    )
    assert plan.method == "per-pixel", plan.notes
    assert plan.deviation["mismatches"] == 0 and plan.deviation["max_px"] <= pixelmap.PIXEL_MAP_TARGET_PX * 2
    # the pixels whose DEM position lies in the outer half cell, against GDAL's exact transformer
    pm = plan.pixel_map
    w, h = plan.size
    col, row, ok = pm.coords(0, 0, w, h)
    dgt = gdal.Open(dem).GetGeoTransform()
    xs = plan.bounds[0] + (np.arange(w) + 0.5) * plan.resolution_m
    ys = plan.bounds[3] - (np.arange(h) + 0.5) * plan.resolution_m
    u = (xs - dgt[0]) / dgt[1]
    v = (ys - dgt[3]) / dgt[5]
    if side == "west":
        j, i = np.nonzero(np.broadcast_to((u < 0.5)[None, :], (h, w)))
    else:
        rows_d = gdal.Open(dem).RasterYSize
        j, i = np.nonzero(np.broadcast_to((v > rows_d - 0.5)[:, None], (h, w)))
    inside = (
        (col[j, i] >= 0)
        & (row[j, i] >= 0)
        & (col[j, i] < pm.source_size[0])
        & (row[j, i] < pm.source_size[1])
    )
    j, i = j[inside & ok[j, i]], i[inside & ok[j, i]]
    assert len(j) > 20
    exact, good = _transform(
        verify._output_transformer(plan, gdal.Open(scene["src"])), 1, np.column_stack([i + 0.5, j + 0.5])
    )
    assert good.all()
    d = np.hypot(col[j, i] - exact[:, 0], row[j, i] - exact[:, 1])
    assert d.max() <= pixelmap.PIXEL_MAP_TARGET_PX * 2
