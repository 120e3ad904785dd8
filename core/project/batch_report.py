"""The summary report of a batch run (core/project/batch.py): one JSON and one HTML file.

JSON layout (``"format": "rpc_ortho.batch_report"``, version 1; units in the key names)::

    {"format", "version", "table", "camera", "crs", "heights", "angle_convention",
     "height_range_m": [lo, hi] | null (from the DEM), "dem", "rpc_order", "frame", "refraction",
     "use_distortion", "pixel_size_um",
     "counts": {"rows", "succeeded", "failed", "cancelled"}, "seconds" (the photos written),
     "photos": [{"line", "photo", "status": "ok" | "failed" | "cancelled", "output",
                 "check_grid_rms_px", "check_grid_max_px", "gdal_max_px", "gdal_points",
                 "convention", "angles_deg": [3 values as given], "frame",
                 "height_range_m": [lo, hi], "height_source": "given" | "DEM over the footprint",
                 "seconds" (wall time of the photo),
                 "width_px", "height_px", "warnings",
                 "stage", "field", "reason"}],          # the last three for failures
     "failures": [{"line", "photo", "stage", "field", "reason", "message"}]}

Every row of the table appears in ``photos`` in file order, exactly once.

A second run into the same report paths replaces only reports of this module, recognised by
their content (the JSON's ``"format"`` key first, the HTML's head: `is_own_report`); the
previous one is kept as ``<report>.bak``. Any other file of that name is never replaced
(`check_report_paths`: InputError naming it).
"""

from __future__ import annotations

import html
import json
import math
import os
import re

from ..errors import InputError
from .batch import BatchResult, BatchSettings
from .document import write_atomically

FORMAT = "rpc_ortho.batch_report"
VERSION = 1
HTML_HEAD = "<!DOCTYPE html><html><head><meta charset='utf-8'><title>RPC Ortho batch report</title>"
"""The first characters of every HTML report (`render_batch_html`): how a report is recognised."""
_JSON_HEAD = re.compile(rb'\A\s*\{\s*"format"\s*:\s*"' + re.escape(FORMAT.encode()) + rb'"')


def summary_report(
    result: BatchResult, settings: BatchSettings, table: str, camera: str, convention: str
) -> dict:
    """The JSON-safe summary dict of `result` (module docstring)."""
    photos = []
    for r in result.results:
        photos.append(
            {
                "line": r.row.line,
                "photo": r.row.photo,
                "status": "ok",
                "output": r.output,
                "check_grid_rms_px": r.check_grid_rms_px,
                "check_grid_max_px": r.check_grid_max_px,
                "gdal_max_px": r.gdal_max_px,
                "gdal_points": r.gdal_points,
                "convention": r.row.convention,
                "angles_deg": list(r.row.angles_deg),
                "frame": r.frame,
                "height_range_m": [float(v) for v in r.height_range_m],
                "height_source": r.height_source,
                "seconds": r.seconds,
                "width_px": r.width_px,
                "height_px": r.height_px,
                "warnings": list(r.warnings),
            }
        )
    failures = []
    for f in result.failures:
        status = "cancelled" if f.stage == "cancelled" else "failed"
        photos.append(
            {
                "line": f.line,
                "photo": f.photo,
                "status": status,
                "stage": f.stage,
                "field": f.field,
                "reason": f.reason,
            }
        )
        failures.append(
            {
                "line": f.line,
                "photo": f.photo,
                "stage": f.stage,
                "field": f.field,
                "reason": f.reason,
                "message": f.message(),
            }
        )
    photos.sort(key=lambda p: p["line"])
    cancelled = sum(1 for p in photos if p["status"] == "cancelled")
    return {
        "format": FORMAT,
        "version": VERSION,
        "table": table,
        "camera": camera,
        "crs": settings.crs,
        "heights": settings.heights,
        "angle_convention": convention,
        "height_range_m": None
        if settings.height_range_m is None
        else [float(v) for v in settings.height_range_m],
        "dem": settings.dem,
        "rpc_order": settings.order,
        "frame": settings.frame,
        "refraction": bool(settings.refraction),
        "use_distortion": bool(settings.use_distortion),
        "pixel_size_um": settings.pixel_size_um,
        "counts": {
            "rows": len(photos),
            "succeeded": result.succeeded,
            "failed": result.failed,
            "cancelled": cancelled,
        },
        "seconds": sum(r.seconds for r in result.results),
        "photos": photos,
        "failures": failures,
    }


def _clean(obj):
    """NaN/inf → None and numpy numbers → Python numbers, recursively (JSON-safe)."""
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if hasattr(obj, "item") and not isinstance(obj, (str, bytes)):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def _f(v, digits: int) -> str:
    return "" if v is None else f"{v:.{digits}f}"


