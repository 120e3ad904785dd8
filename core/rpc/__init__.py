"""RPCs: the RPC00B model, its fit to any sensor model, the reverse RPC, GDAL readers/writers.

The public names below are the package's API (ui/ and provider/ import only these); the
modules are model, fit (the fitters; over rational — the least squares —, grids, closed_form
and result), io (writers/readers; with height_mode), reverse and refine (bias-compensated
RPCs).  Sensors reach it only through core.sensor's protocol.
"""

from .fit import (
    RpcFit,
    RpcFitWarning,
    check_grid_error,
    fit_rpc_closed_form,
    fit_rpc_from_gcps,
    fit_rpc_terrain_independent,
)
from .io import (
    GEOID_GRID_KEY,
    HEIGHT_MODE_KEY,
    HEIGHT_MODES,
    HEIGHTS_NATIVE_KEY,
    VERTICAL_DATUM_KEY,
    HeightMode,
    read_height_mode,
    read_rpc,
    rpb_path,
    rpc_txt_path,
    verify_with_gdal,
    vrt_path,
    writable_alternative,
    write_geotiff,
    write_rpb,
    write_rpb_file,
    write_rpc,
    write_rpc_txt,
    write_vrt,
)
from .model import RPC_TERM_NAMES, RpcModel, n_terms, pixel_to_rpc_image, rpc_image_to_pixel, rpc_terms
from .refine import REFINE_MODELS, CorrectedRpc, ImageCorrection, RefineResult, refine_rpc, refined_rpc00b
from .reverse import (
    ReverseRpc,
    check_points,
    difference_stats,
    fit_and_validate,
    fit_reverse_rpc,
    forward_validation,
    reverse_validation,
    validation_html,
)

__all__ = [
    "GEOID_GRID_KEY",
    "HEIGHTS_NATIVE_KEY",
    "HEIGHT_MODES",
    "HEIGHT_MODE_KEY",
    "RPC_TERM_NAMES",
    "VERTICAL_DATUM_KEY",
    "CorrectedRpc",
    "HeightMode",
    "ImageCorrection",
    "REFINE_MODELS",
    "RefineResult",
    "ReverseRpc",
    "RpcFit",
    "RpcFitWarning",
    "RpcModel",
    "check_grid_error",
    "check_points",
    "difference_stats",
    "fit_and_validate",
    "fit_reverse_rpc",
    "fit_rpc_closed_form",
    "fit_rpc_from_gcps",
    "fit_rpc_terrain_independent",
    "forward_validation",
    "n_terms",
    "pixel_to_rpc_image",
    "read_height_mode",
    "read_rpc",
    "refine_rpc",
    "refined_rpc00b",
    "reverse_validation",
    "rpb_path",
    "rpc_image_to_pixel",
    "rpc_terms",
    "rpc_txt_path",
    "validation_html",
    "verify_with_gdal",
    "vrt_path",
    "writable_alternative",
    "write_geotiff",
    "write_rpb",
    "write_rpb_file",
    "write_rpc",
    "write_rpc_txt",
    "write_vrt",
]
