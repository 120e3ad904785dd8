"""Finding a mark in a window and its sub-pixel centre.

* :func:`ncc_map` — normalised cross-correlation of a window with a template (FFT).
* :func:`refine_symmetric` — the sub-pixel centre as the point about which the window is most
  point-symmetric: Gauss–Newton on  I(c+d) − I(c−d) − 2 β·d − (γ·d)(I(c+d) + I(c−d))  over the
  offsets d of a disk (β: a linear illumination ramp, γ: a linear gain ramp), with robust
  (Huber, then Tukey) weights so that dust and scratches do not pull the centre. Every kind of
  mark in ``marks.KINDS`` is point-symmetric and so is a symmetric blur, so the centre is not
  biased by the template, the blur or the pixel sampling. The window is interpolated by cubic
  B-splines (``scipy.ndimage.map_coordinates``).
* :func:`snap_to_mark` — a click near a mark → the mark's centre, from a scan source.

Pixel coordinates are GDAL's (centre of pixel i at i + 0.5), relative to the window.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage, signal

from ...errors import InputError
from .marks import MarkTemplate
from .source import read_centred


def ncc_map(window: np.ndarray, template: MarkTemplate) -> np.ndarray:
    """NCC in [−1, 1] of `template` centred on every pixel of `window` (same shape; NaN where
    the template leaves the window or meets NaN)."""
    t = template.image
    n = t.size
    bad = ~np.isfinite(window)
    img = np.where(bad, 0.0, window).astype(np.float32)
    num = signal.fftconvolve(img, t[::-1, ::-1].astype(np.float32), mode="same").astype(float)
    img = img.astype(float)
    k = t.shape[0]
    mean = ndimage.uniform_filter(img, k, mode="constant")
    mean2 = ndimage.uniform_filter(img * img, k, mode="constant")
    var = np.maximum(mean2 - mean * mean, 0.0) * n
    with np.errstate(divide="ignore", invalid="ignore"):
        out = num / np.sqrt(var)
    h = k // 2
    out[:h], out[-h:], out[:, :h], out[:, -h:] = np.nan, np.nan, np.nan, np.nan
    if bad.any():
        out[ndimage.maximum_filter(bad, k, mode="constant")] = np.nan
    out[var < 1e-9 * max(float(np.nanmax(var)) if var.size else 0.0, 1e-30)] = np.nan
    return out


def ncc_peak(ncc: np.ndarray, col: float, row: float, radius: float) -> tuple[float, float, float]:
    """(col, row, score) of the highest NCC within `radius` px of (col, row): pixel centre of
    the peak, NaN score if none."""
    rr, cc = np.mgrid[0 : ncc.shape[0], 0 : ncc.shape[1]]
    inside = np.hypot(cc + 0.5 - col, rr + 0.5 - row) <= radius
    vals = np.where(inside & np.isfinite(ncc), ncc, -np.inf)
    i = int(np.argmax(vals))
    r, c = divmod(i, ncc.shape[1])
    if not np.isfinite(vals[r, c]):
        return float("nan"), float("nan"), float("nan")
    return c + 0.5, r + 0.5, float(vals[r, c])


@dataclass
class SymmetricFit:
    """The refined centre (window pixels), its precision and how symmetric the mark is."""

    col: float
    row: float
    std_px: float  # a-posteriori standard deviation of the centre (largest axis), px
    symmetry: float  # 1 − Σw e² / Σw (A−Ā)² + (B−B̄)²: 1 perfectly symmetric, ≈ 0 random
    iterations: int
    converged: bool
    outlier_fraction: float  # share of the offsets down-weighted to 0 (dust, scratches)
    contrast: float  # robust spread of the window inside the disk (grey values)
    notes: list = field(default_factory=list)


def _half_disk(radius: float) -> np.ndarray:
    r = int(math.ceil(radius))
    dy, dx = np.mgrid[-r : r + 1, -r : r + 1]
    keep = (dx * dx + dy * dy <= radius * radius) & ((dy > 0) | ((dy == 0) & (dx > 0)))
    return np.column_stack([dx[keep], dy[keep]]).astype(float)


def _weights(e: np.ndarray, it: int) -> np.ndarray:
    s = 1.4826 * float(np.median(np.abs(e))) + 1e-12
    if it < 3:  # Huber first (convex), then Tukey's biweight (rejects dust and scratches)
        k = 2.0 * s
        return np.minimum(1.0, k / np.maximum(np.abs(e), 1e-12))
    c = 4.685 * s
    return np.where(np.abs(e) < c, (1 - (e / c) ** 2) ** 2, 0.0)


def refine_symmetric(
    window: np.ndarray, col: float, row: float, radius_px: float, max_iterations: int = 30
) -> SymmetricFit:
    """The centre of point symmetry of `window` near (col, row), over offsets |d| ≤ radius_px.

    Converges within about half the width of the mark's strokes; give it a start from
    :func:`ncc_peak` or a symmetry search. ``InputError`` for a radius below 2 px."""
    if radius_px < 2:
        raise InputError(f"A mark of radius {radius_px:.1f} px is too small to centre (at least 2 px).")
    img = np.where(np.isfinite(window), window, np.nanmedian(window)).astype(float)
    coef = ndimage.spline_filter(img, order=3, mode="mirror")
    d = _half_disk(radius_px)
    dx, dy = d[:, 0], d[:, 1]
    x, y = col - 0.5, row - 0.5  # array-index coordinates of the centre
    p = np.zeros(4)  # β (2), γ (2)
    h = 0.05
    notes: list[str] = []
    converged = False
    w = np.ones(len(d))

    def sample(cx, cy, sx, sy):
        return ndimage.map_coordinates(
            coef, [cy + sy * dy, cx + sx * dx], order=3, mode="mirror", prefilter=False
        )

    it = 0
    for it in range(1, max_iterations + 1):
        a, b = sample(x, y, 1, 1), sample(x, y, -1, -1)
        g = dx * p[2] + dy * p[3]
        e = a - b - 2 * (dx * p[0] + dy * p[1]) - g * (a + b)
        ja = [
            (sample(x + h, y, 1, 1) - sample(x - h, y, 1, 1)) / (2 * h),
            (sample(x, y + h, 1, 1) - sample(x, y - h, 1, 1)) / (2 * h),
        ]
        jb = [
            (sample(x + h, y, -1, -1) - sample(x - h, y, -1, -1)) / (2 * h),
            (sample(x, y + h, -1, -1) - sample(x, y - h, -1, -1)) / (2 * h),
        ]
        J = np.column_stack(
            [
                ja[0] - jb[0] - g * (ja[0] + jb[0]),
                ja[1] - jb[1] - g * (ja[1] + jb[1]),
                -2 * dx,
                -2 * dy,
                -dx * (a + b),
                -dy * (a + b),
            ]
        )
        if it <= 8:  # then the weights stay fixed, so that Gauss–Newton settles
            w = _weights(e, it)
        sw = np.sqrt(w)
        step, *_ = np.linalg.lstsq(J * sw[:, None], -e * sw, rcond=None)
        step[:2] = np.clip(step[:2], -1.0, 1.0)  # a trust region of 1 px per iteration
        x, y = x + step[0], y + step[1]
        p += step[2:]
        if math.hypot(step[0], step[1]) < 1e-4 and it >= 4:
            converged = True
            break
    a, b = sample(x, y, 1, 1), sample(x, y, -1, -1)
    g = dx * p[2] + dy * p[3]
    e = a - b - 2 * (dx * p[0] + dy * p[1]) - g * (a + b)
    symmetry, std = _fit_quality(a, b, e, w, J)
    vals = np.concatenate([a, b])
    contrast = float(np.percentile(vals, 95) - np.percentile(vals, 5))
    if not converged:
        notes.append("not converged")
    return SymmetricFit(
        x + 0.5, y + 0.5, std, symmetry, it, converged, float(np.mean(w == 0)), contrast, notes
    )


def _fit_quality(a, b, e, w, J) -> tuple[float, float]:
    """(symmetry score, largest standard deviation of the centre in px) of a weighted fit."""
    sw = np.sqrt(w)
    ma, mb = np.average(a, weights=w + 1e-12), np.average(b, weights=w + 1e-12)
    denom = float(np.sum(w * ((a - ma) ** 2 + (b - mb) ** 2)))
    symmetry = 1.0 - float(np.sum(w * e * e)) / denom if denom > 0 else 0.0
    red = max(float(np.sum(w > 0)) - 6, 1.0)
    s0 = math.sqrt(float(np.sum(w * e * e)) / red)
    try:
        cov = np.linalg.inv((J * sw[:, None]).T @ (J * sw[:, None]))[:2, :2] * s0 * s0
        std = math.sqrt(max(float(np.max(np.linalg.eigvalsh(cov))), 0.0))
    except np.linalg.LinAlgError:
        std = float("inf")
    return symmetry, std


def symmetry_search(window: np.ndarray, col: float, row: float, search_px: float, radius_px: float):
    """(col, row, score) of the most point-symmetric integer centre within `search_px` of
    (col, row): correlation of the disk with its 180° turn (no template needed)."""
    img = np.where(np.isfinite(window), window, np.nanmedian(window)).astype(float)
    d = _half_disk(radius_px).astype(int)
    best = (float("nan"), float("nan"), -np.inf)
    r0 = int(math.ceil(radius_px))
    s = int(math.ceil(search_px))
    ci, ri = int(math.floor(col)), int(math.floor(row))
    for r in range(max(ri - s, r0), min(ri + s, img.shape[0] - r0 - 1) + 1):
        for c in range(max(ci - s, r0), min(ci + s, img.shape[1] - r0 - 1) + 1):
            if (c - ci) ** 2 + (r - ri) ** 2 > s * s:
                continue
            a = img[r + d[:, 1], c + d[:, 0]]
            b = img[r - d[:, 1], c - d[:, 0]]
            a, b = a - a.mean(), b - b.mean()
            den = math.sqrt(float(a @ a) * float(b @ b))
            score = float(a @ b) / den if den > 0 else -1.0
            if score > best[2]:
                best = (c + 0.5, r + 0.5, score)
    return best


def symmetry_radius(mark_radius_px: float) -> float:
    """The disk used for the symmetric centring: the mark, its blurred edge and some
    background around it."""
    return 1.25 * mark_radius_px + 2.0


@dataclass
class SnapResult:
    """A snapped mark: full-resolution pixel (col, row) and how sure it is."""

    col: float
    row: float
    score: float  # NCC with the template at the centre (symmetry score without a template)
    symmetry: float
    std_px: float
    moved_px: float  # distance from the click
    ok: bool
    reason: str = ""  # why not ok: "no mark found", "asymmetric", "off the scan", …


def _checks(fit: SymmetricFit, score: float, min_score: float) -> str:
    if not fit.converged:
        return "the centring did not converge"
    if not score >= min_score:
        return f"weak match (score {score:.2f} < {min_score:.2f})"
    if fit.symmetry < 0.5:
        return f"not point-symmetric (symmetry {fit.symmetry:.2f}): scratched or dusty"
    if fit.std_px > 0.15:
        return f"imprecise centre (±{fit.std_px:.2f} px)"
    return ""


def snap_to_mark(
    source,
    col: float,
    row: float,
    template: MarkTemplate | None = None,
    radius_px: float | None = None,
    search_px: float = 20.0,
    min_score: float = 0.5,
) -> SnapResult:
    """Refine a click at full-resolution pixel (col, row) to the centre of the mark within
    `search_px`: the NCC peak with `template` (or, without one, the most point-symmetric
    point), then :func:`refine_symmetric`. `radius_px` defaults to the template's radius.
    The result is flagged (``ok`` False, ``reason``) rather than guessed."""
    if template is None and radius_px is None:
        raise InputError("Snapping needs the mark's template or its radius in pixels.")
    radius = float(radius_px if radius_px is not None else template.radius_px)
    half = int(math.ceil(search_px + max(symmetry_radius(radius), template.half if template else 0) + 4))
    win, (c0, r0) = read_centred(source, col, row, half)
    if np.isnan(win[half, half]):
        return SnapResult(col, row, float("nan"), 0.0, float("inf"), 0.0, False, "off the scan")
    lc, lr = col - c0, row - r0
    if template is not None:
        pc, pr, score = ncc_peak(ncc_map(win, template), lc, lr, search_px)
    else:
        pc, pr, score = symmetry_search(win, lc, lr, search_px, radius)
    if not math.isfinite(pc):
        return SnapResult(col, row, float("nan"), 0.0, float("inf"), 0.0, False, "no mark found")
    fit = refine_symmetric(win, pc, pr, symmetry_radius(radius))
    if template is not None:
        score = _score_at(win, template, fit.col, fit.row)
    reason = _checks(fit, score, min_score)
    if math.hypot(fit.col - pc, fit.row - pr) > max(2.0, 0.3 * radius):
        reason = reason or "the centre ran away from the best match"
    edge = _cut_off(win, fit.col, fit.row, radius)
    reason = reason or edge
    cc, rr = fit.col + c0, fit.row + r0
    return SnapResult(
        cc, rr, score, fit.symmetry, fit.std_px, math.hypot(cc - col, rr - row), not reason, reason
    )


def _score_at(win: np.ndarray, template: MarkTemplate, col: float, row: float) -> float:
    """NCC of the template with the window shifted to put (col, row) on its centre."""
    k = template.half
    shifted = ndimage.shift(
        np.nan_to_num(win, nan=float(np.nanmedian(win))),
        (math.floor(row) + 0.5 - row, math.floor(col) + 0.5 - col),
        order=3,
        mode="nearest",
    )
    ci, ri = int(math.floor(col)), int(math.floor(row))
    patch = shifted[ri - k : ri + k + 1, ci - k : ci + k + 1]
    if patch.shape != template.image.shape:
        return float("nan")
    patch = patch - patch.mean()
    n = float(np.sqrt(np.sum(patch * patch)))
    return float(np.sum(patch * template.image) / n) if n > 0 else float("nan")


def _cut_off(win: np.ndarray, col: float, row: float, radius: float) -> str:
    rr, cc = np.mgrid[0 : win.shape[0], 0 : win.shape[1]]
    disk = np.hypot(cc + 0.5 - col, rr + 0.5 - row) <= radius * 1.1
    return "cut off by the scan's edge" if np.any(~np.isfinite(win[disk])) else ""
