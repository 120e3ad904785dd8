"""Frame camera, radial distortion and FramePhoto (core/frame/camera.py) against independent truth."""

from __future__ import annotations

import json

import numpy as np
import pytest

from core.errors import ConvergenceError, GeometryError, InputError
from core.frame.camera import FrameCamera, FramePhoto, RadialDistortion
from core.frame.exterior import ExteriorOrientation
from core.frame.interior import InteriorOrientation
from tests.synthetic import (
    fiducial_measurements,
    gcps_for,
    random_frame_photo,
    realistic_distortion,
    realistic_distortion_k,
    realistic_radial_distortion,
    standard_fiducials_mm,
)

K_TRUE = {"k0": 0.8, "k1": 0.12, "k2": -1.3e-5, "k3": 1.8e-10}


def _table(k, r):
    return k["k0"] + k["k1"] * r + k["k2"] * r**3 + k["k3"] * r**5 + k.get("k4", 0.0) * r**7


# --------------------------------------------------------------------------- distortion fit
def test_table_from_known_coefficients_is_fitted_back():
    r = np.arange(0.0, 151.0, 5.0)
    d = RadialDistortion.fit(r, _table(K_TRUE, r))
    assert d.terms == (0, 1, 3, 5)
    for name, v in K_TRUE.items():
        assert d.k[name] == pytest.approx(v, rel=1e-9), name
    assert d.rms_um < 1e-9
    # without k0
    k = dict(K_TRUE, k0=0.0)
    d = RadialDistortion.fit(r, _table(k, r), with_k0=False)
    assert d.terms == (1, 3, 5) and "k0" not in d.k
    for name in ("k1", "k2", "k3"):
        assert d.k[name] == pytest.approx(k[name], rel=1e-9), name
    # with r⁷
    k = dict(K_TRUE, k4=-4.0e-15)
    d = RadialDistortion.fit(r, _table(k, r), with_r7=True)
    assert d.terms == (0, 1, 3, 5, 7)
    for name, v in k.items():
        assert d.k[name] == pytest.approx(v, rel=1e-9), name


def test_realistic_table_and_its_fit():
    r, dr = realistic_distortion(7.0)
    assert r[0] == 0 and r[-1] == 150 and len(r) == 16
    assert 6.5 <= np.max(np.abs(dr)) <= 7.0 + 1e-9  # ±7 µm like RC-10/RMK reports
    assert dr.max() > 5 and dr.min() < -5  # positive then negative
    d = realistic_radial_distortion(7.0)
    # rounding to 0.1 µm leaves residuals of at most half a rounding step plus fit noise
    assert d.rms_um < 0.05 and np.max(np.abs(d.residuals_um)) < 0.1
    exact = realistic_distortion_k(7.0)
    rr = np.linspace(0, 150, 31)
    np.testing.assert_allclose(d.delta_r_um(rr), _table(exact, rr), atol=0.1)


def test_sign_convention():
    r = np.arange(0.0, 151.0, 10.0)
    measured_minus_ideal = _table(K_TRUE, r)
    plus = RadialDistortion.fit(r, measured_minus_ideal, sign=+1)
    minus = RadialDistortion.fit(r, -measured_minus_ideal, sign=-1)  # table of corrections
    np.testing.assert_allclose(minus.coefficients, plus.coefficients, rtol=1e-12)
    # physical meaning of sign=+1: a positive Δr moves the observed point outward from the PBS.
    # Δr = 5 µm everywhere (k0 only is not fittable alone, so k1 = 0.05 µm/mm at r = 100 mm):
    d = RadialDistortion.from_k(k0=0.0, k1=0.05, k2=0.0, k3=0.0)
    cam = FrameCamera(152.0, principal_point_mm=(0.01, -0.02), symmetry_point_mm=(0.5, 0.25), distortion=d)
    # point at 100 mm from the PBS in direction (0.6, 0.8): Δr(100) = 5 µm → shift (3, 4) µm
    xi, eta = cam.distort(0.5 + 60.0, 0.25 + 80.0)
    assert xi == pytest.approx(0.5 + 60.0 + 0.003, abs=1e-12)
    assert eta == pytest.approx(0.25 + 80.0 + 0.004, abs=1e-12)
    # the factor is Δr(d), not d (the published misprint would shift by 100 mm·cos α)
    neg = FrameCamera(152.0, symmetry_point_mm=(0.5, 0.25), distortion=RadialDistortion.from_k(k1=-0.05))
    xi, eta = neg.distort(0.5 + 60.0, 0.25 + 80.0)
    assert (xi, eta) == pytest.approx((0.5 + 60.0 - 0.003, 0.25 + 80.0 - 0.004), abs=1e-12)


