"""Proposed GCPs (core/matching): NCC and sub-pixel peaks against direct formulas, the RANSAC
consistency test against known outliers, and "Find more GCPs" end to end on the textured
synthetic scene whose reference orthophoto has another era's radiometry (gamma 0.7, contrast
0.8, offset 40 DN, noise σ 4 DN, 10 % of the buildings changed) — truth from the scene's own
geometry (tests/synthetic/frame_scene.py), independent of the matcher.
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from osgeo import gdal

from core.errors import InputError
from core.matching.consistency import consistent_matches
from core.matching.correlate import bilinear, ncc_surface, subpixel_peak
from core.matching.proposals import MatchCancelledError, MatchOptions, propose_gcps
from core.project import document as cpd
from core.project.orientation import solve_project
from tests.synthetic.frame_scene import scene_project, write_geotiff
from tests.synthetic.matching_scene import cached_matching_scene

MANUAL3 = ("G1", "G4", "G12")  # three corners of the scene's 4 × 3 GCP grid


def test_ncc_surface_equals_pearson_correlation_at_every_offset():
    rng = np.random.default_rng(1)
    search = rng.normal(size=(19, 19))
    template = 3.0 * search[4:15, 6:17] + 7.0 + rng.normal(0, 0.1, (11, 11))
    surf = ncc_surface(template, search)
    assert surf.shape == (9, 9)
    for k in range(9):
        for l in range(9):
            r = np.corrcoef(template.ravel(), search[k : k + 11, l : l + 11].ravel())[0, 1]
            assert surf[k, l] == pytest.approx(r, abs=1e-12)
    assert np.unravel_index(np.argmax(surf), surf.shape) == (4, 6)


def test_subpixel_peak_of_a_sampled_paraboloid_is_exact():
    k, l = np.mgrid[0:5, 0:5]
    surf = 1.0 - 0.1 * (l - 2.3) ** 2 - 0.2 * (k - 1.6) ** 2
    dx, dy = subpixel_peak(surf, 2, 2)
    assert (dx, dy) == (pytest.approx(0.3, abs=1e-12), pytest.approx(-0.4, abs=1e-12))
    assert subpixel_peak(surf, 0, 2) is None  # on the border


def test_bilinear_uses_gdal_pixel_centres():
    a = np.arange(12.0).reshape(3, 4)
    assert bilinear(a, 0.5, 0.5) == 0.0
    assert bilinear(a, 2.0, 1.5) == pytest.approx(5.5)
    assert np.isnan(bilinear(a, 0.2, 1.0))


def test_consistency_rejects_exactly_the_blunders():
    rng = np.random.default_rng(4)
    n = 40
    model = rng.uniform(0, 1000, (n, 2))
    h = rng.uniform(100, 300, n)
    field = np.column_stack(
        [2.0 + 0.003 * model[:, 0] - 0.002 * model[:, 1] + 0.01 * h, -1.5 + 0.004 * model[:, 1]]
    )
    matched = model + field + rng.normal(0, 0.1, (n, 2))
    bad = [3, 11, 25, 31]
    matched[bad] += [[4.0, 0.0], [0.0, -2.5], [1.5, 1.5], [-6.0, 3.0]]
    c = consistent_matches(model, matched, h, tol_px=1.0)
    assert c.tested
    assert sorted(np.flatnonzero(~c.inliers)) == bad
    assert c.rms_px < 0.2


def test_consistency_needs_six_matches():
    c = consistent_matches(np.zeros((5, 2)), np.ones((5, 2)), np.zeros(5))
    assert not c.tested and not c.inliers.any()


# --------------------------------------------------------------------------- end to end
@pytest.fixture(scope="module")
def matching_scene(tmp_path_factory):
    folder = str(tmp_path_factory.mktemp("matching"))
    scene, paths = cached_matching_scene(folder)
    project = scene_project(scene, paths["scan"], paths["dem"])
    manual = [g for g in project.gcps if g.id in MANUAL3]
    checks = [g for g in project.gcps if g.check]
    three = copy.deepcopy(project)
    three.gcps = manual + checks
    return scene, paths, project, three, manual, checks


def _errors(scene, proposals):
    """Per proposal: image error (px) and ground error (m) against the scene's truth."""
    px, m = [], []
    for p in proposals:
        tc, tr = scene.ground_to_pixel(p.x, p.y, p.z)
        px.append(math.hypot(p.col - tc, p.row - tr))
        x, y, _ = scene.pixel_to_ground(np.array([p.col]), np.array([p.row]))
        m.append(math.hypot(float(x[0]) - p.x, float(y[0]) - p.y))
    return np.array(px), np.array(m)


