"""Proposed GCPs in the Ground control dock: "Find more GCPs", then accept or reject each.

Once the live orientation exists (≥ 3 GCPs), *Find more GCPs* matches the scan, orthorectified
through the current model, against a reference orthophoto layer with the dock's DEM for Z
(`core.matching.propose_gcps`) in a `QgsTask` (progress in the dock and the task bar,
cancellable). The candidates that pass are *proposals*: listed in their own table, drawn on the
scan canvas, autosaved with the project (extensions) and never part of the adjustment until
the user accepts them. Finding, accepting and rejecting are undoable steps of the dock's undo
stack (`SessionStateCommand`); an accepted proposal becomes an ordinary GCP (Z from the DEM).
"""

from __future__ import annotations

import math

import numpy as np
from qgis.core import (
    QgsApplication,
    QgsCoordinateTransform,
    QgsMapLayerProxyModel,
    QgsPointXY,
    QgsProject,
    QgsRasterLayer,
    QgsRectangle,
    QgsTask,
)
from qgis.gui import QgsMapLayerComboBox, QgsVertexMarker
from qgis.PyQt.QtCore import QCoreApplication, Qt, pyqtSignal
from qgis.PyQt.QtGui import QColor
from qgis.PyQt.QtWidgets import (
    QAbstractItemView,
    QGridLayout,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QProgressBar,
    QPushButton,
    QTableWidget,
    QTableWidgetItem,
)

from .commands import SessionStateCommand
from .dock_base import disconnect_quietly
from .dock_base import fmt_number as _fmt

PROPOSAL_COLOR = QColor(230, 0, 200)
COLUMNS = ("Id", "col (px)", "row (px)", "X (m)", "Y (m)", "Z (m)", "NCC", "|v| (px)")


def tr(text: str) -> str:
    return QCoreApplication.translate("GcpProposals", text)


_RUNNING: set = set()  # the running tasks' Python objects, alive until finished() (run() is Python)


def _header_labels() -> list[str]:
    return [
        tr("Id"),
        tr("col (px)"),
        tr("row (px)"),
        tr("X (m)"),
        tr("Y (m)"),
        tr("Z (m)"),
        tr("NCC"),
        tr("|v| (px)"),
    ]


class FindGcpsTask(QgsTask):
    """`core.matching.propose_gcps` in a worker thread. Touches no layer or widget: it gets file
    paths and the sensor model, made in the main thread. `done` is emitted in the main thread
    (from `finished`); the outcome is in `.result`, `.error` and `.cancelled`."""

    done = pyqtSignal()

    def __init__(self, sensor, scan, reference, dem, ground_crs, geoid, existing_px) -> None:
        super().__init__(tr("Finding more GCPs"), QgsTask.CanCancel)
        self.args = (sensor, scan, reference, dem)
        self.kwargs = {"ground_crs": ground_crs, "geoid": geoid, "existing_px": existing_px}
        self.result = None
        self.error = ""
        self.cancelled = False

    def _progress(self, fraction: float, _message: str) -> bool:
        self.setProgress(100.0 * fraction)
        return not self.isCanceled()

    def run(self) -> bool:
        from ..core import OrientationError
        from ..core.matching import MatchCancelledError, propose_gcps

        try:
            self.result = propose_gcps(*self.args, progress=self._progress, **self.kwargs)
        except MatchCancelledError:
            self.cancelled = True
            return False
        except OrientationError as e:
            self.error = str(e)
            return False
        except Exception as e:  # never a traceback dialog: the dock shows the message
            self.error = tr("Find more GCPs failed: {error}").format(error=e)
            return False
        if self.isCanceled():
            self.cancelled = True
            return False
        return True

    def finished(self, result: bool) -> None:
        if not result and self.isCanceled():
            self.cancelled = True
        _RUNNING.discard(self)
        self.done.emit()


