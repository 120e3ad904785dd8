"""Space resection of a frame photo from ground control points (method.md §4).

Collinearity exactly as core/exterior.py: R = Rω·Rφ·Rκ, camera vector u = Rᵀ·(X − X0),
ξ = ξ0 − c·u_x/u_z, η = η0 − c·u_y/u_z (ξ, η ideal image coordinates in mm; ground in
metres in a Cartesian-like object frame: a projected CRS with heights, or local ENU).

The solver is Levenberg–Marquardt on the analytic Jacobian, each step solved by a
least-squares factorization (never an explicit inverse of normal equations). Initial
values need nothing from the user: a 2D similarity image ↔ ground XY gives κ, the scale
and X0, Y0; Z0 ≈ mean Z + c/scale; ω = φ = 0. If that start fails and there are ≥ 6
non-coplanar points, a DLT start is tried.

Residuals are *computed minus measured* (projection of the ground point with the
adjusted orientation minus the measured image point), in µm, pixels and metres
(image residual × S, S = (Z0 − mean Z)/c, turned into east/north by R).
`standardized` is the externally studentized residual of the point: the largest
|v| / (σ0,(i)·√r) of its two coordinates, r the redundancy number (diagonal of the
residual cofactor matrix Qvv = I − A(AᵀA)⁻¹Aᵀ) and σ0,(i) the a-posteriori σ0 of the
adjustment without the point. A point with standardized > `blunder_threshold` (and a
residual above `blunder_floor_um`) is flagged as a blunder — only the largest one, because a
blunder inflates its neighbours' residuals: remove it and re-run to test for another. Check points do not take
part in the adjustment; their residuals come from projecting them with the result.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ConvergenceError, GeometryError, InputError
from .exterior import ExteriorOrientation, angles_from_rotation, rotation_matrix

_EX = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
_EY = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
_EZ = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])


@dataclass
class GroundControlPoint:
    """A GCP: measured GDAL pixel (col, row) and ground (x, y, z) in metres.

    `enabled=False` points are ignored; `check=True` points are left out of the
    adjustment and reported as check points. `z_source` says where z came from
    ("manual", "dem", ...).
    """

    id: str
    col: float
    row: float
    x: float
    y: float
    z: float
    enabled: bool = True
    check: bool = False
    z_source: str = "manual"


@dataclass
class PointResidual:
    """Residual of one GCP or check point (computed − measured)."""

    id: str
    dxi_um: float
    deta_um: float
    dcol_px: float
    drow_px: float
    dx_m: float
    dy_m: float
    standardized: float = float("nan")
    redundancy: float = float("nan")
    blunder: bool = False
    check: bool = False

    @property
    def length_um(self) -> float:
        return float(np.hypot(self.dxi_um, self.deta_um))

    @property
    def length_px(self) -> float:
        return float(np.hypot(self.dcol_px, self.drow_px))

    @property
    def length_m(self) -> float:
        return float(np.hypot(self.dx_m, self.dy_m))


def _rms(values: np.ndarray) -> float:
    """RMS of 2D residual vector lengths; NaN for an empty set."""
    values = np.asarray(values, float).reshape(-1, 2)
    if len(values) == 0:
        return float("nan")
    return float(np.sqrt(np.mean(np.sum(values**2, axis=1))))


@dataclass
class ResectionResult:
    """Exterior orientation and its accuracy.

    `std` and `covariance` are in metres and radians, order (X0, Y0, Z0, ω, φ, κ).
    `scale` is the image scale number S (1:S), metres of ground per metre of image.
    """

    exterior: ExteriorOrientation
    converged: bool
    iterations: int
    sigma0_um: float
    std: np.ndarray
    covariance: np.ndarray
    residuals: list[PointResidual]
    checks: list[PointResidual]
    scale: float
    redundancy: int
    focal_mm: float
    principal_point_mm: tuple[float, float]
    initial: ExteriorOrientation | None = None
    initial_method: str = "similarity"
    frame: Any = None
    photo: Any = None
    centre_crs: np.ndarray | None = None
    extra: dict = field(default_factory=dict)

    @property
    def rotation(self) -> np.ndarray:
        return self.exterior.rotation

    @property
    def std_deg(self) -> np.ndarray:
        """Standard deviations with the angles in degrees: (m, m, m, °, °, °)."""
        s = np.array(self.std, float).copy()
        s[3:] = np.degrees(s[3:])
        return s

    @property
    def rms_um(self) -> float:
        return _rms([(r.dxi_um, r.deta_um) for r in self.residuals])

    @property
    def rms_px(self) -> float:
        return _rms([(r.dcol_px, r.drow_px) for r in self.residuals])

    @property
    def rms_m(self) -> float:
        return _rms([(r.dx_m, r.dy_m) for r in self.residuals])

    @property
    def check_rms_um(self) -> float:
        return _rms([(r.dxi_um, r.deta_um) for r in self.checks])

    @property
    def check_rms_px(self) -> float:
        return _rms([(r.dcol_px, r.drow_px) for r in self.checks])

    @property
    def check_rms_m(self) -> float:
        return _rms([(r.dx_m, r.dy_m) for r in self.checks])

    @property
    def blunders(self) -> list[str]:
        return [r.id for r in self.residuals if r.blunder]

    def residual(self, point_id: str) -> PointResidual:
        for r in self.residuals + self.checks:
            if r.id == point_id:
                return r
        raise KeyError(point_id)

    def report(self) -> str:
        """A short plain-text orientation report with units."""
        eo = self.exterior
        om, ph, ka = eo.angles_deg()
        s = self.std_deg
        lines = [
            f"Space resection: converged={self.converged} after {self.iterations} iterations "
            f"(start: {self.initial_method})",
            f"  X0 = {eo.x0:.3f} m ± {s[0]:.3f} m",
            f"  Y0 = {eo.y0:.3f} m ± {s[1]:.3f} m",
            f"  Z0 = {eo.z0:.3f} m ± {s[2]:.3f} m",
            f"  omega = {om:.5f}° ± {s[3]:.5f}°",
            f"  phi   = {ph:.5f}° ± {s[4]:.5f}°",
            f"  kappa = {ka:.5f}° ± {s[5]:.5f}°",
            f"  sigma0 = {self.sigma0_um:.2f} µm, redundancy = {self.redundancy}, "
            f"image scale 1:{self.scale:.0f}",
            f"  RMS = {self.rms_um:.2f} µm = {self.rms_px:.3f} px = {self.rms_m:.3f} m",
        ]
        for r in self.residuals:
            flag = "  BLUNDER" if r.blunder else ""
            lines.append(
                f"  {r.id}: {r.dxi_um:8.2f} {r.deta_um:8.2f} µm  {r.dcol_px:7.3f} {r.drow_px:7.3f} px"
                f"  {r.dx_m:7.3f} {r.dy_m:7.3f} m  w = {r.standardized:.2f}{flag}"
            )
        if self.checks:
            lines.append(
                f"  check points: RMS = {self.check_rms_um:.2f} µm = {self.check_rms_px:.3f} px "
                f"= {self.check_rms_m:.3f} m"
            )
            for r in self.checks:
                lines.append(
                    f"  {r.id} (check): {r.dxi_um:8.2f} {r.deta_um:8.2f} µm  "
                    f"{r.dcol_px:7.3f} {r.drow_px:7.3f} px  {r.dx_m:7.3f} {r.dy_m:7.3f} m"
                )
        return "\n".join(lines)


# --------------------------------------------------------------------------- model


def _rotations(omega: float, phi: float, kappa: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rω, Rφ, Rκ of core/exterior.rotation_matrix (R = Rω·Rφ·Rκ), built cheaply."""
    co, so = math.cos(omega), math.sin(omega)
    cp, sp = math.cos(phi), math.sin(phi)
    ck, sk = math.cos(kappa), math.sin(kappa)
    rw = np.array([[1.0, 0.0, 0.0], [0.0, co, -so], [0.0, so, co]])
    rp = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rk = np.array([[ck, -sk, 0.0], [sk, ck, 0.0], [0.0, 0.0, 1.0]])
    return rw, rp, rk


