"""RPC generation from a rigorous sensor model or from GCPs (method.md §5).

* `fit_rpc_terrain_independent` — the default: a 3D virtual grid through any
  `core.sensor.SensorModel`, normalized to [−1, 1], line and samp fitted separately by
  linear least squares (SVD) on ``N − line·D' = line`` with 1/D reweighting (Tao & Hu,
  `solve_rational`), optional Tikhonov regularization, orders 1/2/3; then (default) a
  Levenberg–Marquardt refinement of the TRUE residuals ``line − N/D`` (`refine_rational`,
  analytic Jacobian, denominator kept away from zero), kept only when the check grid
  confirms the gain.
* `fit_rpc_closed_form` — the published closed form (method.md §5a), first order,
  kept for reproducibility; its error is reported, it is not meant for production.
* `fit_rpc_from_gcps` — terrain-dependent fit to GCPs only, for images without a
  camera model; warns about point count and overfitting.

Every fitter returns an `RpcFit`: the `RpcModel` plus its fidelity (RMS and max error
in pixels against the rigorous model or the check points).  The fidelity check grid
is independent of the fit grid: offset half a step and extending ≥ 5 % past the image
edges and the height range.

What a 3rd-order RPC can reproduce (bench/rpc_fit.py --sweep; archive photo 152 mm,
240 mm scan at 20 µm, 1:20 000, EOV, errors inside the image and height range, corners
included, refined):

* no distortion: 1.4e-8 px; a ±7 µm cubic-form curve (Δr = k1·r + k2·r³): 2.4e-5 px —
  the linearized fit is already exact, the refinement is not run;
* radial curves with an r⁵ term: the error grows with the size of that term,
  T5 = |k3|·(150 mm)⁵, about 0.006–0.007 px per µm of T5 at 20 µm pixels (linearized:
  up to 0.0094) — the bar 0.01 px is met for T5 ≲ 1.5 µm (measured: ±7 µm curves
  t − 1.1 t³ + 0.075 t⁵, T5 = 1.4 µm: 0.0084 px; t − 1.05 t³ + 0.05 t⁵, T5 = 0.9 µm: 0.0052 px), not above it
  (t − 1.15 t³ + 0.1 t⁵, T5 = 1.9 µm: 0.0110 px; the RC-10-like t − 1.9 t³ + 0.6 t⁵ of
  tests/synthetic.py: ±3 µm 0.044 px, ±5 µm 0.071 px, ±7 µm 0.094–0.095 px (linearized
  0.13), ±10 µm 0.132 px; only ±0.5 µm of that shape meets the bar).  The error is in image µm, so in
  pixels it halves at 40 µm (±7 µm: 0.048 px); core.scene's camera (±4 µm, T5 = 13 µm):
  0.016 px at 100 µm (linearized 0.022), 0.079 px at 20 µm.
* Why: RPC00B is cubic/cubic in (lon, lat, h).  A division-type (Padé) distortion
  x·(1 + a r²)/(1 + b r²) composed with the projective camera is cubic/cubic too, so a
  rational fit follows r³ and r⁵ better than any polynomial, but (i) even the best
  (minimax) cubic/cubic in the image plane leaves ≈ 0.018 px over the full 240 mm scan
  (0.012 px over the 230 mm film) for the ±7 µm t − 1.9 t³ + 0.6 t⁵ curve, whose
  extrapolation to the scan corners (r = 170 mm) is steep; (ii) the camera is projective
  in the sensor's Cartesian frame (EOV metres), not in lon/lat: the map projection's
  curvature costs another factor 2–4 (the same fit in a frame linear in lon/lat reaches
  0.023 px with margin 0.05).  Starting the refinement from several Padé-structured
  denominators D·(D² + β(Ns² + Nl²)), β ∈ [−0.6, 1.5], ends in the same optimum as the
  linearized start; weighting the edge or the margin trades the inside for the margin, and
  an L4 / Lawson-type reweighting toward minimax gains < 2 % inside (0.093 px) for up to
  40 % more error just outside the image — not adopted.
  A smaller fit margin (``margin=0.05``) lowers the inside max to 0.059 px (±7 µm) but
  doubles the error just outside the image.
* Fit time: the refinement adds ≈ 6 LM iterations per coordinate (one QR of a 4 000 × 40
  matrix each; bench: 3rd-order r⁵ fit ≈ 0.25–0.3 s linearized, ≈ 0.45–0.6 s refined on
  the shared, loaded 2-core machine — above the 0.2 s target, which the linearized
  distortion-free and cubic-curve fits meet); it is skipped when the linearized fit is
  exact to 0.001 px, so those fits cost what they did.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import solve_triangular

from .._blas import blas_single_threaded
from ..errors import RpcError
from .model import RpcModel, n_terms, pixel_to_rpc_image, rpc_terms

__all__ = [
    "RpcFit",
    "RpcFitWarning",
    "check_grid_error",
    "fit_rpc_closed_form",
    "fit_rpc_from_gcps",
    "fit_rpc_terrain_independent",
    "refine_rational",
    "solve_rational",
]

_CHECK_EXTENSION = 0.05  # the check grid extends 5 % past the image edges and heights
_N_UNKNOWNS = {1: 7, 2: 19, 3: 39}
_GUARD_MIN_DEN = 0.2
_GUARD_LAMBDA = 1e-6


class RpcFitWarning(UserWarning):
    """An RPC fit is poorly determined (too few points, overfitting risk, near-zero D)."""


@dataclass
class RpcFit:
    """An RPC and how well it reproduces its source.

    ``rms_px``/``max_px``: error (Euclidean, pixels) on the independent check grid, or
    at the check points for a GCP fit (NaN when there are none).  ``fit_rms_px``: at the
    fit points.  ``min_denominator``: smallest |LINE_DEN|, |SAMP_DEN| on the check grid
    (normalized; near 0 means a pole of the rational function, i.e. artefacts).
    ``refined``: the nonlinear refinement of the true residuals was kept (terrain-independent
    fit); ``linear_rms_px``/``linear_max_px``: the linearized solution's check-grid error
    before it; ``refine_iterations``: Levenberg–Marquardt iterations (max of line, samp).
    ``regularization``: the Tikhonov λ of the (linearized) solution kept — the caller's, or
    the artefact guard's 1e-6 when its refit was kept (the refinement, if ``refined``,
    starts from that solution); ``guard_triggered``: the unregularized fit came within 0.2
    of a pole on the check grid, so the artefact guard refitted with λ = 1e-6 (kept if
    ``regularization`` is that λ; terrain-independent fit).
    """

    rpc: RpcModel
    method: str
    order: int
    rms_px: float
    max_px: float
    rms_col_px: float = math.nan
    rms_row_px: float = math.nan
    fit_rms_px: float = math.nan
    fit_max_px: float = math.nan
    n_fit: int = 0
    n_check: int = 0
    iterations: int = 0
    min_denominator: float = math.nan
    gsd_m: float = math.nan
    seconds: float = 0.0
    leave_one_out_rms_px: float = math.nan
    warnings: list = field(default_factory=list)
    refined: bool = False
    refine_iterations: int = 0
    linear_rms_px: float = math.nan
    linear_max_px: float = math.nan
    regularization: float = 0.0
    guard_triggered: bool = False

    def summary(self) -> str:
        return (
            f"{self.method} RPC, order {self.order}: check RMS {self.rms_px:.6f} px, "
            f"max {self.max_px:.6f} px over {self.n_check} points; fit RMS {self.fit_rms_px:.6f} px "
            f"over {self.n_fit} points"
        )


# ----------------------------------------------------------------------------------------
# input checks


def _check_converged(orientation) -> None:
    if orientation is None:
        return
    ok = getattr(orientation, "converged", orientation)
    if not bool(ok):
        raise RpcError(
            "The orientation has not converged, so RPCs from it would be meaningless: "
            "check the GCPs and fiducials (blunders, wrong IDs) and rerun the resection."
        )


def _check_height_range(height_range) -> tuple[float, float]:
    try:
        vals = [float(v) for v in np.asarray(height_range, float).ravel()]
    except (TypeError, ValueError) as exc:
        raise RpcError(f"Height range {height_range!r} is not a pair of numbers (m).") from exc
    if len(vals) == 0:
        raise RpcError("The height range is empty: give the lowest and highest terrain height (m).")
    if not all(np.isfinite(vals)):
        raise RpcError(
            "The height range contains NaN or infinite heights: check the DEM's nodata value "
            "or the GCP heights."
        )
    hmin, hmax = min(vals), max(vals)
    if len(vals) == 2 and vals[0] > vals[1]:
        raise RpcError(
            f"The height range is empty (minimum {vals[0]} m > maximum {vals[1]} m): "
            "give (lowest, highest) terrain height."
        )
    return hmin, hmax


def _check_footprint(lon: np.ndarray, lat: np.ndarray) -> None:
    if not (np.all(np.isfinite(lon)) and np.all(np.isfinite(lat))):
        raise RpcError(
            "The image footprint could not be computed: the sensor model gives no ground point "
            "for some image corners or edges (rays that miss the terrain, or — for a push-broom "
            "model — image times outside the ephemeris/attitude coverage). Check the sensor "
            "orientation (exterior orientation or orbit data) and the height range."
        )
    if np.max(np.abs(lat)) > 89.0:
        raise RpcError(
            f"The footprint reaches latitude {np.max(np.abs(lat)):.3f}°, at a pole: RPCs in "
            "longitude/latitude are singular there. Not supported."
        )
    if np.ptp(lon) > 180.0 or (np.any(lon > 179.0) and np.any(lon < -179.0)):
        raise RpcError(
            "The footprint crosses the antimeridian (±180° longitude): GDAL's RPC longitudes "
            "cannot wrap. Not supported; crop the scan so the footprint stays on one side."
        )


# ----------------------------------------------------------------------------------------
# least squares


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


_solve_rational = solve_rational  # the old private name (core/rpc_reverse.py imports it)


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


_REFINE_MAX_POINTS = 4000
_REFINE_MAX_GROWTH = 1.25  # refined check max may exceed the linear one by this factor
_REFINE_ABOVE_PX = 1e-3  # a tenth of the 0.01 px bar: below it (fit max) the linearized fit is kept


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


# ----------------------------------------------------------------------------------------
# grids


def _axis(n: int, lo: float, hi: float) -> np.ndarray:
    return np.linspace(lo, hi, max(int(n), 2))


def _check_axis(fit_axis: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Fit-grid positions shifted half a step, clipped to [lo, hi], plus lo and hi."""
    step = fit_axis[1] - fit_axis[0]
    mid = np.arange(fit_axis[0] - 0.5 * step, fit_axis[-1] + step, step)
    mid = mid[(mid > lo) & (mid < hi)]
    return np.unique(np.concatenate([[lo], mid, [hi]]))