def test_proposed_gcps_across_radiometry_beat_twelve_manual_gcps(matching_scene):
    scene, paths, project, three, manual, checks = matching_scene
    sol3 = solve_project(three)
    res = propose_gcps(
        sol3.sensor(),
        paths["scan"],
        paths["reference"],
        paths["dem"],
        ground_crs=scene.crs,
        existing_px=[(g.col, g.row) for g in manual],
    )
    err_px, err_m = _errors(scene, res.proposals)
    rms_gsd = float(np.sqrt(np.mean(err_m**2))) / scene.gsd_m
    print(
        f"\n{res.summary()}\nground error RMS {rms_gsd:.3f} GSD, image {np.sqrt(np.mean(err_px**2)):.3f} px, "
        f"max {err_m.max() / scene.gsd_m:.2f} GSD"
    )
    assert len(res.proposals) >= 20
    assert rms_gsd <= 0.5
    assert res.counts["features"] >= res.counts["matched"] >= len(res.proposals)
    # never near the manual GCPs; ids unique
    for p in res.proposals:
        assert min(math.hypot(p.col - g.col, p.row - g.row) for g in manual) > 20
    assert len({p.id for p in res.proposals}) == len(res.proposals)

    with_proposals = copy.deepcopy(three)
    with_proposals.gcps = (
        manual
        + [cpd.ControlPoint(p.id, p.col, p.row, p.x, p.y, p.z, z_source="dem") for p in res.proposals]
        + checks
    )
    twelve = solve_project(project)
    mixed = solve_project(with_proposals)
    print(
        f"check points RMS: 3 manual + {len(res.proposals)} proposed {mixed.resection.check_rms_m:.3f} m, "
        f"12 manual {twelve.resection.check_rms_m:.3f} m, 3 manual {sol3.resection.check_rms_m:.3f} m"
    )
    assert len(twelve.resection.checks) == len(mixed.resection.checks) == 20
    assert mixed.resection.check_rms_m <= twelve.resection.check_rms_m


def test_a_shifted_reference_area_is_rejected_as_inconsistent(matching_scene, tmp_path):
    """Part of the reference moved by 6 px (a local georeferencing error or a changed area):
    the matches there agree with the scan, but not with the rest — RANSAC rejects them."""
    scene, paths, _, three, manual, _ = matching_scene
    ds = gdal.Open(paths["reference"])
    arr = ds.ReadAsArray()
    gt = ds.GetGeoTransform()
    h, w = arr.shape
    moved = arr.copy()
    r0, r1, c0, c1 = h // 3, 2 * h // 3, w // 3, 2 * w // 3  # the central ninth, 6 px east
    moved[r0:r1, c0 + 6 : c1] = arr[r0:r1, c0 : c1 - 6]
    ref = str(tmp_path / "moved.tif")
    write_geotiff(ref, moved, gt, scene.crs)
    sol3 = solve_project(three)
    res = propose_gcps(sol3.sensor(), paths["scan"], ref, paths["dem"], ground_crs=scene.crs)

    def central(p):
        c = (p.x - gt[0]) / gt[1]
        r = (p.y - gt[3]) / gt[5]
        return c0 + 25 < c < c1 - 25 and r0 + 25 < r < r1 - 25

    inside_rejected = [p for p in res.rejected if central(p) and p.reason == "inconsistent with the model"]
    assert len(inside_rejected) >= 3
    assert not any(central(p) for p in res.proposals)
    err_px, _ = _errors(scene, res.proposals)
    assert len(res.proposals) >= 20 and err_px.max() < 1.0


def test_cancel_proposes_nothing(matching_scene):
    scene, paths, _, three, _, _ = matching_scene
    sensor = solve_project(three).sensor()
    calls = []

    def progress(fraction, message):
        calls.append(fraction)
        return len(calls) < 5

    with pytest.raises(MatchCancelledError):
        propose_gcps(sensor, paths["scan"], paths["reference"], paths["dem"], progress=progress)
    assert len(calls) == 5


def test_unusable_reference_is_an_input_error(matching_scene, tmp_path):
    scene, paths, _, three, _, _ = matching_scene
    sensor = solve_project(three).sensor()
    plain = str(tmp_path / "plain.tif")
    write_geotiff(plain, np.zeros((50, 50), np.uint8))
    with pytest.raises(InputError, match="no georeference"):
        propose_gcps(sensor, paths["scan"], plain, paths["dem"])
    geographic = str(tmp_path / "geographic.tif")
    write_geotiff(geographic, np.zeros((50, 50), np.uint8), (19.0, 0.001, 0, 47.6, 0, -0.001), "EPSG:4326")
    with pytest.raises(InputError, match="not projected"):
        propose_gcps(sensor, paths["scan"], geographic, paths["dem"])
    with pytest.raises(InputError):
        propose_gcps(sensor, paths["scan"], str(tmp_path / "missing.tif"), paths["dem"])
    # a reference 300 km east of the scan: a clear error (was: "0 proposals from 0 candidate points")
    far = str(tmp_path / "far.tif")
    src = gdal.Open(paths["reference"])
    gt = list(src.GetGeoTransform())
    gt[0] += 300000.0
    out = gdal.GetDriverByName("GTiff").CreateCopy(far, src)
    out.SetGeoTransform(gt)
    out = src = None
    with pytest.raises(InputError, match="does not overlap the scan's footprint"):
        propose_gcps(sensor, paths["scan"], far, paths["dem"])


