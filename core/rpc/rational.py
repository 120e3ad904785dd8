"""Rational least squares behind every RPC fit (method.md §5): the linearized SVD fit with
1/D reweighting (`solve_rational`, Tao & Hu), the Levenberg–Marquardt refinement of the true
residuals (`refine_rational`), and the normalized fit of an `RpcModel` to ground/pixel points.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import solve_triangular

from .model import RpcModel, n_terms, pixel_to_rpc_image, rpc_terms

__all__ = ["refine_rational", "solve_rational"]

_N_UNKNOWNS = {1: 7, 2: 19, 3: 39}
_GUARD_MIN_DEN = 0.2


def solve_rational(
    T: np.ndarray,
    y: np.ndarray,
    order: int,
    regularization: float,
    max_iterations: int = 5,
    weight_tol: float = 1e-3,
) -> tuple[np.ndarray, np.ndarray, int]:
    """Fit y ≈ N(T)/D(T), D's constant term 1, by SVD with 1/D reweighting.

    Returns the 20-vectors (num, den) and the number of iterations.
    """
    nt = n_terms(order)
    A = np.hstack([T[:, :nt], -y[:, None] * T[:, 1:nt]])
    n_unk = A.shape[1]

    def solve(a, b):
        if regularization > 0.0:
            a = np.vstack([a, math.sqrt(regularization) * np.eye(n_unk)])
            b = np.concatenate([b, np.zeros(n_unk)])
        return np.linalg.lstsq(a, b, rcond=None)[0]  # SVD; no normal equations

    def weights(x):
        # the linearized residual is D·(fit − y): divide by D (guarded against D → 0)
        return 1.0 / np.maximum(np.abs(1.0 + T[:, 1:nt] @ x[nt:]), 1e-6)

    # start: unweighted solution on every 4th point (only the weights come from it; the
    # reweighted iterations below use every point and converge to the same fixed point)
    step = 4 if len(y) >= 16 * n_unk else 1
    w = weights(solve(A[::step], y[::step]))
    x = None
    it = 0
    for it in range(1, max_iterations + 1):  # noqa: B007
        x = solve(A * w[:, None], y * w)
        w_new = weights(x)
        if np.max(np.abs(w_new / w - 1.0)) < weight_tol:
            break
        w = w_new
    num = np.zeros(20)
    dnm = np.zeros(20)
    num[:nt] = x[:nt]
    dnm[0] = 1.0
    dnm[1:nt] = x[nt:]
    return num, dnm, it


_solve_rational = solve_rational  # the old private name (core/rpc/reverse.py imports it)


def _unknowns_to_coeffs(x: np.ndarray, nt: int) -> tuple[np.ndarray, np.ndarray]:
    num = np.zeros(20)
    dnm = np.zeros(20)
    num[:nt] = x[:nt]
    dnm[0] = 1.0
    dnm[1:nt] = x[nt:]
    return num, dnm


def refine_rational(
    T: np.ndarray,
    y: np.ndarray,
    num: np.ndarray,
    den: np.ndarray,
    order: int,
    weights: np.ndarray | None = None,
    max_iterations: int = 30,
    min_denominator: float = _GUARD_MIN_DEN,
    T_guard: np.ndarray | None = None,
    rel_tol: float = 1e-4,
) -> tuple[np.ndarray, np.ndarray, int]:
    """Levenberg–Marquardt on the TRUE residuals ``w·(y − N/D)`` from a start (num, den).

    Analytic Jacobian ∂/∂num_k = w·T_k/D, ∂/∂den_k = −w·N·T_k/D² (den's constant fixed
    to 1); each iteration one QR of the Jacobian, the damped step from the small
    triangular system (no normal equations).  A step is accepted only if it lowers the
    weighted sum of squares AND keeps min |D| ≥ min(``min_denominator``, its value at the
    start) at the fit points and at ``T_guard`` (terms of extra guard points, e.g. a dense
    grid with the corners of the extended grid): the result never brings a pole nearer
    than that.  Stops when an accepted step lowers the cost by less than ``rel_tol``
    (relative).  Returns (num, den, iterations); the start is returned unchanged if no
    step is accepted.
    """
    nt = n_terms(order)
    w = np.ones(len(y)) if weights is None else np.asarray(weights, float)
    Tn = T[:, :nt]
    Td = T[:, 1:nt]
    Tg = None if T_guard is None else T_guard[:, 1:nt]
    x = np.concatenate([num[:nt], den[1:nt]])
    n_unk = x.size
    eye = np.eye(n_unk)
    zero = np.zeros((n_unk, 1))

    def evaluate(x):
        N = Tn @ x[:nt]
        D = 1.0 + Td @ x[nt:]
        return N, D

    def min_den(x, D):
        m = float(np.min(np.abs(D)))
        return m if Tg is None else min(m, float(np.min(np.abs(1.0 + Tg @ x[nt:]))))

    N, D = evaluate(x)
    floor = min(float(min_denominator), min_den(x, D))
    r = w * (y - N / D)
    cost = float(r @ r)
    mu = 1e-10  # start near Gauss–Newton: the useful directions have tiny singular values
    it = 0
    for it in range(1, max_iterations + 1):  # noqa: B007
        wd = w / D
        J = np.hstack([Tn * wd[:, None], Td * (-(wd * N / D))[:, None]])
        scale = np.sqrt(np.sum(J * J, axis=0))
        scale[scale == 0] = 1.0
        # R of the column-scaled [J | r]: its last column is Qᵀr (Q never formed)
        Ra = np.linalg.qr(np.hstack([J / scale, r[:, None]]), mode="r")
        R, qtr = Ra[:n_unk, :n_unk], Ra[:n_unk, n_unk]
        improved = False
        while mu < 1e10:
            Rm = np.linalg.qr(
                np.vstack([np.hstack([R, qtr[:, None]]), np.hstack([eye * math.sqrt(mu), zero])]), mode="r"
            )
            dx = solve_triangular(Rm[:n_unk, :n_unk], Rm[:n_unk, n_unk]) / scale
            xn = x + dx
            Nn, Dn = evaluate(xn)
            rn = w * (y - Nn / Dn)
            cn = float(rn @ rn)
            if cn < cost and min_den(xn, Dn) >= floor:
                improved = True
                gain = (cost - cn) / cost
                x, N, D, r, cost = xn, Nn, Dn, rn, cn
                mu = max(mu / 10.0, 1e-15)
                break
            mu *= 10.0
        if not improved or gain < rel_tol:
            break
    num_out, den_out = _unknowns_to_coeffs(x, nt)
    return num_out, den_out, it


def _normalization(values: np.ndarray) -> tuple[float, float]:
    lo, hi = float(np.min(values)), float(np.max(values))
    off = 0.5 * (lo + hi)
    scale = 0.5 * (hi - lo)
    return off, scale


def _fit_rpc_to_points(
    lon, lat, h, col, row, order: int, regularization: float, width=None, height=None,
    min_scales=(1e-9, 1e-9, 1.0, 1.0, 1.0),
) -> tuple[RpcModel, int]:  # fmt: skip
    samp, line = pixel_to_rpc_image(col, row)
    offs = []
    for v, smin in zip((lon, lat, h, samp, line), min_scales):
        off, scale = _normalization(v)
        offs.append((off, max(scale, smin)))
    (lon_off, lon_s), (lat_off, lat_s), (h_off, h_s), (s_off, s_s), (l_off, l_s) = offs
    T = rpc_terms((lon - lon_off) / lon_s, (lat - lat_off) / lat_s, (h - h_off) / h_s)
    ln, ld, it1 = _solve_rational(T, (line - l_off) / l_s, order, regularization)
    sn, sd, it2 = _solve_rational(T, (samp - s_off) / s_s, order, regularization)
    rpc = RpcModel(
        line_off=l_off, samp_off=s_off, lat_off=lat_off, long_off=lon_off, height_off=h_off,
        line_scale=l_s, samp_scale=s_s, lat_scale=lat_s, long_scale=lon_s, height_scale=h_s,
        line_num=ln, line_den=ld, samp_num=sn, samp_den=sd,
        min_long=float(np.min(lon)), min_lat=float(np.min(lat)),
        max_long=float(np.max(lon)), max_lat=float(np.max(lat)),
        width=width, height=height,
    )  # fmt: skip
    return rpc, max(it1, it2)


def _refine_rpc(rpc: RpcModel, lon, lat, h, col, row, order: int, subset=None) -> tuple[RpcModel, int]:
    """`refine_rational` for line and samp of `rpc` on its fit points (or the boolean
    ``subset`` of them, see `_subgrid_mask`); every fit point guards the denominator."""
    T = rpc_terms(*rpc.normalize_ground(lon, lat, h))
    samp, line = pixel_to_rpc_image(col, row)
    yl = (line - rpc.line_off) / rpc.line_scale
    ys = (samp - rpc.samp_off) / rpc.samp_scale
    sub = slice(None) if subset is None or np.count_nonzero(subset) < 2 * _N_UNKNOWNS[order] else subset
    # rel_tol 1e-3: the last 0.1 % of the cost does not move the check-grid figures (measured)
    ln, ld, i1 = refine_rational(T[sub], yl[sub], rpc.line_num, rpc.line_den, order, T_guard=T, rel_tol=1e-3)
    sn, sd, i2 = refine_rational(T[sub], ys[sub], rpc.samp_num, rpc.samp_den, order, T_guard=T, rel_tol=1e-3)
    return rpc.copy_with(line_num=ln, line_den=ld, samp_num=sn, samp_den=sd), max(i1, i2)


def _errors(rpc: RpcModel, lon, lat, h, col, row) -> tuple[np.ndarray, np.ndarray]:
    c, r = rpc.ground_to_pixel(lon, lat, h)
    return c - col, r - row


def _min_denominator(rpc: RpcModel, lon, lat, h) -> float:
    t = rpc_terms(*rpc.normalize_ground(lon, lat, h))
    return float(min(np.min(np.abs(t @ rpc.line_den)), np.min(np.abs(t @ rpc.samp_den))))
