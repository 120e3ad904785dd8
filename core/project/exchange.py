"""The project's exchange formats: QGIS Georeferencer `.points` files (sourceX = col,
sourceY = −row), CSV files of GCPs, fiducial measurements, calibrated fiducial coordinates and
distortion tables, and camera calibration JSON files (the Fiducials dock's camera library).

Readers validate like `load` (ProjectFileError naming the file, line and column); writers are
atomic (core.files.write_atomically).
"""

from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import dataclass

from ..errors import ProjectFileError
from ..files import textfiles as fileio
from ..files.tempfiles import write_atomically
from . import frame_records
from .fields import (
    _fail,
    _keys,
    _kind,
    _obj,
    _pair,
)
from .model import CameraCalibration, ControlPoint, FiducialMeasurement
from .validation import _camera_from_dict, _z_source

# --------------------------------------------------------------------------- camera JSON

CAMERA_JSON_FIELDS = (
    "name",
    "focal_mm",
    "principal_point_mm",
    "symmetry_point_mm",
    "fiducials_mm",
    "distortion",
    "distortion_table",
    "distortion_sign",
    "fiducial_mark",
    "fiducial_marks",
) + frame_records.CAMERA_FIELDS
FIDUCIAL_EXTENSION = "rpc_ortho_fiducials"
"""A project's extension for the fiducial search: ``{"mark": <camera fiducial_mark>,
"detection": <the last automatic detection: per mark score, flag, suggested position>}``."""


def fiducial_mark_from_json(doc):
    """The `MarkSpec` of a camera file's ``fiducial_mark`` (None when absent); ProjectFileError
    naming the field."""
    from ..errors import InputError
    from ..frame.fiducials.marks import MarkSpec

    value = doc.get("fiducial_mark") if isinstance(doc, dict) else None
    if value is None:
        return None
    try:
        return MarkSpec.from_dict(value)
    except InputError as exc:
        raise _fail("camera.fiducial_mark", str(exc)) from None


def fiducial_marks_from_json(doc):
    """The camera's marks for the detection: its ``fiducial_mark`` for every calibrated mark,
    with ``fiducial_marks`` {id: mark} overriding it for some (cameras with several kinds, e.g.
    dots in the corners, circle-dots on the sides) — a MarkSpec when all are alike, else a dict
    id → MarkSpec; None without ``fiducial_mark``. ProjectFileError naming the field."""
    from ..errors import InputError
    from ..frame.fiducials.marks import MarkSpec

    default = fiducial_mark_from_json(doc)
    per_mark = doc.get("fiducial_marks") if isinstance(doc, dict) else None
    if per_mark is None:
        return default
    _obj(per_mark, "camera.fiducial_marks")
    fids = list(doc.get("fiducials_mm") or {})
    out = {}
    for k, v in per_mark.items():
        if k not in fids:
            raise _fail(
                "camera.fiducial_marks", f"names {k!r}, which is not a fiducial of camera.fiducials_mm"
            )
        try:
            out[k] = MarkSpec.from_dict(v)
        except InputError as exc:
            raise _fail(f"camera.fiducial_marks.{k}", str(exc)) from None
    if default is None:
        raise _fail("camera.fiducial_marks", "needs fiducial_mark for the other marks")
    return {k: out.get(k, default) for k in fids}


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
    fiducial_marks_from_json(doc)  # validated here; read by fiducial_marks_from_json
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
