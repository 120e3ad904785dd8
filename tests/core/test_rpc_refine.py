"""core/rpc/refine.py: the bias-compensated RPC against a known truth.

The scene (tests/synthetic/satellite.py): the "vendor" RPC is the RPC00B of our push-broom
line-of-sight model (a synthetic LISS-III-like scene, 3000 × 2000 px); the true sensor is that
RPC with a known image-space bias (shift, shift + drift, affine).  GCPs are true ground points
measured with 0.3 px Gaussian noise.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from osgeo import gdal

from core.errors import GeometryError, InputError, RpcError
from core.rpc import io as rpc_io
from core.rpc.grids import check_grid_error
from core.rpc.refine import CorrectedRpc, ImageCorrection, refine_rpc, refined_rpc00b
from tests.synthetic.satellite import TRUE_BIAS as TRUE
from tests.synthetic.satellite import measured_gcps, true_bias
from tests.synthetic.satellite import vendor_rpc as _vendor_rpc

NOISE_PX = 0.3
W, H = 3000, 2000
N_PARAMS = {"shift": 2, "shift_drift": 4, "affine": 6}


@pytest.fixture(scope="module")
def vendor_rpc():
    return _vendor_rpc(W, H)


def truth(model: str) -> ImageCorrection:
    return true_bias(model, W, H)


def gcps(rpc, corr: ImageCorrection, n: int, rng, noise=NOISE_PX, margin=50.0):
    """n ground points inside the image (true pixel uniform), heights 0…1000 m, and their
    measured pixels (true + noise)."""
    return measured_gcps(rpc, corr, n, rng, noise, margin)


def estimated(res) -> np.ndarray:
    return np.array([p["value"] for p in res.parameters]), np.array([p["std"] for p in res.parameters])


def true_values(model: str) -> np.ndarray:
    terms = {"shift": (0,), "shift_drift": (0, 2), "affine": (0, 1, 2)}[model]
    a, b = TRUE[model]
    return np.array([a[k] for k in terms] + [b[k] for k in terms])


@pytest.mark.parametrize("model", ["shift", "shift_drift", "affine"])
def test_correction_recovered_within_3_sigma_and_check_points_at_noise_level(vendor_rpc, model):
    """200 trials, 12 fit GCPs + 20 check points: each parameter within its reported 3σ (σ0 a
    posteriori) in ≥ 98 % of the cases; the check points' per-coordinate RMS after refinement
    ≤ 1.2 × the noise; σ0 and the leave-one-out RMS at the noise level too."""
    rng = np.random.default_rng(17)
    corr = truth(model)
    inside, n_par, joint = 0, 0, 0
    chk2, loo2, s02, before2 = [], [], [], []
    for _ in range(200):
        lon, lat, h, col, row = gcps(vendor_rpc, corr, 32, rng)
        check = np.arange(32) >= 12
        res = refine_rpc(vendor_rpc, lon, lat, h, col, row, model, check_mask=check, width=W, height=H)
        val, std = estimated(res)
        assert len(val) == N_PARAMS[model] and np.all(std > 0)
        ok = np.abs(val - true_values(model)) <= 3 * std
        inside += int(np.sum(ok))
        joint += bool(np.all(ok))
        n_par += len(val)
        chk2.append(res.check_rms_after_px**2 / 2)  # per coordinate
        before2.append(res.check_rms_before_px**2 / 2)
        loo2.append(res.loo_rms_px**2 / 2)
        s02.append(res.sigma0_px**2)
    frac = inside / n_par
    chk = math.sqrt(np.mean(chk2))
    print(
        f"{model}: {100 * frac:.1f} % of parameters within 3σ ({joint / 2:.1f} % of trials with all of "
        f"them); check RMS {chk:.3f} px/coord (before {math.sqrt(np.mean(before2)):.2f}), "
        f"LOO {math.sqrt(np.mean(loo2)):.3f}, σ0 {math.sqrt(np.mean(s02)):.3f} px"
    )
    assert frac >= 0.98
    assert chk <= 1.2 * NOISE_PX
    assert math.sqrt(np.mean(before2)) > 5 * NOISE_PX  # the bias was there to remove
    assert 0.9 * NOISE_PX < math.sqrt(np.mean(s02)) < 1.1 * NOISE_PX
    assert NOISE_PX < math.sqrt(np.mean(loo2)) <= 1.2 * NOISE_PX  # LOO is a prediction: > σ


def test_a_wrong_model_is_seen_in_the_check_points(vendor_rpc):
    """The check can fail: a shift-only fit of an affine bias (±2 px of linear terms at the
    edges) leaves check, LOO and σ0 well above the affine fit's on the same GCPs."""
    rng = np.random.default_rng(3)
    strong = ImageCorrection("affine", (3.0, 1.5, -1.0), (2.1, 1.0, 1.2), (W / 2, H / 2))
    lon, lat, h, col, row = gcps(vendor_rpc, strong, 32, rng)
    check = np.arange(32) >= 12
    wrong = refine_rpc(vendor_rpc, lon, lat, h, col, row, "shift", check_mask=check)
    right = refine_rpc(vendor_rpc, lon, lat, h, col, row, "affine", check_mask=check)
    assert wrong.check_rms_after_px > 1.4 * right.check_rms_after_px
    assert wrong.loo_rms_px > 1.4 * right.loo_rms_px
    assert wrong.sigma0_px > 1.4 * right.sigma0_px