def _image_side_points(sensor, cols, rows, heights, with_mask: bool = False):
    C, R, Hh = np.meshgrid(cols, rows, heights, indexing="ij")
    C, R, Hh = C.ravel(), R.ravel(), Hh.ravel()
    lon, lat = sensor.pixel_to_ground(C, R, Hh)
    lon = np.asarray(lon, float)
    lat = np.asarray(lat, float)
    ok = np.isfinite(lon) & np.isfinite(lat)
    if with_mask:
        return lon[ok], lat[ok], Hh[ok], ok
    return lon[ok], lat[ok], Hh[ok]


def _subgrid_mask(n0: int, n1: int, n2: int, max_points: int) -> np.ndarray:
    """Flat (ij-ordered) mask of ≤ max_points nodes of an n0 × n1 × n2 grid: every k-th node
    in flat order, so that every plan position keeps some height layers (staggered).
    (Adding the plan edges at the extreme layers was tried: it trades the error inside the
    image for the error in the margin — 0.094 → 0.11 px inside on the r⁵ case.)"""
    n = n0 * n1 * n2
    k = max(1, int(math.ceil(n / max_points)))
    return np.arange(n) % k == 0


def _edge_pixels(width: float, height: float, margin: float, n: int = 9):
    t = np.linspace(0.0, 1.0, n)
    c0, c1 = -margin * width, (1 + margin) * width
    r0, r1 = -margin * height, (1 + margin) * height
    cols = np.concatenate([c0 + t * (c1 - c0), np.full(n, c1), c1 - t * (c1 - c0), np.full(n, c0)])
    rows = np.concatenate([np.full(n, r0), r0 + t * (r1 - r0), np.full(n, r1), r1 - t * (r1 - r0)])
    return cols, rows


