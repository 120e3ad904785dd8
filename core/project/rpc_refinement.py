"""Refine the RPC of a raster with GCPs (issue 13): from the user's GCPs to the refined VRT.

* `gcp_ground` — the GCPs (`ControlPoint`: pixel col/row, ground x/y in the point's own CRS
  or the default CRS, height z) in the RPC's ground system: lon/lat WGS84 (°) and heights in
  the RPC's height system.  RPC heights are ellipsoidal (GDAL's convention, every vendor RPC,
  our ellipsoidal-mode VRTs): orthometric GCP heights are converted with the geoid the user
  names (h = H + N: a grid file, or a vertical CRS through PROJ).  A VRT of ours in
  consistent-datum mode carries heights in the project's own vertical datum: the GCP heights
  are used as given (they must be in that datum; the report says so).
* `refine_raster` — read the raster's RPC, fit the correction (core.rpc.refine), refit the
  composed model as an RPC00B, write it in a VRT beside the image (``<name>_refined.vrt``;
  the input's height-mode record kept, a vendor RPC's recorded as ellipsoidal — with the geoid
  grid the GCP heights were converted with — so that Orthorectify gives GDAL ellipsoidal DEM
  heights, as the RPC's were during the refinement) and check it through
  GDAL's RPC transformer against the composed model (≤ 0.001 px, else nothing is left at the
  output path).  Returns the JSON-ready report payload (core.report.refinement renders it).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from datetime import datetime, timezone

import numpy as np

from ..errors import InputError, RpcError
from ..files.paths import PROJECT_KEY, check_outputs, project_marker
from ..geodesy import HeightConverter, check_geoid, is_grid_name, transformer, vertical_crs
from ..rpc import io as rpc_io
from ..rpc.grids import check_grid_error
from ..rpc.refine import refine_rpc, refined_rpc00b
from .document import ControlPoint

__all__ = [
    "HEIGHT_KINDS",
    "REFINEMENT_FORMAT",
    "GroundGcps",
    "gcp_ground",
    "read_source_rpc",
    "refine_raster",
    "refined_vrt_path",
]

HEIGHT_KINDS = ("orthometric", "ellipsoidal")
REFINEMENT_FORMAT = "rpcortho-rpc-refinement"
GDAL_TOLERANCE_PX = 1e-3


@dataclass
class GroundGcps:
    """GCPs in the RPC's ground system: ids, lon/lat (°), h (m), col/row (px), check mask."""

    ids: list
    lon: np.ndarray
    lat: np.ndarray
    h: np.ndarray
    col: np.ndarray
    row: np.ndarray
    check: np.ndarray
    heights: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)


def refined_vrt_path(raster_path: str) -> str:
    """``scene.tif`` / ``scene.vrt`` → ``scene_refined.vrt`` beside it."""
    return os.path.splitext(os.path.abspath(raster_path))[0] + "_refined.vrt"


def _geoid_converter(geoid: str):
    """(lon, lat, H) → h with a geoid grid file or a vertical CRS; returns (function, label)."""
    text = check_geoid(geoid)
    if is_grid_name(text):
        conv = HeightConverter(text)
        return conv.orthometric_to_ellipsoidal, text
    import pyproj

    vert = vertical_crs(text)
    compound = pyproj.crs.CompoundCRS(f"WGS 84 + {vert.name}", [pyproj.CRS("EPSG:4326"), vert])
    group = pyproj.transformer.TransformerGroup(compound, pyproj.CRS("EPSG:4979"), always_xy=True)
    if not group.best_available:  # PROJ would fall back to a ballpark (zero) undulation
        ops = group.unavailable_operations
        grids = sorted({g.short_name for op in ops for g in op.grids if not g.available})
        raise InputError(
            f"The geoid of {vert.name} needs the PROJ grid {' or '.join(grids) or '(unnamed)'}, which is "
            "not installed: install it into PROJ's data folder (e.g. projsync --file <name>), or name a "
            "geoid grid you have, such as egm96_15.gtx."
        )
    t = pyproj.Transformer.from_crs(compound, pyproj.CRS("EPSG:4979"), always_xy=True)

    def convert(lon, lat, H):
        _, _, h = t.transform(lon, lat, H, errcheck=False)
        h = np.asarray(h, float)
        return np.where(np.isfinite(h) & (np.abs(h - H) < 1e3) & (h != H), h, np.nan)

    return convert, vert.name


