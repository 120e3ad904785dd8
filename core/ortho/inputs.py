"""The inputs of an orthorectification, opened and checked (method.md §6, §8).

The raster and its RPC metadata, the height mode it records, the DEM and its CRS, the target CRS;
GDAL's RPC transformer with the options the plain command ``gdalwarp -rpc -to RPC_DEM=dem.tif``
uses (``RPC_DEMINTERPOLATION=bilinear`` always; ``RPC_DEM_MISSING_VALUE`` only when the caller
asks for a constant height where the DEM has no data); the DEM's coverage of the image
footprint, the footprint's bounds in the target CRS and the ground sample distance.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from osgeo import gdal, osr

from ..errors import InputError, RpcError

HEIGHT_MODES = ("consistent", "ellipsoidal")
HEIGHT_MODE_METADATA_KEYS = ("HEIGHT_MODE", "RPCORTHO_HEIGHT_MODE")
"""Metadata items (default domain or the ``RPC_ORTHO`` domain) where the RPC VRT records
the height mode its RPCs were fitted in: ``consistent`` or ``ellipsoidal``."""


def _srs(wkt_or_user: str) -> osr.SpatialReference:
    srs = osr.SpatialReference()
    srs.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    try:
        ok = srs.SetFromUserInput(str(wkt_or_user)) == 0
    except RuntimeError:
        ok = False
    if not ok:
        raise InputError(
            f"unknown CRS {wkt_or_user!r}: give an EPSG code (e.g. EPSG:23700), WKT or PROJ string"
        )
    return srs


_CTS = threading.local()
_CT_CACHE_SIZE = 8


def _coordinate_transformation(
    src: osr.SpatialReference, dst: osr.SpatialReference
) -> osr.CoordinateTransformation:
    """osr.CoordinateTransformation(src, dst), built once per thread and pair of CRSs and axis
    orders (building EOV ↔ WGS 84 costs 7 ms; PROJ chooses the same operation for the same pair).
    Per thread: a transformation is not for two threads at once."""
    cache = getattr(_CTS, "cache", None)
    if cache is None:
        cache = _CTS.cache = {}
    key = tuple(
        (s.ExportToWkt(["FORMAT=WKT2_2019"]), tuple(s.GetDataAxisToSRSAxisMapping())) for s in (src, dst)
    )
    ct = cache.get(key)
    if ct is None:
        ct = osr.CoordinateTransformation(src, dst)
        if len(cache) >= _CT_CACHE_SIZE:
            cache.pop(next(iter(cache)))
        cache[key] = ct
    return ct


def _quiet() -> None:
    gdal.PushErrorHandler("CPLQuietErrorHandler")
    gdal.ErrorReset()


def open_raster(path: str, what: str = "raster") -> gdal.Dataset:
    """Open a raster read-only; InputError naming the file if GDAL cannot."""
    _quiet()
    try:
        ds = gdal.Open(str(path))
    except RuntimeError:  # gdal.UseExceptions() is on in this process
        ds = None
    finally:
        gdal.PopErrorHandler()
    if ds is None:
        raise InputError(f"cannot open the {what} {path!r}: {gdal.GetLastErrorMsg() or 'not a raster'}")
    return ds


def rpc_metadata(ds: gdal.Dataset) -> dict:
    """The dataset's RPC metadata dict, or InputError when it has none."""
    md = ds.GetMetadata("RPC") or {}
    needed = ("LINE_OFF", "SAMP_OFF", "LAT_OFF", "LONG_OFF", "HEIGHT_OFF", "LINE_NUM_COEFF")
    if not all(k in md for k in needed):
        raise InputError(
            f"raster has no RPC metadata ({ds.GetDescription()}): orthorectify the RPC VRT written by "
            "'Generate RPC VRT', or a raster with .RPB / _RPC.TXT / GeoTIFF RPC tags beside it"
        )
    return md