def _footprint(sensor, width, height, margin, h_lo, h_hi):
    cols, rows = _edge_pixels(width, height, margin)
    lons, lats = [], []
    for hh in (h_lo, h_hi):
        lo, la = sensor.pixel_to_ground(cols, rows, np.full(cols.shape, hh))
        lons.append(np.asarray(lo, float))
        lats.append(np.asarray(la, float))
    lon = np.concatenate(lons)
    lat = np.concatenate(lats)
    _check_footprint(lon, lat)
    return lon, lat


def _gsd_m(sensor, width, height, h) -> float:
    c = np.array([0.5 * width, 0.5 * width + 1.0, 0.5 * width])
    r = np.array([0.5 * height, 0.5 * height, 0.5 * height + 1.0])
    lon, lat = sensor.pixel_to_ground(c, r, np.full(3, h))
    lon = np.asarray(lon, float)
    lat = np.asarray(lat, float)
    m_lat = 111_132.95
    m_lon = m_lat * math.cos(math.radians(float(lat[0])))
    dx = np.hypot((lon[1:] - lon[0]) * m_lon, (lat[1:] - lat[0]) * m_lat)
    return float(np.mean(dx))


def _check_points(sensor, height_range, grid=(40, 40, 10), extension=_CHECK_EXTENSION, offset_half_step=True):
    """The check grid's ground points and their rigorous pixels (see `check_grid_error`)."""
    hmin, hmax = _check_height_range(height_range)
    w, hgt = float(sensor.width), float(sensor.height)
    ext_h = extension * max(hmax - hmin, 100.0)
    lo_c, hi_c = -extension * w, (1 + extension) * w
    lo_r, hi_r = -extension * hgt, (1 + extension) * hgt
    lo_h, hi_h = hmin - ext_h, hmax + ext_h
    cols = _axis(grid[0], lo_c, hi_c)
    rows = _axis(grid[1], lo_r, hi_r)
    hs = _axis(grid[2], lo_h, hi_h)
    if offset_half_step:
        cols, rows, hs = (
            _check_axis(cols, lo_c, hi_c),
            _check_axis(rows, lo_r, hi_r),
            _check_axis(hs, lo_h, hi_h),
        )
    lon, lat, h = _image_side_points(sensor, cols, rows, hs)
    col, row = sensor.ground_to_pixel(lon, lat, h)
    return lon, lat, h, np.asarray(col, float), np.asarray(row, float)


