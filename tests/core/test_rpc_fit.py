"""RPC generation (method.md §5) against the rigorous frame camera (FramePhoto + FrameSensor).

Truth is always the rigorous model in the ground → pixel direction. Bars: 3rd order
max ≤ 0.001 px without distortion, ≤ 0.01 px with a realistic cubic-form distortion
curve; the r⁵ RC-10-like curve has a representability floor (see test_rpc_sensors).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from core.errors import RpcError
from core.frame.sensor import FrameSensor
from core.geodesy import ProjectedFrame, projected_derivatives
from core.rpc.fit import (
    RpcFitWarning,
    check_grid_error,
    fit_rpc_closed_form,
    fit_rpc_from_gcps,
    fit_rpc_terrain_independent,
    refine_rational,
    solve_rational,
)
from core.rpc.model import rpc_terms
from core.rpc.rational import _solve_rational
from tests.core.test_rpc_sensors import (
    HEIGHT_RANGE,
    archive_photo,
    archive_sensor,
    random_ground_points,
    scene_sensor,
)
from tests.synthetic import gcps_for

BAR_PLAIN = 0.001
BAR_DISTORTION = 0.01


@pytest.fixture(scope="module")
def plain():
    return archive_sensor("none")


@pytest.fixture(scope="module")
def cubic():
    return archive_sensor("cubic")


@pytest.fixture(scope="module")
def plain_fit(plain):
    return fit_rpc_terrain_independent(plain, HEIGHT_RANGE, order=3)


@pytest.fixture(scope="module")
def cubic_fit(cubic):
    return fit_rpc_terrain_independent(cubic, HEIGHT_RANGE, order=3)


def dense_max_error(rpc, sensor, n=121, heights=(100.0, 175.0, 250.0, 325.0, 400.0)):
    """Max error on a dense pixel grid over the whole image, corners and edges included."""
    c = np.linspace(0.0, sensor.width, n)
    r = np.linspace(0.0, sensor.height, n)
    C, R, H = np.meshgrid(c, r, np.asarray(heights), indexing="ij")
    lon, lat = sensor.pixel_to_ground(C.ravel(), R.ravel(), H.ravel())
    col, row = sensor.ground_to_pixel(lon, lat, H.ravel())
    c2, r2 = rpc.ground_to_pixel(lon, lat, H.ravel())
    return float(np.max(np.hypot(c2 - col, r2 - row)))


# ---------------------------------------------------------------------------- terrain-independent


def test_third_order_no_distortion_meets_bar(plain, plain_fit):
    f = plain_fit
    assert f.order == 3 and f.method == "terrain-independent"
    assert f.n_fit == 40 * 40 * 10
    assert f.max_px <= BAR_PLAIN and f.rms_px <= f.max_px
    # independent random points inside image and height range
    lon, lat, h, col, row = random_ground_points(plain, 1000, 7)
    c, r = f.rpc.ground_to_pixel(lon, lat, h)
    assert np.max(np.hypot(c - col, r - row)) <= BAR_PLAIN
    assert f.rpc.width == plain.width and f.rpc.height == plain.height
    # the RPC's own inverse (Newton) at the corners, centre and edges, against the rigorous model
    cc = np.array([0.0, plain.width, plain.width, 0.0, plain.width / 2, 0.0])
    rr = np.array([0.0, 0.0, plain.height, plain.height, plain.height / 2, plain.height / 2])
    hh = np.array([100.0, 400.0, 250.0, 130.0, 390.0, 222.0])
    lo, la = f.rpc.pixel_to_ground(cc, rr, hh)
    c2, r2 = plain.ground_to_pixel(lo, la, hh)
    assert np.max(np.hypot(c2 - cc, r2 - rr)) <= BAR_PLAIN


def test_check_grid_is_independent_and_extends_past_the_image(plain, plain_fit):
    chk = check_grid_error(plain_fit.rpc, plain, HEIGHT_RANGE)
    assert chk["n"] == plain_fit.n_check and chk["n"] > 40 * 40 * 10
    # the check grid extends 5 % past the edges: its footprint is wider than the image's
    lon_img, _ = plain.pixel_to_ground(
        np.array([0.0, plain.width]), np.full(2, plain.height / 2), np.full(2, 250.0)
    )
    assert plain_fit.rpc.max_long - plain_fit.rpc.min_long > abs(lon_img[1] - lon_img[0])


def test_third_order_cubic_distortion_meets_bar(cubic, cubic_fit):
    assert cubic_fit.max_px <= BAR_DISTORTION
    lon, lat, h, col, row = random_ground_points(cubic, 1000, 8)
    c, r = cubic_fit.rpc.ground_to_pixel(lon, lat, h)
    assert np.max(np.hypot(c - col, r - row)) <= BAR_DISTORTION


def test_no_third_order_artefacts_on_dense_grid(plain, plain_fit, cubic, cubic_fit):
    assert dense_max_error(plain_fit.rpc, plain) <= BAR_PLAIN
    assert dense_max_error(cubic_fit.rpc, cubic) <= BAR_DISTORTION
    # denominators stay far from zero over the check grid (no poles of N/D)
    assert plain_fit.min_denominator > 0.3 and cubic_fit.min_denominator > 0.3


def test_r5_distortion_floor_is_reported_and_without_spikes():
    """The RC-10-like r⁵ curve cannot be represented by RPC00B to 0.01 px (the cubic floor is
    ≈ 3 µm); the fit must still be smooth: dense-grid max within the check-grid max."""
    s = archive_sensor("realistic")
    raw = fit_rpc_terrain_independent(s, HEIGHT_RANGE, order=3, artefact_guard=False, refine=False)
    assert raw.min_denominator < 0.2  # unregularized, a pole comes near the grid …
    assert raw.regularization == 0.0 and not raw.guard_triggered
    lin = fit_rpc_terrain_independent(s, HEIGHT_RANGE, order=3, refine=False)
    assert any("Tikhonov" in n for n in lin.notes)  # … so the guard refits, and says so (a note:
    assert not any("Tikhonov" in w for w in lin.warnings)  # the fix worked, nothing to warn of)
    # … and records the λ it used (the caller asked for 0): a report must not say "λ = 0"
    assert lin.guard_triggered and lin.regularization == pytest.approx(1e-6)
    assert lin.min_denominator > raw.min_denominator
    lin_inside = check_grid_error(lin.rpc, s, HEIGHT_RANGE, extension=0.0)
    assert lin_inside["max_px"] < 0.2 and lin_inside["rms_px"] < 0.1
    # the nonlinear refinement (default) lowers both, and keeps the poles away
    f = fit_rpc_terrain_independent(s, HEIGHT_RANGE, order=3)
    assert f.refined and f.refine_iterations > 0
    assert f.guard_triggered and f.regularization == pytest.approx(1e-6)  # refined from the guard's fit
    assert f.linear_max_px == pytest.approx(lin.max_px) and f.linear_rms_px == pytest.approx(lin.rms_px)
    assert f.max_px < 0.8 * lin.max_px and f.rms_px < 0.6 * lin.rms_px
    inside = check_grid_error(f.rpc, s, HEIGHT_RANGE, extension=0.0)
    print(
        f"\nr5 ±7 µm inside the image: linear max {lin_inside['max_px']:.4f} "
        f"RMS {lin_inside['rms_px']:.4f} px; refined max {inside['max_px']:.4f} RMS {inside['rms_px']:.4f} px"
    )
    assert inside["max_px"] < 0.8 * lin_inside["max_px"] and inside["rms_px"] < 0.6 * lin_inside["rms_px"]
    assert inside["max_px"] < 0.11 and inside["rms_px"] < 0.05  # measured 0.094 / 0.042
    assert dense_max_error(f.rpc, s, n=81) <= 1.05 * f.max_px
    assert f.min_denominator > 0.3


def test_refine_rational_reaches_the_true_least_squares_solution():
    """LM on y − N/D from the linearized start = scipy's MINPACK least_squares (an independent
    solver) on the same problem; the linearized (1/D-weighted) solution is not that optimum."""
    from scipy.optimize import least_squares

    rng = np.random.default_rng(5)
    L, P, H = rng.uniform(-1, 1, (3, 1500))
    T = rpc_terms(L, P, H)
    r2 = L**2 + P**2
    y = 0.8 * L * (1 + 0.05 * r2 - 0.02 * r2**2) / (1 + 0.1 * H) + 0.01 * P  # not exactly rational
    num, den, _ = solve_rational(T, y, 3, 0.0)
    assert _solve_rational is solve_rational

    def resid(x):
        return y - (T @ x[:20]) / (1.0 + T[:, 1:] @ x[20:])

    def cost(n, d):
        return float(np.sum(resid(np.concatenate([n, d[1:]])) ** 2))

    # no denominator floor: the pure least-squares problem
    rnum, rden, it = refine_rational(T, y, num, den, 3, rel_tol=1e-10, max_iterations=200, min_denominator=0)
    assert it > 1 and rden[0] == 1.0
    ref = least_squares(resid, np.concatenate([num, den[1:]]), method="lm", xtol=1e-15, ftol=1e-15)
    assert cost(rnum, rden) < 0.9 * cost(num, den)
    assert cost(rnum, rden) <= float(np.sum(ref.fun**2)) * (1 + 1e-6)
    # with the default floor (0.2, or the start's min |D| when that is lower — here the
    # linearized fit of this non-rational y already has a near-pole): never nearer a pole
    d0 = float(np.min(np.abs(T @ den)))
    gnum, gden, _ = refine_rational(T, y, num, den, 3, rel_tol=1e-10, max_iterations=200)
    assert float(np.min(np.abs(T @ gden))) >= min(0.2, d0) - 1e-12
    assert cost(gnum, gden) < cost(num, den)


def test_weak_r5_curve_meets_the_bar_without_artefacts():
    """A ±7 µm curve with a small r⁵ term (0.9 µm at 150 mm): 0.01 px at 1 000 random points
    and on the dense grid over the whole image (corners included); denominators far from 0."""
    s = archive_sensor("weak_r5")
    f = fit_rpc_terrain_independent(s, HEIGHT_RANGE, order=3)
    lon, lat, h, col, row = random_ground_points(s, 1000, 21)
    c, r = f.rpc.ground_to_pixel(lon, lat, h)
    assert np.max(np.hypot(c - col, r - row)) <= BAR_DISTORTION
    assert dense_max_error(f.rpc, s, n=81) <= BAR_DISTORTION
    assert f.max_px <= BAR_DISTORTION and f.min_denominator > 0.3


def test_scene_camera_limit_is_measured():
    """tests.synthetic.frame_scene's camera (±4 µm, but an r⁵ term of 13 µm at 150 mm), 100 µm scan: above the
    0.01 px bar (measured 0.016 px refined, 0.022 linearized, inside the image); the
    refinement's gain is real."""
    s, _, hr = scene_sensor(100.0)
    lin = fit_rpc_terrain_independent(s, hr, order=3, refine=False)
    f = fit_rpc_terrain_independent(s, hr, order=3)
    li = check_grid_error(lin.rpc, s, hr, extension=0.0)
    fi = check_grid_error(f.rpc, s, hr, extension=0.0)
    print(f"\nscene camera 100 µm: inside max {li['max_px']:.4f} → {fi['max_px']:.4f} px (refined)")
    assert f.refined and fi["max_px"] < 0.8 * li["max_px"] and fi["rms_px"] < 0.6 * li["rms_px"]
    assert fi["max_px"] < 0.02
    # no artefacts: the denominator guard's floor holds and the dense grid stays within the check max
    assert f.min_denominator >= 0.2
    assert dense_max_error(f.rpc, s, n=81, heights=np.linspace(*hr, 5)) <= 1.05 * f.max_px


