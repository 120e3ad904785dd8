"""The accuracy table of a report: per-axis RMSE and the 95 % horizontal accuracy (ASPRS), as
rows of the JSON report and as console text."""

from __future__ import annotations

import math

import numpy as np


def _num(v):
    """JSON-safe float (NaN/inf → None)."""
    if v is None:
        return None
    try:
        f = float(v)
    except (TypeError, ValueError):
        return None
    return f if math.isfinite(f) else None


ASPRS_R95_FACTOR = 1.7308
"""Accuracy_r = 1.7308 × RMSE_r: the horizontal radial accuracy at the 95 % confidence level
of the ASPRS Positional Accuracy Standards for Digital Geospatial Data (2014, Appendix D;
NSSDA), which assumes RMSE_x ≈ RMSE_y (RMSE_min / RMSE_max ≥ 0.6)."""

ASPRS_R95_FORMULA = "Accuracy_r = 1.7308 × RMSE_r (ASPRS 2014 / NSSDA, valid when RMSE_min/RMSE_max ≥ 0.6)"

ACCURACY_ROWS = ("rigorous", "rpc", "rigorous_checks", "rpc_checks", "ortho")


def accuracy_row(dcol_px, drow_px, dx_m, dy_m, gsd_m: float | None) -> dict | None:
    """One row of the accuracy table from per-point residual components (px and m).

    Per axis as the ASPRS Positional Accuracy Standards define them: RMSE_x = √(Σdx²/n),
    RMSE_y = √(Σdy²/n), RMSE_r = √(RMSE_x² + RMSE_y²) (= ``rms_m``), and the 95 %
    horizontal accuracy ``accuracy_r95_m`` = 1.7308 × RMSE_r (`ASPRS_R95_FORMULA`;
    ``accuracy_r95_applicable`` says whether RMSE_min/RMSE_max ≥ 0.6, its condition).
    Pixels likewise: rmse_col_px, rmse_row_px, rms_px (radial)."""
    dcol = np.asarray([v for v in dcol_px if v is not None], float)
    drow = np.asarray([v for v in drow_px if v is not None], float)
    dx = np.asarray([v for v in dx_m if v is not None], float)
    dy = np.asarray([v for v in dy_m if v is not None], float)
    if dx.size == 0 and dcol.size == 0:
        return None
    rms_px = float(np.sqrt(np.mean(dcol**2 + drow**2))) if dcol.size else None
    rms_m = float(np.sqrt(np.mean(dx**2 + dy**2))) if dx.size else None
    row = {
        "count": int(max(dx.size, dcol.size)),
        "rms_px": rms_px,
        "rms_m": rms_m,
        "rms_gsd": (rms_m / gsd_m) if (rms_m is not None and gsd_m) else None,
        "rmse_col_px": float(np.sqrt(np.mean(dcol**2))) if dcol.size else None,
        "rmse_row_px": float(np.sqrt(np.mean(drow**2))) if drow.size else None,
        "rmse_x_m": None,
        "rmse_y_m": None,
        "rmse_r_m": rms_m,
        "accuracy_r95_m": None,
        "accuracy_r95_applicable": None,
    }
    if dx.size:
        rx = float(np.sqrt(np.mean(dx**2)))
        ry = float(np.sqrt(np.mean(dy**2)))
        row.update(rmse_x_m=rx, rmse_y_m=ry, accuracy_r95_m=ASPRS_R95_FACTOR * rms_m)
        hi = max(rx, ry)
        row["accuracy_r95_applicable"] = bool(hi == 0.0 or min(rx, ry) / hi >= 0.6)
    return row


def _points_row(points, prefix: str, gsd) -> dict | None:
    return accuracy_row(
        [p.get(prefix + "dcol_px") for p in points],
        [p.get(prefix + "drow_px") for p in points],
        [p.get(prefix + "dx_m") for p in points],
        [p.get(prefix + "dy_m") for p in points],
        gsd,
    )