def test_residuals_in_metres_follow_the_gsd(vendor_rpc):
    """Residuals on the ground: ≈ 23.5 m per px for this scene (the push-broom GSD)."""
    rng = np.random.default_rng(5)
    lon, lat, h, col, row = gcps(vendor_rpc, truth("shift"), 10, rng)
    res = refine_rpc(vendor_rpc, lon, lat, h, col, row, "shift")
    ratio = [p["before"]["m"] / p["before"]["px"] for p in res.points]
    assert 20.0 < np.median(ratio) < 27.0
    assert res.fit_rms_after_m == pytest.approx(res.fit_rms_after_px * np.median(ratio), rel=0.15)


def test_a_blunder_is_flagged(vendor_rpc):
    rng = np.random.default_rng(8)
    lon, lat, h, col, row = gcps(vendor_rpc, truth("affine"), 12, rng)
    col[4] += 4.0
    res = refine_rpc(vendor_rpc, lon, lat, h, col, row, "affine", ids=[f"P{i}" for i in range(12)])
    flagged = [p["id"] for p in res.points if p["blunder"]]
    assert flagged == ["P4"]
    assert any("P4 may be a blunder" in m for m in res.warnings)
    assert abs(res.points[4]["standardized"]["col"]) > 3.0


def test_refined_rpc00b_through_gdal_equals_the_composed_model(vendor_rpc, tmp_path):
    """The refit RPC00B, written in a VRT and read by GDAL's RPC transformer, reproduces
    correction ∘ RPC within 0.001 px over the whole image (corners included) and height range."""
    scan = str(tmp_path / "scene.tif")
    ds = gdal.GetDriverByName("GTiff").Create(scan, W, H, 1, gdal.GDT_Byte, ["TILED=YES", "SPARSE_OK=YES"])
    ds = None  # noqa: F841  (closes the file)
    corr = truth("affine")
    fit, composed = refined_rpc00b(vendor_rpc, corr, W, H)
    vrt = rpc_io.write_vrt(scan, fit.rpc, out_path=str(tmp_path / "scene_refined.vrt"))
    h_range = (
        vendor_rpc.height_off - vendor_rpc.height_scale,
        vendor_rpc.height_off + vendor_rpc.height_scale,
    )
    v = rpc_io.verify_with_gdal(vrt, composed, h_range, n_points=2000, n_layers=11)
    grid = check_grid_error(
        fit.rpc, composed, h_range, grid=(31, 21, 11), extension=0.0, offset_half_step=False
    )
    print(f"GDAL vs composed: max {v['max_px']:.2e} px, inverse {v['inverse_max_px']:.2e} px; "
          f"grid with corners max {grid['max_px']:.2e} px")  # fmt: skip
    assert v["max_px"] <= 1e-3 and v["inverse_max_px"] <= 1e-3
    assert grid["max_px"] <= 1e-3
    # GDAL itself on a grid with the image corners and edges, at the ends of the height range
    ds = gdal.Open(vrt)
    worst = 0.0
    for hh in np.linspace(*h_range, 5):
        cc, rr = np.meshgrid(np.linspace(0, W, 11), np.linspace(0, H, 11))
        lon, lat = composed.pixel_to_ground(cc.ravel(), rr.ravel(), np.full(cc.size, hh))
        tr = gdal.Transformer(ds, None, ["METHOD=RPC", f"RPC_HEIGHT={hh!r}"])
        pts, _ = tr.TransformPoints(1, list(zip(lon, lat)))
        pts = np.array(pts)
        worst = max(worst, float(np.max(np.hypot(pts[:, 0] - cc.ravel(), pts[:, 1] - rr.ravel()))))
    print(f"GDAL on the corner grid: max {worst:.2e} px")
    assert worst <= 1e-3
    ds = None
    # and it is not the vendor RPC: GDAL's pixel differs from the vendor's by the correction
    lon, lat = vendor_rpc.pixel_to_ground(
        np.array([100.0, 2900.0]), np.array([100.0, 1900.0]), np.array([500.0] * 2)
    )
    tr = gdal.Transformer(gdal.Open(vrt), None, ["METHOD=RPC", "RPC_HEIGHT=500"])
    pts, _ = tr.TransformPoints(1, list(zip(lon, lat)))
    expect = corr.apply(np.array([100.0, 2900.0]), np.array([100.0, 1900.0]))
    np.testing.assert_allclose(np.array(pts)[:, 0], expect[0], atol=1e-3)
    np.testing.assert_allclose(np.array(pts)[:, 1], expect[1], atol=1e-3)


