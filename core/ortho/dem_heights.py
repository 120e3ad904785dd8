"""Ellipsoidal DEM heights made by us, for ellipsoidal RPCs (method.md §6).

GDAL treats RPC heights as ellipsoidal.  When the RPCs are ellipsoidal (a satellite or
push-broom model, or a frame photo whose GCP heights were converted with a geoid) and the
DEM is orthometric, the DEM's heights H must become h = H + N.  GDAL can do this inside
its RPC transformer (``RPC_DEM_SRS`` / a compound DEM CRS), but (a) only for CRSs it can
name, (b) with EGM96 hard-wired in the old code here, and (c) GDAL 3.6.2's multi-threaded
warper was measured to apply that vertical shift to only half of the output rows.  So we
do it ourselves:

* :func:`resolve_dem_heights` decides what the DEM's heights are: read from its CRS when
  compound (its vertical CRS), else the caller's explicit choice (``ellipsoidal``, or
  ``orthometric`` on a geoid: a PROJ grid file name/path such as ``egm96_15.gtx`` or
  ``us_nga_egm08_25.tif``, or a vertical CRS such as ``EPSG:3855``), else — for RPCs from
  a frame photo whose GCP heights were converted with a geoid grid — that grid; else
  *unknown* (used as they are, with a warning that states the error it could cause:
  :func:`geoid_error_estimate`);
* :func:`ellipsoidal_dem` writes a temporary GeoTIFF of h = H + N **on the DEM's own
  grid** (a window covering the footprint), N computed by PROJ (pyproj) at every cell
  centre: with a grid file by ``vgridshift`` at the cell's longitude/latitude, with a
  vertical CRS by PROJ's own compound → WGS 84 (EPSG:4979) operation.  Its CRS is the
  DEM's horizontal CRS only, so GDAL applies no vertical shift (and needs no EPSG code):
  the RPC transformer reads heights that need nothing more — exact and identical with any
  number of warp threads.

Why a temporary raster and not a VRT with a pixel function: the geoid would have to be
resampled onto the DEM grid by GDAL (its own interpolation, not PROJ's; no vertical CRS
operations) and Python pixel functions are disabled by default.  The raster lives in
GDAL's in-memory file system (``/vsimem/``, nothing on disk, gone with the process) and
is deleted when the plan that uses it is garbage-collected (:func:`release`).

Heights in metres; longitudes/latitudes in degrees; pixel convention GDAL's (cell centres
at ``i + 0.5``).
"""

from __future__ import annotations

import math
import uuid
import weakref
from dataclasses import dataclass
from typing import Callable

import numpy as np
import pyproj
from osgeo import gdal, osr
from pyproj.exceptions import CRSError, ProjError

from ..errors import InputError
from ..geodesy import HeightConverter, check_geoid, check_grid_name, is_grid_name, vertical_crs

DEM_HEIGHTS = ("auto", "ellipsoidal", "orthometric")
"""What the DEM's heights are: ``auto`` (its CRS says, else the RPC's record, else unknown),
``ellipsoidal`` (use as they are), ``orthometric`` (add the geoid N of ``geoid``)."""

DEFAULT_GEOID = "egm96_15.gtx"
"""The geoid used when the DEM is declared orthometric without naming one, and to estimate
the error of an unknown vertical datum (Debian's proj-data ships it)."""

STRIP_ROWS = 256
LATTICE_M = 30.0
"""N (h − H) is evaluated by PROJ on a lattice of DEM cell centres about this far apart
(ground metres; every cell when the cells are larger) and interpolated bilinearly between
them; the interpolation is checked against PROJ at ~4000 cells and dropped (every cell by
PROJ) if it is off by more than `LATTICE_TOLERANCE_M`."""
LATTICE_TOLERANCE_M = 0.001


