"""Normalised cross-correlation, sub-pixel peaks and feature strength on small image patches.

Pure numpy/scipy on 2-D float arrays, rows down, columns right; a patch's centre pixel is
index (h, h) of a (2h + 1)² array. Shifts are (dx, dy) in patch pixels, x = column → right,
y = row → down: a template T matches the search image S at shift d when
S[h + s + dy + i, h + s + dx + j] ≈ a·T[i, j] + b.

NCC is invariant to gain and offset of either image; monotonic non-linear changes (gamma)
lower the peak but, for features whose two sides are each flat, do not move it much.
"""

from __future__ import annotations

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

__all__ = ["ncc_surface", "subpixel_peak", "second_peak", "corner_strength", "bilinear"]


def ncc_surface(template: np.ndarray, search: np.ndarray) -> np.ndarray:
    """NCC of `template` (m × m) at every integer position inside `search` (n × n, n ≥ m).

    Returns an (n − m + 1)² array in [−1, 1]; entry [k, l] is the correlation with the search
    window whose top-left pixel is (k, l). NaN where the window (or the template) is flat.
    """
    t = np.asarray(template, float)
    s = np.asarray(search, float)
    m = t.shape[0]
    t = t - t.mean()
    tn = np.sqrt(np.sum(t * t))
    win = sliding_window_view(s, (m, m))
    num = np.einsum("klij,ij->kl", win, t)
    wsum = win.sum(axis=(2, 3))
    wsq = np.einsum("klij,klij->kl", win, win)
    var = wsq - wsum * wsum / (m * m)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = num / (np.sqrt(np.maximum(var, 0.0)) * tn)
    out[~(var > 1e-9 * m * m)] = np.nan
    if not tn > 0:
        out[:] = np.nan
    return out


def subpixel_peak(surface: np.ndarray, k: int, l: int) -> tuple[float, float] | None:
    """Sub-pixel (dx, dy) of the peak at integer index (row k, column l) of `surface`:
    a separable parabola through the 3 values along each axis. None on the border or where
    the neighbourhood is not a maximum (curvature ≥ 0) or contains NaN."""
    if not (0 < k < surface.shape[0] - 1 and 0 < l < surface.shape[1] - 1):
        return None
    c = surface[k, l]
    left, right = surface[k, l - 1], surface[k, l + 1]
    up, down = surface[k - 1, l], surface[k + 1, l]
    vals = np.array([c, left, right, up, down])
    if not np.all(np.isfinite(vals)):
        return None
    cx = left - 2 * c + right
    cy = up - 2 * c + down
    if cx >= 0 or cy >= 0:
        return None
    dx = 0.5 * (left - right) / cx
    dy = 0.5 * (up - down) / cy
    if abs(dx) > 1 or abs(dy) > 1:
        return None
    return float(dx), float(dy)


def second_peak(surface: np.ndarray, k: int, l: int, exclude: int = 2) -> float:
    """The highest value of `surface` farther than `exclude` cells (Chebyshev) from (k, l):
    the best competitor of the peak (−1 when there is none)."""
    s = np.array(surface, float)
    s[max(0, k - exclude) : k + exclude + 1, max(0, l - exclude) : l + exclude + 1] = np.nan
    s = s[np.isfinite(s)]
    return float(s.max()) if s.size else -1.0


def corner_strength(image: np.ndarray, sigma: float, scale: float | None = None) -> np.ndarray:
    """Shi–Tomasi strength: the smaller eigenvalue of the structure tensor (Sobel gradients
    of the image divided by `scale`, Gaussian window `sigma` px).

    Large where the patch has gradients in two directions (corners, blobs): a match there is
    fixed in both axes, unlike along a straight road. Units: (image units / scale)² per px²;
    scale None = the image's own standard deviation (dimensionless). Windows of one raster
    compared with each other need one common scale (e.g. 1).
    """
    from scipy import ndimage

    img = np.asarray(image, float)
    sd = img.std() if scale is None else float(scale)
    img = (img - img.mean()) / (sd if sd > 0 else 1.0)
    gx = ndimage.sobel(img, axis=1) / 8.0
    gy = ndimage.sobel(img, axis=0) / 8.0
    sxx = ndimage.gaussian_filter(gx * gx, sigma)
    syy = ndimage.gaussian_filter(gy * gy, sigma)
    sxy = ndimage.gaussian_filter(gx * gy, sigma)
    tr = 0.5 * (sxx + syy)
    det = np.sqrt(np.maximum(0.25 * (sxx - syy) ** 2 + sxy**2, 0.0))
    return tr - det


def bilinear(array: np.ndarray, col, row, col0: float = 0.0, row0: float = 0.0) -> np.ndarray:
    """Bilinear value of `array` at GDAL pixel coordinates (col, row) (pixel centres at i + 0.5);
    `col0, row0` = the array's top-left corner in those coordinates. NaN outside the centres' hull."""
    a = np.asarray(array, float)
    u = np.asarray(col, float) - col0 - 0.5
    v = np.asarray(row, float) - row0 - 0.5
    rows, cols = a.shape
    ok = (u >= 0) & (v >= 0) & (u <= cols - 1) & (v <= rows - 1) & np.isfinite(u) & np.isfinite(v)
    uu = np.where(ok, u, 0.0)
    vv = np.where(ok, v, 0.0)
    i0 = np.minimum(np.floor(uu).astype(int), max(cols - 2, 0))
    j0 = np.minimum(np.floor(vv).astype(int), max(rows - 2, 0))
    fu = uu - i0
    fv = vv - j0
    i1 = np.minimum(i0 + 1, cols - 1)
    j1 = np.minimum(j0 + 1, rows - 1)
    top = a[j0, i0] * (1 - fu) + a[j0, i1] * fu
    bot = a[j1, i0] * (1 - fu) + a[j1, i1] * fu
    return np.where(ok, top * (1 - fv) + bot * fv, np.nan)
