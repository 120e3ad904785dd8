"""Orthorectification of a raster with RPCs over a DEM, through GDAL's warper (method.md §6, §8).

The reference is the plain command ``gdalwarp -rpc -to RPC_DEM=dem.tif -t_srs <CRS> in out``.
With ``RPC_DEM`` gdalwarp silently uses the *exact* transformer (``-et 0``) for every output
pixel, which is slow.  This module builds the same warp with its speed choices explicit and
bounded:

* multithreading (``-multi -wo NUM_THREADS=n``), warp memory (``-wm``, MB);
* how the exact transform is approximated, always measured against it
  (``MAX_DEVIATION_PX`` = 0.05 source px, maximum over whole sampled output rows):

  - **the DEM grid** (default when the DEM is a north-up grid in the target CRS,
    :func:`choose_dem_grid`).  GDAL interpolates the DEM bilinearly, so the output → source
    mapping is smooth inside each DEM cell and has kinks on the lines through the DEM
    cell centres.  The exact transform (GDAL's own RPC transformer, as the plain command
    uses it) is evaluated at nodes on those lines, each cell split into equal parts of
    ≤ 20 output px (:class:`DemGrid`), and handed to gdalwarp as the *output's*
    geolocation arrays (``-to SRC_METHOD=NO_GEOTRANSFORM -to DST_METHOD=GEOLOC_ARRAY``),
    which it interpolates bilinearly: the kinks fall on node lines, so the deviation is
    a few thousandths of a pixel (bench: 0.0024 px) for ~1 exact transform per 360 pixels;
  - **GDAL's approximate transformer** ``-et`` (``error_threshold_px``, the fallback for
    DEMs in another CRS, or when asked).  ``GDALApproxTransform`` transforms the first,
    middle and last point of a row of output pixels exactly and accepts the linear
    interpolation when ``|Δcol| + |Δrow|`` at the middle point is ≤ the threshold, else
    halves the row.  Tested only at middle points, the mapping's curvature and a DEM kink
    can cancel there, so :func:`approximation_deviation` replays GDAL's algorithm on whole
    output rows (for every chunk width the warper may use) against the exact transformer
    and :func:`choose_error_threshold` lowers the threshold until the maximum is ≤ 0.05 px,
    jumping by the measured trend and giving up after a few replays (``-et 0``, the exact
    transform, at once if none passes: the planning must not cost more than it saves).

  One acceptance rule for both (:func:`deviation_acceptable`): the measured maximum ≤
  ``MAX_DEVIATION_PX``.  The plan's notes and ``plan.method_reason`` give the true reason of
  the choice (the DEM's CRS or rotation, or the deviation measured for the rejected candidates).

Heights (method.md §6): GDAL treats RPC heights as ellipsoidal.

* ``"consistent"``: DEM heights are used as they are (same vertical datum as the GCPs); if the
  DEM's CRS is compound, ``RPC_DEM_APPLY_VDATUM_SHIFT=FALSE`` keeps GDAL from converting them.
* ``"ellipsoidal"``: the RPCs are ellipsoidal.  What the DEM's heights are is read from its
  CRS (compound: its vertical CRS) or declared (``dem_heights``, ``geoid``: a grid file or a
  vertical CRS), see core/dem_heights.py.  Orthometric heights are made ellipsoidal **by us**:
  a temporary raster of H + N on the DEM's own grid (PROJ evaluating N at every cell
  centre) is handed to GDAL as ``RPC_DEM`` with ``RPC_DEM_APPLY_VDATUM_SHIFT=FALSE`` and no
  vertical CRS — GDAL's own vertical shift is never used (GDAL 3.6.2's multi-threaded warper
  applied it to only half of the rows), no EPSG code is needed, and the result is the same
  with any number of threads.  With a DEM of unknown vertical datum the heights are used as
  they are and the plan warns with the error that could cause (the geoid undulation over
  the footprint, in m and px).

``RPC_DEMINTERPOLATION=bilinear`` always; ``RPC_DEM_MISSING_VALUE`` only when the caller asks
for a constant height where the DEM has no data (``dem_missing_height_m``).

No occlusion handling: with a DSM instead of a DTM, buildings lean and leave "ghosts".

Output: a tiled, compressed GeoTIFF (or a COG), written to a temporary file in the target
folder and renamed at the end, so a cancel or a failure never leaves a half-written file at
the final path (and an existing file there is only replaced by a complete result).

Pixel convention: GDAL's (origin at the top-left corner, pixel centres at ``i + 0.5``).
"""

from __future__ import annotations

import math
import os
import shlex
import tempfile
import threading
import time
import uuid
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
from osgeo import gdal, osr

from .. import OrientationError
from ..errors import InputError, RpcError
from ..files.gdal_errors import GdalErrors, check_tiff_blocks
from ..files.tempfiles import fsync_path, remove_stale, temp_path
from . import dem_heights as dem_heights_mod

MAX_DEVIATION_PX = 0.05
"""Bound on the geometric deviation from the exact transform (source pixels, Euclidean), as
applied by :func:`deviation_acceptable` to the maximum on the sampled pixels."""

GDAL_CACHE_MAX_BYTES = 256 * 1024 * 1024
"""GDAL's block cache is capped at this during a run (restored after), to bound memory."""

DEFAULT_ERROR_THRESHOLD_PX = 0.05
"""First ``-et`` tried by :func:`choose_error_threshold` (ERROR_THRESHOLD_LADDER_PX); lowered
until verified."""

MAX_ERROR_THRESHOLD_PX = 0.5
HEIGHT_RANGE_M = (-12_000.0, 10_000.0)
"""Heights a terrain can have (m): a constant height for a DEM's missing part outside it is a
mistake (−1e9 m sends GDAL's RPC inverse into minutes of iterations)."""
DEFAULT_WARP_MEMORY_MB = 128
WARP_MEMORY_RANGE_MB = (16, 4096)
RESAMPLING_METHODS = ("near", "bilinear", "cubic", "cubicspline", "lanczos", "average", "mode")
HEIGHT_MODES = ("consistent", "ellipsoidal")
HEIGHT_MODE_METADATA_KEYS = ("HEIGHT_MODE", "RPCORTHO_HEIGHT_MODE")
"""Metadata items (default domain or the ``RPC_ORTHO`` domain) where the RPC VRT records
the height mode its RPCs were fitted in: ``consistent`` or ``ellipsoidal``."""

ProgressFn = Callable[[float, str], bool]
"""``progress(fraction 0…1, message) -> keep_going``; return False to cancel."""


class WarpCancelledError(OrientationError):
    """The user cancelled the orthorectification; nothing was written at the output path."""


# --- progress and cancel while planning -----------------------------------------------------------
# The planning phase (checks, DEM coverage, footprint, the method's nodes and its verification on
# whole rows) takes seconds on a large scan. `plan_orthorectify(progress=…)` reports it and can be
# cancelled there: its loops call `_planning_tick`, which maps the loop's own fraction into the
# range of the current `_planning_stage` and raises WarpCancelledError when `progress` returns
# False. The state is per thread (QGIS runs algorithms in worker threads at once); without a
# `progress` the ticks do nothing.

_PLANNING = threading.local()


class _PlanningProgress:
    def __init__(self, progress: ProgressFn):
        self.progress = progress
        self.lo, self.hi = 0.0, 1.0
        self.last = 0.0


@contextmanager
def _planning_progress(progress: ProgressFn | None):
    """Within the block, `_planning_tick` reports to `progress` (fraction 0…1 of the planning)."""
    before = getattr(_PLANNING, "state", None)
    _PLANNING.state = _PlanningProgress(progress) if progress is not None else None
    try:
        yield
    finally:
        _PLANNING.state = before


def _planning_range(lo: float, hi: float) -> None:
    """The ticks from now on fill [lo, hi] of the whole planning (top-level steps)."""
    st = getattr(_PLANNING, "state", None)
    if st is not None:
        st.lo, st.hi = lo, hi


@contextmanager
def _planning_stage(lo: float, hi: float):
    """The ticks inside the block fill [lo, hi] of the enclosing stage's range."""
    st = getattr(_PLANNING, "state", None)
    if st is None:
        yield
        return
    outer = (st.lo, st.hi)
    span = outer[1] - outer[0]
    st.lo, st.hi = outer[0] + span * lo, outer[0] + span * hi
    try:
        yield
    finally:
        st.lo, st.hi = outer


