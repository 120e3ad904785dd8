"""The orientation project document: a versioned JSON file beside the scan.

One file holds everything needed to re-solve a frame photo's orientation: the raw
scan (path relative to the project file, size), the camera calibration (focal
length, principal points, calibrated fiducial coordinates, radial-distortion table),
the interior-orientation model, the fiducial and GCP measurements, the object CRS
and the settings. The schema is documented field by field in docs/project-format.md.

Conventions (method.md §1): pixel coordinates are GDAL's — col to the right, row
down, origin at the top-left *corner* of the top-left pixel. Image-space coordinates
are millimetres in the calibration-report frame; distortion is µm as a function of
mm; ground coordinates are metres (or degrees for a geographic GCP CRS).

`load` validates every field and raises `ProjectFileError` naming the field
("gcps[3].x is not a number"); it never writes. `save` is atomic: it writes a
temporary file in the same folder, fsyncs it, keeps the previous version as
`<name>.bak` and renames the new file into place, so a failed save leaves the old
file intact.

The project's modules: model.py (the dataclasses and constants), validation.py (JSON →
`Project`, every field checked; typed readers in fields.py, version-2 records in
frame_records.py), exchange.py (.points, CSV, camera JSON) and this one (`Project` → JSON,
load, save). Every name of those is also importable from here, as before the split.
"""

from __future__ import annotations

import json
import os

from ..errors import ProjectFileError
from ..files import textfiles as fileio
from ..files.tempfiles import BackupNotUpdatedError, write_atomically
from . import frame_records
from .exchange import (
    CAMERA_JSON_FIELDS,
    FIDUCIAL_EXTENSION,
    GCP_CSV_COLUMNS,
    POINTS_HEADER,
    PointsFile,
    camera_from_json_dict,
    fiducial_mark_from_json,
    gcp_csv_text,
    georeferencer_points_text,
    read_camera_json,
    read_distortion_csv,
    read_fiducial_calibration_csv,
    read_fiducial_csv,
    read_gcp_csv,
    read_georeferencer_points,
    write_fiducial_csv,
    write_gcp_csv,
    write_georeferencer_points,
)
from .fields import MAX_IMAGE_PX, MAX_ITERATIONS, _to_disk_path
from .model import (
    DEM_HEIGHTS,
    FORMAT_NAME,
    FORMAT_VERSION,
    FRAMES,
    HEIGHT_MODES,
    INTERIOR_MODELS,
    LEGACY_SETTINGS,
    PROJECT_SUFFIX,
    RPC_ORDERS,
    Z_SOURCE_DEM_PREFIX,
    Z_SOURCES_FIXED,
    CameraCalibration,
    ControlPoint,
    DistortionTable,
    FiducialMeasurement,
    ImageInfo,
    Project,
    Settings,
    default_project_path,
)
from .validation import UI_EXTENSION, check_header, project_from_dict

__all__ = [
    "CAMERA_JSON_FIELDS",
    "FIDUCIAL_EXTENSION",
    "DEM_HEIGHTS",
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "FRAMES",
    "GCP_CSV_COLUMNS",
    "HEIGHT_MODES",
    "INTERIOR_MODELS",
    "LEGACY_SETTINGS",
    "MAX_IMAGE_PX",
    "MAX_ITERATIONS",
    "POINTS_HEADER",
    "PROJECT_SUFFIX",
    "RPC_ORDERS",
    "UI_EXTENSION",
    "Z_SOURCES_FIXED",
    "Z_SOURCE_DEM_PREFIX",
    "BackupNotUpdatedError",
    "CameraCalibration",
    "ControlPoint",
    "DistortionTable",
    "FiducialMeasurement",
    "ImageInfo",
    "PointsFile",
    "Project",
    "Settings",
    "camera_from_json_dict",
    "fiducial_mark_from_json",
    "check",
    "check_header",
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
    "write_atomically",
    "write_fiducial_csv",
    "write_gcp_csv",
    "write_georeferencer_points",
]


# --------------------------------------------------------------------------- Project → dict


def project_to_dict(project: Project, base_dir: str) -> dict:
    """The JSON document of `project`, paths relative to `base_dir` (the project's folder)."""
    cam = project.camera
    dist = cam.distortion
    s = project.settings
    doc = {
        "format": FORMAT_NAME,
        "version": 2 if frame_records.uses_version_2(project) else 1,
        "image": {
            "path": _to_disk_path(project.image.path, base_dir),
            "width_px": project.image.width_px,
            "height_px": project.image.height_px,
        },
        "camera": {
            "name": cam.name,
            "focal_mm": cam.focal_mm,
            "principal_point_mm": list(cam.principal_point_mm),
            "symmetry_point_mm": None if cam.symmetry_point_mm is None else list(cam.symmetry_point_mm),
            "fiducials_mm": {str(k): list(v) for k, v in cam.fiducials_mm.items()},
            "distortion": None
            if dist is None
            else {
                "r_mm": list(dist.r_mm),
                "delta_r_um": list(dist.delta_r_um),
                "sign": dist.sign,
                "with_k0": dist.with_k0,
                "with_r7": dist.with_r7,
            },
        },
        "interior": {"model": project.interior_model},
        "fiducials": [
            {"id": f.id, "col": f.col, "row": f.row, "enabled": f.enabled} for f in project.fiducials
        ],
        "gcps": [
            {
                "id": g.id,
                "col": g.col,
                "row": g.row,
                "x": g.x,
                "y": g.y,
                "z": g.z,
                "crs": g.crs,
                "enabled": g.enabled,
                "check": g.check,
                "z_source": g.z_source,
            }
            for g in project.gcps
        ],
        "object_crs": project.object_crs,
        "settings": {
            "frame": s.frame,
            "height_mode": s.height_mode,
            "geoid_grid": s.geoid_grid,
            "dem_heights": s.dem_heights,
            "dem_geoid": s.dem_geoid,
            "use_distortion": s.use_distortion,
            "blunder_threshold": s.blunder_threshold,
            "max_iterations": s.max_iterations,
            "rpc_order": s.rpc_order,
            "height_range_m": None if s.height_range_m is None else list(s.height_range_m),
            "height_margin_m": s.height_margin_m,
            "dem": _to_disk_path(s.dem, base_dir),
            "refraction": s.refraction,
        },
        "extensions": project.extensions,
    }
    doc["camera"].update(frame_records.camera_fields_to_dict(cam))
    if cam.principal_point_px is not None:  # given in pixels: the mm value is derived, not stored
        del doc["camera"]["principal_point_mm"]
    if project.exterior is not None:
        doc["exterior"] = frame_records.exterior_to_dict(project.exterior)
    return doc


