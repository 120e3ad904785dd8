"""Reading a scan for the mark search: overviews and windows, never the whole scan at full
resolution.

A *source* has ``width``, ``height`` (full-resolution pixels), ``overview_factors()`` (the
reduction factors it can deliver cheaply, 1 first) and ``read(col0, row0, w, h, factor)``:
a float32 array of the region whose top-left corner is (col0, row0) in the pixel grid of
that factor (full-resolution pixel = factor × its pixel), NaN where the region leaves the
scan. Band 1 is read (a greyscale scan; for colour the first band).
"""

from __future__ import annotations

import numpy as np
from osgeo import gdal

from ...errors import InputError
from ...files.gdal_errors import GdalErrors


class GdalScan:
    """A scan file through GDAL: its internal or external (.ovr) overviews and windows."""

    def __init__(self, path: str) -> None:
        with GdalErrors("Opening the scan", str(path), error_class=InputError) as g:
            self.ds = g.check(gdal.Open(str(path), gdal.GA_ReadOnly))
        self.path = str(path)
        self.band = self.ds.GetRasterBand(1)
        self.width, self.height = self.ds.RasterXSize, self.ds.RasterYSize
        self._levels = {1.0: self.band}
        for i in range(self.band.GetOverviewCount()):
            ovr = self.band.GetOverview(i)
            if ovr is not None and ovr.XSize > 0:
                self._levels[self.width / ovr.XSize] = ovr
        self.full_reads_px = 0  # full-resolution pixels read (the cost the windows keep small)

    def overview_factors(self) -> list[float]:
        return sorted(self._levels)

    def read(self, col0: int, row0: int, w: int, h: int, factor: float = 1.0) -> np.ndarray:
        band = self._levels.get(factor)
        out = np.full((h, w), np.nan, np.float32)
        if band is None:  # no such overview: a decimated read of the full resolution (costly)
            band, bw, bh = self.band, self.width, self.height
            full = (int(col0 * factor), int(row0 * factor), int(w * factor), int(h * factor))
            c0, r0 = max(full[0], 0), max(full[1], 0)
            c1, r1 = min(full[0] + full[2], bw), min(full[1] + full[3], bh)
            if c1 <= c0 or r1 <= r0:
                return out
            ow, oh = int(round((c1 - c0) / factor)), int(round((r1 - r0) / factor))
            with GdalErrors("Reading the scan", self.path, error_class=InputError) as g:
                data = g.check(
                    band.ReadAsArray(
                        c0, r0, c1 - c0, r1 - r0, buf_xsize=ow, buf_ysize=oh, resample_alg=gdal.GRIORA_Average
                    )
                )
            self.full_reads_px += (c1 - c0) * (r1 - r0)
            oc, orow = int(round((c0 - full[0]) / factor)), int(round((r0 - full[1]) / factor))
            out[orow : orow + data.shape[0], oc : oc + data.shape[1]] = data[: h - orow, : w - oc]
            return out
        bw, bh = band.XSize, band.YSize
        c0, r0, c1, r1 = max(col0, 0), max(row0, 0), min(col0 + w, bw), min(row0 + h, bh)
        if c1 <= c0 or r1 <= r0:
            return out
        with GdalErrors("Reading the scan", self.path, error_class=InputError) as g:
            data = g.check(band.ReadAsArray(c0, r0, c1 - c0, r1 - r0))
        if factor == 1.0:
            self.full_reads_px += (c1 - c0) * (r1 - r0)
        out[r0 - row0 : r1 - row0, c0 - col0 : c1 - col0] = data
        return out

    def close(self) -> None:
        self.band = None
        self._levels = {}
        self.ds = None


def read_centred(source, col: float, row: float, half: int, factor: float = 1.0):
    """A (2·half+1)² window whose centre pixel contains (col, row) (coordinates at `factor`),
    and the window's top-left corner (col0, row0) in those coordinates."""
    c0, r0 = int(np.floor(col)) - half, int(np.floor(row)) - half
    return source.read(c0, r0, 2 * half + 1, 2 * half + 1, factor), (c0, r0)
