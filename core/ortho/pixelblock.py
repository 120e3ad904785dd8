"""The per-pixel method's arithmetic on an output block (core/ortho/pixelmap.py holds the map).

A :class:`~core.ortho.pixelmap.PixelMap` gives, at lattice nodes every ``s = step_px`` output
pixels, the exact source position (col, row), its height derivative (dcol, drow), the node's
DEM height ĥ and DEM position (u, v).  Here every output pixel of a block gets its source
position, in *lattice-cell layout*: the block's pixels as an array (cell rows, s, cell columns,
s), so that every lattice cell is an ``s × s`` tile and each node field is, per cell, the
bilinear ``A + B·tx + ty·(C + D·tx)`` (``tx, ty = k/s`` the pixel centre's place in the cell,
the coefficients from the cell's four nodes, computed per block by :func:`block_coefficients`):

* every pixel: col and row by that bilinear formula — two passes over the block per field;
* pixels of the cells a DEM cell-centre line crosses (``kinked``, ~20 % of them; the others lie
  in one DEM cell, where the map is smooth): GDAL's bilinear DEM height h at the pixel's own DEM
  position (u, v bilinear), and the correction ∂F/∂h·(h − ĥ) added — computed on those cells
  only, gathered and scattered as ``s × s`` tiles.

Positions are returned relative to integer references (``col − col_ref``, ``row − row_ref``) in
float32: a block spans a few thousand source pixels at most, where float32 resolves 1e-4 px,
while absolute positions (up to 17 698 px on a full scan) would only resolve 0.002 px.  ``tx``
and ``ty`` are exact binary fractions (s a power of two).  The lattice is padded by one node
column and row (linear extrapolation, per block) so that the pixel on the last node has a cell;
the padded values only ever meet weight 0.  Pixel convention: GDAL's (centres at ``i + 0.5``).
"""

from __future__ import annotations

import numpy as np

from .demedge import dem_heights_gdal

_SMOOTH = ("col", "row")
_KINKED = ("u", "v", "h", "dcol", "drow")
_VALID_ABOVE = -1e6
"""Node values below this are the map's "transform failed" marker (pixelmap._OUTSIDE)."""
BLOCK_PX = (1024, 512)
"""The canonical blocks (columns, rows): the warp computes these (two of the GeoTIFF's 512 × 512
blocks each); the integer references are per canonical block."""
REFERENCE_MARGIN_PX = 64
"""The integer references sit this far below the block's smallest valid node value, so that the
relative positions of pixels inside the source are positive (truncation is then the floor)."""


def _nodes(f: np.ndarray, j0: int, j1: int, i0: int, i1: int) -> np.ndarray:
    """Node rows j0…j1 × columns i0…i1 of ``f`` (ny, nx), inclusive; a row j1 = ny or column
    i1 = nx (the padding) linearly extrapolated from the last two."""
    ny, nx = f.shape
    if j1 < ny and i1 < nx:
        return f[j0 : j1 + 1, i0 : i1 + 1]
    rr = np.minimum(np.arange(j0, j1 + 1), ny - 1)
    cc = np.minimum(np.arange(i0, i1 + 1), nx - 1)
    g = f[np.ix_(rr, cc)]
    if j1 >= ny:
        g[-1] = 2 * f[ny - 1, cc] - f[ny - 2, cc]
    if i1 >= nx:
        last, before = f[rr, nx - 1], f[rr, nx - 2]
        if j1 >= ny:
            last[-1] = 2 * f[ny - 1, nx - 1] - f[ny - 2, nx - 1]
            before[-1] = 2 * f[ny - 1, nx - 2] - f[ny - 2, nx - 2]
        g[:, -1] = 2 * last - before
    return g


