"""Ground control dock: pick GCPs on the scan and on the main map, live space resection.

A GCP is picked on the embedded scan canvas (pixel `col = x`, `row = −y`) and on
the main QGIS map canvas (any basemap; the click is transformed from the canvas CRS
into the chosen GCP CRS), or typed into the table. Z is sampled bilinearly from a
chosen DEM layer and can be overridden by hand. From three GCPs on the resection runs
live through `core.frame.resection`: RMS in the dock, residual vectors on both canvases,
and the predicted scan position of a ground point clicked first (guided picking).

The dock's CRS is the project's object CRS. A GCP may keep its own CRS (imported from a
`.points` file or CSV in another CRS): its x, y are stored untouched (autosaved with
their `crs`), shown in the table and on the map transformed into the dock's CRS, and a
change of the dock's CRS transforms only the GCPs in the object CRS (one undoable step).
"""

from __future__ import annotations

import math
import os

from qgis.core import (
    QgsApplication,
    QgsCoordinateReferenceSystem,
    QgsCoordinateTransform,
    QgsMapLayerProxyModel,
    QgsPointXY,
    QgsProject,
    QgsRasterLayer,
    QgsWkbTypes,
)
from qgis.gui import QgsMapLayerComboBox, QgsProjectionSelectionWidget, QgsRubberBand, QgsVertexMarker
from qgis.PyQt import uic
from qgis.PyQt.QtCore import QCoreApplication, Qt
from qgis.PyQt.QtGui import QColor, QKeySequence
from qgis.PyQt.QtWidgets import (
    QComboBox,
    QDockWidget,
    QFrame,
    QLineEdit,
    QPushButton,
    QScrollArea,
)

from .commands import SessionStateCommand
from .dock_base import ScanDockMixin, disconnect_quietly, sigma0_text
from .dock_base import fmt_number as _fmt
from .dock_base import parse_number as _number
from .gcp_common import (  # noqa: F401 (re-exported: tests and ui/ import them from here)
    ALG_ORTHO,
    ALG_REFINE,
    ALG_RPC,
    C_CHECK,
    C_COL,
    C_DX,
    C_DY,
    C_ID,
    C_ROW,
    C_USE,
    C_VM,
    C_VPX,
    C_X,
    C_Y,
    C_Z,
    C_ZSRC,
    CHECK_COLOR,
    GCP_COLOR,
    ID_ROLE,
    N_COLUMNS,
    PREDICTED,
    RESIDUAL_COLOR,
    SORT_ROLE,
    VENDOR_COLOR,
    _GcpItem,
    _rms_px,
    sample_bilinear,
    z_source_text,
)
from .gcp_dock_picking import GcpPickingMixin
from .gcp_dock_table import GcpTableMixin
from .gcp_dock_tasks import GcpTasksMixin
from .scan_canvas import PointPickTool, residual_exaggeration

FORM_CLASS, _ = uic.loadUiType(os.path.join(os.path.dirname(__file__), "gcp_dock.ui"))


def tr(text: str) -> str:
    return QCoreApplication.translate("GcpDock", text)