def height_mode_from_metadata(ds: gdal.Dataset) -> str | None:
    """The height mode recorded in the raster's metadata by core/rpc/io.py, if any."""
    for domain in ("RPC_ORTHO", ""):
        md = ds.GetMetadata(domain) or {}
        for key in HEIGHT_MODE_METADATA_KEYS:
            value = str(md.get(key, "")).strip().lower()
            if value.startswith("ellips"):
                return "ellipsoidal"
            if value.startswith("consist"):
                return "consistent"
    return None


def check_target_crs(target_srs: osr.SpatialReference, lon: float, lat: float) -> None:
    """InputError unless the target CRS is a 2D map CRS that can be inverted near (lon, lat).

    The warper maps every output pixel back to longitude/latitude, so it needs the inverse
    projection (geocentric CRSs and projections PROJ cannot invert are refused)."""
    if target_srs.IsGeocentric():
        raise InputError(
            "the target CRS is geocentric (X, Y, Z from the Earth's centre): an orthophoto needs a map "
            "CRS: choose a projected CRS such as EPSG:23700 or a UTM zone"
        )
    if not (target_srs.IsProjected() or target_srs.IsGeographic()):
        raise InputError(
            "the target CRS is neither projected nor geographic: choose a map CRS (e.g. EPSG:23700)"
        )
    wgs84 = _srs("EPSG:4326")
    _quiet()
    try:
        fwd = _coordinate_transformation(wgs84, target_srs)
        inv = _coordinate_transformation(target_srs, wgs84)
        ok = fwd is not None and inv is not None
        if ok:
            x, y, _ = fwd.TransformPoint(lon, lat, 0.0)
            back = inv.TransformPoint(x, y, 0.0)
            ok = all(math.isfinite(v) for v in (x, y, *back[:2])) and abs(back[0] - lon) < 1e-6
            ok = ok and abs(back[1] - lat) < 1e-6
    except (RuntimeError, TypeError):
        ok = False
    finally:
        gdal.PopErrorHandler()
    if not ok:
        raise InputError(
            "the target CRS has no inverse projection (PROJ cannot map its coordinates back to "
            "longitude/latitude), which the warper needs for every output pixel: choose another CRS"
        )


def _dem_srs(dem_ds: gdal.Dataset) -> osr.SpatialReference:
    srs = dem_ds.GetSpatialRef()
    if srs is None or not dem_ds.GetGeoTransform(can_return_null=True):
        raise InputError(
            f"the DEM {dem_ds.GetDescription()!r} has no CRS or no georeference: assign them first"
        )
    srs = srs.Clone()
    srs.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    return srs


def transformer_options(
    dem_path: str,
    dem_srs: osr.SpatialReference,
    height_mode: str = "consistent",
    dem_missing_height_m: float | None = None,
) -> list[str]:
    """The ``-to`` options of the RPC transformer for the height mode (method.md §6).

    In ``"ellipsoidal"`` mode `dem_path` must hold ellipsoidal heights (the raster made by
    core/ortho/dem_heights.py for an orthometric DEM): GDAL is told to apply no vertical shift."""
    if height_mode not in HEIGHT_MODES:
        raise InputError(f"unknown height mode {height_mode!r}: use one of {', '.join(HEIGHT_MODES)}")
    opts = [f"RPC_DEM={dem_path}", "RPC_DEMINTERPOLATION=bilinear"]
    if height_mode == "consistent":
        if dem_srs.IsCompound():
            opts.append("RPC_DEM_APPLY_VDATUM_SHIFT=FALSE")
    else:
        # the DEM holds ellipsoidal heights already (core/ortho/dem_heights.py made them): no shift by GDAL
        opts.append("RPC_DEM_APPLY_VDATUM_SHIFT=FALSE")
    if dem_missing_height_m is not None:
        opts.append(f"RPC_DEM_MISSING_VALUE={float(dem_missing_height_m):.3f}")
    return opts


