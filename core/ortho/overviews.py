"""AVERAGE overviews computed from the output's rows in memory, as GDAL 3.6 computes them.

``gdaladdo -r average`` (``BuildOverviews("AVERAGE", [2, 4, 8, …])`` on the GeoTIFF) reads the
written image back, decompresses it and averages it, single-threaded.  The per-pixel warp has
every row of the output in memory once: :class:`OverviewPyramid` takes those rows (top to
bottom, in strips of any height) and returns the overview rows they complete, pixel for pixel
what GDAL writes (checked against GDAL itself in tests/core/test_ortho_overviews.py).  GDAL's
arithmetic (gcore/overview.cpp, ``GDALRegenerateOverviewsMultiBand`` and
``GDALResampleChunk_AverageOrRMS_T``), replicated here:

* level sizes ``⌈w / f⌉ × ⌈h / f⌉``; each level is computed from the previous one (level 4 from
  level 2, …: a cascade), at the ratio ``r = source size / level size`` per axis — exactly 2
  when the source size is even, a little less when it is odd;
* destination pixel ``i`` takes the source pixels ``⌊i·r + 1e-8⌋ … ⌈(i+1)·r − 1e-8⌉ − 1``
  (clipped to the image), the first weighted ``1 − (i·r − ⌊i·r⌋)``, the last
  ``1 − (⌈(i+1)·r⌉ − (i+1)·r)`` (a single pixel weighs 1), the others 1: a weighted box;
* with a nodata value (the band's nodata mask): only the valid pixels count, the weighted sum
  of each source line times the line's weight, over the sum of their weights; a pixel with no
  valid source pixel is nodata; an average that rounds to the nodata value is replaced by
  GDAL's replacement value (nodata + 1, or nodata − 1 at the type's maximum);
* without one: the same sum over ``(Σ x weights)·(Σ y weights)``, except that a destination row
  whose source rows are exactly two, in an image whose width is exactly twice the level's, is
  ``(a + b + c + d + 2) // 4`` (GDAL's fast path, which ignores the y weights);
* integer types: ``⌊sum / weight + 0.5⌋`` in float64 (exactly GDAL's operations, in its order).
  Where both ratios are exactly 2 the same values come from integer arithmetic
  (``(2·sum + n) // (2·n)``, identical: a mean of ≤ 4 integers is never within rounding of .5).

Only Byte and UInt16 data (GDAL's integer work types) with an integral nodata value in range
are replicated (:func:`in_memory_overviews_unavailable`); the others keep BuildOverviews.
numpy only: no GDAL call, so it may run in a worker thread.
"""

from __future__ import annotations

import math

import numpy as np

_TYPES = (np.dtype(np.uint8), np.dtype(np.uint16))
CHUNK_ROWS = 64
"""Level 0 rows computed at a time (full size, 18 559 px wide: ~40 MB of temporaries)."""


