"""Accuracy reports of the RPC pipeline: a JSON dict, an HTML page and a residual-vector SVG.

The JSON report is the single source of truth; the HTML is rendered from it and every
number in its tables carries the JSON path it comes from (``data-key="a.b.c"``), so a
test (or a user) can check that the page says what the file says.

Report layout (all plain JSON types; units in the key names):

* ``image``: path, width_px, height_px
* ``interior``: model, rms_um, rms_px, sigma0_um, pixel_size_um, redundancy, mirrored,
  marks [{id, dxi_um, deta_um, dcol_px, drow_px}]
* ``exterior``: crs, x0_m, y0_m, z0_m, omega_deg, phi_deg, kappa_deg, std {same keys},
  sigma0_um, iterations, redundancy, rotation_matrix
* ``scale``: image_scale (the number S of 1:S), gsd_m
* ``geometry``: frame ("enu" | "projected"), frame_label, flat_frame_cost (projected frame
  only: max_m, max_gsd, rms_m, range_max_m, heights "dem" | "height range", height_min_m,
  height_max_m, points, warn_above_gsd, warning) and refraction (applied, model, k_urad,
  flying_height_m, terrain_height_m, edge_radius_mm, edge_um, edge_px)
* ``gcps`` / ``check_points``: [{id, col, row, dcol_px, drow_px, dx_m, dy_m,
  rpc_dcol_px, rpc_drow_px, rpc_dx_m, rpc_dy_m, standardized, blunder}]
  — residuals are *computed minus measured* through the rigorous model and the RPC
* ``rpc``: method, order, use_distortion, height_min_m, height_max_m, check_grid
  {rms_px, max_px, points}, err_bias_m, err_rand_m
* ``accuracy``: the rows rigorous and rpc (at the GCPs), rigorous_checks and rpc_checks
  (at the check points) and ortho (check points placed as the orthophoto places them,
  core/ortho_accuracy.py) — each {count, rms_px, rms_m, rms_gsd, rmse_col_px, rmse_row_px,
  rmse_x_m, rmse_y_m, rmse_r_m, accuracy_r95_m, accuracy_r95_applicable} (`accuracy_row`:
  ASPRS per-axis RMSE and Accuracy_r = 1.7308 × RMSE_r); null when there are no such points
  (ortho: until Orthorectify has run); ``accuracy_formula`` states the 95 % formula.
* ``exterior`` also: object_crs, frame, frame_origin {lon_deg, lat_deg, h_m} (ENU),
  centre_in_object_crs, centre_geographic {lon_deg, lat_deg, h_m}, angles_frame.
* ``orthophoto`` (written by Orthorectify with the ortho row): path, height_mode,
  dem_heights, dem_geoid, dem_heights_source, geoid_error, warnings.
"""

from __future__ import annotations

import html
import json
import math
import os
from datetime import datetime, timezone

import numpy as np

from .files.tempfiles import write_atomically

REPORT_FORMAT = "rpc_ortho.accuracy_report"
REPORT_VERSION = 1


def _num(v):
    """JSON-safe float (NaN/inf → None)."""
    if v is None:
        return None
    try:
        f = float(v)
    except (TypeError, ValueError):
        return None
    return f if math.isfinite(f) else None


def _rms(values) -> float | None:
    a = np.asarray([v for v in values if v is not None], float)
    return float(np.sqrt(np.mean(a**2))) if a.size else None


def new_report(image_path: str = "", width_px: int = 0, height_px: int = 0) -> dict:
    return {
        "format": REPORT_FORMAT,
        "version": REPORT_VERSION,
        "created_utc": datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "image": {"path": image_path, "width_px": int(width_px), "height_px": int(height_px)},
        "interior": None,
        "exterior": None,
        "scale": None,
        "geometry": None,
        "gcps": [],
        "check_points": [],
        "rpc": None,
        "accuracy": {k: None for k in ACCURACY_ROWS},
        "outputs": {},
        "notes": [],
    }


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
    `core.scene.measure_ortho_check_points` or any other ortho measurement, dx/dy being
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