def test_orders_converge(plain):
    errs = [
        fit_rpc_terrain_independent(plain, HEIGHT_RANGE, order=o, grid=(20, 20, 5)).max_px for o in (1, 2, 3)
    ]
    assert errs[0] > errs[1] > errs[2]
    assert errs[0] > 0.05  # 1st order cannot absorb the map projection's curvature


def test_ground_side_grid(plain):
    f = fit_rpc_terrain_independent(plain, HEIGHT_RANGE, order=3, image_side=False, grid=(30, 30, 6))
    assert f.max_px <= BAR_PLAIN


def test_regularization_keeps_accuracy(cubic):
    f = fit_rpc_terrain_independent(cubic, HEIGHT_RANGE, order=3, regularization=1e-8, grid=(20, 20, 6))
    assert f.max_px <= BAR_DISTORTION
    # the caller's λ is what is recorded; the guard (λ = 0 only) does not run
    assert f.regularization == 1e-8 and not f.guard_triggered


def test_unguarded_fits_record_no_regularization(plain_fit, cubic_fit):
    # denominators far from zero (> 0.3): the guard is not triggered, λ stays the caller's 0
    for f in (plain_fit, cubic_fit):
        assert f.regularization == 0.0 and not f.guard_triggered


def test_error_estimates_filled(plain_fit):
    rpc = plain_fit.rpc
    assert rpc.err_bias_m is not None and rpc.err_rand_m is not None
    assert rpc.err_bias_m > 0 and rpc.err_rand_m > 0
    assert rpc.min_long < rpc.long_off < rpc.max_long and rpc.min_lat < rpc.lat_off < rpc.max_lat
    assert plain_fit.gsd_m == pytest.approx(0.4, rel=0.1)