def _planning_tick(fraction: float = 0.0, message: str = "checking the inputs") -> None:
    """Report `fraction` (0…1) of the current planning stage; WarpCancelledError on a cancel.
    Reported values never go back (a stage run again, e.g. for the next candidate, does not
    move the bar backwards)."""
    st = getattr(_PLANNING, "state", None)
    if st is None:
        return
    f = st.lo + (st.hi - st.lo) * min(max(float(fraction), 0.0), 1.0)
    st.last = max(st.last, f)
    if not st.progress(st.last, message):
        raise WarpCancelledError(
            "orthorectification cancelled while checking the inputs and planning: nothing was written"
        )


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
    """The height mode recorded in the raster's metadata by core/rpc_io.py, if any."""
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
        fwd = osr.CoordinateTransformation(wgs84, target_srs)
        inv = osr.CoordinateTransformation(target_srs, wgs84)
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
    core/dem_heights.py for an orthometric DEM): GDAL is told to apply no vertical shift."""
    if height_mode not in HEIGHT_MODES:
        raise InputError(f"unknown height mode {height_mode!r}: use one of {', '.join(HEIGHT_MODES)}")
    opts = [f"RPC_DEM={dem_path}", "RPC_DEMINTERPOLATION=bilinear"]
    if height_mode == "consistent":
        if dem_srs.IsCompound():
            opts.append("RPC_DEM_APPLY_VDATUM_SHIFT=FALSE")
    else:
        # the DEM holds ellipsoidal heights already (core/dem_heights.py made them): no shift by GDAL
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
    ct = osr.CoordinateTransformation(target_srs, dem_srs)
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


@dataclass
class GridLayout:
    """Where the nodes of a :class:`DemGrid` are: node (i, j), 0 ≤ i < nx, 0 ≤ j < ny, sits
    at the output pixel position (``x_offset_px + i·x_step_px``, ``y_offset_px + j·y_step_px``),
    GDAL's pixel-corner convention (pixel centres at ``k + 0.5``)."""

    x_offset_px: float
    y_offset_px: float
    x_step_px: float
    y_step_px: float
    nx: int
    ny: int


@dataclass
class DemGrid:
    """The exact transform (output pixel → source pixel, through the RPCs and the DEM) at
    nodes placed on the DEM's cell lines, for gdalwarp's geolocation-array transformer.

    GDAL interpolates the DEM bilinearly, so the output → source mapping has kinks along
    the lines through the DEM cell centres and is smooth in between.  When the DEM is in the
    target CRS and north-up those lines are straight lines of the output grid; nodes on them
    (and on equally spaced lines between two of them) let bilinear interpolation
    follow the mapping to a few thousandths of a pixel, where GDAL's approximate transformer
    (linear along rows, tested only at middle points) cannot.

    ``cols``/``rows`` (ny, nx) hold the exact source column/row at the nodes of ``layout``,
    in GDAL's pixel-corner convention.  Nodes whose transform fails hold −1e7 (outside any
    source)."""

    layout: GridLayout
    cols: np.ndarray
    rows: np.ndarray

    @property
    def nodes(self) -> int:
        return int(self.cols.size)

    def geolocation_metadata(self, path: str) -> dict:
        """GDAL GEOLOCATION metadata (TOP_LEFT_CORNER convention) for arrays stored at ``path``
        (band 1: source column, band 2: source row)."""
        g = self.layout
        return {
            "X_DATASET": path,
            "X_BAND": "1",
            "Y_DATASET": path,
            "Y_BAND": "2",
            "PIXEL_OFFSET": repr(float(g.x_offset_px)),
            "LINE_OFFSET": repr(float(g.y_offset_px)),
            "PIXEL_STEP": repr(float(g.x_step_px)),
            "LINE_STEP": repr(float(g.y_step_px)),
            "GEOREFERENCING_CONVENTION": "TOP_LEFT_CORNER",
        }


@dataclass
class OrthoPlan:
    """Everything the warp needs, explicit: what :func:`run_orthorectify` executes and logs."""

    source_path: str
    dem_path: str
    output_path: str
    target_wkt: str
    target_label: str  # what the user gave (EPSG:23700), for the command line
    resolution_m: float
    bounds: tuple[float, float, float, float]  # xmin, ymin, xmax, ymax, target CRS
    transformer_options: list[str]
    height_mode: str
    resampling: str = "near"
    error_threshold_px: float = DEFAULT_ERROR_THRESHOLD_PX
    threads: int = 2
    warp_memory_mb: int = DEFAULT_WARP_MEMORY_MB
    nodata: float | None = None
    alpha: bool = False
    cog: bool = False
    overviews: bool = True
    compress: str = "DEFLATE"
    gsd_m: float = float("nan")
    coverage: DemCoverage | None = None
    deviation: dict | None = None
    notes: list[str] = field(default_factory=list)
    grid: DemGrid | None = None  # the DEM-grid method's nodes; None: GDAL's -et
    method_reason: str = ""  # why this method was chosen (the true cause, logged in the notes)
    verifications: int = 0  # candidate methods measured on the sample rows while planning
    dem_heights: dem_heights_mod.DemHeights | None = None  # what the DEM's heights are (ellipsoidal mode)
    height_dem: dem_heights_mod.TempDem | None = field(default=None, repr=False)  # our H + N raster
    warnings: list[str] = field(default_factory=list)
    geoid_error: dict | None = None  # unknown vertical datum: what it could cost (dem_heights)

    @property
    def method(self) -> str:
        """The method: "dem-grid" (exact nodes on the DEM cell lines) or "approx" (gdalwarp -et)."""
        return "approx" if self.grid is None else "dem-grid"

    @property
    def size(self) -> tuple[int, int]:
        xmin, ymin, xmax, ymax = self.bounds
        return (round((xmax - xmin) / self.resolution_m), round((ymax - ymin) / self.resolution_m))

    @property
    def geotransform(self) -> tuple[float, ...]:
        xmin, _, _, ymax = self.bounds
        return (xmin, self.resolution_m, 0.0, ymax, 0.0, -self.resolution_m)

    def creation_options(self) -> list[str]:
        opts = [
            "TILED=YES",
            "BLOCKXSIZE=512",
            "BLOCKYSIZE=512",
            f"COMPRESS={self.compress}",
            "BIGTIFF=IF_SAFER",
        ]
        if self.compress in ("DEFLATE", "LZW", "ZSTD"):
            opts.append("PREDICTOR=2")
        opts.append(f"NUM_THREADS={self.threads}")
        return opts

    def kernel_kwargs(self) -> dict:
        """gdal.WarpOptions of the warp itself, whichever transformer: resampling, threads,
        warp memory (the speed choices the command line logs)."""
        return dict(
            resampleAlg=self.resampling,
            multithread=self.threads > 1,
            warpOptions=[f"NUM_THREADS={self.threads}", "INIT_DEST=NO_DATA"],
            warpMemoryLimit=self.warp_memory_mb,
        )

    def warp_options_kwargs(self) -> dict:
        """gdal.WarpOptions of the -et method: gdalwarp creates the output."""
        kw = dict(
            format="GTiff",
            dstSRS=self.target_wkt,
            outputBounds=self.bounds,
            xRes=self.resolution_m,
            yRes=self.resolution_m,
            rpc=True,
            transformerOptions=list(self.transformer_options),
            errorThreshold=self.error_threshold_px,
            creationOptions=self.creation_options(),
            dstAlpha=self.alpha,
            **self.kernel_kwargs(),
        )
        if self.nodata is not None:
            kw["dstNodata"] = self.nodata
        return kw

    def gdalwarp_command(self) -> str:
        """The equivalent gdalwarp command line (plus the overview/COG step, if any)."""
        xmin, ymin, xmax, ymax = self.bounds
        args = ["gdalwarp", "-rpc"]
        for o in self.transformer_options:
            args += ["-to", o]
        args += ["-t_srs", self.target_label or self.target_wkt]
        args += ["-te", *(f"{v:.4f}" for v in (xmin, ymin, xmax, ymax))]
        args += ["-tr", f"{self.resolution_m:.6g}", f"{self.resolution_m:.6g}"]
        args += [
            "-r",
            self.resampling,
            "-et",
            f"{self.error_threshold_px:g}",
            "-wm",
            str(self.warp_memory_mb),
        ]
        if self.threads > 1:
            args += ["-multi"]
        args += ["-wo", f"NUM_THREADS={self.threads}", "-wo", "INIT_DEST=NO_DATA"]
        if self.nodata is not None:
            args += ["-dstnodata", f"{self.nodata:g}"]
        if self.alpha:
            args += ["-dstalpha"]
        for o in self.creation_options():
            args += ["-co", o]
        args += [self.source_path, self.output_path]
        cmd = shlex.join(str(a) for a in args)
        if self.grid is not None:
            g = self.grid.layout
            cmd += (
                f"  # this exact transform is evaluated at {g.nx} × {g.ny} nodes on "
                f"the DEM cell lines ({g.x_step_px:.3f} × {g.y_step_px:.3f} output px apart) and "
                "interpolated bilinearly between them: gdalwarp -to SRC_METHOD=NO_GEOTRANSFORM "
                "-to DST_METHOD=GEOLOC_ARRAY with the nodes as the output's GEOLOCATION arrays"
            )
        if self.cog:
            cmd += "  # then: gdal_translate -of COG -co COMPRESS=" + self.compress + " (internal overviews)"
        elif self.overviews:
            cmd += "  # then: gdaladdo -r average " + shlex.quote(self.output_path)
        return cmd