# ------------------------------------------------------------------------- SVG
def residual_svg(report: dict, width_px: int = 640, which: str = "rigorous") -> str:
    """Residual vectors over the image frame: GCPs (blue) and check points (orange).

    Vectors are the rigorous-model (or `which="rpc"`) image residuals in pixels,
    exaggerated so that the longest is 6 % of the picture width; the scale bar says how many
    pixels an arrow of that length means.
    """
    img = report["image"]
    w_img = max(int(img.get("width_px") or 1), 1)
    h_img = max(int(img.get("height_px") or 1), 1)
    s = width_px / w_img
    h_px = int(round(h_img * s))
    pad = 30
    kc, kr = ("dcol_px", "drow_px") if which == "rigorous" else ("rpc_dcol_px", "rpc_drow_px")
    pts = [(p, "gcp") for p in report["gcps"]] + [(p, "check") for p in report["check_points"]]
    lengths = [
        math.hypot(p[kc], p[kr])
        for p, _ in pts
        if _num(p.get(kc)) is not None and _num(p.get(kr)) is not None and "col" in p
    ]
    longest = max(lengths) if lengths else 1.0
    bar_px = _nice(longest)
    exag = 0.06 * width_px / max(longest, 1e-12)
    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width_px + 2 * pad}" '
        f'height="{h_px + 2 * pad + 30}" viewBox="0 0 {width_px + 2 * pad} {h_px + 2 * pad + 30}" '
        'font-family="sans-serif" font-size="11">',
        f'<rect x="{pad}" y="{pad}" width="{width_px}" height="{h_px}" fill="#f7f7f7" stroke="#555"/>',
        f'<text x="{pad}" y="{pad - 10}">Image residuals ({html.escape(which)} model), '
        f"{w_img} × {h_img} px</text>",
    ]
    colours = {"gcp": "#1f5fbf", "check": "#e07000"}
    for p, kind in pts:
        if "col" not in p or _num(p.get(kc)) is None or _num(p.get(kr)) is None:
            continue
        x = pad + p["col"] * s
        y = pad + p["row"] * s
        x2 = x + p[kc] * exag
        y2 = y + p[kr] * exag
        c = colours[kind]
        out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="2.5" fill="{c}"/>')
        out.append(
            f'<line x1="{x:.1f}" y1="{y:.1f}" x2="{x2:.1f}" y2="{y2:.1f}" stroke="{c}" stroke-width="1.6"/>'
        )
        length = math.hypot(x2 - x, y2 - y)
        if length > 3:  # arrowhead as a polygon (SVG markers are not drawn by every renderer)
            ux, uy = (x2 - x) / length, (y2 - y) / length
            hl = min(7.0, 0.4 * length)
            bx, by = x2 - hl * ux, y2 - hl * uy
            pts_head = [
                (x2, y2),
                (bx - 0.5 * hl * uy, by + 0.5 * hl * ux),
                (bx + 0.5 * hl * uy, by - 0.5 * hl * ux),
            ]
            out.append(
                '<polygon points="'
                + " ".join(f"{px_:.1f},{py_:.1f}" for px_, py_ in pts_head)
                + f'" fill="{c}"/>'
            )
        out.append(f'<text x="{x + 4:.1f}" y="{y - 4:.1f}" fill="{c}">{html.escape(str(p["id"]))}</text>')
    yb = pad + h_px + 22
    out.append(
        f'<line x1="{pad}" y1="{yb}" x2="{pad + bar_px * exag:.1f}" y2="{yb}" '
        'stroke="#000" stroke-width="2"/>'
    )
    out.append(
        f'<text x="{pad + bar_px * exag + 8:.1f}" y="{yb + 4}">{bar_px:g} px residual  '
        f'<tspan fill="{colours["gcp"]}">● GCP</tspan>  '
        f'<tspan fill="{colours["check"]}">● check point</tspan>'
        "</text>"
    )
    out.append("</svg>")
    return "\n".join(out)


def _nice(v: float) -> float:
    """A round number in [v/2, v] for the scale bar (1, 2, 5 × 10^k)."""
    if not v or not math.isfinite(v):
        return 1.0
    e = math.floor(math.log10(v))
    for m in (1, 2, 5, 10):
        if m * 10**e >= v * 0.5:
            return float(m * 10**e)
    return float(10 ** (e + 1))


