"""The Fiducials dock's shared pieces: table columns, colours, the camera library folder, camera
files, pasted tables and the distortion curve widget (moved from fiducials_dock.py)."""

from __future__ import annotations

import dataclasses
import math
import os

from qgis.core import QgsApplication
from qgis.PyQt.QtCore import QCoreApplication, QPointF, Qt
from qgis.PyQt.QtGui import QColor, QPainter, QPen
from qgis.PyQt.QtWidgets import (
    QWidget,
)

from .dock_base import parse_number as _number


def tr(text: str) -> str:
    return QCoreApplication.translate("FiducialsDock", text)


PLACED = QColor(255, 60, 60)
PREDICTED = QColor(255, 200, 0)
COL_ID, COL_XI, COL_ETA, COL_COL, COL_ROW, COL_VXI, COL_VETA, COL_VPX = range(8)
MODELS = ("affine", "similarity", "projective")
OVERVIEW_MIN_SIZE_PX = 4096  # smaller scans draw fast enough without overviews


def camera_library_dir() -> str:
    """Cameras saved by the user: `<QGIS profile>/rpc_ortho/cameras/*.json`
    (`RPC_ORTHO_CAMERA_LIBRARY` overrides the folder, e.g. for tests)."""
    override = os.environ.get("RPC_ORTHO_CAMERA_LIBRARY")
    if override:
        return override
    return os.path.join(QgsApplication.qgisSettingsDirPath(), "rpc_ortho", "cameras")


FILM_LIMIT_MM = 150.0
"""Largest |ξ|, |η| (mm) accepted for a calibrated fiducial. Aerial frame cameras expose
23 × 23 cm on 24 cm roll film, so every mark lies within ±120 mm of the film centre; 150 mm
leaves a margin and still refuses pixel positions (hundreds to thousands) taken for mm."""


class CameraFileError(ValueError):
    """A camera file or pasted table the dock cannot use; the message says why (translated)."""


def check_film_mm(xi: float, eta: float, what: str) -> None:
    """CameraFileError when (ξ, η) lies outside ±FILM_LIMIT_MM: not a film position in mm."""
    if abs(xi) > FILM_LIMIT_MM or abs(eta) > FILM_LIMIT_MM:
        raise CameraFileError(
            tr(
                "{what}: ξ = {xi:g} mm, η = {eta:g} mm lies outside the film (|ξ|, |η| ≤ {limit:g} mm). "
                "Pixel positions (col, row) are not calibrated coordinates."
            ).format(what=what, xi=xi, eta=eta, limit=FILM_LIMIT_MM)
        )


DIGITAL_KEYS = (
    "pixel_size_um",
    "sensor_size_mm",
    "principal_point_px",
    "lens",
)  # the camera state's version-2 fields


def camera_state_from_json(doc) -> dict:
    """The dock's camera state from a parsed camera file, read by the same rules as the CAMERA
    file of Generate RPC VRT (``core.project.document.camera_from_json_dict``): the dock's camera library
    (``distortion_table`` [[r_mm, Δr_µm], …], ``distortion_sign`` ±1), the algorithm's camera
    JSON (``distortion_table`` {``r_mm``, ``delta_r_um``, ``sign``: "measured_minus_ideal…" = +1
    or "ideal_minus_measured…" = −1}), or an orientation project (``*.rpcortho.json``: its
    ``camera`` with ``distortion`` {``r_mm``, ``delta_r_um``, ``sign``}).

    Lengths in mm, Δr in µm; fiducials must lie within ±FILM_LIMIT_MM. Raises CameraFileError
    with a message naming the field for anything else."""
    from ..core import OrientationError
    from ..core import project as cp

    if (
        isinstance(doc, dict)
        and doc.get("format") == "rpc_ortho.project"
        and isinstance(doc.get("camera"), dict)
    ):
        doc = doc["camera"]  # an orientation project: its camera
    try:
        cam = cp.camera_from_json_dict(doc)
    except OrientationError as e:
        raise CameraFileError(str(e)) from None
    for k, (xi, eta) in cam.fiducials_mm.items():
        check_film_mm(xi, eta, tr("Mark {id}").format(id=k))
    dist = cam.distortion
    return {
        "pixel_size_um": cam.pixel_size_um,
        "sensor_size_mm": None if cam.sensor_size_mm is None else list(cam.sensor_size_mm),
        "principal_point_px": None if cam.principal_point_px is None else list(cam.principal_point_px),
        "lens": None if cam.lens is None else dataclasses.asdict(cam.lens),
        "name": cam.name,
        "focal_mm": float(cam.focal_mm),
        "principal_point_mm": [float(v) for v in cam.principal_point_mm],
        "symmetry_point_mm": [float(v) for v in (cam.symmetry_point_mm or cam.principal_point_mm)],
        "fiducials_mm": {k: [float(v[0]), float(v[1])] for k, v in cam.fiducials_mm.items()},
        "distortion_table": []
        if dist is None
        else [[float(r), float(d)] for r, d in zip(dist.r_mm, dist.delta_r_um)],
        "distortion_sign": 1 if dist is None else int(dist.sign),
        "fiducial_mark": doc.get("fiducial_mark") if isinstance(doc, dict) else None,
    }


