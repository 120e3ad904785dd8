"""The embedded scan canvas shared by the docks, and the map tools that pick points.

QGIS draws a raster without georeference with `x = col`, `y = -row`; so a click at
map (x, y) on this canvas means pixel `col = x`, `row = -y` (GDAL convention, origin
at the top-left corner of the scan). A scan with its own georeference (a world file,
GeoTIFF tags, an .aux.xml, GCPs or RPCs) is shown through a VRT without it
(`scan_layer`), so the same convention holds for every scan.
"""

from __future__ import annotations

import hashlib
import math
import os

from qgis.core import (
    QgsCoordinateReferenceSystem,
    QgsPointXY,
    QgsRasterLayer,
    QgsRectangle,
    QgsWkbTypes,
)
from qgis.gui import QgsMapCanvas, QgsMapTool, QgsRubberBand, QgsVertexMarker
from qgis.PyQt.QtCore import QCoreApplication, QPointF, Qt, pyqtSignal
from qgis.PyQt.QtGui import QColor, QFont, QPainter, QPen
from qgis.PyQt.QtWidgets import QGraphicsSimpleTextItem, QWidget


def tr(text: str) -> str:
    return QCoreApplication.translate("ScanCanvas", text)


PICK_TOLERANCE_PX = 8  # screen pixels within which a press grabs an existing mark
SCAN_VIEW_DIR = "/vsimem/rpc_ortho_scan_views"  # the pixel-space VRTs of georeferenced scans


def scan_layer(path: str) -> QgsRasterLayer:
    """The raw scan as a layer that the scan canvas draws in pixel space (x = col, y = −row).

    QGIS would draw a scan with its own georeference in world-file units, or warp it on
    the fly by its GCPs, RPCs or a rotated geotransform (changing its width and height):
    such a scan is opened through an in-memory VRT without georeference
    (core.files.raster.pixel_space_vrt_xml; one small XML per scan, kept for the session).
    Its pixels, size and overviews are the scan's. The layer's custom property
    "rpc_ortho/scan" holds the scan's path.
    """
    from osgeo import gdal

    from ..core import OrientationError
    from ..core import files as core_files

    path = os.path.abspath(path)
    name = os.path.basename(path)
    source = path
    try:
        if core_files.georeference(path):
            xml = core_files.pixel_space_vrt_xml(path)
            digest = hashlib.sha1(path.encode("utf-8")).hexdigest()[:16]
            source = f"{SCAN_VIEW_DIR}/{digest}/{os.path.splitext(name)[0]}.vrt"
            gdal.FileFromMemBuffer(source, xml.encode("utf-8"))
    except OrientationError:
        pass  # not a raster GDAL opens: the layer is invalid, the dock says so
    layer = QgsRasterLayer(source, name, "gdal")
    layer.setCustomProperty("rpc_ortho/scan", path)
    return layer


def pixel_to_map(col: float, row: float) -> QgsPointXY:
    return QgsPointXY(col, -row)


def map_to_pixel(point: QgsPointXY) -> tuple[float, float]:
    return float(point.x()), float(-point.y())


def xy_to_pixel(x: float, y: float) -> tuple[float, float]:
    """Canvas map (x, y), as `PointPickTool` emits them → scan pixel (col, row)."""
    return float(x), float(-y)


RESIDUAL_COLOR = QColor(255, 0, 255)  # magenta: readable on the grey scan, on red, orange, cyan marks


def residual_exaggeration(width: int, height: int, rms_px: float) -> float:
    """The factor residual vectors are drawn with: the RMS residual as 6 % of the scan's larger
    side, so that sub-pixel residuals show at full view (the canvas's scale bar gives it)."""
    rms = rms_px if rms_px is not None and math.isfinite(rms_px) and rms_px > 0 else 1.0
    return 0.06 * max(width, height, 1) / max(rms, 0.01)


def nice_value(x: float) -> float:
    """The largest 1, 2 or 5 × 10^k not above x (x > 0)."""
    k = math.floor(math.log10(x))
    for m in (5.0, 2.0, 1.0):
        if m * 10.0**k <= x:
            return m * 10.0**k
    return 10.0**k


