"""The per-pixel method's warp: nearest-neighbour resampling at our exact source positions.

The output is filled in blocks of ``BLOCK_PX`` pixels (whole blocks of the GeoTIFF, so each is
compressed once): the source position of every pixel centre from the plan's
:class:`~core.ortho.pixelmap.PixelMap`, the source window those positions need read through
GDAL, and the pixel whose area contains the position copied — what GDAL's warper does with
``-r near`` (the source pixel ``⌊col⌋, ⌊row⌋``; pixels whose position is outside the source,
or whose transform fails, keep the nodata value, as with ``INIT_DEST=NO_DATA``).  The positions
(:func:`~core.ortho.pixelblock.block_positions`) and the gathering of the pixels are computed by
``plan.threads`` worker threads (numpy only; numpy releases the GIL); the source windows are read
and the blocks written in order by the calling thread, which makes every GDAL call; a bounded
number of blocks is in flight, so memory stays bounded whatever the output's size.  When the
output's overview levels are given, each finished row of blocks also goes to one more worker
thread that computes their AVERAGE pixels (core/ortho/overviews.py, as ``gdaladdo -r average``),
written by the calling thread as well.
"""

from __future__ import annotations

from collections import deque
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from osgeo import gdal, gdal_array

from ..errors import RpcError
from . import pixelblock
from .inputs import open_raster
from .overviews import OverviewPyramid
from .pixelblock import block_positions
from .plan import OrthoPlan

BLOCK_PX = pixelblock.BLOCK_PX
"""Output pixels per computed block (columns, rows): the canonical blocks of pixelblock.py."""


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
        pixel's source pixel in the window (h, w) intp, the pixels without one or None)."""
        x0, y0, w, h = block
        col, row, crefs, rrefs, ok = block_positions(self.pm, x0, y0, w, h)
        cref, rref = int(crefs[0]), int(rrefs[0])  # one canonical block: one reference each
        sw, sh = self.pm.source_size
        # inside the source: 0 ≤ col + cref < sw, 0 ≤ row + rref < sh
        cmin, cmax, rmin, rmax = float(col.min()), float(col.max()), float(row.min()), float(row.max())
        inside_all = cmin >= -cref and cmax < sw - cref and rmin >= -rref and rmax < sh - rref
        if not inside_all or ok is not None:
            good = (col >= -cref) & (col < sw - cref) & (row >= -rref) & (row < sh - rref)
            if ok is not None:
                good &= ok
            if not good.any():
                return None, None, None
            if good.all():
                bad = None
            else:
                bad = ~good
                cmin = float(col.min(where=good, initial=np.inf))
                cmax = float(col.max(where=good, initial=-np.inf))
                rmin = float(row.min(where=good, initial=np.inf))
                rmax = float(row.max(where=good, initial=-np.inf))
        else:
            bad = None
        c0, c1 = int(np.floor(cmin)) + cref, int(np.floor(cmax)) + cref + 1
        r0, r1 = int(np.floor(rmin)) + rref, int(np.floor(rmax)) + rref + 1
        size = (c1 - c0) * (r1 - r0)
        if size >= 2**31:
            raise RpcError("the source window of an output block is too large for the per-pixel warp")
        # ⌊col⌋ − c0 and ⌊row⌋ − r0, whole numbers in float32 (exact below 2**24)
        np.floor(col, out=col)
        np.floor(row, out=row)
        col -= c0 - cref
        row -= r0 - rref
        if bad is not None:  # anything inside the window (masked when filled)
            np.putmask(col, bad, 0)
            np.putmask(row, bad, 0)
        if size < 2**24:  # the index (row · width + col) exact in float32 too
            row *= c1 - c0
            row += col
            return (c0, r0, c1, r1), row.astype(np.intp), bad
        index = row.astype(np.intp)
        index *= c1 - c0
        index += col.astype(np.intp)
        return (c0, r0, c1, r1), index, bad


def _read(src: gdal.Dataset, bands: int, found) -> np.ndarray | None:
    """The source window a block needs, (bands, pixels), read in the calling thread."""
    window = found[0]
    if window is None:
        return None
    c0, r0, c1, r1 = window
    win = src.ReadAsArray(c0, r0, c1 - c0, r1 - r0, band_list=list(range(1, bands + 1)))
    if win is None:
        raise RpcError(f"Reading the source failed: {gdal.GetLastErrorMsg()}")
    return win.reshape(bands, -1)


def _gather(win: np.ndarray | None, found, bands: int, dtype: np.dtype, nodata: float, h: int, w: int):
    """The block's pixels (bands, h, w) from its source window (numpy only: a worker thread)."""
    _, index, bad = found
    if win is None:
        return np.full((bands, h, w), nodata, dtype=dtype)
    out = np.empty((bands, h, w), dtype=dtype)
    for b in range(bands):
        win[b].take(index, out=out[b])
        if bad is not None:
            np.putmask(out[b], bad, nodata)
    return out