def gcp_ground(
    gcps: list[ControlPoint],
    default_crs: str | None,
    heights: str = "orthometric",
    geoid: str | None = None,
    rpc_height_mode=None,
) -> GroundGcps:
    """The enabled GCPs in the RPC's ground system (module docstring).  ``heights``: what the
    GCP heights are ("orthometric" or "ellipsoidal"); ``geoid``: a grid file or a vertical
    CRS, needed for orthometric heights with an ellipsoidal RPC; ``rpc_height_mode``: the
    raster's `HeightMode` record (None: a vendor RPC, ellipsoidal).  InputError names the GCPs
    without a height, CRS or geoid coverage."""
    if heights not in HEIGHT_KINDS:
        raise InputError(f"Unknown height kind {heights!r}: use orthometric or ellipsoidal.")
    pts = [g for g in gcps if g.enabled]
    if not pts:
        raise InputError("No enabled GCPs: measure GCPs or enable them.")
    no_z = [g.id for g in pts if g.z is None or not math.isfinite(g.z)]
    if no_z:
        raise InputError(
            f"GCP(s) {', '.join(map(str, no_z))} have no height: give the heights (a height field or "
            "column) or a DEM to take them from."
        )
    lon, lat = np.empty(len(pts)), np.empty(len(pts))
    for crs in {g.crs or default_crs for g in pts}:
        if not crs:
            raise InputError("The GCPs' coordinate reference system is not known: give the GCP CRS.")
        idx = [i for i, g in enumerate(pts) if (g.crs or default_crs) == crs]
        x, y = np.array([pts[i].x for i in idx]), np.array([pts[i].y for i in idx])
        lo, la = transformer(crs, "EPSG:4326").transform(x, y, errcheck=False)
        lon[idx], lat[idx] = lo, la
    bad = [g.id for g, a, b in zip(pts, lon, lat) if not (np.isfinite(a) and np.isfinite(b))]
    if bad:
        raise InputError(
            f"GCP(s) {', '.join(map(str, bad))} cannot be converted to longitude/latitude: check their CRS."
        )
    h = np.array([float(g.z) for g in pts])
    info, notes = _heights(lon, lat, h, [g.id for g in pts], heights, geoid, rpc_height_mode)
    return GroundGcps(
        ids=[str(g.id) for g in pts], lon=lon, lat=lat, h=info.pop("h"),
        col=np.array([g.col for g in pts], float), row=np.array([g.row for g in pts], float),
        check=np.array([bool(g.check) for g in pts]), heights=info, notes=notes,
    )  # fmt: skip


def _heights(lon, lat, h, ids, heights, geoid, mode):
    """GCP heights → the RPC's height system; (info dict with "h", notes)."""
    notes = []
    rpc_heights = "ellipsoidal" if mode is None or mode.mode == "ellipsoidal" else "consistent"
    info = {"gcp_heights": heights, "geoid": None, "rpc_heights": rpc_heights}
    if rpc_heights == "consistent":
        datum = getattr(mode, "vertical_datum", None) or "the project's vertical datum"
        notes.append(
            f"The RPC's heights are in {datum} (consistent-datum VRT): the GCP heights are used as given "
            "and must be in that datum."
        )
        info["h"] = h
        return info, notes
    if heights == "ellipsoidal":
        info["h"] = h
        return info, notes
    if not geoid:
        raise InputError(
            "The RPC's heights are ellipsoidal (GDAL's convention; every vendor RPC) but the GCP heights "
            "are orthometric: name the geoid (a grid such as egm96_15.gtx, or a vertical CRS such as "
            "EPSG:3855), or say the heights are ellipsoidal."
        )
    convert, label = _geoid_converter(geoid)
    he = np.asarray(convert(lon, lat, h), float)
    outside = [str(i) for i, v in zip(ids, he) if not np.isfinite(v)]
    if outside:
        raise InputError(
            f"GCP(s) {', '.join(outside)} lie outside the geoid {label!r}: choose a geoid that covers them."
        )
    info.update(h=he, geoid=label, geoid_undulation_m=[float(v) for v in he - h])
    n_lo, n_hi = float(np.min(he - h)), float(np.max(he - h))
    notes.append(f"GCP heights converted orthometric → ellipsoidal with {label} (N {n_lo:.2f}…{n_hi:.2f} m).")
    return info, notes


def read_source_rpc(raster_path: str):
    """(RpcModel, HeightMode or None) of the raster; RpcError naming what is missing."""
    try:
        return rpc_io.read_rpc(raster_path), rpc_io.read_height_mode(raster_path)
    except RpcError as exc:
        raise RpcError(
            f"{os.path.basename(raster_path)} has no RPCs GDAL reads (no RPC metadata, TIFF RPC tag, .RPB or "
            f"_RPC.TXT): Refine RPC needs a raster with RPCs. ({exc})"
        ) from None


