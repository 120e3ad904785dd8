"""Space resection against synthetic truth (tests/synthetic/__init__.py: known camera, scan, EO)."""

from __future__ import annotations

import numpy as np
import pytest

from core.errors import ConvergenceError, GeometryError, InputError
from core.frame.exterior import ExteriorOrientation, ground_to_image, image_to_ground
from core.frame.resection import GroundControlPoint, resect, resect_photo
from tests.synthetic import gcps_for, random_frame_photo

FOCALS = (88.0, 152.0, 210.0, 305.0)


def to_gcps(g: dict, check_ids=()) -> list[GroundControlPoint]:
    return [
        GroundControlPoint(
            id=str(g["ids"][i]),
            col=float(g["col"][i]),
            row=float(g["row"][i]),
            x=float(g["x"][i]),
            y=float(g["y"][i]),
            z=float(g["z"][i]),
            check=str(g["ids"][i]) in check_ids,
        )
        for i in range(len(g["ids"]))
    ]


def random_case(rng, n_gcps: int, noise_px: float):
    photo = random_frame_photo(
        rng,
        focal_mm=float(rng.choice(FOCALS)),
        flying_height_m=float(rng.uniform(500.0, 8000.0)),
        scan_rotation_deg=float(rng.choice([0, 90, 180, 270])),
        mirrored=bool(rng.integers(0, 2)),
        omega_phi_max_deg=5.0,
        pixel_size_um=float(rng.choice([7.0, 12.0, 14.0, 21.0])),
        with_distortion=bool(rng.integers(0, 2)),
    )
    g = gcps_for(photo, n_gcps, rng, noise_px=noise_px)
    return photo, g


def solve(photo, g, **kw):
    return resect_photo(
        photo.camera,
        photo.interior,
        to_gcps(g, kw.pop("check_ids", ())),
        width=photo.width,
        height=photo.height,
        **kw,
    )


def test_200_random_cameras_noisy_and_noise_free():
    rng = np.random.default_rng(20261214)
    n_cases = 200
    converged = 0
    within_all = 0
    within_coord = 0
    worst_centre_mm = 0.0
    worst_res_px = 0.0
    mirrored_cases = 0
    rotations = set()
    kappas = []
    for _ in range(n_cases):
        photo, g = random_case(rng, 20, noise_px=0.0)
        truth = photo.exterior
        mirrored_cases += photo.synthetic["mirrored"]
        rotations.add(round(photo.synthetic["scan_rotation_deg"] / 90) % 4)
        kappas.append(truth.kappa % (2 * np.pi))

        # noise-free: exact recovery
        r0 = solve(photo, g)
        assert r0.converged
        worst_centre_mm = max(
            worst_centre_mm, 1000 * float(np.max(np.abs(r0.exterior.centre - truth.centre)))
        )
        worst_res_px = max(worst_res_px, max(r.length_px for r in r0.residuals))

        # 0.5 px noise on the measured pixels (same points)
        noisy = dict(g)
        noisy["col"] = g["col_true"] + rng.normal(0.0, 0.5, len(g["ids"]))
        noisy["row"] = g["row_true"] + rng.normal(0.0, 0.5, len(g["ids"]))
        r = solve(photo, noisy)
        converged += r.converged
        inside = np.abs(r.exterior.centre - truth.centre) <= 3.0 * r.std[:3]
        within_all += bool(np.all(inside))
        within_coord += int(np.sum(inside))

    frac_all = within_all / n_cases
    frac_coord = within_coord / (3 * n_cases)
    print(
        f"\n{n_cases} random cameras, 20 GCPs, 0.5 px noise: converged {100 * converged / n_cases:.1f} %, "
        f"X0,Y0,Z0 all within 3σ {100 * frac_all:.1f} %, "
        f"single coordinates within 3σ {100 * frac_coord:.1f} %; "
        f"noise-free: worst centre error {worst_centre_mm:.2e} mm, worst residual {worst_res_px:.2e} px"
    )
    # the sample really covers the space asked for
    assert mirrored_cases > 50 and rotations == {0, 1, 2, 3}
    assert np.histogram(kappas, bins=4, range=(0, 2 * np.pi))[0].min() > 25
    assert converged == n_cases
    assert frac_all >= 0.98
    assert worst_centre_mm < 1.0
    assert worst_res_px < 1e-6


