"""A synthetic satellite scene with a "vendor" RPC and a known image-space bias, for the RPC
refinement tests (core/rpc/refine.py, Refine RPC with GCPs, the Ground control dock).

The vendor RPC is the 3rd-order RPC00B of our push-broom line-of-sight model (a LISS-III-like
scene, tests/synthetic/pushbroom_scene.py); the true sensor is that RPC followed by a known
`ImageCorrection` (shift, shift + drift, affine).  GCPs are true ground points (pixel uniform in
the image, heights 0…1000 m ellipsoidal) measured with Gaussian pixel noise.
"""

from __future__ import annotations

import functools
import warnings

import numpy as np
from osgeo import gdal

from core.rpc.fit import fit_rpc_terrain_independent
from core.rpc.refine import ImageCorrection

HEIGHTS_M = (0.0, 1000.0)
TRUE_BIAS = {
    "shift": ((3.0, 0.0, 0.0), (2.1, 0.0, 0.0)),
    "shift_drift": ((3.0, 0.0, 0.6), (2.1, 0.0, -0.4)),
    "affine": ((3.0, 0.4, -0.25), (2.1, 0.3, 0.5)),
}


@functools.lru_cache(maxsize=4)
def vendor_rpc(samples: int = 3000, lines: int = 2000):
    """The scene's RPC (an `RpcModel`, width × height = samples × lines px)."""
    from tests.synthetic.pushbroom_scene import synthetic_liss3_model

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fit = fit_rpc_terrain_independent(
            synthetic_liss3_model(lines=lines, samples=samples), HEIGHTS_M, order=3
        )
    assert fit.max_px < 1e-4
    return fit.rpc


def true_bias(model: str, width: int, height: int) -> ImageCorrection:
    a, b = TRUE_BIAS[model]
    return ImageCorrection(model, a, b, (width / 2, height / 2))


def measured_gcps(rpc, corr: ImageCorrection, n: int, rng, noise_px: float = 0.3, margin_px: float = 50.0):
    """(lon°, lat°, h m, col, row): n true ground points and their measured pixels (true + noise)."""
    w, h_img = int(rpc.width), int(rpc.height)
    col = rng.uniform(margin_px, w - margin_px, n)
    row = rng.uniform(margin_px, h_img - margin_px, n)
    h = rng.uniform(*HEIGHTS_M, n)
    lon, lat = rpc.pixel_to_ground(*corr.invert(col, row), h)
    return lon, lat, h, col + rng.normal(0, noise_px, n), row + rng.normal(0, noise_px, n)


def write_rpc_raster(path: str, rpc, texture: bool = False) -> str:
    """A GeoTIFF of the RPC's size with the RPC in its TIFF tag (sparse unless ``texture``)."""
    w, h = int(rpc.width), int(rpc.height)
    ds = gdal.GetDriverByName("GTiff").Create(path, w, h, 1, gdal.GDT_Byte, ["TILED=YES", "SPARSE_OK=YES"])
    if texture:
        cc, rr = np.meshgrid(np.arange(w), np.arange(h))
        tex = 128 + 60 * np.sin(cc / 7.0) * np.cos(rr / 11.0) + 50 * ((cc // 40 + rr // 40) % 2)
        ds.GetRasterBand(1).WriteArray(np.clip(tex, 1, 255).astype(np.uint8))
    ds.SetMetadata(rpc.to_gdal_metadata(), "RPC")
    ds = None
    return path


def write_flat_dem(
    path: str, rpc, height_m: float = 500.0, crs: str = "EPSG:32634", cell_m: float = 100.0
) -> str:
    """A flat DEM (``height_m``) in ``crs`` covering the scene (40 km × 30 km about the RPC's centre)."""
    from osgeo import osr

    from core.geodesy import transformer

    cx, cy = transformer("EPSG:4326", crs).transform(rpc.long_off, rpc.lat_off)
    nx, ny = int(40000 / cell_m), int(30000 / cell_m)
    ds = gdal.GetDriverByName("GTiff").Create(path, nx, ny, 1, gdal.GDT_Float32)
    ds.SetGeoTransform((cx - 20000.0, cell_m, 0.0, cy + 15000.0, 0.0, -cell_m))
    srs = osr.SpatialReference()
    srs.SetFromUserInput(crs)
    ds.SetProjection(srs.ExportToWkt())
    ds.GetRasterBand(1).Fill(height_m)
    ds = None
    return path
