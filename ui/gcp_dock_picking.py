"""The GCP dock's picking on the scan and the main map (a mixin of GcpDock, moved from gcp_dock.py)."""

from __future__ import annotations

import math

from qgis.core import (
    QgsCoordinateTransform,
    QgsPointXY,
    QgsProject,
)
from qgis.PyQt.QtCore import QCoreApplication

from .commands import AddGcpCommand, DeleteGcpCommand, EditGcpCommand
from .dock_base import nearest_id
from .gcp_common import (
    C_ID,
    ID_ROLE,
)
from .scan_canvas import map_to_pixel, xy_to_pixel


def tr(text: str) -> str:
    return QCoreApplication.translate("GcpDock", text)


class GcpPickingMixin:
    """GcpDock's picking: following the other canvas, placing a GCP on the scan or map, prediction."""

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