def test_std_matches_scatter():
    """Reported σ of X0, Y0, Z0 agree with the empirical scatter over noise draws (± 25 %)."""
    rng = np.random.default_rng(7)
    photo, g = random_case(rng, 12, 0.0)
    errs, stds = [], []
    for _ in range(150):
        noisy = dict(g)
        noisy["col"] = g["col_true"] + rng.normal(0.0, 0.5, 12)
        noisy["row"] = g["row_true"] + rng.normal(0.0, 0.5, 12)
        r = solve(photo, noisy)
        errs.append(r.exterior.as_array() - photo.exterior.as_array())
        stds.append(r.std)
    ratio = np.std(errs, axis=0) / np.sqrt(np.mean(np.square(stds), axis=0))
    print("\nempirical / reported σ (X0 Y0 Z0 ω φ κ):", np.round(ratio, 3))
    assert np.all((ratio > 0.75) & (ratio < 1.25))


def test_blunder_flagged_and_only_it():
    rng = np.random.default_rng(30)
    for _ in range(20):
        photo, g = random_case(rng, 8, noise_px=0.5)
        k = int(rng.integers(0, 8))
        ang = rng.uniform(0, 2 * np.pi)
        g["col"][k] += 30.0 * np.cos(ang)
        g["row"][k] += 30.0 * np.sin(ang)
        r = solve(photo, g)
        assert r.blunders == [str(g["ids"][k])], (r.blunders, k, [x.standardized for x in r.residuals])
        w = sorted(x.standardized for x in r.residuals)
        assert w[-1] > 3.0 and w[-2] < 3.0
    # the same photos without the blunder: nothing flagged in most cases, none on noise-free data
    photo, g = random_case(rng, 8, noise_px=0.0)
    assert solve(photo, g).blunders == []


def test_check_points_excluded_and_reported():
    rng = np.random.default_rng(11)
    photo, g = random_case(rng, 12, noise_px=0.5)
    check_ids = {"P03", "P07", "P10"}
    g["col"][9] += 40.0  # P10: a gross error in a check point must not affect the adjustment
    r = solve(photo, g, check_ids=check_ids)
    assert {c.id for c in r.checks} == check_ids
    assert {c.id for c in r.residuals}.isdisjoint(check_ids) and len(r.residuals) == 9
    assert r.redundancy == 2 * 9 - 6
    # identical to the adjustment with the check points removed
    keep = [i for i, pid in enumerate(g["ids"]) if pid not in check_ids]
    g9 = {k: (v[keep] if isinstance(v, np.ndarray) else v) for k, v in g.items()}
    r9 = solve(photo, g9)
    assert np.allclose(r.exterior.as_array(), r9.exterior.as_array(), rtol=0, atol=1e-9)
    # check residuals are projection − measurement
    p10 = r.residual("P10")
    col, row = r.photo.ground_to_pixel(g["x"][9], g["y"][9], g["z"][9])
    assert p10.dcol_px == pytest.approx(float(col - g["col"][9]), abs=1e-9)
    assert p10.dcol_px == pytest.approx(-40.0, abs=3.0)
    assert not p10.blunder
    assert r.check_rms_px > 10
    good = [r.residual(i).length_px for i in ("P03", "P07")]
    assert max(good) < 3.0
    print("\n" + r.report())


def test_units_of_residuals():
    """µm, px and m residuals agree with the pixel size and the image scale."""
    rng = np.random.default_rng(5)
    photo, g = random_case(rng, 10, noise_px=0.5)
    r = solve(photo, g)
    px_um = photo.interior.pixel_size_um
    h = photo.exterior.z0 - np.mean(g["z"])
    assert r.scale == pytest.approx(h / photo.camera.focal_mm * 1000, rel=0.01)
    for p in r.residuals:
        assert p.length_px * px_um == pytest.approx(p.length_um, rel=0.02)
        assert p.length_m == pytest.approx(p.length_um * 1e-6 * r.scale, rel=1e-9)
    assert r.rms_um == pytest.approx(np.sqrt(np.mean([p.length_um**2 for p in r.residuals])))
    assert 0.25 * px_um < r.sigma0_um < 1.0 * px_um  # 0.5 px noise per coordinate


