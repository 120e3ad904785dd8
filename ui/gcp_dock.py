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

import dataclasses
import math
import os

from qgis.core import (
    QgsApplication,
    QgsCoordinateReferenceSystem,
    QgsCoordinateTransform,
    QgsMapLayerProxyModel,
    QgsPointXY,
    QgsProcessingAlgRunnerTask,
    QgsProcessingContext,
    QgsProcessingFeedback,
    QgsProject,
    QgsRasterLayer,
    QgsRectangle,
    QgsWkbTypes,
)
from qgis.gui import QgsMapLayerComboBox, QgsProjectionSelectionWidget, QgsRubberBand, QgsVertexMarker
from qgis.PyQt import uic
from qgis.PyQt.QtCore import QCoreApplication, Qt
from qgis.PyQt.QtGui import QColor, QKeySequence
from qgis.PyQt.QtWidgets import (
    QComboBox,
    QDockWidget,
    QFileDialog,
    QFrame,
    QHeaderView,
    QInputDialog,
    QLineEdit,
    QMenu,
    QPushButton,
    QScrollArea,
    QTableWidgetItem,
)

from .commands import AddGcpCommand, DeleteGcpCommand, EditGcpCommand, SessionStateCommand
from .dock_base import ScanDockMixin, disconnect_quietly, natural_key, nearest_id, sigma0_text
from .dock_base import fmt_number as _fmt
from .dock_base import parse_number as _number
from .scan_canvas import RESIDUAL_COLOR as SCAN_RESIDUAL_COLOR
from .scan_canvas import PointPickTool, map_to_pixel, residual_exaggeration, xy_to_pixel

FORM_CLASS, _ = uic.loadUiType(os.path.join(os.path.dirname(__file__), "gcp_dock.ui"))

GCP_COLOR = QColor(0, 200, 255)
CHECK_COLOR = QColor(255, 140, 0)
RESIDUAL_COLOR = SCAN_RESIDUAL_COLOR  # magenta, readable next to the cyan/orange marks
PREDICTED = QColor(255, 230, 0)
VENDOR_COLOR = QColor(150, 150, 150)  # residuals of an RPC as given, before refinement
(C_ID, C_COL, C_ROW, C_X, C_Y, C_Z, C_ZSRC, C_USE, C_CHECK, C_VPX, C_VM, C_DX, C_DY) = range(13)
N_COLUMNS = 13
ID_ROLE = Qt.UserRole + 1  # the GCP id on every cell: rows stay tied to their GCP when sorted
SORT_ROLE = Qt.UserRole + 2  # the number a numeric column sorts by
ALG_RPC = "rpcortho:generaterpcvrt"
ALG_ORTHO = "rpcortho:orthorectify"
ALG_REFINE = "rpcortho:refinerpc"


def tr(text: str) -> str:
    return QCoreApplication.translate("GcpDock", text)


def sample_bilinear(layer: QgsRasterLayer, x: float, y: float, band: int = 1) -> float | None:
    """Bilinear value of `layer` at (x, y) in the layer's CRS; None outside or on no-data.

    Pixel centres are at (i + 0.5) pixel sizes from the raster's corner (GDAL).
    """
    provider = layer.dataProvider()
    ext = layer.extent()
    w, h = layer.width(), layer.height()
    if w < 1 or h < 1:
        return None
    sx = ext.width() / w
    sy = ext.height() / h
    u = (x - ext.xMinimum()) / sx - 0.5
    v = (ext.yMaximum() - y) / sy - 0.5
    if u < -0.5 or v < -0.5 or u > w - 0.5 or v > h - 0.5:
        return None
    i0 = min(max(int(math.floor(u)), 0), max(w - 2, 0))
    j0 = min(max(int(math.floor(v)), 0), max(h - 2, 0))
    nw, nh = min(2, w), min(2, h)
    rect = QgsRectangle(
        ext.xMinimum() + i0 * sx,
        ext.yMaximum() - (j0 + nh) * sy,
        ext.xMinimum() + (i0 + nw) * sx,
        ext.yMaximum() - j0 * sy,
    )
    block = provider.block(band, rect, nw, nh)
    vals = []
    for j in range(nh):
        for i in range(nw):
            if block.isNoData(j, i):
                return None
            vals.append(block.value(j, i))
    fu = min(max(u - i0, 0.0), 1.0) if nw == 2 else 0.0
    fv = min(max(v - j0, 0.0), 1.0) if nh == 2 else 0.0
    if nw == 1 and nh == 1:
        return float(vals[0])
    if nw == 1:
        return float(vals[0] * (1 - fv) + vals[1] * fv)
    if nh == 1:
        return float(vals[0] * (1 - fu) + vals[1] * fu)
    top = vals[0] * (1 - fu) + vals[1] * fu
    bottom = vals[2] * (1 - fu) + vals[3] * fu
    return float(top * (1 - fv) + bottom * fv)


