"""core/ortho/demedge.py: GDAL 3.6's DEM height, edges included, against GDAL's RPC transformer.

The truth is GDAL itself: an RPC whose line is lat + h (and sample lon), so that the line GDAL's
RPC transformer returns for a longitude/latitude with ``RPC_DEM`` gives back the height it took
from the DEM — at random points inside, on and beyond the DEM's outer half cell, for the whole
raster and for a window of it that reaches only the right and bottom edges."""

from __future__ import annotations

import numpy as np
import pytest
from osgeo import gdal, osr

from core.ortho.demedge import dem_heights_gdal

W, H = 9, 7
LON0, LAT0, CELL = 19.0, 47.0, 0.01


@pytest.fixture(scope="module")
def gdal_height(tmp_path_factory):
    folder = tmp_path_factory.mktemp("demedge")
    rng = np.random.default_rng(3)
    z = (100 + 50 * rng.random((H, W))).astype(np.float32)
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(4326)
    dem = gdal.GetDriverByName("GTiff").Create(str(folder / "dem.tif"), W, H, 1, gdal.GDT_Float32)
    dem.SetGeoTransform((LON0, CELL, 0, LAT0, 0, -CELL))
    dem.SetProjection(srs.ExportToWkt())
    dem.GetRasterBand(1).WriteArray(z)
    dem = None
    img = gdal.GetDriverByName("MEM").Create("", 1000, 1000, 1)
    zero = ["0"] * 20
    img.SetMetadata(
        {
            "LINE_OFF": "500",
            "SAMP_OFF": "500",
            "LAT_OFF": "46.97",
            "LONG_OFF": "19.04",
            "HEIGHT_OFF": "0",
            "LINE_SCALE": "500",
            "SAMP_SCALE": "500",
            "LAT_SCALE": "0.1",
            "LONG_SCALE": "0.1",
            "HEIGHT_SCALE": "1000",
            "LINE_NUM_COEFF": " ".join(["0", "0", "1", "1"] + zero[4:]),  # P + H
            "LINE_DEN_COEFF": " ".join(["1"] + zero[1:]),
            "SAMP_NUM_COEFF": " ".join(["0", "1"] + zero[2:]),  # L
            "SAMP_DEN_COEFF": " ".join(["1"] + zero[1:]),
        },
        "RPC",
    )
    dst = gdal.GetDriverByName("MEM").Create("", 1, 1, 1)
    dst.SetGeoTransform((0, 1, 0, 0, 0, 1))
    dst.SetProjection(srs.ExportToWkt())
    holder = [
        gdal.Transformer(
            img, dst, ["METHOD=RPC", f"RPC_DEM={folder / 'dem.tif'}", "RPC_DEMINTERPOLATION=bilinear"]
        )
    ]

    def height(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        lon, lat = LON0 + CELL * u, LAT0 - CELL * v
        out, ok = holder[0].TransformPoints(1, list(zip(lon.tolist(), lat.tolist(), [0.0] * len(u))))
        line = np.array([p[1] for p in out])
        h = ((line - 0.5 - 500) / 500 - (lat - 46.97) / 0.1) * 1000
        return np.where(np.array(ok, bool), h, np.nan)

    yield z.astype(float), height
    holder.clear()  # the transformer before the datasets it refers to (else a crash at exit)
    img = dst = None


def _points(rng, n):
    u = rng.uniform(-1.7, W + 0.7, n)
    v = rng.uniform(-1.7, H + 0.7, n)
    # away from the limits, where GDAL's own rounding of the position decides
    limits = np.array([-1.0, -0.5, 0.0, 0.5])
    far = np.ones(n, bool)
    for lim in limits:
        far &= np.abs(u - lim) > 1e-6
        far &= np.abs(v - lim) > 1e-6
    for lim in (W - 0.5, W, W - 1.0):
        far &= np.abs(u - lim) > 1e-6
    for lim in (H - 0.5, H, H - 1.0):
        far &= np.abs(v - lim) > 1e-6
    return u[far], v[far]


def test_heights_equal_gdal_s_inside_and_in_the_outer_band(gdal_height):
    z, height = gdal_height
    u, v = _points(np.random.default_rng(7), 6000)
    truth = height(u, v)
    ours, inside = dem_heights_gdal(z, u, v)
    assert (np.isnan(ours) == np.isnan(truth)).all()
    ok = ~np.isnan(truth)
    assert np.abs(ours[ok] - truth[ok]).max() < 1e-4  # GDAL's float32 DEM, its line back to h
    band = ok & ~inside
    assert band.sum() > 500  # the outer band was exercised: extrapolated and nearest parts
    assert ((u > 0.5) & (u < W - 0.5) & (v > 0.5) & (v < H - 0.5) == inside).all()


def test_a_window_reaching_the_right_and_bottom_edges(gdal_height):
    z, height = gdal_height
    c0, r0 = 3, 2
    rng = np.random.default_rng(8)
    u, v = _points(rng, 10000)
    keep = (u > c0 + 1) & (v > r0 + 1)  # the window's margin: never near its inner edges
    u, v = u[keep], v[keep]
    truth = height(u, v)
    ours, _ = dem_heights_gdal(z[r0:, c0:], u - c0, v - r0, (-c0, -r0, W - c0, H - r0))
    assert (np.isnan(ours) == np.isnan(truth)).all()
    ok = ~np.isnan(truth)
    assert ok.sum() > 1000 and np.abs(ours[ok] - truth[ok]).max() < 1e-4