def test_adjustment_rms_folds_into_errors(plain):
    f = fit_rpc_terrain_independent(plain, HEIGHT_RANGE, order=1, grid=(10, 10, 3), adjustment_rms_m=0.8)
    assert f.rpc.err_bias_m == pytest.approx(0.8)
    assert f.rpc.err_rand_m >= 0.8


# ---------------------------------------------------------------------------- closed form


class LinearFrame:
    """A ground frame that is exactly affine in (lat, lon, h): there the closed form is exact."""

    def __init__(self, lon0, lat0, x0, y0, m):
        self.lon0, self.lat0, self.x0, self.y0, self.m = lon0, lat0, x0, y0, np.asarray(m)

    def from_geodetic(self, lon, lat, h):
        dlat, dlon = np.asarray(lat, float) - self.lat0, np.asarray(lon, float) - self.lon0
        return (self.x0 + self.m[0, 0] * dlat + self.m[0, 1] * dlon,
                self.y0 + self.m[1, 0] * dlat + self.m[1, 1] * dlon, np.asarray(h, float) + 0.0)  # fmt: skip

    def to_geodetic(self, x, y, z):
        inv = np.linalg.inv(self.m)
        dx, dy = np.asarray(x, float) - self.x0, np.asarray(y, float) - self.y0
        return (self.lon0 + inv[1, 0] * dx + inv[1, 1] * dy,
                self.lat0 + inv[0, 0] * dx + inv[0, 1] * dy, np.asarray(z, float) + 0.0)  # fmt: skip