class _RefinedRpc:
    """The scene's RPC followed by the dock's live image-space correction (a SensorModel)."""

    def __init__(self, rpc, correction) -> None:
        self.rpc, self.correction = rpc, correction
        self.width, self.height = rpc.width, rpc.height

    def ground_to_pixel(self, lon, lat, h):
        return self.correction.apply(*self.rpc.ground_to_pixel(lon, lat, h))

    def pixel_to_ground(self, col, row, h):
        return self.rpc.pixel_to_ground(*self.correction.invert(col, row), h)


class _RpcHeights:
    """DEM heights → the RPC's heights by the rules of the dock's GCPs (`core.project.gcp_ground`:
    the heights kind and geoid chosen in the dock, the raster's height mode); NaN stays NaN."""

    def __init__(self, heights: str, geoid: str | None, mode) -> None:
        self.args = (heights, geoid or None, mode)

    def orthometric_to_ellipsoidal(self, lon, lat, height):
        from ..core import project as pj

        lon, lat, height = np.broadcast_arrays(
            np.asarray(lon, float), np.asarray(lat, float), np.asarray(height, float)
        )
        out = np.full(lon.shape, np.nan)
        ok = np.isfinite(lon) & np.isfinite(lat) & np.isfinite(height)
        if ok.any():
            pts = [
                pj.ControlPoint(
                    id=str(i), col=0.0, row=0.0, x=float(a), y=float(b), z=float(c), crs="EPSG:4326"
                )
                for i, (a, b, c) in enumerate(zip(lon[ok], lat[ok], height[ok]))
            ]
            out[ok] = pj.gcp_ground(pts, "EPSG:4326", *self.args).h
        return out


def current_model(session):
    """(sensor, geoid) of the dock's current orientation for the matcher, or None: the live
    frame solution (resection or known EO; geoid when its heights are ellipsoidal), else on a
    raster with RPCs its RPC with the live refinement (heights by the dock's GCP rules)."""
    sol = session.solution
    if sol is not None:
        geoid = sol.geoid if getattr(sol, "heights", "") == "ellipsoidal" else None
        return sol.sensor(), geoid
    if getattr(session, "rpc_active", False) and getattr(session, "rpc", None) is not None:
        live = getattr(session, "rpc_live", None)
        result = getattr(live, "result", None)
        sensor = session.rpc if result is None else _RefinedRpc(session.rpc, result.correction)
        return sensor, _RpcHeights(session.rpc_heights, session.rpc_geoid, session.rpc_mode)
    return None


def _unique_id(base: str, used: set) -> str:
    gid, k = base, 1
    while gid in used:
        k += 1
        gid = f"{base}_{k}"
    return gid


def _finite(v) -> float | None:
    """A JSON-safe number for the autosaved project: None for NaN/inf."""
    return float(v) if v is not None and math.isfinite(v) else None


def proposal_dicts(result, used_ids: set, z_source: str) -> list[dict]:
    """The session's proposal records from a `MatchResult` (ids unique against `used_ids`)."""
    out = []
    used = set(used_ids)
    for p in result.proposals:
        gid = _unique_id(p.id, used)
        used.add(gid)
        out.append(
            {
                "id": gid,
                "col": p.col,
                "row": p.row,
                "x": p.x,
                "y": p.y,
                "z": p.z,
                "z_source": z_source,
                "score": _finite(p.score),
                "residual_px": _finite(p.residual_px),
                "model_shift_px": _finite(p.model_shift_px),
            }
        )
    return out


