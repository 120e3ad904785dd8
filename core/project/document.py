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

Also here: QGIS Georeferencer `.points` files (sourceX = col, sourceY = −row) and CSV
files of GCPs, fiducial measurements, calibrated fiducial coordinates and
distortion tables.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from dataclasses import dataclass, field
from typing import Any

from ..errors import InputError, ProjectFileError
from ..files import textfiles as fileio
from ..files.paths import PROJECT_SUFFIX
from ..files.tempfiles import BackupNotUpdatedError, write_atomically
from . import frame_records
from .fields import (  # noqa: F401  (the readers' helpers, named as before)
    MAX_IMAGE_PX,
    MAX_ITERATIONS,
    _bool,
    _choice,
    _fail,
    _from_disk_path,
    _grid_name,
    _int,
    _keys,
    _kind,
    _num,
    _num_list,
    _obj,
    _pair,
    _path_text,
    _positive,
    _text,
    _to_disk_path,
)
from .frame_records import KnownExterior, LensModel

FORMAT_NAME = "rpc_ortho.project"
FORMAT_VERSION = 2  # 2: digital cameras, lens models, known exterior orientation (frame_records)

INTERIOR_MODELS = ("affine", "similarity", "projective")
FRAMES = ("projected", "enu")
DEM_HEIGHTS = ("auto", "ellipsoidal", "orthometric")  # = core.dem_heights.DEM_HEIGHTS
HEIGHT_MODES = ("consistent", "ellipsoidal")
RPC_ORDERS = (1, 2, 3)
Z_SOURCES_FIXED = ("manual", "gcp file")
Z_SOURCE_DEM_PREFIX = "dem:"


# --------------------------------------------------------------------------- model


@dataclass
class ImageInfo:
    """The raw scan: absolute path in memory (relative to the project file on disk)."""

    path: str
    width_px: int
    height_px: int


@dataclass
class DistortionTable:
    """Radial distortion as tabulated in the calibration report.

    `delta_r_um[i]` is Δr (µm) at radial distance `r_mm[i]` (mm). `sign` = +1 when the
    table is "measured minus ideal, positive outward" (method.md §3), −1 for the
    opposite convention. `with_k0` / `with_r7` choose the polynomial terms fitted.
    """

    r_mm: list[float]
    delta_r_um: list[float]
    sign: int = 1
    with_k0: bool = True
    with_r7: bool = False


@dataclass
class CameraCalibration:
    """The camera calibration report: everything in millimetres, image space."""

    focal_mm: float
    principal_point_mm: tuple[float, float] = (0.0, 0.0)
    symmetry_point_mm: tuple[float, float] | None = None  # None: equal to the PPA
    fiducials_mm: dict[str, tuple[float, float]] = field(default_factory=dict)
    distortion: DistortionTable | None = None
    name: str = ""
    # digital frame cameras (version 2, core/project/frame_records.py): one of the two below,
    # the principal point then optionally in GDAL pixels instead of principal_point_mm
    pixel_size_um: float | None = None
    sensor_size_mm: tuple[float, float] | None = None
    principal_point_px: tuple[float, float] | None = None
    lens: LensModel | None = None  # Brown–Conrady, instead of the radial `distortion` table


@dataclass
class FiducialMeasurement:
    """A fiducial mark measured on the scan, GDAL pixel coordinates."""

    id: str
    col: float
    row: float
    enabled: bool = True


@dataclass
class ControlPoint:
    """A ground control point: pixel position and ground coordinates.

    `crs` None means the project's `object_crs`. `z` None means not yet known (e.g.
    imported from a `.points` file, to be taken from a DEM). A check point (`check`)
    is measured but left out of the adjustment and reported separately; a disabled
    point (`enabled` False) is ignored altogether. `z_source` is "manual",
    "gcp file" or "dem:<layer name or path>".
    """

    id: str
    col: float
    row: float
    x: float
    y: float
    z: float | None = None
    crs: str | None = None
    enabled: bool = True
    check: bool = False
    z_source: str = "manual"


@dataclass
class Settings:
    """Solution settings (see docs/project-format.md)."""

    frame: str = "enu"  # "enu" (rigorous: local ENU through ECEF) | "projected" (published flat frame)
    height_mode: str = "consistent"  # "consistent" | "ellipsoidal" (method.md §6)
    geoid_grid: str | None = None  # PROJ grid, e.g. "egm96_15.gtx"; ellipsoidal mode only
    use_distortion: bool = True
    blunder_threshold: float = 3.0  # standardized residual above which a GCP is flagged
    max_iterations: int = 50
    rpc_order: int = 3
    height_range_m: tuple[float, float] | None = None  # None: from the GCPs / DEM
    height_margin_m: float = 0.0
    dem: str | None = None  # absolute path in memory, relative to the project on disk
    refraction: bool = True  # atmospheric refraction (standard atmosphere) in the camera model
    # what the DEM's heights are for Orthorectify with ellipsoidal RPCs (core/dem_heights.py):
    dem_heights: str = "auto"  # "auto" (its compound CRS, else geoid_grid) | "ellipsoidal" | "orthometric"
    dem_geoid: str | None = None  # the DEM's geoid: a grid file name/path or a vertical CRS (EPSG:3855)


