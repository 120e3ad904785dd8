"""Files: strict reading of user text files, temporary files and atomic writes, GDAL errors,
output-path identity checks, and a scan's own georeference.

The public names below are the package's API (ui/ and provider/ import only these); the
modules are textfiles, tempfiles, gdal_errors, paths and raster.
"""

from .gdal_errors import GdalErrors, check_tiff_blocks, disk_hint
from .paths import (
    PROJECT_KEY,
    PROJECT_SUFFIX,
    check_outputs,
    is_own_output,
    keep_backup,
    marked_project,
    project_marker,
    raster_files,
    same_file,
)
from .raster import georeference, pixel_space_vrt_xml, raster_size, strip_georeference
from .tempfiles import (
    BackupNotUpdatedError,
    fsync_path,
    remove_stale,
    temp_path,
    temp_prefix,
    write_atomically,
)
from .textfiles import MAX_FILE_BYTES, csv_rows, decode_text, display_name, load_json, parse_json, read_text

__all__ = [
    "MAX_FILE_BYTES",
    "PROJECT_KEY",
    "PROJECT_SUFFIX",
    "BackupNotUpdatedError",
    "GdalErrors",
    "check_outputs",
    "check_tiff_blocks",
    "csv_rows",
    "decode_text",
    "disk_hint",
    "display_name",
    "fsync_path",
    "georeference",
    "is_own_output",
    "keep_backup",
    "load_json",
    "marked_project",
    "parse_json",
    "pixel_space_vrt_xml",
    "project_marker",
    "raster_files",
    "raster_size",
    "read_text",
    "remove_stale",
    "same_file",
    "strip_georeference",
    "temp_path",
    "temp_prefix",
    "write_atomically",
]