def _cell_flags(cells: np.ndarray, j0: int, j1: int, i0: int, i1: int) -> np.ndarray:
    """A (ny − 1, nx − 1) cell flag for the cells j0…j1 − 1 × i0…i1 − 1, the padded cells
    (j = ny − 1 or i = nx − 1) copying their neighbour."""
    rr = np.minimum(np.arange(j0, j1), cells.shape[0] - 1)
    cc = np.minimum(np.arange(i0, i1), cells.shape[1] - 1)
    return cells[np.ix_(rr, cc)]


def block_coefficients(pm, j0: int, j1: int, i0: int, i1: int) -> dict:
    """For the lattice cells j0…j1 − 1 × i0…i1 − 1 (cells of the padded lattice), the bilinear
    coefficients (A, B, C, D) of every field :func:`block_positions` interpolates, stacked
    (4, cells down, cells across); the DEM position fields shifted by −½ (GDAL's bilinear DEM
    looks up cells ``⌊u − ½⌋``); and the cell flags ``kinked`` and ``off_dem``.  Computed per
    block (a few thousand cells: microseconds), not held for the whole lattice."""
    out = {}
    for name in _SMOOTH + _KINKED:
        g = _nodes(pm.fields[name], j0, j1, i0, i1)
        if name in ("u", "v"):
            g = g - 0.5
        a = g[:-1, :-1]
        b = g[:-1, 1:] - a
        c = g[1:, :-1] - a
        d = g[1:, 1:] - g[1:, :-1] - b
        out[name] = np.stack([a, b, c, d])
    out["kinked"] = _cell_flags(pm.kinked, j0, j1, i0, i1)
    out["off_dem"] = _cell_flags(pm.off_dem, j0, j1, i0, i1)
    return out


def dem_cells(z: np.ndarray) -> tuple[float, tuple[np.ndarray, ...]]:
    """GDAL's bilinear DEM per cell (indexed by its top-left sample, flat): h = z_ref + a + b·fu +
    fv·(c + d·fu), fu, fv the position in the cell (GDAL's weights, expanded); a, b, c, d float32
    (heights relative to the window's mean z_ref: a few hundred metres at most, resolved to
    1e-5 m)."""
    z_ref = float(z.mean())
    z = z - z_ref
    z00, z01 = z[:-1, :-1], z[:-1, 1:]
    z10, z11 = z[1:, :-1], z[1:, 1:]
    out = []
    for q in (z00, z01 - z00, z10 - z00, z00 - z01 - z10 + z11):
        full = np.zeros(z.shape, dtype=np.float32)
        full[:-1, :-1] = q
        out.append(full.ravel())
    return z_ref, tuple(out)