@dataclass
class DemHeights:
    """What the DEM's heights are (see the module docstring).

    kind: "ellipsoidal", "orthometric" or "unknown"; geoid: for "orthometric", a grid file
    name/path or a vertical CRS (WKT or user text); source: how it was decided."""

    kind: str
    geoid: str | None = None
    source: str = ""

    def describe(self) -> str:
        if self.kind == "orthometric":
            return f"DEM heights orthometric on {geoid_label(self.geoid)} ({self.source})"
        if self.kind == "ellipsoidal":
            return f"DEM heights ellipsoidal ({self.source})"
        return f"DEM vertical datum unknown ({self.source})"


def geoid_label(geoid: str | None) -> str:
    if not geoid:
        return "—"
    if geoid.lstrip().startswith(("VERTCRS", "VERT_CS", "VERTICALCRS", "{")):
        try:
            return pyproj.CRS.from_user_input(geoid).name
        except (CRSError, ProjError):
            return "a vertical CRS"
    return geoid


def _srs_from(dem_ds: gdal.Dataset) -> osr.SpatialReference:
    srs = dem_ds.GetSpatialRef()
    if srs is None:
        raise InputError(f"the DEM {dem_ds.GetDescription()!r} has no CRS: assign one first")
    srs = srs.Clone()
    srs.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    return srs


def _pyproj_crs(srs: osr.SpatialReference) -> pyproj.CRS:
    return pyproj.CRS.from_wkt(srs.ExportToWkt(["FORMAT=WKT2_2019"]))


def horizontal_srs(srs: osr.SpatialReference) -> osr.SpatialReference:
    """The horizontal part of a (possibly compound) CRS, traditional GIS axis order."""
    out = srs.Clone()
    if srs.IsCompound():
        out = osr.SpatialReference()
        out.ImportFromWkt(_pyproj_crs(srs).sub_crs_list[0].to_wkt("WKT2_2019"))
    out.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    return out


def resolve_dem_heights(
    dem_srs: osr.SpatialReference,
    dem_heights: str | None = "auto",
    geoid: str | None = None,
    recorded_grid: str | None = None,
) -> DemHeights:
    """What the DEM's heights are (module docstring); InputError for a bad choice."""
    choice = (dem_heights or "auto").strip().lower()
    if choice not in DEM_HEIGHTS:
        raise InputError(f"unknown DEM heights {dem_heights!r}: use one of {', '.join(DEM_HEIGHTS)}")
    if geoid:
        geoid = check_geoid(geoid)
    if choice == "ellipsoidal":
        return DemHeights("ellipsoidal", None, "declared")
    vertical = None
    if dem_srs.IsCompound():
        vertical = vertical_crs(dem_srs.ExportToWkt(["FORMAT=WKT2_2019"]))
    if choice == "orthometric":
        if geoid:
            return DemHeights("orthometric", geoid, "declared")
        if vertical is not None:
            return DemHeights(
                "orthometric", vertical.to_wkt("WKT2_2019"), "declared; geoid from the DEM's CRS"
            )
        if recorded_grid:
            return DemHeights(
                "orthometric",
                check_grid_name(recorded_grid),
                "declared; the grid the GCP heights were converted with",
            )
        return DemHeights("orthometric", DEFAULT_GEOID, "declared; default geoid")
    if vertical is not None:
        if geoid:
            return DemHeights(
                "orthometric", geoid, f"the DEM's CRS is compound ({vertical.name}); geoid as given"
            )
        return DemHeights(
            "orthometric", vertical.to_wkt("WKT2_2019"), f"the DEM's compound CRS: {vertical.name}"
        )
    if geoid:
        return DemHeights("orthometric", geoid, "geoid given")
    if recorded_grid:
        return DemHeights(
            "orthometric",
            check_grid_name(recorded_grid),
            "assumed: the grid the GCP heights were converted with, recorded in the RPC raster",
        )
    return DemHeights("unknown", None, "the DEM's CRS has no vertical part and none was declared")


