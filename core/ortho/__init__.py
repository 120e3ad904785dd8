"""The orthophoto: planning, the warp through GDAL, ellipsoidal DEM heights, accuracy.

A raster with RPCs is orthorectified over a DEM as the plain command
``gdalwarp -rpc -to RPC_DEM=dem.tif -t_srs <CRS> in out`` would (GDAL's exact RPC transformer),
with the speed choices explicit and every approximation measured against that exact transform.
In reading order:

* progress.py — progress and cancel, the planning included;
* inputs.py — the raster, its RPCs, the DEM, the target CRS opened and checked; the footprint;
* plan.py — :class:`OrthoPlan`, what the warp runs (and its equivalent command line);
* planner.py — :func:`plan_orthorectify`: checks, heights, the extent, the method chosen;
* verify.py — the exact transform on sample rows and the one acceptance rule;
* demgrid.py — the DEM-grid method (exact nodes on the DEM's cell lines);
* approx.py — GDAL's ``-et`` replayed and its threshold chosen;
* warp.py — :func:`run_orthorectify`: the warp, overviews, the checks of the result;
* dem_heights.py — orthometric DEM heights made ellipsoidal; accuracy.py — the check points;
* mosaic.py — :func:`build_mosaic`, the VRT mosaic of orthophotos (gdalbuildvrt, checked).

The names below are the package's public API (ui/ and provider/ import them from here).
"""

from .accuracy import check_points_of, ortho_check_points, ortho_row_source
from .approx import (
    ERROR_THRESHOLD_LADDER_PX,
    ET_MAX_VERIFICATIONS,
    approximation_deviation,
    choose_error_threshold,
    chunk_widths,
)
from .dem_heights import DEM_HEIGHTS, DemHeights, geoid_error_estimate, geoid_label, resolve_dem_heights
from .demgrid import (
    GRID_STEP_LADDER_PX,
    choose_dem_grid,
    compute_dem_grid,
    dem_grid_candidates,
    dem_grid_layout,
    grid_deviation,
)
from .inputs import (
    HEIGHT_MODES,
    DemCoverage,
    check_target_crs,
    dem_coverage,
    estimate_gsd_m,
    footprint_bounds,
    height_mode_from_metadata,
    open_raster,
    rpc_metadata,
    transformer_options,
)
from .mosaic import build_mosaic
from .plan import (
    DEFAULT_ERROR_THRESHOLD_PX,
    DEFAULT_WARP_MEMORY_MB,
    HEIGHT_RANGE_M,
    MAX_DEVIATION_PX,
    MAX_ERROR_THRESHOLD_PX,
    RESAMPLING_METHODS,
    WARP_MEMORY_RANGE_MB,
    DemGrid,
    GridLayout,
    OrthoPlan,
)
from .planner import plan_orthorectify
from .progress import ProgressFn, WarpCancelledError
from .verify import deviation_acceptable, sample_rows
from .warp import OrthoResult, check_source_readable, run_orthorectify

__all__ = [
    "DEFAULT_ERROR_THRESHOLD_PX",
    "DEFAULT_WARP_MEMORY_MB",
    "DEM_HEIGHTS",
    "ERROR_THRESHOLD_LADDER_PX",
    "ET_MAX_VERIFICATIONS",
    "GRID_STEP_LADDER_PX",
    "HEIGHT_MODES",
    "HEIGHT_RANGE_M",
    "MAX_DEVIATION_PX",
    "MAX_ERROR_THRESHOLD_PX",
    "RESAMPLING_METHODS",
    "WARP_MEMORY_RANGE_MB",
    "DemCoverage",
    "DemGrid",
    "DemHeights",
    "GridLayout",
    "OrthoPlan",
    "OrthoResult",
    "ProgressFn",
    "WarpCancelledError",
    "approximation_deviation",
    "build_mosaic",
    "check_points_of",
    "check_source_readable",
    "check_target_crs",
    "choose_dem_grid",
    "choose_error_threshold",
    "chunk_widths",
    "compute_dem_grid",
    "dem_coverage",
    "dem_grid_candidates",
    "dem_grid_layout",
    "deviation_acceptable",
    "estimate_gsd_m",
    "footprint_bounds",
    "geoid_error_estimate",
    "geoid_label",
    "grid_deviation",
    "height_mode_from_metadata",
    "open_raster",
    "ortho_check_points",
    "ortho_row_source",
    "plan_orthorectify",
    "resolve_dem_heights",
    "rpc_metadata",
    "run_orthorectify",
    "sample_rows",
    "transformer_options",
]