def _check_stats(rpc: RpcModel, pts, inside=None) -> dict:
    """Error statistics on check points; with a boolean ``inside`` mask also
    ``inside_max_px``/``inside_rms_px`` (e.g. the points inside the image and height range)."""
    lon, lat, h, col, row = pts
    dc, dr = _errors(rpc, lon, lat, h, col, row)
    e = np.hypot(dc, dr)
    out = {
        "rms_px": float(np.sqrt(np.mean(e * e))),
        "max_px": float(np.max(e)),
        "rms_col_px": float(np.sqrt(np.mean(dc * dc))),
        "rms_row_px": float(np.sqrt(np.mean(dr * dr))),
        "n": int(e.size),
        "min_denominator": _min_denominator(rpc, lon, lat, h),
    }
    if inside is not None and np.any(inside):
        out["inside_max_px"] = float(np.max(e[inside]))
        out["inside_rms_px"] = float(np.sqrt(np.mean(e[inside] ** 2)))
    return out


def check_grid_error(
    rpc: RpcModel,
    sensor,
    height_range: tuple[float, float],
    grid: tuple[int, int, int] = (40, 40, 10),
    extension: float = _CHECK_EXTENSION,
    offset_half_step: bool = True,
) -> dict:
    """RPC vs rigorous model on an image-side check grid.

    The grid covers the image plus ``extension`` (fraction) on every side and the height
    range plus ``extension`` of its span (at least ``extension`` × 100 m) at both ends.
    Truth is ``sensor.ground_to_pixel`` of the grid's ground points.  Returns a dict with
    rms_px, max_px, rms_col_px, rms_row_px, n, min_denominator.
    """
    return _check_stats(rpc, _check_points(sensor, height_range, grid, extension, offset_half_step))


# ----------------------------------------------------------------------------------------
# terrain-independent fit


