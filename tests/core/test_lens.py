"""Brown–Conrady lens models (core/frame/lens.py) against implementations written here from the
published formulas: OpenCV's (normalized, y down, distortion sense) point by point in plain
Python, and Australis' correction model (mm, y up, Δ evaluated at the measured point and
added to it). Round trips to 1e-10 mm over the whole sensor; the two conventions convert exactly."""

from __future__ import annotations

import math

import numpy as np
import pytest

from core.errors import ConvergenceError, InputError
from core.frame.camera import FrameCamera
from core.frame.lens import BrownDistortion

C_MM = 120.0
PP_MM = (0.034, -0.051)
CV = (-2.0e-3, 1.0e-4, -3.0e-6, 1.5e-5, -1.0e-5)  # k1 k2 k3 p1 p2 (OpenCV)
HALF = (46.08, 82.944)  # 7680 × 13824 px at 12 µm


def sensor_grid(n=21):
    xi, eta = np.meshgrid(np.linspace(-HALF[0], HALF[0], n), np.linspace(-HALF[1], HALF[1], n))
    return xi.ravel(), eta.ravel()


def opencv_distort_scalar(xi, eta, k):
    """OpenCV (docs of calib3d): x' = x(1+k1r²+k2r⁴+k3r⁶) + 2p1xy + p2(r²+2x²), y similarly, on
    x = X/Z, y = Y/Z of the camera frame x right, y down — here from image mm (η up)."""
    k1, k2, k3, p1, p2 = k
    x = (xi - PP_MM[0]) / C_MM
    y = -(eta - PP_MM[1]) / C_MM
    r2 = x * x + y * y
    f = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2
    xd = x * f + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
    yd = y * f + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
    return PP_MM[0] + C_MM * xd, PP_MM[1] - C_MM * yd


def australis_correct_scalar(xi, eta, K):
    """Australis: x̄ = x − xp, ȳ = y − yp (mm, y up), Δx = x̄(K1r²+K2r⁴+K3r⁶) + P1(r²+2x̄²) + 2P2x̄ȳ,
    Δy = ȳ(…) + 2P1x̄ȳ + P2(r²+2ȳ²); ideal = measured + Δ."""
    k1, k2, k3, p1, p2 = K
    x, y = xi - PP_MM[0], eta - PP_MM[1]
    r2 = x * x + y * y
    radial = k1 * r2 + k2 * r2**2 + k3 * r2**3
    dx = x * radial + p1 * (r2 + 2 * x * x) + 2 * p2 * x * y
    dy = y * radial + 2 * p1 * x * y + p2 * (r2 + 2 * y * y)
    return xi + dx, eta + dy


def camera(lens):
    return FrameCamera(C_MM, PP_MM, distortion=lens)


def test_opencv_convention_matches_the_published_formula_point_by_point():
    cam = camera(BrownDistortion(*CV, convention="opencv"))
    xi, eta = sensor_grid()
    dx, dy = cam.distort(xi, eta)
    ref = np.array([opencv_distort_scalar(a, b, CV) for a, b in zip(xi, eta)])
    assert np.max(np.abs(dx - ref[:, 0])) < 1e-12 and np.max(np.abs(dy - ref[:, 1])) < 1e-12
    assert np.max(np.hypot(dx - xi, dy - eta)) > 0.1  # about 10 px at 12 µm: not a no-op


def test_photogrammetric_convention_is_the_same_model_with_converted_coefficients():
    k1, k2, k3, p1, p2 = CV
    c = C_MM
    pg = BrownDistortion(k1 / c**2, k2 / c**4, k3 / c**6, p2 / c, -p1 / c, convention="photogrammetric")
    xi, eta = sensor_grid()
    a = camera(BrownDistortion(*CV)).distort(xi, eta)
    b = camera(pg).distort(xi, eta)
    assert np.max(np.abs(np.subtract(a, b))) < 1e-12
    back = pg.to_convention("opencv", c)
    assert back.coefficients == pytest.approx(CV, rel=1e-12)


@pytest.mark.parametrize("convention", ["opencv", "photogrammetric"])
@pytest.mark.parametrize("sense", ["distortion", "correction"])
def test_round_trip_over_the_whole_sensor(convention, sense):
    lens = BrownDistortion(*CV, convention="opencv", sense=sense).to_convention(convention, C_MM)
    cam = camera(lens)
    xi, eta = sensor_grid(41)
    u = cam.undistort(*cam.distort(xi, eta))
    assert np.max(np.hypot(u[0] - xi, u[1] - eta)) < 1e-10
    d = cam.distort(*cam.undistort(xi, eta))
    assert np.max(np.hypot(d[0] - xi, d[1] - eta)) < 1e-10


def test_australis_correction_sense_matches_its_published_formula():
    K = (3.1e-7, -2.0e-11, 1.0e-16, 4.0e-7, -2.5e-7)  # mm⁻², mm⁻⁴, mm⁻⁶, mm⁻¹, mm⁻¹
    cam = camera(BrownDistortion(*K, convention="photogrammetric", sense="correction"))
    measured_xi, measured_eta = sensor_grid()
    ideal = cam.undistort(measured_xi, measured_eta)
    ref = np.array([australis_correct_scalar(a, b, K) for a, b in zip(measured_xi, measured_eta)])
    assert np.max(np.abs(ideal[0] - ref[:, 0])) < 1e-12 and np.max(np.abs(ideal[1] - ref[:, 1])) < 1e-12
    # ideal → observed inverts it
    obs = cam.distort(ref[:, 0], ref[:, 1])
    assert np.max(np.hypot(obs[0] - measured_xi, obs[1] - measured_eta)) < 1e-10


def test_barrel_signs_of_the_two_senses():
    """Barrel: observed points lie inside the ideal ones — k1 < 0 as distortion, K1 > 0 as correction."""
    ideal = np.array([40.0]), np.array([60.0])
    obs = camera(BrownDistortion(k1=-0.01)).distort(*ideal)
    assert math.hypot(obs[0][0], obs[1][0]) < math.hypot(40.0, 60.0)
    corr = camera(BrownDistortion(k1=0.01 / C_MM**2, convention="photogrammetric", sense="correction"))
    assert math.hypot(*(v[0] for v in corr.distort(*ideal))) < math.hypot(40.0, 60.0)


def test_record_round_trip_and_bad_values():
    lens = BrownDistortion(*CV, convention="photogrammetric", sense="correction")
    assert BrownDistortion.from_dict(lens.to_dict()) == lens
    cam = FrameCamera.from_dict(camera(lens).to_dict())
    assert cam.distortion == lens
    with pytest.raises(InputError, match="Unknown lens distortion convention 'matlab'"):
        BrownDistortion(convention="matlab")
    with pytest.raises(InputError, match="Unknown lens distortion sense"):
        BrownDistortion(sense="forward")
    with pytest.raises(InputError, match="Lens coefficient k2 is NaN"):
        BrownDistortion(k2=float("nan"))


def test_not_invertible_raises_convergence_error():
    cam = camera(BrownDistortion(k1=-5.0))  # folds back within the sensor
    with pytest.raises(ConvergenceError, match="Brown–Conrady"):
        cam.undistort(np.array([46.0]), np.array([82.0]))
