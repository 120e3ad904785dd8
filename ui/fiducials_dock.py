"""Fiducials dock: pick the fiducial marks on the raw scan, with the camera panel.

The embedded canvas shows the scan in pixel coordinates (x = col, y = −row). The
selected mark is placed by a click; a mark is moved by dragging it. From two placed
marks the others are predicted (similarity) and the canvas zooms there; from three
on, the interior orientation is fitted live through `core.frame.interior` and its residuals
(µm, px) and RMS are shown. Every change is an undoable command and autosaves the
project beside the scan.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import shutil

from qgis.core import QgsApplication, QgsProject, QgsRasterLayer
from qgis.PyQt import uic
from qgis.PyQt.QtCore import QCoreApplication, QFileSystemWatcher, QPointF, Qt
from qgis.PyQt.QtGui import QColor, QKeySequence, QPainter, QPen
from qgis.PyQt.QtWidgets import (
    QApplication,
    QDockWidget,
    QFileDialog,
    QInputDialog,
    QMessageBox,
    QTableWidgetItem,
    QWidget,
)

from .commands import PlaceFiducialCommand, SessionStateCommand
from .dock_base import ScanDockMixin, disconnect_quietly, natural_key, nearest_id, sigma0_text
from .dock_base import fmt_number as _fmt
from .dock_base import parse_number as _number
from .fiducials_dock_marks import MarkSearchMixin
from .frame_tab import FrameTab
from .scan_canvas import RESIDUAL_COLOR, map_to_pixel, residual_exaggeration, scan_layer, xy_to_pixel
from .tasks import BuildOverviewsTask, has_overviews

FORM_CLASS, _ = uic.loadUiType(os.path.join(os.path.dirname(__file__), "fiducials_dock.ui"))

PLACED = QColor(255, 60, 60)
PREDICTED = QColor(255, 200, 0)
COL_ID, COL_XI, COL_ETA, COL_COL, COL_ROW, COL_VXI, COL_VETA, COL_VPX = range(8)
MODELS = ("affine", "similarity", "projective")
OVERVIEW_MIN_SIZE_PX = 4096  # smaller scans draw fast enough without overviews


def tr(text: str) -> str:
    return QCoreApplication.translate("FiducialsDock", text)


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


class FiducialsDock(MarkSearchMixin, ScanDockMixin, QDockWidget, FORM_CLASS):
    """Dock widget to measure fiducial marks and edit the camera calibration."""

    def __init__(self, session, undo_stack, iface=None, parent=None) -> None:
        super().__init__(parent)
        self.setupUi(self)
        self.setObjectName("RpcOrthoFiducialsDock")
        self.session = session
        self.undo_stack = undo_stack
        self.iface = iface
        self._updating = False
        self._task = None
        self._scan_layer = None

        self._setup_scan_canvas(self._hit_mark, self._on_pick, self._on_moved)
        self.detectLayout.insertWidget(0, self.placeCheck)  # with Snap and Detect (the bar is full)
        self.rotationLabel.hide()  # its text ends the RMS line
        self.fiducialTable.verticalHeader().hide()
        self.curve = DistortionCurve(self.curveHost)
        self.curveLayout.addWidget(self.curve)
        self.overviewProgress.hide()
        self._setup_mark_search()
        # the message line keeps its height whether empty, showing text or progress: the canvas
        # below never jumps under the cursor
        self.overviewLabel.setMinimumHeight(self.overviewProgress.sizeHint().height())
        self.fiducialTable.horizontalHeader().setStretchLastSection(True)
        self.distortionTable.horizontalHeader().setStretchLastSection(True)

        self.browseButton.clicked.connect(self.browse_scan)
        self._marks_sizes = None
        self.tabs.currentChanged.connect(self._on_tab)
        self.scanCombo.activated.connect(self._on_scan_combo)
        self.modelCombo.currentIndexChanged.connect(self._on_model)
        self.addMarkButton.clicked.connect(self.add_mark)
        self.removeMarkButton.clicked.connect(self.remove_mark)
        self.pasteButton.clicked.connect(self.paste_marks)
        self.unplaceButton.clicked.connect(self.unplace_mark)
        self.nextButton.clicked.connect(self.go_to_next)
        self.fullButton.clicked.connect(self.canvas.zoomToFullExtent)
        self.turnIdsButton.clicked.connect(lambda: self.relabel_marks(turn=True))
        self.mirrorIdsButton.clicked.connect(lambda: self.relabel_marks(turn=False))
        self.fiducialTable.itemChanged.connect(self._on_mark_item)
        self.fiducialTable.itemSelectionChanged.connect(self._draw)
        for spin in (self.focalSpin, self.ppXSpin, self.ppYSpin, self.psXSpin, self.psYSpin):
            spin.editingFinished.connect(self._on_camera_field)
        self.cameraNameEdit.editingFinished.connect(self._on_camera_field)
        self.signCombo.currentIndexChanged.connect(self._on_camera_field)
        self.distortionTable.itemChanged.connect(self._on_distortion_item)
        self.addDistButton.clicked.connect(self.add_distortion_row)
        self.removeDistButton.clicked.connect(self.remove_distortion_row)
        self.pasteDistButton.clicked.connect(self.paste_distortion)
        self.loadCameraButton.clicked.connect(self.load_camera)
        self.saveCameraButton.clicked.connect(self.save_camera)
        self.deleteCameraButton.clicked.connect(self.delete_camera)
        self.frame_tab = FrameTab(self)
        self._setup_undo(
            (
                (QKeySequence.Paste, self._paste_focused),
                (QKeySequence(Qt.Key_N), self.go_to_next),
                (QKeySequence(Qt.Key_Delete), self.unplace_mark),
            )
        )
        self.session.changed.connect(self.refresh)
        self.session.scan_changed.connect(self._on_scan_changed)
        QgsProject.instance().layersAdded.connect(self._on_layers_changed)
        QgsProject.instance().layersRemoved.connect(self._on_layers_changed)
        self.session.saved.connect(self._on_saved)
        self._setup_status()
        self.session.save_failed.connect(self._on_save_failed)
        self._library_watcher = QFileSystemWatcher(self)
        self._library_watcher.directoryChanged.connect(self.refresh_library)
        self.libraryCombo.currentIndexChanged.connect(self._library_tooltip)
        self.refresh_scan_list()
        self.refresh_library()
        self.refresh()

    def _on_tab(self, _index: int) -> None:
        """The Camera tabs are data entry: while one is shown the scan canvas is hidden and the tab
        gets the dock's whole height (no scrolling on a 768 px screen); back on Marks, the canvas
        is shown again at the height it had."""
        on_camera = self.tabs.currentWidget() is not self.marksTab  # Camera, Digital / known EO
        if on_camera and self.canvasHost.isVisibleTo(self):
            self._marks_sizes = self.splitter.sizes()
        self.canvasHost.setVisible(not on_camera)
        if not on_camera and self._marks_sizes is not None:
            self.splitter.setSizes(self._marks_sizes)
            self._marks_sizes = None

    # --- scan --------------------------------------------------------------------
    def refresh_scan_list(self) -> None:
        current = self.session.scan_path
        self.scanCombo.blockSignals(True)
        self.scanCombo.clear()
        self.scanCombo.addItem(tr("(choose a raster layer or open a file)"), "")
        entries = [
            (layer.name(), layer.source())
            for layer in QgsProject.instance().mapLayers().values()
            if isinstance(layer, QgsRasterLayer) and layer.providerType() == "gdal"
        ]
        if current and current not in {src for _n, src in entries}:
            entries.append((os.path.basename(current), current))
        for text, source in scan_entries(entries):
            self.scanCombo.addItem(text, source)
            self.scanCombo.setItemData(self.scanCombo.count() - 1, source, Qt.ToolTipRole)
        if current:
            self.scanCombo.setCurrentIndex(max(self.scanCombo.findData(current), 0))
        self.scanCombo.blockSignals(False)

    def _on_layers_changed(self, *_args) -> None:
        self.refresh_scan_list()

    def _on_scan_combo(self, index: int) -> None:
        path = self.scanCombo.itemData(index)
        if path and path != self.session.scan_path:
            self.open_scan(path)

    def browse_scan(self) -> None:
        path, _ = QFileDialog.getOpenFileName(
            self, tr("Open a raw scan"), "", tr("Rasters (*.tif *.tiff *.jpg *.png *.vrt);;All files (*)")
        )
        if path:
            self.open_scan(path)

    def open_scan(self, path: str) -> bool:
        """Show the scan, start overviews if it has none, restore its project. False on failure."""
        layer = scan_layer(path)  # in pixel space, whatever georeference the scan carries
        if not layer.isValid():
            self._message(tr("The file cannot be opened as a raster: {path}").format(path=path), error=True)
            return False
        self._scan_layer = layer
        self.session.scan_layer = layer
        crs = QgsProject.instance().crs().authid() if QgsProject.instance().crs().isValid() else ""
        self.undo_stack.clear()
        try:
            restored = self.session.open_scan(path, layer.width(), layer.height(), default_crs=crs)
        except Exception as e:  # a damaged project file: say so, never overwrite it
            self._message(
                tr("The project file beside the scan cannot be read and was left untouched: {error}").format(
                    error=e
                ),
                error=True,
            )
            self.saveLabel.setText(tr("Autosave off: move or repair the damaged project file."))
            restored = False
        if restored:
            self._message(
                tr("Restored {n} fiducials and {m} GCPs from {file}").format(
                    n=len(self.session.fiducials),
                    m=len(self.session.gcps),
                    file=os.path.basename(self.session.project_path),
                )
            )
        if max(layer.width(), layer.height()) > OVERVIEW_MIN_SIZE_PX and not has_overviews(path):
            self.build_overviews(path)
        self.refresh_scan_list()
        return True

    def build_overviews(self, path: str) -> None:
        task = BuildOverviewsTask(path)
        self._task = task
        self.overviewLabel.setText(tr("Building overviews (the scan stays usable meanwhile)…"))
        self.overviewProgress.setValue(0)
        self.overviewProgress.show()
        task.progressChanged.connect(self._on_overview_progress)
        task.finished_ok.connect(self._on_overviews_built)
        task.failed.connect(self._on_overviews_failed)
        QgsApplication.taskManager().addTask(task)

    def _on_overview_progress(self, value: float) -> None:
        self.overviewProgress.setValue(int(value))

    def _on_overviews_built(self, path: str) -> None:
        self._task = None
        self.overviewProgress.hide()
        self.overviewLabel.setText(tr("Overviews built."))
        if self._scan_layer is not None and self.session.scan_path == os.path.abspath(path):
            self._scan_layer.dataProvider().reloadData()
            self._scan_layer.triggerRepaint()

    def _on_overviews_failed(self, message: str) -> None:
        self._task = None
        self.overviewProgress.hide()
        self.overviewLabel.setText(tr("Overviews not built: {error}").format(error=message))

    def _on_scan_changed(self) -> None:
        layer = getattr(self.session, "scan_layer", None)
        self.canvas.set_scan(layer)
        self.refresh_scan_list()

    # --- marks --------------------------------------------------------------------
    def mark_ids(self) -> list[str]:
        """Every mark id (calibrated or measured), in natural order ("2" before "10"), whatever
        order the camera file, a paste or Turn ids left them in."""
        ids = set(self.session.camera.get("fiducials_mm", {})) | set(self.session.fiducials)
        return sorted(ids, key=natural_key)

    def selected_mark(self) -> str:
        rows = (
            self.fiducialTable.selectionModel().selectedRows() if self.fiducialTable.selectionModel() else []
        )
        if not rows:
            return ""
        item = self.fiducialTable.item(rows[0].row(), COL_ID)
        return item.text() if item else ""

    def selected_pixel(self):
        fid = self.selected_mark()
        if not fid:
            return None
        if fid in self.session.fiducials:
            return tuple(self.session.fiducials[fid])
        return self.session.predict_fiducials().get(fid)

    def select_mark(self, fid: str) -> None:
        ids = self.mark_ids()
        if fid in ids:
            self.fiducialTable.selectRow(ids.index(fid))

    def place_mark(self, fid: str, col: float, row: float) -> None:
        """Undoable: put mark `fid` at pixel (col, row); then select the next unplaced mark."""
        self.undo_stack.push(PlaceFiducialCommand(self.session, fid, (col, row)))
        nxt = self.next_unplaced()
        if nxt:
            self.select_mark(nxt)
            predicted = self.session.predict_fiducials()
            if nxt in predicted:
                self.canvas.zoom_to_pixel(*predicted[nxt], half_width_px=self._zoom_half_width())
        self._draw()

    def _zoom_half_width(self) -> float:
        return max(100.0, 0.04 * max(self.session.width, self.session.height))

    def next_unplaced(self) -> str:
        ids = self.mark_ids()
        cur = self.selected_mark()
        start = ids.index(cur) + 1 if cur in ids else 0
        for k in ids[start:] + ids[:start]:
            if k not in self.session.fiducials:
                return k
        return ""

    def go_to_next(self) -> None:
        nxt = self.next_unplaced()
        if not nxt:
            return
        self.select_mark(nxt)
        predicted = self.session.predict_fiducials()
        if nxt in predicted:
            self.canvas.zoom_to_pixel(*predicted[nxt], half_width_px=self._zoom_half_width())

    def _on_pick(self, x: float, y: float) -> None:
        if not self.placeCheck.isChecked() or self.session.scan_path is None:
            return
        fid = self.selected_mark() or self.next_unplaced()
        if not fid:
            self._message(tr("Add a mark to the table first (its calibrated ξ, η in mm)."))
            return
        col, row = xy_to_pixel(x, y)
        if self._inside_scan(col, row):
            self.place_mark(fid, *self.snap_position(col, row))
            self.show_snap_message()

    def _on_moved(self, fid: str, x: float, y: float) -> None:
        col, row = xy_to_pixel(x, y)
        if not self._inside_scan(col, row):
            self._draw()
            return
        self.undo_stack.push(PlaceFiducialCommand(self.session, fid, (col, row)))

    def _hit_mark(self, point, tolerance: float) -> str:
        col, row = map_to_pixel(point)
        return nearest_id(((k, c, r) for k, (c, r) in self.session.fiducials.items()), col, row, tolerance)

    def relabel_marks(self, turn: bool = True) -> bool:
        """Re-identify the measured marks (positions unchanged): each gets the id of the
        calibrated mark nearest to its own calibrated position turned 90° clockwise
        ((ξ, η) → (η, −ξ)) or mirrored ((ξ, η) → (−ξ, η)). False if the layout has no
        such symmetry (a mark with no counterpart within 5 mm)."""
        cal = self.session.camera.get("fiducials_mm", {})
        mapping = {}
        for k in self.session.fiducials:
            if k not in cal:
                return False
            xi, eta = cal[k]
            tx, ty = (eta, -xi) if turn else (-xi, eta)
            best = min(cal, key=lambda j: math.hypot(cal[j][0] - tx, cal[j][1] - ty))
            if math.hypot(cal[best][0] - tx, cal[best][1] - ty) > 5.0:
                self._message(tr("The fiducial layout is not symmetric: set the ids by hand."), error=True)
                return False
            mapping[k] = best
        if len(set(mapping.values())) != len(mapping):
            return False

        def mutate(s):
            s["fiducials"] = {mapping[k]: v for k, v in s["fiducials"].items()}

        self._camera_edit(tr("Turn mark ids") if turn else tr("Mirror mark ids"), mutate)
        return True

    def unplace_mark(self) -> None:
        fid = self.selected_mark()
        if fid and fid in self.session.fiducials:
            self.undo_stack.push(PlaceFiducialCommand(self.session, fid, None))

    def _camera_edit(self, text: str, mutate) -> None:
        before = self.session.state()
        after = self.session.state()
        mutate(after)
        if after != before:
            self.undo_stack.push(SessionStateCommand(self.session, text, before, after))

    def add_mark(self) -> None:
        fids = self.session.camera.get("fiducials_mm", {})
        n = len(fids) + 1
        while str(n) in fids:
            n += 1
        fid, ok = QInputDialog.getText(self, tr("Add mark"), tr("Mark id:"), text=str(n))
        if ok and fid.strip():
            self.add_mark_with(fid.strip(), 0.0, 0.0)

    def add_mark_with(self, fid: str, xi_mm: float, eta_mm: float) -> None:
        def mutate(s):
            s["camera"].setdefault("fiducials_mm", {})[fid] = [float(xi_mm), float(eta_mm)]

        self._camera_edit(tr("Add mark"), mutate)

    def remove_mark(self) -> None:
        fid = self.selected_mark()
        if not fid:
            return

        def mutate(s):
            s["camera"].get("fiducials_mm", {}).pop(fid, None)
            s["fiducials"].pop(fid, None)

        self._camera_edit(tr("Remove mark"), mutate)

    def paste_marks(self, text: str | None = None) -> int:
        """Paste marks from a spreadsheet or CSV; returns the number of marks pasted (0: refused).

        With a header row the columns are taken by name (:data:`MARK_COLUMNS`: id, ξ/xi/x_mm,
        η/eta/y_mm for the calibrated coordinates, col/row for measured pixel positions, other
        columns ignored), so a fiducial CSV ``id,col,row`` fills the measured positions. Without
        one the rows are "mark, ξ (mm), η (mm)" (or "ξ, η" numbered 1…). Calibrated coordinates
        beyond ±FILM_LIMIT_MM and positions off the scan refuse the whole paste with a message."""
        text = QApplication.clipboard().text() if text is None or not isinstance(text, str) else text
        try:
            marks, fields = parse_marks_table(parse_table_text(text))
            for fid, values in marks:
                if "col" in values:
                    self._check_on_scan(fid, values["col"], values["row"])
        except CameraFileError as e:
            self._message(str(e), error=True)
            return 0
        for fid, values in marks:
            try:
                if "xi" in values:
                    check_film_mm(values["xi"], values["eta"], tr("Mark {id}").format(id=fid))
            except CameraFileError as e:
                hint = (
                    ""
                    if fields_named(text)
                    else " "
                    + tr("To paste measured positions, start the text with a header row such as id,col,row.")
                )
                self._message(str(e) + hint, error=True)
                return 0
        if not marks:
            self._message(tr("The clipboard holds no rows of mark, ξ (mm), η (mm)."), error=True)
            return 0

        def mutate(s):
            for fid, values in marks:
                if "xi" in values:
                    s["camera"].setdefault("fiducials_mm", {})[fid] = [values["xi"], values["eta"]]
                if "col" in values:
                    s["fiducials"][fid] = [values["col"], values["row"]]

        self._camera_edit(tr("Paste marks"), mutate)
        if fields == {"xi", "col"}:
            self._message(
                tr("Pasted {n} marks: calibrated ξ, η (mm) and measured col, row (px).").format(n=len(marks))
            )
        elif fields == {"col"}:
            self._message(tr("Pasted {n} marks: measured col, row (px).").format(n=len(marks)))
        else:
            self._message(tr("Pasted {n} marks: calibrated ξ, η (mm).").format(n=len(marks)))
        return len(marks)

    def _check_on_scan(self, fid: str, col: float, row: float) -> None:
        w, h = self.session.width, self.session.height
        if self.session.scan_path is None:
            raise CameraFileError(tr("Open the scan first: the pasted col, row are positions on it."))
        if not (0.0 <= col <= w and 0.0 <= row <= h):
            raise CameraFileError(
                tr("Mark {id}: col {col:g}, row {row:g} px lies outside the scan (0…{w} × 0…{h} px).").format(
                    id=fid, col=col, row=row, w=w, h=h
                )
            )

    def _paste_focused(self) -> None:
        if self.distortionTable.hasFocus():
            self.paste_distortion()
        else:
            self.paste_marks()

    def _on_mark_item(self, item: QTableWidgetItem) -> None:
        if self._updating:
            return
        ids = self.mark_ids()
        if item.row() >= len(ids):
            return
        fid = ids[item.row()]
        text = item.text().strip()
        col = item.column()
        if col == COL_ID:
            new = text
            if not new or new == fid or new in ids:
                self.refresh()
                return

            def rename(s):
                cal = s["camera"].get("fiducials_mm", {})
                s["camera"]["fiducials_mm"] = {(new if k == fid else k): v for k, v in cal.items()}
                if fid in s["fiducials"]:
                    s["fiducials"][new] = s["fiducials"].pop(fid)

            self._camera_edit(tr("Rename mark"), rename)
            return
        value = _number(text)
        if col in (COL_XI, COL_ETA):
            if value is None:
                self.refresh()
                return
            try:
                check_film_mm(value if col == COL_XI else 0.0, value if col == COL_ETA else 0.0, fid)
            except CameraFileError as e:
                self._message(str(e), error=True)
                self.refresh()
                return

            def set_cal(s):
                cal = s["camera"].setdefault("fiducials_mm", {})
                xy = list(cal.get(fid, [0.0, 0.0]))
                xy[col - COL_XI] = value
                cal[fid] = xy

            self._camera_edit(tr("Edit calibrated coordinates"), set_cal)
        elif col in (COL_COL, COL_ROW):
            if value is None and text:
                self.refresh()
                return
            if value is None:
                self.undo_stack.push(PlaceFiducialCommand(self.session, fid, None))
                return
            pos = list(self.session.fiducials.get(fid, [0.0, 0.0]))
            pos[col - COL_COL] = value
            if not self._inside_scan(*pos):
                self.refresh()
                return
            self.undo_stack.push(PlaceFiducialCommand(self.session, fid, pos))
        else:
            self.refresh()

    def _on_model(self, index: int) -> None:
        if self._updating:
            return
        model = MODELS[index]

        def mutate(s):
            s["io_model"] = model

        self._camera_edit(tr("Change transform"), mutate)

    # --- camera panel -----------------------------------------------------------
    def _on_camera_field(self, *_args) -> None:
        if self._updating:
            return
        values = {
            "name": self.cameraNameEdit.text().strip(),
            "focal_mm": self.focalSpin.value(),
            "principal_point_mm": [self.ppXSpin.value(), self.ppYSpin.value()],
            "symmetry_point_mm": [self.psXSpin.value(), self.psYSpin.value()],
            "distortion_sign": 1 if self.signCombo.currentIndex() == 0 else -1,
        }

        def mutate(s):
            s["camera"].update(values)

        self._camera_edit(tr("Edit camera"), mutate)

    def _distortion_rows(self) -> list[list[float]]:
        return [list(r) for r in self.session.camera.get("distortion_table", [])]

    def _set_distortion(self, rows, text) -> None:
        def mutate(s):
            s["camera"]["distortion_table"] = rows

        self._camera_edit(text, mutate)

    def _on_distortion_item(self, item: QTableWidgetItem) -> None:
        if self._updating or item.column() > 1:
            return
        rows = self._distortion_rows()
        value = _number(item.text().strip())
        if item.row() >= len(rows) or value is None:
            self.refresh()
            return
        rows[item.row()][item.column()] = value
        self._set_distortion(rows, tr("Edit distortion table"))

    def add_distortion_row(self) -> None:
        rows = self._distortion_rows()
        r = rows[-1][0] + 10.0 if rows else 0.0
        self._set_distortion(rows + [[r, 0.0]], tr("Add distortion row"))

    def remove_distortion_row(self) -> None:
        rows = self._distortion_rows()
        i = self.distortionTable.currentRow()
        if 0 <= i < len(rows):
            del rows[i]
            self._set_distortion(rows, tr("Remove distortion row"))

    def paste_distortion(self, text: str | None = None) -> int:
        text = QApplication.clipboard().text() if text is None or not isinstance(text, str) else text
        rows = []
        for cells in parse_table_text(text):
            nums = [_number(c) for c in cells[:2]]
            if len(nums) == 2 and None not in nums:
                rows.append(nums)
        if rows:
            self._set_distortion(rows, tr("Paste distortion table"))
        else:
            self._message(tr("The clipboard holds no rows of r (mm), Δr (µm)."), error=True)
        return len(rows)

    # --- camera library -----------------------------------------------------------
    def refresh_library(self, *_args) -> None:
        """The library's cameras (the folder's *.json), the chosen one kept; the folder is watched,
        so a camera file copied into it appears without reopening the dock."""
        current = self.libraryCombo.currentData()
        self.libraryCombo.blockSignals(True)
        self.libraryCombo.clear()
        folder = camera_library_dir()
        if os.path.isdir(folder):
            for name in sorted(os.listdir(folder), key=str.lower):
                if name.endswith(".json") and not name.startswith("."):
                    path = os.path.join(folder, name)
                    self.libraryCombo.addItem(name[:-5], path)
                    self.libraryCombo.setItemData(self.libraryCombo.count() - 1, path, Qt.ToolTipRole)
            if folder not in self._library_watcher.directories():
                self._library_watcher.addPath(folder)
        i = self.libraryCombo.findData(current) if current else -1
        if i >= 0:
            self.libraryCombo.setCurrentIndex(i)
        self.libraryCombo.blockSignals(False)
        self._library_tooltip()

    def _library_tooltip(self, *_args) -> None:
        """The library combo's tooltip: the chosen camera file's full path (else the folder)."""
        self.libraryCombo.setToolTip(self.libraryCombo.currentData() or camera_library_dir())

    def save_camera(self) -> str:
        cam = self.session.camera
        name = cam.get("name") or ""
        if not name:
            name, ok = QInputDialog.getText(self, tr("Save camera"), tr("Camera name:"))
            if not ok or not name.strip():
                return ""
            name = name.strip()
        os.makedirs(camera_library_dir(), exist_ok=True)
        safe = "".join(c if c.isalnum() or c in "-_. " else "_" for c in name).strip()
        path = os.path.join(camera_library_dir(), safe + ".json")
        data = {k: v for k, v in dict(cam, name=name).items() if v is not None or k not in DIGITAL_KEYS}
        if data.get("principal_point_px") is not None:  # a digital camera's principal point in pixels
            data.pop("principal_point_mm", None)
        text = json.dumps(data, indent=1, ensure_ascii=False)
        if os.path.exists(path) and not self._same_text(path, text):
            question = tr(
                "The library already has a camera {name}. Replace it? (The old file is kept as .bak.)"
            )
            if not self.confirm(question.format(name=safe)):
                self._message(
                    tr("The camera was not saved: {name} is in the library already.").format(name=safe)
                )
                return ""
        tmp = os.path.join(camera_library_dir(), f".{safe}.json.{os.getpid()}.tmp")
        try:
            with open(tmp, "w", encoding="utf-8") as f:
                f.write(text)
                f.flush()
                os.fsync(f.fileno())
            if os.path.exists(path):
                with open(path, encoding="utf-8", errors="replace") as f:
                    if f.read() != text:  # another camera of that name: kept as .bak, never lost
                        shutil.copy2(path, path + ".bak")
            os.replace(tmp, path)  # atomic: a full disk leaves the previous file whole
        except OSError as e:
            if os.path.exists(tmp):
                os.remove(tmp)
            self._message(tr("The camera was not saved: {error}").format(error=e), error=True)
            return ""
        self.refresh_library()
        self.libraryCombo.setCurrentIndex(self.libraryCombo.findText(safe))
        self._message(tr("Camera saved: {path}").format(path=path))
        return path

    @staticmethod
    def _same_text(path: str, text: str) -> bool:
        try:
            with open(path, encoding="utf-8", errors="replace") as f:
                return f.read() == text
        except OSError:
            return False

    def confirm(self, question: str) -> bool:
        """Ask the user a yes/no question (a dialog; tests replace this method)."""
        return QMessageBox.question(self, tr("RPC Ortho"), question) == QMessageBox.Yes

    def load_camera(self, path: str | None = None) -> bool:
        """Put the camera of `path` (default: the library entry chosen) into the project:
        any format of :func:`camera_state_from_json`; a file the dock cannot use is refused
        with a message, the camera left as it was. False then."""
        path = path if isinstance(path, str) and path else self.libraryCombo.currentData()
        if not path:
            return False
        try:
            with open(path, encoding="utf-8-sig") as f:
                cam = camera_state_from_json(json.load(f))
        except (
            OSError,
            ValueError,
            RecursionError,
        ) as e:  # JSONDecodeError and CameraFileError are ValueErrors
            self._message(
                tr("The camera file {file} was not loaded: {error}").format(
                    file=os.path.basename(path), error=e
                ),
                error=True,
            )
            return False

        def mutate(s):
            s["camera"] = cam

        self._camera_edit(tr("Load camera"), mutate)
        self._message(tr("Camera loaded: {file}").format(file=os.path.basename(path)))
        return True

    def delete_camera(self) -> None:
        path = self.libraryCombo.currentData()
        if path and os.path.exists(path):
            os.remove(path)
        self.refresh_library()

    # --- display -------------------------------------------------------------------
    def refresh(self) -> None:
        self._updating = True
        try:
            self._fill_marks()
            self._fill_camera()
            self.frame_tab.fill()
        finally:
            self._updating = False
        self._draw()

    def _fill_marks(self) -> None:
        s = self.session
        io = s.interior
        res = {}
        if io is not None and io.ids:
            for i, k in enumerate(io.ids):
                res[k] = (io.residuals_um[i], io.residuals_px[i])
        ids = self.mark_ids()
        keep = self.selected_mark()
        self.fiducialTable.setRowCount(len(ids))
        cal = s.camera.get("fiducials_mm", {})
        for r, k in enumerate(ids):
            xi, eta = cal.get(k, (None, None))
            col, row = s.fiducials.get(k, (None, None))
            vum, vpx = res.get(k, ((None, None), None))
            cells = [
                k,
                _fmt(xi, 3),
                _fmt(eta, 3),
                _fmt(col, 2),
                _fmt(row, 2),
                _fmt(vum[0], 1),
                _fmt(vum[1], 1),
                _fmt(math.hypot(*vpx), 2) if vpx is not None else "",
            ]
            for c, text in enumerate(cells):
                item = QTableWidgetItem(text)
                if c >= COL_VXI:
                    item.setFlags(item.flags() & ~Qt.ItemIsEditable)
                self.fiducialTable.setItem(r, c, item)
        if keep in ids:
            self.fiducialTable.selectRow(ids.index(keep))
        elif ids and not keep:
            nxt = [k for k in ids if k not in s.fiducials]
            self.fiducialTable.selectRow(ids.index(nxt[0]) if nxt else 0)
        self.modelCombo.setCurrentIndex(MODELS.index(s.io_model) if s.io_model in MODELS else 0)
        if io is not None and getattr(io, "digital", False):
            self.rmsLabel.setText(tr("Digital camera: no fiducials (Digital / known EO tab)."))
            self.rotationLabel.setText("")
        elif io is not None:
            self.rmsLabel.setText(
                tr(
                    "RMS {rms_um:.1f} µm = {rms_px:.2f} px · {sigma0} · redundancy {red} · "
                    "scan pixel {pix:.2f} µm"
                ).format(
                    rms_um=io.rms_um,
                    rms_px=io.rms_px,
                    sigma0=sigma0_text(io.sigma0_um, io.redundancy, tr("another mark")),
                    red=io.redundancy,
                    pix=io.pixel_size_um,
                )
            )
            self.rotationLabel.setText(self._rotation_text(io))
            # one line less in the dock: the rotation ends the RMS line (rotationLabel stays hidden)
            self.rmsLabel.setText(self.rmsLabel.text() + " · " + self.rotationLabel.text())
        else:
            self.rmsLabel.setText(s.interior_error or tr("Place at least 3 fiducials."))
            self.rotationLabel.setText("")
        if hasattr(self, "_rms_fit"):
            self._rms_fit.fit()

    def _rotation_text(self, io) -> str:
        """How the scan lies relative to the camera frame: the camera's +ξ axis measured
        counter-clockwise from the scan's +col axis, in 90° steps, and whether it is mirrored."""
        c0, r0 = io.image_to_pixel(0.0, 0.0)
        c1, r1 = io.image_to_pixel(10.0, 0.0)
        angle = math.degrees(math.atan2(-(float(r1) - float(r0)), float(c1) - float(c0))) % 360.0
        quarter = int(round(angle / 90.0)) % 4 * 90
        if io.mirrored:
            return tr("Scan rotated by {deg}° and mirrored").format(deg=quarter)
        return tr("Scan rotated by {deg}°").format(deg=quarter)

    def _fill_camera(self) -> None:
        cam = self.session.camera
        self._fill_mark_kind()
        self.cameraNameEdit.setText(cam.get("name", ""))
        self.focalSpin.setValue(float(cam.get("focal_mm", 152.0)))
        pp = cam.get("principal_point_mm") or [0.0, 0.0]
        ps = cam.get("symmetry_point_mm") or pp
        self.ppXSpin.setValue(float(pp[0]))
        self.ppYSpin.setValue(float(pp[1]))
        self.psXSpin.setValue(float(ps[0]))
        self.psYSpin.setValue(float(ps[1]))
        self.signCombo.setCurrentIndex(0 if int(cam.get("distortion_sign", 1)) == 1 else 1)
        rows = cam.get("distortion_table", [])
        self.distortionTable.setRowCount(len(rows))
        curve, fit_res, err = None, None, ""
        if rows:
            try:
                from ..core.frame import RadialDistortion

                fit = RadialDistortion.fit(
                    [r[0] for r in rows], [r[1] for r in rows], sign=int(cam.get("distortion_sign", 1))
                )
                sign = int(cam.get("distortion_sign", 1))
                curve = lambda r, fit=fit, sign=sign: sign * float(fit.delta_r_um(r))  # noqa: E731
                fit_res = fit.residuals_um
                self.distRmsLabel.setText(tr("fit RMS {rms:.2f} µm").format(rms=fit.rms_um))
            except Exception as e:
                err = str(e)
                self.distRmsLabel.setText(err)
        else:
            self.distRmsLabel.setText("")
        for i, (r, d) in enumerate(rows):
            res = "" if fit_res is None else _fmt(sign * float(fit_res[i]), 2)
            for c, text in enumerate((_fmt(r, 2), _fmt(d, 2), res)):
                item = QTableWidgetItem(text)
                if c == 2:
                    item.setFlags(item.flags() & ~Qt.ItemIsEditable)
                self.distortionTable.setItem(i, c, item)
        self.curve.set_data(rows, curve)

    def _draw(self) -> None:
        c = self.canvas
        c.clear_marks("fiducials")
        c.clear_marks("predicted")
        c.clear_marks("residuals")
        s = self.session
        for k, (col, row) in s.fiducials.items():
            c.add_mark("fiducials", col, row, k, PLACED)
        for k, (col, row) in s.predict_fiducials().items():
            c.add_mark("predicted", col, row, k + "?", PREDICTED, icon=2)  # ICON_BOX
        io = s.interior
        exaggeration = None
        if io is not None and io.ids:
            # residual vectors exaggerated so that sub-pixel residuals show at full view
            exaggeration = residual_exaggeration(s.width, s.height, io.rms_px)
            for i, k in enumerate(io.ids):
                col, row = s.fiducials[k]
                dc, dr = io.residuals_px[i]
                c.add_vector("residuals", col, row, -dc * exaggeration, -dr * exaggeration, RESIDUAL_COLOR)
        c.residual_scale.set_exaggeration(exaggeration)
        self._draw_flagged()

    def _on_saved(self, path: str) -> None:
        self.saveLabel.setText(tr("Saved {file}").format(file=os.path.basename(path)))

    def _on_save_failed(self, message: str) -> None:
        self.saveLabel.setText(tr("Not saved!"))
        self._message(message, error=True)

    def _message_label(self):
        return self.overviewLabel

    def cleanup(self) -> None:
        """Called by the plugin's unload: stop tools and tasks, drop signal links."""
        self._cleanup_status()
        disconnect_quietly((self._library_watcher.directoryChanged, self.refresh_library))
        disconnect_quietly(
            (self.session.changed, self.refresh),
            (self.session.scan_changed, self._on_scan_changed),
            (self.session.saved, self._on_saved),
            (self.session.save_failed, self._on_save_failed),
            (QgsProject.instance().layersAdded, self._on_layers_changed),
            (QgsProject.instance().layersRemoved, self._on_layers_changed),
        )
        if self._task is not None:
            task, self._task = self._task, None
            disconnect_quietly(
                (task.progressChanged, self._on_overview_progress),
                (task.finished_ok, self._on_overviews_built),
                (task.failed, self._on_overviews_failed),
            )
            try:
                task.cancel()
            except RuntimeError:
                pass
        self._cleanup_mark_search()
        self.scanBar.cleanup()
        self.canvas.cleanup()
        self._scan_layer = None
        self.session.scan_layer = None