def _project(p: np.ndarray, ground: np.ndarray, focal_mm: float, pp) -> tuple[np.ndarray, np.ndarray]:
    """Ideal image coordinates (N,2) mm and camera vectors u (N,3) for parameters p."""
    rw, rp, rk = _rotations(p[3], p[4], p[5])
    u = (ground - p[:3]) @ (rw @ rp @ rk)
    with np.errstate(divide="ignore", invalid="ignore"):
        img = np.column_stack([pp[0] - focal_mm * u[:, 0] / u[:, 2], pp[1] - focal_mm * u[:, 1] / u[:, 2]])
    return img, u


def _jacobian(p: np.ndarray, ground: np.ndarray, focal_mm: float) -> tuple[np.ndarray, np.ndarray]:
    """Analytic Jacobian (2N, 6) of [ξ_1..ξ_N, η_1..η_N] w.r.t. (X0, Y0, Z0, ω, φ, κ)."""
    rw, rp, rk = _rotations(p[3], p[4], p[5])
    r = rw @ rp @ rk
    d = ground - p[:3]
    u = d @ r
    n = len(ground)
    ju = np.empty((n, 3, 6))
    ju[:, :, :3] = -r.T
    ju[:, :, 3] = d @ (rw @ _EX @ rp @ rk)
    ju[:, :, 4] = d @ (rw @ rp @ _EY @ rk)
    ju[:, :, 5] = d @ (r @ _EZ)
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