def _reference(pm, name: str, x0: int, y0: int, shift: float = 0.0) -> int:
    """The integer reference of the field ``name`` for the pixels of the canonical block
    (:data:`BLOCK_PX`) that holds the pixel (x0, y0): below the smallest valid value of the
    block's nodes (``shift`` added) by the margin, never below 0 for a DEM position.  The same
    for the warp's block and for any verification request there, so that both compute every
    pixel with the same float32 arithmetic, bit for bit.  Cached on the map."""
    s, (bw, bh) = pm.step_px, BLOCK_PX
    bx, by = x0 // bw * bw, y0 // bh * bh
    cache = pm.__dict__.setdefault("_reference_cache", {})
    key = (name, bx, by, shift, bw, bh)
    if key not in cache:
        f = pm.fields[name][by // s : (by + bh) // s + 1, bx // s : (bx + bw) // s + 1]
        valid = f[f > _VALID_ABOVE]
        ref = int(np.floor(valid.min() + shift)) - REFERENCE_MARGIN_PX if valid.size else 0
        cache[key] = max(0, ref) if name in ("u", "v") else ref
    return cache[key]


def _cell_references(pm, name: str, i0: int, i1: int, y0: int, shift: float = 0.0) -> np.ndarray:
    """The reference of each lattice-cell column i0 … i1 − 1 (its canonical block's), int64."""
    s, bw = pm.step_px, BLOCK_PX[0]
    blocks = np.arange(i0, i1) * s // bw
    first, last = int(blocks[0]), int(blocks[-1])
    if first == last:
        return np.full(i1 - i0, _reference(pm, name, first * bw, y0, shift), dtype=np.int64)
    refs = np.array([_reference(pm, name, b * bw, y0, shift) for b in range(first, last + 1)])
    return refs[blocks - first]


def split_at_block_rows(y0: int, h: int) -> list[tuple[int, int]]:
    """The rows [y0, y0 + h) cut at the canonical blocks' edges: (first row, rows)."""
    bh = BLOCK_PX[1]
    ys = [y0, *range((y0 // bh + 1) * bh, y0 + h, bh), y0 + h]
    return [(ya, yb - ya) for ya, yb in zip(ys, ys[1:])]


def block_positions(pm, x0: int, y0: int, w: int, h: int):
    """Source positions of the output pixels [x0, x0 + w) × [y0, y0 + h): ``(col, row, col_ref,
    row_ref, ok)`` with ``col + col_ref``, ``row + row_ref`` the position (``col``, ``row``
    float32 (h, w); the references int64 (w,), one per canonical block the request crosses;
    GDAL's corner convention) and ``ok`` False where a pixel of a cell with a node off the DEM
    falls off it (None when every pixel is on the DEM).  The rows lie inside one row of
    canonical blocks (:func:`split_at_block_rows` cuts others)."""
    bh = BLOCK_PX[1]
    if y0 // bh != (y0 + h - 1) // bh:
        raise ValueError(f"the request {(x0, y0, w, h)} crosses a canonical block's edge")
    s = pm.step_px
    if BLOCK_PX[0] % s or bh % s:
        raise ValueError(f"the lattice spacing {s} px does not divide the canonical block {BLOCK_PX}")
    i0, j0 = x0 // s, y0 // s
    i1, j1 = -(-(x0 + w) // s), -(-(y0 + h) // s)
    co = block_coefficients(pm, j0, j1, i0, i1)
    ncx, ncy = i1 - i0, j1 - j0
    t = np.arange(s, dtype=np.float64) / s
    # one cell row (the verification's sample rows): only the rows asked for, not the cell's s
    r_lo, r_hi = (y0 - j0 * s, y0 - j0 * s + h) if ncy == 1 else (0, s)
    tr = t[r_lo:r_hi]
    tx = t[None, None, None, :]
    ty = tr.astype(np.float32)[None, :, None, None]
    xs = slice(x0 - i0 * s, x0 - i0 * s + w)
    out, refs = [], []
    for name in _SMOOTH:
        a, b, c, d = (q[:, :, None, None].transpose(0, 2, 1, 3) for q in co[name])
        ref = _cell_references(pm, name, i0, i1, y0)
        inner = (a - ref[None, None, :, None] + b * tx).astype(np.float32)  # (ncy, 1, ncx, s)
        slope = (c + d * tx).astype(np.float32)
        full = np.empty((ncy, r_hi - r_lo, ncx, s), dtype=np.float32)
        np.multiply(slope, ty, out=full)
        full += inner
        out.append(full)
        refs.append(np.repeat(ref, s)[xs])
    dem_refs = tuple(_cell_references(pm, n, i0, i1, y0, -0.5) for n in ("u", "v"))
    ok = _kinked_correction(pm, co, out, t, tr, dem_refs)
    ys = slice(y0 - j0 * s - r_lo, y0 - j0 * s - r_lo + h)
    n_rows = ncy * (r_hi - r_lo)
    col, row = (f.reshape(n_rows, ncx * s)[ys, xs] for f in out)
    if ok is not None:
        ok = ok.reshape(n_rows, ncx * s)[ys, xs]
    return col, row, refs[0], refs[1], ok


def _tiles(coef: np.ndarray, t: np.ndarray, tr: np.ndarray, ref=0.0) -> np.ndarray:
    """A field at the pixels (rows ``tr`` × columns ``t``, cell-relative) of n cells, less
    ``ref`` (a number or one per cell), in float32: (n, len(tr), s), axes (cell, ty, tx), from the
    cells' coefficients ``coef`` (4, n)."""
    a, b, c, d = coef
    tx = t[None, :]
    inner = ((a - ref)[:, None] + b[:, None] * tx).astype(np.float32)[:, None, :]
    slope = (c[:, None] + d[:, None] * tx).astype(np.float32)[:, None, :]
    out = slope * tr.astype(np.float32)[None, :, None]
    out += inner
    return out


def _kinked_correction(pm, co: dict, out: list, t: np.ndarray, tr: np.ndarray, refs: tuple):
    """Add ∂F/∂h·(h − ĥ) to ``out`` (col, row in cell layout) in the block's kinked cells, h
    GDAL's DEM height at every pixel's DEM position (its edge rules in the DEM's outer band:
    core/ortho/demedge.py); the validity (cell layout) when a pixel of such a cell has no
    height, else None.  DEM positions are taken relative to the cells'
    smallest whole DEM column and row, heights relative to the DEM window's mean: float32
    throughout."""
    jj, ii = np.nonzero(co["kinked"])
    if not jj.size:
        return None
    cu, cv = co["u"][:, jj, ii], co["v"][:, jj, ii]
    uref, vref = refs[0][ii], refs[1][ii]  # per kinked cell (its canonical block's)
    ur, vr = uref[:, None, None], vref[:, None, None]
    u = _tiles(cu, t, tr, uref)
    v = _tiles(cv, t, tr, vref)
    rows_d, cols_d = pm.dem.shape
    ok = edge = None
    if co["off_dem"][jj, ii].any():
        inside = (u >= -ur) & (v >= -vr) & (u < cols_d - 1 - ur) & (v < rows_d - 1 - vr)
        if not inside.all():
            # outside the window's cell centres: GDAL's edge rules (demedge.py), in float64
            # window coordinates (corner convention); the bilinear below on a safe cell
            edge = ~inside
            ue = u[edge].astype(np.float64) + np.broadcast_to(ur, u.shape)[edge] + 0.5
            ve = v[edge].astype(np.float64) + np.broadcast_to(vr, v.shape)[edge] + 0.5
            h_edge, _ = dem_heights_gdal(pm.dem, ue, ve, pm.dem_edges)
            u[edge] = np.broadcast_to(-ur, u.shape)[edge]
            v[edge] = np.broadcast_to(-vr, v.shape)[edge]
            valid = inside.copy()
            valid[edge] = np.isfinite(h_edge)
            if not valid.all():
                ok = np.ones(out[0].shape, dtype=bool)
                ok[jj, :, ii, :] = valid
    if min(float(u.min()), float(v.min())) < 0:  # truncation is the floor only for positive values
        iu = np.floor(u).astype(np.intp)
        iv = np.floor(v).astype(np.intp)
    else:
        iu = u.astype(np.intp)
        iv = v.astype(np.intp)
    u -= iu
    v -= iv
    iv *= cols_d
    iv += iu
    iv += vref[:, None, None] * cols_d + ur  # the DEM cell (its top-left sample)
    z_ref, tables = pm._dem_cells
    a, b, c, d = (q.take(iv) for q in tables)
    d *= u
    d += c
    d *= v
    b *= u
    a += b
    a += d  # h − z_ref = a + b·fu + fv·(c + d·fu): GDAL's bilinear DEM at the pixel
    if edge is not None:
        a[edge] = np.where(np.isfinite(h_edge), h_edge - z_ref, 0.0)
    a -= _tiles(co["h"][:, jj, ii], t, tr, z_ref)  # h − ĥ
    for k, name in enumerate(("dcol", "drow")):
        corr = _tiles(co[name][:, jj, ii], t, tr)
        corr *= a
        out[k][jj, :, ii, :] += corr
    return ok