# What a *missing* settings key means in a file on disk: the behaviour of the plugin that
# wrote it. Files older than the rigorous defaults solved in the flat projected frame
# without refraction, so a file without these keys keeps doing so; new projects get the
# dataclass defaults above (ENU frame, refraction on). Saved files always carry both keys.
LEGACY_SETTINGS = {"frame": "projected", "refraction": False}


@dataclass
class Project:
    """The whole orientation project document."""

    image: ImageInfo
    camera: CameraCalibration
    object_crs: str
    interior_model: str = "affine"
    fiducials: list[FiducialMeasurement] = field(default_factory=list)
    gcps: list[ControlPoint] = field(default_factory=list)
    settings: Settings = field(default_factory=Settings)
    extensions: dict[str, Any] = field(default_factory=dict)  # free-form, kept verbatim
    exterior: KnownExterior | None = None  # a known exterior orientation (version 2)

    def fiducial_pairs(self, enabled_only: bool = True):
        """(ids, pixel (N,2) col,row, image_mm (N,2) ξ,η) of measured fiducials known to the camera."""
        ids, pix, mm = [], [], []
        for f in self.fiducials:
            if enabled_only and not f.enabled:
                continue
            if f.id in self.camera.fiducials_mm:
                ids.append(f.id)
                pix.append((f.col, f.row))
                mm.append(tuple(self.camera.fiducials_mm[f.id]))
        return ids, pix, mm


def default_project_path(image_path: str) -> str:
    """`<folder>/<scan base name>.rpcortho.json` beside the scan."""
    folder, name = os.path.split(os.path.abspath(image_path))
    stem = os.path.splitext(name)[0]
    return os.path.join(folder, stem + PROJECT_SUFFIX)


# --------------------------------------------------------------------------- validation helpers


def _z_source(value, where: str) -> str:
    value = _text(value, where)
    if value in Z_SOURCES_FIXED:
        return value
    if value.startswith(Z_SOURCE_DEM_PREFIX) and value[len(Z_SOURCE_DEM_PREFIX) :].strip():
        return value
    raise _fail(where, f"must be 'manual', 'gcp file' or 'dem:<layer or path>' (found {value!r})")


# --------------------------------------------------------------------------- dict ⇄ Project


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


def check_header(doc) -> None:
    """Raise ProjectFileError unless `doc` is an RPC Ortho project this plugin can read."""
    if not isinstance(doc, dict):
        raise ProjectFileError(f"this is not an RPC Ortho project: it holds {_kind(doc)}, not a JSON object")
    fmt = doc.get("format")
    if fmt != FORMAT_NAME:
        raise ProjectFileError(
            f"this is not an RPC Ortho project: 'format' is {fmt!r}, expected {FORMAT_NAME!r}"
            if "format" in doc
            else f"this is not an RPC Ortho project: it has no 'format': {FORMAT_NAME!r} field"
        )
    if "version" not in doc:
        raise ProjectFileError("version is missing")
    version = doc["version"]
    if isinstance(version, bool) or not isinstance(version, int):
        raise ProjectFileError(f"version must be a whole number (found {_kind(version)})")
    if version > FORMAT_VERSION:
        raise ProjectFileError(
            f"this file was written by a newer RPC Ortho (project format version {version}); "
            f"this plugin reads version {FORMAT_VERSION} and older. Update the RPC Ortho plugin to open it."
        )
    if version < 1:
        raise ProjectFileError(
            f"version {version} is not a valid project format version "
            f"(this plugin reads 1 to {FORMAT_VERSION})"
        )