# ------------------------------------------------------------------------ HTML
def _cell(report: dict, path: str, digits: int = 3) -> str:
    v = _get(report, path)
    return f'<td class="num" data-key="{html.escape(path)}">{_fmt(v, digits)}</td>'


def _get(d, path: str):
    cur = d
    for part in path.split("."):
        if cur is None:
            return None
        if isinstance(cur, list):
            cur = cur[int(part)]
        else:
            cur = cur.get(part)
    return cur


CSS = """
body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}
table{border-collapse:collapse;margin:0.5em 0 1.5em}
th,td{border:1px solid #bbb;padding:3px 8px}
th{background:#eee}
td.num{text-align:right;font-variant-numeric:tabular-nums}
caption{text-align:left;font-weight:bold;padding:4px 0}
.note{color:#666;font-size:90%}
"""


def _span(key: str, value, digits: int) -> str:
    return f'<span data-key="{key}">{_fmt(value, digits)}</span>'


def _geometry_html(report: dict) -> list[str]:
    """The frame (and the flat frame's cost) and the atmospheric refraction, with units."""
    esc = html.escape
    geo = report.get("geometry") or {}
    out = []
    if geo.get("frame"):
        out.append(f"<p id='frame'>Object frame: <b>{esc(str(geo.get('frame_label') or geo['frame']))}</b>.")
        cost = geo.get("flat_frame_cost")
        if cost:
            where = "on the DEM" if cost.get("heights") == "dem" else "over the height range"
            out.append(
                f"{' <b>WARNING</b>:' if cost.get('warning') else ''} Its geometric cost for this photo "
                "(against the rigorous ENU frame, same GCPs, over the footprint "
                f"{where}): up to "
                + _span("geometry.flat_frame_cost.max_m", cost.get("max_m"), 3)
                + " m = "
                + _span("geometry.flat_frame_cost.max_gsd", cost.get("max_gsd"), 2)
                + " GSD (RMS "
                + _span("geometry.flat_frame_cost.rms_m", cost.get("rms_m"), 3)
                + " m)."
            )
        out.append("</p>")
    refr = geo.get("refraction")
    if refr:
        out.append(
            "<p id='refraction'>Atmospheric refraction ("
            f"{esc(str(refr.get('model')))}): K = "
            + _span("geometry.refraction.k_urad", refr.get("k_urad"), 1)
            + " µrad, at the image edge "
            + _span("geometry.refraction.edge_um", refr.get("edge_um"), 1)
            + " µm = "
            + _span("geometry.refraction.edge_px", refr.get("edge_px"), 2)
            + " px; "
            f"{'corrected' if refr.get('applied') else '<b>not corrected</b>'}.</p>"
        )
    return out