def test_corrected_rpc_round_trip(vendor_rpc):
    s = CorrectedRpc(vendor_rpc, truth("affine"), W, H)
    col, row, h = (
        np.array([10.0, 1500.0, 2990.0]),
        np.array([5.0, 1000.0, 1995.0]),
        np.array([0.0, 400.0, 1000.0]),
    )
    lon, lat = s.pixel_to_ground(col, row, h)
    c2, r2 = s.ground_to_pixel(lon, lat, h)
    np.testing.assert_allclose(c2, col, atol=1e-8)
    np.testing.assert_allclose(r2, row, atol=1e-8)


# --- bad input -------------------------------------------------------------------------------


def test_too_few_gcps(vendor_rpc):
    rng = np.random.default_rng(1)
    lon, lat, h, col, row = gcps(vendor_rpc, truth("affine"), 3, rng)
    res = refine_rpc(vendor_rpc, lon[:1], lat[:1], h[:1], col[:1], row[:1], "shift")  # 1 is enough
    assert res.dof == 0 and math.isnan(res.sigma0_px)
    assert any("No redundancy" in m for m in res.warnings)
    with pytest.raises(InputError, match="needs at least 1"):
        refine_rpc(vendor_rpc, lon[:1], lat[:1], h[:1], col[:1], row[:1], "shift", check_mask=[True])
    with pytest.raises(InputError, match="needs at least 3"):
        refine_rpc(vendor_rpc, lon[:2], lat[:2], h[:2], col[:2], row[:2], "affine")
    with pytest.raises(InputError, match="needs at least 2"):
        refine_rpc(vendor_rpc, lon[:1], lat[:1], h[:1], col[:1], row[:1], "shift_drift")
    with pytest.raises(InputError, match="Unknown refinement model"):
        refine_rpc(vendor_rpc, lon, lat, h, col, row, "quadratic")


def test_collinear_gcps_for_affine(vendor_rpc):
    t = np.linspace(0.1, 0.9, 6)
    col, row, h = t * W, t * H, np.full(6, 300.0)
    lon, lat = vendor_rpc.pixel_to_ground(col, row, h)
    with pytest.raises(GeometryError, match="on one line"):
        refine_rpc(vendor_rpc, lon, lat, h, col + 3, row + 2, "affine")
    res = refine_rpc(vendor_rpc, lon, lat, h, col + 3, row + 2, "shift_drift")  # rows differ: fine
    assert res.correction.col_coeffs[0] == pytest.approx(3.0, abs=1e-6)
    with pytest.raises(GeometryError, match="same image row"):
        lon2, lat2 = vendor_rpc.pixel_to_ground(col, np.full(6, 700.0), h)
        refine_rpc(vendor_rpc, lon2, lat2, h, col, np.full(6, 702.0), "shift_drift")


