"""Bias-compensated RPCs: an image-space correction of an existing RPC fitted to GCPs.

The model (Grodecki & Dial 2003; Fraser & Hanley 2003/2005): a vendor RPC is precise but
biased — its pixels are off by a near-constant shift (attitude/ephemeris bias) that may drift
along the lines (time) — so the measured pixel of a ground point is modelled as

    col = c + Δc(c, r),  row = r + Δr(c, r),   (c, r) = RPC(lon, lat, h)   (GDAL pixels)
    Δc = a0 + a1·x + a2·y,  Δr = b0 + b1·x + b2·y,  x = (c − W/2)/1000, y = (r − H/2)/1000

with three models: ``"shift"`` (a0, b0: 2 parameters, ≥ 1 GCP), ``"shift_drift"`` (a0, a2, b0,
b2: a shift and a drift along the rows, i.e. in time for a push-broom scene; 4 parameters, ≥ 2
GCPs on different rows) and ``"affine"`` (all six, ≥ 3 GCPs not on a line).  Shifts are in px at
the image centre, the linear terms in px per 1000 px.  The correction is a function of the
RPC-projected pixel (not of the measured one, as in Grodecki & Dial's formulation: the
difference is second order in the linear terms), which makes the composed model
``correction ∘ RPC`` exact to evaluate and invert.

`refine_rpc` solves the linear least squares (equal weights): σ0 (px), parameter standard
deviations (σ0 a posteriori, or the caller's a-priori measurement σ), per-GCP residuals before
and after in px and in metres on the ground, standardized residuals (v / (σ·√q_vv)) with a
blunder flag above a threshold (3 by default), check points (kept out of the fit) and
leave-one-out residuals of every fit GCP (refit without it: the honest accuracy with few GCPs).
GCPs outside the image or the RPC's validity box (its lon/lat footprint, or offset ± scale when it
carries none, as a TIFF tag or an .RPB; height offset ± scale) are not used: they are listed in
the warnings.

`CorrectedRpc` is the composed model as a `core.sensor.SensorModel`; `refined_rpc00b` refits it
as a plain RPC00B with the terrain-independent fitter (any GIS reads the result; the correction
itself belongs in the report).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import GeometryError, InputError, RpcError
from ..files.jsonsafe import sanitize
from .fit import gcp_arrays
from .model import RpcModel

__all__ = [
    "REFINE_MODELS",
    "CorrectedRpc",
    "ImageCorrection",
    "RefineResult",
    "refine_rpc",
    "refined_rpc00b",
]

REFINE_MODELS = ("shift", "shift_drift", "affine")
#: which of (1, x, y) each model uses, per coordinate
_TERMS = {"shift": (0,), "shift_drift": (0, 2), "affine": (0, 1, 2)}
_MIN_GCPS = {"shift": 1, "shift_drift": 2, "affine": 3}
_KPX = 1000.0  # the linear terms are per 1000 px
_PARAM_NAMES = ("shift", "per_col", "per_row")
_PARAM_UNITS = ("px", "px/1000 px", "px/1000 px")
_WGS84_A = 6378137.0
_WGS84_E2 = 6.69437999014e-3


@dataclass(frozen=True)
class ImageCorrection:
    """The image-space correction Δ(c, r) (module docstring): ``col_coeffs`` (a0, a1, a2) and
    ``row_coeffs`` (b0, b1, b2) in px, px/1000 px, px/1000 px, about ``centre`` (W/2, H/2) px."""

    model: str
    col_coeffs: tuple[float, float, float]
    row_coeffs: tuple[float, float, float]
    centre: tuple[float, float]

    def _xy(self, c, r):
        return (np.asarray(c, float) - self.centre[0]) / _KPX, (np.asarray(r, float) - self.centre[1]) / _KPX

    def apply(self, c, r) -> tuple[np.ndarray, np.ndarray]:
        """RPC pixel (c, r) → corrected pixel (col, row)."""
        x, y = self._xy(c, r)
        a, b = self.col_coeffs, self.row_coeffs
        return np.asarray(c, float) + a[0] + a[1] * x + a[2] * y, np.asarray(r, float) + b[0] + b[1] * x + b[
            2
        ] * y

    def invert(self, col, row) -> tuple[np.ndarray, np.ndarray]:
        """Corrected pixel (col, row) → RPC pixel (c, r): the exact inverse (the map is affine)."""
        a, b = self.col_coeffs, self.row_coeffs
        # col − cx = (1 + a1/k)·X + (a2/k)·Y + a0, X = c − cx (likewise row): solve the 2 × 2
        m11, m12 = 1.0 + a[1] / _KPX, a[2] / _KPX
        m21, m22 = b[1] / _KPX, 1.0 + b[2] / _KPX
        u = np.asarray(col, float) - self.centre[0] - a[0]
        v = np.asarray(row, float) - self.centre[1] - b[0]
        det = m11 * m22 - m12 * m21
        X = (m22 * u - m12 * v) / det
        Y = (m11 * v - m21 * u) / det
        return X + self.centre[0], Y + self.centre[1]

    def to_dict(self) -> dict:
        terms = _TERMS[self.model]
        out = {"model": self.model, "centre_px": [float(v) for v in self.centre], "formula": _FORMULA}
        for axis, coeffs in (("col", self.col_coeffs), ("row", self.row_coeffs)):
            out[axis] = {
                f"{_PARAM_NAMES[k]}_{_PARAM_UNITS[k].replace(' ', '').replace('/', '_per_')}": float(
                    coeffs[k]
                )
                for k in terms
            }
        return out


_FORMULA = (
    "col = c + a0 + a1*x + a2*y, row = r + b0 + b1*x + b2*y; (c, r) = RPC pixel (GDAL, corner origin), "
    "x = (c - centre_col)/1000, y = (r - centre_row)/1000"
)


class CorrectedRpc:
    """The composed model ``correction ∘ rpc`` as a `core.sensor.SensorModel`."""

    def __init__(self, rpc: RpcModel, correction: ImageCorrection, width: int, height: int):
        self.rpc = rpc
        self.correction = correction
        self.width = int(width)
        self.height = int(height)

    def ground_to_pixel(self, lon, lat, h) -> tuple[np.ndarray, np.ndarray]:
        return self.correction.apply(*self.rpc.ground_to_pixel(lon, lat, h))

    def pixel_to_ground(self, col, row, h) -> tuple[np.ndarray, np.ndarray]:
        c, r = self.correction.invert(col, row)
        return self.rpc.pixel_to_ground(c, r, h)


@dataclass
class RefineResult:
    """What `refine_rpc` measured.  Residuals are computed minus measured, as in every
    report of the plugin (px; on the ground, m east and north: the surveyed point minus where
    the model places the measured pixel, as the frame report's dX, dY).  ``points``: one dict
    per GCP (role "fit", "check" or "excluded").  RMS figures are radial
    (√(mean(Δcol² + Δrow²))); NaN where undefined."""

    model: str
    correction: ImageCorrection
    parameters: list
    sigma0_px: float
    dof: int
    n_fit: int
    n_check: int
    n_excluded: int
    fit_rms_before_px: float
    fit_rms_after_px: float
    check_rms_before_px: float
    check_rms_after_px: float
    loo_rms_px: float
    loo_rms_m: float
    fit_rms_after_m: float
    check_rms_after_m: float
    points: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    blunder_threshold: float = 3.0
    sigma_source: str = "a posteriori"

    def to_dict(self) -> dict:
        """JSON-ready (NaN → None)."""
        from dataclasses import asdict

        d = asdict(self)
        d["correction"] = self.correction.to_dict()
        return sanitize(d)


# ----------------------------------------------------------------------------------------
# inputs


def _outside(rpc: RpcModel, lon, lat, h, col, row, width, height, ids) -> tuple[np.ndarray, list]:
    """GCPs outside the image or the RPC's validity box: (mask, one message per point)."""
    msgs = []
    bad = np.zeros(lon.size, bool)
    h_lo, h_hi = rpc.height_off - abs(rpc.height_scale), rpc.height_off + abs(rpc.height_scale)
    box = [rpc.min_long, rpc.max_long, rpc.min_lat, rpc.max_lat]
    if None in box:  # a TIFF tag or an .RPB has no footprint: the normalisation box (offset ± scale)
        box = [rpc.long_off - abs(rpc.long_scale), rpc.long_off + abs(rpc.long_scale),
               rpc.lat_off - abs(rpc.lat_scale), rpc.lat_off + abs(rpc.lat_scale)]  # fmt: skip
    for i in range(lon.size):
        why = []
        if not (0.0 <= col[i] <= width and 0.0 <= row[i] <= height):
            why.append(f"pixel ({col[i]:.1f}, {row[i]:.1f}) is outside the {width} × {height} px image")
        if not (box[0] <= lon[i] <= box[1] and box[2] <= lat[i] <= box[3]):
            why.append(
                f"ground ({lon[i]:.6f}°, {lat[i]:.6f}°) is outside the RPC's validity box "
                f"(lon {box[0]:.6f}…{box[1]:.6f}°, lat {box[2]:.6f}…{box[3]:.6f}°)"
            )
        if not h_lo <= h[i] <= h_hi:
            why.append(f"height {h[i]:.1f} m is outside the RPC's height range {h_lo:.1f}…{h_hi:.1f} m")
        if why:
            bad[i] = True
            msgs.append(f"GCP {ids[i]} not used: " + "; ".join(why) + ".")
    return bad, msgs


def _design(c, r, centre, model: str) -> np.ndarray:
    """Per-coordinate design matrix (n × k): the columns (1, x, y) the model uses."""
    x = (c - centre[0]) / _KPX
    y = (r - centre[1]) / _KPX
    cols = {0: np.ones_like(c), 1: x, 2: y}
    return np.column_stack([cols[k] for k in _TERMS[model]])


def _check_geometry(c, r, width, height, model: str) -> None:
    """Refuse GCP layouts that cannot determine the model (collinear for affine, one row for drift)."""
    if model == "shift":
        return
    half = 0.5 * math.hypot(width, height)
    if model == "shift_drift":
        if np.ptp(r) < 1e-3 * half:
            raise GeometryError(
                "The GCPs all lie on (nearly) the same image row, so a drift along the rows cannot be "
                "determined: add GCPs on other rows, or use the shift model."
            )
        return
    P = np.column_stack([c - c.mean(), r - r.mean()]) / half
    s = np.linalg.svd(P, compute_uv=False)
    if s[0] == 0 or s[-1] / s[0] < 1e-3:
        raise GeometryError(
            "The GCPs lie (nearly) on one line in the image, so the affine correction cannot be "
            "determined: add GCPs off that line, or use the shift or shift-and-drift model."
        )


# ----------------------------------------------------------------------------------------
# least squares


def _solve(X: np.ndarray, dc: np.ndarray, dr: np.ndarray):
    """Both coordinates' parameters, residuals, (XᵀX)⁻¹ and the hat-matrix diagonal."""
    Q = np.linalg.pinv(X.T @ X)
    pc, pr = Q @ X.T @ dc, Q @ X.T @ dr
    hat = np.einsum("ij,jk,ik->i", X, Q, X)
    return pc, pr, dc - X @ pc, dr - X @ pr, Q, hat


def _full(p: np.ndarray, model: str) -> tuple[float, float, float]:
    out = [0.0, 0.0, 0.0]
    for k, v in zip(_TERMS[model], p):
        out[k] = float(v)
    return tuple(out)


def _metres_per_px(rpc: RpcModel, lon, lat, h) -> np.ndarray:
    """(n, 2, 2): ∂(east, north) m / ∂(col, row) px of the RPC at each ground point."""
    d = 1e-5  # degrees: ≈ 1 m, the RPC is smooth at that scale
    c0, r0 = rpc.ground_to_pixel(lon, lat, h)
    c1, r1 = rpc.ground_to_pixel(lon + d, lat, h)
    c2, r2 = rpc.ground_to_pixel(lon, lat + d, h)
    phi = np.radians(lat)
    w = np.sqrt(1.0 - _WGS84_E2 * np.sin(phi) ** 2)
    m_east = math.radians(d) * _WGS84_A / w * np.cos(phi)  # m per d of longitude
    m_north = math.radians(d) * _WGS84_A * (1 - _WGS84_E2) / w**3
    J = np.empty((np.size(lon), 2, 2))  # ∂(col, row)/∂(east, north) px/m
    J[:, 0, 0], J[:, 1, 0] = (c1 - c0) / m_east, (r1 - r0) / m_east
    J[:, 0, 1], J[:, 1, 1] = (c2 - c0) / m_north, (r2 - r0) / m_north
    return np.linalg.inv(J)


def _to_m(M: np.ndarray, dc, dr) -> np.ndarray:
    """Pixel residuals → ground (east, north) m, (n, 2)."""
    return np.einsum("nij,nj->ni", M, np.column_stack([dc, dr]))


def _rms(dc, dr) -> float:
    dc, dr = np.asarray(dc, float), np.asarray(dr, float)
    return float(np.sqrt(np.mean(dc * dc + dr * dr))) if dc.size else math.nan


def _rms_m(en) -> float:
    return float(np.sqrt(np.mean(np.sum(en * en, axis=1)))) if len(en) else math.nan


def _leave_one_out(X, dc, dr, model: str, c, r, width, height) -> tuple[np.ndarray, np.ndarray]:
    """Each fit GCP's residual (px) from the correction fitted without it; NaN when the
    others cannot determine the model."""
    n = X.shape[0]
    out_c, out_r = np.full(n, np.nan), np.full(n, np.nan)
    for i in range(n):
        keep = np.arange(n) != i
        if keep.sum() < _MIN_GCPS[model]:
            continue
        try:
            _check_geometry(c[keep], r[keep], width, height, model)
        except GeometryError:
            continue
        pc, pr, *_ = _solve(X[keep], dc[keep], dr[keep])
        out_c[i] = dc[i] - X[i] @ pc
        out_r[i] = dr[i] - X[i] @ pr
    return out_c, out_r


def refine_rpc(
    rpc: RpcModel,
    lon,
    lat,
    h,
    col,
    row,
    model: str = "affine",
    check_mask=None,
    ids=None,
    width: int | None = None,
    height: int | None = None,
    sigma_px: float | None = None,
    blunder_threshold: float = 3.0,
) -> RefineResult:
    """Fit the image-space correction of ``rpc`` to GCPs (module docstring).

    lon, lat (°) and h (m) in the RPC's ground system (heights as the RPC carries them),
    col, row the measured GDAL pixels (corner origin).  check_mask: True for check points
    (not fitted).  width/height: the image size in px (default: the RPC's, else from the
    line/sample offsets).  sigma_px: the a-priori measurement σ (px) for the parameter
    standard deviations and standardized residuals (default: σ0 a posteriori).
    Raises InputError (too few GCPs, bad numbers) or GeometryError (layout).
    """
    if model not in REFINE_MODELS:
        raise InputError(f"Unknown refinement model {model!r}: use one of {', '.join(REFINE_MODELS)}.")
    lon, lat, h, col, row = gcp_arrays((lon, lat, h, col, row), InputError)
    n = lon.size
    ids = [str(i + 1) for i in range(n)] if ids is None else [str(v) for v in ids]
    if len(ids) != n:
        raise InputError("ids must have one entry per GCP.")
    check = np.zeros(n, bool) if check_mask is None else np.asarray(check_mask, bool).ravel()
    if check.size != n:
        raise InputError("check_mask must have one entry per GCP.")
    w = int(width or rpc.width or round(2 * (rpc.samp_off + 0.5)))
    hgt = int(height or rpc.height or round(2 * (rpc.line_off + 0.5)))
    centre = (0.5 * w, 0.5 * hgt)
    excluded, msgs = _outside(rpc, lon, lat, h, col, row, w, hgt, ids)
    fit = ~check & ~excluded
    chk = check & ~excluded
    need = _MIN_GCPS[model]
    if fit.sum() < need:
        raise InputError(
            f"{int(fit.sum())} usable fit GCPs for the {model.replace('_', '-')} model, which needs at least "
            f"{need}{' (not on one line)' if model == 'affine' else ''}"
            + (
                f"; {int(excluded.sum())} were not used (outside the image or the RPC's box)"
                + (": check the GCPs' CRS and height datum" if excluded.all() else "")
                if excluded.any()
                else ""
            )
            + "."
        )
    c, r = (np.asarray(v, float) for v in rpc.ground_to_pixel(lon, lat, h))
    if not (np.all(np.isfinite(c)) and np.all(np.isfinite(r))):
        raise RpcError("The RPC gives no pixel for some GCPs (its denominator vanishes there).")
    _check_geometry(c[fit], r[fit], w, hgt, model)
    dc, dr = col - c, row - r  # residuals of the RPC as it is
    X = _design(c, r, centre, model)
    pc, pr, vc, vr, Q, hat = _solve(X[fit], dc[fit], dr[fit])
    k = X.shape[1]
    dof = 2 * int(fit.sum()) - 2 * k
    sigma0 = float(np.sqrt((vc @ vc + vr @ vr) / dof)) if dof > 0 else math.nan
    sigma = float(sigma_px) if sigma_px is not None else sigma0
    if dof == 0:
        msgs.append(
            f"No redundancy ({int(fit.sum())} GCPs for {2 * k} parameters): σ0, the parameter standard "
            "deviations and the standardized residuals are undefined; add GCPs."
        )
    corr = ImageCorrection(model, _full(pc, model), _full(pr, model), centre)
    return _result(rpc, corr, (lon, lat, h, col, row, c, r), (fit, chk, excluded), ids, X, (Q, hat),
                   (sigma0, sigma, dof), blunder_threshold, sigma_px, msgs, (w, hgt))  # fmt: skip


def _result(rpc, corr, arrays, roles, ids, X, lsq, sig, threshold, sigma_px, msgs, size) -> RefineResult:
    """Residuals, statistics and per-GCP records of a solved correction."""
    lon, lat, h, col, row, c, r = arrays
    fit, chk, excluded = roles
    Q, hat = lsq
    sigma0, sigma, dof = sig
    model = corr.model
    ac, ar = corr.apply(c, r)
    vc, vr = ac - col, ar - row  # after refinement: computed − measured
    bc, br = c - col, r - row  # before
    M = _metres_per_px(rpc, lon, lat, h)
    after_m, before_m = _to_m(M, vc, vr), _to_m(M, bc, br)
    fi = np.flatnonzero(fit)
    lc, lr = _leave_one_out(X[fit], -bc[fit], -br[fit], model, c[fit], r[fit], *size)
    lc, lr = -lc, -lr  # computed − measured
    loo_m = _to_m(M[fit], lc, lr)
    qvv = np.full(lon.size, np.nan)
    qvv[fi] = np.maximum(1.0 - hat, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        wc, wr = vc / (sigma * np.sqrt(qvv)), vr / (sigma * np.sqrt(qvv))
    loo_c, loo_r = np.full(lon.size, np.nan), np.full(lon.size, np.nan)
    loo_c[fi], loo_r[fi] = lc, lr
    points = []
    for i in range(lon.size):
        role = "excluded" if excluded[i] else ("check" if chk[i] else "fit")
        std = (wc[i], wr[i]) if role == "fit" else (math.nan, math.nan)
        blunder = bool(np.isfinite(std[0]) and max(abs(std[0]), abs(std[1])) > threshold)
        points.append({
            "id": ids[i], "role": role, "lon_deg": lon[i], "lat_deg": lat[i], "h_m": h[i],
            "col_px": col[i], "row_px": row[i],
            "before": _residual(bc[i], br[i], before_m[i]), "after": _residual(vc[i], vr[i], after_m[i]),
            "standardized": {"col": std[0], "row": std[1]},
            "leave_one_out_px": math.hypot(loo_c[i], loo_r[i]), "blunder": blunder,
        })  # fmt: skip
        if blunder:
            msgs.append(
                f"GCP {ids[i]} may be a blunder: standardized residual {max(abs(std[0]), abs(std[1])):.1f} "
                f"> {threshold:g} (residual {math.hypot(vc[i], vr[i]):.2f} px); check its measurement."
            )
    any_loo = bool(np.any(np.isfinite(lc)))
    loo_px = float(np.sqrt(np.nanmean(lc * lc + lr * lr))) if any_loo else math.nan
    loo_rms_m = float(np.sqrt(np.nanmean(np.sum(loo_m * loo_m, axis=1)))) if any_loo else math.nan
    params = _parameters(corr, Q, sigma)
    return RefineResult(
        model=model, correction=corr, parameters=params, sigma0_px=sigma0, dof=dof,
        n_fit=int(fit.sum()), n_check=int(chk.sum()), n_excluded=int(excluded.sum()),
        fit_rms_before_px=_rms(bc[fit], br[fit]), fit_rms_after_px=_rms(vc[fit], vr[fit]),
        check_rms_before_px=_rms(bc[chk], br[chk]), check_rms_after_px=_rms(vc[chk], vr[chk]),
        loo_rms_px=loo_px, loo_rms_m=loo_rms_m,
        fit_rms_after_m=_rms_m(after_m[fit]), check_rms_after_m=_rms_m(after_m[chk]),
        points=points, warnings=msgs, blunder_threshold=float(threshold),
        sigma_source="a priori" if sigma_px is not None else "a posteriori",
    )  # fmt: skip


def _residual(dc: float, dr: float, en) -> dict:
    return {
        "dcol_px": dc, "drow_px": dr, "px": math.hypot(dc, dr),
        "de_m": en[0], "dn_m": en[1], "m": math.hypot(en[0], en[1]),
    }  # fmt: skip


def _parameters(corr: ImageCorrection, Q: np.ndarray, sigma: float) -> list:
    """One record per estimated parameter: name, value, standard deviation, unit."""
    out = []
    sd = sigma * np.sqrt(np.diag(Q)) if np.isfinite(sigma) else np.full(Q.shape[0], np.nan)
    for axis, coeffs, sym in (("col", corr.col_coeffs, "a"), ("row", corr.row_coeffs, "b")):
        for j, k in enumerate(_TERMS[corr.model]):
            out.append({
                "name": f"{sym}{k}", "axis": axis, "term": _PARAM_NAMES[k], "value": coeffs[k],
                "std": float(sd[j]), "unit": _PARAM_UNITS[k],
            })  # fmt: skip
    return out


# ----------------------------------------------------------------------------------------
# the refined RPC00B


def refined_rpc00b(
    rpc: RpcModel,
    correction: ImageCorrection,
    width: int,
    height: int,
    order: int = 3,
    accuracy_m: float | None = None,
):
    """The composed model ``correction ∘ rpc`` refitted as a plain RPC00B (terrain-independent
    fit over the image and the RPC's height range, height offset ± scale).  Returns the
    `RpcFit` (its ``rms_px``/``max_px``: against the composed model on the independent check
    grid) and the `CorrectedRpc` it was fitted to.  ``accuracy_m``: the refinement's ground
    accuracy (e.g. the check-point or leave-one-out RMS, m) for ERR_BIAS/ERR_RAND."""
    from .fit import fit_rpc_terrain_independent

    sensor = CorrectedRpc(rpc, correction, width, height)
    h_lo, h_hi = rpc.height_off - abs(rpc.height_scale), rpc.height_off + abs(rpc.height_scale)
    fit = fit_rpc_terrain_independent(sensor, (h_lo, h_hi), order=order)
    fit.rpc.extra_metadata = dict(rpc.extra_metadata)
    if accuracy_m is not None and math.isfinite(accuracy_m):
        fit.rpc.err_bias_m = float(accuracy_m)
        fit.rpc.err_rand_m = math.hypot(float(accuracy_m), fit.rms_px * fit.gsd_m)
    return fit, sensor
