"""RPCs from the push-broom LOS model: forward and reverse fits, published-style table, GDAL agreement."""

from __future__ import annotations

import copy
import math
import warnings

import numpy as np
import pytest
from osgeo import gdal

from core.pushbroom.metadata import pushbroom_from_dict
from core.rpc.reverse import (
    ReverseRpc,
    check_points,
    fit_and_validate,
    forward_validation,
    validation_html,
)

HEIGHTS = (-100.0, 1500.0)

gdal.UseExceptions()


@pytest.fixture(scope="module")
def result(model):
    return fit_and_validate(model, HEIGHTS, order=3)


def test_forward_rpc_meets_the_bar_at_independent_check_points(result):
    rep = result["report"]
    assert rep["check_points"] > 2000
    for axis in ("line", "sample"):
        s = rep["forward"][axis]
        assert s["rmse"] <= 0.01, (axis, s)
        assert s["max"] <= 0.05, (axis, s)
    assert result["rpc_fit"].rms_px <= 0.01 and result["rpc_fit"].max_px <= 0.05


def test_reverse_rpc_error_in_metres(result):
    rev = result["report"]["reverse"]
    assert rev["unit"] == "m"
    # 0.01 px of a 23.5 m GSD is 0.235 m; the reverse fit is far better
    assert rev["horizontal"]["rmse"] < 0.05, rev
    assert rev["horizontal"]["max"] < 0.25, rev


def test_check_points_are_not_the_fit_points(model):
    col, row, h, _, _ = check_points(model, HEIGHTS)
    fit_cols = np.linspace(-0.1 * 6000, 1.1 * 6000, 40)
    interior = (col > 0) & (col < 6000)
    assert np.min(np.abs(col[interior][:, None] - fit_cols[None, :])) > 50.0
    fit_rows = np.linspace(-0.1 * 4000, 1.1 * 4000, 40)
    interior = (row > 0) & (row < 4000)
    assert np.min(np.abs(row[interior][:, None] - fit_rows[None, :])) > 50.0
    layers = np.linspace(HEIGHTS[0] - 160, HEIGHTS[1] + 160, 10)
    inner_h = (h > HEIGHTS[0]) & (h < HEIGHTS[1])
    assert np.min(np.abs(h[inner_h][:, None] - layers[None, :])) > 50.0


def test_reverse_rpc_serialises(result, model):
    rev = result["reverse"]
    again = ReverseRpc.from_dict(rev.to_dict())
    c, r, h = (
        np.array([10.0, 3000.0, 5990.0]),
        np.array([5.0, 2000.0, 3995.0]),
        np.array([0.0, 700.0, 1500.0]),
    )
    assert np.allclose(again.pixel_to_ground(c, r, h), rev.pixel_to_ground(c, r, h), rtol=0, atol=1e-12)


def test_the_check_can_fail_attitude_jitter_breaks_a_cubic_rpc(doc):
    """A 1 Hz, 20 µrad pitch jitter (≈ 0.7 px along track) is not polynomial: the table must show it."""
    d = copy.deepcopy(doc)
    for s in d["attitude"]["samples"]:
        s["pitch_deg"] += math.degrees(20e-6 * math.sin(2 * math.pi * s["t_s"]))
    jittery = pushbroom_from_dict(d)
    from core.rpc.fit import fit_rpc_terrain_independent

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the fitter rightly warns about its denominator here
        fit = fit_rpc_terrain_independent(jittery, HEIGHTS, order=3, grid=(20, 20, 5))
    pts = check_points(jittery, HEIGHTS, grid=(20, 20, 5))
    table = forward_validation(fit.rpc, *pts)
    assert table["line"]["rmse"] > 0.05


def test_gdal_rpc_transformer_on_a_written_vrt_agrees_with_the_los(result, model, tmp_path):
    from core.rpc.io import write_vrt

    raw = str(tmp_path / "scene.tif")
    gtiff = gdal.GetDriverByName("GTiff")
    ds = gtiff.Create(raw, model.width, model.height, 1, gdal.GDT_Byte, ["SPARSE_OK=TRUE"])
    del ds
    vrt_path = write_vrt(raw, result["rpc_fit"].rpc)
    ds = gdal.Open(vrt_path)
    assert ds.GetMetadata("RPC")
    col, row, h, lon, lat = check_points(model, HEIGHTS, grid=(20, 20, 4))
    dc, dr = [], []
    for hh in np.unique(h):
        sel = h == hh
        tr = gdal.Transformer(ds, None, ["METHOD=RPC", f"RPC_HEIGHT={hh!r}"])
        pts = np.c_[lon[sel], lat[sel], np.zeros(sel.sum())]
        out, ok = tr.TransformPoints(1, pts.tolist())
        out = np.array(out)
        assert all(ok)
        dc.append(out[:, 0] - col[sel])
        dr.append(out[:, 1] - row[sel])
    dc, dr = np.concatenate(dc), np.concatenate(dr)
    for d in (dc, dr):
        assert math.sqrt(np.mean(d * d)) <= 0.01
        assert np.max(np.abs(d)) <= 0.05


def test_validation_html_has_the_table(result):
    html = validation_html(result["report"])
    assert "<table" in html and "RMSE" in html and "line" in html and "sample" in html
    assert f"{result['report']['forward']['line']['rmse']:.6f}" in html


def test_tight_ephemeris_coverage_narrows_the_grid_margin(doc):
    """Ephemeris/attitude ending just past the image: the fit grid stays inside the coverage."""
    from core.rpc.reverse import grid_margin

    d = copy.deepcopy(doc)
    d["sensor"]["detectors"] = d["image"]["samples"] = 1000
    d["image"]["lines"] = 800
    period = d["timing"]["line_period_s"]
    t0 = d["timing"]["first_line_time_s"]
    t1 = t0 + 800 * period
    d["attitude"]["samples"] = [s for s in d["attitude"]["samples"] if t0 - 0.26 <= s["t_s"] <= t1 + 0.26]
    tight = pushbroom_from_dict(d)
    m = grid_margin(tight)
    assert 0.0 < m < 0.1
    res = fit_and_validate(tight, HEIGHTS, order=3, grid=(15, 15, 5))
    assert res["report"]["grid_margin"] == m
    assert res["report"]["forward"]["line"]["rmse"] <= 0.01