# --------------------------------------------------------------------------- load / save


def load(path: str) -> Project:
    """Read and validate a project file. Raises ProjectFileError; never modifies the file."""
    path = os.path.abspath(path)
    hint = ""
    if os.path.exists(path + ".bak"):
        hint = f" The previously saved version is kept in {os.path.basename(path)}.bak."
    try:
        doc = fileio.load_json(path, "project file", ProjectFileError)
    except ProjectFileError as exc:
        raise ProjectFileError(f"{exc}.{hint}") from None
    try:
        return project_from_dict(doc, os.path.dirname(path))
    except ProjectFileError as exc:
        raise ProjectFileError(f"Project file {path}: {exc}.{hint}") from None


def _json_default(value):
    """numpy scalars and arrays (which the core hands around) become plain JSON values."""
    if hasattr(value, "tolist") and hasattr(value, "dtype"):
        return value.tolist()
    raise TypeError(f"a value of type {type(value).__name__} cannot be stored in a project file")


def dumps(project: Project, base_dir: str) -> str:
    """Validated JSON text of `project` (paths relative to `base_dir`)."""
    try:
        doc = project_to_dict(project, base_dir)
        loose = json.dumps(doc, allow_nan=True, default=_json_default)
    except (TypeError, ValueError, AttributeError) as exc:
        raise ProjectFileError(f"cannot be written: {exc}") from None
    # The same validation as load (it names the field): never write a file load would refuse.
    doc = json.loads(loose)
    project_from_dict(doc, base_dir)
    text = _pretty(doc, 0) + "\n"
    try:
        text.encode("utf-8")
    except UnicodeEncodeError as exc:
        raise ProjectFileError(
            f"cannot be written: the text {exc.object[max(0, exc.start - 20) : exc.end + 20]!r} holds a "
            "character that is not valid Unicode; retype it"
        ) from None
    return text


def check(project: Project, base_dir: str) -> None:
    """Raise ProjectFileError naming the field unless `project` passes the checks of `load`
    (for a project built from separate files; paths relative to `base_dir`)."""
    dumps(project, base_dir)


def _scalar(v) -> bool:
    return v is None or isinstance(v, (bool, int, float, str))


def _pretty(v, level: int, in_list: bool = False) -> str:
    """Indented JSON that keeps number pairs, tables and each GCP / fiducial on one line."""
    pad = "  " * (level + 1)
    end = "  " * level
    if isinstance(v, list):
        if all(_scalar(x) for x in v):
            return json.dumps(v, ensure_ascii=False, allow_nan=False)
        items = [_pretty(x, level + 1, in_list=True) for x in v]
        return "[\n" + ",\n".join(pad + i for i in items) + "\n" + end + "]"
    if isinstance(v, dict):
        if not v:
            return "{}"
        flat = all(_scalar(x) or (isinstance(x, list) and all(_scalar(y) for y in x)) for x in v.values())
        if flat and (in_list or len(v) <= 2):
            return json.dumps(v, ensure_ascii=False, allow_nan=False, separators=(", ", ": "))
        items = [f"{json.dumps(k, ensure_ascii=False)}: {_pretty(x, level + 1)}" for k, x in v.items()]
        return "{\n" + ",\n".join(pad + i for i in items) + "\n" + end + "}"
    return json.dumps(v, ensure_ascii=False, allow_nan=False)


def save(project: Project, path: str, keep_backup: bool = True) -> None:
    """Write `project` to `path` atomically; the previous file is kept as `<path>.bak`.

    Steps: validate and serialize in memory; write a temporary file in the same
    folder and fsync it; copy the old file to `.bak` (also via a temporary file);
    `os.replace` the new file into place. Any failure raises ProjectFileError and
    leaves the old file (and the old `.bak`) as they were.
    """
    path = os.path.abspath(path)
    folder = os.path.dirname(path)  # relative paths are relative to the path the user chose
    try:
        text = dumps(project, folder)
    except ProjectFileError as exc:
        raise ProjectFileError(
            f"Project not saved to {path}: {exc}. The file on disk is unchanged."
        ) from None
    try:
        write_atomically(path, text.encode("utf-8"), keep_backup=keep_backup)
    except BackupNotUpdatedError as exc:
        raise ProjectFileError(
            f"Project saved to {path}, but the previous version could not be kept as "
            f"{os.path.basename(path)}.bak: {exc.strerror or exc}."
        ) from None
    except OSError as exc:
        raise ProjectFileError(
            f"Project not saved to {path}: {exc.strerror or exc}. The file on disk is unchanged; "
            "choose a folder you can write to."
        ) from None
