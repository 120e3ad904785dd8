"""The report of an RPC refinement (Refine RPC with GCPs, issue 13): JSON payload from
core.project.rpc_refinement, rendered as an HTML page with the residual vectors before and after
(core.report's residual picture) and written atomically.  Every number in the tables carries the
JSON path it comes from (``data-key``), as in the accuracy report."""

from __future__ import annotations

import html
import json
import os

from .accuracy import _fmt
from .contents import _atomic_write, sanitize
from .page import CSS, residual_svg

__all__ = ["refinement_html", "refinement_svgs", "write_refinement_report"]


def _svg_report(payload: dict, stage: str) -> dict:
    """The points of one stage ("before": the RPC as given, "after": refined) in the shape
    `residual_svg` draws (GCPs blue, check points orange; excluded points left out)."""
    pts = payload["refinement"]["points"]

    def rows(role):
        return [
            {"id": p["id"], "col": p["col_px"], "row": p["row_px"],
             "dcol_px": p[stage]["dcol_px"], "drow_px": p[stage]["drow_px"]}
            for p in pts if p["role"] == role
        ]  # fmt: skip

    return {"image": payload["image"], "gcps": rows("fit"), "check_points": rows("check")}


def refinement_svgs(payload: dict, width_px: int = 560) -> tuple[str, str]:
    """The residual pictures (SVG) before and after the refinement."""
    before = residual_svg(_svg_report(payload, "before"), width_px, which="rigorous", label="RPC as given")
    after = residual_svg(_svg_report(payload, "after"), width_px, which="rigorous", label="refined RPC")
    return before, after


def _span(path: str, value, digits: int = 3) -> str:
    return f'<span data-key="{html.escape(path)}">{_fmt(value, digits)}</span>'


def _summary_html(p: dict) -> list[str]:
    r = p["refinement"]
    rows = [
        ("Correction model", html.escape(str(r["model"]).replace("_", " + "))),
        ("GCPs fitted / check points / not used",
         f"{_span('refinement.n_fit', r['n_fit'], 0)} / {_span('refinement.n_check', r['n_check'], 0)} / "
         f"{_span('refinement.n_excluded', r['n_excluded'], 0)}"),
        ("σ0 (px)", _span("refinement.sigma0_px", r["sigma0_px"]) + f" ({html.escape(r['sigma_source'])})"),
        ("Fit RMS before → after (px)",
         f"{_span('refinement.fit_rms_before_px', r['fit_rms_before_px'])} → "
         f"{_span('refinement.fit_rms_after_px', r['fit_rms_after_px'])}"),
        ("Check-point RMS before → after (px)",
         f"{_span('refinement.check_rms_before_px', r['check_rms_before_px'])} → "
         f"{_span('refinement.check_rms_after_px', r['check_rms_after_px'])} "
         f"({_span('refinement.check_rms_after_m', r['check_rms_after_m'])} m)"),
        ("Leave-one-out RMS (px, m)",
         f"{_span('refinement.loo_rms_px', r['loo_rms_px'])} px, "
         f"{_span('refinement.loo_rms_m', r['loo_rms_m'])} m"),
    ]  # fmt: skip
    out = ["<h2>Refinement</h2>", "<table>"]
    out += [f"<tr><th>{k}</th><td>{v}</td></tr>" for k, v in rows]
    out.append("</table>")
    out.append("<h3>Correction parameters</h3><table><tr><th>Parameter</th><th>Axis</th><th>Term</th>"
               "<th>Value</th><th>σ</th><th>Unit</th></tr>")  # fmt: skip
    for i, q in enumerate(r["parameters"]):
        out.append(
            f"<tr><td>{html.escape(q['name'])}</td><td>{q['axis']}</td><td>{html.escape(q['term'])}</td>"
            f"<td>{_span(f'refinement.parameters.{i}.value', q['value'], 4)}</td>"
            f"<td>{_span(f'refinement.parameters.{i}.std', q['std'], 4)}</td>"
            f"<td>{html.escape(q['unit'])}</td></tr>"
        )
    out.append("</table>")
    out.append(f"<p class='note'>{html.escape(r['correction']['formula'])}</p>")
    return out