def test_closed_form_reproduces_itself_in_a_linear_frame():
    photo = archive_photo("none")
    eo = photo.exterior
    m = projected_derivatives("EPSG:23700", 19.05, 47.5)
    frame = LinearFrame(19.05, 47.5, eo.x0 - 300.0, eo.y0 + 200.0, m)
    # a wide step: the map is linear, so only rounding limits the two-sided differences
    f = fit_rpc_closed_form(photo, frame, HEIGHT_RANGE, step_deg=1e-3, step_m=10.0)
    assert f.max_px < 1e-6
    rpc = f.rpc
    # the published form: scales 1, offsets = projection centre and principal point pixel
    for s in (rpc.line_scale, rpc.samp_scale, rpc.lat_scale, rpc.long_scale, rpc.height_scale):
        assert s == 1.0
    lon0, lat0, h0 = frame.to_geodetic(eo.x0, eo.y0, eo.z0)
    assert (rpc.long_off, rpc.lat_off, rpc.height_off) == pytest.approx((lon0, lat0, h0))
    c_pp, r_pp = photo.interior.image_to_pixel(*photo.camera.principal_point_mm)
    assert (rpc.samp_off, rpc.line_off) == pytest.approx((c_pp - 0.5, r_pp - 0.5))
    # linear and homogeneous: no constant and no 2nd/3rd-order terms
    for c in (rpc.line_num, rpc.line_den, rpc.samp_num, rpc.samp_den):
        assert c[0] == 0.0 and np.all(c[4:] == 0.0)
    assert np.array_equal(rpc.line_den, rpc.samp_den)


def test_closed_form_error_in_a_real_projection_is_pixels():
    photo = archive_photo("none")
    frame = ProjectedFrame("EPSG:23700")
    f1 = fit_rpc_closed_form(photo, frame, HEIGHT_RANGE)
    f2 = fit_rpc_closed_form(photo, frame, HEIGHT_RANGE)
    assert np.array_equal(f1.rpc.line_num, f2.rpc.line_num)  # reproducible
    # limited by the linearization of the projection: pixels, not hundredths
    assert 0.05 < f1.max_px < 50.0
    assert f1.rpc.err_rand_m > 0
    # and far worse than the terrain-independent fit
    ti = fit_rpc_terrain_independent(FrameSensor(photo, frame), HEIGHT_RANGE, grid=(20, 20, 5))
    assert ti.max_px < f1.max_px / 100