def test_distortion_centre_and_no_distortion():
    cam = FrameCamera(152.0, symmetry_point_mm=(1.0, 2.0), distortion=realistic_radial_distortion())
    assert cam.distort(1.0, 2.0) == (1.0, 2.0)  # no direction at the centre: unchanged
    plain = FrameCamera(152.0)
    assert plain.symmetry_point_mm == plain.principal_point_mm == (0.0, 0.0)
    xi, eta = plain.distort([1.0, 2.0], [3.0, 4.0])
    np.testing.assert_array_equal(xi, [1.0, 2.0])
    np.testing.assert_array_equal(plain.undistort(xi, eta)[1], [3.0, 4.0])


@pytest.mark.parametrize("amplitude", [7.0, 150.0])
def test_distort_undistort_round_trip_below_1e6_um(amplitude):
    cam = FrameCamera(
        152.0,
        principal_point_mm=(0.012, -0.008),
        symmetry_point_mm=(0.02, 0.015),
        distortion=realistic_radial_distortion(amplitude),
    )
    g = np.linspace(-118.0, 118.0, 81)
    xi, eta = (a.ravel() for a in np.meshgrid(g, g))
    dxi, deta = cam.distort(xi, eta)
    moved = np.hypot(dxi - xi, deta - eta)
    assert np.max(moved) > 0.8 * amplitude * 1e-3  # the distortion really acts
    uxi, ueta = cam.undistort(dxi, deta)
    err_um = 1000 * np.hypot(uxi - xi, ueta - eta)
    assert np.max(err_um) < 1e-6
    # and the other way round
    oxi, oeta = cam.distort(*cam.undistort(xi, eta))
    assert np.max(1000 * np.hypot(oxi - xi, oeta - eta)) < 1e-6


def test_distortion_bad_input():
    with pytest.raises(GeometryError, match="3 distinct radii, fewer than the 4"):
        RadialDistortion.fit([10.0, 20.0, 30.0], [1.0, 2.0, 3.0])
    with pytest.raises(InputError, match=r"NaN or infinite values in row\(s\) 2"):
        RadialDistortion.fit([10.0, np.nan, 30.0, 40.0, 50.0], [1.0, 2.0, 3.0, 4.0, 5.0])
    with pytest.raises(InputError, match="5 radii but 4"):
        RadialDistortion.fit([10.0, 20.0, 30.0, 40.0, 50.0], [1.0, 2.0, 3.0, 4.0])
    with pytest.raises(InputError, match="sign must be"):
        RadialDistortion.fit([10.0, 20.0, 30.0, 40.0, 50.0], [1.0, 2.0, 3.0, 4.0, 5.0], sign=0)
    with pytest.raises(InputError, match="≥ 0 mm"):
        RadialDistortion.fit([-10.0, 20.0, 30.0, 40.0, 50.0], [1.0, 2.0, 3.0, 4.0, 5.0])
    absurd = FrameCamera(152.0, distortion=RadialDistortion.from_k(k1=-2000.0))  # mm taken for µm
    with pytest.raises(ConvergenceError, match="did not converge"):
        absurd.undistort([50.0], [50.0])
    with pytest.raises(InputError, match="Focal length"):
        FrameCamera(-152.0)
    with pytest.raises(InputError, match="Principal point"):
        FrameCamera(152.0, principal_point_mm=(np.nan, 0.0))


def test_camera_to_dict_from_dict():
    r, dr = realistic_distortion()
    cam = FrameCamera(
        153.124,
        principal_point_mm=(0.004, -0.011),
        symmetry_point_mm=(0.001, 0.002),
        fiducials_mm=standard_fiducials_mm(),
        distortion=RadialDistortion.fit(r, -dr, sign=-1, with_r7=True),
        name="RC-10 15/4 UAG",
    )
    back = FrameCamera.from_dict(json.loads(json.dumps(cam.to_dict())))
    assert back.name == cam.name and back.focal_mm == cam.focal_mm
    assert back.fiducials_mm == cam.fiducials_mm
    assert back.symmetry_point_mm == cam.symmetry_point_mm
    assert back.distortion.terms == (0, 1, 3, 5, 7) and back.distortion.sign == -1
    np.testing.assert_allclose(back.distortion.coefficients, cam.distortion.coefficients, rtol=1e-15)
    assert back.distortion.rms_um == pytest.approx(cam.distortion.rms_um, rel=1e-12)
    with pytest.raises(InputError, match="Camera record"):
        FrameCamera.from_dict({"name": "no focal"})


# --------------------------------------------------------------------------- FramePhoto
def _nadir_photo(distortion=None):
    # 14 µm scan, ordinary orientation, principal point at pixel (8000, 8000)
    px = np.array([[0.0, 0.0], [16000.0, 0.0], [16000.0, 16000.0], [0.0, 16000.0]])
    mm = np.column_stack([0.014 * (px[:, 0] - 8000.0), -0.014 * (px[:, 1] - 8000.0)])
    io = InteriorOrientation.fit(px, mm)
    cam = FrameCamera(152.0, distortion=distortion)
    eo = ExteriorOrientation(1000.0, 2000.0, 1620.0, 0.0, 0.0, 0.0)
    return FramePhoto(cam, io, eo, 16000, 16000)


