"""RPCs: the RPC00B model, its fit to any sensor model, the reverse RPC, GDAL readers/writers.

The public names below are the package's API (ui/ and provider/ import only these); the
modules are model, fit (the fitters; over rational — the least squares —, grids, closed_form
and result), io (writers/readers; with height_mode), reverse and refine (bias-compensated
RPCs).  Sensors reach it only through core.sensor's protocol.
"""

from .._lazy import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "fit": (
            "RpcFit",
            "RpcFitWarning",
            "check_grid_error",
            "fit_rpc_closed_form",
            "fit_rpc_from_gcps",
            "fit_rpc_terrain_independent",
        ),
        "io": (
            "GEOID_GRID_KEY",
            "HEIGHTS_NATIVE_KEY",
            "HEIGHT_MODES",
            "HEIGHT_MODE_KEY",
            "HeightMode",
            "VERTICAL_DATUM_KEY",
            "read_height_mode",
            "read_rpc",
            "rpb_path",
            "rpc_txt_path",
            "verify_with_gdal",
            "vrt_path",
            "writable_alternative",
            "write_geotiff",
            "write_rpb",
            "write_rpb_file",
            "write_rpc",
            "write_rpc_txt",
            "write_vrt",
        ),
        "model": (
            "RPC_TERM_NAMES",
            "RpcModel",
            "n_terms",
            "pixel_to_rpc_image",
            "rpc_image_to_pixel",
            "rpc_terms",
        ),
        "refine": (
            "CorrectedRpc",
            "ImageCorrection",
            "REFINE_MODELS",
            "RefineResult",
            "refine_rpc",
            "refined_rpc00b",
        ),
        "reverse": (
            "ReverseRpc",
            "check_points",
            "difference_stats",
            "fit_and_validate",
            "fit_reverse_rpc",
            "forward_validation",
            "reverse_validation",
            "validation_html",
        ),
    },
)