def _refit_html(p: dict) -> list[str]:
    f = p["refined_rpc"]
    return [
        "<h2>Refined RPC00B</h2><table>",
        f"<tr><th>Order</th><td>{_span('refined_rpc.order', f['order'], 0)}</td></tr>",
        "<tr><th>Refit vs refined model, check grid RMS / max (px)</th><td>"
        f"{_span('refined_rpc.check_grid_rms_px', f['check_grid_rms_px'], 6)} / "
        f"{_span('refined_rpc.check_grid_max_px', f['check_grid_max_px'], 6)}</td></tr>",
        "<tr><th>GDAL's RPC transformer vs refined model, max (px)</th><td>"
        f"{_span('refined_rpc.gdal_max_px', f['gdal_max_px'], 6)} (inverse "
        f"{_span('refined_rpc.gdal_inverse_max_px', f['gdal_inverse_max_px'], 6)})</td></tr>",
        "<tr><th>Heights (m)</th><td>"
        f"{_span('refined_rpc.height_min_m', f['height_min_m'], 1)} … "
        f"{_span('refined_rpc.height_max_m', f['height_max_m'], 1)}</td></tr>",
        "</table>",
    ]


def _pair(key: str, d: dict, a: str, b: str, digits: int = 3) -> str:
    return f"{_span(f'{key}.{a}', d[a], digits)}, {_span(f'{key}.{b}', d[b], digits)}"


def _points_html(p: dict) -> list[str]:
    out = [
        "<h2>GCP residuals (computed − measured)</h2><table><tr><th>Id</th><th>Role</th>"
        "<th>Before dcol, drow (px)</th><th>Before (m)</th><th>After dcol, drow (px)</th>"
        "<th>After (m)</th><th>Standardized</th><th>Leave-one-out (px)</th><th>Blunder</th></tr>"
    ]
    for i, q in enumerate(p["refinement"]["points"]):
        k = f"refinement.points.{i}"
        b, a, s = q["before"], q["after"], q["standardized"]
        out.append(
            f"<tr><td>{html.escape(str(q['id']))}</td><td>{q['role']}</td>"
            f"<td>{_pair(k + '.before', b, 'dcol_px', 'drow_px')}</td>"
            f"<td>{_span(k + '.before.m', b['m'], 2)}</td>"
            f"<td>{_pair(k + '.after', a, 'dcol_px', 'drow_px')}</td>"
            f"<td>{_span(k + '.after.m', a['m'], 2)}</td>"
            f"<td>{_pair(k + '.standardized', s, 'col', 'row', 2)}</td>"
            f"<td>{_span(k + '.leave_one_out_px', q['leave_one_out_px'])}</td>"
            f"<td>{'yes' if q['blunder'] else ''}</td></tr>"
        )
    out.append("</table>")
    return out


def refinement_html(payload: dict) -> str:
    """The HTML page of a refinement report."""
    esc = html.escape
    img = payload["image"]
    before, after = refinement_svgs(payload)
    h = payload.get("heights") or {}
    parts = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'>",
        f"<title>RPC refinement — {esc(os.path.basename(img.get('path') or ''))}</title>",
        f"<style>{CSS}</style></head><body>",
        "<h1>RPC refinement with GCPs</h1>",
        f"<p>Image <code>{esc(img.get('path') or '')}</code>, "
        f"{img.get('width_px')} × {img.get('height_px')} px; "
        f"refined VRT <code>{esc((payload.get('outputs') or {}).get('refined_vrt') or '')}</code>; created "
        f"{esc(payload.get('created_utc', ''))}.</p>",
        f"<p>GCP heights {esc(str(h.get('gcp_heights')))}, RPC heights {esc(str(h.get('rpc_heights')))}"
        + (f", geoid {esc(str(h['geoid']))}" if h.get("geoid") else "")
        + ".</p>",
    ]
    parts += _summary_html(payload)
    parts += ["<h2>Residual vectors before and after</h2>", before, after]
    parts += _refit_html(payload)
    parts += _points_html(payload)
    for n in payload.get("notes") or []:
        parts.append(f"<p class='note'>{esc(str(n))}</p>")
    parts.append("</body></html>")
    return "\n".join(parts)


def write_refinement_report(payload: dict, json_path: str | None, html_path: str | None) -> dict:
    """Write the JSON and the HTML (each atomically); returns the sanitized payload."""
    clean = sanitize(payload)
    outputs = clean.setdefault("outputs", {})
    if json_path:
        outputs["json_report"] = json_path
    if html_path:
        outputs["html_report"] = html_path
    if json_path:
        _atomic_write(json_path, json.dumps(clean, indent=2, allow_nan=False))
    if html_path:
        _atomic_write(html_path, refinement_html(clean))
    return clean
