"""Heights and datums (method.md §6): the two modes, end to end through GDAL.

Consistent-datum mode: the RPC carries the GCPs' orthometric heights and the DEM is in the
same datum (the other RPC tests).  Ellipsoidal mode: the RPC is fitted in ellipsoidal
heights h = H + N (EGM96, egm96_15.gtx), recorded in the VRT; GDAL then reproduces the
rigorous camera when given ellipsoidal heights — and is tens of pixels off when given
orthometric ones, which is why the mode must be recorded.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from osgeo import gdal

from core.geodesy import HeightConverter
from core.rpc import io as rpc_io
from core.rpc.fit import fit_rpc_terrain_independent
from tests.core.test_rpc_sensors import HEIGHT_RANGE, archive_sensor, random_ground_points


class EllipsoidalSensor:
    """A sensor fitted in orthometric heights, seen in ellipsoidal heights h = H + N."""

    def __init__(self, inner, converter: HeightConverter):
        self.inner, self.conv = inner, converter
        self.width, self.height = inner.width, inner.height

    def ground_to_pixel(self, lon, lat, h):
        return self.inner.ground_to_pixel(lon, lat, self.conv.ellipsoidal_to_orthometric(lon, lat, h))

    def pixel_to_ground(self, col, row, h):
        h = np.asarray(h, float)
        lon, lat = self.inner.pixel_to_ground(col, row, h)
        for _ in range(3):  # N varies by centimetres over the footprint: converges at once
            lon, lat = self.inner.pixel_to_ground(col, row, self.conv.ellipsoidal_to_orthometric(lon, lat, h))
        return lon, lat


@pytest.fixture(scope="module")
def converter():
    try:
        return HeightConverter("egm96_15.gtx")
    except Exception as exc:  # pragma: no cover - proj-data missing
        pytest.skip(f"EGM96 grid not available: {exc}")


def test_ellipsoidal_mode_end_to_end(converter, tmp_path):
    inner = archive_sensor("cubic")
    sensor = EllipsoidalSensor(inner, converter)
    lon, lat, H, col, row = random_ground_points(inner, 1000, 21)
    n = converter.geoid_undulation(lon, lat)
    assert 40.0 < float(np.mean(n)) < 50.0  # EGM96 in central Hungary: ≈ 44 m
    h_range = (HEIGHT_RANGE[0] + float(n.min()) - 1.0, HEIGHT_RANGE[1] + float(n.max()) + 1.0)
    fit = fit_rpc_terrain_independent(sensor, h_range, order=3)
    assert fit.max_px <= 0.01

    scan = str(tmp_path / "photo.tif")
    gdal.GetDriverByName("GTiff").Create(scan, inner.width, inner.height, 1, gdal.GDT_Byte, ["SPARSE_OK=YES"])
    mode = rpc_io.HeightMode("ellipsoidal", "egm96_15.gtx", "EGM96")
    vrt = rpc_io.write_vrt(scan, fit.rpc, height_mode=mode)
    assert rpc_io.read_height_mode(vrt) == mode
    assert os.path.basename(vrt) == "photo.vrt"

    ds = gdal.Open(vrt)
    tr = gdal.Transformer(ds, None, ["METHOD=RPC", "RPC_HEIGHT=0"])
    ell, _ = tr.TransformPoints(1, list(zip(lon, lat, H + n)))
    ortho, _ = tr.TransformPoints(1, list(zip(lon, lat, H)))
    tr = ds = None
    ell, ortho = np.array(ell), np.array(ortho)
    e_ell = np.hypot(ell[:, 0] - col, ell[:, 1] - row)
    e_ortho = np.hypot(ortho[:, 0] - col, ortho[:, 1] - row)
    assert e_ell.max() <= 0.01
    # the wrong datum: relief displacement of N ≈ 44 m, up to ≈ 100 px at the image edge
    assert e_ortho.max() > 20.0