def project_from_dict(doc, base_dir: str) -> Project:
    """Validate a JSON document and build the `Project`; relative paths resolve against `base_dir`."""
    check_header(doc)
    _keys(
        doc,
        "",
        ("format", "version", "image", "camera", "object_crs"),
        ("interior", "fiducials", "gcps", "settings", "extensions", "exterior"),
    )
    v2 = [k for k in ("exterior",) if doc.get(k) is not None]
    v2 += [
        f"camera.{k}"
        for k in frame_records.CAMERA_FIELDS
        if isinstance(doc["camera"], dict) and k in doc["camera"]
    ]
    if v2 and doc["version"] < 2:
        raise _fail(v2[0], "needs project format version 2 (the file says version 1)")

    img = _obj(doc["image"], "image")
    _keys(img, "image", ("path", "width_px", "height_px"), ())
    image = ImageInfo(
        path=_from_disk_path(_path_text(img["path"], "image.path"), base_dir),
        width_px=_int(img["width_px"], "image.width_px", 1, MAX_IMAGE_PX),
        height_px=_int(img["height_px"], "image.height_px", 1, MAX_IMAGE_PX),
    )

    camera = _camera_from_dict(_obj(doc["camera"], "camera"))

    interior_model = "affine"
    if doc.get("interior") is not None:
        io_ = _obj(doc["interior"], "interior")
        _keys(io_, "interior", (), ("model",))
        interior_model = _choice(io_.get("model", "affine"), "interior.model", INTERIOR_MODELS)

    fiducials = []
    raw = doc.get("fiducials", [])
    if not isinstance(raw, list):
        raise _fail("fiducials", f"must be a list (found {_kind(raw)})")
    seen: set = set()
    for i, f in enumerate(raw):
        w = f"fiducials[{i}]"
        f = _obj(f, w)
        _keys(f, w, ("id", "col", "row"), ("enabled",))
        fid = _text(f["id"], f"{w}.id")
        if fid in seen:
            raise _fail(f"{w}.id", f"{fid!r} is measured twice; remove one of the two measurements")
        seen.add(fid)
        if fid not in camera.fiducials_mm:
            known = ", ".join(camera.fiducials_mm) or "none"
            raise _fail(
                f"{w}.id",
                f"{fid!r} is not a fiducial of the camera (camera.fiducials_mm has: {known})",
            )
        fiducials.append(
            FiducialMeasurement(
                id=fid,
                col=_num(f["col"], f"{w}.col"),
                row=_num(f["row"], f"{w}.row"),
                enabled=_bool(f.get("enabled", True), f"{w}.enabled"),
            )
        )

    gcps = []
    raw = doc.get("gcps", [])
    if not isinstance(raw, list):
        raise _fail("gcps", f"must be a list (found {_kind(raw)})")
    seen = set()
    for i, g in enumerate(raw):
        w = f"gcps[{i}]"
        g = _obj(g, w)
        _keys(g, w, ("id", "col", "row", "x", "y"), ("z", "crs", "enabled", "check", "z_source"))
        gid = _text(g["id"], f"{w}.id")
        if gid in seen:
            raise _fail(f"{w}.id", f"{gid!r} is used by two GCPs; give each GCP its own id")
        seen.add(gid)
        z = g.get("z")
        crs = g.get("crs")
        gcps.append(
            ControlPoint(
                id=gid,
                col=_num(g["col"], f"{w}.col"),
                row=_num(g["row"], f"{w}.row"),
                x=_num(g["x"], f"{w}.x"),
                y=_num(g["y"], f"{w}.y"),
                z=None if z is None else _num(z, f"{w}.z"),
                crs=None if crs is None else _text(crs, f"{w}.crs"),
                enabled=_bool(g.get("enabled", True), f"{w}.enabled"),
                check=_bool(g.get("check", False), f"{w}.check"),
                z_source=_z_source(g.get("z_source", "manual"), f"{w}.z_source"),
            )
        )

    object_crs = _text(doc["object_crs"], "object_crs")

    settings = Settings(**LEGACY_SETTINGS)
    if doc.get("settings") is not None:
        settings = _settings_from_dict(_obj(doc["settings"], "settings"), base_dir)

    extensions = doc.get("extensions", {})
    if extensions is None:
        extensions = {}
    _obj(extensions, "extensions")
    bad = fileio.find_non_finite(extensions, "extensions")
    if bad:
        raise _fail(bad, "must be a finite number")
    if extensions.get(UI_EXTENSION) is not None:
        _check_ui_extension(extensions[UI_EXTENSION], f"extensions.{UI_EXTENSION}")

    project = Project(
        image=image,
        camera=camera,
        object_crs=object_crs,
        interior_model=interior_model,
        fiducials=fiducials,
        gcps=gcps,
        settings=settings,
        extensions=extensions,
        exterior=None if doc.get("exterior") is None else frame_records.exterior_from_dict(doc["exterior"]),
    )
    frame_records.check_principal_point(project)
    return project


UI_EXTENSION = "rpc_ortho_ui"
"""The docks' own extension (ui/session.py): GCPs not yet complete, marks the camera does not
list, the DEM layer. Its shape is checked at load so that the docks can rely on it."""


