"""GDAL 3.6's DEM height for its RPC transformer (``RPC_DEMINTERPOLATION=bilinear``), edges included.

Inside the DEM GDAL interpolates bilinearly between the four cell centres around the point.  Near
the raster's edge it still gives a height, by rules of its own, measured against GDAL's RPC
transformer (tests/core/test_ortho_demedge.py) for a point at DEM position (u, v) (corner
convention: the raster spans 0 ≤ u ≤ W, 0 ≤ v ≤ H):

* no height (the transform fails) for u ≤ −1 or u > W, v ≤ −1 or v ≥ H;
* for −½ < u < W − ½ and −½ < v < H − ½: bilinear, the cell ⌊u − ½⌋ clamped to 0 … W − 2 (and
  likewise in v) with the weight u − ½ − cell — so in the outer half cell on the left and at the
  top the bilinear surface of the first cell is *extrapolated*;
* elsewhere (the rest of the outer band): the value of the DEM cell the point falls in, its index
  clamped to the raster (⌊u⌋ to 0 … W − 1, ⌊v⌋ to 0 … H − 1).

Exactly on those limits GDAL's own rounding of the point's position decides; a point there has
measure zero and the verification would see it.  numpy only.
"""

from __future__ import annotations

import numpy as np


def dem_heights_gdal(
    z: np.ndarray, u: np.ndarray, v: np.ndarray, edges=None
) -> tuple[np.ndarray, np.ndarray]:
    """GDAL's height at DEM positions (``u``, ``v``: window-relative, corner convention; float64)
    from the DEM window ``z`` (rows, cols), whose raster edges lie at ``edges`` = (left, top,
    right, bottom) in window coordinates (None: the window is the whole raster).  Returns (h, NaN
    where GDAL gives none; inside: True where the point lies between the window's cell centres,
    where the bilinear surface is the plain one)."""
    rows, cols = z.shape
    left, top, right, bottom = (0.0, 0.0, float(cols), float(rows)) if edges is None else edges
    u = np.asarray(u, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    us, vs = u - 0.5, v - 0.5
    with np.errstate(invalid="ignore"):
        inside = (us >= 0) & (vs >= 0) & (us < cols - 1) & (vs < rows - 1)
        valid = (u > left - 1) & (u <= right) & (v > top - 1) & (v < bottom)
        bilinear = valid & (u > left - 0.5) & (u < right - 0.5) & (v > top - 0.5) & (v < bottom - 0.5)
    h = np.full(u.shape, np.nan)
    if bilinear.any():
        every = bool(bilinear.all())  # the usual case (the lattice on the DEM): no subsets
        ub, vb = (us, vs) if every else (us[bilinear], vs[bilinear])
        iu = np.clip(np.floor(ub), 0, cols - 2).astype(np.int64)
        iv = np.clip(np.floor(vb), 0, rows - 2).astype(np.int64)
        fu, fv = ub - iu, vb - iv
        idx = iv * cols + iu  # the four samples by flat index: the same values, faster
        flat = z.ravel()
        z00, z01 = flat.take(idx), flat.take(idx + 1)
        idx += cols
        z10, z11 = flat.take(idx), flat.take(idx + 1)
        top_row = z00 + fu * (z01 - z00)
        bottom_row = z10 + fu * (z11 - z10)
        if every:
            h = top_row + fv * (bottom_row - top_row)
        else:
            h[bilinear] = top_row + fv * (bottom_row - top_row)
    near = valid & ~bilinear
    if near.any():
        iu = np.clip(np.floor(u[near]), 0, cols - 1).astype(np.int64)
        iv = np.clip(np.floor(v[near]), 0, rows - 1).astype(np.int64)
        h[near] = z[iv, iu]
    return h, inside