def test_closed_form_coefficients_from_published_formulas():
    """Coefficients rebuilt by hand from geodesy.projected_derivatives (∂X/∂φ, ∂X/∂λ, ∂Y/∂φ,
    ∂Y/∂λ), d = M·(P, L, H) in collinearity, and the inverse affine interior orientation."""
    photo = archive_photo("none")
    frame = ProjectedFrame("EPSG:23700")
    rpc = fit_rpc_closed_form(photo, frame, HEIGHT_RANGE).rpc
    eo = photo.exterior
    m = np.zeros((3, 3))
    m[:2, :2] = projected_derivatives("EPSG:23700", rpc.long_off, rpc.lat_off)
    m[2, 2] = 1.0
    g = eo.rotation.T @ m  # rows u_x, u_y, u_z; columns P, L, H
    xi0, eta0 = photo.camera.principal_point_mm
    p0 = np.array(photo.interior.image_to_pixel(xi0, eta0), float)
    a = np.column_stack(
        [np.array(photo.interior.image_to_pixel(xi0 + 1, eta0), float) - p0,
         np.array(photo.interior.image_to_pixel(xi0, eta0 + 1), float) - p0]
    )  # fmt: skip
    c = photo.camera.focal_mm
    for row_i, num in ((0, rpc.samp_num), (1, rpc.line_num)):
        expected = -c * (a[row_i, 0] * g[0] + a[row_i, 1] * g[1])  # (P, L, H)
        np.testing.assert_allclose(num[[2, 1, 3]], expected, rtol=1e-6)
    np.testing.assert_allclose(rpc.line_den[[2, 1, 3]], g[2], rtol=1e-6)


# ---------------------------------------------------------------------------- GCP-only


def _gcps(photo, frame, n, seed, noise_px=0.5):
    g = gcps_for(photo, n, seed, noise_px=noise_px)
    lon, lat, h = frame.to_geodetic(g["x"], g["y"], g["z"])
    return lon, lat, h, g["col"], g["row"]


def test_gcp_only_order1_with_30_noisy_gcps_reports_check_error():
    photo = archive_photo("none")
    frame = ProjectedFrame("EPSG:23700")
    lon, lat, h, col, row = _gcps(photo, frame, 40, 11)
    check = np.zeros(40, bool)
    check[30:] = True
    with warnings.catch_warnings():
        warnings.simplefilter("error", RpcFitWarning)
        f = fit_rpc_from_gcps(lon, lat, h, col, row, order=1, check_mask=check)
    assert f.n_fit == 30 and f.n_check == 10 and f.method == "gcp"
    assert np.isfinite(f.rms_px) and np.isfinite(f.max_px)
    assert 0.1 < f.rms_px < 5.0  # noise 0.5 px plus the 1st-order model error
    assert np.isfinite(f.leave_one_out_rms_px) and f.fit_rms_px < f.leave_one_out_rms_px
    # ERR_BIAS/ERR_RAND from the check points, in metres (0.4 m ground pixels)
    assert f.gsd_m == pytest.approx(0.4, rel=0.1)
    assert f.rpc.err_rand_m == pytest.approx(f.rms_px * f.gsd_m)
    # against the rigorous model on the whole image, the error is of the same size
    sensor = FrameSensor(photo, frame)
    assert check_grid_error(f.rpc, sensor, HEIGHT_RANGE, grid=(10, 10, 3))["rms_px"] < 5.0


def test_gcp_only_warns_below_7():
    photo = archive_photo("none")
    frame = ProjectedFrame("EPSG:23700")
    lon, lat, h, col, row = _gcps(photo, frame, 6, 12)
    with pytest.warns(RpcFitWarning, match="Only 6 GCPs"):
        f = fit_rpc_from_gcps(lon, lat, h, col, row, order=1)
    assert any("Only 6 GCPs" in w for w in f.warnings)


