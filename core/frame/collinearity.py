"""The collinearity adjustment behind the space resection (method.md §4).

R = Rω·Rφ·Rκ (core/frame/exterior.py), camera vector u = Rᵀ·(X − X0),
ξ = ξ0 − c·u_x/u_z, η = η0 − c·u_y/u_z; p = (X0, Y0, Z0, ω, φ, κ) in metres and radians,
ground centred on the GCPs by the caller. The projection with its analytic Jacobian,
the automatic initial values (2D similarity, DLT), Levenberg–Marquardt, and the
statistics (σ0, covariance, redundancy numbers, externally studentized residuals, data
snooping). Used by core/frame/resection.py, which holds the public API.
"""

from __future__ import annotations

import numpy as np

from ..errors import GeometryError
from .exterior import angles_from_rotation, rotation_factors

_EX = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
_EY = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
_EZ = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])

# --------------------------------------------------------------------------- model


def _project(p: np.ndarray, ground: np.ndarray, focal_mm: float, pp) -> tuple[np.ndarray, np.ndarray]:
    """Ideal image coordinates (N,2) mm and camera vectors u (N,3) for parameters p."""
    rw, rp, rk = rotation_factors(p[3], p[4], p[5])
    u = (ground - p[:3]) @ (rw @ rp @ rk)
    with np.errstate(divide="ignore", invalid="ignore"):
        img = np.column_stack([pp[0] - focal_mm * u[:, 0] / u[:, 2], pp[1] - focal_mm * u[:, 1] / u[:, 2]])
    return img, u


def _camera_vector_jacobian(d: np.ndarray, rw: np.ndarray, rp: np.ndarray, rk: np.ndarray) -> np.ndarray:
    """∂u/∂(X0, Y0, Z0, ω, φ, κ), (N, 3, 6), of u = Rᵀ·d with d = X − X0 (N, 3) and R = Rω·Rφ·Rκ."""
    r = rw @ rp @ rk
    ju = np.empty((len(d), 3, 6))
    ju[:, :, :3] = -r.T
    ju[:, :, 3] = d @ (rw @ _EX @ rp @ rk)
    ju[:, :, 4] = d @ (rw @ rp @ _EY @ rk)
    ju[:, :, 5] = d @ (r @ _EZ)
    return ju


def _jacobian(p: np.ndarray, ground: np.ndarray, focal_mm: float) -> tuple[np.ndarray, np.ndarray]:
    """Analytic Jacobian (2N, 6) of [ξ_1..ξ_N, η_1..η_N] w.r.t. (X0, Y0, Z0, ω, φ, κ)."""
    rw, rp, rk = rotation_factors(p[3], p[4], p[5])
    r = rw @ rp @ rk
    d = ground - p[:3]
    u = d @ r
    n = len(ground)
    ju = _camera_vector_jacobian(d, rw, rp, rk)
    uz = u[:, 2:3]
    a = np.empty((2 * n, 6))
    a[:n] = -focal_mm * (ju[:, 0, :] / uz - (u[:, 0:1] / uz**2) * ju[:, 2, :])
    a[n:] = -focal_mm * (ju[:, 1, :] / uz - (u[:, 1:2] / uz**2) * ju[:, 2, :])
    return a, u


def _similarity(src: np.ndarray, dst: np.ndarray, reflect: bool) -> tuple[np.ndarray, float]:
    """Least-squares 2D similarity dst ≈ t + S·src; returns (a, b, tx, ty) and RSS."""
    x, y = src[:, 0], src[:, 1]
    one, zero = np.ones_like(x), np.zeros_like(x)
    if reflect:  # X = tx + a x + b y ; Y = ty + b x − a y
        m = np.vstack([np.column_stack([x, y, one, zero]), np.column_stack([-y, x, zero, one])])
    else:  # X = tx + a x − b y ; Y = ty + b x + a y
        m = np.vstack([np.column_stack([x, -y, one, zero]), np.column_stack([y, x, zero, one])])
    rhs = np.concatenate([dst[:, 0], dst[:, 1]])
    sol, *_ = np.linalg.lstsq(m, rhs, rcond=None)
    rss = float(np.sum((m @ sol - rhs) ** 2))
    return sol, rss