def _flat_case(rng, n=10, c=152.0, kappa=1.0):
    eo = ExteriorOrientation(500.0, 800.0, 1600.0, 0.02, -0.03, kappa)
    img = rng.uniform(-100, 100, (n, 2))
    z = rng.uniform(50, 150, n)
    x, y = image_to_ground(eo, c, (0.0, 0.0), img[:, 0], img[:, 1], z)
    return eo, img, np.column_stack([x, y, z]), c


def test_any_kappa_low_level_and_dlt():
    rng = np.random.default_rng(3)
    for kappa in np.radians(np.arange(0, 360, 15)):
        eo, img, gnd, c = _flat_case(rng, kappa=kappa)
        r = resect(img, gnd, c)
        assert np.allclose(r.exterior.centre, eo.centre, atol=1e-6)
        assert np.isclose(np.cos(r.exterior.kappa - kappa), 1.0)
    from core.frame.resection import _initial_dlt

    eo, img, gnd, c = _flat_case(rng, n=12)
    p = _initial_dlt(img, gnd - gnd.mean(0), c, (0.0, 0.0))
    assert np.allclose(p[:3] + gnd.mean(0), eo.centre, atol=1e-4)
    assert np.allclose(p[3:], eo.as_array()[3:], atol=1e-8)


def test_bad_input():
    rng = np.random.default_rng(4)
    eo, img, gnd, c = _flat_case(rng)
    with pytest.raises(InputError, match="at least 3 GCPs"):
        resect(img[:2], gnd[:2], c)
    with pytest.raises(InputError, match="at least 3 GCPs"):
        resect(img[:4], gnd[:4], c, check=[True, True, False, False])
    bad = gnd.copy()
    bad[3, 2] = np.nan
    with pytest.raises(InputError, match="NaN"):
        resect(img, bad, c, ids=list("ABCDEFGHIJ"))
    with pytest.raises(InputError, match="D"):
        resect(img, bad, c, ids=list("ABCDEFGHIJ"))
    dup = gnd.copy()
    dup[5] = dup[2]
    with pytest.raises(GeometryError, match="same ground"):
        resect(img, dup, c)
    dupi = img.copy()
    dupi[5] = dupi[2]
    with pytest.raises(GeometryError, match="same image"):
        resect(dupi, gnd, c)
    t = np.linspace(0, 1, 6)
    line_g = np.column_stack([100 + 500 * t, 200 + 300 * t, 100 + 10 * t])
    line_i = np.column_stack(ground_to_image(eo, c, (0, 0), *line_g.T))
    with pytest.raises(GeometryError, match="collinear"):
        resect(line_i, line_g, c)
    with pytest.raises(InputError, match="focal"):
        resect(img, gnd, -152.0)
    with pytest.raises(InputError, match="unique"):
        resect(img, gnd, c, ids=["A"] * 10)
    with pytest.raises(ConvergenceError, match="did not converge"):
        resect(img + rng.normal(0, 0.01, img.shape), gnd, c, max_iterations=1)
    scrambled = rng.permutation(img)  # wrong point correspondence: no camera fits
    with pytest.raises((ConvergenceError, GeometryError)):
        resect(scrambled, gnd, c, max_iterations=10)
    mirrored = img * np.array([-1.0, 1.0])
    with pytest.raises(GeometryError, match="mirrored"):
        resect(mirrored, gnd, c)
    with pytest.raises(InputError, match="image points but"):
        resect(img[:5], gnd, c)
    photo, g = random_case(rng, 8, 0.0)
    with pytest.raises(InputError, match="Unknown coordinate reference system"):
        solve(photo, g, frame="enu", crs="EPSG:999999")
    gl = to_gcps(g)
    for p in gl[2:]:
        p.enabled = False
    with pytest.raises(InputError, match="at least 3"):
        resect_photo(photo.camera, photo.interior, gl)


