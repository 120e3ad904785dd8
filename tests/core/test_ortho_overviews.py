"""core/ortho/overviews.py + the per-pixel warp's overviews (issue 12) against GDAL itself.

The truth is ``gdaladdo -r average``: ``BuildOverviews("AVERAGE", levels)`` on a GeoTIFF holding
the same level 0 (same creation options, same nodata).  Every level must be equal pixel for
pixel — odd sizes (GDAL's weighted windows at a ratio < 2, its unweighted fast path), the
cascade (each level from the previous one), the rounding of integer types, nodata (excluded,
all-nodata windows, GDAL's replacement of an average equal to nodata), several bands, strips of
any height."""

from __future__ import annotations

import os
import threading

import numpy as np
import pytest
from osgeo import gdal

import core.ortho as ortho
from core.ortho import warp
from core.ortho.overviews import OverviewPyramid, in_memory_overviews_unavailable, overview_sizes
from tests.core.test_ortho import make_scene

CO = ["TILED=YES", "BLOCKXSIZE=512", "BLOCKYSIZE=512", "COMPRESS=DEFLATE", "PREDICTOR=2", "NUM_THREADS=2"]


def _gdal_overviews(path: str, arr: np.ndarray, nodata, factors: list[int]) -> list[np.ndarray]:
    """GDAL's AVERAGE overviews of ``arr`` (bands, h, w), written as a tiled DEFLATE GeoTIFF."""
    bands, h, w = arr.shape
    gtype = gdal.GDT_Byte if arr.dtype == np.uint8 else gdal.GDT_UInt16
    ds = gdal.GetDriverByName("GTiff").Create(path, w, h, bands, gtype, CO)
    for b in range(bands):
        if nodata is not None:
            ds.GetRasterBand(b + 1).SetNoDataValue(nodata)
        ds.GetRasterBand(b + 1).WriteArray(arr[b])
    ds = None
    ds = gdal.Open(path, gdal.GA_Update)
    assert ds.BuildOverviews("AVERAGE", factors) == 0
    ds = None
    return _overviews(path)


def _overviews(path: str) -> list[np.ndarray]:
    ds = gdal.Open(path)
    n = ds.GetRasterBand(1).GetOverviewCount()
    return [
        np.stack([ds.GetRasterBand(b + 1).GetOverview(i).ReadAsArray() for b in range(ds.RasterCount)])
        for i in range(n)
    ]


def _ours(arr: np.ndarray, nodata, factors: list[int], seed: int) -> list[np.ndarray]:
    """The pyramid's levels, level 0 pushed in strips of random heights (1 … 300 rows)."""
    bands, h, w = arr.shape
    pyr = OverviewPyramid((w, h), factors, arr.dtype, nodata)
    got = [np.zeros((bands, oh, ow), arr.dtype) for ow, oh in overview_sizes((w, h), factors)]
    filled = [0] * len(factors)
    rng = np.random.default_rng(seed)
    y = 0
    while y < h:
        n = int(rng.integers(1, 300))
        for i, y0, rows in pyr.push(arr[:, y : y + n]):
            assert y0 == filled[i]  # each level's rows come in order, once
            got[i][:, y0 : y0 + rows.shape[1]] = rows
            filled[i] += rows.shape[1]
        y += n
    assert filled == [s[1] for s in overview_sizes((w, h), factors)]
    return got


CASES = [
    # (w, h, bands, dtype, nodata, factors)
    (1024, 512, 1, np.uint8, None, [2, 4, 8]),  # exact ratios 2 only
    (1111, 1037, 3, np.uint8, 0, [2, 4, 8, 16]),  # odd both ways: weighted windows at every level
    (1111, 1037, 1, np.uint8, None, [2, 4, 8, 16]),  # odd, no nodata: GDAL's unweighted fast path
    (1300, 777, 2, np.uint16, None, [2, 4, 8]),  # even width, odd height: fast path per row
    (777, 1300, 1, np.uint16, 7, [2, 4]),  # nodata in the middle of the range: its replacement
    (301, 257, 1, np.uint8, 255, [2, 4, 8]),  # smaller than a block, nodata at the type's maximum
    (5, 3, 2, np.uint8, 0, [2, 4]),  # a few pixels
]