def _optional_num(value, where: str) -> None:
    if value is not None:
        _num(value, where)


def _check_ui_extension(ui, where: str) -> None:
    ui = _obj(ui, where)
    pending = ui.get("pending_gcps", [])
    if not isinstance(pending, list):
        raise _fail(f"{where}.pending_gcps", f"must be a list (found {_kind(pending)})")
    for i, g in enumerate(pending):
        w = f"{where}.pending_gcps[{i}]"
        g = _obj(g, w)
        if not isinstance(g.get("id", ""), (str, int)) or isinstance(g.get("id"), bool):
            raise _fail(f"{w}.id", f"must be text (found {_kind(g.get('id'))})")
        for k in ("col", "row", "x", "y", "z"):
            _optional_num(g.get(k), f"{w}.{k}")
        if "index" in g:
            _int(g["index"], f"{w}.index", 0, 10**9)
        for k in ("enabled", "check"):
            if k in g:
                _bool(g[k], f"{w}.{k}")
        for k in ("z_source", "crs"):
            if g.get(k) is not None:
                _text(g[k], f"{w}.{k}", allow_empty=True)
    orphans = ui.get("orphan_fiducials", [])
    if not isinstance(orphans, list):
        raise _fail(f"{where}.orphan_fiducials", f"must be a list (found {_kind(orphans)})")
    for i, f in enumerate(orphans):
        w = f"{where}.orphan_fiducials[{i}]"
        f = _obj(f, w)
        _keys(f, w, ("id", "col", "row"), ())
        _text(
            str(f["id"]) if isinstance(f["id"], int) and not isinstance(f["id"], bool) else f["id"], f"{w}.id"
        )
        _num(f["col"], f"{w}.col")
        _num(f["row"], f"{w}.row")
    layer = ui.get("dem_layer")
    if layer is not None:
        _text(layer, f"{where}.dem_layer", allow_empty=True)


def _camera_from_dict(c: dict) -> CameraCalibration:
    _keys(
        c,
        "camera",
        ("focal_mm",),
        ("name", "principal_point_mm", "symmetry_point_mm", "fiducials_mm", "distortion")
        + frame_records.CAMERA_FIELDS,
    )
    fids_raw = c.get("fiducials_mm", {})
    if fids_raw is None:
        fids_raw = {}
    _obj(fids_raw, "camera.fiducials_mm")
    fiducials_mm = {}
    for k, v in fids_raw.items():
        if not k.strip():
            raise _fail("camera.fiducials_mm", "has a fiducial with an empty id")
        fiducials_mm[k] = _pair(v, f"camera.fiducials_mm.{k}")
    distortion = None
    d = c.get("distortion")
    if d is not None:
        d = _obj(d, "camera.distortion")
        _keys(d, "camera.distortion", ("r_mm", "delta_r_um"), ("sign", "with_k0", "with_r7"))
        r = _num_list(d["r_mm"], "camera.distortion.r_mm")
        dr = _num_list(d["delta_r_um"], "camera.distortion.delta_r_um")
        if len(r) != len(dr):
            raise _fail(
                "camera.distortion",
                f"has {len(r)} r_mm values but {len(dr)} delta_r_um values; they must pair up",
            )
        if any(v < 0 for v in r):
            raise _fail("camera.distortion.r_mm", "must not hold negative radial distances")
        sign = d.get("sign", 1)
        if isinstance(sign, bool) or sign not in (1, -1):
            raise _fail("camera.distortion.sign", f"must be 1 or -1 (found {sign!r})")
        distortion = DistortionTable(
            r_mm=r,
            delta_r_um=dr,
            sign=int(sign),
            with_k0=_bool(d.get("with_k0", True), "camera.distortion.with_k0"),
            with_r7=_bool(d.get("with_r7", False), "camera.distortion.with_r7"),
        )
    sym = c.get("symmetry_point_mm")
    return CameraCalibration(
        focal_mm=_positive(c["focal_mm"], "camera.focal_mm"),
        principal_point_mm=_pair(c.get("principal_point_mm", [0.0, 0.0]), "camera.principal_point_mm"),
        symmetry_point_mm=None if sym is None else _pair(sym, "camera.symmetry_point_mm"),
        fiducials_mm=fiducials_mm,
        distortion=distortion,
        name=_text(c.get("name", ""), "camera.name", allow_empty=True),
        **frame_records.camera_fields_from_dict(c),
    )


