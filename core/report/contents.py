"""The JSON report: made from the core's results (orientation, RPC fit and residuals), cleaned
of NaN and numpy types, and written with its HTML page and SVG, each atomically."""

from __future__ import annotations

import json
import os
from datetime import datetime, timezone

import numpy as np

from ..files.jsonsafe import sanitize
from ..files.tempfiles import write_atomically
from .accuracy import ACCURACY_ROWS, _num, fill_accuracy
from .page import render_html, residual_svg

REPORT_FORMAT = "rpc_ortho.accuracy_report"
REPORT_VERSION = 1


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


def _atomic_write(path: str, text: str) -> None:
    """UTF-8 `text` to `path` atomically, with core.files' writer (fsync, the umask's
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


# ------------------------------------------------------- from the core's results
_EO_KEYS = ("x0_m", "y0_m", "z0_m", "omega_deg", "phi_deg", "kappa_deg")


def _exterior_from(eo: dict) -> dict:
    """The report's ``exterior`` from the orientation's (the frame's coordinates and angles)."""
    fr = eo.get("frame") or {}
    exterior = {k: eo.get(k) for k in _EO_KEYS}
    enu = fr.get("kind") == "enu"
    origin = None
    if enu:
        origin = {k: fr.get("origin_" + k) for k in ("lon_deg", "lat_deg", "h_m")}
    exterior.update(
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
        known=eo.get("known"),  # a known exterior orientation and resected − known (or None)
    )
    return exterior


def _points_from(eo: dict, project) -> dict:
    """The report's ``gcps`` and ``check_points`` (with the measured pixel when `project` is given)."""
    out = {"gcps": [], "check_points": []}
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
            out[key].append(p)
    return out


def report_from_orientation(orientation: dict, project=None) -> dict:
    """A report from `core.project.orientation.orientation_report(solution)` (the rigorous part).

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
    rep["exterior"] = _exterior_from(eo)
    fr = eo.get("frame") or {}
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
    for key, points in _points_from(eo, project).items():
        rep[key].extend(points)
    rep["notes"].extend(orientation.get("warnings") or [])
    return fill_accuracy(rep)


def add_rpc_residuals(report: dict, rpc, frame, points, gsd_m: float | None = None, crs=None) -> dict:
    """Per-point residuals through the RPC (in place), like the rigorous ones.

    `points`: objects with id, col, row, x, y, z (core.frame.resection.GroundControlPoint, as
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
    """Record the RPC fit (core.rpc.fit.RpcFit) and its check-grid fidelity (in place)."""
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
        "notes": [str(n) for n in getattr(fit, "notes", [])],
    }
    return report