def test_gcps_outside_the_image_or_the_rpc_box_are_warned_not_used(vendor_rpc):
    rng = np.random.default_rng(2)
    lon, lat, h, col, row = gcps(vendor_rpc, truth("shift"), 8, rng, noise=0.0)
    col[0] = W + 40.0  # outside the image
    h[1] = vendor_rpc.height_off + vendor_rpc.height_scale + 500.0  # outside the height range
    lon[2] = vendor_rpc.max_long + 0.5  # outside the lon/lat box
    res = refine_rpc(vendor_rpc, lon, lat, h, col, row, "shift", ids=list("ABCDEFGH"))
    assert [p["role"] for p in res.points] == ["excluded"] * 3 + ["fit"] * 5
    assert res.n_fit == 5 and res.n_excluded == 3
    text = " ".join(res.warnings)
    for frag in (
        "GCP A not used",
        "outside the 3000 × 2000 px image",
        "GCP B not used",
        "height range",
        "GCP C",
    ):
        assert frag in text
    assert res.fit_rms_after_px < 1e-6  # the excluded blunders did not reach the fit
    with pytest.raises(InputError, match="were not used"):
        refine_rpc(vendor_rpc, lon[:3], lat[:3], h[:3], col[:3], row[:3], "shift")


def test_rpc_box_without_a_footprint_is_offset_plus_scale(vendor_rpc, tmp_path):
    """An RPC read from a GeoTIFF tag carries no MIN_LONG…MAX_LAT: GCPs in a wrong CRS (here
    EOV coordinates read as UTM 34N, 1500 km away) are still excluded by the normalisation box
    (offset ± scale), not fitted with 190 000 px residuals (regression: the box was skipped)."""
    path = str(tmp_path / "tag.tif")
    ds = gdal.GetDriverByName("GTiff").Create(path, W, H, 1, gdal.GDT_Byte, ["SPARSE_OK=YES"])
    ds.SetMetadata(vendor_rpc.to_gdal_metadata(), "RPC")
    ds = None
    rpc = rpc_io.read_rpc(path)
    assert rpc.min_long is None  # the tag has no footprint
    rng = np.random.default_rng(3)
    lon, lat, h, col, row = gcps(vendor_rpc, truth("shift"), 8, rng, noise=0.0)
    lat[0] += 2 * rpc.lat_scale  # one far outside
    res = refine_rpc(rpc, lon, lat, h, col, row, "shift", ids=list("ABCDEFGH"))
    assert res.n_excluded == 1 and res.points[0]["role"] == "excluded"
    assert "GCP A not used" in " ".join(res.warnings) and "validity box" in " ".join(res.warnings)
    assert res.fit_rms_after_px < 1e-6
    with pytest.raises(InputError, match="check the GCPs' CRS"):
        refine_rpc(rpc, lon + 40.0, lat, h, col, row, "shift")


def test_bad_numbers_and_an_image_without_rpcs(vendor_rpc, tmp_path):
    with pytest.raises(InputError, match="NaN"):
        refine_rpc(vendor_rpc, [19.0, np.nan], [47.0, 47.1], [0, 0], [1, 2], [1, 2], "shift")
    plain = str(tmp_path / "plain.tif")
    gdal.GetDriverByName("GTiff").Create(plain, 10, 10, 1, gdal.GDT_Byte)
    with pytest.raises(RpcError, match="RPC"):
        rpc_io.read_rpc(plain)
    assert os.path.exists(plain)


def test_report_dict_is_json_ready(vendor_rpc):
    import json

    rng = np.random.default_rng(4)
    lon, lat, h, col, row = gcps(vendor_rpc, truth("shift_drift"), 8, rng)
    res = refine_rpc(vendor_rpc, lon, lat, h, col, row, "shift_drift", check_mask=np.arange(8) >= 6)
    d = json.loads(json.dumps(res.to_dict(), allow_nan=False))
    assert d["correction"]["model"] == "shift_drift"
    assert set(d["correction"]["col"]) == {"shift_px", "per_row_px_per_1000px"}
    assert d["n_fit"] == 6 and d["n_check"] == 2 and len(d["points"]) == 8
