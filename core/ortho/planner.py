"""Planning an orthorectification: the inputs checked, the heights, the method chosen.

:func:`plan_orthorectify` checks the inputs and parameters, settles the height mode, measures
the DEM's coverage, the footprint and the GSD, and chooses the geometry method: the DEM grid
(core/ortho/demgrid.py) when it verifies, else GDAL's ``-et`` (core/ortho/approx.py), else the
exact transform.  One acceptance rule for both (:func:`deviation_acceptable`): the measured
maximum ≤ ``MAX_DEVIATION_PX``.  The plan's notes and ``plan.method_reason`` give the true
reason of the choice (the DEM's CRS or rotation, or the deviation measured for the rejected
candidates).

Heights (method.md §6): GDAL treats RPC heights as ellipsoidal.

* ``"consistent"``: DEM heights are used as they are (same vertical datum as the GCPs); if the
  DEM's CRS is compound, ``RPC_DEM_APPLY_VDATUM_SHIFT=FALSE`` keeps GDAL from converting them.
* ``"ellipsoidal"``: the RPCs are ellipsoidal.  What the DEM's heights are is read from its
  CRS (compound: its vertical CRS) or declared (``dem_heights``, ``geoid``: a grid file or a
  vertical CRS), see core/ortho/dem_heights.py.  Orthometric heights are made ellipsoidal **by
  us**: a temporary raster of H + N on the DEM's own grid (PROJ evaluating N at every cell
  centre) is handed to GDAL as ``RPC_DEM`` with ``RPC_DEM_APPLY_VDATUM_SHIFT=FALSE`` and no
  vertical CRS — GDAL's own vertical shift is never used (GDAL 3.6.2's multi-threaded warper
  applied it to only half of the rows), no EPSG code is needed, and the result is the same
  with any number of threads.  With a DEM of unknown vertical datum the heights are used as
  they are and the plan warns with the error that could cause (the geoid undulation over
  the footprint, in m and px).

No occlusion handling: with a DSM instead of a DTM, buildings lean and leave "ghosts".
"""

from __future__ import annotations

import math
import os

import numpy as np
from osgeo import gdal, osr