def test_options_grid_bounds_the_candidates(matching_scene):
    scene, paths, _, three, _, _ = matching_scene
    sensor = solve_project(three).sensor()
    res = propose_gcps(sensor, paths["scan"], paths["reference"], paths["dem"], options=MatchOptions(grid=4))
    assert res.counts["features"] <= 16
    assert len(res.proposals) >= 6


def test_a_reference_in_another_projected_crs_gives_proposals_in_the_object_crs(matching_scene, tmp_path):
    """The reference warped to UTM 34N (EPSG:32634, 1 m, bilinear): matching runs on its grid and
    the proposals' x, y come back in the object CRS (EOV), as accurate as before."""
    scene, paths, _, three, manual, _ = matching_scene
    utm = str(tmp_path / "reference_utm.tif")
    ds = gdal.Warp(utm, paths["reference"], dstSRS="EPSG:32634", xRes=1.0, yRes=1.0, resampleAlg="bilinear")
    assert ds is not None
    ds = None
    sensor = solve_project(three).sensor()
    res = propose_gcps(sensor, paths["scan"], utm, paths["dem"], ground_crs=scene.crs)
    err_px, err_m = _errors(scene, res.proposals)
    assert len(res.proposals) >= 20
    assert float(np.sqrt(np.mean(err_m**2))) / scene.gsd_m <= 0.5
    assert err_px.max() < 1.0


@pytest.mark.parametrize(("shift_m", "kappa_deg"), [(25.0, 0.2), (50.0, 0.5)])
def test_a_rough_orientation_is_corrected_by_the_coarse_pass(matching_scene, shift_m, kappa_deg):
    """An approximate orientation (projection centre off by `shift_m` east, half of it south and
    `shift_m` up, κ by `kappa_deg`: the model misplaces points by ≈ 15–30 px, beyond the fine
    search): the coarse pass finds the model's error field, the fine pass then matches as well
    as from the resection. Without the coarse pass (coarse_factor=1) it fails."""
    from core.frame.exterior import ExteriorOrientation
    from core.frame.sensor import FrameSensor

    scene, paths, _, three, _, _ = matching_scene
    sol = solve_project(three)
    photo = copy.deepcopy(sol.photo)
    e = photo.exterior
    photo.exterior = ExteriorOrientation(
        e.x0 + shift_m, e.y0 - shift_m / 2, e.z0 + shift_m, e.omega, e.phi, e.kappa + math.radians(kappa_deg)
    )
    rough = FrameSensor(photo, sol.frame)
    res = propose_gcps(rough, paths["scan"], paths["reference"], paths["dem"], ground_crs=scene.crs)
    err_px, err_m = _errors(scene, res.proposals)
    shift = np.median([p.model_shift_px for p in res.proposals])
    print(
        f"\n{shift_m} m, {kappa_deg}°: model off by {shift:.1f} px (median); {res.summary()}; "
        f"ground error RMS {np.sqrt(np.mean(err_m**2)) / scene.gsd_m:.3f} GSD"
    )
    assert res.coarse["applied"] and shift > 12
    assert len(res.proposals) >= 20
    assert float(np.sqrt(np.mean(err_m**2))) / scene.gsd_m <= 0.5 and err_px.max() < 1.0
    fine_only = propose_gcps(
        rough, paths["scan"], paths["reference"], paths["dem"], options=MatchOptions(coarse_factor=1)
    )
    assert len(fine_only.proposals) < 20


class _EllipsoidalSensor:
    """The scene's model taking ellipsoidal heights h = H + 40 m (a constant geoid undulation)."""

    def __init__(self, sensor):
        self.sensor = sensor
        self.width, self.height = sensor.width, sensor.height

    def ground_to_pixel(self, lon, lat, h):
        return self.sensor.ground_to_pixel(lon, lat, np.asarray(h) - 40.0)

    def pixel_to_ground(self, col, row, h):
        return self.sensor.pixel_to_ground(col, row, np.asarray(h) - 40.0)


class _ConstantGeoid:
    def orthometric_to_ellipsoidal(self, lon, lat, height):
        return np.asarray(height, float) + 40.0