def test_gcp_only_order3_refuses_below_39_or_warns_loudly():
    photo = archive_photo("none")
    frame = ProjectedFrame("EPSG:23700")
    lon, lat, h, col, row = _gcps(photo, frame, 30, 13)
    with pytest.raises(RpcError, match="39 unknowns"):
        fit_rpc_from_gcps(lon, lat, h, col, row, order=3)
    with pytest.warns(RpcFitWarning, match="UNDERDETERMINED"):
        f = fit_rpc_from_gcps(lon, lat, h, col, row, order=3, allow_underdetermined=True)
    assert f.warnings and f.warnings[0].startswith("UNDERDETERMINED")


def test_gcp_nan_heights_refused():
    photo = archive_photo("none")
    lon, lat, h, col, row = _gcps(photo, ProjectedFrame("EPSG:23700"), 10, 14)
    h[3] = np.nan
    with pytest.raises(RpcError, match="heights are NaN"):
        fit_rpc_from_gcps(lon, lat, h, col, row)


# ---------------------------------------------------------------------------- bad input


class NotConverged:
    converged = False


@pytest.mark.parametrize("orientation", [False, NotConverged()])
def test_unconverged_orientation_refused(plain, orientation):
    with pytest.raises(RpcError, match="not converged"):
        fit_rpc_terrain_independent(plain, HEIGHT_RANGE, orientation=orientation)
    with pytest.raises(RpcError, match="not converged"):
        fit_rpc_closed_form(plain.photo, plain.frame, HEIGHT_RANGE, orientation=orientation)


@pytest.mark.parametrize(
    "height_range, match",
    [((400.0, 100.0), "empty"), ((), "empty"), ((100.0, np.nan), "NaN"), ((250.0, 250.0), None)],
)
def test_height_range_checks(plain, height_range, match):
    if match is None:  # a flat range is fine thanks to the height margin …
        f = fit_rpc_terrain_independent(plain, height_range, order=1, grid=(8, 8, 3))
        assert np.isfinite(f.max_px)
        with pytest.raises(RpcError, match="empty"):  # … but not without one
            fit_rpc_terrain_independent(plain, height_range, height_margin_m=0.0)
        return
    with pytest.raises(RpcError, match=match):
        fit_rpc_terrain_independent(plain, height_range)


def test_antimeridian_footprint_refused():
    # UTM zone 60: 180° E at 50° N is x ≈ 714 984 m
    s = archive_sensor("none", crs="EPSG:32660", ground_origin=(714_984.0, 5_542_944.0))
    with pytest.raises(RpcError, match="antimeridian"):
        fit_rpc_terrain_independent(s, HEIGHT_RANGE)


def test_pole_footprint_refused():
    s = archive_sensor("none", crs="EPSG:3413", ground_origin=(0.0, 0.0))
    with pytest.raises(RpcError, match="pole"):
        fit_rpc_terrain_independent(s, HEIGHT_RANGE)


def test_bad_order_refused(plain):
    with pytest.raises(RpcError, match="order"):
        fit_rpc_terrain_independent(plain, HEIGHT_RANGE, order=4)


@pytest.mark.parametrize("scale", [10_000.0, 30_000.0])
@pytest.mark.parametrize("frame_kind", ["utm", "enu"])
def test_scales_and_frames(scale, frame_kind):
    """1:10 000 and 1:30 000, in UTM 34N and in a local ENU frame (the rigorous option for
    large footprints, method.md §4): the bars hold, with the cubic-form distortion."""
    from core.geodesy import LocalEnuFrame

    if frame_kind == "utm":
        photo = archive_photo("cubic", seed=4, scale=scale, ground_origin=(387_031.0, 5_261_820.0))
        frame = ProjectedFrame("EPSG:32634")
    else:
        photo = archive_photo("cubic", seed=4, scale=scale, ground_origin=(0.0, 0.0))
        frame = LocalEnuFrame(19.5, 47.5, 250.0)
    sensor = FrameSensor(photo, frame)
    f = fit_rpc_terrain_independent(sensor, HEIGHT_RANGE, order=3)
    assert f.max_px <= BAR_DISTORTION
    lon, lat, h, col, row = random_ground_points(sensor, 1000, 9)
    c, r = f.rpc.ground_to_pixel(lon, lat, h)
    assert np.max(np.hypot(c - col, r - row)) <= BAR_DISTORTION
