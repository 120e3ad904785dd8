"""The accuracy table's orthophoto row: check points as the orthophoto places them.

Each check point's *measured scan pixel* goes through the written RPC and the DEM exactly
as the orthophoto places it — GDAL's RPC transformer with the plan's ``RPC_DEM`` options
(pixel → ground, intersecting the DEM; with ellipsoidal RPCs the plan's own ellipsoidal
DEM, core/ortho/dem_heights.py) — and is compared with its surveyed position, in the
orthophoto's CRS (metres; east/north geodesic metres when that CRS is geographic).

The result is the ``measurement`` of :func:`core.report.set_ortho_accuracy`:
``{"points": [{"id", "dx_m", "dy_m", "x", "y", "x_ortho", "y_ortho"}], "count", "rms_m",
"gsd_m", "ortho_pixel_m"}`` with dx, dy = orthophoto − surveyed.
"""

from __future__ import annotations

import math

import numpy as np
import pyproj
from osgeo import gdal

from ..errors import InputError
from ..geodesy import crs_from_user


def check_points_of(project) -> list:
    """The project's enabled check points with a measured pixel and ground x, y."""
    out = []
    for g in getattr(project, "gcps", []) or []:
        if not (g.check and g.enabled):
            continue
        vals = (g.col, g.row, g.x, g.y)
        if all(v is not None and math.isfinite(float(v)) for v in vals):
            out.append(g)
    return out


def ortho_check_points(plan, project) -> dict | None:
    """The orthophoto row's measurement for `plan` (core.ortho.OrthoPlan) and the project's
    check points (core.project.Project); None when the project has no check points.

    RpcError-free: a point GDAL cannot place is left out (and named in ``"failed"``)."""
    pts = check_points_of(project)
    if not pts:
        return None
    target = pyproj.CRS.from_wkt(plan.target_wkt)
    projected = target.is_projected
    dst_wkt = plan.target_wkt if projected else pyproj.CRS("EPSG:4326").to_wkt()
    try:
        src = gdal.Open(plan.source_path)
    except RuntimeError:  # GDAL with exceptions enabled
        src = None
    if src is None:
        raise InputError(f"cannot open {plan.source_path!r} to place the check points")
    # the orthophoto maps ground → pixel exactly (forward RPC); invert that to 1e-4 px, not to
    # GDAL's default 0.1 px (≈ 1 cm on the ground at 1:15 000)
    opts = ["METHOD=RPC", f"DST_SRS={dst_wkt}", *plan.transformer_options]
    opts += ["RPC_PIXEL_ERROR_THRESHOLD=0.0001", "RPC_MAX_ITERATIONS=100"]
    try:
        tr = gdal.Transformer(src, None, opts)
    except RuntimeError:
        tr = None
    if tr is None:
        raise InputError(f"GDAL cannot build the RPC transformer: {gdal.GetLastErrorMsg()}")
    placed, ok = tr.TransformPoints(0, [(float(g.col), float(g.row), 0.0) for g in pts])
    placed = np.asarray(placed, float)[:, :2]
    ok = np.asarray(ok, bool) & np.all(np.isfinite(placed), axis=1)

    dst = target if projected else pyproj.CRS("EPSG:4326")
    surveyed = np.empty((len(pts), 2))
    for i, g in enumerate(pts):
        crs = crs_from_user(g.crs or project.object_crs)
        t = pyproj.Transformer.from_crs(crs, dst, always_xy=True)
        surveyed[i] = t.transform(float(g.x), float(g.y), errcheck=False)
    ok &= np.all(np.isfinite(surveyed), axis=1)

    if projected:
        d = placed - surveyed
    else:
        geod = pyproj.Geod(ellps="WGS84")
        az, _, dist = geod.inv(surveyed[:, 0], surveyed[:, 1], placed[:, 0], placed[:, 1])
        az = np.radians(np.asarray(az, float))
        d = np.column_stack([dist * np.sin(az), dist * np.cos(az)])
    points = [
        {
            "id": g.id,
            "dx_m": float(d[i, 0]),
            "dy_m": float(d[i, 1]),
            "x": float(surveyed[i, 0]),
            "y": float(surveyed[i, 1]),
            "x_ortho": float(placed[i, 0]),
            "y_ortho": float(placed[i, 1]),
        }
        for i, g in enumerate(pts)
        if ok[i]
    ]
    failed = [g.id for i, g in enumerate(pts) if not ok[i]]
    if not points:
        return {"points": [], "count": 0, "failed": failed}
    dd = np.array([[p["dx_m"], p["dy_m"]] for p in points])
    return {
        "points": points,
        "count": len(points),
        "failed": failed,
        "rms_m": float(np.sqrt(np.mean(np.sum(dd**2, axis=1)))),
        "gsd_m": float(plan.gsd_m) if math.isfinite(plan.gsd_m) else None,
        "ortho_pixel_m": float(plan.resolution_m) if projected else None,
        "crs": target.name if projected else "WGS 84 (east, north geodesic metres)",
    }


def ortho_row_source(measurement: dict, ortho_path: str) -> str:
    """The orthophoto row's description in the report."""
    text = (
        f"{measurement['count']} check point(s): the measured scan pixel through the RPC and the DEM "
        f"as {ortho_path} places it (GDAL's RPC transformer with RPC_DEM), minus the surveyed "
        f"position, in {measurement.get('crs', 'the orthophoto CRS')}"
    )
    if measurement.get("failed"):
        text += f"; not placed: {', '.join(measurement['failed'])}"
    return text
