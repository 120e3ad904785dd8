"""The report's HTML page and its residual-vector SVG, rendered from the JSON report; every number
in the page's tables carries the JSON path it comes from (``data-key="a.b.c"``)."""

from __future__ import annotations

import html
import math
import os

from .accuracy import ACCURACY_CAPTION, ACCURACY_LABELS, ASPRS_R95_FORMULA, _fmt, _num


# ------------------------------------------------------------------------- SVG
def residual_svg(report: dict, width_px: int = 640, which: str = "rigorous", label: str | None = None) -> str:
    """Residual vectors over the image frame: GCPs (blue) and check points (orange).

    Vectors are the rigorous-model (or `which="rpc"`) image residuals in pixels,
    exaggerated so that the longest is 6 % of the picture width; the scale bar says how many
    pixels an arrow of that length means.  ``label``: the model named in the title (default
    ``which``'s "rigorous model" / "rpc model").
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
        f'<text x="{pad}" y="{pad - 10}">Image residuals ({html.escape(label or which + " model")}), '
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


def _spans(prefix: str, values: dict, pieces) -> str:
    """Text pieces and (key, digits) numbers, each number a span of data-key `prefix`.key."""
    return "".join(
        p if isinstance(p, str) else _span(f"{prefix}.{p[0]}", values.get(p[0]), p[1]) for p in pieces
    )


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
                + _spans(
                    "geometry.flat_frame_cost",
                    cost,
                    (("max_m", 3), " m = ", ("max_gsd", 2), " GSD (RMS ", ("rms_m", 3), " m)."),
                )
            )
        out.append("</p>")
    refr = geo.get("refraction")
    if refr:
        out.append(
            "<p id='refraction'>Atmospheric refraction ("
            f"{esc(str(refr.get('model')))}): K = "
            + _spans(
                "geometry.refraction",
                refr,
                (
                    ("k_urad", 1),
                    " µrad, at the image edge ",
                    ("edge_um", 1),
                    " µm = ",
                    ("edge_px", 2),
                    " px; ",
                ),
            )
            + f"{'corrected' if refr.get('applied') else '<b>not corrected</b>'}.</p>"
        )
    return out


def _head_html(report: dict) -> list[str]:
    """The page's head, title, image and scale."""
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
    return parts


def _accuracy_html(report: dict) -> list[str]:
    """The accuracy table (the rows of `ACCURACY_LABELS`) and its notes."""
    esc = html.escape
    parts = []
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
    return parts


def _rpc_html(report: dict) -> list[str]:
    """The RPC fit: method, order, heights, check grid, regularization."""
    esc = html.escape
    parts = []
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
    return parts


def _exterior_html(report: dict) -> list[str]:
    """The exterior orientation table, the projection centre, σ0."""
    esc = html.escape
    parts = []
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
        parts += _known_html(report)
    return parts


def _known_html(report: dict) -> list[str]:
    """The known exterior orientation (in the frame) and resected − known, when there is one."""
    known = (report.get("exterior") or {}).get("known")
    if not known:
        return []
    esc = html.escape
    given = known.get("as_given") or {}
    diff = known.get("resected_minus_known")
    parts = [
        '<table id="known"><caption>Known exterior orientation '
        f"({esc(str(given.get('convention')))}, {esc(str(given.get('crs')))}; used as the "
        f"{esc(str(known.get('used_as')))})</caption>",
        "<tr><th>parameter</th><th>known (frame)</th><th>resected − known</th><th>unit</th></tr>",
    ]
    for k, d, label, unit, digits in (
        ("x0_m", "dx0_m", "X0", "m", 3),
        ("y0_m", "dy0_m", "Y0", "m", 3),
        ("z0_m", "dz0_m", "Z0", "m", 3),
        ("omega_deg", "domega_deg", "ω", "°", 5),
        ("phi_deg", "dphi_deg", "φ", "°", 5),
        ("kappa_deg", "dkappa_deg", "κ", "°", 5),
    ):
        second = _cell(report, f"exterior.known.resected_minus_known.{d}", digits) if diff else "<td>—</td>"
        parts.append(
            f"<tr><th>{label}</th>"
            + _cell(report, f"exterior.known.in_frame.{k}", digits)
            + second
            + f"<td>{unit}</td></tr>"
        )
    parts.append("</table>")
    return parts


def _interior_html(report: dict) -> list[str]:
    """The interior orientation: residuals at the marks, RMS, pixel size."""
    esc = html.escape
    parts = []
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
    return parts


def _points_html(report: dict) -> list[str]:
    """The per-point residuals of the GCPs and of the check points."""
    esc = html.escape
    parts = []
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
    return parts


def render_html(report: dict, svg: str | None = None) -> str:
    """The HTML report: accuracy table, residual picture, EO table, interior, per-point residuals."""
    parts = _head_html(report)
    parts.extend(_geometry_html(report))
    parts.extend(_accuracy_html(report))
    parts.extend(_rpc_html(report))
    if svg is None:
        svg = residual_svg(report)
    parts.append("<h2>Residual vectors</h2>")
    parts.append(svg)
    parts.extend(_exterior_html(report))
    parts.extend(_interior_html(report))
    parts.extend(_points_html(report))
    esc = html.escape
    for n in report.get("notes") or []:
        parts.append(f"<p class='note'>{esc(str(n))}</p>")
    parts.append(
        "<p class='note'>Image residuals are computed minus measured (px); ground residuals dX, dY "
        "are surveyed minus intersected (rigorous, RPC) or surveyed minus the position on the "
        "orthophoto (ortho). No occlusion handling in the ortho.</p>"
    )
    parts.append("</body></html>")
    return "\n".join(parts)