def _transform(tr: gdal.Transformer, dst_to_src: int, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    pts = np.asarray(pts, dtype=float)
    if pts.shape[1] == 2:
        pts = np.column_stack([pts, np.zeros(len(pts))])
    out, ok = tr.TransformPoints(dst_to_src, np.ascontiguousarray(pts))
    return np.asarray(out, dtype=float)[:, :2], np.asarray(ok, dtype=bool)


def _rpc_transformer(src_ds, dst, options: Sequence[str]) -> gdal.Transformer:
    _quiet()
    try:
        tr = gdal.Transformer(src_ds, dst, ["METHOD=RPC", *options])
    except RuntimeError:
        tr = None
    finally:
        gdal.PopErrorHandler()
    if tr is None:
        raise RpcError(f"GDAL cannot build the RPC transformer: {gdal.GetLastErrorMsg()}")
    return tr


def estimate_gsd_m(
    src_ds: gdal.Dataset, target_srs: osr.SpatialReference, height_m: float | None = None
) -> float:
    """Ground sample distance (m per source pixel, in target CRS units) at the scene centre.

    Ground → image is the RPC's direct (non-iterative) direction, so the Jacobian is taken
    from ±1 m ground offsets at the height ``height_m`` (default HEIGHT_OFF); GSD is
    sqrt(ground area of one pixel)."""
    md = rpc_metadata(src_ds)
    h = float(md["HEIGHT_OFF"]) if height_m is None else float(height_m)
    tr = _rpc_transformer(src_ds, None, [f"RPC_HEIGHT={h}", f"DST_SRS={target_srs.ExportToWkt()}"])
    c = (src_ds.RasterXSize / 2.0, src_ds.RasterYSize / 2.0)
    g, ok = _transform(tr, 0, [c])
    if not ok.all():
        raise RpcError("the RPCs cannot project the scene centre to the ground: check the RPC metadata")
    step = 1.0 if target_srs.IsProjected() else 1e-5
    gx, gy = g[0]
    p, ok = _transform(tr, 1, [(gx - step, gy), (gx + step, gy), (gx, gy - step), (gx, gy + step)])
    if not ok.all():
        raise RpcError("the RPCs cannot be evaluated around the scene centre: check the RPC metadata")
    j = np.column_stack([(p[1] - p[0]) / (2 * step), (p[3] - p[2]) / (2 * step)])  # pixel per ground unit
    det = abs(np.linalg.det(j))
    if not det > 0:
        raise RpcError("the RPCs are degenerate at the scene centre (zero pixel area)")
    return float(1.0 / math.sqrt(det))


ZONES = {
    (0, 2): "the north-west corner",
    (1, 2): "the north edge",
    (2, 2): "the north-east corner",
    (0, 1): "the west edge",
    (1, 1): "the centre",
    (2, 1): "the east edge",
    (0, 0): "the south-west corner",
    (1, 0): "the south edge",
    (2, 0): "the south-east corner",
}


@dataclass
class DemCoverage:
    """How much of the image footprint the DEM covers with valid heights."""

    fraction: float
    missing_zones: list[tuple[str, float]]  # (zone name, fraction of that zone missing)
    footprint: np.ndarray  # (N, 2) ground points in the target CRS sampled over the image
    covered: np.ndarray  # (N,) bool

    def describe(self) -> str:
        text = f"the DEM covers {100 * self.fraction:.0f} % of the image footprint"
        if self.missing_zones:
            parts = [f"{name} ({100 * f:.0f} % of it)" for name, f in self.missing_zones]
            text += "; missing: " + ", ".join(parts)
        return text


def _image_grid(width: int, height: int, n: int) -> np.ndarray:
    cols = (np.arange(n) + 0.5) / n * width
    rows = (np.arange(n) + 0.5) / n * height
    cc, rr = np.meshgrid(cols, rows)
    return np.column_stack([cc.ravel(), rr.ravel()])


def dem_coverage(
    src_ds: gdal.Dataset,
    dem_ds: gdal.Dataset,
    target_srs: osr.SpatialReference,
    options: Sequence[str],
    samples: int = 41,
) -> DemCoverage:
    """Sample the image on a grid, intersect with the DEM (missing heights → HEIGHT_OFF) and
    test each ground point for a valid DEM value."""
    md = rpc_metadata(src_ds)
    opts = [o for o in options if not o.startswith("RPC_DEM_MISSING_VALUE=")]
    opts.append(f"RPC_DEM_MISSING_VALUE={float(md['HEIGHT_OFF'])}")
    tr = _rpc_transformer(src_ds, None, [*opts, f"DST_SRS={target_srs.ExportToWkt()}"])
    grid = _image_grid(src_ds.RasterXSize, src_ds.RasterYSize, samples)
    ground, ok = _transform(tr, 0, grid)
    ground, ok = ground[ok], ok[ok]
    if len(ground) == 0:
        raise RpcError("the RPCs cannot project the image to the ground: check the RPC metadata")

    dem_srs = _dem_srs(dem_ds)
    ct = _coordinate_transformation(target_srs, dem_srs)
    dem_xy = np.asarray(ct.TransformPoints([tuple(p) for p in ground]), dtype=float)[:, :2]
    gt = dem_ds.GetGeoTransform()
    inv = gdal.InvGeoTransform(gt)
    col = inv[0] + inv[1] * dem_xy[:, 0] + inv[2] * dem_xy[:, 1]
    row = inv[3] + inv[4] * dem_xy[:, 0] + inv[5] * dem_xy[:, 1]
    inside = (col >= 0) & (row >= 0) & (col < dem_ds.RasterXSize) & (row < dem_ds.RasterYSize)
    covered = inside.copy()
    if inside.any():
        band = dem_ds.GetRasterBand(1)
        c0, c1 = int(col[inside].min()), int(col[inside].max()) + 1
        r0, r1 = int(row[inside].min()), int(row[inside].max()) + 1
        bw, bh = min(c1 - c0, 2048), min(r1 - r0, 2048)  # decimated read for huge DEMs
        arr = band.ReadAsArray(c0, r0, c1 - c0, r1 - r0, buf_xsize=bw, buf_ysize=bh).astype(float)
        ci = np.clip(((col[inside] - c0) * bw / (c1 - c0)).astype(int), 0, bw - 1)
        ri = np.clip(((row[inside] - r0) * bh / (r1 - r0)).astype(int), 0, bh - 1)
        vals = arr[ri, ci]
        valid = np.isfinite(vals)
        nodata = band.GetNoDataValue()
        if nodata is not None:
            valid &= vals != nodata
        covered[inside] = valid

    xmin, ymin = ground.min(axis=0)
    xmax, ymax = ground.max(axis=0)
    zx = np.clip(((ground[:, 0] - xmin) / max(xmax - xmin, 1e-12) * 3).astype(int), 0, 2)
    zy = np.clip(((ground[:, 1] - ymin) / max(ymax - ymin, 1e-12) * 3).astype(int), 0, 2)
    zones = []
    for key, name in ZONES.items():
        sel = (zx == key[0]) & (zy == key[1])
        if sel.any():
            miss = 1.0 - covered[sel].mean()
            if miss > 0.0:
                zones.append((name, float(miss)))
    zones.sort(key=lambda z: -z[1])
    return DemCoverage(float(covered.mean()), zones, ground, covered)


def footprint_bounds(
    src_ds: gdal.Dataset, target_srs: osr.SpatialReference, options: Sequence[str], per_edge: int = 41
) -> tuple[float, float, float, float]:
    """(xmin, ymin, xmax, ymax) in the target CRS of the image edges intersected with the DEM."""
    w, h = src_ds.RasterXSize, src_ds.RasterYSize
    t = np.linspace(0.0, 1.0, per_edge)
    edge = np.concatenate(
        [
            np.column_stack([t * w, np.zeros_like(t)]),
            np.column_stack([t * w, np.full_like(t, h)]),
            np.column_stack([np.zeros_like(t), t * h]),
            np.column_stack([np.full_like(t, w), t * h]),
        ]
    )
    tr = _rpc_transformer(src_ds, None, [*options, f"DST_SRS={target_srs.ExportToWkt()}"])
    g, ok = _transform(tr, 0, edge)
    if ok.sum() < len(ok) // 2:
        raise RpcError("the image edges cannot be projected to the ground with this DEM and these RPCs")
    g = g[ok]
    return float(g[:, 0].min()), float(g[:, 1].min()), float(g[:, 0].max()), float(g[:, 1].max())
