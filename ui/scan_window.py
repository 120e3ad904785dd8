"""The scan canvas's navigation bar and its pop-out window.

`ScanToolBar` (above the canvas of each dock): zoom in, zoom out, full scan, zoom to the selected
point, pan, the loupe, and "Pop out": the very canvas (with its marks, pick tool, residual vectors)
moves into `ScanWindow`, a large resizable window, and back into the dock when that window is
closed or Pop out is pressed again, so that everything the dock draws and every click works there
unchanged.
"""

from __future__ import annotations

from qgis.core import QgsApplication
from qgis.gui import QgsMapToolPan
from qgis.PyQt.QtCore import QCoreApplication, QSize, Qt, pyqtSignal
from qgis.PyQt.QtWidgets import QApplication, QDialog, QToolBar, QVBoxLayout


def tr(text: str) -> str:
    return QCoreApplication.translate("ScanWindow", text)


def _icon(name: str):
    return QgsApplication.getThemeIcon(name)


class ScanToolBar(QToolBar):
    """Navigation of one scan canvas. `zoom_to_selection` is called for "Zoom to selection";
    `pick_tool` is the canvas's own tool, given back when Pan is switched off."""

    def __init__(self, canvas, pick_tool, zoom_to_selection, parent=None) -> None:
        super().__init__(parent)
        self.setObjectName("scanToolBar")
        self.setIconSize(QSize(18, 18))
        self.canvas = canvas
        self.pick_tool = pick_tool
        self.pan_tool = QgsMapToolPan(canvas)
        self.popup = None
        self.zoomInAction = self.addAction(_icon("/mActionZoomIn.svg"), tr("Zoom in"), canvas.zoomIn)
        self.zoomOutAction = self.addAction(_icon("/mActionZoomOut.svg"), tr("Zoom out"), canvas.zoomOut)
        self.zoomFullAction = self.addAction(
            _icon("/mActionZoomFullExtent.svg"), tr("Full scan"), canvas.zoomToFullExtent
        )
        self.zoomSelectionAction = self.addAction(
            _icon("/mActionZoomToSelected.svg"), tr("Zoom to the selected point"), zoom_to_selection
        )
        self.panAction = self.addAction(_icon("/mActionPan.svg"), tr("Pan (drag the scan)"))
        self.panAction.setCheckable(True)
        self.panAction.toggled.connect(self.set_pan)
        self.popOutAction = self.addAction(
            _icon("/mActionNewMap.svg"), tr("Pop out: the scan in a large window")
        )
        self.popOutAction.setCheckable(True)
        self.popOutAction.toggled.connect(self.set_popped_out)
        for action in self.actions():
            action.setToolTip(action.text())

    def set_pan(self, on: bool) -> None:
        """Pan with the mouse (on) or pick points again (off)."""
        self.canvas.setMapTool(self.pan_tool if on else self.pick_tool)

    def set_popped_out(self, on: bool) -> None:
        """Move the canvas (and this bar) into a large window, or back into the dock."""
        if on and self.popup is None:
            self.popup = ScanWindow(self, self.canvas)
            self.popup.closed.connect(lambda: self.popOutAction.setChecked(False))
            self.popup.show()
        elif not on and self.popup is not None:
            window, self.popup = self.popup, None
            window.give_back()
            window.deleteLater()

    def cleanup(self) -> None:
        self.popOutAction.setChecked(False)
        if self.canvas.mapTool() is self.pan_tool:
            self.canvas.unsetMapTool(self.pan_tool)


class ScanWindow(QDialog):
    """A large, non-modal window that holds a dock's scan canvas and its bar while open."""

    closed = pyqtSignal()

    def __init__(self, bar: ScanToolBar, canvas) -> None:
        super().__init__(bar.parentWidget().window())
        self.setObjectName("rpcOrthoScanWindow")
        self.setWindowTitle(tr("RPC Ortho — scan"))
        self.setWindowFlags(self.windowFlags() | Qt.WindowMaximizeButtonHint | Qt.WindowMinimizeButtonHint)
        self.bar, self.canvas = bar, canvas
        self.home = bar.parentWidget().layout()  # the dock's canvas layout: bar, canvas
        lay = QVBoxLayout(self)
        lay.setContentsMargins(2, 2, 2, 2)
        lay.addWidget(bar)
        lay.addWidget(canvas)
        screen = QApplication.primaryScreen()
        area = screen.availableGeometry() if screen is not None else None
        if area is not None and area.width() > 0:
            self.resize(int(area.width() * 0.8), int(area.height() * 0.8))
        else:
            self.resize(1000, 700)
        canvas.show()
        bar.show()

    def give_back(self) -> None:
        """The bar and the canvas back into the dock."""
        if self.home is not None:
            self.home.insertWidget(0, self.bar)
            self.home.insertWidget(1, self.canvas)
            self.bar.show()
            self.canvas.show()
            self.home = None

    def closeEvent(self, event) -> None:  # noqa: N802
        self.give_back()
        super().closeEvent(event)
        self.closed.emit()