def test_enu_option_small_and_large_footprint():
    """Truth in a local ENU frame (a Cartesian world); GCPs handed over in EOV.

    On a small footprint the projected-frame solution equals the ENU one to centimetres;
    on a 1:30 000 photo (7 km footprint) earth curvature makes the projected solution
    half a metre wrong (0.15 m RMS on the ground) while ENU stays exact (the 0.4 mm left is
    PROJ's approximate inverse of the HD72 ↔ WGS84 Helmert, a round trip in this test).
    """
    from core.geodesy import LocalEnuFrame

    eov = "EPSG:23700"
    truth_frame = LocalEnuFrame(19.05, 47.45, 0.0)
    rng = np.random.default_rng(8)
    out = {}
    for name, focal, height in (("small 1:5000", 152.0, 760.0), ("large 1:30000", 152.0, 4560.0)):
        photo = random_frame_photo(
            rng, focal_mm=focal, flying_height_m=height, ground_origin=(0.0, 0.0), omega_phi_max_deg=2.0
        )
        g = gcps_for(photo, 16, rng)
        X, Y, Z = truth_frame.to_crs(g["x"], g["y"], g["z"], eov)
        gg = dict(g, x=X, y=Y, z=Z)
        c_true = np.array(truth_frame.to_crs(*[[v] for v in photo.exterior.centre], eov)).ravel()
        r_enu = solve(photo, gg, frame="enu", crs=eov)
        r_proj = solve(photo, gg)
        e_enu = np.linalg.norm(r_enu.centre_crs - c_true)
        e_proj = np.linalg.norm(r_proj.centre_crs - c_true)
        out[name] = (e_enu, e_proj, r_enu.rms_um, r_proj.rms_um, r_proj.rms_m)
        print(
            f"\n{name}: centre error ENU {e_enu * 1000:.3f} mm, projected {e_proj:.3f} m; "
            f"RMS ENU {r_enu.rms_um:.2e} µm, projected {r_proj.rms_um:.2f} µm = {r_proj.rms_m:.3f} m"
        )
        assert e_enu < 1e-3 and r_enu.rms_um < 1e-4
    small, large = out["small 1:5000"], out["large 1:30000"]
    assert small[1] < 0.3 and small[4] < 0.05  # projected is fine on a 1 km² photo
    assert large[1] > 0.3 and large[4] > 0.1  # ... and decimetres off at 1:30 000
    assert large[1] > 10 * small[1] and large[4] > 10 * small[4]


def test_three_gcps_exact_and_no_redundancy():
    rng = np.random.default_rng(12)
    eo, img, gnd, c = _flat_case(rng, n=10)
    pick = [0, 4, 7]
    r = resect(img[pick], gnd[pick], c)
    assert r.redundancy == 0 and np.isnan(r.sigma0_um) and np.all(np.isnan(r.std))
    # three points allow several solutions; the automatic start must lead to the true one,
    # which then reprojects the seven points not used
    assert np.allclose(r.exterior.centre, eo.centre, atol=1e-6)
    x, y = ground_to_image(r.exterior, c, (0, 0), *gnd.T)
    assert np.max(np.hypot(x - img[:, 0], y - img[:, 1])) < 1e-9
    assert all(np.isnan(p.standardized) and not p.blunder for p in r.residuals)


def test_bad_user_initial_values_fall_back_to_automatic():
    rng = np.random.default_rng(13)
    eo, img, gnd, c = _flat_case(rng, n=12)
    wild = ExteriorOrientation(eo.x0 + 5e4, eo.y0 - 5e4, -3000.0, 1.2, -1.0, 0.0)  # below the ground
    r = resect(img, gnd, c, initial=wild)
    assert r.initial_method in ("similarity", "dlt")
    assert np.allclose(r.exterior.centre, eo.centre, atol=1e-6)
    good = ExteriorOrientation(eo.x0 + 20, eo.y0 - 30, eo.z0 + 40, 0.0, 0.0, eo.kappa + 0.1)
    assert resect(img, gnd, c, initial=good).initial_method == "user"
