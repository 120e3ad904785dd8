"""The orientation project: the document beside the scan, and its orientation (fiducials → IO,
GCPs → resection → the sensor model the RPC engine fits).

The public names below are the package's API (ui/ and provider/ import only these); the
modules are document (the project file), orientation (solving it) and batch, batch_table,
batch_report (many photos with known orientations).
"""

from .._lazy import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "batch": (
            "BatchResult",
            "BatchSettings",
            "PhotoResult",
            "row_project",
            "run_batch",
        ),
        "batch_report": (
            "check_report_paths",
            "is_own_report",
            "summary_report",
            "write_batch_report",
        ),
        "batch_table": (
            "ANGLE_CONVENTIONS",
            "PhotoRow",
            "RowFailure",
            "read_photo_table",
        ),
        "exchange": ("FIDUCIAL_EXTENSION", "fiducial_mark_from_json", "fiducial_marks_from_json"),
        "fiducial_batch": (
            "SUMMARY_COLUMNS",
            "batch_interior_orientation",
            "process_scan",
            "scans_in",
            "summary_csv",
        ),
        "document": (
            "CameraCalibration",
            "ControlPoint",
            "DistortionTable",
            "FORMAT_NAME",
            "FORMAT_VERSION",
            "FiducialMeasurement",
            "ImageInfo",
            "PROJECT_SUFFIX",
            "PointsFile",
            "Project",
            "Settings",
            "camera_from_json_dict",
            "check",
            "default_project_path",
            "dumps",
            "gcp_csv_text",
            "georeferencer_points_text",
            "load",
            "project_from_dict",
            "project_to_dict",
            "read_camera_json",
            "read_distortion_csv",
            "read_fiducial_calibration_csv",
            "read_fiducial_csv",
            "read_gcp_csv",
            "read_georeferencer_points",
            "save",
            "write_fiducial_csv",
            "write_gcp_csv",
            "write_georeferencer_points",
        ),
        "frame_records": (
            "KnownExterior",
            "LensModel",
        ),
        "orientation": (
            "FRAME_LABELS",
            "OrientationSolution",
            "build_camera",
            "control_points",
            "fit_distortion",
            "fit_interior",
            "flat_frame_cost",
            "format_orientation_report",
            "orientation_report",
            "refraction_summary",
            "solve_project",
        ),
        "rpc_refinement": (
            "GroundGcps",
            "HEIGHT_KINDS",
            "gcp_ground",
            "read_source_rpc",
            "refine_raster",
            "refined_vrt_path",
        ),
    },
)
