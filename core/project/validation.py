"""Validation of a project document: the JSON of a project file → a `Project`, every field checked.

`project_from_dict` raises `ProjectFileError` naming the field ("gcps[3].x is not a number");
the typed readers it uses are in fields.py, the version-2 records in frame_records.py.
"""

from __future__ import annotations

from ..errors import InputError, ProjectFileError
from ..files import textfiles as fileio
from . import frame_records
from .fields import (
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
)
from .model import (
    DEM_HEIGHTS,
    FORMAT_NAME,
    FORMAT_VERSION,
    FRAMES,
    HEIGHT_MODES,
    INTERIOR_MODELS,
    LEGACY_SETTINGS,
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
)


def _z_source(value, where: str) -> str:
    value = _text(value, where)
    if value in Z_SOURCES_FIXED:
        return value
    if value.startswith(Z_SOURCE_DEM_PREFIX) and value[len(Z_SOURCE_DEM_PREFIX) :].strip():
        return value
    raise _fail(where, f"must be 'manual', 'gcp file' or 'dem:<layer or path>' (found {value!r})")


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

    fiducials = _fiducials_from(doc, camera)
    gcps = _gcps_from(doc)
    object_crs = _text(doc["object_crs"], "object_crs")

    settings = Settings(**LEGACY_SETTINGS)
    if doc.get("settings") is not None:
        settings = _settings_from_dict(_obj(doc["settings"], "settings"), base_dir)

    extensions = _extensions_from(doc)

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


def _fiducials_from(doc: dict, camera: CameraCalibration) -> list[FiducialMeasurement]:
    """``fiducials``: each mark measured once, and a mark of the camera."""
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
    return fiducials


def _gcps_from(doc: dict) -> list[ControlPoint]:
    """``gcps``: each id once."""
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
    return gcps


def _extensions_from(doc: dict) -> dict:
    """``extensions``: kept verbatim, finite numbers only; the docks' own one checked."""
    extensions = doc.get("extensions", {})
    if extensions is None:
        extensions = {}
    _obj(extensions, "extensions")
    bad = fileio.find_non_finite(extensions, "extensions")
    if bad:
        raise _fail(bad, "must be a finite number")
    if extensions.get(UI_EXTENSION) is not None:
        _check_ui_extension(extensions[UI_EXTENSION], f"extensions.{UI_EXTENSION}")
    return extensions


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
