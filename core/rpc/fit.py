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
  tests/synthetic/__init__.py: ±3 µm 0.044 px, ±5 µm 0.071 px, ±7 µm 0.094–0.095 px (linearized
  0.13), ±10 µm 0.132 px; only ±0.5 µm of that shape meets the bar).  The error is in image µm, so in
  pixels it halves at 40 µm (±7 µm: 0.048 px); tests.synthetic.frame_scene's camera (±4 µm, T5 = 13 µm):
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

import numpy as np

from .._blas import blas_single_threaded
from ..errors import RpcError
from .closed_form import fit_rpc_closed_form
from .grids import (
    _axis,
    _check_converged,
    _check_footprint,
    _check_height_range,
    _check_points,
    _check_stats,
    _footprint,
    _gsd_m,
    _image_side_points,
    _subgrid_mask,
    check_grid_error,
)
from .model import n_terms
from .rational import (
    _GUARD_MIN_DEN,
    _N_UNKNOWNS,
    _errors,
    _fit_rpc_to_points,
    _min_denominator,
    _refine_rpc,
    refine_rational,
    solve_rational,
)
from .result import RpcFit, RpcFitWarning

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

_REFINE_MAX_POINTS = 4000
_REFINE_MAX_GROWTH = 1.25  # refined check max may exceed the linear one by this factor
_REFINE_ABOVE_PX = 1e-3  # a tenth of the 0.01 px bar: below it (fit max) the linearized fit is kept
_GUARD_LAMBDA = 1e-6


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
      within 25 %; reported in ``RpcFit.notes`` when kept (a fix that worked, not a
      warning), recorded in ``RpcFit.guard_triggered`` and ``RpcFit.regularization`` (the
      λ kept).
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

    Long because this docstring documents every option; the body only sequences the steps
    (`_fit_inputs`, `_fit_points`, `_artefact_guard`, `_refine_if_better`, `_set_error_bars`).
    """
    t0 = time.perf_counter()
    _check_converged(orientation)
    _check_converged(getattr(sensor, "converged", None))
    n_terms(order)
    w, hgt, (hmin, hmax), (h_lo, h_hi) = _fit_inputs(sensor, height_range, height_margin_m, regularization)
    fp_lon, fp_lat = _footprint(sensor, w, hgt, margin, h_lo, h_hi)
    h_span = (h_lo, h_hi)
    lon, lat, h, col, row, sub = _fit_points(sensor, w, hgt, grid, margin, h_span, image_side, fp_lon, fp_lat)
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
    notes = []
    lam_used = float(regularization)
    guard_triggered = False
    chk = None
    pts = _check_points(sensor, (hmin, hmax), grid) if validate else None
    if validate:
        chk = _check_stats(rpc, pts)
        if artefact_guard and regularization == 0.0 and order > 1 and chk["min_denominator"] < _GUARD_MIN_DEN:
            guard_triggered = True
            guarded = _artefact_guard(rpc, chk, pts, (lon, lat, h, col, row), order, w, hgt, notes)
            if guarded is not None:
                rpc, chk, iterations, lam_used = guarded
    linear_rms = chk["rms_px"] if validate else math.nan
    linear_max = chk["max_px"] if validate else math.nan
    refine_iterations = 0
    refined = False
    if refine and regularization == 0.0 and float(np.max(e_fit)) > _REFINE_ABOVE_PX:
        rpc, chk, refined, refine_iterations = _refine_if_better(
            rpc, chk, pts, (lon, lat, h, col, row), order, sub, (w, hgt, hmin, hmax)
        )
    dc, dr = _errors(rpc, lon, lat, h, col, row)
    e_fit = np.hypot(dc, dr)
    if not validate:
        chk = {
            "rms_px": float(np.sqrt(np.mean(e_fit**2))), "max_px": float(np.max(e_fit)),
            "rms_col_px": float(np.sqrt(np.mean(dc**2))), "rms_row_px": float(np.sqrt(np.mean(dr**2))),
            "n": 0, "min_denominator": _min_denominator(rpc, lon, lat, h),
        }  # fmt: skip
    gsd = _set_error_bars(rpc, sensor, chk, adjustment_rms_m, w, hgt, hmin, hmax, fp_lon, fp_lat)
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
        seconds=time.perf_counter() - t0, warnings=msgs, notes=notes, refined=refined,
        refine_iterations=refine_iterations, linear_rms_px=linear_rms, linear_max_px=linear_max,
        regularization=lam_used, guard_triggered=guard_triggered,
    )  # fmt: skip


def _fit_inputs(sensor, height_range, height_margin_m, regularization):
    """Checked (width, height) px, (hmin, hmax) and the fit grid's (h_lo, h_hi) m."""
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
    return w, hgt, (hmin, hmax), (h_lo, h_hi)


def _fit_points(sensor, w, hgt, grid, margin, h_span, image_side, fp_lon, fp_lat):
    """The virtual fit grid's (lon, lat, h, col, row) and its refinement subset mask."""
    hs = _axis(grid[2], *h_span)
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
    return lon, lat, h, col, row, sub


