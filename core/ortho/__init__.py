"""The orthophoto: planning, the warp through GDAL, ellipsoidal DEM heights, accuracy.

The public names below are the package's API (ui/ and provider/ import only these); the
modules are warp (planning, the approximation choice, the warp), dem_heights and accuracy.
"""

from .accuracy import check_points_of, ortho_check_points, ortho_row_source
from .dem_heights import DEM_HEIGHTS, DemHeights, geoid_error_estimate, geoid_label, resolve_dem_heights
from .warp import (
    DEFAULT_ERROR_THRESHOLD_PX,
    DEFAULT_WARP_MEMORY_MB,
    HEIGHT_MODES,
    MAX_DEVIATION_PX,
    MAX_ERROR_THRESHOLD_PX,
    RESAMPLING_METHODS,
    WARP_MEMORY_RANGE_MB,
    OrthoPlan,
    OrthoResult,
    WarpCancelledError,
    deviation_acceptable,
    plan_orthorectify,
    run_orthorectify,
)

__all__ = [
    "DEFAULT_ERROR_THRESHOLD_PX",
    "DEFAULT_WARP_MEMORY_MB",
    "DEM_HEIGHTS",
    "HEIGHT_MODES",
    "MAX_DEVIATION_PX",
    "MAX_ERROR_THRESHOLD_PX",
    "RESAMPLING_METHODS",
    "WARP_MEMORY_RANGE_MB",
    "DemHeights",
    "OrthoPlan",
    "OrthoResult",
    "WarpCancelledError",
    "check_points_of",
    "deviation_acceptable",
    "geoid_error_estimate",
    "geoid_label",
    "ortho_check_points",
    "ortho_row_source",
    "plan_orthorectify",
    "resolve_dem_heights",
    "run_orthorectify",
]