@pytest.mark.parametrize("w, h, bands, dtype, nodata, factors", CASES)
def test_the_pyramid_equals_gdal_s_average_overviews(tmp_path, w, h, bands, dtype, nodata, factors):
    rng = np.random.default_rng(w * h)
    hi = np.iinfo(dtype).max + 1
    arr = rng.integers(0, hi, (bands, h, w)).astype(dtype)
    if nodata is not None:
        arr[:, rng.random((h, w)) < 0.3] = nodata  # scattered: partial windows
        arr[:, : h // 3, : w // 4] = nodata  # a block: windows without a valid pixel
        near = nodata + 1 if nodata < hi - 1 else nodata - 1
        arr[:, rng.random((h, w)) < 0.2] = near  # means that round to the nodata value
        arr[:, h // 2 :: 7, ::5] = nodata - 1 if nodata > 0 else near
    ref = _gdal_overviews(str(tmp_path / "gdal.tif"), arr, nodata, factors)
    got = _ours(arr, nodata, factors, seed=w + h)
    assert [g.shape for g in got] == [r.shape for r in ref]
    for f, g, r in zip(factors, got, ref):
        diff = int((g != r).sum())
        assert diff == 0, f"level {f}: {diff} pixels differ from GDAL's"


def test_each_level_is_computed_from_the_previous_one_as_gdal_does(tmp_path):
    """The cascade and the rounding are visible: averaging level 0 directly (unrounded) gives
    other values at level 4 on this image; GDAL and we agree with the cascade."""
    rng = np.random.default_rng(5)
    arr = rng.integers(1, 256, (1, 64, 64)).astype(np.uint8)
    ref = _gdal_overviews(str(tmp_path / "c.tif"), arr, None, [2, 4])
    direct = (arr[0].reshape(16, 4, 16, 4).astype(np.int32).sum(axis=(1, 3)) + 8) // 16
    assert (direct != ref[1][0]).sum() > 10
    assert np.array_equal(_ours(arr, None, [2, 4], seed=1)[1], ref[1])


def test_what_is_not_replicated_is_named():
    assert in_memory_overviews_unavailable(np.dtype(np.uint8), 0) == ""
    assert in_memory_overviews_unavailable(np.dtype(np.uint16), None) == ""
    assert "float32" in in_memory_overviews_unavailable(np.dtype(np.float32), None)
    assert "not a uint8 value" in in_memory_overviews_unavailable(np.dtype(np.uint8), 0.5)
    assert "not a uint8 value" in in_memory_overviews_unavailable(np.dtype(np.uint8), 256)


@pytest.fixture(scope="module")
def rgb_scene(tmp_path_factory):
    """The synthetic scan as three different bands (the RPCs kept)."""
    scene = make_scene(str(tmp_path_factory.mktemp("ovr")))
    src = gdal.Open(scene["src"])
    a = src.GetRasterBand(1).ReadAsArray().astype(np.int32)
    path = os.path.join(scene["folder"], "rgb.tif")
    ds = gdal.GetDriverByName("GTiff").Create(
        path, src.RasterXSize, src.RasterYSize, 3, gdal.GDT_Byte, ["TILED=YES"]
    )
    for b, band in enumerate((a, (a * 7) % 251 + 1, 256 - a)):
        ds.GetRasterBand(b + 1).WriteArray(np.clip(band, 1, 255).astype(np.uint8))
    ds.SetMetadata(src.GetMetadata("RPC"), "RPC")
    ds = None
    return dict(scene, src=path)


def _plan(scene, name: str, size: tuple[int, int], res_m: float, **kw):
    """A per-pixel plan of ``size`` px centred on the scene (past the image's footprint: nodata)."""
    cx, cy = scene["centre"]
    w, h = size
    bounds = (cx - w * res_m / 2, cy - h * res_m / 2, cx + w * res_m / 2, cy + h * res_m / 2)
    plan = ortho.plan_orthorectify(
        scene["src"], scene["dem"], os.path.join(scene["folder"], name), "EPSG:23700",
        resolution_m=res_m, bounds=bounds, **kw,
    )  # fmt: skip
    assert plan.method == "per-pixel" and plan.size == size
    return plan


def _check_like_gdaladdo(plan, tmp_path) -> str:
    """Our overviews equal gdaladdo's on a copy of our level 0, level by level, band by band,
    with the same directories (size, tiling, compression, predictor); the copy's path."""
    out = gdal.Open(plan.output_path)
    copy = str(tmp_path / ("copy_" + os.path.basename(plan.output_path)))
    gdal.Translate(copy, out, creationOptions=plan.creation_options())
    levels = warp._overview_levels(*plan.size)
    assert levels and out.GetRasterBand(1).GetOverviewCount() == len(levels)
    c = gdal.Open(copy, gdal.GA_Update)
    assert c.GetRasterBand(1).GetOverviewCount() == 0
    assert c.BuildOverviews("AVERAGE", levels) == 0
    c = None
    ours, ref = _overviews(plan.output_path), _overviews(copy)
    for f, g, r in zip(levels, ours, ref):
        assert g.shape == r.shape
        assert np.array_equal(g, r), f"level {f}: {int((g != r).sum())} pixels differ from gdaladdo's"
    for i in range(1, len(levels) + 1):
        a, b = gdal.Open(f"GTIFF_DIR:{i + 1}:{plan.output_path}"), gdal.Open(f"GTIFF_DIR:{i + 1}:{copy}")
        assert (a.RasterXSize, a.RasterYSize) == (b.RasterXSize, b.RasterYSize)
        assert a.GetRasterBand(1).GetBlockSize() == b.GetRasterBand(1).GetBlockSize()
        assert a.GetMetadata("IMAGE_STRUCTURE") == b.GetMetadata("IMAGE_STRUCTURE")
    out = None
    return copy


@pytest.mark.parametrize(
    "size, res_m, nodata",
    [
        ((1111, 1037), 0.9, 0.0),  # odd, not a multiple of the blocks, levels 2 and 4, nodata
        ((1300, 1025), 0.8, None),  # even × odd, no nodata: the fill value 0 is averaged as GDAL does
        ((601, 300), 1.5, 0.0),  # smaller than one block of the warp (1024 × 512)
    ],
)
def test_the_warp_s_overviews_equal_gdaladdo_s(rgb_scene, tmp_path, monkeypatch, size, res_m, nodata):
    plan = _plan(rgb_scene, f"rgb_{size[0]}_{nodata}.tif", size, res_m, nodata=nodata)
    assert warp._overviews_in_warp(plan) == warp._overview_levels(*size)
    calls = []
    real = gdal.Dataset.BuildOverviews
    monkeypatch.setattr(
        gdal.Dataset, "BuildOverviews", lambda ds, r, *a, **k: calls.append(r) or real(ds, r, *a, **k)
    )
    ortho.run_orthorectify(plan)
    monkeypatch.undo()
    assert calls == ["NONE"]  # the pixels come from the warp, not from GDAL's AVERAGE
    _check_like_gdaladdo(plan, tmp_path)
    ds = gdal.Open(plan.output_path)
    valid = ds.GetRasterBand(1).ReadAsArray() != 0
    assert 0.2 < valid.mean() < 0.95  # the image and nodata around it


def test_16_bit_data_too(rgb_scene, tmp_path):
    """A UInt16 source (GDAL's other integer work type): the warp's overviews are gdaladdo's."""
    src = gdal.Open(rgb_scene["src"])
    a = src.GetRasterBand(1).ReadAsArray().astype(np.uint16) * 257
    path = os.path.join(rgb_scene["folder"], "u16.tif")
    ds = gdal.GetDriverByName("GTiff").Create(path, src.RasterXSize, src.RasterYSize, 1, gdal.GDT_UInt16)
    ds.GetRasterBand(1).WriteArray(a)
    ds.SetMetadata(src.GetMetadata("RPC"), "RPC")
    ds = None
    plan = _plan(dict(rgb_scene, src=path), "u16_out.tif", (1111, 1037), 0.9, nodata=0.0)
    assert warp._overviews_in_warp(plan) == [2, 4]
    ortho.run_orthorectify(plan)
    out = gdal.Open(plan.output_path)
    assert out.GetRasterBand(1).DataType == gdal.GDT_UInt16
    out = None
    _check_like_gdaladdo(plan, tmp_path)


def test_no_hang_and_the_same_overviews_with_a_small_block_cache(rgb_scene, tmp_path):
    """The output (3 × 2400 × 2200 px, 16 MB) far larger than GDAL's block cache (2 MB, so
    blocks are flushed and compressed by NUM_THREADS while the warp goes on): it finishes (a
    hang, as BuildOverviews on the open dataset did in GDAL 3.6, fails here after 300 s) and
    the overviews are still gdaladdo's.  Every block is written once: the file is no larger
    than gdaladdo's (written band by band, a pixel-interleaved block flushed before its other
    bands came was written again later: 3.07 MB against 1.86 MB)."""
    plan = _plan(rgb_scene, "small_cache.tif", (2400, 2200), 0.45, nodata=0.0)
    before = gdal.GetCacheMax()
    errors = []

    def run():
        try:
            ortho.run_orthorectify(plan)
        except Exception as e:  # reported below
            errors.append(e)

    gdal.SetCacheMax(2 * 1024 * 1024)
    try:
        t = threading.Thread(target=run, daemon=True)
        t.start()
        t.join(300)
        assert not t.is_alive(), "the warp with overviews hung with a small block cache"
    finally:
        gdal.SetCacheMax(before)
    assert not errors, errors
    copy = _check_like_gdaladdo(plan, tmp_path)
    assert os.path.getsize(plan.output_path) <= os.path.getsize(copy) + 64


def test_float_data_keep_gdal_s_build_overviews(tmp_path):
    scene = make_scene(str(tmp_path / "f"), coordinate_bands=True)
    plan = ortho.plan_orthorectify(
        scene["src"], scene["dem"], str(tmp_path / "f.tif"), "EPSG:23700", nodata=-1.0
    )
    assert plan.method == "per-pixel" and warp._overviews_in_warp(plan) == []
    ortho.run_orthorectify(plan)
    _check_like_gdaladdo(plan, tmp_path)