def overview_sizes(size: tuple[int, int], factors: list[int]) -> list[tuple[int, int]]:
    """(columns, rows) of each overview level, as GDAL's GTiff driver sizes them: ⌈w / f⌉ × ⌈h / f⌉."""
    w, h = size
    return [((w + f - 1) // f, (h + f - 1) // f) for f in factors]


def in_memory_overviews_unavailable(dtype: np.dtype, nodata: float | None) -> str:
    """Why :class:`OverviewPyramid` cannot replicate GDAL for this output ("" when it can)."""
    dtype = np.dtype(dtype)
    if dtype not in _TYPES:
        return f"{dtype.name} data: GDAL's float average is not replicated (BuildOverviews computes them)"
    if nodata is not None:
        info = np.iinfo(dtype)
        if not (math.isfinite(nodata) and nodata == int(nodata) and info.min <= nodata <= info.max):
            return f"the nodata value {nodata:g} is not a {dtype.name} value"
    return ""


def _replacement(dtype: np.dtype, nodata: int) -> int:
    """GDALGetNoDataReplacementValue for an unsigned integer type."""
    return nodata - 1 if nodata == np.iinfo(dtype).max else nodata + 1


class _Axis:
    """The source pixels and weights of every destination pixel along one axis (GDAL's
    precomputation: offsets from ``i·r``, float64, the 1e-8 epsilon)."""

    def __init__(self, src: int, dst: int):
        r = src / dst
        i = np.arange(dst, dtype=np.float64)
        a = i * r
        b = (i + 1) * r
        n0 = (a + 1e-8).astype(np.int64)
        n1 = np.ceil(b - 1e-8).astype(np.int64)
        n1 = np.where(n1 == n0, n1 + 1, n1)
        n1 = np.minimum(n1, src)
        self.n0, self.width = n0, n1 - n0
        self.exact2 = src == 2 * dst
        left = np.where(self.width == 1, 1.0, 1.0 - (a - n0))
        right = 1.0 - (n1 - b)
        full = left.copy()
        full[self.width > 1] += self.width[self.width > 1] - 2
        full[self.width > 1] += right[self.width > 1]
        self.full = full  # GDAL's dfTotalWeightFullLine / dfTotalWeightFullColumn
        self.k = int(self.width.max())
        # weight of the k-th pixel of each window (0 beyond the window)
        self.weights = []
        for k in range(self.k):
            wk = np.where(k < self.width, 1.0, 0.0)
            wk = np.where(k == 0, left, wk)
            wk = np.where((k > 0) & (k == self.width - 1), right, wk)
            self.weights.append(wk)


class _Level:
    """One overview level, computed from the rows of the level above as they arrive.

    Separable as GDAL's loops are: each source row's line sums at every destination column
    (Σ value·x weight and, with nodata, Σ x weight of the valid pixels — integers when the x
    ratio is exactly 2) are computed once, when the row arrives, and kept until no destination
    row needs them; a destination row is then Σ line sum·y weight over its source rows."""

    def __init__(self, src_size: tuple[int, int], dst_size: tuple[int, int], dtype, nodata):
        self.src_w, self.src_h = src_size
        self.dst_w, self.dst_h = dst_size
        self.dtype, self.nodata = np.dtype(dtype), nodata
        self.x = _Axis(self.src_w, self.dst_w)
        self.y = _Axis(self.src_h, self.dst_h)
        self.raw = self.x.exact2 and self.y.exact2  # the buffer holds the source rows themselves
        self.buf = None  # per source row [buf_y0, …): (sums, weights or None), (bands, rows, dst_w)
        self.buf_y0 = 0
        self.next_row = 0  # first destination row not computed yet

    def push(self, rows: np.ndarray) -> np.ndarray:
        """The destination rows (bands, n, dst_w) that the source ``rows`` (the next ones, in
        order) complete; n may be 0."""
        new = (rows, None) if self.raw else self._line_sums(rows)
        if self.buf is None or self.buf[0].shape[1] == 0:
            self.buf = new
        else:
            self.buf = tuple(None if a is None else np.concatenate([a, b], 1) for a, b in zip(self.buf, new))
        end = self.buf_y0 + self.buf[0].shape[1]
        j0 = j1 = self.next_row
        ends = self.y.n0 + self.y.width
        while j1 < self.dst_h and ends[j1] <= end:
            j1 += 1
        if j1 == j0:
            out = np.empty((rows.shape[0], 0, self.dst_w), dtype=self.dtype)
        else:
            out = self._rows_exact2(j0, j1) if self.raw else self._rows_weighted(j0, j1)
        self.next_row = j1
        keep = self.y.n0[j1] if j1 < self.dst_h else end
        self.buf = tuple(None if a is None else a[:, keep - self.buf_y0 :] for a in self.buf)
        self.buf_y0 = keep
        return out

    def _rows_exact2(self, j0: int, j1: int) -> np.ndarray:
        """Both ratios exactly 2: the 2 × 2 mean in integers (the same values as GDAL's float64)."""
        s = self.buf[0][:, 2 * j0 - self.buf_y0 : 2 * j1 - self.buf_y0]
        q = [s[:, dy::2, dx::2] for dy in (0, 1) for dx in (0, 1)]
        if self.nodata is None:
            total = q[0].astype(np.int32) + q[1] + q[2] + q[3]
            return ((total + 2) >> 2).astype(self.dtype)
        nd = self.dtype.type(self.nodata)
        total = np.zeros(q[0].shape, np.int32)
        count = np.zeros(q[0].shape, np.int32)
        for v in q:
            m = v != nd
            total += v if self.nodata == 0 else np.where(m, v, 0)
            count += m
        none = count == 0
        count[none] = 1
        val = ((2 * total + count) // (2 * count)).astype(self.dtype)
        val[val == nd] = _replacement(self.dtype, int(self.nodata))
        val[none] = nd
        return val

    def _line_sums(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """Per source row (bands, n, dst_w): GDAL's dfTotalLine (first pixel·weight, + middle
        pixels, + last pixel·weight) and, with nodata, dfTotalWeightLine; int32 when the x ratio
        is exactly 2 (unit weights: the same values)."""
        nd = None if self.nodata is None else self.dtype.type(self.nodata)
        if self.x.exact2:
            a, b = rows[:, :, 0::2], rows[:, :, 1::2]
            if nd is None:
                return a.astype(np.int32) + b, None
            ma, mb = a != nd, b != nd
            if self.nodata != 0:
                a, b = np.where(ma, a, 0), np.where(mb, b, 0)
            return a.astype(np.int32) + b, ma.astype(np.int32) + mb
        vs = [rows.take(self.x.n0 + np.minimum(k, self.x.width - 1), axis=2) for k in range(self.x.k)]
        weight = None
        if nd is not None:
            ms = [v != nd for v in vs]
            for k in range(1, self.x.k):
                ms[k] &= self.x.weights[k] > 0  # beyond the window (a repeated pixel)
            count = ms[0].astype(np.uint8)
            for m in ms[1:]:
                count += m
            # all valid: GDAL's sum of the weights is the full line's (w0 + 1 + w2, same order)
            weight = np.where(count == self.x.width, self.x.full, 0.0)
            part = np.nonzero((count > 0) & (count < self.x.width))
            if part[0].size:
                wp = 0.0
                for k, m in enumerate(ms):
                    wp = wp + np.where(m[part], self.x.weights[k][part[2]], 0.0)
                weight[part] = wp
            if self.nodata != 0:  # (a nodata pixel of value 0 adds 0 as it is)
                vs = [np.where(m, v, 0) for m, v in zip(ms, vs)]
        total = np.multiply(vs[0], self.x.weights[0])
        term = np.empty_like(total)
        for k in range(1, self.x.k):
            np.multiply(vs[k], self.x.weights[k], out=term)
            total += term
        return total, weight

    def _rows_weighted(self, j0: int, j1: int) -> np.ndarray:
        """GDAL's average in float64 (an odd source size: a ratio < 2 on one axis at least)."""
        js = np.arange(j0, j1)
        sums, weights = self.buf
        first = self.y.n0[js] - self.buf_y0
        if self.y.exact2:  # two rows of weight 1: 0 + a·1 + b·1 = a + b
            r0, r1 = slice(first[0], first[-1] + 1, 2), slice(first[0] + 1, first[-1] + 2, 2)
            total = np.add(sums[:, r0], sums[:, r1], dtype=np.float64)
            weight = None if weights is None else np.add(weights[:, r0], weights[:, r1], dtype=np.float64)
        else:
            total = 0.0
            weight = None if weights is None else 0.0
            for k in range(self.y.k):
                rows = first + np.minimum(k, self.y.width[js] - 1)
                wy = self.y.weights[k][js][None, :, None]
                total = total + sums[:, rows] * wy
                if weights is not None:
                    weight = weight + weights[:, rows] * wy
        if weights is None:
            weight = self.y.full[js][:, None] * self.x.full[None, :]
        else:
            none = weight == 0  # every weight is > 0: no valid source pixel
            weight[none] = 1.0
        val = np.floor(total / weight + 0.5).astype(self.dtype)
        if weights is None:
            if self.x.exact2:  # GDAL's fast path: rows from exactly two source rows, unweighted
                two = np.nonzero(self.y.width[js] == 2)[0]
                if two.size:
                    r0 = first[two]
                    val[:, two, :] = ((sums[:, r0] + sums[:, r0 + 1] + 2) >> 2).astype(self.dtype)
            return val
        nd = self.dtype.type(self.nodata)
        val[val == nd] = _replacement(self.dtype, int(self.nodata))
        val[none] = nd
        return val


class OverviewPyramid:
    """The AVERAGE overview levels of an image whose rows arrive in order, top to bottom.

    ``size`` (columns, rows) of level 0, ``factors`` as given to BuildOverviews (each level
    from the previous one, as GDAL does), ``dtype`` Byte or UInt16, ``nodata`` the band's
    nodata value or None.  Memory: a few source rows per level, whatever the image's size."""

    def __init__(self, size: tuple[int, int], factors: list[int], dtype, nodata: float | None):
        why = in_memory_overviews_unavailable(dtype, nodata)
        if why:
            raise ValueError(why)
        self.sizes = overview_sizes(size, factors)
        nodata = None if nodata is None else int(nodata)
        srcs = [tuple(size)] + self.sizes[:-1]
        self.levels = [_Level(s, d, dtype, nodata) for s, d in zip(srcs, self.sizes)]
        self.rows_in = 0
        self.height = size[1]

    def push(self, rows: np.ndarray) -> list[tuple[int, int, np.ndarray]]:
        """Level 0's next rows (bands, n, w) → [(level index, first row, rows (bands, m, w_l))]
        for every level that got new rows (levels in order, 0 = the first overview, a level's
        rows in order).  Taken ``CHUNK_ROWS`` at a time, to bound the float64 temporaries."""
        self.rows_in += rows.shape[1]
        if self.rows_in > self.height:
            raise ValueError("more rows than the image has")
        out = []
        for c0 in range(0, rows.shape[1], CHUNK_ROWS):
            chunk = rows[:, c0 : c0 + CHUNK_ROWS]
            for i, level in enumerate(self.levels):
                y0 = level.next_row
                chunk = level.push(chunk)
                if chunk.shape[1] == 0:
                    break
                out.append((i, y0, chunk))
        return out
