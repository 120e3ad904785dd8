"""core/ortho/: which geometry method the plan chooses, why (the logged reason must be the
true cause), one acceptance threshold (MAX_DEVIATION_PX) everywhere, and a bounded search
(issue 12).  Branches are forced by replacing the measured deviation with a given one; what is
asserted is the choice, the reason and how many candidates were computed and measured."""

from __future__ import annotations

import os
import re

import numpy as np
import pytest
from osgeo import gdal

import core.ortho as ortho
from core.ortho import approx, demgrid, verify
from tests.core.test_ortho import _no_per_pixel, _reprojected_dem, make_scene

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    return make_scene(str(tmp_path_factory.mktemp("ortho_choice")))


@pytest.fixture(autouse=True)
def _grid_and_et_only(monkeypatch):
    """These tests are about the DEM grid and GDAL's -et (the methods of the other resamplings):
    the per-pixel method (tests/core/test_ortho_pixel.py) steps aside."""
    _no_per_pixel(monkeypatch)


def _plan(scene, dem=None, out="choice.tif", **kw):
    return ortho.plan_orthorectify(
        scene["src"], dem or scene["dem"], os.path.join(scene["folder"], out), "EPSG:23700", **kw
    )


def _geometry_note(plan) -> str:
    notes = [n for n in plan.notes if n.startswith("geometry:")]
    assert len(notes) == 1, plan.notes
    return notes[0]


def _forced_grid_deviation(monkeypatch, max_px: float, calls: list) -> None:
    """The DEM grid's measured deviation (real measurement, its maximum replaced)."""
    real = demgrid._grid_deviation

    def fake(plan, rows_data):
        calls.append(plan.grid.layout)
        return {**real(plan, rows_data), "max_px": max_px}

    monkeypatch.setattr(demgrid, "_grid_deviation", fake)


def _forced_approx_deviation(monkeypatch, max_of_et, calls: list) -> None:
    """The -et replay's measured maximum as a function of the threshold (no replay run)."""

    def fake(rows_data, width, et):
        calls.append(et)
        return verify._deviation_stats([np.array([max_of_et(et)])], len(rows_data), et)

    monkeypatch.setattr(approx, "_deviation", fake)


def test_grid_inside_the_advertised_bound_is_accepted(scene, monkeypatch):
    """Regression (issue 12, the DMC frame): the DEM grid measured 0.0318 px, inside the
    advertised 0.05 px, was rejected by an internal 0.03 px acceptance and the plan fell back
    to a 10× slower -et with a false reason. One threshold now: MAX_DEVIATION_PX."""
    calls: list = []
    _forced_grid_deviation(monkeypatch, 0.0318, calls)
    plan = _plan(scene)
    assert plan.method == "dem-grid" and plan.error_threshold_px == 0.0
    assert plan.deviation["max_px"] == 0.0318 and len(calls) == 1
    note = _geometry_note(plan)
    assert "0.0318 px ≤ 0.05 px" in note and "north-up grid in the target CRS" in note
    assert "not a north-up" not in note


def test_grid_failing_its_verification_falls_back_with_the_true_reason(scene, monkeypatch):
    """Regression (issue 12): an aligned DEM whose grid does not verify is reported as such
    (not 'the DEM is not a north-up grid'); node spacings giving the same layout are computed
    once; the exact sample rows are computed once for both methods."""
    dem = gdal.Open(scene["dem"])
    base = _plan(scene, error_threshold_px=0.05, verify=False)
    layouts = []
    for step in ortho.GRID_STEP_LADDER_PX:
        lay = ortho.dem_grid_layout(base, dem, step)
        if lay not in layouts:
            layouts.append(lay)
    # 10 m DEM cells at 1 m: 20 and 10 px both keep the cell whole, 5 px halves it
    assert len(layouts) == 2 < len(ortho.GRID_STEP_LADDER_PX)
    computed, measured, rows = [], [], []
    real_nodes, real_rows = demgrid.compute_dem_grid, verify._exact_rows
    monkeypatch.setattr(
        demgrid, "compute_dem_grid", lambda p, s, lay: computed.append(lay) or real_nodes(p, s, lay)
    )
    for module in (demgrid, approx):  # the callers of _exact_rows
        monkeypatch.setattr(module, "_exact_rows", lambda p, s, n: rows.append(n) or real_rows(p, s, n))
    _forced_grid_deviation(monkeypatch, 0.08, measured)
    plan = _plan(scene)
    assert computed == layouts and measured == layouts
    assert len(rows) == 1, "the sample rows serve the grid and the -et ladder"
    assert plan.method == "approx" and plan.grid is None
    assert ortho.deviation_acceptable(plan.deviation) or plan.error_threshold_px == 0.0
    note = _geometry_note(plan)
    assert "north-up grid in the target CRS but the nodes on its cell lines verified above 0.05 px" in note
    assert note.count("0.0800 px") == 2 and "not a north-up" not in note