def _initial_similarity(img: np.ndarray, ground: np.ndarray, focal_mm: float, pp) -> np.ndarray:
    """Initial (X0, Y0, Z0, 0, 0, κ) from a 2D similarity image ↔ ground XY."""
    src = img - np.asarray(pp, float)
    sol, rss = _similarity(src, ground[:, :2], reflect=False)
    sol_r, rss_r = _similarity(src, ground[:, :2], reflect=True)
    spread2 = float(np.sum((ground[:, :2] - ground[:, :2].mean(axis=0)) ** 2))
    if rss_r < 0.01 * rss and rss > 0.01 * spread2:
        raise GeometryError(
            "The image points are mirrored relative to the ground: the GCP image coordinates "
            "fit the ground only with a reflection, which no camera can produce. The scan is "
            "mirrored relative to the camera's fiducial coordinates — check the fiducial "
            "assignment (which measured mark is which calibrated mark) in the interior orientation."
        )
    a, b, tx, ty = sol
    k = float(np.hypot(a, b))  # metres of ground per mm of image
    kappa = float(np.arctan2(b, a))
    z0 = float(ground[:, 2].mean() + focal_mm * k)
    return np.array([tx, ty, z0, 0.0, 0.0, kappa])


def _initial_dlt(img: np.ndarray, ground: np.ndarray, focal_mm: float, pp) -> np.ndarray | None:
    """Initial values from a direct linear transformation (≥ 6 non-coplanar points)."""
    n = len(ground)
    if n < 6:
        return None
    x = img[:, 0] - pp[0]
    y = img[:, 1] - pp[1]
    # normalize for conditioning
    sg = float(np.sqrt(np.mean(np.sum(ground**2, axis=1)))) or 1.0
    si = float(np.sqrt(np.mean(x**2 + y**2))) or 1.0
    g = np.column_stack([ground / sg, np.ones(n)])
    xs, ys = x / si, y / si
    m = np.zeros((2 * n, 12))
    m[:n, 0:4] = g
    m[:n, 8:12] = -xs[:, None] * g
    m[n:, 4:8] = g
    m[n:, 8:12] = -ys[:, None] * g
    _, s, vt = np.linalg.svd(m)
    if s[-2] < 1e-9 * s[0]:
        return None
    pm = vt[-1].reshape(3, 4)
    pm = np.diag([si, si, 1.0]) @ pm @ np.diag([1 / sg, 1 / sg, 1 / sg, 1.0])
    mm = pm[:, :3]
    if abs(np.linalg.det(mm)) < 1e-300:
        return None
    centre = -np.linalg.solve(mm, pm[:, 3])
    q = np.diag([-1.0 / focal_mm, -1.0 / focal_mm, 1.0]) @ mm  # ∝ Rᵀ
    if np.linalg.det(q) < 0:
        q = -q
    uu, _, vv = np.linalg.svd(q)
    rt = uu @ vv
    omega, phi, kappa = angles_from_rotation(rt.T)
    return np.array([*centre, omega, phi, kappa])


def _statistics(p, img, g, focal_mm, pp):
    """Residuals v (N,2 mm), σ0 (mm), covariance (6,6), externally studentized w (N,) and
    redundancy numbers (2N,); None if the adjustment is singular."""
    n = len(g)
    a, _ = _jacobian(p, g, focal_mm)
    proj, _ = _project(p, g, focal_mm, pp)
    v = proj - img  # computed − measured, mm (N,2)
    redundancy = 2 * n - 6
    uu, sv, vt = np.linalg.svd(a, full_matrices=False)
    if sv[-1] <= 1e-12 * sv[0]:
        return None
    q_xx = (vt.T / sv**2) @ vt
    vv = np.concatenate([v[:, 0], v[:, 1]])
    omega_ss = float(vv @ vv)
    sigma0 = float(np.sqrt(omega_ss / redundancy)) if redundancy > 0 else float("nan")
    cov = sigma0**2 * q_xx if redundancy > 0 else np.full((6, 6), np.nan)
    q_vv = np.eye(2 * n) - uu @ uu.T
    rnum = np.clip(np.diag(q_vv), 0.0, None)
    w = np.full(n, np.nan)
    if redundancy > 2:
        # Externally studentized residuals: remove each point's two observations in turn.
        q11, q22, q12 = rnum[:n], rnum[n:], q_vv[np.arange(n), n + np.arange(n)]
        v1, v2 = vv[:n], vv[n:]
        det = q11 * q22 - q12**2
        with np.errstate(divide="ignore", invalid="ignore"):
            drop = (q22 * v1**2 - 2 * q12 * v1 * v2 + q11 * v2**2) / det
            s2 = np.maximum(omega_ss - drop, 0.0) / (redundancy - 2)
            wi = np.maximum(np.abs(v1) / np.sqrt(s2 * q11), np.abs(v2) / np.sqrt(s2 * q22))
        w = np.where(det > 1e-14, wi, np.nan)
    return v, sigma0, cov, w, rnum