@blas_single_threaded
def fit_rpc_terrain_independent(
    sensor,
    height_range: tuple[float, float],
    order: int = 3,
    grid: tuple[int, int, int] = (40, 40, 10),
    margin: float = 0.1,
    height_margin_m: float | None = None,
    regularization: float = 0.0,
    image_side: bool = True,
    orientation=None,
    adjustment_rms_m: float | None = None,
    validate: bool = True,
    artefact_guard: bool = True,
    refine: bool = True,
) -> RpcFit:
    """Terrain-independent RPC fit to a rigorous `SensorModel` (method.md §5b).

    sensor: lon°, lat°, h m ↔ GDAL pixel col, row (corner origin), with width/height.
    height_range: (lowest, highest) terrain height in m, in the height system of the
      sensor (and of the RPC).  The fit grid spans it plus ``height_margin_m`` (default
      max(10 % of the span, 20 m)) at both ends.
    grid: (columns, rows, height layers) of the virtual grid.
    margin: fraction of the image size added on every side (image-side grid) or of the
      footprint (ground-side grid).
    image_side: build the grid from a pixel grid × height layers intersected with
      `pixel_to_ground` (default), or from a lon/lat/h grid over the footprint.
    regularization: Tikhonov weight λ on the normalized coefficients (0 = none).
    orientation: a bool or an object with ``.converged`` (e.g. a ResectionResult);
      False raises RpcError.  ``sensor.converged`` is honoured too.
    adjustment_rms_m: the orientation's ground RMS (m), folded into ERR_BIAS/ERR_RAND.
    validate: measure the fidelity on the independent check grid (default).  False skips
      it (rms_px/max_px NaN; ERR_RAND/ERR_BIAS then use the fit residuals) — for timing or
      when the caller validates itself.
    artefact_guard: when the unregularized fit's denominator comes within 0.2 of zero on
      the check grid (a pole nearby), refit with λ = 1e-6 and keep that if its check max is
      within 25 %; reported in ``RpcFit.warnings``, recorded in ``RpcFit.guard_triggered`` and
      ``RpcFit.regularization`` (the λ kept).
    refine: after the linearized fit, minimize the true residuals by Levenberg–Marquardt
      (`refine_rational` on every k-th fit point, ≤ `_REFINE_MAX_POINTS`, all fit points
      guarding the denominator at ≥ 0.2 or its start value) and keep the result if, on the
      check grid, its RMS is lower, its max inside the image and height range is not
      larger, its max over the whole (extended) grid at most 25 % larger and its min |D|
      ≥ 0.2 (or the linear fit's).  Skipped when the linearized fit's max error at the fit
      points is already ≤ 0.001 px (a tenth of the bar: nothing to gain), and when
      ``regularization`` > 0 (the regularized linear solution is what was asked for).
      ``RpcFit.refined`` says whether it was kept; ``linear_rms_px``/``linear_max_px`` are
      the linearized fit's check-grid figures.
    """
    t0 = time.perf_counter()
    _check_converged(orientation)
    _check_converged(getattr(sensor, "converged", None))
    n_terms(order)
    hmin, hmax = _check_height_range(height_range)
    span = hmax - hmin
    hm = max(0.1 * span, 20.0) if height_margin_m is None else float(height_margin_m)
    if not np.isfinite(hm) or hm < 0:
        raise RpcError(f"Height margin {height_margin_m!r} m must be a finite number ≥ 0.")
    h_lo, h_hi = hmin - hm, hmax + hm
    if not h_hi > h_lo:
        raise RpcError(
            "The height range is empty (lowest = highest height and no margin): give a height "
            "margin > 0 m or the real terrain range."
        )
    if regularization < 0 or not np.isfinite(regularization):
        raise RpcError(f"Regularization {regularization!r} must be ≥ 0.")
    try:
        w, hgt = int(sensor.width), int(sensor.height)
    except (TypeError, ValueError, AttributeError) as exc:
        raise RpcError("The sensor model does not give its image width and height in pixels.") from exc
    if w <= 0 or hgt <= 0:
        raise RpcError(f"Image size {w} × {hgt} px is empty.")

    fp_lon, fp_lat = _footprint(sensor, w, hgt, margin, h_lo, h_hi)
    hs = _axis(grid[2], h_lo, h_hi)
    if image_side:
        cols = _axis(grid[0], -margin * w, (1 + margin) * w)
        rows = _axis(grid[1], -margin * hgt, (1 + margin) * hgt)
        lon, lat, h, kept = _image_side_points(sensor, cols, rows, hs, with_mask=True)
        sub = _subgrid_mask(len(cols), len(rows), len(hs), _REFINE_MAX_POINTS)[kept]
    else:
        lo_min, lo_max = float(np.min(fp_lon)), float(np.max(fp_lon))
        la_min, la_max = float(np.min(fp_lat)), float(np.max(fp_lat))
        lons = _axis(grid[0], lo_min, lo_max)
        lats = _axis(grid[1], la_min, la_max)
        LO, LA, HH = np.meshgrid(lons, lats, hs, indexing="ij")
        lon, lat, h = LO.ravel(), LA.ravel(), HH.ravel()
        sub = _subgrid_mask(len(lons), len(lats), len(hs), _REFINE_MAX_POINTS)
    col, row = sensor.ground_to_pixel(lon, lat, h)
    col = np.asarray(col, float)
    row = np.asarray(row, float)
    ok = np.isfinite(col) & np.isfinite(row)
    if not image_side:
        big = 2 * margin + 0.5
        ok &= (col > -big * w) & (col < (1 + big) * w) & (row > -big * hgt) & (row < (1 + big) * hgt)
    lon, lat, h, col, row, sub = lon[ok], lat[ok], h[ok], col[ok], row[ok], sub[ok]
    if lon.size < 2 * _N_UNKNOWNS[order]:
        raise RpcError(
            f"Only {lon.size} grid points project into the image; the sensor model or the "
            "height range is wrong."
        )
    _check_footprint(lon, lat)
    rpc, iterations = _fit_rpc_to_points(lon, lat, h, col, row, order, regularization, w, hgt)
    dc, dr = _errors(rpc, lon, lat, h, col, row)
    e_fit = np.hypot(dc, dr)

    msgs = []
    lam_used = float(regularization)
    guard_triggered = False
    pts = _check_points(sensor, (hmin, hmax), grid) if validate else None
    if validate:
        chk = _check_stats(rpc, pts)
        if artefact_guard and regularization == 0.0 and order > 1 and chk["min_denominator"] < _GUARD_MIN_DEN:
            # a denominator approaching zero near the grid means a pole close by: refit with a
            # little Tikhonov regularization and keep it if it is about as faithful
            guard_triggered = True
            alt, it2 = _fit_rpc_to_points(lon, lat, h, col, row, order, _GUARD_LAMBDA, w, hgt)
            alt_chk = _check_stats(alt, pts)
            if (
                alt_chk["min_denominator"] > chk["min_denominator"]
                and alt_chk["max_px"] <= 1.25 * chk["max_px"]
            ):
                msgs.append(
                    f"The unregularized RPC denominator came close to zero ({chk['min_denominator']:.3g}); "
                    f"refitted with Tikhonov λ = {_GUARD_LAMBDA:g} (min denominator "
                    f"{alt_chk['min_denominator']:.3g}, check max {alt_chk['max_px']:.4f} px instead of "
                    f"{chk['max_px']:.4f} px)."
                )
                rpc, chk, iterations, lam_used = alt, alt_chk, it2, _GUARD_LAMBDA
    linear_rms = chk["rms_px"] if validate else math.nan
    linear_max = chk["max_px"] if validate else math.nan
    refine_iterations = 0
    refined = False
    if refine and regularization == 0.0 and float(np.max(e_fit)) > _REFINE_ABOVE_PX:
        # nonlinear refinement of the TRUE residuals (the linearized 1/D fit is not their
        # least-squares solution); kept only if the independent check grid agrees
        ref, refine_iterations = _refine_rpc(rpc, lon, lat, h, col, row, order, sub)
        if validate:
            c_pts, r_pts, h_pts = pts[3], pts[4], pts[2]
            inside = (
                (c_pts >= 0)
                & (c_pts <= w)
                & (r_pts >= 0)
                & (r_pts <= hgt)
                & (h_pts >= hmin)
                & (h_pts <= hmax)
            )
            lin_in = _check_stats(rpc, pts, inside)
            ref_chk = _check_stats(ref, pts, inside)
            ok = (
                ref_chk["rms_px"] < chk["rms_px"]
                and ref_chk.get("inside_max_px", 0.0) <= lin_in.get("inside_max_px", 0.0)
                and ref_chk["max_px"] <= _REFINE_MAX_GROWTH * chk["max_px"]
                and ref_chk["min_denominator"] >= min(_GUARD_MIN_DEN, chk["min_denominator"])
            )
            if ok:
                ref_chk.pop("inside_max_px", None)
                ref_chk.pop("inside_rms_px", None)
                rpc, chk, refined = ref, ref_chk, True
        else:
            rpc, refined = ref, True
    dc, dr = _errors(rpc, lon, lat, h, col, row)
    e_fit = np.hypot(dc, dr)
    if not validate:
        chk = {
            "rms_px": float(np.sqrt(np.mean(e_fit**2))), "max_px": float(np.max(e_fit)),
            "rms_col_px": float(np.sqrt(np.mean(dc**2))), "rms_row_px": float(np.sqrt(np.mean(dr**2))),
            "n": 0, "min_denominator": _min_denominator(rpc, lon, lat, h),
        }  # fmt: skip
    gsd = _gsd_m(sensor, w, hgt, 0.5 * (hmin + hmax))
    fit_rand_m = chk["rms_px"] * gsd
    adj = 0.0 if adjustment_rms_m is None else float(adjustment_rms_m)
    rpc.err_bias_m = adj if adjustment_rms_m is not None else chk["max_px"] * gsd
    rpc.err_rand_m = math.hypot(adj, fit_rand_m)
    rpc.min_long, rpc.max_long = float(np.min(fp_lon)), float(np.max(fp_lon))
    rpc.min_lat, rpc.max_lat = float(np.min(fp_lat)), float(np.max(fp_lat))
    if chk["min_denominator"] < 0.05:
        msgs.append(
            f"RPC denominator comes close to zero ({chk['min_denominator']:.3g}) on the check grid: "
            "risk of artefacts; lower the order or add regularization."
        )
        warnings.warn(msgs[-1], RpcFitWarning, stacklevel=2)
    if not validate:
        chk["rms_px"] = chk["max_px"] = chk["rms_col_px"] = chk["rms_row_px"] = math.nan
    return RpcFit(
        rpc=rpc, method="terrain-independent", order=order,
        rms_px=chk["rms_px"], max_px=chk["max_px"], rms_col_px=chk["rms_col_px"],
        rms_row_px=chk["rms_row_px"], fit_rms_px=float(np.sqrt(np.mean(e_fit**2))),
        fit_max_px=float(np.max(e_fit)), n_fit=int(lon.size), n_check=chk["n"],
        iterations=iterations, min_denominator=chk["min_denominator"], gsd_m=gsd,
        seconds=time.perf_counter() - t0, warnings=msgs, refined=refined,
        refine_iterations=refine_iterations, linear_rms_px=linear_rms, linear_max_px=linear_max,
        regularization=lam_used, guard_triggered=guard_triggered,
    )  # fmt: skip