class ResidualScale(QWidget):
    """The scale of the residual vectors in a corner of the canvas: a bar of a round residual
    (e.g. "0.5 px residual, vectors × 290"), redrawn when the canvas zooms."""

    def __init__(self, canvas) -> None:
        super().__init__(canvas)
        self.canvas = canvas
        self.exaggeration = None
        self.setAttribute(Qt.WA_TransparentForMouseEvents)
        self.setObjectName("rpcOrthoResidualScale")
        self.resize(230, 20)
        canvas.extentsChanged.connect(self.place)
        self.hide()

    def set_exaggeration(self, exaggeration: float | None) -> None:
        self.exaggeration = exaggeration
        self.setVisible(exaggeration is not None)
        self.place()

    def bar(self) -> tuple[float, float]:
        """(residual in scan px, bar length in screen px) shown now."""
        mupp = self.canvas.mapUnitsPerPixel() or 1.0
        value = nice_value(80.0 * mupp / self.exaggeration)
        return value, value * self.exaggeration / mupp

    def text(self) -> str:
        value, _ = self.bar()
        return tr("{v:g} px residual · vectors × {x:.0f}").format(v=value, x=self.exaggeration)

    def place(self) -> None:
        if self.exaggeration is None:
            return
        _value, length = self.bar()
        width = int(length) + self.fontMetrics().horizontalAdvance(self.text()) + 24
        self.resize(min(width, max(self.canvas.width() - 12, 60)), self.fontMetrics().height() + 6)
        self.move(6, max(self.canvas.height() - self.height() - 6, 0))
        self.raise_()
        self.update()

    def paintEvent(self, _event) -> None:  # noqa: N802
        if self.exaggeration is None:
            return
        _value, length = self.bar()
        p = QPainter(self)
        p.fillRect(self.rect(), QColor(0, 0, 0, 120))
        mid = self.height() // 2
        p.setPen(QPen(RESIDUAL_COLOR, 3))
        p.drawLine(6, mid, 6 + int(length), mid)  # one line: the bar, then what it means
        p.setPen(QPen(QColor(255, 255, 255)))
        p.drawText(
            self.rect().adjusted(int(length) + 14, 0, 0, 0), Qt.AlignVCenter | Qt.AlignLeft, self.text()
        )
        p.end()


class ScanCanvas(QgsMapCanvas):
    """A map canvas showing one raw scan in pixel coordinates, with labelled marks."""

    def __init__(self, parent=None) -> None:
        super().__init__(parent)
        self.setCanvasColor(QColor(40, 40, 40))
        self.enableAntiAliasing(True)
        self.setDestinationCrs(QgsCoordinateReferenceSystem())
        self.layer: QgsRasterLayer | None = None
        self._items: dict[str, list] = {}
        self.setObjectName("rpcOrthoScanCanvas")
        self.loupe = Loupe(self)
        self.xyCoordinates.connect(self.loupe.follow)
        self.residual_scale = ResidualScale(self)

    def set_loupe_enabled(self, on: bool) -> None:
        self.loupe.setEnabled(on)
        if not on:
            self.loupe.hide()

    def resizeEvent(self, event) -> None:  # noqa: N802
        super().resizeEvent(event)
        self.residual_scale.place()

    def leaveEvent(self, event) -> None:
        self.loupe.hide()
        super().leaveEvent(event)

    # --- layer -----------------------------------------------------------------
    def set_scan(self, layer: QgsRasterLayer | None) -> None:
        self.clear_marks()
        self.layer = layer
        self.setLayers([layer] if layer is not None else [])
        self.loupe.setLayers([layer] if layer is not None else [])
        self.loupe.hide()
        if layer is not None:
            self.setExtent(layer.extent())
        self.refresh()

    def zoom_to_pixel(self, col: float, row: float, half_width_px: float = 150.0) -> None:
        c = pixel_to_map(col, row)
        h = half_width_px
        self.setExtent(QgsRectangle(c.x() - h, c.y() - h, c.x() + h, c.y() + h))
        self.refresh()

    # --- marks -----------------------------------------------------------------
    def clear_marks(self, group: str | None = None) -> None:
        groups = [group] if group else list(self._items)
        for g in groups:
            for item in self._items.pop(g, []):
                if isinstance(item, _CanvasLabel):
                    item.detach()
                self.scene().removeItem(item)

    def add_mark(
        self, group: str, col: float, row: float, label: str, color: QColor, icon=QgsVertexMarker.ICON_CROSS
    ) -> QgsVertexMarker:
        m = QgsVertexMarker(self)
        m.setCenter(pixel_to_map(col, row))
        m.setColor(color)
        m.setIconType(icon)
        m.setIconSize(14)
        m.setPenWidth(2)
        items = self._items.setdefault(group, [])
        items.append(m)
        if label:
            t = _CanvasLabel(self, pixel_to_map(col, row), label, color)
            items.append(t)
        return m

    def add_vector(self, group: str, col: float, row: float, dcol: float, drow: float, color: QColor) -> None:
        """A residual vector from (col, row) to (col + dcol, row + drow), in scan pixels."""
        band = QgsRubberBand(self, QgsWkbTypes.LineGeometry)
        band.setColor(color)
        band.setWidth(2)
        band.addPoint(pixel_to_map(col, row), False)
        band.addPoint(pixel_to_map(col + dcol, row + drow), True)
        self._items.setdefault(group, []).append(band)

    def marks(self, group: str) -> list:
        return [i for i in self._items.get(group, []) if isinstance(i, QgsVertexMarker)]

    def cleanup(self) -> None:
        self.clear_marks()
        if self.mapTool() is not None:
            self.unsetMapTool(self.mapTool())
        try:
            self.xyCoordinates.disconnect(self.loupe.follow)
        except (TypeError, RuntimeError):
            pass
        self.loupe.setLayers([])
        self.setLayers([])
        self.layer = None


