"""Files: strict reading of user text files, temporary files and atomic writes, GDAL errors,
output-path identity checks, and a scan's own georeference.

The public names below are the package's API (ui/ and provider/ import only these); the
modules are textfiles, tempfiles, gdal_errors, jsonsafe, paths and raster.
"""

from .._lazy import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "gdal_errors": (
            "GdalErrors",
            "check_tiff_blocks",
            "disk_hint",
        ),
        "jsonsafe": ("sanitize",),
        "paths": (
            "PROJECT_KEY",
            "PROJECT_SUFFIX",
            "check_outputs",
            "input_files",
            "is_own_output",
            "keep_backup",
            "make_output_folder",
            "marked_project",
            "project_marker",
            "raster_files",
            "same_file",
        ),
        "raster": (
            "georeference",
            "pixel_space_vrt_xml",
            "raster_size",
            "strip_georeference",
        ),
        "tempfiles": (
            "BackupNotUpdatedError",
            "fsync_path",
            "remove_stale",
            "temp_path",
            "temp_prefix",
            "write_atomically",
        ),
        "textfiles": (
            "MAX_FILE_BYTES",
            "csv_rows",
            "decode_text",
            "display_name",
            "load_json",
            "parse_json",
            "read_text",
        ),
    },
)