def parse_table_text(text: str) -> list[list[str]]:
    """Rows of cells from spreadsheet text (tabs, semicolons or commas between cells)."""
    rows = []
    for line in text.splitlines():
        line = line.strip()
        if not line:
            continue
        for sep in ("\t", ";", ","):
            if sep in line:
                cells = [c.strip() for c in line.split(sep)]
                break
        else:
            cells = line.split()
        rows.append(cells)
    return rows


MARK_COLUMNS = {
    "id": ("id", "mark", "marks", "fiducial", "fid", "name", "no", "nr", "point"),
    "xi": ("xi", "ξ", "ximm", "ξmm", "xmm", "x"),
    "eta": ("eta", "η", "etamm", "ηmm", "ymm", "y"),
    "col": ("col", "column", "colpx", "xpx", "sample"),
    "row": ("row", "rowpx", "ypx", "line"),
}
"""Header names of a pasted marks table (compared in lower case without spaces, brackets or
underscores: "ξ (mm)", "x_mm", "Row [px]" all match); x, y without unit are film mm."""


def _column_key(cell: str) -> str:
    norm = "".join(c for c in cell.lower() if c.isalnum())
    for key, names in MARK_COLUMNS.items():
        if norm in names:
            return key
    return ""


def fields_named(text: str) -> bool:
    """True when the first row of `text` is a header naming a column of MARK_COLUMNS."""
    rows = parse_table_text(text)
    return (
        bool(rows) and any(_column_key(c) for c in rows[0]) and all(_number(c) is None for c in rows[0][1:])
    )


def parse_marks_table(rows: list[list[str]]) -> tuple[list[tuple[str, dict]], set]:
    """(mark id, {"xi", "eta" (mm) and/or "col", "row" (px)}) per row of a pasted table, and
    the set of fields given ({"xi"}, {"col"} or both). A first row without numbers after its
    first cell is a header (:data:`MARK_COLUMNS`); else the rows are "mark, ξ, η" or "ξ, η".
    CameraFileError for a header naming no known column, ξ without η (col without row), or a
    cell that is not a number."""
    if not rows:
        return [], set()
    head = rows[0]
    if len(head) >= 2 and all(_number(c) is None for c in head[1:]):
        keys = [_column_key(c) for c in head]
        where = {k: i for i, k in reversed(list(enumerate(keys))) if k}
        if not ({"xi", "eta"} <= set(where) or {"col", "row"} <= set(where)):
            if ("xi" in where) != ("eta" in where) or ("col" in where) != ("row" in where):
                raise CameraFileError(tr("The header names ξ without η (or col without row): give both."))
            raise CameraFileError(
                tr(
                    "The header {header!r} names no column the marks table knows: use id, ξ (xi, x_mm), "
                    "η (eta, y_mm) and/or col, row (px)."
                ).format(header=",".join(head))
            )
        fields = {k for k in ("xi", "col") if k in where and ("eta" if k == "xi" else "row") in where}
        out = []
        for n, cells in enumerate(rows[1:], start=2):
            values = {}
            for k in ("xi", "eta", "col", "row"):
                if k not in where or ("xi" if k in ("xi", "eta") else "col") not in fields:
                    continue
                cell = cells[where[k]] if where[k] < len(cells) else ""
                v = _number(cell)
                if v is None or not math.isfinite(v):
                    raise CameraFileError(
                        tr("Line {line}: {column} = {value!r} is not a number.").format(
                            line=n, column=head[where[k]], value=cell
                        )
                    )
                values[k] = v
            fid = cells[where["id"]].strip() if "id" in where and where["id"] < len(cells) else ""
            out.append((fid or str(len(out) + 1), values))
        return out, fields
    out = []
    for cells in rows:
        nums = [_number(c) for c in cells]
        if len(cells) >= 3 and nums[1] is not None and nums[2] is not None:
            out.append((cells[0], {"xi": nums[1], "eta": nums[2]}))
        elif len(cells) == 2 and nums[0] is not None and nums[1] is not None:
            out.append((str(len(out) + 1), {"xi": nums[0], "eta": nums[1]}))
    for _fid, v in out:
        for k in ("xi", "eta"):
            if not math.isfinite(v[k]):
                raise CameraFileError(
                    tr("{what} must be a finite number, not {value!r}.").format(what=k, value=v[k])
                )
    return out, {"xi"} if out else set()