def _resolve_height_mode(src_ds: gdal.Dataset, height_mode: str | None) -> tuple[str, str]:
    recorded = height_mode_from_metadata(src_ds)
    if height_mode in (None, "", "auto"):
        return (recorded or "consistent"), (
            "recorded in the RPC raster's metadata" if recorded else "default"
        )
    if height_mode not in HEIGHT_MODES:
        raise InputError(f"unknown height mode {height_mode!r}: use auto, consistent or ellipsoidal")
    return height_mode, "asked"


def _recorded_geoid_grid(src_ds: gdal.Dataset) -> str | None:
    """The geoid grid the RPC raster records (a frame photo whose GCP heights were converted),
    unless its heights are ellipsoidal by construction (native)."""
    for domain in ("RPC_ORTHO", ""):
        md = src_ds.GetMetadata(domain) or {}
        if str(md.get("RPCORTHO_HEIGHTS_NATIVE", "")).strip().upper() in ("YES", "TRUE", "1"):
            return None
        grid = str(md.get("RPCORTHO_GEOID_GRID", "")).strip()
        if grid:
            return grid
    return None


def _warn_unknown_vertical_datum(plan: OrthoPlan, src_ds: gdal.Dataset) -> None:
    """Ellipsoidal RPCs on a DEM of unknown vertical datum: warn with what it could cost."""
    pts = plan.coverage.footprint if plan.coverage is not None else np.empty((0, 2))
    est = None
    if len(pts):
        ct = osr.CoordinateTransformation(_srs(plan.target_wkt), _srs("EPSG:4326"))
        ll = np.asarray(ct.TransformPoints([(float(x), float(y)) for x, y in pts]), float)
        est = dem_heights_mod.geoid_error_estimate(src_ds, ll[:, 0], ll[:, 1])
    plan.geoid_error = est
    text = (
        "the RPC heights are ellipsoidal but the DEM's vertical datum is unknown (its CRS has no "
        "vertical part and none was declared): its heights are used as ellipsoidal heights."
    )
    if est is not None:
        text += (
            f" If they are orthometric, the geoid is missing from them: {est['geoid']} gives "
            f"N = {est['n_min_m']:.1f}…{est['n_max_m']:.1f} m over the footprint, an error of up to "
            f"{est['max_abs_n_m']:.1f} m in height that moves the orthophoto by up to "
            f"{est['max_shift_px']:.1f} px of the scan (≈ {est['max_shift_px'] * plan.gsd_m:.1f} m)."
        )
    text += " Declare the DEM's heights: orthometric with its geoid (grid or vertical CRS), or ellipsoidal."
    plan.warnings.append(text)
    plan.notes.append("WARNING: " + text)


def plan_orthorectify(*args, progress: ProgressFn | None = None, **kwargs) -> OrthoPlan:
    """Check the inputs and build the warp plan (arguments: :func:`_plan_orthorectify`).

    ``progress(fraction 0…1 of the planning, message) -> keep_going`` is called between the
    checks and inside every planning loop (rows, node batches, candidates), so the caller's bar
    moves and a cancel (False) stops the planning within one row or batch of exact transforms,
    with WarpCancelledError (planning writes nothing on disk).

    Raises InputError / RpcError with a message naming the problem and the fix for: a
    raster without RPCs, a DEM that does not cover the footprint (unless
    ``dem_missing_height_m`` is given), an output folder that does not exist, a target CRS
    without an inverse, parameters out of range.  The error is raised afresh, without the
    traceback of the frames that held GDAL datasets and transformers, so that these are
    closed at once (a dataset kept alive by a traceback until after QGIS's exit crashes)."""
    err = None
    try:
        with _planning_progress(progress):
            _planning_tick(0.0)
            plan = _plan_orthorectify(*args, **kwargs)
            _planning_tick(1.0, "planned")
            return plan
    except OrientationError as e:
        err = type(e)(str(e))
    raise err