class _Undulation:
    """h = H + N on the DEM's cell centres (x, y in the DEM's horizontal CRS)."""

    def __init__(self, dem_srs: osr.SpatialReference, geoid: str):
        self.horizontal = _pyproj_crs(horizontal_srs(dem_srs))
        self.grid = None
        self.compound = None
        if is_grid_name(geoid):
            self.grid = HeightConverter(geoid)
            self._to_lonlat = pyproj.Transformer.from_crs(self.horizontal, "EPSG:4326", always_xy=True)
            return
        vertical = vertical_crs(geoid)
        if vertical is None:
            raise InputError(f"{geoid_label(geoid)} is not a vertical CRS or a geoid grid")
        try:
            compound = pyproj.CRS.from_json_dict(
                {
                    "type": "CompoundCRS",
                    "name": f"{self.horizontal.name} + {vertical.name}",
                    "components": [self.horizontal.to_json_dict(), vertical.to_json_dict()],
                }
            )
            group = pyproj.transformer.TransformerGroup(compound, "EPSG:4979", always_xy=True)
        except (CRSError, ProjError) as exc:
            raise InputError(
                f"PROJ has no operation from {vertical.name} heights to ellipsoidal: {exc}"
            ) from exc
        best = group.transformers[0] if group.transformers else None
        if best is None or "ballpark vertical" in best.description.lower():
            missing = sorted({g.short_name for op in group.unavailable_operations for g in op.grids})
            raise InputError(
                f"PROJ cannot convert {vertical.name} heights to ellipsoidal heights here"
                + (f": the grid {' or '.join(missing)} is not installed" if missing else "")
                + ". Put the grid file in PROJ's data folder, or give the geoid grid file itself."
            )
        self.compound = best

    def heights(self, x: np.ndarray, y: np.ndarray, h_in: np.ndarray) -> np.ndarray:
        if self.grid is not None:
            lon, lat = self._to_lonlat.transform(x, y, errcheck=False)
            return h_in + self.grid.geoid_undulation(lon, lat)
        _, _, h = self.compound.transform(x, y, h_in, errcheck=False)
        h = np.asarray(h, float)
        return np.where(np.isfinite(h) & (np.abs(h - h_in) < 1e3), h, np.nan)


def _window(dem_ds: gdal.Dataset, footprint_xy: np.ndarray | None, margin_cells: int = 3):
    """(col0, row0, ncols, nrows) of the DEM covering the footprint (+10 % and a few cells)."""
    w, h = dem_ds.RasterXSize, dem_ds.RasterYSize
    if footprint_xy is None or len(footprint_xy) == 0:
        return 0, 0, w, h
    inv = gdal.InvGeoTransform(dem_ds.GetGeoTransform())
    x, y = footprint_xy[:, 0], footprint_xy[:, 1]
    ok = np.isfinite(x) & np.isfinite(y)
    if not ok.any():
        return 0, 0, w, h
    col = inv[0] + inv[1] * x[ok] + inv[2] * y[ok]
    row = inv[3] + inv[4] * x[ok] + inv[5] * y[ok]
    mc = 0.1 * (col.max() - col.min()) + margin_cells
    mr = 0.1 * (row.max() - row.min()) + margin_cells
    c0 = int(max(0, np.floor(col.min() - mc)))
    r0 = int(max(0, np.floor(row.min() - mr)))
    c1 = int(min(w, np.ceil(col.max() + mc)))
    r1 = int(min(h, np.ceil(row.max() + mr)))
    if c1 - c0 < 2 or r1 - r0 < 2:
        return 0, 0, w, h
    return c0, r0, c1 - c0, r1 - r0


