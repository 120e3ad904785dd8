"""Windowed reading for the matcher: a north-up georeferenced raster (reference orthophoto,
DEM) and the raw scan, through GDAL, never the whole file at once.

Pixel convention: GDAL (corner origin, centres at i + 0.5). Multi-band rasters are read as
the mean of their first three bands (grey). No-data and masked pixels become NaN.
"""

from __future__ import annotations

import numpy as np
from osgeo import gdal

from ..errors import InputError
from ..files.gdal_errors import GdalErrors
from .correlate import bilinear

__all__ = ["GeoRaster", "ScanReader"]


def _open(path: str, what: str):
    with GdalErrors(f"Opening the {what}", path, error_class=InputError) as g:
        return g.check(gdal.Open(str(path), gdal.GA_ReadOnly))


def _read_grey(ds, what, path, xoff, yoff, xsize, ysize, bufx=None, bufy=None) -> np.ndarray:
    """Mean of the first ≤ 3 bands of a window, NaN where a band's mask is 0."""
    bufx, bufy = bufx or xsize, bufy or ysize
    alg = gdal.GRIORA_Average if (bufx < xsize or bufy < ysize) else gdal.GRIORA_NearestNeighbour
    n = min(3, ds.RasterCount)
    acc = np.zeros((bufy, bufx))
    valid = np.ones((bufy, bufx), bool)
    with GdalErrors(f"Reading the {what}", path, error_class=InputError) as g:
        for b in range(1, n + 1):
            band = ds.GetRasterBand(b)
            a = g.check(band.ReadAsArray(xoff, yoff, xsize, ysize, bufx, bufy, resample_alg=alg))
            m = g.check(band.GetMaskBand().ReadAsArray(xoff, yoff, xsize, ysize, bufx, bufy))
            acc += a
            valid &= m > 127
    out = acc / n
    out[~valid] = np.nan
    return out


class GeoRaster:
    """A north-up georeferenced raster read by windows of ground coordinates.

    `what` names it in messages ("reference orthophoto", "DEM"). `.crs` (WKT), `.pixel`
    (x, y cell size in CRS units), `.bounds` (xmin, ymin, xmax, ymax).
    """

    def __init__(self, path: str, what: str):
        self.path, self.what = str(path), what
        self.ds = _open(path, what)
        gt = self.ds.GetGeoTransform(can_return_null=True)
        self.crs = self.ds.GetProjection()
        if gt is None or not self.crs:
            raise InputError(
                f"The {what} {path} has no georeference (geotransform and CRS): "
                "choose a georeferenced raster."
            )
        if gt[2] != 0 or gt[4] != 0 or gt[5] >= 0:
            raise InputError(
                f"The {what} {path} is not a north-up grid (rotated geotransform): warp it to a "
                "north-up grid first (gdalwarp)."
            )
        self.gt = gt
        self.width, self.height = self.ds.RasterXSize, self.ds.RasterYSize
        self.pixel = (gt[1], -gt[5])
        self.bounds = (gt[0], gt[3] + gt[5] * self.height, gt[0] + gt[1] * self.width, gt[3])

    def window(self, x0: float, y0: float, x1: float, y1: float, cell: float | None = None):
        """The grey values over ground [x0, x1] × [y0, y1] (clipped to the raster), averaged
        to `cell` (CRS units; default: native). Returns (array, geotransform) or None if
        the window misses the raster."""
        gt = self.gt
        c0 = max(0, int(np.floor((x0 - gt[0]) / gt[1])))
        c1 = min(self.width, int(np.ceil((x1 - gt[0]) / gt[1])))
        r0 = max(0, int(np.floor((y1 - gt[3]) / gt[5])))
        r1 = min(self.height, int(np.ceil((y0 - gt[3]) / gt[5])))
        if c1 - c0 < 2 or r1 - r0 < 2:
            return None
        f = 1.0 if cell is None else max(1.0, cell / gt[1])
        bx = max(2, int(round((c1 - c0) / f)))
        by = max(2, int(round((r1 - r0) / f)))
        arr = _read_grey(self.ds, self.what, self.path, c0, r0, c1 - c0, r1 - r0, bx, by)
        sx, sy = (c1 - c0) * gt[1] / bx, (r1 - r0) * gt[5] / by
        return arr, (gt[0] + c0 * gt[1], sx, 0.0, gt[3] + r0 * gt[5], 0.0, sy)

    def value_range(self) -> tuple[float, float]:
        """(min, max) of band 1 (GDAL's approximate statistics: overviews when present)."""
        with GdalErrors(f"Reading the {self.what}", self.path, error_class=InputError) as g:
            lo, hi = g.check(self.ds.GetRasterBand(1).ComputeRasterMinMax(True))
        return float(lo), float(hi)


class GridSampler:
    """Bilinear values of an in-memory (array, geotransform) window at ground (x, y)."""

    def __init__(self, array: np.ndarray, gt):
        self.array, self.gt = array, gt

    def __call__(self, x, y) -> np.ndarray:
        gt = self.gt
        col = (np.asarray(x, float) - gt[0]) / gt[1]
        row = (np.asarray(y, float) - gt[3]) / gt[5]
        return bilinear(self.array, col, row)


class ScanReader:
    """The raw scan, sampled bilinearly at (col, row) by reading only the window needed."""

    def __init__(self, path: str):
        self.path = str(path)
        self.ds = _open(path, "scan")
        self.width, self.height = self.ds.RasterXSize, self.ds.RasterYSize

    def sample(self, col, row, step: float = 1.0) -> np.ndarray:
        """Grey values at GDAL pixel coordinates; NaN off the scan or for NaN coordinates.

        step: the spacing of the points in scan pixels; from 2 on, the window is first averaged
        over blocks of int(step)² pixels (GDAL average), so that coarse sampling does not alias."""
        col = np.asarray(col, float)
        row = np.asarray(row, float)
        ok = np.isfinite(col) & np.isfinite(row)
        out = np.full(col.shape, np.nan)
        if not ok.any():
            return out
        f = max(1, int(step))
        c0 = max(0, int(np.floor(col[ok].min() - f)))
        r0 = max(0, int(np.floor(row[ok].min() - f)))
        c1 = min(self.width, int(np.ceil(col[ok].max() + f)))
        r1 = min(self.height, int(np.ceil(row[ok].max() + f)))
        if c1 - c0 < 2 * f or r1 - r0 < 2 * f:
            return out
        if f == 1:
            arr = _read_grey(self.ds, "scan", self.path, c0, r0, c1 - c0, r1 - r0)
            return bilinear(arr, col, row, c0, r0)
        bx, by = max(2, (c1 - c0) // f), max(2, (r1 - r0) // f)
        arr = _read_grey(self.ds, "scan", self.path, c0, r0, c1 - c0, r1 - r0, bx, by)
        sx, sy = (c1 - c0) / bx, (r1 - r0) / by
        return bilinear(arr, (col - c0) / sx, (row - r0) / sy)