def test_dem_in_another_crs_is_named(scene, monkeypatch):
    """A DEM in Web Mercator: the reason names its CRS and the target's, no nodes computed."""
    monkeypatch.setattr(approx, "ET_MAX_VERIFICATIONS", 1, raising=False)  # the ladder: below
    computed: list = []
    monkeypatch.setattr(demgrid, "compute_dem_grid", lambda *a: computed.append(a))
    plan = _plan(scene, dem=_reprojected_dem(scene, 3857), out="o3857.tif")
    assert plan.method == "approx" and not computed
    note = _geometry_note(plan)
    assert "the DEM is in another CRS (EPSG:3857) than the target (EPSG:23700)" in note


def test_rotated_dem_is_named(scene, monkeypatch):
    """A DEM in the target CRS with a rotated geotransform: the reason says so."""
    path = os.path.join(scene["folder"], "dem_rotated.tif")
    ds = gdal.Translate(path, scene["dem"])
    gt = list(ds.GetGeoTransform())
    gt[2], gt[4] = 0.02, 0.02  # a small rotation: still covers the footprint
    ds.SetGeoTransform(gt)
    ds = None
    monkeypatch.setattr(approx, "ET_MAX_VERIFICATIONS", 1, raising=False)
    plan = _plan(scene, dem=path, out="orot.tif")
    assert plan.method == "approx"
    note = _geometry_note(plan)
    assert "the DEM's geotransform is rotated (not north-up)" in note and "another CRS" not in note


def test_explicit_threshold_is_named(scene):
    plan = _plan(scene, error_threshold_px=0.05)
    assert plan.method == "approx" and plan.error_threshold_px == 0.05 and plan.verifications == 1
    note = _geometry_note(plan)
    assert "-et 0.05 px was asked" in note
    assert f"measured max {plan.deviation['max_px']:.4f} px" in note


def test_no_fast_method_verifies_falls_back_to_the_exact_warp_at_once(scene, monkeypatch):
    """Regression (issue 12, the QuickBird scene): when nothing verifies, the plan spent 6–20 s
    replaying the whole -et ladder (10 thresholds) before using the exact transform anyway.
    Now the exact transform follows after at most two replays, with the true reason."""
    grid_calls: list = []
    _forced_grid_deviation(monkeypatch, 1.0, grid_calls)
    et_calls: list = []
    _forced_approx_deviation(monkeypatch, lambda et: 1.0, et_calls)
    plan = _plan(scene)
    # 1 px at the coarsest spacing: half as far apart would still miss by ~0.25 px: not computed
    assert len(grid_calls) == 1
    assert plan.method == "approx" and plan.error_threshold_px == 0.0
    assert plan.gdalwarp_command().count("-et 0 ") == 1
    assert 1 <= len(et_calls) <= 2 and plan.verifications == len(et_calls)
    assert et_calls[0] == ortho.ERROR_THRESHOLD_LADDER_PX[0]
    note = _geometry_note(plan)
    assert "the exact transform at every output pixel" in note
    assert "no -et verified ≤ 0.05 px" in note and "-et 0.05: max 1.0000 px" in note
    assert "nodes on its cell lines verified above 0.05 px (1.0000 px" in note
    assert "finer nodes not tried" in note