def footprint_in_dem_crs(
    src_ds: gdal.Dataset, dem_srs: osr.SpatialReference, per_edge: int = 21
) -> np.ndarray:
    """The image edges on the ground at the RPC's lowest and highest valid heights
    (HEIGHT_OFF ∓ HEIGHT_SCALE), in the DEM's horizontal CRS: (N, 2)."""
    md = src_ds.GetMetadata("RPC") or {}
    h0, hs = float(md["HEIGHT_OFF"]), abs(float(md["HEIGHT_SCALE"]))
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
    pts = []
    for height in (h0 - hs, h0, h0 + hs):
        try:
            tr = gdal.Transformer(src_ds, None, ["METHOD=RPC", f"RPC_HEIGHT={height}"])
        except RuntimeError:
            tr = None
        if tr is None:  # no window then: the whole DEM
            return np.empty((0, 2))
        out, ok = tr.TransformPoints(0, [(float(c), float(r), 0.0) for c, r in edge])
        out = np.asarray(out, float)[np.asarray(ok, bool)]
        pts.append(out[:, :2])
    lonlat = np.concatenate(pts)
    to_dem = pyproj.Transformer.from_crs("EPSG:4326", _pyproj_crs(horizontal_srs(dem_srs)), always_xy=True)
    x, y = to_dem.transform(lonlat[:, 0], lonlat[:, 1], errcheck=False)
    return np.column_stack([np.asarray(x, float), np.asarray(y, float)])


def _cell_size_m(srs: osr.SpatialReference, gt) -> float:
    size = min(math.hypot(gt[1], gt[4]), math.hypot(gt[2], gt[5]))
    if srs.IsGeographic():
        return size * 111320.0 * 0.5  # the shorter of the degrees (≤ 60° latitude)
    return size * (srs.GetLinearUnits() or 1.0)


def _offset_lattice(und: _Undulation, ogt, nc: int, nr: int, k: int):
    """(lattice rows, offsets interpolated along every column) or None (no lattice)."""
    if k <= 1 or nc < 2 * k or nr < 2 * k:
        return None
    ci = np.unique(np.r_[np.arange(0, nc, k), nc - 1]).astype(float)
    rj = np.unique(np.r_[np.arange(0, nr, k), nr - 1]).astype(float)
    ii, jj = np.meshgrid(ci + 0.5, rj + 0.5)
    x = ogt[0] + ii * ogt[1] + jj * ogt[2]
    y = ogt[3] + ii * ogt[4] + jj * ogt[5]
    off = und.heights(x.ravel(), y.ravel(), np.zeros(x.size)).reshape(x.shape)
    if not np.all(np.isfinite(off)):
        return None  # the geoid ends inside the window: every cell by PROJ (and its message)
    cols = np.arange(nc, dtype=float)
    return rj, np.vstack([np.interp(cols, ci, row) for row in off])


def _lattice_rows(lattice, rows: np.ndarray) -> np.ndarray:
    rj, acols = lattice
    j = np.clip(np.searchsorted(rj, rows, side="right") - 1, 0, len(rj) - 2)
    t = ((rows - rj[j]) / (rj[j + 1] - rj[j]))[:, None]
    return acols[j] * (1.0 - t) + acols[j + 1] * t