def _artefact_guard(rpc, chk, pts, points, order, w, hgt, msgs):
    """A denominator approaching zero near the grid means a pole close by: refit with a little
    Tikhonov regularization; (rpc, chk, iterations, λ) if it is about as faithful, else None."""
    lon, lat, h, col, row = points
    alt, it2 = _fit_rpc_to_points(lon, lat, h, col, row, order, _GUARD_LAMBDA, w, hgt)
    alt_chk = _check_stats(alt, pts)
    if alt_chk["min_denominator"] > chk["min_denominator"] and alt_chk["max_px"] <= 1.25 * chk["max_px"]:
        msgs.append(
            f"The unregularized RPC denominator came close to zero ({chk['min_denominator']:.3g}); "
            f"refitted with Tikhonov λ = {_GUARD_LAMBDA:g} (min denominator "
            f"{alt_chk['min_denominator']:.3g}, check max {alt_chk['max_px']:.4f} px instead of "
            f"{chk['max_px']:.4f} px)."
        )
        return alt, alt_chk, it2, _GUARD_LAMBDA
    return None


def _refine_if_better(rpc, chk, pts, points, order, sub, box):
    """Nonlinear refinement of the TRUE residuals (the linearized 1/D fit is not their
    least-squares solution); kept only if the independent check grid agrees (see
    `fit_rpc_terrain_independent`).  Returns (rpc, chk, refined, iterations)."""
    lon, lat, h, col, row = points
    w, hgt, hmin, hmax = box
    ref, refine_iterations = _refine_rpc(rpc, lon, lat, h, col, row, order, sub)
    if pts is None:
        return ref, chk, True, refine_iterations
    c_pts, r_pts, h_pts = pts[3], pts[4], pts[2]
    inside = (c_pts >= 0) & (c_pts <= w) & (r_pts >= 0) & (r_pts <= hgt) & (h_pts >= hmin) & (h_pts <= hmax)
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
        return ref, ref_chk, True, refine_iterations
    return rpc, chk, False, refine_iterations


def _set_error_bars(rpc, sensor, chk, adjustment_rms_m, w, hgt, hmin, hmax, fp_lon, fp_lat) -> float:
    """ERR_BIAS/ERR_RAND (m) and the lon/lat validity box of `rpc`; returns the GSD (m)."""
    gsd = _gsd_m(sensor, w, hgt, 0.5 * (hmin + hmax))
    fit_rand_m = chk["rms_px"] * gsd
    adj = 0.0 if adjustment_rms_m is None else float(adjustment_rms_m)
    rpc.err_bias_m = adj if adjustment_rms_m is not None else chk["max_px"] * gsd
    rpc.err_rand_m = math.hypot(adj, fit_rand_m)
    rpc.min_long, rpc.max_long = float(np.min(fp_lon)), float(np.max(fp_lon))
    rpc.min_lat, rpc.max_lat = float(np.min(fp_lat)), float(np.max(fp_lat))
    return gsd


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
    lon, lat, h, col, row, check = _gcp_inputs((lon, lat, h, col, row), check_mask, regularization)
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
        loo = _leave_one_out_rms(lon, lat, h, col, row, fit, order, regularization)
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


def gcp_arrays(arrays, error: type[Exception] = RpcError) -> list[np.ndarray]:
    """The GCP arrays (lon°, lat°, h m, col px, row px) as checked 1-D floats of one length;
    ``error`` (RpcError for a fit, InputError for a refinement) on anything else."""
    try:
        arrs = [np.asarray(v, float).ravel() for v in arrays]
    except (TypeError, ValueError) as exc:
        raise error("GCP coordinates must be numbers (lon°, lat°, h m, col px, row px).") from exc
    if len({a.size for a in arrs}) != 1:
        raise error("GCP arrays lon, lat, h, col, row must have the same length.")
    for a, nm in zip(arrs, ("longitudes", "latitudes", "heights", "columns", "rows")):
        if not np.all(np.isfinite(a)):
            raise error(f"Some GCP {nm} are NaN or infinite: fix or disable those GCPs.")
    return arrs


def _gcp_inputs(arrays, check_mask, regularization):
    """The GCP arrays (lon°, lat°, h m, col, row) as checked 1-D floats, and the check mask."""
    arrs = gcp_arrays(arrays)
    lon = arrs[0]
    if not (np.isfinite(regularization) and regularization >= 0):
        raise RpcError(f"Regularization {regularization!r} must be a finite number ≥ 0.")
    check = np.zeros(lon.size, bool) if check_mask is None else np.asarray(check_mask, bool).ravel()
    if check.size != lon.size:
        raise RpcError("check_mask must have one entry per GCP.")
    return (*arrs, check)


def _leave_one_out_rms(lon, lat, h, col, row, fit, order, regularization) -> float:
    """RMS (px) of each fit GCP's error when the RPC is fitted without it."""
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
    return float(np.sqrt(np.mean(np.square(errs))))
