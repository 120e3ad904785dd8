"""RpcModel: term order, evaluation, inverse, GDAL metadata — against an independent
hand-written RPC00B evaluation (method.md §5) and GDAL's own RPC transformer."""

from __future__ import annotations

import numpy as np
import pytest
from osgeo import gdal

from core.errors import RpcError
from core.rpc.model import RPC_TERM_NAMES, RpcModel, pixel_to_rpc_image, rpc_image_to_pixel, rpc_terms
from core.sensor import SensorModel

KEYS = (
    "LINE_OFF SAMP_OFF LAT_OFF LONG_OFF HEIGHT_OFF LINE_SCALE SAMP_SCALE LAT_SCALE LONG_SCALE "
    "HEIGHT_SCALE LINE_NUM_COEFF LINE_DEN_COEFF SAMP_NUM_COEFF SAMP_DEN_COEFF MIN_LONG MIN_LAT "
    "MAX_LONG MAX_LAT ERR_BIAS ERR_RAND"
).split()


def hand_terms(L, P, H):
    """method.md §5, written out term by term."""
    return [1, L, P, H, L * P, L * H, P * H, L**2, P**2, H**2, P * L * H, L**3, L * P**2,
            L * H**2, L**2 * P, P**3, P * H**2, L**2 * H, P**2 * H, H**3]  # fmt: skip


def random_rpc(seed=0) -> RpcModel:
    rng = np.random.default_rng(seed)

    def poly(scale):
        c = rng.normal(0, scale, 20)
        return c

    ln, sn = poly(0.01), poly(0.01)
    ln[1:4] = [0.05, -1.0, 0.02]
    sn[1:4] = [1.0, 0.03, -0.01]
    ld, sd = poly(0.005), poly(0.005)
    ld[0] = sd[0] = 1.0
    return RpcModel(
        line_off=5999.5, samp_off=6001.5, lat_off=47.5, long_off=19.0, height_off=250.0,
        line_scale=6000.0, samp_scale=6000.0, lat_scale=0.03, long_scale=0.045, height_scale=200.0,
        line_num=ln, line_den=ld, samp_num=sn, samp_den=sd,
        min_long=18.95, min_lat=47.47, max_long=19.05, max_lat=47.53, err_bias_m=0.5, err_rand_m=0.2,
        width=12000, height=12000,
    )  # fmt: skip


def test_term_order_is_rpc00b():
    assert list(RPC_TERM_NAMES) == "1 L P H LP LH PH L2 P2 H2 PLH L3 LP2 LH2 L2P P3 PH2 L2H P2H H3".split()
    L, P, H = 0.3, -0.7, 0.45
    np.testing.assert_allclose(rpc_terms(L, P, H), hand_terms(L, P, H), rtol=0, atol=1e-15)


def test_evaluation_matches_hand_formula():
    rpc = random_rpc()
    lon, lat, h = 19.013, 47.482, 310.0
    L, P, H = (lon - 19.0) / 0.045, (lat - 47.5) / 0.03, (h - 250.0) / 200.0
    t = np.array(hand_terms(L, P, H))
    line = (t @ rpc.line_num) / (t @ rpc.line_den) * 6000.0 + 5999.5
    samp = (t @ rpc.samp_num) / (t @ rpc.samp_den) * 6000.0 + 6001.5
    s, l = rpc.ground_to_rpc_image(lon, lat, h)
    assert s == pytest.approx(samp, abs=1e-9) and l == pytest.approx(line, abs=1e-9)
    col, row = rpc.ground_to_pixel(lon, lat, h)
    # GDAL pixel = RPC image + 0.5 (the centre of the top-left pixel is samp = line = 0)
    assert col == pytest.approx(samp + 0.5, abs=1e-9) and row == pytest.approx(line + 0.5, abs=1e-9)


def test_half_pixel_convention_helpers():
    s, l = pixel_to_rpc_image(0.5, 0.5)
    assert (s, l) == (0.0, 0.0)
    assert tuple(rpc_image_to_pixel(0.0, 0.0)) == (0.5, 0.5)