@pytest.mark.parametrize("slope", [4.0, 1.45, 0.9])
def test_bounded_ladder_finds_the_same_threshold_as_the_full_ladder(scene, monkeypatch, slope):
    """The jump by the measured trend skips only rungs that fail: with the maximum deviation
    proportional to the threshold it lands on the largest passing rung, in ≤ 3 replays."""
    dem = _reprojected_dem(scene, 3857)
    calls: list = []
    _forced_approx_deviation(monkeypatch, lambda et: slope * et, calls)
    plan = _plan(scene, dem=dem, out="oslope.tif")
    best = max(et for et in ortho.ERROR_THRESHOLD_LADDER_PX if slope * et <= ortho.MAX_DEVIATION_PX)
    assert plan.error_threshold_px == best
    assert len(calls) <= ortho.ET_MAX_VERIFICATIONS and calls[-1] == best
    assert f"-et {best:g} px verified at max {slope * best:.4f} px" in _geometry_note(plan)


def test_a_deviation_that_does_not_shrink_stops_the_ladder(scene, monkeypatch):
    """A floor (the deviation does not follow the threshold down): exact after two replays."""
    calls: list = []
    _forced_approx_deviation(monkeypatch, lambda et: 0.06 + 0.2 * et, calls)
    plan = _plan(scene, dem=_reprojected_dem(scene, 3857), out="ofloor.tif")
    assert plan.error_threshold_px == 0.0 and len(calls) == 2
    assert "the deviation does not shrink with the threshold" in _geometry_note(plan)


def test_warp_memory_default_in_the_help_is_the_code_s():
    """Regression (issue 12): the Orthorectify help said the warp memory default is 512 MB;
    the code's default is DEFAULT_WARP_MEMORY_MB (128)."""
    with open(os.path.join(ROOT, "provider", "orthorectify.py"), encoding="utf-8") as f:
        text = f.read()
    found = re.findall(r"WARP_MEMORY\s+MB \(16…4096, default (\d+)\)", text)
    assert found == [str(ortho.DEFAULT_WARP_MEMORY_MB)]
    lo, hi = ortho.WARP_MEMORY_RANGE_MB
    assert (lo, hi) == (16, 4096)


def _deviation_by_rows(rows_data, width, et):
    """The replay row by row with the reference _approx_row (checked against GDAL's own warper
    in test_ortho.py::test_real_approximate_warper_stays_within_the_bound)."""
    xs = np.arange(width) + 0.5
    parts = []
    for exact, ok, inside in rows_data:
        for cw in ortho.chunk_widths(width):
            for start in range(0, width, cw):
                seg = slice(start, min(start + cw, width))
                if ok[seg].all():
                    d = np.hypot(*(approx._approx_row(xs[seg], exact[seg], et) - exact[seg]).T)[inside[seg]]
                    parts.append(d)
    return verify._deviation_stats(parts, len(rows_data), et)


def test_vectorised_replay_is_gdal_s_algorithm_row_by_row(scene):
    """The replay over all rows at once gives the same numbers as the row-by-row replay of
    GDALApproxTransform, at thresholds from coarse to fine."""
    plan = _plan(
        scene, dem=_reprojected_dem(scene, 3857), out="ovec.tif", error_threshold_px=0.05, verify=False
    )
    rows_data = verify._exact_rows(plan, gdal.Open(scene["src"]), 24)
    w = plan.size[0]
    xs = np.arange(w) + 0.5
    exact = np.stack([r[0] for r in rows_data])
    for et in (0.5, 0.05, 0.009, 0.002, 0.0):
        ref = np.stack([approx._approx_row(xs, e, et) for e in exact])
        assert np.array_equal(approx._approx_rows(xs, exact, et), ref)
        a, b = approx._deviation(rows_data, w, et), _deviation_by_rows(rows_data, w, et)
        assert a["max_px"] == b["max_px"] and a["p999_px"] == b["p999_px"] and a["points"] == b["points"]
        assert a["rms_px"] == pytest.approx(b["rms_px"], rel=1e-12)
    assert approx._deviation(rows_data, w, 0.5)["max_px"] > 0.5  # the replay can fail