def test_the_geoid_turns_dem_heights_into_the_models_heights(matching_scene):
    scene, paths, _, three, _, _ = matching_scene
    sensor = _EllipsoidalSensor(solve_project(three).sensor())
    res = propose_gcps(
        sensor, paths["scan"], paths["reference"], paths["dem"], ground_crs=scene.crs, geoid=_ConstantGeoid()
    )
    err_px, _ = _errors(scene, res.proposals)
    assert len(res.proposals) >= 20 and err_px.max() < 1.0
    assert all(120.0 <= p.z <= 320.0 for p in res.proposals)  # z stays the DEM's height
    # the model got H + N: it put the points where the scan shows them (as the plain model does)
    assert np.median([p.model_shift_px for p in res.proposals]) < 1.0
    without = propose_gcps(sensor, paths["scan"], paths["reference"], paths["dem"], ground_crs=scene.crs)
    assert np.median([p.model_shift_px for p in without.proposals]) > 3.0  # 40 m too low


def test_a_textureless_area_gives_no_proposals(matching_scene, tmp_path):
    """A lake (flat DN 120 with the reference's noise) over the central ninth of the reference:
    its cells are dropped for lack of texture (Shi–Tomasi strength < 0.1 × the median), none is
    proposed there."""
    scene, paths, _, three, manual, _ = matching_scene
    ds = gdal.Open(paths["reference"])
    arr = ds.ReadAsArray()
    gt = ds.GetGeoTransform()
    h, w = arr.shape
    r0, r1, c0, c1 = h // 3, 2 * h // 3, w // 3, 2 * w // 3
    rng = np.random.default_rng(3)
    arr[r0:r1, c0:c1] = np.clip(np.round(120 + rng.normal(0, 4, (r1 - r0, c1 - c0))), 0, 255).astype(np.uint8)
    ref = str(tmp_path / "lake.tif")
    write_geotiff(ref, arr, gt, scene.crs)
    res = propose_gcps(solve_project(three).sensor(), paths["scan"], ref, paths["dem"], ground_crs=scene.crs)

    def in_lake(p):
        c = (p.x - gt[0]) / gt[1]
        r = (p.y - gt[3]) / gt[5]
        return c0 + 15 < c < c1 - 15 and r0 + 15 < r < r1 - 15

    assert not any(in_lake(p) for p in res.proposals)
    assert res.counts["rejected"].get("no texture", 0) >= 4
    assert len(res.proposals) >= 20


def test_consistency_on_flat_terrain_drops_the_height_term():
    """All heights equal (a flat scene): the field is affine in (col, row) only; before, the
    zero-spread height column made every sample rank-deficient and all matches 'inconsistent'."""
    rng = np.random.default_rng(8)
    model = rng.uniform(0, 1200, (30, 2))
    matched = model + [3.0, 2.1] + rng.normal(0, 0.1, (30, 2))
    matched[[4, 17]] += [[5.0, 0.0], [0.0, 3.0]]
    c = consistent_matches(model, matched, np.full(30, 500.0))
    assert c.tested and sorted(np.flatnonzero(~c.inliers)) == [4, 17]
    dc, dr = c.predict(600.0, 400.0, 500.0)
    assert abs(float(dc) - 3.0) < 0.1 and abs(float(dr) - 2.1) < 0.1


def test_proposed_gcps_through_a_vendor_rpc_with_a_bias(tmp_path):
    """A satellite scene whose vendor RPC is off by a (3.0, 2.1) px shift (the truth: RPC then the
    shift), flat terrain, reference of another era at 20 m: the RPC alone is the approximate
    orientation; the proposals are where the true sensor puts their ground points."""
    from core.geodesy import transformer
    from tests.synthetic.matching_scene import SAT_CRS, cached_satellite_matching_scene
    from tests.synthetic.satellite import true_bias, vendor_rpc

    paths = cached_satellite_matching_scene(str(tmp_path))
    rpc, corr = vendor_rpc(1200, 800), true_bias("shift", 1200, 800)
    res = propose_gcps(rpc, paths["scene"], paths["reference_ortho"], paths["dem"], ground_crs=SAT_CRS)
    x, y, z = (np.array([getattr(p, k) for p in res.proposals]) for k in "xyz")
    lon, lat = transformer(SAT_CRS, "EPSG:4326").transform(x, y)
    tc, tr = corr.apply(*rpc.ground_to_pixel(lon, lat, z))
    err = np.hypot(tc - [p.col for p in res.proposals], tr - [p.row for p in res.proposals])
    print(f"\n{res.summary()}\nimage error RMS {np.sqrt(np.mean(err**2)):.3f} px, max {err.max():.2f} px")
    assert len(res.proposals) >= 20
    assert np.sqrt(np.mean(err**2)) <= 0.5 and err.max() < 1.0
    assert np.median([p.model_shift_px for p in res.proposals]) == pytest.approx(np.hypot(3.0, 2.1), abs=0.3)