def ellipsoidal_dem(
    dem_ds: gdal.Dataset,
    heights: DemHeights,
    footprint_xy: np.ndarray | None = None,
    progress: Callable[[float], None] | None = None,
    info: dict | None = None,
    lattice_m: float = LATTICE_M,
) -> str:
    """A temporary GeoTIFF (``/vsimem/``) of h = H + N on the DEM's own grid (the window
    covering `footprint_xy`, DEM horizontal CRS), in the DEM's horizontal CRS only.

    InputError when the geoid cannot be evaluated somewhere on the DEM's valid cells.
    Release it with :func:`release` (or let the plan's finalizer do it).  ``progress(fraction)``
    is called after every strip of rows; an exception from it (a cancel) removes the raster.
    N comes from PROJ on a lattice (`LATTICE_M`) with bilinear interpolation, verified at
    ~4000 cells against PROJ (≤ `LATTICE_TOLERANCE_M`, else every cell by PROJ); `info`
    receives {cells, lattice_step_cells, max_interpolation_error_m}."""
    if heights.kind != "orthometric" or not heights.geoid:
        raise ValueError("ellipsoidal_dem needs orthometric DEM heights with a geoid")
    srs = _srs_from(dem_ds)
    und = _Undulation(srs, heights.geoid)
    c0, r0, nc, nr = _window(dem_ds, footprint_xy)
    gt = dem_ds.GetGeoTransform()
    band = dem_ds.GetRasterBand(1)
    nodata = band.GetNoDataValue()
    dtype = gdal.GDT_Float64 if band.DataType == gdal.GDT_Float64 else gdal.GDT_Float32
    out_nodata = nodata if nodata is not None and np.isfinite(nodata) else -32768.0
    path = f"/vsimem/rpcortho_dem_h_{uuid.uuid4().hex}.tif"
    out, ogt = _create_height_raster(path, dem_ds, srs, (c0, r0, nc, nr), dtype)
    ob = out.GetRasterBand(1)
    ob.SetNoDataValue(out_nodata)
    missing = 0
    k = max(1, int(lattice_m / max(_cell_size_m(srs, gt), 1e-9))) if lattice_m > 0 else 1
    every = max(1, (nc * nr) // 4000)
    worst = 0.0
    try:
        lattice = _offset_lattice(und, ogt, nc, nr, k)
        for j0 in range(0, nr, STRIP_ROWS):
            rows = min(STRIP_ROWS, nr - j0)
            h, strip_missing, strip_worst = _strip_heights(
                band, und, lattice, ogt, (c0, r0, nc), j0, rows, nodata, out_nodata, every
            )
            missing += strip_missing
            worst = max(worst, strip_worst)
            if ob.WriteArray(h, 0, j0) != 0:
                raise InputError(f"cannot write the ellipsoidal-height DEM: {gdal.GetLastErrorMsg()}")
            if progress is not None:
                progress((j0 + rows) / nr)
        if missing:
            raise InputError(
                f"the geoid {geoid_label(heights.geoid)} does not cover {missing} DEM cells around the "
                "footprint: choose a geoid grid that covers the area"
            )
        out.FlushCache()
        if lattice is not None and worst > LATTICE_TOLERANCE_M:
            out = ob = None
            gdal.Unlink(path)
            return ellipsoidal_dem(dem_ds, heights, footprint_xy, progress, info, lattice_m=0.0)
    except RuntimeError as exc:  # GDAL with exceptions enabled: a read or write error
        out = ob = None
        gdal.Unlink(path)
        raise InputError(f"cannot make the DEM's ellipsoidal heights: {exc}") from None
    except BaseException:
        out = ob = None
        gdal.Unlink(path)
        raise
    out = ob = None
    if info is not None:
        info.update(
            cells=nc * nr,
            lattice_step_cells=k if lattice is not None else 1,
            max_interpolation_error_m=worst if lattice is not None else 0.0,
        )
    return path


def _create_height_raster(path: str, dem_ds: gdal.Dataset, srs: osr.SpatialReference, window, dtype):
    """The empty GeoTIFF at ``path`` for :func:`ellipsoidal_dem`: the DEM's ``window`` (c0, r0,
    nc, nr) of its grid, its horizontal CRS; (dataset, its geotransform)."""
    c0, r0, nc, nr = window
    gt = dem_ds.GetGeoTransform()
    try:
        out = gdal.GetDriverByName("GTiff").Create(path, nc, nr, 1, dtype, ["TILED=YES"])
    except RuntimeError:  # GDAL with exceptions enabled
        out = None
    if out is None:
        raise InputError(f"cannot create the ellipsoidal-height DEM in memory: {gdal.GetLastErrorMsg()}")
    ogt = (
        gt[0] + c0 * gt[1] + r0 * gt[2],
        gt[1],
        gt[2],
        gt[3] + c0 * gt[4] + r0 * gt[5],
        gt[4],
        gt[5],
    )
    out.SetGeoTransform(ogt)
    out.SetProjection(horizontal_srs(srs).ExportToWkt())
    return out, ogt


def _strip_heights(band, und, lattice, ogt, window, j0: int, rows: int, nodata, out_nodata, every: int):
    """h = H + N on ``rows`` rows of the window from row ``j0`` (``window`` = (c0, r0, nc) in the
    DEM), out_nodata where the DEM has no value or the geoid none: (h, cells the geoid does not
    cover, the lattice's largest deviation from PROJ at the checked cells in m, 0 without lattice)."""
    c0, r0, nc = window
    missing, worst = 0, 0.0
    a = band.ReadAsArray(c0, r0 + j0, nc, rows)
    if a is None:
        raise InputError(f"cannot read the DEM: {gdal.GetLastErrorMsg()}")
    a = a.astype(float)
    valid = np.isfinite(a)
    if nodata is not None:
        valid &= a != nodata
    ii, jj = np.meshgrid(np.arange(nc) + 0.5, np.arange(rows) + j0 + 0.5)
    x = ogt[0] + ii * ogt[1] + jj * ogt[2]
    y = ogt[3] + ii * ogt[4] + jj * ogt[5]
    h = np.full(a.shape, out_nodata, float)
    if valid.any() and lattice is not None:
        lat_h = a + _lattice_rows(lattice, np.arange(j0, j0 + rows, dtype=float))
        hv = lat_h[valid]
        sel = np.flatnonzero(valid.ravel())[::every]  # the check against PROJ itself
        exact = und.heights(x.ravel()[sel], y.ravel()[sel], a.ravel()[sel])
        dev = np.abs(exact - lat_h.ravel()[sel])
        worst = float(np.max(dev)) if np.all(np.isfinite(dev)) else math.inf
        bad = ~np.isfinite(hv)
        missing = int(bad.sum())
        hv[bad] = out_nodata
        h[valid] = hv
    elif valid.any():
        hv = und.heights(x[valid], y[valid], a[valid])
        bad = ~np.isfinite(hv)
        missing = int(bad.sum())
        hv[bad] = out_nodata
        h[valid] = hv
    return h, missing, worst


def release(path: str | None) -> None:
    """Delete a temporary DEM written by :func:`ellipsoidal_dem` (never anything else)."""
    if path and path.startswith("/vsimem/rpcortho_dem_h_"):
        gdal.Unlink(path)


class TempDem:
    """Owns a temporary DEM of :func:`ellipsoidal_dem`: released when garbage-collected
    (the plan that holds it, or the planning frame when planning fails) or by `close()`."""

    def __init__(self, path: str):
        self.path = path
        self._finalizer = weakref.finalize(self, release, path)

    def close(self) -> None:
        self._finalizer()


def geoid_error_estimate(src_ds: gdal.Dataset, lon, lat, geoid: str = DEFAULT_GEOID) -> dict | None:
    """What an unknown vertical datum could cost: the geoid undulation N over the footprint
    (lon°, lat°: sample points) and the image displacement it causes, |RPC(h + N) − RPC(h)| at
    h = HEIGHT_OFF, in scan pixels (max).  None if the geoid grid is not available."""
    try:
        conv = HeightConverter(geoid)
    except InputError:
        return None
    lon = np.asarray(lon, float)
    lat = np.asarray(lat, float)
    n = conv.geoid_undulation(lon, lat)
    ok = np.isfinite(n)
    if not ok.any():
        return None
    lon, lat, n = lon[ok], lat[ok], n[ok]
    h0 = float((src_ds.GetMetadata("RPC") or {})["HEIGHT_OFF"])
    try:
        tr = gdal.Transformer(src_ds, None, ["METHOD=RPC"])
    except RuntimeError:
        tr = None
    if tr is None:
        return None
    a, oka = tr.TransformPoints(1, [(float(x), float(y), h0) for x, y in zip(lon, lat)])
    b, okb = tr.TransformPoints(1, [(float(x), float(y), h0 + float(v)) for x, y, v in zip(lon, lat, n)])
    a, b = np.asarray(a, float), np.asarray(b, float)
    good = np.asarray(oka, bool) & np.asarray(okb, bool)
    shift = np.hypot(*(b[good, :2] - a[good, :2]).T) if good.any() else np.array([np.nan])
    return {
        "geoid": geoid,
        "n_min_m": float(n.min()),
        "n_max_m": float(n.max()),
        "max_abs_n_m": float(np.abs(n).max()),
        "max_shift_px": float(np.nanmax(shift)),
    }
