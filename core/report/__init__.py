"""Accuracy reports of the RPC pipeline: a JSON dict, an HTML page and a residual-vector SVG.

The JSON report is the single source of truth; the HTML is rendered from it and every
number in its tables carries the JSON path it comes from (``data-key="a.b.c"``), so a
test (or a user) can check that the page says what the file says.

Report layout (all plain JSON types; units in the key names):

* ``image``: path, width_px, height_px
* ``interior``: model, rms_um, rms_px, sigma0_um, pixel_size_um, redundancy, mirrored,
  marks [{id, dxi_um, deta_um, dcol_px, drow_px}]
* ``exterior``: crs, x0_m, y0_m, z0_m, omega_deg, phi_deg, kappa_deg, std {same keys},
  sigma0_um, iterations, redundancy, rotation_matrix
* ``scale``: image_scale (the number S of 1:S), gsd_m
* ``geometry``: frame ("enu" | "projected"), frame_label, flat_frame_cost (projected frame
  only: max_m, max_gsd, rms_m, range_max_m, heights "dem" | "height range", height_min_m,
  height_max_m, points, warn_above_gsd, warning) and refraction (applied, model, k_urad,
  flying_height_m, terrain_height_m, edge_radius_mm, edge_um, edge_px)
* ``gcps`` / ``check_points``: [{id, col, row, dcol_px, drow_px, dx_m, dy_m,
  rpc_dcol_px, rpc_drow_px, rpc_dx_m, rpc_dy_m, standardized, blunder}]
  — residuals are *computed minus measured* through the rigorous model and the RPC
* ``rpc``: method, order, use_distortion, height_min_m, height_max_m, check_grid
  {rms_px, max_px, points}, err_bias_m, err_rand_m
* ``accuracy``: the rows rigorous and rpc (at the GCPs), rigorous_checks and rpc_checks
  (at the check points) and ortho (check points placed as the orthophoto places them,
  core/ortho/accuracy.py) — each {count, rms_px, rms_m, rms_gsd, rmse_col_px, rmse_row_px,
  rmse_x_m, rmse_y_m, rmse_r_m, accuracy_r95_m, accuracy_r95_applicable} (`accuracy_row`:
  ASPRS per-axis RMSE and Accuracy_r = 1.7308 × RMSE_r); null when there are no such points
  (ortho: until Orthorectify has run); ``accuracy_formula`` states the 95 % formula.
* ``exterior`` also: object_crs, frame, frame_origin {lon_deg, lat_deg, h_m} (ENU),
  centre_in_object_crs, centre_geographic {lon_deg, lat_deg, h_m}, angles_frame.
* ``orthophoto`` (written by Orthorectify with the ortho row): path, height_mode,
  dem_heights, dem_geoid, dem_heights_source, geoid_error, warnings.
"""

from .._lazy import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "accuracy": (
            "ACCURACY_CAPTION",
            "ACCURACY_LABELS",
            "ACCURACY_ROWS",
            "ASPRS_R95_FACTOR",
            "ASPRS_R95_FORMULA",
            "accuracy_row",
            "fill_accuracy",
            "format_accuracy_table",
            "set_ortho_accuracy",
        ),
        "contents": (
            "REPORT_FORMAT",
            "REPORT_VERSION",
            "add_rpc_fit",
            "add_rpc_residuals",
            "new_report",
            "report_from_orientation",
            "sanitize",
            "write_report",
        ),
        "page": (
            "CSS",
            "render_html",
            "residual_svg",
            "_get",
        ),
        "refinement": (
            "refinement_html",
            "refinement_svgs",
            "write_refinement_report",
        ),
    },
)