def scan_entries(entries: list[tuple[str, str]]) -> list[tuple[str, str]]:
    """(text, source) of the Scan combo: a layer's name, and where two entries would read the
    same (two "scan.tif" from different folders), the name followed by its folder ("scan.tif —
    1962/"); the full path is each entry's tooltip."""
    counts: dict[str, int] = {}
    for name, _src in entries:
        counts[name] = counts.get(name, 0) + 1
    out = []
    for name, src in entries:
        if counts[name] > 1:
            name = f"{name} — {os.path.basename(os.path.dirname(os.path.abspath(src)))}/"
        out.append((name, src))
    return out


class DistortionCurve(QWidget):
    """The radial distortion table (dots) and the fitted polynomial Δr(r) (line)."""

    def __init__(self, parent=None) -> None:
        super().__init__(parent)
        self.table: list[tuple[float, float]] = []
        self.curve = None  # callable r_mm -> delta_r_um (with the table's sign applied)
        self.setMinimumHeight(110)

    def set_data(self, table, curve) -> None:
        self.table = [(float(r), float(d)) for r, d in table]
        self.curve = curve
        self.update()

    def paintEvent(self, _event) -> None:
        p = QPainter(self)
        p.setRenderHint(QPainter.Antialiasing)
        p.fillRect(self.rect(), QColor(255, 255, 255))
        w, h = self.width(), self.height()
        m = 28
        p.setPen(QPen(QColor(120, 120, 120), 1))
        p.drawRect(m, 6, w - m - 6, h - m)
        p.drawText(4, h - 6, tr("r (mm) →  Δr (µm) ↑"))
        if not self.table:
            p.drawText(m + 6, 24, tr("No distortion table"))
            p.end()
            return
        rs = [t[0] for t in self.table]
        rmax = max(rs) or 1.0
        samples = []
        if self.curve is not None:
            samples = [(rmax * i / 80.0, float(self.curve(rmax * i / 80.0))) for i in range(81)]
        ds = [t[1] for t in self.table] + [s[1] for s in samples]
        dmin, dmax = min(ds + [0.0]), max(ds + [0.0])
        span = (dmax - dmin) or 1.0

        def to_px(r, d):
            return QPointF(m + (w - m - 8) * r / rmax, 6 + (h - m) * (1 - (d - dmin) / span))

        p.setPen(QPen(QColor(200, 200, 200), 1, Qt.DashLine))
        p.drawLine(to_px(0, 0), to_px(rmax, 0))
        p.drawText(2, 16, f"{dmax:.1f}")
        p.drawText(2, h - m + 4, f"{dmin:.1f}")
        if samples:
            p.setPen(QPen(QColor(30, 90, 200), 2))
            for a, b in zip(samples[:-1], samples[1:]):
                p.drawLine(to_px(*a), to_px(*b))
        p.setPen(QPen(QColor(200, 30, 30), 1))
        p.setBrush(QColor(200, 30, 30))
        for r, d in self.table:
            p.drawEllipse(to_px(r, d), 3, 3)
        p.end()