# --------------------------------------------------------------------------- checks


def _validate(img: np.ndarray, ground: np.ndarray, ids: list[str], focal_mm: float, pp) -> None:
    if not np.isfinite(focal_mm) or focal_mm <= 0:
        raise InputError(f"The focal length must be a positive number of millimetres, got {focal_mm!r}.")
    if not np.all(np.isfinite(pp)):
        raise InputError(
            "The principal point contains NaN or infinity; enter it from the calibration report."
        )
    finite = np.all(np.isfinite(img), axis=1) & np.all(np.isfinite(ground), axis=1)
    bad = [ids[i] for i in np.flatnonzero(~finite)]
    if bad:
        raise InputError(
            f"GCP(s) {', '.join(bad)} have NaN or infinite image or ground coordinates; fix or disable them."
        )
    if len(set(ids)) != len(ids):
        dup = sorted({i for i in ids if ids.count(i) > 1})
        raise InputError(f"GCP ids must be unique; repeated: {', '.join(dup)}. Rename the points.")


def _check_geometry(img: np.ndarray, ground: np.ndarray, ids: list[str]) -> None:
    n = len(ground)
    if n < 3:
        raise InputError(
            f"Space resection needs at least 3 GCPs (4 or more for any redundancy); got {n} "
            "adjustment point(s). Add GCPs or un-mark check points."
        )
    gspan = float(np.max(np.ptp(ground, axis=0))) or 1.0
    ispan = float(np.max(np.ptp(img, axis=0))) or 1.0
    for pts, span, what, fix in (
        (ground, gspan, "the same ground coordinates", "correct one of them"),
        (img, ispan, "the same image position", "re-measure one of them"),
    ):
        close = np.max(np.abs(pts[:, None, :] - pts[None, :, :]), axis=2) <= 1e-9 * span
        close[np.tril_indices(n)] = False
        if np.any(close):
            i, j = np.argwhere(close)[0]
            raise GeometryError(f"GCPs {ids[i]} and {ids[j]} have {what}; remove the duplicate or {fix}.")
    for pts, what in ((ground[:, :2], "ground (X, Y)"), (img, "image")):
        c = pts - pts.mean(axis=0)
        s = np.linalg.svd(c, compute_uv=False)
        if s[-1] <= 1e-6 * s[0]:
            raise GeometryError(
                f"The GCPs are collinear in {what}: they cannot determine the orientation. "
                "Add GCPs away from the line, spread over the whole photo."
            )


# --------------------------------------------------------------------------- solver


def _model(p: np.ndarray, ground: np.ndarray, focal_mm: float, pp):
    """Projection (N,2) mm and analytic Jacobian (2N, 6) at p; None if a point is behind."""
    rw, rp, rk = _rotations(p[3], p[4], p[5])
    r = rw @ rp @ rk
    d = ground - p[:3]
    u = d @ r
    uz = u[:, 2]
    if not np.all(uz < 0):
        return None
    n = len(ground)
    ju = np.empty((n, 3, 6))
    ju[:, :, :3] = -r.T
    ju[:, :, 3] = d @ (rw @ _EX @ rp @ rk)
    ju[:, :, 4] = d @ (rw @ rp @ _EY @ rk)
    ju[:, :, 5] = d @ (r @ _EZ)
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