class Loupe(QgsMapCanvas):
    """A magnifier over a corner of the scan canvas: the area under the cursor at `zoom`×.

    It follows `xyCoordinates` of its parent canvas, ignores the mouse (clicks go to the
    canvas below) and moves to the other corner when the cursor comes near it.
    """

    def __init__(self, canvas: QgsMapCanvas, size_px: int = 150, zoom: float = 6.0) -> None:
        super().__init__(canvas)
        self.main = canvas
        self.zoom = zoom
        self.setObjectName("rpcOrthoLoupe")
        self.setFixedSize(size_px, size_px)
        self.setCanvasColor(QColor(20, 20, 20))
        self.setDestinationCrs(QgsCoordinateReferenceSystem())
        self.setAttribute(Qt.WA_TransparentForMouseEvents)
        self.setFrameShape(self.Box)
        self.setHorizontalScrollBarPolicy(Qt.ScrollBarAlwaysOff)
        self.setVerticalScrollBarPolicy(Qt.ScrollBarAlwaysOff)
        self.cross = QgsVertexMarker(self)
        self.cross.setIconType(QgsVertexMarker.ICON_CROSS)
        self.cross.setColor(QColor(0, 255, 0))
        self.cross.setIconSize(size_px // 3)
        self.cross.setPenWidth(1)
        self.hide()

    def follow(self, point: QgsPointXY) -> None:
        if not self.isEnabled() or not self.layers():
            return
        screen = self.main.getCoordinateTransform().transform(point)
        right = self.main.width() - self.width() - 4
        near_right = screen.x() > right - 20 and screen.y() < self.height() + 20
        self.move(4 if near_right else right, 4)
        if self.isHidden():
            self.show()  # lays out the viewport, so its size is known below
        half = 0.5 * self.viewport().width() * self.main.mapUnitsPerPixel() / self.zoom
        self.setExtent(QgsRectangle(point.x() - half, point.y() - half, point.x() + half, point.y() + half))
        self.cross.setCenter(point)
        self.refresh()


class _CanvasLabel(QGraphicsSimpleTextItem):
    """A text label that follows a map point on a canvas (mark ids on the scan)."""

    def __init__(self, canvas: QgsMapCanvas, point: QgsPointXY, text: str, color: QColor) -> None:
        super().__init__(text)
        self.canvas = canvas
        self.point = QgsPointXY(point)
        f = QFont()
        f.setBold(True)
        f.setPointSizeF(max(6.0, f.pointSizeF() * 0.85))
        self.setFont(f)
        self.setBrush(color)
        self.setPen(QPen(QColor(0, 0, 0, 220), 0.6))  # a dark outline: readable on any grey
        self.setZValue(20)
        canvas.scene().addItem(self)
        canvas.extentsChanged.connect(self.update_position)
        self.update_position()

    def detach(self) -> None:
        try:
            self.canvas.extentsChanged.disconnect(self.update_position)
        except (TypeError, RuntimeError):
            pass

    def update_position(self) -> None:
        try:
            p = self.canvas.getCoordinateTransform().transform(self.point)
        except RuntimeError:
            return
        # beside the mark, above it — below it at the canvas's top edge, left of it at the right
        # edge, so that a mark at the scan's border keeps its label in view
        w, h = self.boundingRect().width(), self.boundingRect().height()
        x, y = p.x() + 9, p.y() - 22
        if y < 0:
            y = p.y() + 8
        if x + w > self.canvas.width():
            x = p.x() - 9 - w
        self.setPos(QPointF(max(x, 0.0), min(max(y, 0.0), max(self.canvas.height() - h, 0.0))))


class PointPickTool(QgsMapTool):
    """Click to place a point; press on an existing mark and drag to move it.

    Emits `picked(x, y)` in canvas map units and `moved(key, x, y)` after a drag, with
    `key` the value returned by `hit_test`. On the scan canvas map units convert to
    pixels with `map_to_pixel`.
    """

    picked = pyqtSignal(float, float)
    moved = pyqtSignal(str, float, float)

    def __init__(self, canvas: QgsMapCanvas, hit_test=None) -> None:
        super().__init__(canvas)
        self.hit_test = hit_test  # callable(map_point, tolerance_map_units) -> key or ""
        self._drag_key = ""
        self._press_pos = None
        self.setCursor(Qt.CrossCursor)

    def canvasPressEvent(self, e) -> None:
        if e.button() != Qt.LeftButton:
            return
        self._press_pos = e.pos()
        self._drag_key = ""
        if self.hit_test is not None:
            tol = PICK_TOLERANCE_PX * self.canvas().mapUnitsPerPixel()
            self._drag_key = self.hit_test(self.toMapCoordinates(e.pos()), tol) or ""

    def canvasReleaseEvent(self, e) -> None:
        if e.button() != Qt.LeftButton or self._press_pos is None:
            return
        p = self.toMapCoordinates(e.pos())
        moved = (e.pos() - self._press_pos).manhattanLength() > 2
        if self._drag_key and moved:
            self.moved.emit(self._drag_key, p.x(), p.y())
        else:
            self.picked.emit(p.x(), p.y())
        self._press_pos = None
        self._drag_key = ""