def test_frame_photo_by_hand():
    # Nadir photo 1520 m above Z = 100 m, c = 152 mm: scale 1:10 000.  A ground point 100 m east
    # and 50 m north of the nadir images at ξ = 10 mm, η = 5 mm → col = 8000 + 10/0.014,
    # row = 8000 − 5/0.014.
    photo = _nadir_photo()
    col, row = photo.ground_to_pixel(1100.0, 2050.0, 100.0)
    assert col == pytest.approx(8000.0 + 10.0 / 0.014, abs=1e-9)
    assert row == pytest.approx(8000.0 - 5.0 / 0.014, abs=1e-9)
    x, y = photo.pixel_to_ground(col, row, 100.0)
    assert (x, y) == pytest.approx((1100.0, 2050.0), abs=1e-9)
    # with Δr = 0.1 µm/mm · r: r = √125 mm → the point moves outward by 0.1 µm/mm · r,
    # i.e. p' = p·(1 + 1e-4): ξ' = 10.001 mm, η' = 5.0005 mm
    photo = _nadir_photo(RadialDistortion.from_k(k1=0.1))
    col, row = photo.ground_to_pixel(1100.0, 2050.0, 100.0)
    assert col == pytest.approx(8000.0 + 10.001 / 0.014, abs=1e-9)
    assert row == pytest.approx(8000.0 - 5.0005 / 0.014, abs=1e-9)
    x, y = photo.pixel_to_ground(col, row, 100.0)
    assert (x, y) == pytest.approx((1100.0, 2050.0), abs=1e-9)
    photo.use_distortion = False
    assert photo.ground_to_pixel(1100.0, 2050.0, 100.0)[0] == pytest.approx(8000.0 + 10.0 / 0.014, abs=1e-9)


@pytest.mark.parametrize("rotation", [0, 90, 180, 270])
@pytest.mark.parametrize("mirrored", [False, True])
def test_frame_photo_round_trip(rotation, mirrored):
    rng = np.random.default_rng(100 + rotation + mirrored)
    photo = random_frame_photo(rng, scan_rotation_deg=rotation, mirrored=mirrored, with_distortion=True)
    assert photo.interior.mirrored is mirrored
    assert photo.interior.pixel_size_um == pytest.approx(14.0, rel=2e-4)
    g = gcps_for(photo, 200, rng)
    # every synthetic GCP lies inside the image
    assert np.all(photo.inside(g["col"], g["row"]))
    # ground → pixel → ground, from ground points drawn independently around the nadir
    eo = photo.exterior
    half = 0.5 * (eo.z0 - 200.0) * 100.0 / photo.camera.focal_mm  # ≈ ±50 mm of image
    gx0 = eo.x0 + rng.uniform(-half, half, 300)
    gy0 = eo.y0 + rng.uniform(-half, half, 300)
    gz0 = rng.uniform(100.0, 300.0, 300)
    col, row = photo.ground_to_pixel(gx0, gy0, gz0)
    assert np.all(photo.inside(col, row))
    x, y = photo.pixel_to_ground(col, row, gz0)
    assert np.max(np.hypot(x - gx0, y - gy0)) < 1e-6
    # pixel → ground → pixel on a grid over the image
    c, r = np.meshgrid(np.linspace(0, photo.width, 15), np.linspace(0, photo.height, 15))
    z = np.full(c.shape, 150.0)
    gx, gy = photo.pixel_to_ground(c, r, z)
    cc, rr = photo.ground_to_pixel(gx, gy, z)
    assert np.max(np.hypot(cc - c, rr - r)) < 1e-6
    # the distortion is in the chain: ignoring it moves points by up to the table's ±7 µm
    # (within the calibrated radius r ≤ 150 mm from the PBS)
    xi, eta = photo.pixel_to_ideal(c, r)
    s = photo.camera.symmetry_point_mm
    within = np.hypot(xi - s[0], eta - s[1]) <= 150.0
    photo.use_distortion = False
    c2, r2 = photo.ground_to_pixel(gx, gy, z)
    shift_um = 14.0 * np.hypot(c2 - c, r2 - r)[within]
    assert 5.0 < np.max(shift_um) < 7.2


def test_fiducial_measurements_fit_back_to_the_scan():
    rng = np.random.default_rng(5)
    photo = random_frame_photo(rng, scan_rotation_deg=90, mirrored=True, pixel_size_um=28.0)
    f = fiducial_measurements(photo, rng)
    io = InteriorOrientation.fit(f["pixel"], f["image_mm"], ids=f["ids"])
    np.testing.assert_allclose(io.matrix, photo.synthetic["scan_matrix"], rtol=0, atol=1e-10)
    np.testing.assert_allclose(io.pixel_size_um_xy, photo.synthetic["pixel_size_um_xy"], rtol=1e-9)
    assert io.mirrored
    noisy = fiducial_measurements(photo, rng, noise_px=0.5)
    io = InteriorOrientation.fit(noisy["pixel"], noisy["image_mm"])
    assert 0.05 < io.rms_px < 1.5