CAMERA_JSON_FIELDS = (
    "name",
    "focal_mm",
    "principal_point_mm",
    "symmetry_point_mm",
    "fiducials_mm",
    "distortion",
    "distortion_table",
    "distortion_sign",
) + frame_records.CAMERA_FIELDS


def _table_sign(value, where: str) -> int:
    """±1 from a number or the convention's name ("measured_minus_ideal…" = 1,
    "ideal_minus_measured…" = −1)."""
    if isinstance(value, str):
        if value.startswith("measured_minus_ideal"):
            return 1
        if value.startswith("ideal_minus_measured"):
            return -1
    elif not isinstance(value, bool) and value in (1, -1):
        return int(value)
    raise _fail(
        where,
        "must be 1, -1, 'measured_minus_ideal_positive_outward' or 'ideal_minus_measured' "
        f"(found {_kind(value)})",
    )


def camera_from_json_dict(doc) -> CameraCalibration:
    """Validate a camera calibration JSON document (docs/project-format.md, "Camera files") and
    build the `CameraCalibration`. The distortion is the project's `distortion` object, or
    `distortion_table` as {"r_mm": [...], "delta_r_um": [...], "sign": ...} or as a list of
    [r_mm, delta_r_um] rows with `distortion_sign` (the Fiducials dock's camera library).
    Raises ProjectFileError naming the field (`camera.focal_mm`, …)."""
    doc = _obj(doc, "the camera file")
    _keys(doc, "camera", ("focal_mm",), CAMERA_JSON_FIELDS[:1] + CAMERA_JSON_FIELDS[2:])
    c = {k: doc[k] for k in CAMERA_JSON_FIELDS[:6] + frame_records.CAMERA_FIELDS if k in doc}
    table = doc.get("distortion_table")
    if "distortion_sign" in doc and not isinstance(table, list):
        raise _fail(
            "camera.distortion_sign",
            "goes with a distortion_table given as a list of [r_mm, delta_r_um] rows",
        )
    if table is not None and table != [] and table != {}:
        if c.get("distortion") is not None:
            raise _fail("camera.distortion_table", "and camera.distortion are both given; keep one")
        if isinstance(table, list):
            rows = [_pair(r, f"camera.distortion_table[{i}]") for i, r in enumerate(table)]
            sign = _table_sign(doc.get("distortion_sign", 1), "camera.distortion_sign")
            c["distortion"] = {"r_mm": [r for r, _ in rows], "delta_r_um": [d for _, d in rows], "sign": sign}
        else:
            t = _obj(table, "camera.distortion_table")
            _keys(t, "camera.distortion_table", ("r_mm", "delta_r_um"), ("sign",))
            c["distortion"] = {
                "r_mm": t["r_mm"],
                "delta_r_um": t["delta_r_um"],
                "sign": _table_sign(t.get("sign", 1), "camera.distortion_table.sign"),
            }
    return _camera_from_dict(c)


def read_camera_json(path: str) -> CameraCalibration:
    """Read and validate a camera calibration JSON file (`camera_from_json_dict`); ProjectFileError
    naming the file and the field."""
    doc = fileio.load_json(path, "camera file", ProjectFileError)
    try:
        return camera_from_json_dict(doc)
    except ProjectFileError as exc:
        raise ProjectFileError(f"Camera file {path}: {exc}") from None


def _settings_from_dict(s: dict, base_dir: str) -> Settings:
    d = Settings()
    _keys(s, "settings", (), tuple(Settings.__dataclass_fields__))
    hr = s.get("height_range_m")
    if hr is not None:
        hr = _pair(hr, "settings.height_range_m")
        if hr[0] >= hr[1]:
            raise _fail("settings.height_range_m", f"must be [min, max] with min < max (found {list(hr)})")
    grid = s.get("geoid_grid")
    dem = s.get("dem")
    dem_geoid = s.get("dem_geoid")
    if dem_geoid is not None:
        from ..geodesy import check_geoid

        try:
            dem_geoid = check_geoid(_text(dem_geoid, "settings.dem_geoid"))
        except InputError as exc:
            raise _fail(
                "settings.dem_geoid", "must be a geoid grid file or a vertical CRS: " + str(exc)
            ) from None
    return Settings(
        frame=_choice(s.get("frame", LEGACY_SETTINGS["frame"]), "settings.frame", FRAMES),
        height_mode=_choice(s.get("height_mode", d.height_mode), "settings.height_mode", HEIGHT_MODES),
        geoid_grid=None if grid is None else _grid_name(grid, "settings.geoid_grid"),
        use_distortion=_bool(s.get("use_distortion", d.use_distortion), "settings.use_distortion"),
        blunder_threshold=_positive(
            s.get("blunder_threshold", d.blunder_threshold), "settings.blunder_threshold"
        ),
        max_iterations=_int(
            s.get("max_iterations", d.max_iterations), "settings.max_iterations", 1, MAX_ITERATIONS
        ),
        rpc_order=_choice(
            _int(s.get("rpc_order", d.rpc_order), "settings.rpc_order"), "settings.rpc_order", RPC_ORDERS
        ),
        height_range_m=hr,
        height_margin_m=_nonnegative(s.get("height_margin_m", d.height_margin_m), "settings.height_margin_m"),
        dem=None if dem is None else _from_disk_path(_path_text(dem, "settings.dem"), base_dir),
        refraction=_bool(s.get("refraction", LEGACY_SETTINGS["refraction"]), "settings.refraction"),
        dem_heights=_choice(s.get("dem_heights", d.dem_heights), "settings.dem_heights", DEM_HEIGHTS),
        dem_geoid=dem_geoid,
    )