def _vendor_height_mode(ground: GroundGcps):
    """The height record of a refined vendor RPC (none recorded: ellipsoidal by GDAL's
    convention): ellipsoidal, with the geoid grid the GCP heights were converted with (the
    DEM's assumed geoid in Orthorectify), else native."""
    geoid = (ground.heights or {}).get("geoid")
    if geoid and is_grid_name(geoid):
        return rpc_io.HeightMode("ellipsoidal", geoid_grid=geoid, vertical_datum="WGS84 ellipsoid")
    return rpc_io.HeightMode("ellipsoidal", vertical_datum="WGS84 ellipsoid", native=True)


def refine_raster(
    raster_path: str,
    ground: GroundGcps,
    model: str = "affine",
    output_path: str | None = None,
    overwrite: bool = False,
    order: int = 3,
    sigma_px: float | None = None,
    blunder_threshold: float = 3.0,
    report_paths: tuple = (),
    project_path: str | None = None,
) -> dict:
    """Refine the raster's RPC with ``ground`` and write the refined VRT (module docstring).

    ``report_paths``: (label, path) of the report files the caller will write (checked with
    the VRT against the input, by file identity, before anything is written).  ``project_path``:
    the orientation project the VRT is made for (recorded in it, core.files.paths.PROJECT_KEY, so
    that the docks recognise their own output).  Returns the
    report payload; raises RpcError (no RPCs, GDAL check failed), InputError, GeometryError."""
    raster_path = os.path.abspath(raster_path)
    rpc, mode = read_source_rpc(raster_path)
    out = os.path.abspath(output_path) if output_path else refined_vrt_path(raster_path)
    check_outputs([("OUTPUT", out), *report_paths], [("INPUT", raster_path)], rasters=["INPUT"])
    w, hgt = int(rpc.width), int(rpc.height)
    res = refine_rpc(
        rpc, ground.lon, ground.lat, ground.h, ground.col, ground.row, model, check_mask=ground.check,
        ids=ground.ids, width=w, height=hgt, sigma_px=sigma_px, blunder_threshold=blunder_threshold,
    )  # fmt: skip
    accuracy = next(
        (v for v in (res.check_rms_after_m, res.loo_rms_m, res.fit_rms_after_m) if math.isfinite(v)), None
    )
    fit, composed = refined_rpc00b(rpc, res.correction, w, hgt, order=order, accuracy_m=accuracy)
    h_range = (rpc.height_off - abs(rpc.height_scale), rpc.height_off + abs(rpc.height_scale))
    image_grid = check_grid_error(
        fit.rpc, composed, h_range, grid=(31, 31, 11), extension=0.0, offset_half_step=False
    )
    if image_grid["max_px"] > GDAL_TOLERANCE_PX:
        raise RpcError(
            f"The refined model cannot be written as one RPC00B within {GDAL_TOLERANCE_PX} px "
            f"(max {image_grid['max_px']:.4f} px over the image): use a simpler correction model."
        )
    out_mode = mode if mode is not None else _vendor_height_mode(ground)
    extra = {PROJECT_KEY: project_marker(out, project_path)} if project_path else None
    vrt = rpc_io.write_vrt(
        raster_path, fit.rpc, out_path=out, height_mode=out_mode, overwrite=overwrite, extra_metadata=extra
    )
    gdal_check = rpc_io.verify_with_gdal(vrt, composed, h_range, n_points=1000, n_layers=10)
    if not gdal_check["max_px"] <= GDAL_TOLERANCE_PX:
        os.remove(vrt)
        raise RpcError(
            f"GDAL reads the refined RPC {gdal_check['max_px']:.4f} px away from the refined model "
            f"(tolerance {GDAL_TOLERANCE_PX} px); nothing was written."
        )
    return {
        "format": REFINEMENT_FORMAT, "version": 1,
        "created_utc": datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "image": {"path": raster_path, "width_px": w, "height_px": hgt},
        "rpc_source": {"path": raster_path, "height_mode": None if mode is None else mode.mode,
                       "refined_height_mode": out_mode.to_metadata(),
                       "err_bias_m": rpc.err_bias_m, "err_rand_m": rpc.err_rand_m},
        "heights": ground.heights,
        "refinement": res.to_dict(),
        "refined_rpc": {
            "order": fit.order, "height_min_m": h_range[0], "height_max_m": h_range[1],
            "check_grid_rms_px": fit.rms_px, "check_grid_max_px": fit.max_px,
            "image_grid_max_px": image_grid["max_px"], "gdal_max_px": gdal_check["max_px"],
            "gdal_inverse_max_px": gdal_check["inverse_max_px"], "gdal_points": gdal_check["n"],
            "err_bias_m": fit.rpc.err_bias_m, "err_rand_m": fit.rpc.err_rand_m,
        },
        "outputs": {"refined_vrt": vrt},
        "notes": list(ground.notes) + list(res.warnings) + list(fit.warnings),
    }  # fmt: skip