from .. import OrientationError
from ..errors import InputError
from . import dem_heights as dem_heights_mod
from .approx import approximation_deviation, choose_error_threshold
from .demgrid import choose_dem_grid
from .inputs import (
    HEIGHT_MODES,
    _dem_srs,
    _srs,
    check_target_crs,
    dem_coverage,
    estimate_gsd_m,
    footprint_bounds,
    height_mode_from_metadata,
    open_raster,
    rpc_metadata,
    transformer_options,
)
from .pixelmap import choose_pixel_map
from .plan import (
    DEFAULT_WARP_MEMORY_MB,
    HEIGHT_RANGE_M,
    MAX_ERROR_THRESHOLD_PX,
    RESAMPLING_METHODS,
    RESOLUTION_GSD_RATIO,
    WARP_MEMORY_RANGE_MB,
    OrthoPlan,
    overview_levels,
)
from .progress import ProgressFn, _planning_progress, _planning_range, _planning_stage, _planning_tick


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
    are ellipsoidal (core/ortho/dem_heights.py; "auto": the DEM's compound CRS, else the grid the
    RPC raster records, else unknown).  ``error_threshold_px=None`` chooses and
    verifies the threshold (:func:`choose_error_threshold`); an explicit value is verified
    too when ``verify`` (the measured deviation is stored in ``plan.deviation``).  Long because
    of its twenty keyword parameters, one a line; the body is the steps in order (inputs,
    parameters, heights, extent, the plan, the method)."""
    src_ds = open_raster(source_path, "raster to orthorectify")
    md = rpc_metadata(src_ds)
    dem_ds = open_raster(dem_path, "DEM")
    dem_srs = _dem_srs(dem_ds)
    target_srs = _srs(target_crs)
    check_target_crs(target_srs, float(md["LONG_OFF"]), float(md["LAT_OFF"]))

    threads = _check_parameters(
        source_path,
        dem_path,
        output_path,
        resampling,
        warp_memory_mb,
        threads,
        error_threshold_px,
        resolution_m,
        dem_missing_height_m,
    )
    mode, notes, heights, height_dem, rpc_dem_path, dem_ds, dem_srs = _heights(
        src_ds, dem_ds, dem_srs, str(dem_path), height_mode, dem_heights, geoid
    )
    options = transformer_options(rpc_dem_path, dem_srs, mode, dem_missing_height_m)

    auto_extent = bounds is None
    coverage, gsd, resolution_m, bounds = _extent(
        src_ds, dem_ds, target_srs, options, resolution_m, bounds, dem_missing_height_m, notes
    )
    if auto_extent and overviews:
        bounds = _halving_extent(bounds, resolution_m, notes)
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
    _choose_method(plan, src_ds, dem_ds, error_threshold_px, verify)
    return plan


def _check_parameters(
    source_path,
    dem_path,
    output_path,
    resampling,
    warp_memory_mb,
    threads,
    error_threshold_px,
    resolution_m,
    dem_missing_height_m,
) -> int:
    """InputError for an output folder that is missing or not writable, an output that is an
    input, parameters out of range; the number of threads to use."""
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
    return threads


def _heights(src_ds, dem_ds, dem_srs, dem_path: str, height_mode, dem_heights, geoid):
    """The height mode, the first notes, what the DEM's heights are and, for an orthometric DEM
    under ellipsoidal RPCs, our H + N raster: (mode, notes, heights, height_dem, the DEM path
    for GDAL, its dataset, its CRS)."""
    mode, mode_source = _resolve_height_mode(src_ds, height_mode)
    notes = [f"height mode: {mode} ({mode_source})"]
    heights, height_dem, rpc_dem_path = None, None, dem_path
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
    return mode, notes, heights, height_dem, rpc_dem_path, dem_ds, dem_srs


def _halving_extent(bounds: tuple, resolution_m: float, notes: list) -> tuple:
    """The footprint's extent widened on the right and at the bottom (by fewer pixels than the
    largest overview factor) so that its size in pixels is a multiple of that factor: every
    overview level then halves the one above exactly (GDAL's plain 2 × 2 average, no window of
    weight < 1 at an odd edge; the per-pixel method computes them in memory the same way)."""
    xmin, ymin, xmax, ymax = bounds
    w = round((xmax - xmin) / resolution_m)
    h = round((ymax - ymin) / resolution_m)
    for _ in range(3):  # the padding may add a level (at most once in practice)
        f = (overview_levels(w, h) or [1])[-1]
        w2, h2 = -(-w // f) * f, -(-h // f) * f
        if (w2, h2) == (w, h):
            break
        w, h = w2, h2
    pad_x = w - round((xmax - xmin) / resolution_m)
    pad_y = h - round((ymax - ymin) / resolution_m)
    if pad_x or pad_y:
        notes.append(
            f"extent: the footprint's widened by {pad_x} px on the right and {pad_y} px at the bottom "
            f"(nodata), to {w} × {h} px, a multiple of the largest overview factor ({f})"
        )
    return (xmin, ymax - h * resolution_m, xmin + w * resolution_m, ymax)


def _check_resolution(resolution: float, gsd: float, target_srs: osr.SpatialReference, lat: float) -> None:
    """InputError when the resolution (target CRS units) is finer than GSD/100 or coarser than
    GSD × 1000 (``RESOLUTION_GSD_RATIO``; ``gsd`` in the same unit, ``lat`` in degrees): most
    likely it was given in degrees for a CRS in metres (too fine), or in metres for one in
    degrees (too coarse)."""
    ratio = resolution / gsd
    if RESOLUTION_GSD_RATIO[0] <= ratio <= RESOLUTION_GSD_RATIO[1]:
        return
    if target_srs.IsGeographic():
        unit = target_srs.GetAngularUnitsName() or "degree"
        # a degree of longitude is shorter by cos(lat): the GSD is the root of the pixel's area
        deg_m = 111_320.0 * math.sqrt(math.cos(math.radians(lat)))
        gsd_m = gsd * deg_m * math.degrees(target_srs.GetAngularUnits())
        wrong, likely = "metres", ratio > 1
    else:
        unit = target_srs.GetLinearUnitsName() or "metre"
        gsd_m = gsd * (target_srs.GetLinearUnits() or 1.0)
        wrong, likely = "degrees", ratio < 1
    kind = "geographic" if target_srs.IsGeographic() else "projected"
    mistake = f"did you give {wrong}? " if likely else ""
    how = f"{1 / ratio:.3g} times finer" if ratio < 1 else f"{ratio:.3g} times coarser"
    lo, hi = (r * gsd for r in RESOLUTION_GSD_RATIO)
    raise InputError(
        f"the resolution {resolution:g} {unit} is {how} than the scan's GSD ({gsd:.3g} {unit}, "
        f"≈ {gsd_m:.3g} m on the ground): {mistake}the target CRS is {kind}, its "
        f"resolution's unit is the {unit}. Give a resolution between {lo:.4g} and {hi:.4g} {unit} "
        f"(e.g. {gsd:.3g}), or 0 for the GSD"
    )


def _extent(src_ds, dem_ds, target_srs, options, resolution_m, bounds, dem_missing_height_m, notes):
    """The DEM's coverage (InputError when it misses part of the footprint and no constant
    height is given), the GSD, the resolution and the bounds (checked, or the footprint's)."""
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
    else:
        _check_resolution(resolution_m, gsd, target_srs, float(rpc_metadata(src_ds)["LAT_OFF"]))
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
    return coverage, gsd, resolution_m, bounds


def _choose_method(plan: OrthoPlan, src_ds, dem_ds, error_threshold_px, verify: bool) -> None:
    """The geometry method, its verification and the note saying why (in ``plan``)."""
    notes = plan.notes
    _planning_range(0.1, 1.0)  # the method's nodes and its verification on whole rows
    _planning_tick(0.0, "verifying the geometry")
    if error_threshold_px is None:
        cache: dict = {}
        with _planning_stage(0.0, 0.5):
            per_pixel = choose_pixel_map(plan, src_ds)
        if per_pixel:
            notes.append(
                "geometry: the exact RPC + DEM transform at every output pixel, evaluated by RPC Ortho "
                f"({plan.method_reason})"
            )
            return
        pixel_reason = plan.method_reason
        with _planning_stage(0.5, 1.0):
            grid = choose_dem_grid(plan, src_ds, dem_ds, cache=cache)
        if grid:
            notes.append(
                f"geometry: the exact RPC + DEM transform at {plan.grid.nodes} nodes on the DEM cell lines, "
                f"bilinear in between ({plan.method_reason}); not per pixel because {pixel_reason}"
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
            notes.append(
                f"geometry: {how}: not per pixel because {pixel_reason}; not the DEM grid because "
                f"{grid_reason}; {plan.method_reason}"
            )
    else:
        plan.error_threshold_px = float(error_threshold_px)
        plan.method_reason = f"the error threshold -et {plan.error_threshold_px:g} px was asked"
        if verify:
            plan.deviation = approximation_deviation(plan, src_ds)
            plan.verifications = 1
            plan.method_reason += f", measured max {plan.deviation['max_px']:.4f} px"
        notes.append(f"geometry: GDAL's approximate transformer: {plan.method_reason}")