def render_html(report: dict, svg: str | None = None) -> str:
    """The HTML report: accuracy table, residual picture, EO table, interior, per-point residuals."""
    esc = html.escape
    img = report["image"]
    parts = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'>",
        f"<title>RPC Ortho report — {esc(os.path.basename(img.get('path') or ''))}</title>",
        f"<style>{CSS}</style></head><body>",
        "<h1>RPC Ortho accuracy report</h1>",
        f"<p>Image <code>{esc(img.get('path') or '')}</code>, {img.get('width_px')} × "
        f"{img.get('height_px')} px; created {esc(report.get('created_utc', ''))}.</p>",
    ]
    sc = report.get("scale") or {}
    parts.append(
        "<p>Approximate image scale 1:"
        f'<span data-key="scale.image_scale">{_fmt(sc.get("image_scale"), 0)}</span>, '
        f'GSD <span data-key="scale.gsd_m">{_fmt(sc.get("gsd_m"))}</span> m.</p>'
    )
    parts.extend(_geometry_html(report))
    parts.append(f'<table id="accuracy"><caption>{esc(ACCURACY_CAPTION)}</caption>')
    parts.append(
        "<tr><th></th><th>points</th><th>RMSE<sub>x</sub> (m)</th><th>RMSE<sub>y</sub> (m)</th>"
        "<th>RMSE<sub>r</sub> (m)</th><th>95 % horizontal (m)</th><th>RMS (px)</th><th>RMS (GSD)</th></tr>"
    )
    for key, label in ACCURACY_LABELS:
        row = report["accuracy"].get(key)
        if row is None:
            parts.append(
                f"<tr><th>{esc(label)}</th><td colspan='7' class='note'>not measured"
                + (" — run Orthorectify" if key == "ortho" else "")
                + "</td></tr>"
            )
            continue
        parts.append(
            f"<tr><th>{esc(label)}</th>"
            f'<td class="num" data-key="accuracy.{key}.count">{row.get("count")}</td>'
            + "".join(
                _cell(report, f"accuracy.{key}.{k}")
                # RMSE_r is rms_m (= rmse_r_m), the key the table has always carried
                for k in ("rmse_x_m", "rmse_y_m", "rms_m", "accuracy_r95_m", "rms_px", "rms_gsd")
            )
            + "</tr>"
        )
    parts.append("</table>")
    parts.append(f"<p class='note'>95 % horizontal accuracy: {esc(ASPRS_R95_FORMULA)}.</p>")
    orow = report["accuracy"].get("ortho") or {}
    if orow.get("source"):
        parts.append(f"<p class='note'>Orthophoto row: {esc(str(orow['source']))}.</p>")
    grid = (report.get("rpc") or {}).get("check_grid")
    rpc = report.get("rpc") or {}
    if rpc:
        parts.append(
            f"<p>RPC: method <b>{esc(str(rpc.get('method')))}</b>, order {rpc.get('order')}, "
            f"lens distortion {'included' if rpc.get('use_distortion') else 'not included'}, heights "
            f'<span data-key="rpc.height_min_m">{_fmt(rpc.get("height_min_m"), 1)}</span>–'
            f'<span data-key="rpc.height_max_m">{_fmt(rpc.get("height_max_m"), 1)}</span> m.'
        )
        if grid:
            parts.append(
                " RPC vs rigorous model on an independent check grid: RMS "
                f'<span data-key="rpc.check_grid.rms_px">{_fmt(grid.get("rms_px"), 5)}</span> px, max '
                f'<span data-key="rpc.check_grid.max_px">{_fmt(grid.get("max_px"), 5)}</span> px.'
            )
        lam = _num(rpc.get("regularization"))
        if lam:
            guard = " (artefact guard: the unregularized fit came near a pole)"
            parts.append(
                f" Tikhonov regularization λ = {lam:g}{guard if rpc.get('artefact_guard_triggered') else ''}."
            )
        parts.append("</p>")
    if svg is None:
        svg = residual_svg(report)
    parts.append("<h2>Residual vectors</h2>")
    parts.append(svg)
    eo = report.get("exterior")
    if eo:
        parts.append('<table id="exterior"><caption>Exterior orientation')
        parts.append(f" ({esc(str(eo.get('crs') or 'object frame'))})</caption>")
        parts.append("<tr><th>parameter</th><th>value</th><th>σ</th><th>unit</th></tr>")
        for k, label, unit, digits in (
            ("x0_m", "X0", "m", 3),
            ("y0_m", "Y0", "m", 3),
            ("z0_m", "Z0", "m", 3),
            ("omega_deg", "ω", "°", 5),
            ("phi_deg", "φ", "°", 5),
            ("kappa_deg", "κ", "°", 5),
        ):
            parts.append(
                f"<tr><th>{label}</th>"
                + _cell(report, f"exterior.{k}", digits)
                + _cell(report, f"exterior.std.{k}", digits)
                + f"<td>{unit}</td></tr>"
            )
        parts.append("</table>")
        cc = eo.get("centre_in_object_crs") or {}
        cg = eo.get("centre_geographic") or {}
        if cc or cg:
            parts.append('<table id="centre"><caption>Projection centre</caption>')
            if cc:
                cells = "".join(
                    f"<td>{esc(k.split('_')[0])} ({'m' if k.endswith('_m') else '°'})</td>"
                    + _cell(report, f"exterior.centre_in_object_crs.{k}", 3 if k.endswith("_m") else 8)
                    for k in cc
                )
                parts.append(f"<tr><th>{esc(str(eo.get('object_crs') or ''))}</th>{cells}</tr>")
            if cg:
                hk = "ellipsoidal h" if eo.get("frame") == "enu" else "h as the GCPs give it"
                parts.append(
                    f"<tr><th>geographic (lon °, lat °, {hk} m)</th><td>lon</td>"
                    + _cell(report, "exterior.centre_geographic.lon_deg", 8)
                    + "<td>lat</td>"
                    + _cell(report, "exterior.centre_geographic.lat_deg", 8)
                    + "<td>h</td>"
                    + _cell(report, "exterior.centre_geographic.h_m", 3)
                    + "</tr>"
                )
            parts.append("</table>")
        if eo.get("angles_frame"):
            parts.append(f"<p class='note'>ω, φ, κ and X0, Y0, Z0: {esc(str(eo['angles_frame']))}.</p>")
        parts.append(
            f'<p>σ0 = <span data-key="exterior.sigma0_um">{_fmt(eo.get("sigma0_um"))}</span> µm, '
            f"redundancy {eo.get('redundancy')}, {eo.get('iterations')} iterations.</p>"
        )
    io = report.get("interior")
    if io:
        parts.append('<table id="interior"><caption>Interior orientation (fiducials, ')
        parts.append(f"{esc(str(io.get('model')))})</caption>")
        parts.append(
            "<tr><th>mark</th><th>dξ (µm)</th><th>dη (µm)</th><th>dcol (px)</th><th>drow (px)</th></tr>"
        )
        for i, m in enumerate(io.get("marks") or []):
            parts.append(
                f"<tr><th>{esc(str(m.get('id')))}</th>"
                + "".join(
                    _cell(report, f"interior.marks.{i}.{k}", 2)
                    for k in ("dxi_um", "deta_um", "dcol_px", "drow_px")
                )
                + "</tr>"
            )
        parts.append("</table>")
        parts.append(
            f'<p>RMS <span data-key="interior.rms_um">{_fmt(io.get("rms_um"), 2)}</span> µm = '
            f'<span data-key="interior.rms_px">{_fmt(io.get("rms_px"), 3)}</span> px; σ0 '
            f'<span data-key="interior.sigma0_um">{_fmt(io.get("sigma0_um"), 2)}</span> µm; scan pixel '
            f'<span data-key="interior.pixel_size_um">{_fmt(io.get("pixel_size_um"), 3)}</span> µm'
            f"{'; the scan is MIRRORED' if io.get('mirrored') else ''}.</p>"
        )
    for key, title in (("gcps", "Ground control points"), ("check_points", "Check points (not adjusted)")):
        pts = report.get(key) or []
        if not pts:
            continue
        cols = [
            ("dcol_px", "dcol rig. (px)"),
            ("drow_px", "drow rig. (px)"),
            ("dx_m", "dX rig. (m)"),
            ("dy_m", "dY rig. (m)"),
            ("rpc_dcol_px", "dcol RPC (px)"),
            ("rpc_drow_px", "drow RPC (px)"),
            ("ortho_dx_m", "dX ortho (m)"),
            ("ortho_dy_m", "dY ortho (m)"),
        ]
        cols = [c for c in cols if any(_num(p.get(c[0])) is not None for p in pts)]
        parts.append(f'<table id="{key}"><caption>{title}</caption><tr><th>id</th>')
        parts.append("".join(f"<th>{esc(h)}</th>" for _, h in cols) + "<th>flag</th></tr>")
        for i, p in enumerate(pts):
            flag = "blunder?" if p.get("blunder") else ""
            parts.append(
                f"<tr><th>{esc(str(p.get('id')))}</th>"
                + "".join(_cell(report, f"{key}.{i}.{k}", 3) for k, _ in cols)
                + f"<td>{flag}</td></tr>"
            )
        parts.append("</table>")
    for n in report.get("notes") or []:
        parts.append(f"<p class='note'>{esc(str(n))}</p>")
    parts.append(
        "<p class='note'>Image residuals are computed minus measured (px); ground residuals dX, dY "
        "are surveyed minus intersected (rigorous, RPC) or surveyed minus the position on the "
        "orthophoto (ortho). No occlusion handling in the ortho.</p>"
    )
    parts.append("</body></html>")
    return "\n".join(parts)


