"""Interior orientation from fiducial marks (core/frame/interior.py) against independent truth."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from core import OrientationError
from core.errors import GeometryError, InputError
from core.frame.interior import InteriorOrientation
from tests.synthetic import scan_matrix, standard_fiducials_mm

FID = standard_fiducials_mm("corner+side")
IDS = list(FID)
FID_MM = np.array([FID[i] for i in IDS])


def _apply(h, p):
    q = (h @ np.column_stack([p, np.ones(len(p))]).T).T
    return q[:, :2] / q[:, 2:]


def _pixels_for(h, image_mm):
    return _apply(np.linalg.inv(h), image_mm)


# --------------------------------------------------------------------------- exact recovery
def test_exact_affine_recovered_to_1e9_relative():
    # an arbitrary affine (rotation 23.7°, 14 µm × 14.003 µm pixels, a shear, an offset)
    t = math.radians(23.7)
    a = np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]]) @ np.array(
        [[0.014, 0.00002], [0.0, -0.014003]]
    )
    h = np.eye(3)
    h[:2, :2] = a
    h[:2, 2] = -a @ [8123.4, 8456.7]
    px = _pixels_for(h, FID_MM)
    io = InteriorOrientation.fit(px, FID_MM, ids=IDS)
    p = io.parameters
    truth = {"a0": h[0, 2], "a1": h[0, 0], "a2": h[0, 1], "b0": h[1, 2], "b1": h[1, 0], "b2": h[1, 1]}
    for k, v in truth.items():
        scale = abs(v) if k in ("a0", "b0") else float(np.max(np.abs(a)))
        assert abs(p[k] - v) <= 1e-9 * scale, (k, p[k], v)
    assert io.model == "affine" and io.redundancy == 2 * 8 - 6
    assert np.max(np.abs(io.residuals_um)) < 1e-6
    assert np.max(np.abs(io.residuals_px)) < 1e-7
    # forward and exact inverse
    xi, eta = io.pixel_to_image(px[:, 0], px[:, 1])
    np.testing.assert_allclose(np.column_stack([xi, eta]), FID_MM, atol=1e-9)
    col, row = io.image_to_pixel(FID_MM[:, 0], FID_MM[:, 1])
    np.testing.assert_allclose(np.column_stack([col, row]), px, atol=1e-7)
    # pixel size per axis = column norms of the linear part
    np.testing.assert_allclose(io.pixel_size_um_xy, 1000 * np.linalg.norm(a, axis=0), rtol=1e-9)
    assert not io.mirrored


def test_hand_computed_four_mark_example():
    # Four marks on a 1000 px square; the calibrated coordinates follow a 10 µm scan
    #   ξ = 0.01·(col − 500), η = −0.01·(row − 500)
    # except that mark 1's calibrated ξ is 4 µm off: −4.996 instead of −5.000.
    px = np.array([[0.0, 0.0], [1000.0, 0.0], [1000.0, 1000.0], [0.0, 1000.0]])
    mm = np.array([[-4.996, 5.0], [5.0, 5.0], [5.0, -5.0], [-5.0, -5.0]])
    io = InteriorOrientation.fit(px, mm, ids=["1", "2", "3", "4"])
    # With u = col − 500, v = row − 500 = ±500 the columns (1, u, v) are orthogonal, so
    #   a0' = mean ξ              = (−4.996 + 5 + 5 − 5)/4                  =  0.001
    #   a1  = Σ u ξ / Σ u²        = 500·(4.996 + 5 + 5 + 5)/(4·500²)       =  0.009998
    #   a2  = Σ v ξ / Σ v²        = 500·(4.996 − 5 + 5 − 5)/(4·500²)       = −0.000002
    # and in col/row: a0 = a0' − 500·a1 − 500·a2 = 0.001 − 4.999 + 0.001 = −4.997.
    # η is exact: b0 = 5, b1 = 0, b2 = −0.01.
    p = io.parameters
    assert p["a0"] == pytest.approx(-4.997, abs=1e-12)
    assert p["a1"] == pytest.approx(0.009998, abs=1e-15)
    assert p["a2"] == pytest.approx(-0.000002, abs=1e-15)
    assert p["b0"] == pytest.approx(5.0, abs=1e-12)
    assert p["b1"] == pytest.approx(0.0, abs=1e-15)
    assert p["b2"] == pytest.approx(-0.01, abs=1e-15)
    # Fitted ξ at the marks: 0.001 ∓ 4.999 ∓ (−0.001):
    #   1: 0.001 − 4.999 + 0.001 = −4.997  →  v = −4.997 − (−4.996) = −1 µm
    #   2: 0.001 + 4.999 + 0.001 =  5.001  →  v = +1 µm
    #   3: 0.001 + 4.999 − 0.001 =  4.999  →  v = −1 µm
    #   4: 0.001 − 4.999 − 0.001 = −4.999  →  v = +1 µm
    np.testing.assert_allclose(io.residuals_um[:, 0], [-1.0, 1.0, -1.0, 1.0], atol=1e-9)
    np.testing.assert_allclose(io.residuals_um[:, 1], 0.0, atol=1e-9)
    # vᵀv = 4 µm², redundancy = 2·4 − 6 = 2, σ0 = sqrt(4/2) = √2 µm;
    # RMS of the residual vector length per mark = sqrt(4/4) = 1 µm.
    assert io.redundancy == 2
    assert io.sigma0_um == pytest.approx(math.sqrt(2.0), rel=1e-9)
    assert io.rms_um == pytest.approx(1.0, rel=1e-9)
    assert io.rms_um_xy == pytest.approx((1.0, 0.0), abs=1e-9)
    # In pixels: residual_px = A⁻¹·v with A = [[0.009998, −0.000002], [0, −0.01]] mm/px:
    #   drow = 0 (second row), dcol = vξ / 0.009998 = ∓0.001/0.009998 = ∓0.10002000400 px
    np.testing.assert_allclose(io.residuals_px[:, 0], np.array([-1, 1, -1, 1]) * 0.001 / 0.009998, atol=1e-9)
    np.testing.assert_allclose(io.residuals_px[:, 1], 0.0, atol=1e-9)
    assert io.rms_px == pytest.approx(0.001 / 0.009998, rel=1e-9)
    # Pixel size: col axis |(a1, b1)| = 9.998 µm; row axis |(a2, b2)| = sqrt(0.002² + 10²) µm
    assert io.pixel_size_um_xy[0] == pytest.approx(9.998, rel=1e-12)
    assert io.pixel_size_um_xy[1] == pytest.approx(math.hypot(0.002, 10.0), rel=1e-12)
    # canvas determinant −(a1·b2 − a2·b1) = 0.009998·0.01 > 0: an ordinary scan
    assert io.determinant == pytest.approx(0.009998 * 0.01, rel=1e-12)
    assert not io.mirrored
    table = io.residual_table()
    assert [r["id"] for r in table] == ["1", "2", "3", "4"]
    assert table[0]["dxi_um"] == pytest.approx(-1.0, abs=1e-9)


def test_sigma0_estimates_the_noise_with_many_marks():
    rng = np.random.default_rng(7)
    h = scan_matrix(16000, 16000, 14.0, 31.0, False)
    px = rng.uniform(500, 15500, (400, 2))
    mm = _apply(h, px) + rng.normal(0.0, 0.002, (400, 2))  # 2 µm noise per coordinate
    io = InteriorOrientation.fit(px, mm)
    assert io.redundancy == 800 - 6
    assert 1.85 < io.sigma0_um < 2.15
    # the RMS per axis and σ0 differ only by the redundancy factor
    assert io.sigma0_um == pytest.approx(io.rms_um / math.sqrt(2) * math.sqrt(800 / 794), rel=1e-9)


def test_similarity_recovers_known_transform_and_counts_four_parameters():
    t = math.radians(-71.3)
    s = 0.0211  # 21.1 µm
    # ordinary (not mirrored) scan: canvas (col, −row) rotated and scaled
    a = s * np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]]) @ np.diag([1.0, -1.0])
    h = np.eye(3)
    h[:2, :2] = a
    h[:2, 2] = [0.37, -0.81]
    px = _pixels_for(h, FID_MM)
    io = InteriorOrientation.fit(px, FID_MM, model="similarity", ids=IDS)
    np.testing.assert_allclose(io.matrix, h, rtol=0, atol=1e-12)
    assert io.redundancy == 16 - 4
    assert io.pixel_size_um == pytest.approx(21.1, rel=1e-10)
    assert not io.mirrored
    # a mirrored scan is fitted by the reflected similarity
    hm = h.copy()
    hm[:2, :2] = a @ np.diag([-1.0, 1.0])
    px = _pixels_for(hm, FID_MM)
    io = InteriorOrientation.fit(px, FID_MM, model="similarity", ids=IDS)
    np.testing.assert_allclose(io.matrix, hm, rtol=0, atol=1e-12)
    assert io.mirrored
    # a similarity cannot absorb an affinity: 1 % scale difference leaves residuals
    ha = h.copy()
    ha[:2, :2] = a @ np.diag([1.01, 1.0])
    io = InteriorOrientation.fit(_pixels_for(ha, FID_MM), FID_MM, model="similarity")
    assert io.rms_um > 100.0


def test_projective_recovers_known_homography_and_inverts_exactly():
    h = scan_matrix(17000, 17000, 14.0, 12.0, False)
    h[2, :] = [3e-7, -2e-7, 1.0]
    h[2, 2] = 1.0 - h[2, 0] * 8500 - h[2, 1] * 8500  # keep w ≈ 1 at the image centre
    h = h / h[2, 2]
    px = _pixels_for(h, FID_MM)
    io = InteriorOrientation.fit(px, FID_MM, model="projective", ids=IDS)
    np.testing.assert_allclose(io.matrix / io.matrix[2, 2], h, rtol=1e-9, atol=1e-15)
    assert io.redundancy == 16 - 8
    assert np.max(np.abs(io.residuals_um)) < 1e-6
    rng = np.random.default_rng(3)
    p = rng.uniform(0, 17000, (50, 2))
    xi, eta = io.pixel_to_image(p[:, 0], p[:, 1])
    col, row = io.image_to_pixel(xi, eta)
    np.testing.assert_allclose(np.column_stack([col, row]), p, atol=1e-8)
    # exactly four marks: determined (redundancy 0, σ0 undefined)
    io4 = InteriorOrientation.fit(px[:4], FID_MM[:4], model="projective")
    assert io4.redundancy == 0 and math.isnan(io4.sigma0_um)
    assert "c1" in io4.parameters


# --------------------------------------------------------------------------- scan rotation / mirror
@pytest.mark.parametrize("rotation", [0, 90, 180, 270])
@pytest.mark.parametrize("mirrored", [False, True])
def test_rotated_and_mirrored_scans(rotation, mirrored):
    h = scan_matrix(17150, 17160, (14.0, 14.002), rotation + 0.2, mirrored, (8600.0, 8550.0))
    px = _pixels_for(h, FID_MM)
    for model in ("affine", "similarity", "projective"):
        io = InteriorOrientation.fit(px, FID_MM, model=model, ids=IDS)
        assert io.mirrored is mirrored, model
        tol = 1e-9 if model != "similarity" else 2e-4
        assert io.pixel_size_um_xy[0] == pytest.approx(14.0, rel=tol)
        assert io.pixel_size_um_xy[1] == pytest.approx(14.002, rel=tol)
        assert io.pixel_size_um == pytest.approx(14.001, rel=tol)
        assert (io.determinant > 0) is (not mirrored)
        # col axis direction: the scan rotation, +180° when mirrored (left–right flip first)
        expected = (rotation + 0.2 + (180.0 if mirrored else 0.0)) % 360.0
        assert io.rotation_deg == pytest.approx(expected, abs=1e-6)


def test_mirroring_by_hand():
    # ordinary scan: ξ grows with col, η grows *against* row (row points down)
    c = np.array([[100.0, 100.0], [900.0, 100.0], [900.0, 900.0], [100.0, 900.0]])
    ordinary = np.column_stack([0.02 * (c[:, 0] - 500), -0.02 * (c[:, 1] - 500)])
    assert not InteriorOrientation.fit(c, ordinary).mirrored
    # mirrored: η grows with row (the film was scanned flipped top–bottom)
    flipped = np.column_stack([0.02 * (c[:, 0] - 500), 0.02 * (c[:, 1] - 500)])
    assert InteriorOrientation.fit(c, flipped).mirrored
    # a 90° rotation of an ordinary scan is still ordinary: ξ = s·(row − r0), η = s·(col − c0)
    rot90 = np.column_stack([0.02 * (c[:, 1] - 500), 0.02 * (c[:, 0] - 500)])
    io = InteriorOrientation.fit(c, rot90)
    assert not io.mirrored and io.pixel_size_um == pytest.approx(20.0, rel=1e-12)
    assert io.rotation_deg == pytest.approx(90.0, abs=1e-9)  # the col axis points along +η


# --------------------------------------------------------------------------- records
def test_to_dict_from_dict_round_trip_through_json():
    rng = np.random.default_rng(11)
    h = scan_matrix(17000, 17000, 28.0, 270.0, True)
    px = _pixels_for(h, FID_MM) + rng.normal(0, 0.3, (8, 2))
    for model in ("affine", "similarity", "projective"):
        io = InteriorOrientation.fit(px, FID_MM, model=model, ids=IDS)
        back = InteriorOrientation.from_dict(json.loads(json.dumps(io.to_dict())))
        assert back.model == model and back.ids == IDS
        np.testing.assert_allclose(back.matrix, io.matrix, rtol=1e-15, atol=0)
        np.testing.assert_allclose(back.residuals_um, io.residuals_um, atol=1e-9)
        assert back.sigma0_um == pytest.approx(io.sigma0_um, rel=1e-12)
        assert back.mirrored
        # parameters only (no observations) are enough to map
        only = InteriorOrientation.from_dict({"model": model, "parameters": io.parameters})
        np.testing.assert_allclose(only.pixel_to_image(10.0, 20.0), io.pixel_to_image(10.0, 20.0), atol=1e-12)


# --------------------------------------------------------------------------- bad input
def test_too_few_fiducials():
    with pytest.raises(InputError, match=r"at least 3 fiducial marks; got 2"):
        InteriorOrientation.fit(FID_MM[:2] * 70, FID_MM[:2])
    with pytest.raises(InputError, match=r"projective.*at least 4 fiducial marks; got 3"):
        InteriorOrientation.fit(FID_MM[:3] * 70, FID_MM[:3], model="projective")


def test_nan_names_the_mark():
    px = FID_MM * 70 + 8000
    px[2, 1] = np.nan
    with pytest.raises(InputError, match=r"mark\(s\) 3 have NaN"):
        InteriorOrientation.fit(px, FID_MM, ids=IDS)


def test_collinear_marks():
    px = np.array([[0.0, 0.0], [100.0, 100.0], [300.0, 300.0], [500.0, 500.0]])
    mm = np.array([[0.0, 0.0], [1.0, -1.0], [3.0, -3.0], [5.0, -5.0]])
    with pytest.raises(GeometryError, match="one line"):
        InteriorOrientation.fit(px, mm)
    # projective: 4 marks, three of them on one line → degenerate
    px = np.array([[0.0, 0.0], [500.0, 0.0], [1000.0, 0.0], [0.0, 1000.0]])
    mm = np.array([[-5.0, 5.0], [0.0, 5.0], [5.0, 5.0], [-5.0, -5.0]])
    with pytest.raises(GeometryError, match="degenerate"):
        InteriorOrientation.fit(px, mm, model="projective")


def test_duplicate_marks_named():
    px = FID_MM * 70 + 8000
    px[5] = px[1]
    with pytest.raises(GeometryError, match=r"Duplicate fiducial marks: 2 and 6"):
        InteriorOrientation.fit(px, FID_MM, ids=IDS)
    mm = FID_MM.copy()
    mm[3] = mm[0]
    with pytest.raises(GeometryError, match=r"1 and 4 have the same calibrated"):
        InteriorOrientation.fit(FID_MM * 70 + 8000, mm, ids=IDS)


def test_shape_ids_and_model_errors():
    with pytest.raises(InputError, match="8 measured fiducial positions but 7"):
        InteriorOrientation.fit(FID_MM * 70, FID_MM[:7])
    with pytest.raises(InputError, match=r"\(N, 2\)"):
        InteriorOrientation.fit(np.zeros((4, 3)), FID_MM[:4])
    with pytest.raises(InputError, match="used more than once"):
        InteriorOrientation.fit(FID_MM[:4] * 70, FID_MM[:4], ids=["a", "b", "a", "c"])
    with pytest.raises(InputError, match="Unknown interior orientation model 'polynomial'"):
        InteriorOrientation.fit(FID_MM * 70, FID_MM, model="polynomial")
    with pytest.raises(OrientationError):
        InteriorOrientation.from_dict({"model": "affine", "parameters": {"a0": 1.0}})


# --------------------------------------------------------------------------- least-squares optimality
def _cosines(jac, v):
    """|cos| between each Jacobian column and the residual vector (0 at a least-squares optimum)."""
    jn = jac / np.linalg.norm(jac, axis=0)
    return np.abs(jn.T @ v) / np.linalg.norm(v)


def test_fits_are_least_squares_optima_in_image_space():
    # At the least-squares solution the residual vector is orthogonal to every column of the
    # model's Jacobian (written here from the model formulas, not from the implementation).
    rng = np.random.default_rng(21)
    h = scan_matrix(17000, 17000, 14.0, 8.0, False)
    h[2, :2] = [2e-7, -1e-7]
    px = _pixels_for(h, FID_MM) + rng.normal(0.0, 2.0, (8, 2))  # 2 px measuring noise
    c, r = px[:, 0], px[:, 1]
    one, zero = np.ones(8), np.zeros(8)

    io = InteriorOrientation.fit(px, FID_MM, model="affine")
    v = io.residuals_um.T.ravel()  # (vξ…, vη…)
    jac = np.vstack(
        [np.column_stack([one, c, r, zero, zero, zero]), np.column_stack([zero, zero, zero, one, c, r])]
    )
    assert np.max(_cosines(jac, v)) < 1e-9
    assert io.rms_um > 10  # the noise is really there

    io = InteriorOrientation.fit(px, FID_MM, model="similarity")
    v = io.residuals_um.T.ravel()
    # ordinary scan: ξ = a·col + b·row + tx, η = b·col − a·row + ty
    jac = np.vstack([np.column_stack([c, r, one, zero]), np.column_stack([-r, c, zero, one])])
    assert np.max(_cosines(jac, v)) < 1e-9

    io = InteriorOrientation.fit(px, FID_MM, model="projective")
    v = io.residuals_um.T.ravel()
    m = io.matrix
    w = m[2, 0] * c + m[2, 1] * r + m[2, 2]
    xi, eta = io.pixel_to_image(c, r)
    jac = np.vstack(
        [
            np.column_stack([c / w, r / w, one / w, zero, zero, zero, -xi * c / w, -xi * r / w]),
            np.column_stack([zero, zero, zero, c / w, r / w, one / w, -eta * c / w, -eta * r / w]),
        ]
    )
    assert np.max(_cosines(jac, v)) < 1e-8


def test_three_marks_determine_the_affine_exactly():
    # 3 marks, 6 parameters: redundancy 0, zero residuals, σ0 undefined (NaN), not an error
    px = np.array([[100.0, 200.0], [15000.0, 300.0], [7000.0, 16000.0]])
    mm = np.array([[-104.0, 110.0], [104.6, 108.2], [-7.0, -110.9]])
    io = InteriorOrientation.fit(px, mm)
    assert io.redundancy == 0 and math.isnan(io.sigma0_um)
    assert np.max(np.abs(io.residuals_um)) < 1e-9
    assert io.to_dict()["sigma0_um"] is None  # JSON-safe
    # similarity with 3 marks has redundancy 2·3 − 4 = 2
    assert InteriorOrientation.fit(px, mm, model="similarity").redundancy == 2
