"""The per-pixel method's warp: nearest-neighbour resampling at our exact source positions.

The output is filled in blocks of ``BLOCK_PX`` pixels (whole blocks of the GeoTIFF, so each is
compressed once): the source position of every pixel centre from the plan's
:class:`~core.ortho.pixelmap.PixelMap`, the source window those positions need read through
GDAL, and the pixel whose area contains the position copied — what GDAL's warper does with
``-r near`` (the source pixel ``⌊col⌋, ⌊row⌋``; pixels whose position is outside the source,
or whose transform fails, keep the nodata value, as with ``INIT_DEST=NO_DATA``).  Blocks are
computed by ``plan.threads`` worker threads (numpy only; numpy releases the GIL) and read and
written in order by the calling thread, which makes every GDAL call; at most two blocks per
thread are in flight, so memory stays bounded whatever the output's size.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
from osgeo import gdal, gdal_array

from ..errors import RpcError
from .inputs import open_raster
from .plan import OrthoPlan

BLOCK_PX = (1024, 512)
"""Output pixels per computed block (columns, rows): two of the GeoTIFF's 512 × 512 blocks."""


def _blocks(w: int, h: int) -> list[tuple[int, int, int, int]]:
    bw, bh = BLOCK_PX
    return [(x0, y0, min(bw, w - x0), min(bh, h - y0)) for y0 in range(0, h, bh) for x0 in range(0, w, bw)]


class _Worker:
    """The source positions of one output block, as indices into the source window they need
    (numpy only: no GDAL call, so the worker threads never touch a dataset)."""

    def __init__(self, plan: OrthoPlan):
        self.pm = plan.pixel_map

    def __call__(self, block: tuple[int, int, int, int]):
        """(window (c0, r0, c1, r1) or None when nothing falls in the source, index of every
        pixel's source pixel in the window (h, w) int32, the pixels without one or None)."""
        x0, y0, w, h = block
        col, row, ok = self.pm.coords(x0, y0, w, h)
        sw, sh = self.pm.source_size
        ok &= col >= 0
        ok &= row >= 0
        ok &= col < sw
        ok &= row < sh
        if not ok.any():
            return None, None, None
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
            raise RpcError("the source window of an output block is too large for the per-pixel warp")
        ir -= r0
        ir *= c1 - c0
        ic -= c0
        ir += ic  # index in the source window
        return (c0, r0, c1, r1), ir, (None if ok.all() else ~ok)


def _fill(src: gdal.Dataset, bands: int, dtype: np.dtype, nodata: float, h: int, w: int, found) -> np.ndarray:
    """The block's pixels: the source window read (in the calling thread) and indexed."""
    window, index, bad = found
    if window is None:
        return np.full((bands, h, w), nodata, dtype=dtype)
    c0, r0, c1, r1 = window
    win = src.ReadAsArray(c0, r0, c1 - c0, r1 - r0, band_list=list(range(1, bands + 1)))
    if win is None:
        raise RpcError(f"Reading the source failed: {gdal.GetLastErrorMsg()}")
    win = win.reshape(bands, -1)
    out = np.empty((bands, h, w), dtype=dtype)
    for b in range(bands):
        win[b].take(index, out=out[b])
        if bad is not None:
            np.putmask(out[b], bad, nodata)
    return out


def pixel_warp_into(ds: gdal.Dataset, plan: OrthoPlan, callback=None) -> gdal.Dataset | None:
    """Fill the output ``ds`` (created by warp.py's ``_create_output``) block by block; None
    when cancelled (``callback(fraction, message, data)`` returned 0) or when GDAL fails.

    Every GDAL call (reading the source, writing the output) is made in the calling thread: a
    worker thread reading while another writes lets GDAL's shared block cache flush a dirty
    output block from the reader's thread, which deadlocked as soon as the output outgrew the
    cache (full size, 340 Mpx)."""
    src = open_raster(plan.source_path)
    bands = src.RasterCount
    dtype = np.dtype(gdal_array.GDALTypeCodeToNumericTypeCode(src.GetRasterBand(1).DataType))
    nodata = 0 if plan.nodata is None else plan.nodata
    w, h = plan.size
    blocks = _blocks(w, h)
    worker = _Worker(plan)
    threads = max(1, int(plan.threads))
    ahead = 2 * threads
    with ThreadPoolExecutor(max_workers=threads, thread_name_prefix="rpcortho-warp") as pool:
        futures = [pool.submit(worker, b) for b in blocks[:ahead]]
        for i, block in enumerate(blocks):
            found = futures[i].result()
            futures[i] = None  # its memory is released once written
            if i + ahead < len(blocks):
                futures.append(pool.submit(worker, blocks[i + ahead]))
            x0, y0, bw, bh = block
            arr = _fill(src, bands, dtype, nodata, bh, bw, found)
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