def _plan_orthorectify(
    source_path: str,
    dem_path: str,
    output_path: str,
    target_crs: str,
    resolution_m: float | None = None,
    bounds: tuple[float, float, float, float] | None = None,
    resampling: str = "near",
    height_mode: str | None = None,
    dem_missing_height_m: float | None = None,
    nodata: float | None = None,
    alpha: bool = False,
    cog: bool = False,
    overviews: bool = True,
    error_threshold_px: float | None = None,
    threads: int | None = None,
    warp_memory_mb: int = DEFAULT_WARP_MEMORY_MB,
    compress: str = "DEFLATE",
    verify: bool = True,
    dem_heights: str | None = "auto",
    geoid: str | None = None,
) -> OrthoPlan:
    """The warp plan.  ``dem_heights`` ("auto", "ellipsoidal", "orthometric") and ``geoid``
    (a grid file name/path or a vertical CRS) say what the DEM's heights are when the RPCs
    are ellipsoidal (core/dem_heights.py; "auto": the DEM's compound CRS, else the grid the
    RPC raster records, else unknown).  ``error_threshold_px=None`` chooses and
    verifies the threshold (:func:`choose_error_threshold`); an explicit value is verified
    too when ``verify`` (the measured deviation is stored in ``plan.deviation``)."""
    src_ds = open_raster(source_path, "raster to orthorectify")
    md = rpc_metadata(src_ds)
    dem_ds = open_raster(dem_path, "DEM")
    dem_srs = _dem_srs(dem_ds)
    target_srs = _srs(target_crs)
    check_target_crs(target_srs, float(md["LONG_OFF"]), float(md["LAT_OFF"]))

    out_dir = os.path.dirname(os.path.abspath(output_path))
    if not os.path.isdir(out_dir):
        raise InputError(
            f"the output folder {out_dir!r} does not exist: create it or choose another output path"
        )
    if not os.access(out_dir, os.W_OK):
        raise InputError(f"the output folder {out_dir!r} is not writable: choose another output path")
    if os.path.abspath(output_path) in (os.path.abspath(source_path), os.path.abspath(dem_path)):
        raise InputError("the output path is one of the inputs: choose another output path")
    if resampling not in RESAMPLING_METHODS:
        raise InputError(f"unknown resampling {resampling!r}: use one of {', '.join(RESAMPLING_METHODS)}")
    if not WARP_MEMORY_RANGE_MB[0] <= int(warp_memory_mb) <= WARP_MEMORY_RANGE_MB[1]:
        raise InputError(f"warp memory must be {WARP_MEMORY_RANGE_MB[0]}…{WARP_MEMORY_RANGE_MB[1]} MB")
    ncpu = os.cpu_count() or 1
    threads = ncpu if not threads else max(1, min(int(threads), ncpu))
    if error_threshold_px is not None and not 0.0 <= error_threshold_px <= MAX_ERROR_THRESHOLD_PX:
        raise InputError(f"the approximation error threshold must be 0…{MAX_ERROR_THRESHOLD_PX} px")
    for name, value in (
        ("resolution", resolution_m),
        ("the constant height for the missing DEM part", dem_missing_height_m),
    ):
        if value is not None and not math.isfinite(value):
            raise InputError(f"{name} must be a finite number (found {value!r})")
    if (
        dem_missing_height_m is not None
        and not HEIGHT_RANGE_M[0] <= dem_missing_height_m <= HEIGHT_RANGE_M[1]
    ):
        raise InputError(
            "the constant height for the missing DEM part must be "
            f"{HEIGHT_RANGE_M[0]:g}…{HEIGHT_RANGE_M[1]:g} m (found {dem_missing_height_m:g} m)"
        )

    mode, mode_source = _resolve_height_mode(src_ds, height_mode)
    notes = [f"height mode: {mode} ({mode_source})"]
    heights, height_dem, rpc_dem_path = None, None, str(dem_path)
    if mode == "ellipsoidal":
        heights = dem_heights_mod.resolve_dem_heights(
            dem_srs, dem_heights, geoid, _recorded_geoid_grid(src_ds)
        )
        notes.append(heights.describe())
        if heights.kind == "orthometric":
            hinfo: dict = {}
            # freed with the plan, or with this frame if planning fails
            height_dem = dem_heights_mod.TempDem(
                dem_heights_mod.ellipsoidal_dem(
                    dem_ds,
                    heights,
                    dem_heights_mod.footprint_in_dem_crs(src_ds, dem_srs),
                    progress=lambda f: _planning_tick(0.01 * f, "the DEM's ellipsoidal heights"),
                    info=hinfo,
                )
            )
            rpc_dem_path = height_dem.path
            dem_ds = open_raster(rpc_dem_path, "ellipsoidal-height DEM")
            dem_srs = _dem_srs(dem_ds)
            notes.append(
                f"DEM made ellipsoidal by us: h = H + N ({dem_heights_mod.geoid_label(heights.geoid)}; "
                + (
                    f"N by PROJ every {hinfo['lattice_step_cells']} DEM cells, bilinear between, "
                    f"max {1000 * hinfo['max_interpolation_error_m']:.3f} mm from PROJ at sampled cells"
                    if hinfo.get("lattice_step_cells", 1) > 1
                    else "N by PROJ at every DEM cell centre"
                )
                + f") on the DEM's own grid ({dem_ds.RasterXSize} × "
                f"{dem_ds.RasterYSize} cells around the footprint), handed to GDAL as {rpc_dem_path} "
                "needing no vertical shift"
            )
    options = transformer_options(rpc_dem_path, dem_srs, mode, dem_missing_height_m)

    _planning_tick(0.01)
    coverage = dem_coverage(src_ds, dem_ds, target_srs, options)
    _planning_tick(0.05, "footprint")
    if coverage.fraction < 0.999:
        if dem_missing_height_m is None:
            raise InputError(
                coverage.describe()
                + ": use a DEM that covers the whole image, or give a constant height for the missing part"
            )
        notes.append(coverage.describe() + f"; using the constant height {dem_missing_height_m:.2f} m there")

    centre_h = None
    if coverage.covered.any():
        centre_h = None  # HEIGHT_OFF is the RPC's own mid height
    gsd = estimate_gsd_m(src_ds, target_srs, centre_h)
    if resolution_m is None or resolution_m <= 0:
        digits = 2 - int(math.floor(math.log10(gsd)))
        resolution_m = round(gsd, digits)
        notes.append(f"resolution: {resolution_m:g} (GSD estimate {gsd:.4f} m at the scene centre)")
    if bounds is None:
        xmin, ymin, xmax, ymax = footprint_bounds(src_ds, target_srs, options)
        _planning_tick(0.08, "footprint")
        r = resolution_m
        bounds = (
            math.floor(xmin / r) * r,
            math.floor(ymin / r) * r,
            math.ceil(xmax / r) * r,
            math.ceil(ymax / r) * r,
        )
    else:
        bounds = tuple(float(v) for v in bounds)
        if not all(math.isfinite(v) for v in bounds):
            raise InputError(f"the extent must be four finite numbers (found {bounds!r})")
        if not (bounds[2] > bounds[0] and bounds[3] > bounds[1]):
            raise InputError("the extent is empty (xmax ≤ xmin or ymax ≤ ymin)")
        fx0, fy0, fx1, fy1 = footprint_bounds(src_ds, target_srs, options)
        if bounds[0] >= fx1 or bounds[2] <= fx0 or bounds[1] >= fy1 or bounds[3] <= fy0:
            raise InputError(
                f"the extent {bounds[0]:.2f}, {bounds[1]:.2f} – {bounds[2]:.2f}, {bounds[3]:.2f} does not "
                f"overlap the image's footprint on the DEM ({fx0:.2f}, {fy0:.2f} – {fx1:.2f}, {fy1:.2f} "
                "in the target CRS): choose an extent over the image or leave it empty (the whole footprint)"
            )
    if nodata is None and not alpha:
        nodata = 0.0

    plan = OrthoPlan(
        source_path=str(source_path),
        dem_path=str(dem_path),
        output_path=str(output_path),
        target_wkt=target_srs.ExportToWkt(),
        target_label=str(target_crs)
        if not str(target_crs).lstrip().startswith(("PROJCS", "GEOGCS", "{"))
        else "",
        resolution_m=float(resolution_m),
        bounds=bounds,
        transformer_options=options,
        height_mode=mode,
        resampling=resampling,
        threads=threads,
        warp_memory_mb=int(warp_memory_mb),
        nodata=nodata,
        alpha=alpha,
        cog=cog,
        overviews=overviews,
        compress=compress,
        gsd_m=gsd,
        coverage=coverage,
        notes=notes,
        dem_heights=heights,
        height_dem=height_dem,
    )
    if heights is not None and heights.kind == "unknown":
        _warn_unknown_vertical_datum(plan, src_ds)
    w, h = plan.size
    if w * h > 2_000_000_000 or w < 1 or h < 1:
        raise InputError(f"the output would be {w} × {h} pixels: check the resolution and the extent")
    _planning_range(0.1, 1.0)  # the method's nodes and its verification on whole rows
    _planning_tick(0.0, "verifying the geometry")
    if error_threshold_px is None:
        cache: dict = {}
        if choose_dem_grid(plan, src_ds, dem_ds, cache=cache):
            notes.append(
                f"geometry: the exact RPC + DEM transform at {plan.grid.nodes} nodes on the DEM cell lines, "
                f"bilinear in between ({plan.method_reason})"
            )
        else:
            grid_reason = plan.method_reason
            plan.error_threshold_px, plan.deviation = choose_error_threshold(
                plan, src_ds, rows_data=cache.get("rows")
            )
            how = (
                f"GDAL's approximate transformer at -et {plan.error_threshold_px:g} px"
                if plan.error_threshold_px > 0
                else "the exact transform at every output pixel (-et 0, as the plain command)"
            )
            notes.append(f"geometry: {how}: not the DEM grid because {grid_reason}; {plan.method_reason}")
    else:
        plan.error_threshold_px = float(error_threshold_px)
        plan.method_reason = f"the error threshold -et {plan.error_threshold_px:g} px was asked"
        if verify:
            plan.deviation = approximation_deviation(plan, src_ds)
            plan.verifications = 1
            plan.method_reason += f", measured max {plan.deviation['max_px']:.4f} px"
        notes.append(f"geometry: GDAL's approximate transformer: {plan.method_reason}")
    return plan


def _approx_row(xs: np.ndarray, exact: np.ndarray, max_error: float) -> np.ndarray:
    """Replay GDALApproxTransform (GDAL 3.x) on one row: ``xs`` the destination x of each
    point, ``exact`` (n, 2) the exact source (col, row) of each; returns what GDAL's
    approximate transformer returns for the row."""
    n = len(xs)
    out = exact.copy()
    if max_error <= 0.0 or n <= 5:
        return out
    stack = [(0, n)]
    while stack:
        i0, m = stack.pop()
        mid = (m - 1) // 2
        s, c, e = i0, i0 + mid, i0 + m - 1
        slope = (exact[e] - exact[s]) / (xs[e] - xs[s])
        err = np.abs(exact[s] + slope * (xs[c] - xs[s]) - exact[c]).sum()
        if err > max_error:
            # first half: [i0, i0 + mid) ; second half: [i0 + mid, i0 + m)
            if mid > 5:
                stack.append((i0, mid))
            if m - mid > 5:
                stack.append((i0 + mid, m - mid))
            # halves of ≤ 5 points are transformed exactly: `out` already holds exact values
        else:
            seg = slice(s, e + 1)
            out[seg] = exact[s] + np.outer(xs[seg] - xs[s], slope)
    return out


def _output_transformer(plan: OrthoPlan, src_ds: gdal.Dataset) -> gdal.Transformer:
    """The exact transformer the plain command uses: output pixel ↔ source pixel."""
    dst = gdal.GetDriverByName("MEM").Create("", 1, 1, 1, gdal.GDT_Byte)
    dst.SetGeoTransform(plan.geotransform)
    dst.SetProjection(plan.target_wkt)
    return _rpc_transformer(src_ds, dst, plan.transformer_options)


def _sample_ys(h: int, rows: int) -> np.ndarray:
    """Pixel-centre y of ``rows`` output rows spread over an output of height ``h``."""
    return np.floor((np.arange(rows) + 0.5) / rows * h) + 0.5