def test_vectorized_and_broadcast():
    rpc = random_rpc()
    lon = np.linspace(18.97, 19.03, 7)
    col, row = rpc.ground_to_pixel(lon[:, None], 47.5, np.array([150.0, 350.0]))
    assert col.shape == (7, 2)
    c0, r0 = rpc.ground_to_pixel(lon[3], 47.5, 350.0)
    assert col[3, 1] == pytest.approx(c0) and row[3, 1] == pytest.approx(r0)


def test_inverse_newton_round_trip():
    rpc = random_rpc()
    rng = np.random.default_rng(1)
    lon = rng.uniform(18.96, 19.04, 500)
    lat = rng.uniform(47.475, 47.525, 500)
    h = rng.uniform(100, 400, 500)
    col, row = rpc.ground_to_pixel(lon, lat, h)
    lon2, lat2 = rpc.pixel_to_ground(col, row, h)
    assert np.max(np.abs(lon2 - lon)) < 1e-10 and np.max(np.abs(lat2 - lat)) < 1e-10


def test_metadata_has_every_gdal_key_and_round_trips_exactly():
    rpc = random_rpc()
    md = rpc.to_gdal_metadata()
    assert set(KEYS) <= set(md)
    for k in ("LINE_NUM_COEFF", "LINE_DEN_COEFF", "SAMP_NUM_COEFF", "SAMP_DEN_COEFF"):
        assert len(md[k].split()) == 20
    back = RpcModel.from_gdal_metadata(md)
    for attr in ("line_num", "line_den", "samp_num", "samp_den"):
        assert np.array_equal(getattr(back, attr), getattr(rpc, attr))
    assert back.err_bias_m == 0.5 and back.err_rand_m == 0.2 and back.max_lat == 47.53
    # GDAL's "KEY=VALUE" list form too
    back2 = RpcModel.from_gdal_metadata([f"{k}={v}" for k, v in md.items()])
    assert back2.line_off == rpc.line_off


def test_agrees_with_gdal_rpc_transformer_both_ways():
    """GDAL's evaluation of our metadata is the independent truth for order and offsets."""
    rpc = random_rpc(3)
    ds = gdal.GetDriverByName("MEM").Create("", 12000, 12000, 1)
    ds.SetMetadata(rpc.to_gdal_metadata(), "RPC")
    rng = np.random.default_rng(2)
    lon = rng.uniform(18.97, 19.03, 200)
    lat = rng.uniform(47.48, 47.52, 200)
    for h in (120.0, 380.0):
        tr = gdal.Transformer(ds, None, ["METHOD=RPC", f"RPC_HEIGHT={h}"])
        pts, ok = tr.TransformPoints(1, list(zip(lon, lat)))
        pts = np.array(pts)
        col, row = rpc.ground_to_pixel(lon, lat, h)
        assert all(ok)
        assert np.max(np.abs(pts[:, 0] - col)) < 1e-7 and np.max(np.abs(pts[:, 1] - row)) < 1e-7
        # inverse: GDAL's own iteration vs our Newton
        pts2, ok2 = tr.TransformPoints(0, list(zip(col, row)))
        pts2 = np.array(pts2)
        lon2, lat2 = rpc.pixel_to_ground(col, row, h)
        assert np.max(np.abs(pts2[:, 0] - lon2)) < 1e-6 and np.max(np.abs(pts2[:, 1] - lat2)) < 1e-6


def test_is_a_sensor_model():
    assert isinstance(random_rpc(), SensorModel)


@pytest.mark.parametrize(
    "change, match",
    [
        (lambda md: md.pop("LINE_OFF"), "LINE_OFF"),
        (lambda md: md.update(LINE_NUM_COEFF="1 2 3"), "20"),
        (lambda md: md.update(SAMP_SCALE="abc"), "not a number"),
        (lambda md: md.update(LAT_SCALE="0"), "zero"),
    ],
)
def test_bad_metadata_raises_rpc_error(change, match):
    md = random_rpc().to_gdal_metadata()
    change(md)
    with pytest.raises(RpcError, match=match):
        RpcModel.from_gdal_metadata(md)


def test_none_metadata_raises():
    with pytest.raises(RpcError, match="no RPC"):
        RpcModel.from_gdal_metadata(None)
