"""Fiducials dock: pick the fiducial marks on the raw scan, with the camera panel.

The embedded canvas shows the scan in pixel coordinates (x = col, y = −row). The
selected mark is placed by a click; a mark is moved by dragging it. From two placed
marks the others are predicted (similarity) and the canvas zooms there; from three
on, the interior orientation is fitted live through `core.frame.interior` and its residuals
(µm, px) and RMS are shown. Every change is an undoable command and autosaves the
project beside the scan.
"""

from __future__ import annotations

import math
import os

from qgis.core import QgsApplication, QgsProject, QgsRasterLayer
from qgis.PyQt import uic
from qgis.PyQt.QtCore import QCoreApplication, QFileSystemWatcher, Qt
from qgis.PyQt.QtGui import QKeySequence
from qgis.PyQt.QtWidgets import (
    QDockWidget,
    QFileDialog,
    QTableWidgetItem,
)

from .dock_base import ScanDockMixin, disconnect_quietly, sigma0_text
from .dock_base import fmt_number as _fmt
from .fiducials_common import (  # noqa: F401 (re-exported: tests and ui/ import them from here)
    COL_COL,
    COL_ETA,
    COL_ID,
    COL_ROW,
    COL_VETA,
    COL_VPX,
    COL_VXI,
    COL_XI,
    DIGITAL_KEYS,
    FILM_LIMIT_MM,
    MARK_COLUMNS,
    MODELS,
    OVERVIEW_MIN_SIZE_PX,
    PLACED,
    PREDICTED,
    CameraFileError,
    DistortionCurve,
    _column_key,
    camera_library_dir,
    camera_state_from_json,
    check_film_mm,
    fields_named,
    parse_marks_table,
    parse_table_text,
    scan_entries,
)
from .fiducials_dock_camera import FiducialsCameraMixin
from .fiducials_dock_edit import FiducialsMarksMixin
from .fiducials_dock_marks import MarkSearchMixin
from .frame_tab import FrameTab
from .scan_canvas import RESIDUAL_COLOR, residual_exaggeration, scan_layer
from .tasks import BuildOverviewsTask, has_overviews

FORM_CLASS, _ = uic.loadUiType(os.path.join(os.path.dirname(__file__), "fiducials_dock.ui"))


def tr(text: str) -> str:
    return QCoreApplication.translate("FiducialsDock", text)


class FiducialsDock(
    FiducialsMarksMixin, FiducialsCameraMixin, MarkSearchMixin, ScanDockMixin, QDockWidget, FORM_CLASS
):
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
