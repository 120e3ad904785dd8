"""The GCP dock's table, its menu and the points import/export (a mixin of GcpDock)."""

from __future__ import annotations

import dataclasses

from qgis.core import (
    QgsCoordinateTransform,
    QgsPointXY,
    QgsProject,
    QgsRectangle,
)
from qgis.PyQt.QtCore import QCoreApplication, Qt
from qgis.PyQt.QtWidgets import (
    QFileDialog,
    QHeaderView,
    QInputDialog,
    QMenu,
    QTableWidgetItem,
)

from .commands import EditGcpCommand, SessionStateCommand
from .dock_base import parse_number as _number
from .gcp_common import (
    C_CHECK,
    C_COL,
    C_ID,
    C_ROW,
    C_USE,
    C_X,
    C_Y,
    C_Z,
    ID_ROLE,
)


def tr(text: str) -> str:
    return QCoreApplication.translate("GcpDock", text)


class GcpTableMixin:
    """GcpDock's GCP table: rows, context menu, renaming, cell edits, import and export of points."""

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