def _nonnegative(value, where: str) -> float:
    v = _num(value, where)
    if v < 0:
        raise _fail(where, f"must not be negative (found {v!r})")
    return v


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


# --------------------------------------------------------------------------- text helpers


def _fmt(v: float | None) -> str:
    """Shortest text that reads back to the same float."""
    if v is None:
        return ""
    return repr(float(v))


_TRUE = ("1", "true", "yes", "y", "t")
_FALSE = ("0", "false", "no", "n", "f")


def _parse_bool(text: str, where: str) -> bool:
    t = text.strip().lower()
    if t in _TRUE:
        return True
    if t in _FALSE:
        return False
    raise ProjectFileError(f"{where}: {_cell(text)} is not a yes/no value (use 1/0 or true/false)")


def _parse_num(text: str, where: str) -> float:
    try:
        v = float(text.strip())
    except ValueError:
        raise ProjectFileError(
            f"{where}: {_cell(text)} is not a number (use '.' as the decimal mark)"
        ) from None
    if not math.isfinite(v):
        raise ProjectFileError(f"{where}: {_cell(text)} is not a finite number")
    return v


def _cell(text: str) -> str:
    """A cell as shown in a message: its repr, shortened when long."""
    r = repr(text)
    return r if len(r) <= 60 else f"{r[:40]}… ({len(text)} characters)"


def _read_text(path: str, what: str) -> str:
    """UTF-8 text of a point or table file (BOM accepted); ProjectFileError otherwise."""
    return fileio.read_text(path, what, ProjectFileError)


def _write_text(path: str, text: str, what: str) -> None:
    path = os.path.abspath(path)
    try:
        write_atomically(path, text.encode("utf-8"))
    except OSError as exc:
        raise ProjectFileError(f"{what} not written to {path}: {exc.strerror or exc}") from None


# --------------------------------------------------------------------------- QGIS Georeferencer .points

POINTS_HEADER = "mapX,mapY,sourceX,sourceY,enable,dX,dY,residual"


@dataclass
class PointsFile:
    """Contents of a Georeferencer `.points` file: GCPs (z unknown) and the map CRS (WKT or None)."""

    gcps: list[ControlPoint]
    crs: str | None


def read_georeferencer_points(path: str, id_prefix: str = "") -> PointsFile:
    """Read a QGIS Georeferencer `.points` file, with or without the `#CRS:` line.

    Each data row is mapX, mapY, sourceX, sourceY[, enable, dX, dY, residual] with
    sourceX = col and sourceY = −row (the raw scan as QGIS draws it). GCP ids are
    `id_prefix` + the row's ordinal (1, 2, …); z is None (the file has no heights);
    each GCP's crs is the file's CRS.
    """
    text = _read_text(path, "Georeferencer points file")
    crs = None
    gcps = []
    header_seen = False
    name = os.path.basename(path)
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            if line.startswith("#CRS:"):
                crs = line[len("#CRS:") :].strip() or None
            continue
        sep = "," if "," in line else "\t"
        parts = [p.strip() for p in line.split(sep)]
        if not header_seen and parts and parts[0].lower() == "mapx":
            header_seen = True
            continue
        where = f"{name} line {lineno}"
        if len(parts) < 4:
            raise ProjectFileError(
                f"{where}: expected mapX,mapY,sourceX,sourceY[,enable,...], found {len(parts)} value(s)"
            )
        x = _parse_num(parts[0], f"{where}, mapX")
        y = _parse_num(parts[1], f"{where}, mapY")
        source_x = _parse_num(parts[2], f"{where}, sourceX")
        source_y = _parse_num(parts[3], f"{where}, sourceY")
        enabled = _parse_bool(parts[4], f"{where}, enable") if len(parts) >= 5 and parts[4] else True
        gcps.append(
            ControlPoint(
                id=f"{id_prefix}{len(gcps) + 1}",
                col=source_x,
                row=-source_y + 0.0,  # + 0.0: no negative zero
                x=x,
                y=y,
                z=None,
                crs=crs,
                enabled=enabled,
            )
        )
    return PointsFile(gcps=gcps, crs=crs)