def fill_accuracy(report: dict) -> dict:
    """Recompute the rigorous and RPC rows, at the GCPs and at the check points, from the
    per-point residuals (in place)."""
    gsd = (report.get("scale") or {}).get("gsd_m")
    acc = report["accuracy"]
    acc["rigorous"] = _points_row(report["gcps"], "", gsd)
    acc["rpc"] = _points_row(report["gcps"], "rpc_", gsd)
    acc["rigorous_checks"] = _points_row(report["check_points"], "", gsd)
    acc["rpc_checks"] = _points_row(report["check_points"], "rpc_", gsd)
    report["accuracy_formula"] = ASPRS_R95_FORMULA
    return report


def set_ortho_accuracy(report: dict, measurement: dict, source: str) -> dict:
    """Fill the third row from check points measured on the orthophoto (in place).

    `measurement`: {points: [{id, dx_m, dy_m}], ...} as returned by
    `tests.synthetic.frame_scene.measure_ortho_check_points` or any other ortho measurement, dx/dy being
    the position on the ortho minus the surveyed one; the per-point columns store the
    opposite (surveyed − ortho) so that they read like the rigorous ground residuals.
    """
    gsd = (report.get("scale") or {}).get("gsd_m") or measurement.get("gsd_m")
    pts = measurement["points"]
    row = accuracy_row([], [], [p["dx_m"] for p in pts], [p["dy_m"] for p in pts], gsd)
    if row is not None:
        row["source"] = source
        row["max_m"] = float(max(math.hypot(p["dx_m"], p["dy_m"]) for p in pts))
        if measurement.get("ortho_pixel_m"):
            row["ortho_pixel_m"] = float(measurement["ortho_pixel_m"])
    report["accuracy"]["ortho"] = row
    by_id = {c["id"]: c for c in report["check_points"]}
    for p in pts:
        c = by_id.get(p["id"])
        if c is None:
            c = {"id": p["id"]}
            report["check_points"].append(c)
        # same sense as the rigorous/RPC ground residuals: surveyed − where the ortho shows it
        c["ortho_dx_m"] = _num(-p["dx_m"])
        c["ortho_dy_m"] = _num(-p["dy_m"])
    return report


# ------------------------------------------------------------------- text table
def _fmt(v, digits: int = 3) -> str:
    v = _num(v)
    return "—" if v is None else f"{v:.{digits}f}"


ACCURACY_LABELS = (
    ("rigorous", "Rigorous model at GCPs (image residual × scale)"),
    ("rpc", "RPC model at GCPs"),
    ("rigorous_checks", "Rigorous model at check points"),
    ("rpc_checks", "RPC model at check points"),
    ("ortho", "Orthophoto at check points (scan pixel → RPC + DEM)"),
)

ACCURACY_CAPTION = "Positional accuracy (per-axis RMSE, ASPRS)"


def format_accuracy_table(report: dict) -> str:
    """The accuracy table as plain text (for the console): per-axis RMSE and the 95 %
    horizontal accuracy (ASPRS), RMS in px and GSD."""
    lines = [
        ACCURACY_CAPTION,
        f"{'':52s} {'n':>4s} {'RMSE_x m':>9s} {'RMSE_y m':>9s} {'RMSE_r m':>9s} {'95% m':>9s} "
        f"{'RMS px':>9s} {'RMS GSD':>9s}",
    ]
    for key, label in ACCURACY_LABELS:
        r = report["accuracy"].get(key) or {}
        n = str(r.get("count", "—")) if r else "—"
        lines.append(
            f"{label:52s} {n:>4s} {_fmt(r.get('rmse_x_m')):>9s} {_fmt(r.get('rmse_y_m')):>9s} "
            f"{_fmt(r.get('rms_m')):>9s} {_fmt(r.get('accuracy_r95_m')):>9s} {_fmt(r.get('rms_px')):>9s} "
            f"{_fmt(r.get('rms_gsd')):>9s}"
        )
    lines.append("95 %: " + ASPRS_R95_FORMULA)
    sc = report.get("scale") or {}
    if sc:
        lines.append(f"image scale 1:{_fmt(sc.get('image_scale'), 0)}, GSD {_fmt(sc.get('gsd_m'))} m")
    grid = (report.get("rpc") or {}).get("check_grid") or {}
    if grid:
        lines.append(
            f"RPC vs rigorous on the check grid: RMS {_fmt(grid.get('rms_px'), 5)} px, "
            f"max {_fmt(grid.get('max_px'), 5)} px ({grid.get('points', '—')} points)"
        )
    return "\n".join(lines)