def resect(
    image_mm,
    ground,
    focal_mm: float,
    principal_point_mm=(0.0, 0.0),
    ids=None,
    check=None,
    pixel_size_um: float | None = None,
    initial: ExteriorOrientation | None = None,
    blunder_threshold: float = 3.0,
    max_iterations: int = 50,
    blunder_floor_um: float = 0.1,
) -> ResectionResult:
    """Space resection from ideal image coordinates (N,2) mm and ground (N,3) m.

    `check` is a boolean mask of check points (excluded from the adjustment).
    `pixel_size_um` converts image residuals to pixels (along the image axes); without
    it the pixel residuals are NaN (resect_photo fills them through the interior
    orientation). Raises InputError, GeometryError or ConvergenceError.
    """
    img_all = np.asarray(image_mm, float).reshape(-1, 2) if np.size(image_mm) else np.zeros((0, 2))
    gnd_all = np.asarray(ground, float).reshape(-1, 3) if np.size(ground) else np.zeros((0, 3))
    if len(img_all) != len(gnd_all):
        raise InputError(
            f"{len(img_all)} image points but {len(gnd_all)} ground points; give one of each per GCP."
        )
    n_all = len(img_all)
    ids = [str(i) for i in (ids if ids is not None else range(1, n_all + 1))]
    if len(ids) != n_all:
        raise InputError(f"{len(ids)} ids for {n_all} points; give one id per GCP.")
    chk = np.zeros(n_all, bool) if check is None else np.asarray(check, bool).reshape(-1)
    if len(chk) != n_all:
        raise InputError(f"The check-point mask has {len(chk)} entries for {n_all} points.")
    pp = (float(principal_point_mm[0]), float(principal_point_mm[1]))
    focal_mm = float(focal_mm)
    _validate(img_all, gnd_all, ids, focal_mm, pp)

    adj = ~chk
    img = img_all[adj]
    gnd = gnd_all[adj]
    adj_ids = [ids[i] for i in np.flatnonzero(adj)]
    _check_geometry(img, gnd, adj_ids)

    # Work in ground coordinates centred on the GCPs (conditioning).
    origin = gnd.mean(axis=0)
    g = gnd - origin
    n = len(g)

    starts: list[tuple[str, np.ndarray]] = []
    if initial is not None:
        p_init = initial.as_array() - np.r_[origin, 0, 0, 0]
        starts.append(("user", p_init))
    starts.append(("similarity", _initial_similarity(img, g, focal_mm, pp)))
    height = float(starts[-1][1][2] - g[:, 2].mean())

    p = None
    converged = False
    iterations = 0
    method = ""
    first_start = None
    for name, p0 in starts + [("dlt", None)]:
        if name == "dlt":
            p0 = _initial_dlt(img, g, focal_mm, pp)
            if p0 is None:
                continue
        if first_start is None:
            first_start = p0
        p, it, ok = _levenberg_marquardt(p0, img, g, focal_mm, pp, max_iterations, height)
        iterations += it
        if ok:
            converged, method = True, name
            break
    if not converged:
        raise ConvergenceError(
            f"Space resection did not converge in {max_iterations} iterations from automatic initial "
            "values. Check the GCPs for gross errors (wrong id, wrong image position), the focal "
            "length and the interior orientation, or give approximate initial values."
        )

    # Statistics.
    st = _statistics(p, img, g, focal_mm, pp)
    if st is None:
        raise GeometryError(
            "The GCP configuration does not determine all six orientation parameters "
            "(singular adjustment). Add GCPs spread over the photo."
        )
    v, sigma0, cov, w, rnum = st
    redundancy = 2 * n - 6
    std = np.sqrt(np.diag(cov))
    flagged = _data_snooping(w, v, blunder_threshold, blunder_floor_um)
    r_mat = rotation_matrix(p[3], p[4], p[5])
    scale = float((p[2] - g[:, 2].mean()) / focal_mm)  # metres per mm
    exterior = ExteriorOrientation.from_array(p + np.r_[origin, 0, 0, 0])

    def residual_rows(vmm, idlist, wvals, rvals, is_check, flags):
        k_n = len(idlist)
        um = vmm * 1000.0
        # image residual × S, turned into east/north by R (length exactly |v|·S)
        gv = (np.column_stack([vmm, np.zeros(k_n)]) @ r_mat.T)[:, :2]
        gl = np.hypot(gv[:, 0], gv[:, 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            gv = np.where(gl[:, None] > 0, gv * (scale * np.hypot(vmm[:, 0], vmm[:, 1]) / gl)[:, None], 0.0)
        px = um / pixel_size_um if pixel_size_um else np.full_like(um, np.nan)
        wv = np.full(k_n, np.nan) if wvals is None else wvals
        rv = np.full(k_n, np.nan) if rvals is None else rvals
        return [
            PointResidual(
                id=pid,
                dxi_um=float(um[k, 0]),
                deta_um=float(um[k, 1]),
                dcol_px=float(px[k, 0]),
                drow_px=float(px[k, 1]),
                dx_m=float(gv[k, 0]),
                dy_m=float(gv[k, 1]),
                standardized=float(wv[k]),
                redundancy=float(rv[k]),
                blunder=bool(flags[k]),
                check=is_check,
            )
            for k, pid in enumerate(idlist)
        ]

    rmin = np.minimum(rnum[:n], rnum[n:])
    residuals = residual_rows(v, adj_ids, w, rmin, False, flagged)
    checks: list[PointResidual] = []
    if np.any(chk):
        cimg, cu = _project(p, gnd_all[chk] - origin, focal_mm, pp)
        if not np.all(cu[:, 2] < 0):
            raise GeometryError("A check point lies behind the camera; check its coordinates.")
        checks = residual_rows(
            cimg - img_all[chk],
            [ids[i] for i in np.flatnonzero(chk)],
            None,
            None,
            True,
            np.zeros(int(chk.sum()), bool),
        )

    init_arr = first_start + np.r_[origin, 0, 0, 0] if first_start is not None else None
    return ResectionResult(
        exterior=exterior,
        converged=True,
        iterations=iterations,
        sigma0_um=sigma0 * 1000.0,
        std=std,
        covariance=cov,
        residuals=residuals,
        checks=checks,
        scale=scale * 1000.0,
        redundancy=redundancy,
        focal_mm=focal_mm,
        principal_point_mm=pp,
        initial=ExteriorOrientation.from_array(init_arr) if init_arr is not None else None,
        initial_method=method,
    )


def resect_photo(
    camera,
    interior,
    gcps: list[GroundControlPoint],
    frame=None,
    crs=None,
    width: int = 0,
    height: int = 0,
    use_distortion: bool = True,
    initial: ExteriorOrientation | None = None,
    blunder_threshold: float = 3.0,
    max_iterations: int = 50,
    refraction: bool = False,
) -> ResectionResult:
    """Space resection of a scanned photo from GCPs measured in pixels.

    Measured (col, row) → image mm (interior.pixel_to_image) → ideal (camera.undistort,
    if `use_distortion` and the camera has distortion). Ground coordinates are used as
    they are when `frame` is None; otherwise they are in `crs` and are converted with
    `frame.from_crs` (a core.geodesy GroundFrame). `frame="enu"` builds a
    `LocalEnuFrame` at the GCPs' centroid (the rigorous option for large footprints).
    Disabled GCPs are ignored; check points are reported in `result.checks`.
    Pixel residuals are rigorous: projected pixel (distortion and IO applied) − measured.
    `result.photo` is the oriented `FramePhoto` (exterior in the frame),
    `result.frame` the frame and `result.centre_crs` the projection centre in `crs`.

    `refraction=True` models atmospheric refraction (core/refraction.py, standard
    atmosphere, K from the camera's height and the mean GCP height, both as given in
    `crs`): the ideal image coordinates are corrected for refraction before the
    collinearity, with the rotation of the current solution, and the resection is repeated
    until the corrections no longer change (< 1e-9 mm); `result.photo.refraction` holds it.
    """
    from .camera import FramePhoto
    from .refraction import AtmosphericRefraction

    pts = [g for g in gcps if g.enabled]
    if len(pts) == 0:
        raise InputError("No enabled GCPs: space resection needs at least 3. Enable or add GCPs.")
    try:
        ids = [str(g.id) for g in pts]
        pix = np.array([[g.col, g.row] for g in pts], float)
        xyz = np.array([[g.x, g.y, g.z] for g in pts], float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"GCP coordinates must be numbers: {exc}") from exc
    chk = np.array([bool(g.check) for g in pts])
    finite = np.all(np.isfinite(pix), axis=1) & np.all(np.isfinite(xyz), axis=1)
    bad = [ids[i] for i in np.flatnonzero(~finite)]
    if bad:
        raise InputError(
            f"GCP(s) {', '.join(bad)} have NaN or infinite pixel or ground coordinates; fix or disable them."
        )

    if isinstance(frame, str):
        if frame.lower() != "enu":
            raise InputError(f"Unknown ground frame {frame!r}; use None, 'enu' or a GroundFrame object.")
        if crs is None:
            raise InputError("The local ENU frame needs the CRS of the GCP coordinates; give crs=…")
        from ..geodesy import LocalEnuFrame

        frame = LocalEnuFrame.centred_on(xyz[:, 0], xyz[:, 1], xyz[:, 2], crs)
    if frame is not None:
        if crs is None:
            raise InputError("A ground frame needs the CRS of the GCP coordinates; give crs=…")
        gx, gy, gz = frame.from_crs(xyz[:, 0], xyz[:, 1], xyz[:, 2], crs)
        ground = np.column_stack([gx, gy, gz])
        if not np.all(np.isfinite(ground)):
            raise InputError("Some GCPs cannot be transformed into the ground frame; check the CRS.")
    else:
        ground = xyz

    probe = FramePhoto(camera, interior, ExteriorOrientation(0, 0, 0, 0, 0, 0), width, height, use_distortion)
    xi, eta = probe.pixel_to_ideal(pix[:, 0], pix[:, 1])
    result = resect(
        np.column_stack([xi, eta]),
        ground,
        camera.focal_mm,
        camera.principal_point_mm,
        ids=ids,
        check=chk,
        pixel_size_um=getattr(interior, "pixel_size_um", None),
        initial=initial,
        blunder_threshold=blunder_threshold,
        max_iterations=max_iterations,
    )
    refr = None
    if refraction:
        first = result
        terrain_h = float(np.mean(xyz[~chk, 2]))
        previous = np.column_stack([xi, eta])
        for _ in range(10):
            refr = AtmosphericRefraction.standard(_centre_height(result, frame, crs), terrain_h)
            trial = FramePhoto(camera, interior, result.exterior, width, height, use_distortion, refr)
            corrected = np.column_stack(trial.refraction_corrected_ideal(xi, eta))
            result = resect(
                corrected,
                ground,
                camera.focal_mm,
                camera.principal_point_mm,
                ids=ids,
                check=chk,
                pixel_size_um=getattr(interior, "pixel_size_um", None),
                initial=result.exterior,
                blunder_threshold=blunder_threshold,
                max_iterations=max_iterations,
            )
            change = float(np.max(np.abs(corrected - previous)))
            previous = corrected
            if change < 1e-9:
                break
        refr = AtmosphericRefraction.standard(_centre_height(result, frame, crs), terrain_h)
        result.initial, result.initial_method = first.initial, first.initial_method
    photo = FramePhoto(camera, interior, result.exterior, width, height, use_distortion, refr)
    col, row = photo.ground_to_pixel(ground[:, 0], ground[:, 1], ground[:, 2])
    by_id = {pid: k for k, pid in enumerate(ids)}
    for r in result.residuals + result.checks:
        k = by_id[r.id]
        r.dcol_px = float(col[k] - pix[k, 0])
        r.drow_px = float(row[k] - pix[k, 1])
    result.photo = photo
    result.frame = frame
    c = result.exterior.centre
    if frame is not None:
        result.centre_crs = np.array(
            [float(np.ravel(v)[0]) for v in frame.to_crs([c[0]], [c[1]], [c[2]], crs)]
        )
    else:
        result.centre_crs = c
    return result


def _centre_height(result: ResectionResult, frame, crs) -> float:
    """The projection centre's height (m) in the heights of the GCPs (the frame's z when no frame)."""
    c = result.exterior.centre
    if frame is None:
        return float(c[2])
    return float(np.ravel(frame.to_crs([c[0]], [c[1]], [c[2]], crs)[2])[0])