def _wkt_one_line(crs: str | None) -> str:
    """The CRS as one-line WKT (what QGIS writes after `#CRS:`); text PROJ cannot parse is kept as is."""
    if not crs:
        return ""
    try:
        import pyproj

        return pyproj.CRS.from_user_input(crs).to_wkt()
    except Exception:  # noqa: BLE001 - any CRS text PROJ does not know is written verbatim
        return " ".join(crs.split())


def _same_crs(a: str | None, b: str | None) -> bool:
    if a == b:
        return True
    if not a or not b:
        return False
    try:
        import pyproj

        return pyproj.CRS.from_user_input(a) == pyproj.CRS.from_user_input(b)
    except Exception:  # noqa: BLE001 - unparsable text: only equal if identical
        return False


def georeferencer_points_text(gcps, crs: str | None, residuals_px: dict | None = None) -> str:
    """Text of a `.points` file QGIS 3.22 reads: `#CRS: <WKT>`, the header, one row per GCP.

    `residuals_px` optionally maps GCP id → (dX, dY) pixel residuals for the dX, dY,
    residual columns (0 otherwise). Heights, ids and check flags are not in this format.
    """
    lines = [f"#CRS: {_wkt_one_line(crs)}", POINTS_HEADER]
    for g in gcps:
        dx, dy = (residuals_px or {}).get(g.id, (0.0, 0.0))
        lines.append(
            ",".join(
                [
                    _fmt(g.x),
                    _fmt(g.y),
                    _fmt(g.col),
                    _fmt(-g.row + 0.0),
                    "1" if g.enabled else "0",
                    _fmt(dx),
                    _fmt(dy),
                    _fmt(math.hypot(dx, dy)),
                ]
            )
        )
    return "\n".join(lines) + "\n"


def write_georeferencer_points(path: str, gcps, crs: str | None, residuals_px: dict | None = None) -> None:
    """Write GCPs (x, y in `crs`) as a QGIS Georeferencer `.points` file, atomically."""
    other = [g.id for g in gcps if g.crs is not None and not _same_crs(g.crs, crs)]
    if other:
        raise ProjectFileError(
            f"GCPs {', '.join(other)} are in another CRS than {crs!r}; "
            "a .points file has one map CRS — transform them first"
        )
    _write_text(path, georeferencer_points_text(gcps, crs, residuals_px), "Georeferencer points file")


# --------------------------------------------------------------------------- CSV


def _read_csv_rows(path: str, what: str, required: tuple, optional: tuple):
    """Yield (where, row dict) for each non-empty data row; header names are case-insensitive."""
    text = _read_text(path, what)
    name = os.path.basename(path)
    lines = text.splitlines()
    first = next((i for i, ln in enumerate(lines) if ln.strip() and not ln.lstrip().startswith("#")), None)
    if first is None:
        raise ProjectFileError(f"{name} is empty; expected a header line {','.join(required)}")
    header_line = lines[first]
    delimiter = max((",", ";", "\t"), key=header_line.count)
    rows = fileio.csv_rows("\n".join(lines[first:]), delimiter, name, first + 1, ProjectFileError)
    header = [h.strip().lower() for h in next(rows)[1]]
    missing = [c for c in required if c not in header]
    if missing:
        raise ProjectFileError(
            f"{name} line {first + 1}: the header lacks column(s) {', '.join(missing)}; "
            f"expected {','.join(required + optional)}"
        )
    index = {c: header.index(c) for c in required + optional if c in header}
    for lineno, cells in rows:
        if not any(c.strip() for c in cells) or cells[0].lstrip().startswith("#"):
            continue
        where = f"{name} line {lineno}"
        if len(cells) > len(header):
            raise ProjectFileError(
                f"{where}: has {len(cells)} values but the header has {len(header)} columns "
                f"(a decimal comma, or a missing header name?)"
            )
        row = {}
        for c, i in index.items():
            if i >= len(cells):
                if c in required:
                    raise ProjectFileError(f"{where}: has {len(cells)} value(s), column {c!r} is missing")
                continue
            row[c] = cells[i].strip()
        yield where, row