def _data_snooping(w, v, threshold, floor_um) -> np.ndarray:
    """Blunder flag by data snooping: only the point with the largest studentized residual,
    if above `threshold` (and its residual above `floor_um`). One blunder inflates its
    neighbours' residuals, so only the largest is trusted; remove it and re-run to test
    for a further blunder (the classic one-at-a-time procedure)."""
    flags = np.zeros(len(w), bool)
    vlen_um = 1000.0 * np.hypot(v[:, 0], v[:, 1])
    cand = np.where(np.isfinite(w) & (vlen_um > floor_um), w, -np.inf)
    if len(cand) and np.max(cand) > threshold:
        flags[int(np.argmax(cand))] = True
    return flags


# --------------------------------------------------------------------------- solver


def _model(p: np.ndarray, ground: np.ndarray, focal_mm: float, pp):
    """Projection (N,2) mm and analytic Jacobian (2N, 6) at p; None if a point is behind."""
    rw, rp, rk = rotation_factors(p[3], p[4], p[5])
    r = rw @ rp @ rk
    d = ground - p[:3]
    u = d @ r
    uz = u[:, 2]
    if not np.all(uz < 0):
        return None
    n = len(ground)
    ju = _camera_vector_jacobian(d, rw, rp, rk)
    fx = u[:, 0] / uz
    fy = u[:, 1] / uz
    img = np.column_stack([pp[0] - focal_mm * fx, pp[1] - focal_mm * fy])
    a = np.empty((2 * n, 6))
    inv = (-focal_mm / uz)[:, None]
    a[:n] = inv * (ju[:, 0, :] - fx[:, None] * ju[:, 2, :])
    a[n:] = inv * (ju[:, 1, :] - fy[:, None] * ju[:, 2, :])
    return img, a


def _levenberg_marquardt(p0, obs, ground, focal_mm, pp, max_iterations, scale_m):
    """Minimize |obs − f(p)|²; returns (p, iterations, converged).

    Each step solves the column-scaled, damped normal equations of a 6-parameter problem.
    The step's own round-off does not limit the accuracy of the result: the misclosure is
    evaluated exactly each iteration, and iteration stops only when the corrections are
    negligible (1e-9 of the flying height, 1e-11 rad).
    """
    p = np.array(p0, float)
    obs_v = np.concatenate([obs[:, 0], obs[:, 1]])
    m = _model(p, ground, focal_mm, pp)
    if m is None:
        return p, 0, False
    img, a = m
    r = obs_v - np.concatenate([img[:, 0], img[:, 1]])
    cost = float(r @ r)
    lam = 1e-4
    tol_pos = 1e-9 * max(scale_m, 1.0)
    tol_ang = 1e-11
    eye = np.eye(6)
    for it in range(1, max_iterations + 1):
        s = np.sqrt(np.einsum("ij,ij->j", a, a))
        s[s == 0] = 1.0
        a_s = a / s
        n_s = a_s.T @ a_s
        g_s = a_s.T @ r
        while True:
            try:
                ds = np.linalg.solve(n_s + lam * eye, g_s)
            except np.linalg.LinAlgError:
                ds = None
            if ds is None or not np.all(np.isfinite(ds)):
                lam *= 10.0
                if lam > 1e12:
                    return p, it, False
                continue
            dp = ds / s
            small = bool(np.all(np.abs(dp[:3]) < tol_pos) and np.all(np.abs(dp[3:]) < tol_ang))
            if small and lam <= 1e-6:
                # a negligible, practically undamped Gauss–Newton step: converged
                return p + dp, it, True
            q = p + dp
            mq = _model(q, ground, focal_mm, pp)
            if mq is not None:
                rq = obs_v - np.concatenate([mq[0][:, 0], mq[0][:, 1]])
                cq = float(rq @ rq)
            else:
                cq = np.inf
            if cq <= cost * (1 + 1e-12) + 1e-30:
                p, r, cost, a = q, rq, cq, mq[1]
                lam = max(lam / 10.0, 1e-12)
                break
            if small:
                return p, it, True
            lam *= 10.0
            if lam > 1e12:
                return p, it, False
        if small:
            return p, it, True
    return p, max_iterations, False
