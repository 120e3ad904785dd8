"""core.ortho.build_mosaic: the VRT mosaic of orthophotos, checked against numpy's own composite
of the same rasters (later on top, its nodata / alpha transparent)."""

from __future__ import annotations

import os

import numpy as np
import pytest
from osgeo import gdal, osr

from core.errors import InputError
from core.ortho import build_mosaic

CELL = 10.0


def _write(path, x0, y0, data, epsg=32634, nodata=None, alpha=None):
    """A north-up GeoTIFF of `data` (rows, cols) with its top-left corner at (x0, y0)."""
    bands = 1 + (alpha is not None)
    ds = gdal.GetDriverByName("GTiff").Create(str(path), data.shape[1], data.shape[0], bands, gdal.GDT_Byte)
    ds.SetGeoTransform((x0, CELL, 0.0, y0, 0.0, -CELL))
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(epsg)
    ds.SetSpatialRef(srs)
    ds.GetRasterBand(1).WriteArray(data)
    if nodata is not None:
        ds.GetRasterBand(1).SetNoDataValue(nodata)
    if alpha is not None:
        ds.GetRasterBand(2).WriteArray(alpha)
        ds.GetRasterBand(2).SetColorInterpretation(gdal.GCI_AlphaBand)
    ds = None
    return str(path)


def _pair(tmp_path, use_alpha):
    """A: 40 × 40 cells of 50 at (500000, 5300000); B: 40 × 40 of 200 shifted 20 cells east and
    10 south, its upper-left triangle empty (nodata 0 or alpha 0)."""
    a = np.full((40, 40), 50, np.uint8)
    b = np.full((40, 40), 200, np.uint8)
    r, c = np.mgrid[0:40, 0:40]
    empty = r + c < 30
    if use_alpha:
        pa = _write(tmp_path / "a.tif", 500000, 5300000, a, alpha=np.full_like(a, 255))
        pb = _write(tmp_path / "b.tif", 500200, 5299900, np.where(empty, 0, b), alpha=np.where(empty, 0, 255))
    else:
        pa = _write(tmp_path / "a.tif", 500000, 5300000, a, nodata=0)
        pb = _write(tmp_path / "b.tif", 500200, 5299900, np.where(empty, 0, b).astype(np.uint8), nodata=0)
    # numpy's composite on the union grid: 60 columns × 50 rows
    truth = np.zeros((50, 60), np.uint8)
    truth[0:40, 0:40] = 50
    sub = truth[10:50, 20:60]
    sub[~empty] = 200
    return pa, pb, truth


@pytest.mark.parametrize("use_alpha", [False, True])
def test_mosaic_later_on_top_empty_parts_transparent(tmp_path, use_alpha):
    pa, pb, truth = _pair(tmp_path, use_alpha)
    out = str(tmp_path / "mosaic.vrt")
    info = build_mosaic([pa, pb], out)
    assert info["output"] == out and (info["width_px"], info["height_px"]) == (60, 50)
    ds = gdal.Open(out)
    got = ds.GetRasterBand(1).ReadAsArray()
    assert ds.GetGeoTransform() == (500000.0, CELL, 0.0, 5300000.0, 0.0, -CELL)
    assert np.array_equal(got, truth), np.argwhere(got != truth)[:5]
    if use_alpha:
        alpha = ds.GetRasterBand(2).ReadAsArray()
        assert np.array_equal(alpha > 0, truth > 0)
    # sources relative to the VRT (the mosaic moves with its folder)
    assert 'relativeToVRT="1"' in open(out, encoding="utf-8").read()
    assert not [n for n in os.listdir(tmp_path) if n.startswith(".")]  # no temporary file left


def test_mosaic_refuses_what_it_cannot_do(tmp_path):
    pa, pb, _ = _pair(tmp_path, False)
    out = str(tmp_path / "m.vrt")
    with pytest.raises(InputError, match="at least one"):
        build_mosaic([], out)
    with pytest.raises(InputError, match="same file as the orthophoto a.tif"):
        build_mosaic([pa, pb], pa)
    other = _write(tmp_path / "c.tif", 500000, 5300000, np.ones((5, 5), np.uint8), epsg=32633)
    with pytest.raises(InputError, match="another CRS"):
        build_mosaic([pa, other], out)
    alpha = _write(
        tmp_path / "d.tif", 500000, 5300000, np.ones((5, 5), np.uint8), alpha=np.ones((5, 5), np.uint8)
    )
    with pytest.raises(InputError, match="same bands"):
        build_mosaic([pa, alpha], out)
    bare = tmp_path / "e.tif"
    gdal.GetDriverByName("GTiff").Create(str(bare), 5, 5, 1, gdal.GDT_Byte).FlushCache()  # closed at once
    with pytest.raises(InputError, match="no georeference"):
        build_mosaic([pa, str(bare)], out)
    assert not os.path.exists(out)
    build_mosaic([pa, pb], out)
    before = open(out, "rb").read()
    with pytest.raises(InputError, match="exists"):
        build_mosaic([pb], out)
    assert open(out, "rb").read() == before
    info = build_mosaic([pb], out, overwrite=True)
    assert info["width_px"] == 40