def _exact_rows(
    plan: OrthoPlan, src_ds: gdal.Dataset, rows: int
) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Exact source (col, row) at every pixel centre of ``rows`` output rows spread over the
    grid: (exact (w, 2), transform ok (w,), inside the source image (w,)) per row."""
    w, h = plan.size
    tr = _output_transformer(plan, src_ds)
    xs = np.arange(w) + 0.5
    out = []
    for i, y in enumerate(_sample_ys(h, rows)):
        _planning_tick(i / rows, "verifying the geometry")
        exact, ok = _transform(tr, 1, np.column_stack([xs, np.full(w, y)]))
        inside = ok & (exact[:, 0] >= 0) & (exact[:, 1] >= 0)
        inside &= (exact[:, 0] <= src_ds.RasterXSize) & (exact[:, 1] <= src_ds.RasterYSize)
        out.append((exact, ok, inside))
    return out


def chunk_widths(width: int, min_width: int = 512, levels: int = 4) -> list[int]:
    """Output chunk widths the warper may use: it halves the destination window until a
    chunk fits the warp memory, so widths are W, W/2, W/4, … (``levels`` of them)."""
    widths = [width]
    while len(widths) < levels and widths[-1] // 2 >= min_width:
        widths.append((widths[-1] + 1) // 2)
    return widths


def _approx_rows(xs: np.ndarray, exact: np.ndarray, max_error: float) -> np.ndarray:
    """:func:`_approx_row` on many rows at once (``exact`` (rows, n, 2)), all segments of one
    halving level in one array operation: the same arithmetic, so the same numbers, 2–7× faster
    than the per-row loop (bench 3000 × 2850, EPSG:4326 DEM, 127 rows: 0.17–0.27 s CPU per
    threshold against 0.5–1.7 s, the exact rows themselves 0.5 s)."""
    out = exact.copy()
    nrows, n = exact.shape[:2]
    if max_error <= 0.0 or n <= 5 or nrows == 0:
        return out
    rr = np.arange(nrows)
    i0 = np.zeros(nrows, dtype=np.int64)
    m = np.full(nrows, n, dtype=np.int64)
    while rr.size:
        mid = (m - 1) // 2
        s, c, e = i0, i0 + mid, i0 + m - 1
        es, ec, ee = exact[rr, s], exact[rr, c], exact[rr, e]
        slope = (ee - es) / (xs[e] - xs[s])[:, None]
        err = np.abs(es + slope * (xs[c] - xs[s])[:, None] - ec).sum(axis=1)
        bad = err > max_error
        good = ~bad
        if good.any():
            length = m[good]
            seg = np.repeat(np.arange(int(good.sum())), length)
            offset = np.arange(int(length.sum())) - np.repeat(np.cumsum(length) - length, length)
            s_good = s[good][seg]
            cols = s_good + offset
            out[rr[good][seg], cols] = es[good][seg] + (xs[cols] - xs[s_good])[:, None] * slope[good][seg]
        b_rr, b_i0, b_m, b_mid = rr[bad], i0[bad], m[bad], mid[bad]
        first, second = b_mid > 5, (b_m - b_mid) > 5  # halves of ≤ 5 points stay exact
        rr = np.concatenate([b_rr[first], b_rr[second]])
        i0 = np.concatenate([b_i0[first], (b_i0 + b_mid)[second]])
        m = np.concatenate([b_mid[first], (b_m - b_mid)[second]])
    return out


def _deviation(rows_data, width: int, error_threshold_px: float) -> dict:
    """GDAL's approximate transformer at ``error_threshold_px`` replayed on the exact rows of
    :func:`_exact_rows`, for every chunk width the warper may use: the deviation's statistics."""
    xs = np.arange(width) + 0.5
    parts = []
    if not rows_data:
        return _deviation_stats(parts, 0, error_threshold_px)
    exact = np.stack([r[0] for r in rows_data])
    ok = np.stack([r[1] for r in rows_data])
    inside = np.stack([r[2] for r in rows_data])
    chunks = [(cw, start) for cw in chunk_widths(width) for start in range(0, width, cw)]
    for i, (cw, start) in enumerate(chunks):
        _planning_tick(i / len(chunks), "verifying the geometry")
        seg = slice(start, min(start + cw, width))
        rows = ok[:, seg].all(axis=1)  # GDAL falls back to the exact transform when an end point fails
        if not rows.any():
            continue
        ex = exact[rows, seg]
        diff = _approx_rows(xs[seg], ex, error_threshold_px) - ex
        d = np.hypot(diff[..., 0], diff[..., 1])[inside[rows, seg]]
        if d.size:
            parts.append(d)
    return _deviation_stats(parts, len(rows_data), error_threshold_px)


def _deviation_stats(parts: list, rows: int, error_threshold_px: float) -> dict:
    """max / 99.9th percentile / RMS (source px) of the deviations in ``parts``."""
    d = np.concatenate(parts) if parts else np.zeros(0)
    return {
        "error_threshold_px": error_threshold_px,
        "max_px": float(d.max()) if d.size else 0.0,
        "p999_px": float(np.percentile(d, 99.9)) if d.size else 0.0,
        "rms_px": float(np.sqrt((d**2).mean())) if d.size else 0.0,
        "points": int(d.size),
        "rows": rows,
    }


SAMPLE_POINTS = 400_000
"""Exact evaluations spent on verifying a threshold: whole output rows, at least 16 rows."""