# ----------------------------------------------------------------------------------------
# GCP-only fit


@blas_single_threaded
def fit_rpc_from_gcps(
    lon,
    lat,
    h,
    col,
    row,
    order: int = 1,
    check_mask=None,
    regularization: float = 0.0,
    allow_underdetermined: bool = False,
    width: int | None = None,
    height: int | None = None,
) -> RpcFit:
    """Terrain-dependent RPC fit to GCPs only (method.md §5c).

    lon, lat (°), h (m), col, row (GDAL pixel, corner origin): 1-D arrays of equal length.
    check_mask: True for points kept out of the fit and used as check points.
    ERR_BIAS/ERR_RAND (m): the check-point RMS (else leave-one-out, else fit RMS) × the
    RPC's ground pixel size at its centre.
    Order 1 has 7 unknowns per coordinate: fewer than 7 fit points warns
    (`RpcFitWarning`, also in ``RpcFit.warnings``) and the solution is the minimum-norm
    one.  Orders 2/3 (19/39 unknowns) refuse with RpcError below that count unless
    ``allow_underdetermined`` (then warn loudly), and warn about overfitting when the
    redundancy is small.  Check-point errors are ``rms_px``/``max_px``; the leave-one-out
    RMS is reported too.
    """
    t0 = time.perf_counter()
    n_terms(order)
    try:
        arrs = [np.asarray(v, float).ravel() for v in (lon, lat, h, col, row)]
    except (TypeError, ValueError) as exc:
        raise RpcError("GCP coordinates must be numbers (lon°, lat°, h m, col, row).") from exc
    if len({a.size for a in arrs}) != 1:
        raise RpcError("GCP arrays lon, lat, h, col, row must have the same length.")
    names = ("longitudes", "latitudes", "heights", "columns", "rows")
    for a, nm in zip(arrs, names):
        if not np.all(np.isfinite(a)):
            raise RpcError(f"Some GCP {nm} are NaN or infinite: fix or disable those GCPs.")
    lon, lat, h, col, row = arrs
    if not (np.isfinite(regularization) and regularization >= 0):
        raise RpcError(f"Regularization {regularization!r} must be a finite number ≥ 0.")
    check = np.zeros(lon.size, bool) if check_mask is None else np.asarray(check_mask, bool).ravel()
    if check.size != lon.size:
        raise RpcError("check_mask must have one entry per GCP.")
    fit = ~check
    n = int(fit.sum())
    if n < 3:
        raise RpcError(f"Only {n} GCPs are used for the fit; an RPC needs at least 7 (order 1).")
    _check_footprint(lon, lat)
    need = _N_UNKNOWNS[order]
    msgs = []
    if n < need:
        msg = (
            f"Only {n} GCPs for an order-{order} RPC with {need} unknowns per coordinate: the fit is "
            f"underdetermined and will not hold between the GCPs. Use ≥ {need} GCPs"
            + (" or order 1." if order > 1 else ".")
        )
        if order > 1 and not allow_underdetermined:
            raise RpcError(msg)
        msgs.append(("UNDERDETERMINED — " if order > 1 else "") + msg)
    elif order > 1 and n < 2 * need:
        msgs.append(
            f"{n} GCPs for an order-{order} RPC ({need} unknowns): little redundancy, the fit will "
            "overfit the GCPs; check the check-point error or use order 1."
        )
    for m in msgs:
        warnings.warn(m, RpcFitWarning, stacklevel=2)

    rpc, iterations = _fit_rpc_to_points(
        lon[fit], lat[fit], h[fit], col[fit], row[fit], order, regularization, width, height
    )
    dc, dr = _errors(rpc, lon[fit], lat[fit], h[fit], col[fit], row[fit])
    e_fit = np.hypot(dc, dr)
    rms = mx = rc = rr = math.nan
    if check.any():
        dc, dr = _errors(rpc, lon[check], lat[check], h[check], col[check], row[check])
        e = np.hypot(dc, dr)
        rms, mx = float(np.sqrt(np.mean(e * e))), float(np.max(e))
        rc, rr = float(np.sqrt(np.mean(dc * dc))), float(np.sqrt(np.mean(dr * dr)))
    loo = math.nan
    if need < n <= 300:
        idx = np.flatnonzero(fit)
        errs = []
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for k in idx:
                keep = fit.copy()
                keep[k] = False
                m, _ = _fit_rpc_to_points(
                    lon[keep], lat[keep], h[keep], col[keep], row[keep], order, regularization
                )
                ddc, ddr = _errors(m, lon[k], lat[k], h[k], col[k], row[k])
                errs.append(float(np.hypot(ddc, ddr)))
        loo = float(np.sqrt(np.mean(np.square(errs))))
    gsd = _gsd_m(rpc, 2.0 * (rpc.samp_off + 0.5), 2.0 * (rpc.line_off + 0.5), rpc.height_off)
    best = next((v for v in (rms, loo, float(np.sqrt(np.mean(e_fit**2)))) if np.isfinite(v)), math.nan)
    rpc.err_bias_m = rpc.err_rand_m = best * gsd if np.isfinite(best * gsd) else None
    return RpcFit(
        rpc=rpc, method="gcp", order=order, rms_px=rms, max_px=mx, rms_col_px=rc, rms_row_px=rr,
        fit_rms_px=float(np.sqrt(np.mean(e_fit**2))), fit_max_px=float(np.max(e_fit)),
        n_fit=n, n_check=int(check.sum()), iterations=iterations, gsd_m=gsd,
        seconds=time.perf_counter() - t0, leave_one_out_rms_px=loo, warnings=msgs,
        regularization=float(regularization),
    )  # fmt: skip