def pixel_warp_into(
    ds: gdal.Dataset, plan: OrthoPlan, callback=None, overview_factors: list[int] | None = None
) -> gdal.Dataset | None:
    """Fill the output ``ds`` (created by warp.py's ``_create_output``) block by block; None
    when cancelled (``callback(fraction, message, data)`` returned 0) or when GDAL fails.

    ``overview_factors``: the overview levels already created in ``ds`` (``BuildOverviews("NONE",
    …)``), whose AVERAGE pixels are computed from each finished row of blocks in memory
    (core/ortho/overviews.py, in one more worker thread, exactly as ``gdaladdo -r average``) and
    written as they come, whole rows of the overview's blocks at a time.

    A block goes through four steps: its source positions (a worker thread), its source window
    read (the calling thread), the pixels taken from the window (a worker thread), the block
    written (the calling thread), in order.  Every GDAL call (reading the source, writing the
    output) is made in the calling thread: a worker thread reading while another writes lets
    GDAL's shared block cache flush a dirty output block from the reader's thread, which
    deadlocked as soon as the output outgrew the cache (full size, 340 Mpx).  At most
    ``2 × threads`` blocks are positioned ahead and ``threads`` gathered ahead of the writing,
    so memory stays bounded whatever the output's size."""
    src = open_raster(plan.source_path)
    bands = src.RasterCount
    dtype = np.dtype(gdal_array.GDALTypeCodeToNumericTypeCode(src.GetRasterBand(1).DataType))
    nodata = 0 if plan.nodata is None else plan.nodata
    w, h = plan.size
    blocks = _blocks(w, h)
    worker = _Worker(plan)
    threads = max(1, int(plan.threads))
    ahead = 2 * threads
    pending: deque = deque()  # (index, block, future of its pixels), in block order
    ovr = _OverviewRows(ds, plan, dtype, overview_factors) if overview_factors else None

    def write(i: int, block, future) -> bool:
        x0, y0, _, _ = block
        arr = future.result()
        if ds.WriteArray(arr, x0, y0) != 0:  # all bands: each pixel-interleaved block written whole
            return False
        if ovr is not None and not ovr.add(arr, x0, y0):
            return False
        return callback is None or bool(callback((i + 1) / len(blocks), "warping", None))

    with ThreadPoolExecutor(max_workers=threads, thread_name_prefix="rpcortho-warp") as pool:
        futures = [pool.submit(worker, b) for b in blocks[:ahead]]
        try:
            for i, block in enumerate(blocks):
                found = futures[i].result()
                futures[i] = None  # its memory is released once gathered
                if i + ahead < len(blocks):
                    futures.append(pool.submit(worker, blocks[i + ahead]))
                win = _read(src, bands, found)
                _, _, bw, bh = block
                pending.append((i, block, pool.submit(_gather, win, found, bands, dtype, nodata, bh, bw)))
                while pending and (len(pending) > threads or pending[0][2].done()):
                    if not write(*pending.popleft()):
                        return None
            while pending:
                if not write(*pending.popleft()):
                    return None
            if ovr is not None and not ovr.finish():
                return None
        finally:
            _cancel(futures + [p[2] for p in pending])
            if ovr is not None:
                ovr.close()
    return ds


class _OverviewRows:
    """The overview levels of the output, from its rows of blocks as they are finished: the
    numpy work in one worker thread (the levels are computed in order, each from the one
    above), the writing in the calling thread, whole rows of the overview's blocks at a time
    (every block is written once, complete)."""

    def __init__(self, ds: gdal.Dataset, plan: OrthoPlan, dtype: np.dtype, factors: list[int]):
        self.ds, self.size, self.bands = ds, plan.size, ds.RasterCount
        self.pyramid = OverviewPyramid(plan.size, factors, dtype, plan.nodata)
        self.strip = None
        self.pending = [[] for _ in factors]  # per level: (first row, rows) computed, not written
        self.heights = [ds.GetRasterBand(1).GetOverview(i).GetBlockSize()[1] for i in range(len(factors))]
        self.pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="rpcortho-ovr")
        self.futures = []

    def add(self, arr: np.ndarray, x0: int, y0: int) -> bool:
        """One written block (bands, h, w) at (x0, y0); False when writing an overview failed."""
        bh, bw = arr.shape[1:]
        if self.strip is None:
            self.strip = np.empty((self.bands, bh, self.size[0]), dtype=arr.dtype)
        self.strip[:, :, x0 : x0 + bw] = arr
        if x0 + bw < self.size[0]:
            return True
        self.futures.append(self.pool.submit(self.pyramid.push, self.strip))
        self.strip = None
        return self._write(wait=False)

    def finish(self) -> bool:
        return self._write(wait=True)

    IN_FLIGHT = 2
    """Rows of blocks handed to the pyramid and not written yet, at most (then the writing
    waits): memory stays bounded even if the pyramid falls behind the warp."""

    def close(self) -> None:
        for f in self.futures:
            f.cancel()
        self.pool.shutdown(wait=True)

    def _write(self, wait: bool) -> bool:
        while self.futures and (wait or self.futures[0].done() or len(self.futures) > self.IN_FLIGHT):
            for level, y0, rows in self.futures.pop(0).result():
                self.pending[level].append((y0, rows))
        for level, pending in enumerate(self.pending):
            if not pending:
                continue
            oh = self.pyramid.sizes[level][1]
            y0 = pending[0][0]
            rows = pending[0][1] if len(pending) == 1 else np.concatenate([r for _, r in pending], 1)
            n = rows.shape[1]
            if y0 + n < oh:  # whole rows of blocks only, but the last
                n -= n % self.heights[level]
            self.pending[level] = [(y0 + n, rows[:, n:])] if n < rows.shape[1] else []
            if n == 0:
                continue
            # all bands at once, through the level's dataset: each pixel-interleaved block is
            # written whole (band by band, a small cache flushed it with the other bands missing
            # and rewrote it later, a second copy in the file)
            level_ds = self.ds.GetRasterBand(1).GetOverview(level).GetDataset()
            if level_ds.WriteArray(rows[:, :n], 0, y0) != 0:
                return False
        return True


def _cancel(futures: list) -> None:
    for f in futures:
        if f is not None:
            f.cancel()