class ProposalsPanel(QGroupBox):
    """The dock's "Proposed GCPs" box: reference layer, Find more GCPs / Cancel, the proposals'
    table, Accept / Reject (selected or all), and the last run's counts."""

    def __init__(self, dock) -> None:
        super().__init__(tr("Proposed GCPs"), dock)
        self.dock = dock
        self.session = dock.session
        self.undo_stack = dock.undo_stack
        self._task = None
        self._updating = False
        self.last_result = None
        self._main_items: list = []  # the proposals' markers on the main map
        grid = QGridLayout(self)
        grid.addWidget(QLabel(tr("Reference orthophoto")), 0, 0)
        self.referenceCombo = QgsMapLayerComboBox(self)
        self.referenceCombo.setFilters(QgsMapLayerProxyModel.RasterLayer)
        self.referenceCombo.setAllowEmptyLayer(True)
        self.referenceCombo.setLayer(None)
        self.referenceCombo.setToolTip(
            tr("A georeferenced orthophoto in a projected CRS (any era) to match the scan against")
        )
        grid.addWidget(self.referenceCombo, 0, 1)
        row = QHBoxLayout()
        self.findButton = QPushButton(tr("Find more GCPs"))
        self.findButton.setToolTip(
            tr("Match the scan, orthorectified by the current orientation, with the reference orthophoto")
        )
        self.cancelButton = QPushButton(tr("Cancel"))
        self.cancelButton.setEnabled(False)
        self.progress = QProgressBar()
        self.progress.hide()
        for w in (self.findButton, self.cancelButton, self.progress):
            row.addWidget(w)
        grid.addLayout(row, 1, 0, 1, 2)
        self.table = QTableWidget(0, len(COLUMNS))
        self.table.setHorizontalHeaderLabels(_header_labels())
        self.table.setSelectionBehavior(QAbstractItemView.SelectRows)
        self.table.setSelectionMode(QAbstractItemView.ExtendedSelection)
        self.table.setEditTriggers(QAbstractItemView.NoEditTriggers)
        self.table.verticalHeader().hide()
        grid.addWidget(self.table, 2, 0, 1, 2)
        buttons = QHBoxLayout()
        self.acceptButton = QPushButton(tr("Accept"))
        self.rejectButton = QPushButton(tr("Reject"))
        self.acceptAllButton = QPushButton(tr("Accept all"))
        self.rejectAllButton = QPushButton(tr("Reject all"))
        for w in (self.acceptButton, self.rejectButton, self.acceptAllButton, self.rejectAllButton):
            buttons.addWidget(w)
        grid.addLayout(buttons, 3, 0, 1, 2)
        self.summaryLabel = QLabel("")
        self.summaryLabel.setWordWrap(True)
        grid.addWidget(self.summaryLabel, 4, 0, 1, 2)

        self.findButton.clicked.connect(self.find_more)
        self.cancelButton.clicked.connect(self.cancel)
        self.acceptButton.clicked.connect(lambda: self.accept(self.selected_ids()))
        self.rejectButton.clicked.connect(lambda: self.reject(self.selected_ids()))
        self.acceptAllButton.clicked.connect(lambda: self.accept([p["id"] for p in self.session.proposals]))
        self.rejectAllButton.clicked.connect(lambda: self.reject([p["id"] for p in self.session.proposals]))
        self.table.cellDoubleClicked.connect(self._zoom_to_row)
        self.session.changed.connect(self.refresh)
        self.refresh()

    # --- finding --------------------------------------------------------------------------
    def reference_layer(self) -> QgsRasterLayer | None:
        layer = self.referenceCombo.currentLayer()
        return layer if isinstance(layer, QgsRasterLayer) else None

    def _why_not(self) -> str:
        """'' when Find more GCPs can run, else what the user has to do first."""
        s = self.session
        if not s.scan_path:
            return tr("Open a scan first.")
        if current_model(s) is None:
            return tr(
                "Find more GCPs needs the orientation: place at least 3 GCPs (and the fiducials) first."
            )
        if self.reference_layer() is None:
            return tr("Choose the reference orthophoto layer to match the scan against.")
        if self.dock.dem_layer() is None:
            return tr("Choose the DEM (Z from DEM): the proposed GCPs take their Z from it.")
        if self.reference_layer().id() == self.dock.dem_layer().id():
            return tr("The reference orthophoto and the DEM are the same layer: choose the orthophoto.")
        if self._task is not None:
            return tr("Find more GCPs is already running.")
        return ""

    def find_more(self) -> bool:
        """Start the matching task on the current orientation; False (and a message) if it cannot."""
        why = self._why_not()
        if why:
            self.dock._message(why, error=True)
            return False
        sensor, geoid = current_model(self.session)
        existing = [(g["col"], g["row"]) for g in self.session.gcps if g.get("col") is not None]
        task = FindGcpsTask(
            sensor,
            self.session.scan_path,
            self.reference_layer().source(),
            self.dock.dem_layer().source(),
            self.session.crs,
            geoid,
            existing,
        )
        self._z_source = "dem:" + self.dock.dem_layer().name()
        task.progressChanged.connect(self._on_progress, type=Qt.QueuedConnection)
        task.done.connect(self._on_done, type=Qt.QueuedConnection)
        self._task = task
        self.progress.setValue(0)
        self.progress.show()
        self.cancelButton.setEnabled(True)
        self.findButton.setEnabled(False)
        _RUNNING.add(task)
        QgsApplication.taskManager().addTask(task)
        return True

    def running(self) -> bool:
        return self._task is not None

    def cancel(self) -> None:
        if self._task is not None:
            self._task.cancel()

    def _on_progress(self, value: float) -> None:
        self.progress.setValue(int(value))

    def _on_done(self) -> None:
        task, self._task = self._task, None
        self.progress.hide()
        self.cancelButton.setEnabled(False)
        self.findButton.setEnabled(True)
        if task is None:
            return
        if task.cancelled:
            self.dock._message(tr("Find more GCPs cancelled: nothing was proposed."))
            return
        if task.result is None:
            self.dock._message(task.error or tr("Find more GCPs stopped without a message."), error=True)
            return
        res = self.last_result = task.result
        before = self.session.state()
        after = self.session.state()
        used = {g["id"] for g in after["gcps"]}
        after["proposals"] = proposal_dicts(res, used, self._z_source)
        self.undo_stack.push(SessionStateCommand(self.session, tr("Find more GCPs"), before, after))
        c = res.counts
        text = tr(
            "Find more GCPs: {n} proposals from {features} candidate points ({matched} matched, "
            "{n} consistent with the model, RMS {rms} px). Review them: accept or reject."
        ).format(
            n=len(res.proposals),
            features=c.get("features", 0),
            matched=c.get("matched", 0),
            rms=_fmt(res.consistency_rms_px, 2) if math.isfinite(res.consistency_rms_px) else "–",
        )
        self.summaryLabel.setText(text)
        self.summaryLabel.setToolTip(res.summary())
        self.dock._message(text)

    # --- review ------------------------------------------------------------------------------
    def selected_ids(self) -> list[str]:
        model = self.table.selectionModel()
        rows = sorted({i.row() for i in model.selectedRows()}) if model is not None else []
        return [self.session.proposals[r]["id"] for r in rows if r < len(self.session.proposals)]

    def accept(self, ids) -> int:
        """The proposals `ids` become GCPs (one undoable step); returns how many."""
        ids = set(ids)
        if not ids:
            return 0
        before = self.session.state()
        after = self.session.state()
        used = {g["id"] for g in after["gcps"]}
        keep, n = [], 0
        for p in after["proposals"]:
            if p["id"] not in ids:
                keep.append(p)
                continue
            gid = _unique_id(p["id"], used)
            used.add(gid)
            after["gcps"].append(
                {
                    "id": gid,
                    "col": p["col"],
                    "row": p["row"],
                    "x": p["x"],
                    "y": p["y"],
                    "z": p["z"],
                    "z_source": p.get("z_source") or "manual",
                    "crs": None,
                    "enabled": True,
                    "check": False,
                }
            )
            n += 1
        after["proposals"] = keep
        if n:
            self.undo_stack.push(SessionStateCommand(self.session, tr("Accept proposed GCPs"), before, after))
        return n

    def reject(self, ids) -> int:
        """Drop the proposals `ids` (one undoable step); returns how many."""
        ids = set(ids)
        before = self.session.state()
        after = self.session.state()
        after["proposals"] = [p for p in after["proposals"] if p["id"] not in ids]
        n = len(before["proposals"]) - len(after["proposals"])
        if n:
            self.undo_stack.push(SessionStateCommand(self.session, tr("Reject proposed GCPs"), before, after))
        return n

    def _zoom_to_row(self, row: int, _column: int = 0) -> None:
        if row < len(self.session.proposals):
            self.zoom_to_proposal(self.session.proposals[row]["id"])

    def _map_point(self, p: dict):
        """The proposal's ground point on the main map (its CRS), or None."""
        canvas = self.dock.map_canvas
        if canvas is None:
            return None
        xf = QgsCoordinateTransform(
            self.dock.gcp_crs(), canvas.mapSettings().destinationCrs(), QgsProject.instance()
        )
        try:
            return xf.transform(QgsPointXY(float(p["x"]), float(p["y"])))
        except Exception:  # noqa: BLE001 - outside the map CRS's area: the scan view is enough
            return None

    def zoom_to_proposal(self, pid: str) -> None:
        """Show proposal `pid` on the scan canvas (200 px around it) and in the middle of the main
        map (1:5000 or closer), to compare the scan with the reference there."""
        p = next((q for q in self.session.proposals if q["id"] == pid), None)
        if p is None:
            return
        self.dock.canvas.zoom_to_pixel(p["col"], p["row"], half_width_px=100.0)
        canvas, point = self.dock.map_canvas, self._map_point(p)
        if point is None:
            return
        if canvas.extent().isEmpty():
            canvas.setExtent(QgsRectangle(point.x() - 1, point.y() - 1, point.x() + 1, point.y() + 1))
        canvas.setCenter(point)
        if canvas.scale() > 5000.0:
            canvas.zoomScale(5000.0)
        canvas.refresh()

    # --- display -------------------------------------------------------------------------------
    def refresh(self) -> None:
        props = self.session.proposals
        self._updating = True
        try:
            self.table.setRowCount(len(props))
            for i, p in enumerate(props):
                values = (
                    p.get("id", ""),
                    _fmt(p.get("col"), 2),
                    _fmt(p.get("row"), 2),
                    _fmt(p.get("x"), 3),
                    _fmt(p.get("y"), 3),
                    _fmt(p.get("z"), 2),
                    _fmt(p.get("score"), 3),
                    _fmt(p.get("residual_px"), 2),
                )
                for c, v in enumerate(values):
                    self.table.setItem(i, c, QTableWidgetItem(str(v)))
        finally:
            self._updating = False
        for w in (self.acceptButton, self.rejectButton, self.acceptAllButton, self.rejectAllButton):
            w.setEnabled(bool(props))
        canvas = self.dock.canvas
        canvas.clear_marks("proposals")
        for p in props:
            canvas.add_mark(
                "proposals", p["col"], p["row"], "", PROPOSAL_COLOR, icon=QgsVertexMarker.ICON_BOX
            )
        self._draw_main()

    def _draw_main(self) -> None:
        """The proposals as boxes on the main map, over the reference orthophoto."""
        self._clear_main()
        canvas = self.dock.map_canvas
        if canvas is None:
            return
        for p in self.session.proposals:
            point = self._map_point(p)
            if point is None:
                continue
            m = QgsVertexMarker(canvas)
            m.setCenter(point)
            m.setColor(PROPOSAL_COLOR)
            m.setIconType(QgsVertexMarker.ICON_BOX)
            m.setIconSize(10)
            m.setPenWidth(2)
            self._main_items.append(m)

    def _clear_main(self) -> None:
        canvas = self.dock.map_canvas
        for item in self._main_items:
            if canvas is not None:
                canvas.scene().removeItem(item)
        self._main_items = []

    def cleanup(self) -> None:
        """The dock's cleanup: disconnect, cancel a running task (its result is dropped)."""
        disconnect_quietly((self.session.changed, self.refresh))
        if self._task is not None:
            disconnect_quietly(
                (self._task.done, self._on_done), (self._task.progressChanged, self._on_progress)
            )
            try:
                self._task.cancel()
            except RuntimeError:  # the task manager has deleted it meanwhile
                pass
            self._task = None
        self.dock.canvas.clear_marks("proposals")
        self._clear_main()