# ----------------------------------------------------------------------------------------
# closed form (published method)


class _PhotoInFrame:
    """A frame photo seen through its ground frame as a SensorModel (lon, lat, h ↔ px)."""

    def __init__(self, photo, frame):
        self.photo = photo
        self.frame = frame
        self.width = int(photo.width)
        self.height = int(photo.height)

    def ground_to_pixel(self, lon, lat, h):
        x, y, z = self.frame.from_geodetic(lon, lat, h)
        return self.photo.ground_to_pixel(x, y, z)

    def pixel_to_ground(self, col, row, h):
        # iterate on the frame height so that it also works for frames where z ≠ h
        col, row, h = np.broadcast_arrays(*(np.asarray(v, float) for v in (col, row, h)))
        z = h.copy()
        for _ in range(5):
            x, y = self.photo.pixel_to_ground(col, row, z)
            lon, lat, hh = self.frame.to_geodetic(x, y, z)
            dz = np.asarray(h - hh, float)
            if np.all(~np.isfinite(dz) | (np.abs(dz) < 1e-6)):
                break
            z = z + dz
        return np.asarray(lon, float), np.asarray(lat, float)


def fit_rpc_closed_form(
    photo,
    frame,
    height_range: tuple[float, float],
    step_deg: float = 1e-5,
    step_m: float = 1.0,
    sensor=None,
    orientation=None,
    check_grid: tuple[int, int, int] = (40, 40, 10),
) -> RpcFit:
    """The published closed-form RPC (method.md §5a), first order, scales 1.

    photo: a `core.camera.FramePhoto` (uses ``exterior``, ``camera.focal_mm``,
    ``camera.principal_point_mm``, ``interior.image_to_pixel``, ``width``/``height``);
    frame: its ground frame (``from_geodetic``/``to_geodetic``, e.g. ProjectedFrame).
    The map geodetic → frame is linearized at the projection centre with two-sided
    differences (``step_deg`` in lat/lon, ``step_m`` in h), d = M·(P, L, H) substituted
    into collinearity and the (affine) inverse interior orientation: numerators and the
    common denominator are linear and homogeneous in (L, P, H).  Offsets: projection
    centre (lat, lon, Z0) and the principal point's pixel; all scales 1.  Distortion is
    not modelled.  The error against the rigorous ``sensor`` (default: photo in frame)
    on the check grid is reported in the returned RpcFit.
    """
    t0 = time.perf_counter()
    _check_converged(orientation)
    hmin, hmax = _check_height_range(height_range)
    eo = photo.exterior
    c = float(photo.camera.focal_mm)
    xi0, eta0 = (float(v) for v in photo.camera.principal_point_mm)
    lon0, lat0, h0 = (float(np.asarray(v)) for v in frame.to_geodetic(eo.x0, eo.y0, eo.z0))
    if not all(np.isfinite([lon0, lat0, h0])):
        raise RpcError("The projection centre cannot be converted to geodetic coordinates.")

    def fd(dlat, dlon, dh):
        p = np.array(frame.from_geodetic(lon0 + dlon, lat0 + dlat, h0 + dh), float)
        m = np.array(frame.from_geodetic(lon0 - dlon, lat0 - dlat, h0 - dh), float)
        return (p - m) / (2 * (dlat + dlon + dh))

    # M: ∂(X, Y, Z)/∂(lat, lon, h), columns for P, L, H
    M = np.column_stack([fd(step_deg, 0, 0), fd(0, step_deg, 0), fd(0, 0, step_m)])
    G = eo.rotation.T @ M  # u = Rᵀ·M·(P, L, H)
    c0, r0 = (float(np.asarray(v)) for v in photo.interior.image_to_pixel(xi0, eta0))
    c1, r1 = (float(np.asarray(v)) for v in photo.interior.image_to_pixel(xi0 + 1.0, eta0))
    c2, r2 = (float(np.asarray(v)) for v in photo.interior.image_to_pixel(xi0, eta0 + 1.0))
    A = np.array([[c1 - c0, c2 - c0], [r1 - r0, r2 - r0]])  # ∂(col, row)/∂(ξ, η) per mm
    # col − col_pp = −c·(A00·u_x + A01·u_y)/u_z ; rows likewise
    num_c = -c * (A[0, 0] * G[0] + A[0, 1] * G[1])
    num_r = -c * (A[1, 0] * G[0] + A[1, 1] * G[1])
    den = G[2]

    def to20(v):  # (P, L, H) coefficients → RPC term order (1, L, P, H)
        out = np.zeros(20)
        out[1], out[2], out[3] = v[1], v[0], v[2]
        return out

    s_off, l_off = pixel_to_rpc_image(c0, r0)
    w, hgt = int(photo.width), int(photo.height)
    rpc = RpcModel(
        line_off=float(l_off), samp_off=float(s_off), lat_off=lat0, long_off=lon0, height_off=h0,
        line_scale=1.0, samp_scale=1.0, lat_scale=1.0, long_scale=1.0, height_scale=1.0,
        line_num=to20(num_r), line_den=to20(den), samp_num=to20(num_c), samp_den=to20(den),
        width=w, height=hgt,
    )  # fmt: skip
    sensor = _PhotoInFrame(photo, frame) if sensor is None else sensor
    fp_lon, fp_lat = _footprint(sensor, w, hgt, 0.0, hmin, hmax)
    rpc.min_long, rpc.max_long = float(np.min(fp_lon)), float(np.max(fp_lon))
    rpc.min_lat, rpc.max_lat = float(np.min(fp_lat)), float(np.max(fp_lat))
    chk = check_grid_error(rpc, sensor, (hmin, hmax), check_grid)
    gsd = _gsd_m(sensor, w, hgt, 0.5 * (hmin + hmax))
    rpc.err_bias_m = chk["max_px"] * gsd
    rpc.err_rand_m = chk["rms_px"] * gsd
    return RpcFit(
        rpc=rpc, method="closed-form", order=1, rms_px=chk["rms_px"], max_px=chk["max_px"],
        rms_col_px=chk["rms_col_px"], rms_row_px=chk["rms_row_px"], n_check=chk["n"],
        min_denominator=chk["min_denominator"], gsd_m=gsd, seconds=time.perf_counter() - t0,
    )  # fmt: skip
