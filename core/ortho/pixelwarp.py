"""The per-pixel method's warp: nearest-neighbour resampling at our exact source positions.

The output is filled in blocks of ``BLOCK_PX`` pixels (whole blocks of the GeoTIFF, so each is
compressed once): the source position of every pixel centre from the plan's
:class:`~core.ortho.pixelmap.PixelMap`, the source window those positions need read through
GDAL, and the pixel whose area contains the position copied — what GDAL's warper does with
``-r near`` (the source pixel ``⌊col⌋, ⌊row⌋``; pixels whose position is outside the source,
or whose transform fails, keep the nodata value, as with ``INIT_DEST=NO_DATA``).  Blocks are
computed by ``plan.threads`` worker threads (numpy and GDAL release the GIL; each worker
reads through its own dataset) and written in order by the calling thread; at most two blocks
per thread are in flight, so memory stays bounded whatever the output's size.
"""

from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from osgeo import gdal, gdal_array

from .inputs import open_raster
from .plan import OrthoPlan

BLOCK_PX = (1024, 512)
"""Output pixels per computed block (columns, rows): two of the GeoTIFF's 512 × 512 blocks."""


def _blocks(w: int, h: int) -> list[tuple[int, int, int, int]]:
    bw, bh = BLOCK_PX
    return [(x0, y0, min(bw, w - x0), min(bh, h - y0)) for y0 in range(0, h, bh) for x0 in range(0, w, bw)]


class _Worker:
    """One output block: positions, the source window, the copy (per-thread source dataset)."""

    def __init__(self, plan: OrthoPlan, bands: int, dtype: np.dtype):
        self.plan = plan
        self.pm = plan.pixel_map
        self.bands = bands
        self.dtype = dtype
        self.local = threading.local()
        self.nodata = 0 if plan.nodata is None else plan.nodata

    def _source(self) -> gdal.Dataset:
        ds = getattr(self.local, "ds", None)
        if ds is None:
            ds = self.local.ds = open_raster(self.plan.source_path)
        return ds

    def __call__(self, block: tuple[int, int, int, int]) -> np.ndarray:
        x0, y0, w, h = block
        col, row, ok = self.pm.coords(x0, y0, w, h)
        sw, sh = self.pm.source_size
        ok &= col >= 0
        ok &= row >= 0
        ok &= col < sw
        ok &= row < sh
        if not ok.any():
            return np.full((self.bands, h, w), self.nodata, dtype=self.dtype)
        # ⌊col⌋, ⌊row⌋ where ok (≥ 0 there); elsewhere anything inside the window (masked below)
        ic = np.clip(col, 0, sw - 1, out=col).astype(np.int32)
        ir = np.clip(row, 0, sh - 1, out=row).astype(np.int32)
        if ok.all():
            c0, c1, r0, r1 = int(ic.min()), int(ic.max()) + 1, int(ir.min()), int(ir.max()) + 1
        else:
            cols_ok, rows_ok = ic[ok], ir[ok]
            c0, c1 = int(cols_ok.min()), int(cols_ok.max()) + 1
            r0, r1 = int(rows_ok.min()), int(rows_ok.max()) + 1
            np.clip(ic, c0, c1 - 1, out=ic)
            np.clip(ir, r0, r1 - 1, out=ir)
        if (c1 - c0) * (r1 - r0) >= 2**31:
            raise RuntimeError("the source window of an output block is too large")
        ir -= r0
        ir *= c1 - c0
        ic -= c0
        ir += ic  # index in the source window
        src = self._source()
        win = src.ReadAsArray(c0, r0, c1 - c0, r1 - r0, band_list=list(range(1, self.bands + 1)))
        if win is None:
            raise RuntimeError(f"cannot read the source: {gdal.GetLastErrorMsg()}")
        win = win.reshape(self.bands, -1)
        out = np.empty((self.bands, h, w), dtype=self.dtype)
        bad = None if ok.all() else ~ok
        for b in range(self.bands):
            win[b].take(ir, out=out[b])
            if bad is not None:
                np.putmask(out[b], bad, self.nodata)
        return out


def pixel_warp_into(ds: gdal.Dataset, plan: OrthoPlan, callback=None) -> gdal.Dataset | None:
    """Fill the output ``ds`` (created by warp.py's ``_create_output``) block by block; None
    when cancelled (``callback(fraction, message, data)`` returned 0) or when GDAL fails."""
    src = open_raster(plan.source_path)
    bands = src.RasterCount
    np_dtype = np.dtype(gdal_array.GDALTypeCodeToNumericTypeCode(src.GetRasterBand(1).DataType))
    src = None
    w, h = plan.size
    blocks = _blocks(w, h)
    worker = _Worker(plan, bands, np_dtype)
    threads = max(1, int(plan.threads))
    ahead = 2 * threads
    with ThreadPoolExecutor(max_workers=threads, thread_name_prefix="rpcortho-warp") as pool:
        futures = [pool.submit(worker, b) for b in blocks[:ahead]]
        for i, block in enumerate(blocks):
            arr = futures[i].result()
            futures[i] = None  # its memory is released once written
            if i + ahead < len(blocks):
                futures.append(pool.submit(worker, blocks[i + ahead]))
            x0, y0, _, _ = block
            for b in range(bands):
                if ds.GetRasterBand(b + 1).WriteArray(arr[b], x0, y0) != 0:
                    _cancel(futures)
                    return None
            if callback is not None and not callback((i + 1) / len(blocks), "warping", None):
                _cancel(futures)
                return None
    return ds


def _cancel(futures: list) -> None:
    for f in futures:
        if f is not None:
            f.cancel()