class GcpDock(GcpTableMixin, GcpPickingMixin, GcpTasksMixin, ScanDockMixin, QDockWidget, FORM_CLASS):
    """Dock widget to measure ground control points and watch the live resection."""

    def __init__(self, session, undo_stack, iface=None, parent=None) -> None:
        super().__init__(parent)
        self.setupUi(self)
        self.setObjectName("RpcOrthoGcpDock")
        self.session = session
        self.undo_stack = undo_stack
        self.iface = iface
        self._updating = False
        self._syncing = False  # the linked scan and map: a move caused by the other view
        self._main_items: list = []
        self._predicted_pixel = None
        self._task = None
        self._feedback = None
        self._context = None
        self._rpc_raster = ""
        self.last_results: dict = {}
        self._running_id = ""
        self.open_reports = True  # open the HTML report when an algorithm finishes

        self._setup_scan_canvas(self._hit_gcp, self._on_scan_pick, self._on_scan_moved)
        self._setup_table()
        self.linkAction = self.scanBar.addAction(
            QgsApplication.getThemeIcon("/mActionLink.svg"),
            tr("Link to the map: the scan and the main map follow each other"),
        )
        self.linkAction.setToolTip(self.linkAction.text())
        self.linkAction.setCheckable(True)
        self.linkAction.toggled.connect(self.set_linked)

        self.map_canvas = iface.mapCanvas() if iface is not None else None
        self.map_tool = None
        self._previous_map_tool = None
        if self.map_canvas is not None:
            self.map_tool = PointPickTool(self.map_canvas)
            self.map_tool.picked.connect(self._on_map_pick)
            self.map_tool.deactivated.connect(lambda: self.pickMapButton.setChecked(False))

        self.crsWidget = QgsProjectionSelectionWidget(self.crsHost)
        self.crsLayout.addWidget(self.crsWidget)
        self.crsWidget.crsChanged.connect(self._on_crs)
        self.demCombo = QgsMapLayerComboBox(self.demHost)
        self.demCombo.setFilters(QgsMapLayerProxyModel.RasterLayer)
        self.demCombo.setAllowEmptyLayer(True)
        self.demCombo.setLayer(None)
        self.demLayout.addWidget(self.demCombo)
        self.demCombo.layerChanged.connect(self._on_dem)
        self.taskProgress.hide()
        self.gcpTable.horizontalHeader().setStretchLastSection(True)

        self.pickMapButton.toggled.connect(self._on_pick_map_toggled)
        self.deleteButton.clicked.connect(self.delete_selected)
        self.importButton.clicked.connect(self.import_points)
        self.exportButton.clicked.connect(self.export_points)
        self.gcpTable.itemChanged.connect(self._on_item)
        self.gcpTable.itemSelectionChanged.connect(self._on_selection)
        self.rpcButton.clicked.connect(lambda: self.run_algorithm(ALG_RPC))
        self.orthoButton.clicked.connect(lambda: self.run_algorithm(ALG_ORTHO))
        self.cancelButton.clicked.connect(self.cancel_task)
        self._setup_rpc_widgets()
        self._setup_undo(
            (
                (QKeySequence(Qt.Key_Delete), self.delete_selected),
                (QKeySequence(Qt.Key_S), self.pickScanButton.toggle),
                (QKeySequence(Qt.Key_M), self.pickMapButton.toggle),
            )
        )

        self.session.changed.connect(self.refresh)
        self.session.scan_changed.connect(self._on_scan_changed)
        self.session.saved.connect(self._on_saved)
        self._setup_status()
        from .gcp_proposals import ProposalsPanel  # Find more GCPs: proposals to accept or reject

        self.proposals_panel = ProposalsPanel(self)
        # a tab of its own, scrolling: the dock keeps fitting a 768 px screen
        proposals_scroll = QScrollArea(self.lowerTabs)
        proposals_scroll.setObjectName("proposalsScroll")
        proposals_scroll.setWidgetResizable(True)
        proposals_scroll.setFrameShape(QFrame.NoFrame)
        proposals_scroll.setWidget(self.proposals_panel)
        self.lowerTabs.addTab(proposals_scroll, tr("Proposed GCPs"))
        from .ortho_options import OrthoOptions

        self.ortho_options = OrthoOptions(self.lowerTabs)  # resampling, resolution, output file
        self.lowerTabs.addTab(self.ortho_options, tr("Orthorectify"))
        self._on_scan_changed()

    def _setup_rpc_widgets(self) -> None:
        """A raster with RPCs (a satellite scene): the correction model, what the GCP heights are
        and the geoid, and Refine RPC — shown instead of Generate RPC VRT (ui/rpc_scene.py)."""
        self.refineModelCombo = QComboBox(self)
        for key, label in zip(
            ("shift", "shift_drift", "affine"), (tr("shift"), tr("shift and drift"), tr("affine"))
        ):
            self.refineModelCombo.addItem(label, key)
        self.refineModelCombo.setToolTip(
            tr("Correction of the RPC: shift (≥ 1 GCP), shift and drift (≥ 2), affine (≥ 3)")
        )
        self.heightsCombo = QComboBox(self)
        self.heightsCombo.addItem(tr("orthometric heights"), "orthometric")
        self.heightsCombo.addItem(tr("ellipsoidal heights"), "ellipsoidal")
        self.heightsCombo.setToolTip(tr("What the GCP heights are; RPC heights are ellipsoidal"))
        self.geoidEdit = QLineEdit(self)
        self.geoidEdit.setToolTip(tr("Geoid of orthometric heights: a grid (egm96_15.gtx) or a vertical CRS"))
        self.refineButton = QPushButton(tr("Refine RPC"), self)
        self.refineButton.setToolTip(tr("Write the refined RPC as <scene>_refined.vrt with its report"))
        for i, w in enumerate((self.refineModelCombo, self.heightsCombo, self.geoidEdit, self.refineButton)):
            self.actionLayout.insertWidget(i, w)
        self.refineModelCombo.currentIndexChanged.connect(self._on_rpc_choice)
        self.heightsCombo.currentIndexChanged.connect(self._on_rpc_choice)
        self.geoidEdit.editingFinished.connect(self._on_rpc_choice)
        self.refineButton.clicked.connect(lambda: self.run_algorithm(ALG_REFINE))

    def _on_rpc_choice(self, *_args) -> None:
        if self._updating:
            return
        s = self.session
        s.refine_model = self.refineModelCombo.currentData()
        s.rpc_heights = self.heightsCombo.currentData()
        s.rpc_geoid = self.geoidEdit.text().strip()
        s.touch()

    def _show_rpc_widgets(self) -> None:
        s = self.session
        rpc = bool(getattr(s, "rpc_active", False))
        for w in (self.refineModelCombo, self.heightsCombo, self.geoidEdit, self.refineButton):
            w.setVisible(rpc)
        self.rpcButton.setVisible(not rpc)
        if rpc:
            self.refineModelCombo.setCurrentIndex(max(0, self.refineModelCombo.findData(s.refine_model)))
            self.heightsCombo.setCurrentIndex(max(0, self.heightsCombo.findData(s.rpc_heights)))
            self.geoidEdit.setText(s.rpc_geoid or "")
            self.geoidEdit.setEnabled(s.rpc_heights == "orthometric")

    def residual_records(self) -> dict:
        """GCP id → residual (length_px, length_m, dx_m, dy_m, dcol_px, drow_px, blunder): the live
        resection's, or on an RPC scene the refined RPC's (the RPC as given before it can be)."""
        s = self.session
        if getattr(s, "rpc_live", None) is not None:
            return dict(s.rpc_live.residuals)
        res = {}
        if s.resection is not None:
            for r in s.resection.residuals + s.resection.checks:
                res[r.id] = r
        return res

    def set_linked(self, on: bool) -> None:
        """Linked both ways: when the main map pans or zooms, the scan canvas centres on where
        the live orientation sees the map's centre (ground → pixel at the DEM height there, else
        the GCPs' mean height); when the scan pans or zooms, the main map recentres (its scale
        kept) on the ground point of the scan's centre (pixel → ground through the same
        orientation or RPC). Each side's move caused by the other is not sent back
        (`_syncing`), so the two views never chase each other. Nothing moves while there is no
        orientation yet."""
        if self.map_canvas is None:
            return
        if on:
            self.map_canvas.extentsChanged.connect(self.follow_map)
            self.canvas.extentsChanged.connect(self.follow_scan)
            self.follow_map()
        else:
            disconnect_quietly(
                (self.map_canvas.extentsChanged, self.follow_map),
                (self.canvas.extentsChanged, self.follow_scan),
            )

    def _mean_gcp_z(self) -> float:
        zs = [g["z"] for g in self.session.gcps if g.get("z") is not None]
        return sum(zs) / len(zs) if zs else 0.0

    # --- CRS / DEM -----------------------------------------------------------------
    def gcp_crs(self) -> QgsCoordinateReferenceSystem:
        crs = self.crsWidget.crs()
        if crs.isValid():
            return crs
        return QgsProject.instance().crs()

    def gcp_crs_text(self) -> str:
        """The dock's GCP CRS as the session stores a CRS: the authority id, else WKT."""
        crs = self.gcp_crs()
        return crs.authid() or crs.toWkt()

    def _own_crs_field(self) -> str | None:
        """The `crs` of x, y typed or picked in the dock: None when the dock's CRS is the object CRS."""
        text = self.gcp_crs_text()
        return None if text == self.session.crs else text

    def _on_crs(self, crs) -> None:
        """A new GCP CRS (the object CRS): the X, Y of the GCPs in the object CRS are transformed
        into it (one undoable step). GCPs with their own CRS keep it and their coordinates
        untouched; the table shows them transformed into the dock's CRS."""
        if self._updating or not crs.isValid() or crs.authid() == self.session.crs:
            return
        before = self.session.state()
        after = self.session.state()
        after["crs"] = crs.authid() or crs.toWkt()
        old = QgsCoordinateReferenceSystem(self.session.crs) if self.session.crs else None
        if old is not None and old.isValid():
            xf = QgsCoordinateTransform(old, crs, QgsProject.instance())
            for g in after["gcps"]:
                if g.get("crs"):
                    continue  # in its own CRS: nothing to transform
                if g.get("x") is not None and g.get("y") is not None:
                    p = xf.transform(QgsPointXY(g["x"], g["y"]))
                    g["x"], g["y"] = p.x(), p.y()
        self.undo_stack.push(SessionStateCommand(self.session, tr("Change GCP CRS"), before, after))

    def dem_layer(self) -> QgsRasterLayer | None:
        layer = self.demCombo.currentLayer()
        return layer if isinstance(layer, QgsRasterLayer) else None

    def _on_dem(self, layer) -> None:
        if self._updating:
            return
        self.session.dem_layer = layer.id() if layer is not None else ""

    def sample_dem(self, x: float, y: float, crs: str | None = None) -> float | None:
        """Z (DEM units, m) at ground (x, y) given in `crs` (default: the GCP CRS); bilinear; None outside."""
        dem = self.dem_layer()
        if dem is None:
            return None
        src = QgsCoordinateReferenceSystem(crs) if crs else self.gcp_crs()
        xf = QgsCoordinateTransform(src, dem.crs(), QgsProject.instance())
        p = xf.transform(QgsPointXY(x, y))
        return sample_bilinear(dem, p.x(), p.y())

    def map_point_to_gcp_crs(self, point: QgsPointXY) -> QgsPointXY:
        """A main-canvas map point → the chosen GCP CRS."""
        src = self.map_canvas.mapSettings().destinationCrs()
        xf = QgsCoordinateTransform(src, self.gcp_crs(), QgsProject.instance())
        return xf.transform(point)

    # --- display ------------------------------------------------------------------------------
    def _on_scan_changed(self) -> None:
        self.canvas.set_scan(getattr(self.session, "scan_layer", None))
        if hasattr(self, "ortho_options"):
            self.ortho_options.set_default_output(self.default_ortho())
        self._updating = True
        try:
            if self.session.crs:
                self.crsWidget.setCrs(QgsCoordinateReferenceSystem(self.session.crs))
            else:
                self.crsWidget.setCrs(QgsProject.instance().crs())
            if self.session.dem_layer:
                layer = QgsProject.instance().mapLayer(self.session.dem_layer)
                if layer is not None:
                    self.demCombo.setLayer(layer)
        finally:
            self._updating = False
        if self.session.scan_path:
            self.scanInfoLabel.setText(
                tr("Scan {name}: {w} × {h} px").format(
                    name=os.path.basename(self.session.scan_path), w=self.session.width, h=self.session.height
                )
            )
        self.refresh()

    def refresh(self) -> None:
        s = self.session
        self._updating = True
        keep = self.selected_gcp()
        try:
            if s.crs and self.crsWidget.crs().authid() != s.crs:
                self.crsWidget.setCrs(QgsCoordinateReferenceSystem(s.crs))
            self._show_rpc_widgets()
            res = self.residual_records()
            sorting = self.gcpTable.isSortingEnabled()
            self.gcpTable.setSortingEnabled(False)  # rows are filled in session order, then sorted
            self.gcpTable.setRowCount(len(s.gcps))
            dock_crs = self.gcp_crs_text()
            xy_digits = 8 if self.gcp_crs().isGeographic() else 3
            for i, g in enumerate(s.gcps):
                r = res.get(g["id"])
                xy = s.gcp_xy(g, dock_crs)  # the GCP's own CRS → the dock's, for display only
                own = self._own_crs_tip(g, xy)
                cells = {
                    C_ID: g["id"],
                    C_COL: _fmt(g.get("col"), 2),
                    C_ROW: _fmt(g.get("row"), 2),
                    C_X: _fmt(None if xy is None else xy[0], xy_digits),
                    C_Y: _fmt(None if xy is None else xy[1], xy_digits),
                    C_Z: _fmt(g.get("z"), 2),
                    C_ZSRC: z_source_text(g.get("z_source", "")) if g.get("z") is not None else "",
                    C_VPX: _fmt(r.length_px, 2) if r is not None else "",
                    C_VM: _fmt(r.length_m, 3) if r is not None else "",
                    C_DX: _fmt(r.dx_m, 3) if r is not None else "",
                    C_DY: _fmt(r.dy_m, 3) if r is not None else "",
                }
                for c in range(N_COLUMNS):
                    item = _GcpItem(cells.get(c, ""))
                    item.setData(ID_ROLE, g["id"])
                    number = _number(cells.get(c, "")) if c != C_ID else None
                    if number is not None:
                        item.setData(SORT_ROLE, number)
                    if c in (C_USE, C_CHECK):
                        item.setFlags(Qt.ItemIsEnabled | Qt.ItemIsUserCheckable | Qt.ItemIsSelectable)
                        on = g.get("enabled", True) if c == C_USE else g.get("check", False)
                        item.setCheckState(Qt.Checked if on else Qt.Unchecked)
                    elif c in (C_ZSRC, C_VPX, C_VM, C_DX, C_DY):
                        item.setFlags(item.flags() & ~Qt.ItemIsEditable)
                    if r is not None and r.blunder and c == C_VPX:
                        item.setForeground(QColor(220, 0, 0))
                    if own and c in (C_X, C_Y):
                        item.setToolTip(own)
                        item.setForeground(CHECK_COLOR.darker(150))
                    self.gcpTable.setItem(i, c, item)
            self.gcpTable.setSortingEnabled(sorting)
            self._label_rows()
            if keep and s.gcp(keep) is not None:
                self.select_gcp(keep)
        finally:
            self._updating = False
        if getattr(s, "rpc_live", None) is not None:
            self.rmsLabel.setText(s.rpc_live.text or s.rpc_live.error)
            self.rmsLabel.setToolTip("")
        elif s.resection is not None:
            rr = s.resection
            text = tr(
                "RMS {px:.2f} px · {um:.1f} µm · {m:.3f} m on {n} GCPs · scale 1:{scale:.0f} · {sigma0}"
            ).format(
                px=rr.rms_px,
                um=rr.rms_um,
                m=rr.rms_m,
                n=len(rr.residuals),
                scale=rr.scale,
                sigma0=sigma0_text(rr.sigma0_um, rr.redundancy, tr("a 4th GCP")),
            )
            if rr.checks:
                text += " · " + tr("check points RMS {m:.3f} m").format(m=rr.check_rms_m)
            if rr.blunders:
                text += " · " + tr("suspect: {ids}").format(ids=", ".join(rr.blunders))
            cost = s.solution.frame_cost if s.solution is not None else None
            tip = ""
            if cost and cost["max_gsd"] > cost["warn_above_gsd"]:
                text += " · " + tr(
                    "WARNING: the flat frame misplaces this photo by up to {m:.2f} m = {gsd:.2f} GSD"
                ).format(m=cost["max_m"], gsd=cost["max_gsd"])
                tip = "\n".join(w for w in s.warnings if "flat projected frame" in w)
            self.rmsLabel.setText(text)
            self.rmsLabel.setToolTip(tip)
        else:
            self.rmsLabel.setText(s.resection_error or s.interior_error)
        if hasattr(self, "_rms_fit"):
            self._rms_fit.fit()
        self._draw()

    def _own_crs_tip(self, g: dict, xy) -> str:
        """Tooltip of the X, Y cells of a GCP kept in a CRS other than the dock's ('' otherwise)."""
        own = g.get("crs")
        if not own or own == self.gcp_crs_text():
            return ""
        crs = QgsCoordinateReferenceSystem(own)
        name = crs.userFriendlyIdentifier() if crs.isValid() else own
        if xy is None:
            return tr(
                "Kept in its own CRS {crs}: x {x}, y {y}; it cannot be transformed into the dock's CRS."
            ).format(crs=name, x=g.get("x"), y=g.get("y"))
        return tr(
            "Kept in its own CRS {crs}: x {x}, y {y}; shown here in the dock's CRS. "
            "Typing X or Y stores the point in the dock's CRS."
        ).format(crs=name, x=g.get("x"), y=g.get("y"))

    def _draw(self) -> None:
        s = self.session
        c = self.canvas
        for group in ("gcps", "residuals", "predicted"):
            c.clear_marks(group)
        res = self.residual_records()
        exaggeration = residual_exaggeration(s.width, s.height, _rms_px(s))
        shown = any(g.get("col") is not None and g["id"] in res for g in s.gcps)
        c.residual_scale.set_exaggeration(exaggeration if shown else None)
        for g in s.gcps:
            if g.get("col") is None:
                continue
            color = CHECK_COLOR if g.get("check") else GCP_COLOR
            c.add_mark("gcps", g["col"], g["row"], g["id"], color)
            v = s.rpc_live.vendor.get(g["id"]) if getattr(s, "rpc_live", None) is not None else None
            if v is not None and s.rpc_live.result is not None and math.isfinite(v.dcol_px):
                # an RPC scene: the RPC as given (grey) beside the refined residual (red)
                c.add_vector("residuals", g["col"], g["row"], v.dcol_px * exaggeration,
                             v.drow_px * exaggeration, VENDOR_COLOR)  # fmt: skip
            r = res.get(g["id"])
            if r is not None and math.isfinite(r.dcol_px) and math.isfinite(r.drow_px):
                c.add_vector(
                    "residuals",
                    g["col"],
                    g["row"],
                    r.dcol_px * exaggeration,
                    r.drow_px * exaggeration,
                    RESIDUAL_COLOR,
                )
        sel = s.gcp(self.selected_gcp()) if self.selected_gcp() else None
        if sel is None or sel.get("col") is not None:
            self._predicted_pixel = None  # the guided point has been placed (or deselected)
        if self._predicted_pixel is not None:
            c.add_mark(
                "predicted",
                *self._predicted_pixel,
                tr("expected"),
                PREDICTED,
                icon=QgsVertexMarker.ICON_CIRCLE,
            )
        self._draw_main(res)

    def _draw_main(self, res: dict) -> None:
        if self.map_canvas is None:
            return
        for item in self._main_items:
            self.map_canvas.scene().removeItem(item)
        self._main_items = []
        xf = QgsCoordinateTransform(
            self.gcp_crs(), self.map_canvas.mapSettings().destinationCrs(), QgsProject.instance()
        )
        exaggeration = 20.0
        dock_crs = self.gcp_crs_text()
        for g in self.session.gcps:
            xy = self.session.gcp_xy(g, dock_crs)
            if xy is None:
                continue
            try:
                p = xf.transform(QgsPointXY(*xy))
            except Exception:
                continue
            m = QgsVertexMarker(self.map_canvas)
            m.setCenter(p)
            m.setColor(CHECK_COLOR if g.get("check") else GCP_COLOR)
            m.setIconSize(12)
            m.setPenWidth(2)
            self._main_items.append(m)
            r = res.get(g["id"])
            if r is not None and math.isfinite(r.dx_m) and math.isfinite(r.dy_m):
                band = QgsRubberBand(self.map_canvas, QgsWkbTypes.LineGeometry)
                band.setColor(RESIDUAL_COLOR)
                band.setWidth(2)
                end = xf.transform(QgsPointXY(xy[0] + r.dx_m * exaggeration, xy[1] + r.dy_m * exaggeration))
                band.addPoint(p, False)
                band.addPoint(end, True)
                self._main_items.append(band)

    def _on_saved(self, path: str) -> None:
        self.saveLabel.setText(tr("Saved {file}").format(file=os.path.basename(path)))

    def _message_label(self):
        return self.saveLabel

    def cleanup(self) -> None:
        """Called by the plugin's unload: restore the map tool, remove markers, stop tasks."""
        self._cleanup_status()
        self.proposals_panel.cleanup()
        disconnect_quietly(
            (self.session.changed, self.refresh),
            (self.session.scan_changed, self._on_scan_changed),
            (self.session.saved, self._on_saved),
        )
        self.pickMapButton.setChecked(False)
        if self.map_canvas is not None:
            if self.map_tool is not None and self.map_canvas.mapTool() is self.map_tool:
                self.map_canvas.unsetMapTool(self.map_tool)
            for item in self._main_items:
                self.map_canvas.scene().removeItem(item)
        self._main_items = []
        if self._feedback is not None:
            disconnect_quietly((self._feedback.progressChanged, self._on_task_progress))
            self._feedback.cancel()
        if self._task is not None:
            disconnect_quietly((self._task.executed, self._on_task_executed))
            self._task = None
        self.linkAction.setChecked(False)
        self.scanBar.cleanup()
        self.canvas.cleanup()