def _atomic_write(path: str, text: str) -> None:
    """UTF-8 `text` to `path` atomically, with core.project's writer (fsync, the umask's
    permissions for a new file); raises OSError."""
    write_atomically(os.path.abspath(path), text.encode("utf-8"))


def write_report(
    report: dict, json_path: str | None, html_path: str | None, svg_path: str | None = None
) -> None:
    """Write the JSON, HTML and (optionally) a standalone SVG, each atomically."""
    report.update(sanitize(report))
    svg = residual_svg(report)
    if svg_path:
        report["outputs"]["residual_svg"] = svg_path
    if json_path:
        report["outputs"]["json_report"] = json_path
    if html_path:
        report["outputs"]["html_report"] = html_path
    if json_path:
        _atomic_write(json_path, json.dumps(report, indent=2, allow_nan=False))
    if html_path:
        _atomic_write(html_path, render_html(report, svg))
    if svg_path:
        _atomic_write(svg_path, svg)


def sanitize(obj):
    """Replace NaN/inf by None and numpy scalars by Python numbers, recursively."""
    if isinstance(obj, dict):
        return {k: sanitize(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [sanitize(v) for v in obj]
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return _num(obj)
    if isinstance(obj, np.ndarray):
        return sanitize(obj.tolist())
    return obj


# ------------------------------------------------------- from the core's results
_EO_KEYS = ("x0_m", "y0_m", "z0_m", "omega_deg", "phi_deg", "kappa_deg")


def report_from_orientation(orientation: dict, project=None) -> dict:
    """A report from `core.orientation.orientation_report(solution)` (the rigorous part).

    `project` (core.project.Project) adds each point's measured pixel position, which
    the residual picture needs.
    """
    img = orientation.get("image") or {}
    rep = new_report(img.get("path", ""), img.get("width_px", 0), img.get("height_px", 0))
    io = orientation.get("interior") or {}
    rep["interior"] = {
        "model": io.get("model"),
        "rms_um": io.get("rms_um"),
        "rms_px": io.get("rms_px"),
        "sigma0_um": io.get("sigma0_um"),
        "pixel_size_um": io.get("pixel_size_um"),
        "redundancy": io.get("redundancy"),
        "mirrored": io.get("mirrored"),
        "marks": [
            {k: f.get(k) for k in ("id", "dxi_um", "deta_um", "dcol_px", "drow_px")}
            for f in io.get("fiducials") or []
        ],
    }
    eo = orientation.get("exterior") or {}
    rep["exterior"] = {k: eo.get(k) for k in _EO_KEYS}
    fr = eo.get("frame") or {}
    enu = fr.get("kind") == "enu"
    origin = None
    if enu:
        origin = {k: fr.get("origin_" + k) for k in ("lon_deg", "lat_deg", "h_m")}
    rep["exterior"].update(
        # the frame x0_m/y0_m/z0_m and the angles are in (not the object CRS when ENU)
        crs=(
            "local ENU frame (origin lon {:.6f}°, lat {:.6f}°, h {:.1f} m)".format(
                *(v if v is not None else float("nan") for v in origin.values())
            )
            if enu
            else fr.get("object_crs")
        ),
        object_crs=fr.get("object_crs"),
        frame=fr.get("kind"),
        frame_origin=origin,
        centre_geographic=eo.get("centre_geographic"),
        angles_frame=eo.get("angles_frame"),
        heights=eo.get("heights"),
        std={k: eo.get("sigma_" + k) for k in _EO_KEYS},
        sigma0_um=eo.get("sigma0_um"),
        iterations=eo.get("iterations"),
        redundancy=eo.get("redundancy"),
        rotation_matrix=eo.get("rotation_matrix"),
        centre_in_object_crs=eo.get("centre_in_object_crs"),
    )
    cost = fr.get("flat_frame_cost")
    if cost:
        cost = dict(cost, warning=bool((cost.get("max_gsd") or 0.0) > (cost.get("warn_above_gsd") or 0.0)))
    rep["geometry"] = {
        "frame": fr.get("kind"),
        "frame_label": fr.get("label"),
        "flat_frame_cost": cost,
        "refraction": orientation.get("refraction"),
    }
    scale = eo.get("image_scale_number")
    px_um = io.get("pixel_size_um")
    rep["scale"] = {
        "image_scale": scale,
        "gsd_m": (scale * px_um * 1e-6) if (scale and px_um) else None,
    }
    pix = {}
    if project is not None:
        pix = {g.id: (g.col, g.row) for g in project.gcps}
    for key, src in (("gcps", "gcps"), ("check_points", "checks")):
        for r in eo.get(src) or []:
            p = {
                k: r.get(k)
                for k in (
                    "id",
                    "dxi_um",
                    "deta_um",
                    "dcol_px",
                    "drow_px",
                    "dx_m",
                    "dy_m",
                    "standardized",
                    "blunder",
                )
            }
            if r["id"] in pix:
                p["col"], p["row"] = (float(v) for v in pix[r["id"]])
            rep[key].append(p)
    rep["notes"].extend(orientation.get("warnings") or [])
    return fill_accuracy(rep)


def add_rpc_residuals(report: dict, rpc, frame, points, gsd_m: float | None = None, crs=None) -> dict:
    """Per-point residuals through the RPC (in place), like the rigorous ones.

    `points`: objects with id, col, row, x, y, z (core.resection.GroundControlPoint, as
    `OrientationSolution.gcps` holds them), in `crs` (the object CRS) — or, with
    ``crs=None``, already in the frame's coordinates.  The ground goes through the same
    chain as the RPC's own ground: ``frame.from_crs`` then ``frame.to_geodetic`` (so an ENU
    frame's GCPs are not read as ENU coordinates).
    Image residual = RPC(ground) − measured pixel; ground residual = surveyed − the point
    where the measured pixel's RPC ray meets the height, in the frame's metres (east,
    north; the same sense and axes as the rigorous model's image residual × scale).
    """
    pts = list(points)
    if not pts:
        return report
    x = np.array([p.x for p in pts], float)
    y = np.array([p.y for p in pts], float)
    z = np.array([p.z for p in pts], float)
    col = np.array([p.col for p in pts], float)
    row = np.array([p.row for p in pts], float)
    if crs is not None:
        x, y, z = (np.asarray(v, float) for v in frame.from_crs(x, y, z, crs))
    lon, lat, h = frame.to_geodetic(x, y, z)
    c_rpc, r_rpc = rpc.ground_to_pixel(lon, lat, h)
    lon_m, lat_m = rpc.pixel_to_ground(col, row, h)
    xm, ym, _ = frame.from_geodetic(lon_m, lat_m, h)
    by_id = {p["id"]: p for p in report["gcps"] + report["check_points"]}
    for i, p in enumerate(pts):
        d = by_id.get(p.id)
        if d is None:
            continue
        d["rpc_dcol_px"] = _num(c_rpc[i] - col[i])
        d["rpc_drow_px"] = _num(r_rpc[i] - row[i])
        d["rpc_dx_m"] = _num(x[i] - xm[i])
        d["rpc_dy_m"] = _num(y[i] - ym[i])
        d.setdefault("col", float(col[i]))
        d.setdefault("row", float(row[i]))
    return fill_accuracy(report)


def add_rpc_fit(
    report: dict, fit, height_range, use_distortion: bool, method_label: str | None = None
) -> dict:
    """Record the RPC fit (core.rpc_fit.RpcFit) and its check-grid fidelity (in place)."""
    rpc = fit.rpc
    report["rpc"] = {
        "method": method_label or fit.method,
        "order": int(fit.order),
        "use_distortion": bool(use_distortion),
        "height_min_m": _num(height_range[0]),
        "height_max_m": _num(height_range[1]),
        "check_grid": {
            "rms_px": _num(fit.rms_px),
            "max_px": _num(fit.max_px),
            "points": int(fit.n_check),
        },
        "fit_rms_px": _num(fit.fit_rms_px),
        "fit_points": int(fit.n_fit),
        "min_denominator": _num(fit.min_denominator),
        # the Tikhonov λ actually used: the caller's, or the artefact guard's when its refit was kept
        "regularization": _num(getattr(fit, "regularization", None)),
        "artefact_guard_triggered": bool(getattr(fit, "guard_triggered", False)),
        "refined": bool(getattr(fit, "refined", False)),
        "err_bias_m": _num(rpc.err_bias_m),
        "err_rand_m": _num(rpc.err_rand_m),
        "fit_seconds": _num(fit.seconds),
        "warnings": [str(w) for w in fit.warnings],
    }
    return report
