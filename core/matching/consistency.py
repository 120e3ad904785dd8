"""RANSAC consistency of matched points against the current sensor model.

Each match gives the scan pixel where the model puts a ground point (`model_px`) and the
pixel where the scan shows it (`matched_px`). Their difference is the model's error there;
for any smooth error of the orientation (a few GCPs, an approximate orientation) it is a
smooth field over the image. Locally, an error of a frame camera's exterior orientation moves
image points by an affine function of (col, row) plus a term proportional to the terrain
height (a wrong camera height or position displaces points by their relief), so the field is
modelled as

    matched − model = a0 + a1·col + a2·row + a3·h        (each axis, normalised coordinates)

and the largest set of matches that agree with one such field within `tol_px` is kept
(RANSAC on minimal sets of 4, then least squares on the consensus, twice; on flat terrain the
height term is left out and the sets are of 3). The terms left out
(a tilt error's quadratic term x²·Δφ/f) are far below a pixel for orientations from ≥ 3
reasonable GCPs; a looser `tol_px` covers a rougher prior orientation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Consistency", "consistent_matches"]

MIN_MATCHES = 6  # below this a consensus of 4-parameter fields is no test at all


@dataclass
class Consistency:
    """inliers: bool (N,); residual_px: (N,) distance from the consensus field (scan px);
    rms_px: RMS residual of the inliers; field_px: (N, 2) the fitted model error at each match;
    coef (4, 2) and norm (the (mean, scale) of col, row, h) give the field anywhere (`predict`)."""

    inliers: np.ndarray
    residual_px: np.ndarray
    rms_px: float
    field_px: np.ndarray
    tested: bool
    coef: np.ndarray | None = None
    norm: tuple | None = None

    def predict(self, col, row, h) -> tuple[np.ndarray, np.ndarray]:
        """The consensus model error (dcol, drow) px at (col, row, h); zero without a consensus."""
        col, row, h = np.broadcast_arrays(
            np.asarray(col, float), np.asarray(row, float), np.asarray(h, float)
        )
        if self.coef is None:
            return np.zeros(col.shape), np.zeros(col.shape)
        a = _apply_norm(self.norm, col.ravel(), row.ravel(), h.ravel())
        d = a @ self.coef
        return d[:, 0].reshape(col.shape), d[:, 1].reshape(col.shape)


def _norm_of(col, row, h) -> tuple:
    """(mean, scale) of col, row and h; None for a variable without spread (flat terrain: all
    heights equal), whose term is then left out of the field."""
    out = []
    for v, tiny in ((col, 1e-6), (row, 1e-6), (h, 1e-3)):
        v = np.asarray(v, float)
        s = v.std()
        out.append((float(v.mean()), float(s)) if s > tiny else None)
    return tuple(out)


def _apply_norm(norm, col, row, h) -> np.ndarray:
    cols = [np.ones(len(col))]
    for v, ms in zip((col, row, h), norm):
        if ms is not None:
            cols.append((np.asarray(v, float) - ms[0]) / ms[1])
    return np.column_stack(cols)


def _fit(a: np.ndarray, d: np.ndarray, idx: np.ndarray) -> np.ndarray | None:
    sub = a[idx]
    if np.linalg.matrix_rank(sub, tol=1e-6) < a.shape[1]:
        return None
    coef, *_ = np.linalg.lstsq(sub, d[idx], rcond=None)
    return coef


def consistent_matches(
    model_px: np.ndarray,
    matched_px: np.ndarray,
    h: np.ndarray,
    tol_px: float = 1.0,
    iterations: int = 400,
    seed: int = 0,
) -> Consistency:
    """The matches that agree with one smooth model-error field within `tol_px` scan pixels.

    model_px, matched_px: (N, 2) col, row; h: (N,) heights (m). Deterministic (`seed`).
    With fewer than MIN_MATCHES matches nothing can be tested: all are outliers, `tested` False.
    """
    model_px = np.asarray(model_px, float).reshape(-1, 2)
    matched_px = np.asarray(matched_px, float).reshape(-1, 2)
    n = len(model_px)
    if n < MIN_MATCHES:
        return Consistency(np.zeros(n, bool), np.full(n, np.nan), float("nan"), np.zeros((n, 2)), False)
    d = matched_px - model_px
    norm = _norm_of(model_px[:, 0], model_px[:, 1], h)
    a = _apply_norm(norm, model_px[:, 0], model_px[:, 1], h)
    rng = np.random.default_rng(seed)
    best = np.zeros(n, bool)
    best_cost = np.inf
    for _ in range(iterations):
        idx = rng.choice(n, a.shape[1], replace=False)
        coef = _fit(a, d, idx)
        if coef is None:
            continue
        r = np.hypot(*(d - a @ coef).T)
        inl = r <= tol_px
        cost = np.sum(np.minimum(r, tol_px) ** 2)  # MSAC: ties broken by how well they fit
        if inl.sum() > best.sum() or (inl.sum() == best.sum() and cost < best_cost):
            best, best_cost = inl, cost
    coef = None
    for _ in range(3):
        if best.sum() < a.shape[1]:
            break
        coef = _fit(a, d, np.flatnonzero(best))
        if coef is None:
            break
        r = np.hypot(*(d - a @ coef).T)
        best = r <= tol_px
    if coef is None:
        return Consistency(np.zeros(n, bool), np.full(n, np.nan), float("nan"), np.zeros((n, 2)), True)
    field = a @ coef
    r = np.hypot(*(d - field).T)
    rms = float(np.sqrt(np.mean(r[best] ** 2))) if best.any() else float("nan")
    return Consistency(best, r, rms, field, True, coef, norm)
