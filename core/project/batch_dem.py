"""A batch photo's terrain height range from a DEM: its heights over the photo's footprint.

The footprint is the image border (9 points per edge) taken to the ground by the photo's rigorous
model at a first height (the DEM's mean), transformed into the DEM's CRS by PROJ; the DEM window
around it, widened by `margin` of its size on every side (the footprint moves with the height),
gives the lowest and highest valid height. Heights are the DEM's as they are (its datum must be
the table's: the batch's "consistent" or "ellipsoidal" heights).
"""

from __future__ import annotations

import numpy as np
from osgeo import gdal

from ..errors import InputError
from ..files import GdalErrors
from ..geodesy import transformer


def _open(dem_path: str):
    with GdalErrors("Opening the DEM", dem_path, error_class=InputError) as g:
        ds = g.check(gdal.Open(dem_path))
    if ds.GetSpatialRef() is None:
        raise InputError(
            f"The DEM {dem_path} has no CRS: assign it (gdal_edit.py -a_srs) or give the heights."
        )
    gt = ds.GetGeoTransform(can_return_null=True)
    if gt is None or gt[2] != 0.0 or gt[4] != 0.0:
        raise InputError(f"The DEM {dem_path} is not a north-up grid: warp it, or give the terrain heights.")
    return ds


def _valid(a: np.ndarray, nodata) -> np.ndarray:
    a = a.astype(float)
    ok = np.isfinite(a) if nodata is None else (np.isfinite(a) & (a != nodata))
    return a[ok]


def dem_mean_height(dem_path: str) -> float:
    """The mean of the DEM's valid heights (m), read from an overview-sized view (≤ 512 px)."""
    ds = _open(dem_path)
    band = ds.GetRasterBand(1)
    w, h = ds.RasterXSize, ds.RasterYSize
    f = max(1, int(np.ceil(max(w, h) / 512)))
    a = band.ReadAsArray(0, 0, w, h, buf_xsize=max(1, w // f), buf_ysize=max(1, h // f))
    v = _valid(a, band.GetNoDataValue())
    if v.size == 0:
        raise InputError(f"The DEM {dem_path} has no valid height.")
    return float(v.mean())


def footprint_height_range(dem_path: str, sensor, h_m: float, margin: float = 0.1):
    """(lowest, highest DEM height in m, whether the DEM covers the whole window) over the photo's
    footprint at height `h_m` (+ `margin` of the window each side); None when the DEM has no valid
    cell there."""
    ds = _open(dem_path)
    t = np.linspace(0.0, 1.0, 9)
    w, h = float(sensor.width), float(sensor.height)
    cols = np.concatenate([t * w, t * w, np.zeros(9), np.full(9, w)])
    rows = np.concatenate([np.zeros(9), np.full(9, h), t * h, t * h])
    lon, lat = sensor.pixel_to_ground(cols, rows, np.full(cols.shape, float(h_m)))
    ok = np.isfinite(lon) & np.isfinite(lat)
    if not ok.any():
        return None
    x, y = transformer("EPSG:4326", ds.GetSpatialRef().ExportToWkt()).transform(lon[ok], lat[ok])
    gt = ds.GetGeoTransform()
    u = (np.asarray(x) - gt[0]) / gt[1]
    v = (np.asarray(y) - gt[3]) / gt[5]
    mu, mv = margin * (u.max() - u.min()), margin * (v.max() - v.min())
    want = (np.floor(u.min() - mu), np.ceil(u.max() + mu), np.floor(v.min() - mv), np.ceil(v.max() + mv))
    c0, c1 = int(max(0, want[0])), int(min(ds.RasterXSize, want[1]))
    r0, r1 = int(max(0, want[2])), int(min(ds.RasterYSize, want[3]))
    if c1 <= c0 or r1 <= r0:
        return None
    band = ds.GetRasterBand(1)
    raw = band.ReadAsArray(c0, r0, c1 - c0, r1 - r0)
    vals = _valid(raw, band.GetNoDataValue())
    if vals.size == 0:
        return None
    inside = (c0, c1, r0, r1) == tuple(int(v) for v in want) and vals.size == raw.size
    return float(vals.min()), float(vals.max()), bool(inside)
