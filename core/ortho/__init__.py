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
* pixelmap.py, lattice.py, pixelwarp.py — the per-pixel method (our exact position at every pixel);
* demgrid.py — the DEM-grid method (exact nodes on the DEM's cell lines);
* approx.py — GDAL's ``-et`` replayed and its threshold chosen;
* warp.py — :func:`run_orthorectify`: the warp, overviews, the checks of the result;
* dem_heights.py — orthometric DEM heights made ellipsoidal; accuracy.py — the check points;
* mosaic.py — :func:`build_mosaic`, the VRT mosaic of orthophotos (gdalbuildvrt, checked).

The names below are the package's public API (ui/ and provider/ import them from here).
"""

from .._lazy import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "accuracy": (
            "check_points_of",
            "ortho_check_points",
            "ortho_row_source",
        ),
        "approx": (
            "ERROR_THRESHOLD_LADDER_PX",
            "ET_MAX_VERIFICATIONS",
            "approximation_deviation",
            "choose_error_threshold",
            "chunk_widths",
        ),
        "dem_heights": (
            "DEM_HEIGHTS",
            "DemHeights",
            "geoid_error_estimate",
            "geoid_label",
            "resolve_dem_heights",
        ),
        "demgrid": (
            "GRID_STEP_LADDER_PX",
            "choose_dem_grid",
            "compute_dem_grid",
            "dem_grid_candidates",
            "dem_grid_layout",
            "grid_deviation",
        ),
        "inputs": (
            "DemCoverage",
            "HEIGHT_MODES",
            "check_target_crs",
            "dem_coverage",
            "estimate_gsd_m",
            "footprint_bounds",
            "height_mode_from_metadata",
            "open_raster",
            "rpc_metadata",
            "transformer_options",
        ),
        "mosaic": ("build_mosaic",),
        "plan": (
            "DEFAULT_ERROR_THRESHOLD_PX",
            "DEFAULT_WARP_MEMORY_MB",
            "DemGrid",
            "GridLayout",
            "HEIGHT_RANGE_M",
            "MAX_DEVIATION_PX",
            "MAX_ERROR_THRESHOLD_PX",
            "OrthoPlan",
            "RESAMPLING_METHODS",
            "WARP_MEMORY_RANGE_MB",
        ),
        "planner": ("plan_orthorectify",),
        "progress": (
            "ProgressFn",
            "WarpCancelledError",
        ),
        "verify": (
            "deviation_acceptable",
            "sample_rows",
        ),
        "warp": (
            "OrthoResult",
            "check_source_readable",
            "run_orthorectify",
        ),
    },
)