def sample_rows(plan: OrthoPlan) -> int:
    """Rows to replay: the SAMPLE_POINTS budget in whole rows, at least 16, at most all."""
    w, h = plan.size
    return int(min(h, max(16, SAMPLE_POINTS // max(w, 1))))


def approximation_deviation(
    plan: OrthoPlan, src_ds: gdal.Dataset | None = None, rows: int | None = None
) -> dict:
    """Measured deviation (source pixels) of GDAL's approximate transformer at
    ``plan.error_threshold_px`` from the exact transformer, on ``rows`` whole output rows.

    Each row is split as the warper's chunks may split it (:func:`chunk_widths`) and GDAL's
    algorithm is replayed on every piece against the exact ``GenImgProjTransformer``
    evaluated at every pixel centre of the row (pixels whose exact position falls outside
    the source image are not counted: they are nodata in both)."""
    src_ds = src_ds or open_raster(plan.source_path)
    rows = rows or sample_rows(plan)
    with _planning_stage(0.0, 0.8):
        rows_data = _exact_rows(plan, src_ds, rows)
    with _planning_stage(0.8, 1.0):
        return _deviation(rows_data, plan.size[0], plan.error_threshold_px)


ERROR_THRESHOLD_LADDER_PX = (0.05, 0.035, 0.025, 0.018, 0.0125, 0.009, 0.00625, 0.0045, 0.003, 0.002)


def deviation_acceptable(dev: dict, max_deviation_px: float = MAX_DEVIATION_PX) -> bool:
    """The acceptance rule: the maximum deviation from the exact transform on the sampled
    pixels is ≤ ``max_deviation_px``.

    With GDAL's approximate transformer this needs small thresholds: it tests the
    interpolation only at the middle point of each row segment, and the smooth curvature of
    the mapping and a DEM kink of opposite sign can cancel there (measured on the bench
    scene: max ≈ 0.06 px at -et 0.02, 0.044 px at -et 0.01, 0.030 px at -et 0.005).  The
    DEM-grid method (:func:`choose_dem_grid`) does not have this weakness."""
    return dev["max_px"] <= max_deviation_px


ET_MAX_VERIFICATIONS = 3
"""At most this many thresholds of the ladder are replayed.  The verification then costs the
exact sample rows (SAMPLE_POINTS transforms: ≈ 1 % of the plain command's at 6000 × 5700 px) and
≤ 3 replays (:func:`_approx_rows`, each ≈ 0.3–0.5 × the rows' time on the bench at 3000 × 2850);
the old search replayed all 10 rungs, row by row in Python, when none passed."""
ET_TREND_MARGIN = 1.5
"""After a threshold ``et`` fails with maximum ``d``, the next threshold tried is the largest rung
≤ ``et · max_deviation / d ·`` this margin.  Measured, the deviation shrinks at most about in
proportion to the threshold (tests' scene, Web-Mercator DEM: 0.073 px at -et 0.05, 0.039 at
0.035, 0.028 at 0.018, 0.012 at 0.009) or more slowly (bench 3000 × 2850, EPSG:4326 DEM: 0.169,
0.112 at 0.018, 0.098 at 0.009), so the rungs skipped would fail; the margin keeps a rung
that could still pass."""


def choose_error_threshold(
    plan: OrthoPlan,
    src_ds: gdal.Dataset | None = None,
    max_deviation_px: float = MAX_DEVIATION_PX,
    rows: int | None = None,
    rows_data: list | None = None,
) -> tuple[float, dict]:
    """The largest ``-et`` of ``ERROR_THRESHOLD_LADDER_PX`` whose measured deviation from the
    exact transform on the sampled rows passes :func:`deviation_acceptable`; 0 (the exact
    transformer) if none does.  The search is bounded (issue 12: the planning must not cost
    more than it saves): after a failure it jumps to the largest rung the measured trend lets
    pass (``ET_TREND_MARGIN``), stops when no rung can (the next would be below the ladder, or
    the deviation did not shrink with the threshold) and after ``ET_MAX_VERIFICATIONS``
    replays; then the exact transform is used at once.  ``plan.method_reason`` says why,
    ``plan.verifications`` counts the replays.  ``rows_data``: the exact sample rows already
    computed (:func:`_exact_rows`)."""
    src_ds = src_ds or open_raster(plan.source_path)
    if rows_data is None:
        with _planning_stage(0.0, 0.6):
            rows_data = _exact_rows(plan, src_ds, rows or sample_rows(plan))
    ladder = ERROR_THRESHOLD_LADDER_PX
    tried: list[str] = []
    k, prev = 0, None
    why = ""
    plan.verifications = 0
    while True:
        et = ladder[k]
        n = ET_MAX_VERIFICATIONS
        with _planning_stage(0.6 + 0.4 * plan.verifications / n, 0.6 + 0.4 * (plan.verifications + 1) / n):
            dev = _deviation(rows_data, plan.size[0], et)
        plan.verifications += 1
        if deviation_acceptable(dev, max_deviation_px):
            plan.error_threshold_px = et
            plan.method_reason = (
                f"-et {et:g} px verified at max {dev['max_px']:.4f} px ≤ {max_deviation_px:g} px"
            )
            if tried:
                plan.method_reason += f" (larger thresholds: {'; '.join(tried)})"
            return et, dev
        d = dev["max_px"]
        tried.append(f"-et {et:g}: max {d:.4f} px")
        if prev is not None and d > 0.9 * prev[1] and et < 0.75 * prev[0]:
            why = "the deviation does not shrink with the threshold"
            break
        prev = (et, d)
        limit = et * max_deviation_px / d * ET_TREND_MARGIN
        nxt = [j for j in range(k + 1, len(ladder)) if ladder[j] <= limit]
        if not nxt:
            why = "by the measured trend no smaller threshold of the ladder can pass"
            break
        if plan.verifications >= ET_MAX_VERIFICATIONS:
            why = f"{ET_MAX_VERIFICATIONS} thresholds measured (the planning's bound)"
            break
        k = nxt[0]
    plan.error_threshold_px = 0.0
    plan.method_reason = (
        f"no -et verified ≤ {max_deviation_px:g} px ({'; '.join(tried)}); {why}: the exact transform at once"
    )
    return 0.0, _deviation_stats([], 0, 0.0)


# --- the DEM grid: exact nodes on the DEM cell lines, bilinear in between ------------------------

GRID_STEP_LADDER_PX = (20.0, 10.0, 5.0)
"""Largest node spacing (output px) tried first; the DEM cell is split into equal parts."""
GRID_MAX_NODES = 20_000_000
NODE_BATCH_POINTS = 20_000
"""Exact node transforms per GDAL call in :func:`compute_dem_grid`: about 1 s on a loaded
2-core machine (≈ 50 µs per RPC + DEM transform), so progress moves and a cancel is seen
within that (200 000 per call took 1.6 s for a 3000 px output, ~13 s at full size)."""


def _same_horizontal_crs(a: osr.SpatialReference, b: osr.SpatialReference) -> bool:
    a2, b2 = a.Clone(), b.Clone()
    for x in (a2, b2):
        if x.IsCompound():
            x.StripVertical()
    return bool(a2.IsSame(b2))


def dem_grid_layout(plan: OrthoPlan, dem_ds: gdal.Dataset, step_px: float) -> GridLayout | None:
    """Node lines on the DEM cell-centre lines of a north-up DEM in the target CRS, each
    DEM cell split into equal parts of at most ``step_px`` output pixels; None when the DEM
    lines are not straight lines of the output grid (another CRS, a rotated DEM) or the
    nodes would be too many (a DEM much finer than the output): :func:`dem_grid_candidates`
    says why."""
    return _dem_grid_layout(plan, dem_ds, step_px)[0]


def _dem_grid_layout(plan: OrthoPlan, dem_ds: gdal.Dataset, step_px: float) -> tuple[GridLayout | None, str]:
    """:func:`dem_grid_layout` and, when it is None, the true reason (for the log)."""
    dgt = dem_ds.GetGeoTransform(can_return_null=True)
    if not dgt or dgt[2] != 0.0 or dgt[4] != 0.0:
        return None, (
            "the DEM's geotransform is rotated (not north-up), so its cell lines are not lines of "
            "the output grid"
        )
    target = _srs(plan.target_wkt)
    dem_srs = _dem_srs(dem_ds)
    if not _same_horizontal_crs(dem_srs, target):
        return None, (
            f"the DEM is in another CRS ({_crs_name(dem_srs)}) than the target ({_crs_name(target)}), "
            "so its cell lines are not lines of the output grid"
        )
    gt = plan.geotransform
    res = plan.resolution_m
    w, h = plan.size

    def axis(origin_dst: float, origin_dem: float, cell_dem: float, sign: float):
        cell_px = abs(cell_dem) / res
        step = cell_px / max(1, math.ceil(cell_px / step_px - 1e-9))  # the cell in equal parts
        centre = sign * (origin_dem + 0.5 * cell_dem - origin_dst) / res  # a DEM centre line, output px
        return centre - math.ceil(centre / step) * step, step  # first node line ≤ 0

    xoff, xstep = axis(gt[0], dgt[0], dgt[1], 1.0)
    yoff, ystep = axis(gt[3], dgt[3], dgt[5], -1.0)
    if min(xstep, ystep) < 2.0:
        return None, (
            f"the DEM's cells are {abs(dgt[1]) / res:.2f} × {abs(dgt[5]) / res:.2f} output px, under "
            "2 px: nodes on its cell lines would not save exact transforms"
        )
    nx = math.ceil((w - xoff) / xstep) + 1
    ny = math.ceil((h - yoff) / ystep) + 1
    if nx * ny > GRID_MAX_NODES:
        return None, f"nodes on the DEM's cell lines would be {nx * ny} (more than {GRID_MAX_NODES})"
    return GridLayout(xoff, yoff, xstep, ystep, nx, ny), ""


def _crs_name(srs: osr.SpatialReference) -> str:
    """EPSG:n when the CRS has a code, else its name."""
    auth, code = srs.GetAuthorityName(None), srs.GetAuthorityCode(None)
    if auth and code:
        return f"{auth}:{code}"
    return srs.GetName() or "unnamed CRS"


def dem_grid_candidates(plan: OrthoPlan, dem_ds: gdal.Dataset) -> tuple[list[GridLayout], str]:
    """The distinct layouts of GRID_STEP_LADDER_PX, coarsest first (spacings that split the
    DEM cell into the same parts give the same layout, computed once), and why there are
    none ("" when there are)."""
    layouts: list[GridLayout] = []
    for step in GRID_STEP_LADDER_PX:
        layout, why = _dem_grid_layout(plan, dem_ds, step)
        if layout is None:
            return layouts, ("" if layouts else why)
        if layout not in layouts:
            layouts.append(layout)
    return layouts, ""


def compute_dem_grid(plan: OrthoPlan, src_ds: gdal.Dataset, layout: GridLayout) -> DemGrid:
    """The exact transform (GDAL's RPC transformer with the plan's options, as the plain
    command uses it) at every node of ``layout``."""
    tr = _output_transformer(plan, src_ds)
    xs = layout.x_offset_px + np.arange(layout.nx) * layout.x_step_px
    cols = np.empty((layout.ny, layout.nx))
    rows = np.empty((layout.ny, layout.nx))
    batch = max(1, NODE_BATCH_POINTS // layout.nx)  # one batch ≈ 1 s at most: cancel and progress between
    for j0 in range(0, layout.ny, batch):
        _planning_tick(j0 / layout.ny, "computing the exact nodes")
        js = np.arange(j0, min(j0 + batch, layout.ny))
        gx, gy = np.meshgrid(xs, layout.y_offset_px + js * layout.y_step_px)
        out, ok = _transform(tr, 1, np.column_stack([gx.ravel(), gy.ravel()]))
        out[~ok] = -1e7
        cols[js] = out[:, 0].reshape(len(js), layout.nx)
        rows[js] = out[:, 1].reshape(len(js), layout.nx)
    return DemGrid(layout, cols, rows)


class _GridWarpSetup:
    """The in-memory pieces of a DEM-grid warp: the node arrays as a 2-band Float64 raster,
    a copy of the source without georeferencing (VRT) and, for :meth:`transformer`, a
    pixel-less destination carrying the GEOLOCATION metadata.  Use as a context manager: the
    /vsimem files are removed on exit."""

    TRANSFORMER_OPTIONS = ("SRC_METHOD=NO_GEOTRANSFORM", "DST_METHOD=GEOLOC_ARRAY")

    def __init__(self, plan: OrthoPlan):
        if plan.grid is None:
            raise RpcError("the plan has no DEM grid")
        self.plan = plan
        tag = uuid.uuid4().hex[:12]
        self.geoloc_path = f"/vsimem/rpcortho_{tag}_geoloc.tif"
        self.source_path = f"/vsimem/rpcortho_{tag}_source.vrt"

    def __enter__(self) -> _GridWarpSetup:
        # GDAL builds the geolocation backmap with GDALFillNodata, whose GTiff work files
        # (_<pid>_<n>fill_*_work.tif) go to CPL_TMPDIR, else the current directory (the user's
        # folder under QGIS, the checkout under the tests), where a killed run left them.  The
        # warper's worker threads build their own backmaps, so a thread-local option is not
        # enough: unless the user set CPL_TMPDIR, it is set (process-wide, and left so) to the
        # system's temporary folder.
        if not gdal.GetConfigOption("CPL_TMPDIR"):
            gdal.SetConfigOption("CPL_TMPDIR", tempfile.gettempdir())
        try:
            return self._enter()
        except BaseException:
            self.__exit__()
            raise

    def _enter(self) -> _GridWarpSetup:
        g = self.plan.grid
        ny, nx = g.cols.shape
        geo = gdal.GetDriverByName("GTiff").Create(self.geoloc_path, nx, ny, 2, gdal.GDT_Float64)
        if geo is None:
            raise RpcError(f"GDAL cannot hold the DEM-grid nodes in memory: {gdal.GetLastErrorMsg()}")
        if geo.GetRasterBand(1).WriteArray(g.cols) != 0 or geo.GetRasterBand(2).WriteArray(g.rows) != 0:
            raise RpcError(f"GDAL cannot hold the DEM-grid nodes in memory: {gdal.GetLastErrorMsg()}")
        geo = None
        src = gdal.Translate(self.source_path, self.plan.source_path, format="VRT")
        if src is None:
            raise RpcError(f"GDAL cannot read {self.plan.source_path!r}: {gdal.GetLastErrorMsg()}")
        src.SetMetadata({}, "RPC")
        src.SetProjection("")
        src = None
        return self

    def __exit__(self, *exc) -> None:
        for p in (self.geoloc_path, self.source_path):
            gdal.Unlink(p)

    @property
    def metadata(self) -> dict:
        return self.plan.grid.geolocation_metadata(self.geoloc_path)

    def transformer(self) -> gdal.Transformer:
        """The transformer the warp uses (destination → source through the node arrays)."""
        w, h = self.plan.size
        dst = gdal.GetDriverByName("VRT").Create("", w, h, 1, gdal.GDT_Byte)  # no pixel buffer
        dst.SetGeoTransform(self.plan.geotransform)
        dst.SetProjection(self.plan.target_wkt)
        dst.SetMetadata(self.metadata, "GEOLOCATION")
        self._dst = dst
        tr = gdal.Transformer(gdal.Open(self.source_path), dst, list(self.TRANSFORMER_OPTIONS))
        if tr is None:
            raise RpcError(f"GDAL cannot build the DEM-grid transformer: {gdal.GetLastErrorMsg()}")
        return tr


def grid_deviation(plan: OrthoPlan, src_ds: gdal.Dataset | None = None, rows: int | None = None) -> dict:
    """Measured deviation (source px) of the DEM-grid transformer the warp uses from the exact
    transformer, at every pixel centre of ``rows`` output rows; pixels outside the source do
    not count."""
    src_ds = src_ds or open_raster(plan.source_path)
    return _grid_deviation(plan, _exact_rows(plan, src_ds, rows or sample_rows(plan)))


def _grid_deviation(plan: OrthoPlan, rows_data) -> dict:
    """:func:`grid_deviation` on the rows of :func:`_exact_rows` already computed."""
    w, h = plan.size
    xs = np.arange(w) + 0.5
    parts = []
    with _GridWarpSetup(plan) as setup:
        tr = setup.transformer()
        for i, (y, (exact, _ok, inside)) in enumerate(zip(_sample_ys(h, len(rows_data)), rows_data)):
            _planning_tick(i / max(len(rows_data), 1), "verifying the geometry")
            ours, ok2 = _transform(tr, 1, np.column_stack([xs, np.full(w, y)]))
            m = inside & ok2
            parts.append(np.hypot(*(ours[m] - exact[m]).T))
    g = plan.grid
    return {
        "method": "dem-grid",
        "grid_step_px": [g.layout.x_step_px, g.layout.y_step_px],
        "nodes": g.nodes,
        **_deviation_stats(parts, len(rows_data), 0.0),
    }


def choose_dem_grid(
    plan: OrthoPlan,
    src_ds: gdal.Dataset,
    dem_ds: gdal.Dataset,
    max_deviation_px: float = MAX_DEVIATION_PX,
    rows: int | None = None,
    cache: dict | None = None,
) -> bool:
    """Try the DEM-grid method with the distinct layouts of ``GRID_STEP_LADDER_PX``
    (:func:`dem_grid_candidates`); the first whose measured deviation passes
    :func:`deviation_acceptable` (maximum ≤ ``max_deviation_px`` on the sampled rows, the one
    threshold) is kept in the plan with its deviation and True is returned.  Either way
    ``plan.method_reason`` says why.  The exact sample rows go to ``cache["rows"]`` so the
    fallback (:func:`choose_error_threshold`) does not compute them again."""
    cache = {} if cache is None else cache
    layouts, why = dem_grid_candidates(plan, dem_ds)
    if not layouts:
        plan.grid = None
        plan.method_reason = why
        return False
    tried = []
    for k, layout in enumerate(layouts):
        lo, hi = k / len(layouts), (k + 1) / len(layouts)
        with _planning_stage(lo, lo + 0.3 * (hi - lo)):
            plan.grid = compute_dem_grid(plan, src_ds, layout)
        plan.error_threshold_px = 0.0
        with _planning_stage(lo + 0.3 * (hi - lo), lo + 0.8 * (hi - lo)):
            if cache.get("rows") is None:
                cache["rows"] = _exact_rows(plan, src_ds, rows or sample_rows(plan))
        with _planning_stage(lo + 0.8 * (hi - lo), hi):
            dev = _grid_deviation(plan, cache["rows"])
        if deviation_acceptable(dev, max_deviation_px):
            plan.deviation = dev
            plan.method_reason = (
                f"the DEM is a north-up grid in the target CRS and the nodes on its cell lines "
                f"(every {layout.x_step_px:.2f} × {layout.y_step_px:.2f} output px) verified at max "
                f"{dev['max_px']:.4f} px ≤ {max_deviation_px:g} px"
            )
            return True
        tried.append(f"{dev['max_px']:.4f} px every {layout.x_step_px:.2f} px")
        if k + 1 < len(layouts):
            # bilinear interpolation's error goes with the node spacing squared
            nxt = layouts[k + 1]
            shrink = (max(nxt.x_step_px, nxt.y_step_px) / max(layout.x_step_px, layout.y_step_px)) ** 2
            if dev["max_px"] * shrink > max_deviation_px * ET_TREND_MARGIN:
                tried.append(
                    f"finer nodes not tried: the deviation shrinks with the spacing squared, to about "
                    f"{dev['max_px'] * shrink:.4f} px every {nxt.x_step_px:.2f} px"
                )
                break
    plan.grid = None
    plan.method_reason = (
        "the DEM is a north-up grid in the target CRS but the nodes on its cell lines verified above "
        f"{max_deviation_px:g} px ({'; '.join(tried)})"
    )
    return False


@dataclass
class OrthoResult:
    output_path: str
    command: str
    seconds: float
    size: tuple[int, int]
    error_threshold_px: float
    deviation: dict | None


def _remove_quietly(path: str) -> None:
    for p in (path, path + ".aux.xml", path + ".ovr"):
        try:
            os.remove(p)
        except FileNotFoundError:
            pass


def check_source_readable(source_path: str) -> None:
    """InputError unless GDAL can read the raster to orthorectify and every file it refers to
    (a VRT's source scan) exists: a VRT whose scan was moved or deleted opens, and a warp of it
    gives an all-nodata orthophoto without a word."""
    for f in _vrt_sources(str(source_path)):
        if not f.startswith("/vsi") and not os.path.exists(f):
            raise InputError(
                f"the file {f!r} that {os.path.basename(source_path)!r} refers to is missing: move the scan "
                "back, or generate the RPC VRT again for its new place"
            )
    with GdalErrors("Reading the raster to orthorectify", source_path, InputError) as g:
        ds = g.check(gdal.Open(str(source_path)))
        for b in range(1, ds.RasterCount + 1):  # reads one pixel: opens every source
            band = ds.GetRasterBand(b)
            g.check(band.ReadRaster(0, 0, 1, 1, buf_type=gdal.GDT_Byte))
            g.check(band.ReadRaster(ds.RasterXSize - 1, ds.RasterYSize - 1, 1, 1, buf_type=gdal.GDT_Byte))
        ds = None
        g.raise_if_failed()


def _vrt_sources(path: str) -> list[str]:
    """The source files a VRT names (relative ones resolved against the VRT's folder); [] for
    anything that is not a readable VRT file."""
    import xml.etree.ElementTree as ET

    if not path.lower().endswith(".vrt") or not os.path.isfile(path):
        return []
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError):
        return []
    out = []
    for el in root.iter("SourceFilename"):
        name = (el.text or "").strip()
        if name and el.get("relativeToVRT") == "1":
            name = os.path.join(os.path.dirname(os.path.abspath(path)), name)
        if name:
            out.append(name)
    return out


def run_orthorectify(
    plan: OrthoPlan, progress: ProgressFn | None = None, log: Callable[[str], None] | None = None
) -> OrthoResult:
    """Run the warp in-process (gdal.Warp) as planned; WarpCancelledError when ``progress``
    returns False, InputError when the source (or a file it refers to) cannot be read, RpcError
    when GDAL fails (e.g. "Writing the orthophoto failed: … No space left on device").

    The result is written to ``.<name>.<pid>-<random>.part.tif`` in the output folder, checked
    (it opens, every block is in the file, it is not empty) and renamed onto
    ``plan.output_path`` only then: a failure, a cancel or a kill never leaves a partial file
    there, and an existing file there is only replaced by a complete result.  Temporary files
    of earlier killed runs for the same output are removed first (core.tempfiles).  Works the
    same whatever ``gdal.GetUseExceptions()`` (core.gdal_errors)."""
    log = log or (lambda _m: None)
    log("equivalent command: " + plan.gdalwarp_command())
    for p in remove_stale(plan.output_path):
        log("removed the temporary file of an interrupted run: " + p)
    err = None
    try:
        check_source_readable(plan.source_path)
    except InputError as e:  # raised afresh: no traceback holding the source dataset open
        err = InputError(str(e))
    if err is not None:
        raise err
    tmp = temp_path(plan.output_path, ".part.tif")
    tmp_cog = tmp[:-9] + ".cog.part.tif"
    cancelled = []
    warp_share = 0.85 if (plan.overviews or plan.cog) else 1.0

    def callback(complete, _message, _data):
        if progress is not None and not progress(float(complete) * warp_share, "warping"):
            cancelled.append(True)
            return 0
        return 1

    t0 = time.perf_counter()
    cache_before = gdal.GetCacheMax()
    gdal.SetCacheMax(min(cache_before, GDAL_CACHE_MAX_BYTES))
    err = None
    try:
        try:
            _warp_to(tmp, tmp_cog, plan, callback, warp_share, cancelled)
        except RpcError as e:  # raised afresh below, without the frames holding datasets
            err = RpcError(f"{e} Command: {plan.gdalwarp_command()}")
        if cancelled:
            msg = "orthorectification cancelled: nothing was written to " + plan.output_path
            raise WarpCancelledError(msg)
        if err is not None:
            raise err
        fsync_path(tmp)
        try:
            os.replace(tmp, plan.output_path)
        except OSError as e:
            raise RpcError(
                f"Writing the orthophoto failed: {e.strerror or e} ({plan.output_path})."
            ) from None
    finally:
        gdal.SetCacheMax(cache_before)
        _remove_quietly(tmp)
        _remove_quietly(tmp_cog)
    seconds = time.perf_counter() - t0
    if progress is not None:
        progress(1.0, "done")
    return OrthoResult(
        plan.output_path, plan.gdalwarp_command(), seconds, plan.size, plan.error_threshold_px, plan.deviation
    )


def _warp_to(tmp: str, tmp_cog: str, plan: OrthoPlan, callback, warp_share: float, cancelled: list) -> None:
    """gdal.Warp into ``tmp``, then overviews or the COG copy (renamed to ``tmp``), then the
    checks of :func:`_check_written`; returns early when cancelled, raises RpcError when GDAL
    fails (every result and every CPLError failure of this thread is checked)."""
    with GdalErrors("Writing the orthophoto", plan.output_path) as g:
        if plan.method == "dem-grid":
            ds = _create_output(tmp, plan)
            ds = _grid_warp_into(ds, plan, callback)
        else:
            ds = gdal.Warp(
                tmp,
                plan.source_path,
                options=gdal.WarpOptions(**plan.warp_options_kwargs(), callback=callback),
            )
        if cancelled:
            return
        g.check(ds)  # never BuildOverviews on a failed dataset (a segfault in GDAL 3.6)
        if plan.overviews and not plan.cog:
            levels = _overview_levels(*plan.size)
            if levels:

                def ov_cb(complete, message, data):
                    return callback(1.0 + float(complete) * (1 - warp_share) / warp_share, message, data)

                code = ds.BuildOverviews("AVERAGE", levels, callback=ov_cb)
                if cancelled:
                    return
                g.check_code(code)
        ds.FlushCache()
        ds = None  # closes the file: the last blocks and the TIFF directory are written here
        g.raise_if_failed()
    _check_written(
        tmp, plan, overviews=bool(plan.overviews and _overview_levels(*plan.size)) and not plan.cog
    )
    if plan.cog and not cancelled:
        with GdalErrors("Writing the orthophoto (COG)", plan.output_path) as g:
            src = g.check(gdal.Open(tmp))
            cog = gdal.Translate(
                tmp_cog,
                src,
                format="COG",
                creationOptions=[
                    f"COMPRESS={plan.compress}",
                    "OVERVIEWS=AUTO",
                    f"NUM_THREADS={plan.threads}",
                ],
                callback=lambda c, m, d: callback(1.0 + float(c) * (1 - warp_share) / warp_share, m, d),
            )
            if cancelled:
                return
            g.check(cog)
            cog = None
            src = None
            g.raise_if_failed()
        _check_written(tmp_cog, plan, overviews=False)
        _remove_quietly(tmp)
        os.replace(tmp_cog, tmp)


def _check_written(path: str, plan: OrthoPlan, overviews: bool) -> None:
    """RpcError unless ``path`` is a complete GeoTIFF of the plan's size (every block in the file,
    the overviews when asked) with at least one valid pixel."""
    check_tiff_blocks(path, plan.size, plan.output_path, what="Writing the orthophoto")
    with GdalErrors("Checking the orthophoto", plan.output_path) as g:
        ds = g.check(gdal.Open(path))
        band = ds.GetRasterBand(1)
        n_ov = band.GetOverviewCount()
        if overviews and n_ov == 0:
            raise RpcError(f"Writing the orthophoto failed: the overviews are missing ({plan.output_path}).")
        level = band.GetOverview(n_ov - 1) if n_ov else band
        mask = level.GetMaskBand()
        bw, bh = min(level.XSize, 512), min(level.YSize, 512)
        valid = g.check(mask.ReadAsArray(0, 0, level.XSize, level.YSize, bw, bh))
        ds = None
        g.raise_if_failed()
    if not valid.any():
        raise RpcError(
            "Writing the orthophoto failed: every pixel of the result is nodata — GDAL could not read the "
            f"source raster ({plan.source_path}) or the extent misses the image."
        )


def _output_bands(plan: OrthoPlan, src: gdal.Dataset) -> tuple[int, bool, bool]:
    """(data bands, source has an alpha band, output gets an alpha band) as gdalwarp decides."""
    n = src.RasterCount
    src_alpha = n > 1 and src.GetRasterBand(n).GetColorInterpretation() == gdal.GCI_AlphaBand
    return n - int(src_alpha), src_alpha, bool(plan.alpha or src_alpha)


def _create_output(path: str, plan: OrthoPlan) -> gdal.Dataset:
    """The empty output GeoTIFF of a DEM-grid warp, as gdalwarp would create it: the source's
    data type, data bands and colour interpretation, an alpha band when asked (or when the
    source has one), nodata, the plan's grid, CRS and creation options."""
    src = open_raster(plan.source_path)
    n, _, out_alpha = _output_bands(plan, src)
    w, h = plan.size
    dtype = src.GetRasterBand(1).DataType
    ds = gdal.GetDriverByName("GTiff").Create(path, w, h, n + int(out_alpha), dtype, plan.creation_options())
    if ds is None:
        raise RpcError(f"GDAL cannot create {path!r}: {gdal.GetLastErrorMsg()}")
    ds.SetGeoTransform(plan.geotransform)
    ds.SetProjection(plan.target_wkt)
    md = src.GetMetadata() or {}
    if md:
        ds.SetMetadata(md)
    for b in range(1, n + 1):
        band = ds.GetRasterBand(b)
        band.SetColorInterpretation(src.GetRasterBand(b).GetColorInterpretation())
        if plan.nodata is not None:
            band.SetNoDataValue(plan.nodata)
    if out_alpha:
        ds.GetRasterBand(n + 1).SetColorInterpretation(gdal.GCI_AlphaBand)
    return ds


def _grid_warp_into(ds: gdal.Dataset, plan: OrthoPlan, callback=None, resampling: str | None = None):
    """gdalwarp into the existing ``ds`` through the DEM grid (geolocation arrays on the
    destination, the source without georeferencing): what :func:`run_orthorectify` runs for
    ``method == "dem-grid"``.  Returns ``ds`` (None when GDAL fails); the GEOLOCATION metadata
    is removed again before returning, so the output does not keep it."""
    src = open_raster(plan.source_path)
    _, src_alpha, out_alpha = _output_bands(plan, src)
    src = None
    with _GridWarpSetup(plan) as setup:
        ds.SetMetadata(setup.metadata, "GEOLOCATION")
        try:
            kw = plan.kernel_kwargs()
            kw.update(
                resampleAlg=resampling or plan.resampling,
                errorThreshold=0.0,
                transformerOptions=list(setup.TRANSFORMER_OPTIONS),
                srcAlpha=src_alpha,
                dstAlpha=out_alpha,
                callback=callback,
            )
            if plan.nodata is not None:
                kw["dstNodata"] = plan.nodata
            res = gdal.Warp(ds, setup.source_path, options=gdal.WarpOptions(**kw))
        finally:
            ds.SetMetadata(None, "GEOLOCATION")
    # with a destination dataset gdal.Warp returns 1 on success, 0 (or None) on failure
    return ds if res not in (None, 0) else None


def _overview_levels(w: int, h: int, min_size: int = 256) -> list[int]:
    levels, f = [], 2
    while max(w, h) / f >= min_size:
        levels.append(f)
        f *= 2
    return levels