def render_batch_html(report: dict) -> str:
    """The report as a standalone HTML page: the settings, the counts, one table row per photo
    (failures in red with their reason)."""
    e = html.escape
    c = report["counts"]
    terrain = (
        "terrain {:.1f} m – {:.1f} m".format(*report["height_range_m"])
        if report["height_range_m"]
        else "terrain from the DEM " + e(str(report["dem"])) + " over each footprint"
    )
    parts = [
        HTML_HEAD,
        "<style>body{font-family:sans-serif}td,th{padding:2px 8px;border-bottom:1px solid #ccc}"
        ".failed td{color:#a00}.cancelled td{color:#777}</style></head><body>",
        "<h1>RPC Ortho batch report</h1>",
        f"<p>Photo table: {e(report['table'])}<br>Camera: {e(report['camera'])}<br>"
        f"CRS: {e(str(report['crs']))}; heights: {e(report['heights'])}; angles: "
        f"{e(report['angle_convention'])}; frame {e(report['frame'])}; "
        f"{terrain}; RPC order {report['rpc_order']}; "
        f"refraction {'on' if report['refraction'] else 'off'}</p>",
        f"<p id='counts'>{c['rows']} photos: <b>{c['succeeded']} succeeded</b>, "
        f"<b>{c['failed']} failed</b>, {c['cancelled']} cancelled (not run); "
        f"{report['seconds']:.1f} s for the photos written.</p>",
        "<table><tr><th>line</th><th>photo</th><th>status</th><th>VRT / reason</th>"
        "<th>check grid max (px)</th><th>GDAL vs rigorous max (px)</th>"
        "<th>angles (°, as given)</th></tr>",
    ]
    for p in report["photos"]:
        if p["status"] == "ok":
            what = e(p["output"])
            nums = [_f(p["check_grid_max_px"], 5), _f(p["gdal_max_px"], 5)]
            nums.append(e(p["convention"]) + " " + ", ".join(_f(v, 4) for v in p["angles_deg"]))
        else:
            what = (f"{e(p['field'])}: " if p.get("field") else "") + e(p["reason"])
            nums = [""] * 3
        cells = "".join(f"<td>{v}</td>" for v in nums)
        parts.append(
            f"<tr class='{p['status']}'><td>{p['line']}</td><td>{e(p['photo'])}</td>"
            f"<td>{p['status']}</td><td>{what}</td>{cells}</tr>"
        )
    parts.append("</table></body></html>")
    return "\n".join(parts)


def is_own_report(path: str, kind: str) -> bool:
    """True when the file at `path` is a summary report of this module: ``kind`` "json" (its
    first key is ``"format": "rpc_ortho.batch_report"``) or "html" (it starts with `HTML_HEAD`).
    Only the file's first 4 KiB are read; False for anything else or an unreadable file."""
    try:
        with open(path, "rb") as f:
            head = f.read(4096)
    except OSError:
        return False
    if kind == "json":
        return _JSON_HEAD.match(head) is not None
    return head.startswith(HTML_HEAD.encode("utf-8"))


def check_report_paths(json_path: str | None, html_path: str | None) -> list[tuple[str, str]]:
    """Before anything is written: each existing report path must be a report of this module
    (`is_own_report`), else InputError naming the file (it is never replaced). Returns
    (label, ``<report>.bak``) of the reports a run will replace: the previous versions are kept
    there (the caller checks them against its inputs)."""
    backups = []
    for label, kind, path in (("REPORT_JSON", "json", json_path), ("REPORT_HTML", "html", html_path)):
        if not path or not os.path.lexists(path):
            continue
        if not os.path.isfile(path) or not is_own_report(path, kind):
            raise InputError(
                f"{label} {path} exists and is not a summary report written by RPC Ortho: it was left "
                "untouched. Rename or move it, or choose another report path."
            )
        backups.append((f"{label} backup", os.path.realpath(path) + ".bak"))
    return backups


def write_batch_report(report: dict, json_path: str | None, html_path: str | None) -> None:
    """Write the JSON and the HTML, each atomically (temp file + rename). An existing report
    of ours is replaced, the previous one kept as ``<report>.bak``; any other existing file is
    left untouched: InputError before anything is written (`check_report_paths`). OSError on a
    failed write."""
    check_report_paths(json_path, html_path)
    report.update(_clean(report))  # NaN → null
    if json_path:
        report["json_report"] = json_path
    if html_path:
        report["html_report"] = html_path
    for path, text in (
        (json_path, lambda: json.dumps(report, indent=2, allow_nan=False, ensure_ascii=False)),
        (html_path, lambda: render_batch_html(report)),
    ):
        if path:
            path = os.path.abspath(path)
            write_atomically(path, text().encode("utf-8"), keep_backup=os.path.isfile(path))