class _GcpItem(QTableWidgetItem):
    """A cell that sorts numerically when it has a number (SORT_ROLE), else by its text;
    empty cells last."""

    def __lt__(self, other) -> bool:
        a, b = self.data(SORT_ROLE), other.data(SORT_ROLE)
        if a is not None or b is not None:
            if a is None or b is None:
                return b is None and a is not None
            return float(a) < float(b)
        return natural_key(self.text()) < natural_key(other.text())


def z_source_text(z_source: str) -> str:
    """The table's words for a GCP's `z_source` (project-format.md): typed, from the GCP file,
    or sampled from the DEM layer named."""
    if z_source.startswith("dem:"):
        return tr("DEM {name}").format(name=z_source[4:])
    return {"manual": tr("typed"), "gcp file": tr("GCP file")}.get(z_source, z_source)


class GcpDock(ScanDockMixin, QDockWidget, FORM_CLASS):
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

    def _setup_table(self) -> None:
        """Sortable by any column (numbers as numbers); the GCP ids in the row header, which stays
        in view however far the table is scrolled (the Id column itself is hidden: rename from the
        context menu or by double-clicking the id); a context menu per GCP."""
        t = self.gcpTable
        t.setColumnHidden(C_ID, True)
        t.verticalHeader().setSectionResizeMode(QHeaderView.ResizeToContents)
        t.verticalHeader().setToolTip(tr("GCP id: double-click to rename"))
        t.verticalHeader().sectionDoubleClicked.connect(lambda row: self.rename_gcp(self.gcp_id_at(row)))
        t.horizontalHeader().setSortIndicator(-1, Qt.AscendingOrder)
        t.setSortingEnabled(True)
        t.setContextMenuPolicy(Qt.CustomContextMenu)
        t.customContextMenuRequested.connect(self._table_menu)
        t.verticalHeader().setContextMenuPolicy(Qt.CustomContextMenu)
        t.verticalHeader().customContextMenuRequested.connect(self._table_menu)
        t.doubleClicked.connect(lambda index: self.zoom_to_gcp(self.gcp_id_at(index.row())))
        t.model().layoutChanged.connect(self._label_rows)  # after a sort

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

    def follow_map(self) -> None:
        if self._syncing or self.map_canvas is None or self.session.scan_path is None:
            return
        try:
            p = self.map_point_to_gcp_crs(self.map_canvas.extent().center())
        except Exception:  # noqa: BLE001 - a map centre outside the GCP CRS's area: nothing to follow
            return
        z = self.sample_dem(p.x(), p.y())
        if z is None:
            z = self._mean_gcp_z()
        pixel = self.session.predict_gcp_pixel(p.x(), p.y(), z)
        if pixel is not None:
            self._syncing = True
            try:
                self.canvas.setCenter(QgsPointXY(pixel[0], -pixel[1]))
                self.canvas.refresh()
            finally:
                self._syncing = False

    def scan_point_to_ground(self, col: float, row: float):
        """(x, y) in the dock's GCP CRS of scan pixel (col, row) through the live orientation
        (or RPC), on the DEM when one is chosen (else the GCPs' mean height), or None. Solved
        by Gauss-Newton on `predict_gcp_pixel` (ground → pixel, the one model the dock draws
        with), so it is the exact inverse of what the scan shows: converged to 0.01 px."""
        crs = self.gcp_crs_text()
        known = [xy for xy in (self.session.gcp_xy(g, crs) for g in self.session.gcps) if xy is not None]
        if not known:
            return None
        x = sum(p[0] for p in known) / len(known)
        y = sum(p[1] for p in known) / len(known)
        spread = max(max(p[0] for p in known) - min(p[0] for p in known), 1e-9)
        h = max(spread * 1e-5, 1e-9)  # the finite-difference step: ~1e-5 of the GCPs' spread
        z0 = self._mean_gcp_z()
        for _ in range(20):
            z = self.sample_dem(x, y)
            z = z0 if z is None else z
            p0 = self.session.predict_gcp_pixel(x, y, z)
            px = self.session.predict_gcp_pixel(x + h, y, z)
            py = self.session.predict_gcp_pixel(x, y + h, z)
            if p0 is None or px is None or py is None:
                return None
            a, b = (px[0] - p0[0]) / h, (py[0] - p0[0]) / h
            c, d = (px[1] - p0[1]) / h, (py[1] - p0[1]) / h
            det = a * d - b * c
            if not math.isfinite(det) or det == 0.0:
                return None
            ec, er = col - p0[0], row - p0[1]
            x += (d * ec - b * er) / det
            y += (a * er - c * ec) / det
            if math.hypot(ec, er) < 0.01:
                return x, y
        return None

    def follow_scan(self) -> None:
        """The main map recentres (scale kept) on the ground point of the scan canvas's centre."""
        if self._syncing or self.map_canvas is None or self.session.scan_path is None:
            return
        c = self.canvas.extent().center()
        ground = self.scan_point_to_ground(c.x(), -c.y())
        if ground is None:
            return
        xf = QgsCoordinateTransform(
            self.gcp_crs(), self.map_canvas.mapSettings().destinationCrs(), QgsProject.instance()
        )
        try:
            p = xf.transform(QgsPointXY(*ground))
        except Exception:  # noqa: BLE001 - outside the map CRS's area: the map stays
            return
        self._syncing = True
        try:
            self.map_canvas.setCenter(p)
            self.map_canvas.refresh()
        finally:
            self._syncing = False

    def _label_rows(self, *_args) -> None:
        """The row header shows each row's GCP id (rows move when sorted, header items do not)."""
        for row in range(self.gcpTable.rowCount()):
            gid = self.gcp_id_at(row)
            item = self.gcpTable.verticalHeaderItem(row)
            if item is None:
                self.gcpTable.setVerticalHeaderItem(row, QTableWidgetItem(gid))
            elif item.text() != gid:
                item.setText(gid)

    def original_order(self) -> None:
        """The rows in the session's order (the order the GCPs were made or imported)."""
        self.gcpTable.horizontalHeader().setSortIndicator(-1, Qt.AscendingOrder)
        self.refresh()

    def _table_menu(self, pos) -> None:
        sender = self.sender()
        row = sender.logicalIndexAt(pos) if isinstance(sender, QHeaderView) else self.gcpTable.rowAt(pos.y())
        gid = self.gcp_id_at(row) if row >= 0 else ""
        menu = self.table_menu(gid)
        menu.exec_(
            sender.mapToGlobal(pos)
            if isinstance(sender, QHeaderView)
            else self.gcpTable.viewport().mapToGlobal(pos)
        )

    def table_menu(self, gid: str) -> QMenu:
        """The context menu of GCP `gid` ('' for the table's own entries only)."""
        menu = QMenu(self)
        if gid:
            self.select_gcp(gid)
            menu.addAction(tr("Zoom to {id}").format(id=gid), lambda: self.zoom_to_gcp(gid))
            menu.addAction(tr("Recenter on {id}").format(id=gid), lambda: self.zoom_to_gcp(gid, zoom=False))
            menu.addAction(tr("Rename {id}…").format(id=gid), lambda: self.rename_gcp(gid))
            menu.addAction(tr("Delete {id}").format(id=gid), self.delete_selected)
            menu.addSeparator()
        menu.addAction(tr("Original order"), self.original_order)
        return menu

    def zoom_to_gcp(self, gid: str, zoom: bool = True) -> None:
        """Show GCP `gid` in the middle of the scan canvas and of the main map: zoomed in
        (`zoom`: 200 px of the scan around it, the main map at 1:5000 or closer) or at the
        present scale (recenter)."""
        g = self.session.gcp(gid) if gid else None
        if g is None:
            return
        if g.get("col") is not None:
            if zoom:
                self.canvas.zoom_to_pixel(g["col"], g["row"], half_width_px=100.0)
            else:
                self.canvas.setCenter(QgsPointXY(g["col"], -g["row"]))
                self.canvas.refresh()
        xy = self.session.gcp_xy(g, self.gcp_crs_text())
        if self.map_canvas is not None and xy is not None:
            xf = QgsCoordinateTransform(
                self.gcp_crs(), self.map_canvas.mapSettings().destinationCrs(), QgsProject.instance()
            )
            try:
                p = xf.transform(QgsPointXY(*xy))
            except Exception:  # noqa: BLE001 - outside the map CRS's area: the scan view is enough
                return
            if self.map_canvas.extent().isEmpty():  # nothing shown yet: an extent to centre
                self.map_canvas.setExtent(QgsRectangle(p.x() - 1, p.y() - 1, p.x() + 1, p.y() + 1))
                zoom = True
            self.map_canvas.setCenter(p)
            if zoom and self.map_canvas.scale() > 5000.0:
                self.map_canvas.zoomScale(5000.0)
            self.map_canvas.refresh()

    def rename_gcp(self, gid: str, new: str | None = None) -> bool:
        """Give GCP `gid` the id `new` (asked for when None); refused if taken or empty."""
        if not gid or self.session.gcp(gid) is None:
            return False
        if new is None:
            new, ok = QInputDialog.getText(
                self, tr("Rename GCP"), tr("New id of {id}:").format(id=gid), text=gid
            )
            if not ok:
                return False
        new = new.strip()
        if not new or new == gid:
            return False
        if self.session.gcp(new) is not None:
            self._message(tr("The id {id} is taken by another GCP.").format(id=new), error=True)
            return False
        self.undo_stack.push(EditGcpCommand(self.session, gid, tr("Rename GCP"), id=new))
        self.select_gcp(new)
        return True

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

    # --- picking ---------------------------------------------------------------------
    def selected_gcp(self) -> str:
        model = self.gcpTable.selectionModel()
        rows = model.selectedRows() if model is not None else []
        if not rows:
            return ""
        gid = self.gcp_id_at(rows[0].row())
        return gid if self.session.gcp(gid) is not None else ""

    def gcp_id_at(self, row: int) -> str:
        """The id of the GCP shown in table row `row` (the table may be sorted); '' if none."""
        item = self.gcpTable.item(row, C_ID)
        return (item.data(ID_ROLE) or "") if item is not None else ""

    def gcp_row(self, gid: str) -> int:
        """The table row that shows GCP `gid` (-1 if none)."""
        for row in range(self.gcpTable.rowCount()):
            if self.gcp_id_at(row) == gid:
                return row
        return -1

    def selected_pixel(self):
        g = self.session.gcp(self.selected_gcp()) if self.selected_gcp() else None
        if g is not None and g.get("col") is not None:
            return g["col"], g["row"]
        return self._predicted_pixel

    def select_gcp(self, gid: str) -> None:
        row = self.gcp_row(gid)
        if row >= 0:
            self.gcpTable.selectRow(row)

    def _on_scan_pick(self, x: float, y: float) -> None:
        if not self.pickScanButton.isChecked() or self.session.scan_path is None:
            return
        col, row = xy_to_pixel(x, y)
        if self._inside_scan(col, row):
            self.place_on_scan(col, row)

    def place_on_scan(self, col: float, row: float) -> str:
        """Give the selected GCP its pixel if it has none, else add a new GCP. Returns its id."""
        gid = self.selected_gcp()
        g = self.session.gcp(gid) if gid else None
        if g is not None and g.get("col") is None:
            self.undo_stack.push(EditGcpCommand(self.session, gid, tr("Place GCP on scan"), col=col, row=row))
        else:
            gid = self.session.new_gcp_id()
            self.undo_stack.push(AddGcpCommand(self.session, {"id": gid, "col": col, "row": row}))
            self.select_gcp(gid)
            if self.map_tool is not None:
                self.pickMapButton.setChecked(True)
        return gid

    def _on_scan_moved(self, gid: str, x: float, y: float) -> None:
        col, row = xy_to_pixel(x, y)
        if not self._inside_scan(col, row):
            self.refresh()
            return
        self.undo_stack.push(EditGcpCommand(self.session, gid, tr("Move GCP"), col=col, row=row))

    def _hit_gcp(self, point, tolerance: float) -> str:
        col, row = map_to_pixel(point)
        placed = ((g["id"], g["col"], g["row"]) for g in self.session.gcps if g.get("col") is not None)
        return nearest_id(placed, col, row, tolerance)

    def _on_pick_map_toggled(self, on: bool) -> None:
        if self.map_canvas is None or self.map_tool is None:
            return
        if on:
            if self.map_canvas.mapTool() is not self.map_tool:
                self._previous_map_tool = self.map_canvas.mapTool()
                self.map_canvas.setMapTool(self.map_tool)
        elif self.map_canvas.mapTool() is self.map_tool:
            self.map_canvas.unsetMapTool(self.map_tool)
            if self._previous_map_tool is not None:
                try:
                    self.map_canvas.setMapTool(self._previous_map_tool)
                except RuntimeError:
                    pass
            self._previous_map_tool = None

    def _on_map_pick(self, x: float, y: float) -> None:
        """One ground click: place it, then give the main map its previous tool back (Pick on
        map off), so that later clicks on the map pan or select as before instead of adding
        ground-only GCPs."""
        p = self.map_point_to_gcp_crs(QgsPointXY(x, y))
        try:
            self.place_on_ground(p.x(), p.y())
        finally:
            self.pickMapButton.setChecked(False)

    def place_on_ground(self, x: float, y: float, z: float | None = None) -> str:
        """Ground (x, y[, z]) in the GCP CRS for the selected GCP, or a new one (guided)."""
        z_source = "manual"
        if z is None:
            z = self.sample_dem(x, y)
            if z is not None:
                dem = self.dem_layer()
                z_source = "dem:" + dem.name()
        gid = self.selected_gcp()
        g = self.session.gcp(gid) if gid else None
        fields = {"x": x, "y": y, "crs": self._own_crs_field()}
        if z is not None:
            fields.update(z=z, z_source=z_source)
        if g is not None and g.get("x") is None:
            self.undo_stack.push(EditGcpCommand(self.session, gid, tr("Place GCP on map"), **fields))
        else:
            gid = self.session.new_gcp_id()
            self.undo_stack.push(AddGcpCommand(self.session, dict(fields, id=gid)))
            self.select_gcp(gid)
            self.show_prediction(gid)
        return gid

    def show_prediction(self, gid: str) -> None:
        """Guided picking: mark and zoom to where the resection expects the GCP on the scan."""
        g = self.session.gcp(gid)
        self._predicted_pixel = None
        if g is None or g.get("x") is None or g.get("col") is not None:
            return
        z = g.get("z")
        if z is None:
            zs = [p["z"] for p in self.session.gcps if p.get("z") is not None]
            z = sum(zs) / len(zs) if zs else 0.0
        xy = self.session.gcp_xy(g)
        pred = self.session.predict_gcp_pixel(xy[0], xy[1], z) if xy is not None else None
        if pred is not None:
            self._predicted_pixel = pred
            self.canvas.zoom_to_pixel(*pred, half_width_px=max(100.0, 0.03 * self.session.width))
            self._draw()

    def delete_selected(self) -> None:
        gid = self.selected_gcp()
        if gid:
            self.undo_stack.push(DeleteGcpCommand(self.session, gid))

    # --- table -------------------------------------------------------------------------
    def _on_item(self, item: QTableWidgetItem) -> None:
        g = None if self._updating else self.session.gcp(item.data(ID_ROLE) or "")
        if g is None:
            return
        gid, c = g["id"], item.column()
        if c in (C_USE, C_CHECK):
            key = "enabled" if c == C_USE else "check"
            value = item.checkState() == Qt.Checked
            if bool(g.get(key)) != value:
                self.undo_stack.push(EditGcpCommand(self.session, gid, tr("Edit GCP"), **{key: value}))
            return
        text = item.text().strip()
        if c == C_ID:
            if text and text != gid and self.session.gcp(text) is None:
                self.undo_stack.push(EditGcpCommand(self.session, gid, tr("Rename GCP"), id=text))
            else:
                self.refresh()
            return
        key = {C_COL: "col", C_ROW: "row", C_X: "x", C_Y: "y", C_Z: "z"}.get(c)
        value = _number(text)
        if key is None or (value is None and text):
            self.refresh()
            return
        fields = {key: value}
        if key in ("col", "row") and value is not None:
            col = value if key == "col" else g.get("col")
            row = value if key == "row" else g.get("row")
            if not self._inside_scan(0.0 if col is None else col, 0.0 if row is None else row):
                self.refresh()
                return
        if key == "z":
            fields["z_source"] = "manual"
        if key in ("x", "y"):
            # typed in the dock's CRS: a GCP kept in its own CRS is stored in the dock's CRS from now on
            own = self._own_crs_field()
            if (g.get("crs") or None) != own:
                xy = self.session.gcp_xy(g, self.gcp_crs_text())
                other = "y" if key == "x" else "x"
                fields[other] = None if xy is None else xy[1 if other == "y" else 0]
                fields["crs"] = own
        if key in ("x", "y") and value is not None and g.get("z") is None:
            x = fields.get("x", g.get("x"))
            y = fields.get("y", g.get("y"))
            if x is not None and y is not None:
                z = self.sample_dem(x, y)
                if z is not None:
                    fields.update(z=z, z_source="dem:" + self.dem_layer().name())
        self.undo_stack.push(EditGcpCommand(self.session, gid, tr("Edit GCP"), **fields))

    def _on_selection(self) -> None:
        gid = self.selected_gcp()
        if gid:
            self.show_prediction(gid)
        self._draw()

    # --- import / export ----------------------------------------------------------------
    def import_points(self, path: str | None = None) -> int:
        from ..core import project as cp

        if not path:
            path, _ = QFileDialog.getOpenFileName(
                self, tr("Import GCPs"), "", tr("GCP files (*.points *.csv);;All files (*)")
            )
        if not path:
            return 0
        try:
            if path.lower().endswith(".points"):
                pf = cp.read_georeferencer_points(path)
                points = pf.gcps
            else:
                points = cp.read_gcp_csv(path)
        except Exception as e:
            self._message(tr("The GCP file cannot be read: {error}").format(error=e), error=True)
            return 0
        before = self.session.state()
        after = self.session.state()
        used = {g["id"] for g in after["gcps"]}
        for p in points:
            gid = p.id if p.id not in used else f"{p.id}_{len(used) + 1}"
            used.add(gid)
            z, zsrc = p.z, p.z_source
            if z is not None and zsrc == "manual":
                zsrc = "gcp file"  # read from the file, not typed: the format's word for it
            if z is None:
                z = self.sample_dem(p.x, p.y, p.crs)
                zsrc = "dem:" + self.dem_layer().name() if z is not None else "manual"
            after["gcps"].append(
                {
                    "id": gid,
                    "col": p.col,
                    "row": p.row,
                    "x": p.x,
                    "y": p.y,
                    "z": z,
                    "z_source": zsrc,
                    "enabled": p.enabled,
                    "check": p.check,
                    "crs": p.crs,  # the file's CRS (`.points` #CRS:, CSV crs column); None: the object CRS
                }
            )
        self.undo_stack.push(SessionStateCommand(self.session, tr("Import GCPs"), before, after))
        return len(points)

    def export_points(self, path: str | None = None) -> str:
        from ..core import project as cp

        if self.session.scan_path is None or not self.session.gcps:
            self._message(tr("Nothing to export: open a scan and place GCPs first."), error=True)
            return ""
        if not path:
            path, _ = QFileDialog.getSaveFileName(
                self, tr("Export GCPs"), "", tr("Georeferencer points (*.points);;CSV (*.csv)")
            )
        if not path:
            return ""
        from ..core import files as cfiles

        gcps = self.session.to_project().gcps
        dem = self.dem_layer()
        inputs = [
            ("scan", self.session.scan_path),
            ("project", self.session.project_path),
            ("project backup", self.session.project_path and self.session.project_path + ".bak"),
            ("DEM", dem.source() if dem is not None else None),
        ]
        try:
            cfiles.check_outputs([("GCP export", path)], inputs, rasters=("scan", "DEM"))
            if path.lower().endswith(".csv"):
                cp.write_gcp_csv(path, gcps)  # each GCP with its own CRS (crs column)
            else:
                res = {}
                if self.session.resection is not None:
                    for r in self.session.resection.residuals + self.session.resection.checks:
                        res[r.id] = (r.dcol_px, -r.drow_px)
                crs = self.gcp_crs_text()
                cp.write_georeferencer_points(path, self._in_crs(gcps, crs), crs, res)
        except Exception as e:
            self._message(tr("GCPs not exported: {error}").format(error=e), error=True)
            return ""
        self._message(tr("Exported {n} GCPs to {path}").format(n=len(gcps), path=path))
        return path

    def _in_crs(self, gcps, crs: str) -> list:
        """`ControlPoint`s with x, y transformed into `crs` (a `.points` file has one map CRS)."""
        out = []
        for g in gcps:
            xy = self.session.gcp_xy({"x": g.x, "y": g.y, "crs": g.crs}, crs)
            if xy is None:
                raise ValueError(
                    tr("GCP {id} cannot be transformed from {src} to {dst}").format(
                        id=g.id, src=g.crs or self.session.crs, dst=crs
                    )
                )
            # the Georeferencer has no check points: a check point is written with enable=0, so
            # that it never enters a transformation fitted from the file
            out.append(dataclasses.replace(g, x=xy[0], y=xy[1], crs=None, enabled=g.enabled and not g.check))
        return out

    # --- processing actions ---------------------------------------------------------------
    def rpc_raster(self) -> str:
        """The raster with RPCs made by "Generate RPC VRT" for this scan ('' if none yet); on an
        RPC scene the refined VRT (Refine RPC), else the scene itself."""
        if self._rpc_raster and os.path.exists(self._rpc_raster):
            return self._rpc_raster
        if getattr(self.session, "rpc_active", False):
            refined = self.default_refined_vrt()
            return refined if os.path.exists(refined) else self.session.scan_path
        guess = self.default_rpc_vrt()
        if guess and os.path.exists(guess):
            return guess
        return ""

    def default_rpc_vrt(self) -> str:
        """Where Generate RPC VRT writes for this scan: the scan's base name beside the project
        file (the project is beside the scan, so: beside the scan); '' without a scan."""
        if not (self.session.scan_path and self.session.project_path):
            return ""
        folder = os.path.dirname(os.path.abspath(self.session.project_path))
        return os.path.join(folder, os.path.splitext(os.path.basename(self.session.scan_path))[0] + ".vrt")

    def default_refined_vrt(self) -> str:
        """Where Refine RPC writes for this scene: ``<scene>_refined.vrt`` beside it."""
        return os.path.splitext(self.session.scan_path)[0] + "_refined.vrt" if self.session.scan_path else ""

    def refine_parameters(self) -> dict:
        """Refine RPC's parameters from the session: the scene, its GCPs (a CSV of the enabled
        GCPs in the system temporary folder, each in its own CRS), the dock's CRS, DEM, heights,
        geoid and model, the dock's own output (marked with the project)."""
        import tempfile

        from ..core import project as pj

        s = self.session
        gcps = [g for g in s.to_project().gcps if g.enabled]
        fd, csv = tempfile.mkstemp(prefix="rpcortho_gcps_", suffix=".csv")
        os.close(fd)
        pj.write_gcp_csv(csv, gcps)
        self._temp_csv = csv
        params = {
            "INPUT": s.scan_path, "GCPS": csv, "GCP_CRS": QgsCoordinateReferenceSystem(s.crs),
            "HEIGHTS": 0 if s.rpc_heights == "orthometric" else 1, "GEOID": s.rpc_geoid or "",
            "MODEL": ("shift", "shift_drift", "affine").index(s.refine_model),
            "OUTPUT": self.default_refined_vrt(), "OWNER_PROJECT": s.project_path,
        }  # fmt: skip
        dem = self.dem_layer()
        if dem is not None:
            params["DEM"] = dem.source()
        return params

    def _drop_temp_csv(self) -> None:
        """Remove Refine RPC's temporary GCP file (`refine_parameters`), if any."""
        if getattr(self, "_temp_csv", None):
            try:
                os.remove(self._temp_csv)
            except OSError:
                pass
            self._temp_csv = None

    def default_ortho(self) -> str:
        """Where Orthorectify writes for this scan: ``<scan>_ortho.tif`` beside it."""
        return os.path.splitext(self.session.scan_path)[0] + "_ortho.tif" if self.session.scan_path else ""

    def algorithm_parameters(self, alg) -> dict:
        """The algorithm's parameters from the session: the autosaved project, the DEM,
        the RPC raster (Orthorectify's input), the GCP CRS as the ortho's CRS and the dock's
        own output paths (`default_rpc_vrt`, `default_ortho`); OVERWRITE is never set here
        (see `_replace_own_output`)."""
        names = {p.name() for p in alg.parameterDefinitions()}
        params = {}
        dem = self.dem_layer()
        if "PROJECT" in names:
            params["PROJECT"] = self.session.project_path
        if "DEM" in names and dem is not None:
            params["DEM"] = dem.source()
        if "INPUT" in names and "PROJECT" not in names:
            params["INPUT"] = self.rpc_raster()
        if "TARGET_CRS" in names and self.session.crs:
            params["TARGET_CRS"] = QgsCoordinateReferenceSystem(self.session.crs)
        if "OUTPUT" in names and "PROJECT" in names and self.default_rpc_vrt():
            params["OUTPUT"] = self.default_rpc_vrt()
        if "OUTPUT" in names and "INPUT" in params and self.session.scan_path:
            params["OUTPUT"] = self.default_ortho()
        if alg.name() == "orthorectify" and self.session.scan_path:
            params.update(self.ortho_options.parameters(self.default_ortho()))  # the options tab
        return params

    def _replace_own_output(self, alg, params: dict) -> bool:
        """An existing output of the dock is replaced only when the dock made it for this very
        project (core.files.paths.is_own_output: its RPCORTHO_PROJECT metadata names the project
        file); the previous version is kept as ``<output>.bak`` first.  Any other existing file
        is left untouched: a message, False."""
        from ..core import OrientationError
        from ..core import files as cfiles

        out = params.get("OUTPUT")
        if not out or not os.path.exists(out):
            return True
        if not cfiles.is_own_output(out, self.session.project_path):
            self._message(
                tr(
                    "{path} exists and was not written by RPC Ortho for this project: it was left "
                    "untouched. Rename or move it, then press again."
                ).format(path=out),
                error=True,
            )
            return False
        try:
            dem = self.dem_layer()
            inputs = [
                ("scan", self.session.scan_path),
                ("project", self.session.project_path),
                ("DEM", dem.source() if dem is not None else None),
                ("INPUT", params.get("INPUT")),
            ]
            cfiles.keep_backup(out, inputs, rasters=("scan", "DEM", "INPUT"))
        except OrientationError as e:
            self._message(str(e), error=True)
            return False
        if "OVERWRITE" in {p.name() for p in alg.parameterDefinitions()}:
            params["OVERWRITE"] = True
        return True

    def run_algorithm(self, algorithm_id: str) -> bool:
        """Run a Processing algorithm as a task (progress, cancel); add raster outputs."""
        if self.session.scan_path is None:
            self._message(tr("Open a scan first."), error=True)
            return False
        alg = QgsApplication.processingRegistry().createAlgorithmById(algorithm_id)
        if alg is None:
            self._message(
                tr("The Processing algorithm {id} is not available; enable the RPC Ortho provider.").format(
                    id=algorithm_id
                ),
                error=True,
            )
            return False
        if self._task is not None:
            self._message(tr("An RPC Ortho task is already running."), error=True)
            return False
        self.session.autosave()
        params = self.refine_parameters() if algorithm_id == ALG_REFINE else self.algorithm_parameters(alg)
        if "INPUT" in params and not params["INPUT"]:
            self._message(
                tr("Generate the RPC VRT first: Orthorectify needs the raster with RPCs."), error=True
            )
            return False
        if not self._replace_own_output(alg, params):
            self._drop_temp_csv()
            return False
        # The task runs the algorithm in a worker thread (prepareAlgorithm in this thread) and uses
        # the context and the feedback until the task manager deletes it; they are kept alive by the
        # task, not by the dock, so that closing the dock or unloading the plugin while a task runs
        # never frees them under the worker. Progress reaches the widgets through a queued
        # connection, i.e. in this (the main) thread.
        context = QgsProcessingContext()
        context.setProject(QgsProject.instance())
        feedback = QgsProcessingFeedback()
        feedback.progressChanged.connect(self._on_task_progress, type=Qt.QueuedConnection)
        task = QgsProcessingAlgRunnerTask(alg, params, context, feedback)
        task.rpcortho_keep_alive = (context, feedback)
        self._context, self._feedback = context, feedback
        self._running_id = algorithm_id
        # queued: the results reach the dock (layers added, messages) after QgsTaskManager has
        # finished with the task, never from inside the task's finished()
        task.executed.connect(self._on_task_executed, type=Qt.QueuedConnection)
        self._task = task
        self.taskProgress.setValue(0)
        self.taskProgress.show()
        self.cancelButton.setEnabled(True)
        QgsApplication.taskManager().addTask(task)
        return True

    def _on_task_progress(self, value: float) -> None:
        self.taskProgress.setValue(int(value))

    def _on_task_executed(self, ok: bool, results: dict) -> None:
        self._on_executed(self._running_id, ok, results)

    def cancel_task(self) -> None:
        if self._feedback is not None:
            self._feedback.cancel()

    def _on_executed(self, algorithm_id: str, ok: bool, results: dict) -> None:
        self._task = None
        self._drop_temp_csv()
        self.cancelButton.setEnabled(False)
        self.taskProgress.hide()
        if not ok:
            if self._feedback is not None and self._feedback.isCanceled():
                # the user pressed Cancel: not an error; the algorithm says what was (not) written
                self._message(
                    tr("{id} cancelled: {reason}").format(id=algorithm_id, reason=self._failure_reason())
                )
                return
            self._message(
                tr("{id} failed: {reason}").format(id=algorithm_id, reason=self._failure_reason()), error=True
            )
            return
        self.last_results = dict(results or {})
        report = ""
        for key, value in self.last_results.items():
            if not isinstance(value, str) or not os.path.exists(value):
                continue
            low = value.lower()
            if low.endswith((".tif", ".tiff", ".vrt")) and "REPORT" not in key.upper():
                if algorithm_id in (ALG_RPC, ALG_REFINE) and key == "OUTPUT":
                    self._rpc_raster = value
                loaded = [
                    lyr
                    for lyr in QgsProject.instance().mapLayers().values()
                    if isinstance(lyr, QgsRasterLayer) and lyr.source() == value
                ]
                for lyr in loaded:  # a replaced output: the layer reads the new file
                    lyr.reload()
                    lyr.triggerRepaint()
                layer = None if loaded else QgsRasterLayer(value, os.path.basename(value))
                if layer is not None and layer.isValid():
                    QgsProject.instance().addMapLayer(layer)
            elif key.upper().startswith("REPORT") and low.endswith((".html", ".htm")):
                report = value
        self._message(tr("{id} finished.").format(id=algorithm_id))
        if report:
            self.report_ready(report)

    def report_ready(self, path: str) -> None:
        """An HTML report was written: its path in the dock and in the message bar with a "Show
        report" button; shown at once inside QGIS (ui/report_view.py) when `open_reports`."""
        self.last_report = path
        self.saveLabel.setText(self.saveLabel.text() + " " + tr("Report: {path}").format(path=path))
        self.saveLabel.setToolTip(path)
        self._last_message = self.saveLabel.text()
        if self.iface is not None and hasattr(self.iface, "messageBar"):
            try:
                from qgis.core import Qgis
                from qgis.PyQt.QtWidgets import QPushButton

                bar = self.iface.messageBar()
                item = bar.createMessage(tr("RPC Ortho"), tr("Report written: {path}").format(path=path))
                button = QPushButton(tr("Show report"), item)
                button.clicked.connect(lambda: self.show_report(path))
                item.layout().addWidget(button)
                bar.pushWidget(item, Qgis.Info, 15)
                self.report_message = item
            except Exception:  # noqa: BLE001 - the message bar is a convenience; the dock shows the path
                pass
        if self.open_reports:
            self.show_report(path)

    def show_report(self, path: str):
        from .report_view import show_report

        self.report_viewer = show_report(path, self)
        return self.report_viewer

    def _failure_reason(self) -> str:
        """The error the algorithm reported (the last line of the feedback's log), e.g. the
        QgsProcessingException's message."""
        log = self._feedback.textLog() if self._feedback is not None else ""
        lines = [ln.strip() for ln in (log or "").splitlines() if ln.strip()]
        return lines[-1] if lines else tr("cancelled or stopped without a message (see the log)")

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


def _rms_px(session) -> float:
    live = getattr(session, "rpc_live", None)
    if live is not None and live.vendor:  # an RPC scene: both sets of vectors on the RPC's scale
        v = math.sqrt(sum(r.length_px**2 for r in live.vendor.values()) / len(live.vendor))
        return v if math.isfinite(v) and v > 0 else 1.0
    r = session.resection
    if r is None:
        return 1.0
    v = r.rms_px
    return v if math.isfinite(v) and v > 0 else 1.0