def _id_cell(row: dict, where: str, seen: set) -> str:
    ident = row["id"]
    if not ident:
        raise ProjectFileError(f"{where}: the id is empty")
    if ident in seen:
        raise ProjectFileError(f"{where}: id {ident!r} appears twice")
    seen.add(ident)
    return ident


GCP_CSV_COLUMNS = ("id", "col", "row", "x", "y", "z", "enabled", "check", "z_source", "crs")


def read_gcp_csv(path: str) -> list[ControlPoint]:
    """GCPs from CSV: header id,col,row,x,y[,z,enabled,check,z_source,crs] (pixel = GDAL col, row).

    Empty z → None; empty enabled/check → defaults (true/false). ',', ';' or tab
    delimited. Errors name the line number.
    """
    gcps, seen = [], set()
    for where, r in _read_csv_rows(path, "GCP file", GCP_CSV_COLUMNS[:5], GCP_CSV_COLUMNS[5:]):
        z_text = r.get("z", "")
        z_source = r.get("z_source") or "manual"
        try:
            _z_source(z_source, "z_source")
        except ProjectFileError as exc:
            raise ProjectFileError(f"{where}: {exc}") from None
        gcps.append(
            ControlPoint(
                id=_id_cell(r, where, seen),
                col=_parse_num(r["col"], f"{where}, col"),
                row=_parse_num(r["row"], f"{where}, row"),
                x=_parse_num(r["x"], f"{where}, x"),
                y=_parse_num(r["y"], f"{where}, y"),
                z=_parse_num(z_text, f"{where}, z") if z_text else None,
                crs=r.get("crs") or None,
                enabled=_parse_bool(r["enabled"], f"{where}, enabled") if r.get("enabled") else True,
                check=_parse_bool(r["check"], f"{where}, check") if r.get("check") else False,
                z_source=z_source,
            )
        )
    return gcps


def gcp_csv_text(gcps) -> str:
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(GCP_CSV_COLUMNS)
    for g in gcps:
        w.writerow(
            [
                g.id,
                _fmt(g.col),
                _fmt(g.row),
                _fmt(g.x),
                _fmt(g.y),
                _fmt(g.z),
                int(g.enabled),
                int(g.check),
                g.z_source,
                g.crs or "",
            ]
        )
    return out.getvalue()


def write_gcp_csv(path: str, gcps) -> None:
    """Write GCPs as CSV (the columns `read_gcp_csv` reads), atomically."""
    _write_text(path, gcp_csv_text(gcps), "GCP file")


def read_fiducial_csv(path: str) -> list[FiducialMeasurement]:
    """Fiducial measurements from CSV: header id,col,row[,enabled] (GDAL pixel coordinates)."""
    out, seen = [], set()
    for where, r in _read_csv_rows(path, "fiducial file", ("id", "col", "row"), ("enabled",)):
        out.append(
            FiducialMeasurement(
                id=_id_cell(r, where, seen),
                col=_parse_num(r["col"], f"{where}, col"),
                row=_parse_num(r["row"], f"{where}, row"),
                enabled=_parse_bool(r["enabled"], f"{where}, enabled") if r.get("enabled") else True,
            )
        )
    return out


def write_fiducial_csv(path: str, fiducials) -> None:
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(("id", "col", "row", "enabled"))
    for f in fiducials:
        w.writerow([f.id, _fmt(f.col), _fmt(f.row), int(f.enabled)])
    _write_text(path, out.getvalue(), "fiducial file")


def read_fiducial_calibration_csv(path: str) -> dict[str, tuple[float, float]]:
    """Calibrated fiducial coordinates from CSV: header id,xi_mm,eta_mm (calibration report)."""
    out: dict[str, tuple[float, float]] = {}
    seen: set = set()
    for where, r in _read_csv_rows(path, "fiducial calibration file", ("id", "xi_mm", "eta_mm"), ()):
        ident = _id_cell(r, where, seen)
        out[ident] = (_parse_num(r["xi_mm"], f"{where}, xi_mm"), _parse_num(r["eta_mm"], f"{where}, eta_mm"))
    return out


def read_distortion_csv(path: str) -> tuple[list[float], list[float]]:
    """A radial-distortion table from CSV: header r_mm,delta_r_um → (r_mm, delta_r_um) lists."""
    r_mm, dr_um = [], []
    for where, r in _read_csv_rows(path, "distortion table", ("r_mm", "delta_r_um"), ()):
        r_mm.append(_parse_num(r["r_mm"], f"{where}, r_mm"))
        dr_um.append(_parse_num(r["delta_r_um"], f"{where}, delta_r_um"))
    if not r_mm:
        raise ProjectFileError(f"{os.path.basename(path)} has no rows; expected r_mm,delta_r_um values")
    return r_mm, dr_um
