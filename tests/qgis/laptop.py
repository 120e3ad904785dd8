"""A QGIS-like main window of a laptop screen (1366 × 768) for the layout tests and screenshots.

pytest-qgis's iface does not place docks; `LaptopIface` does, in a real QMainWindow with a menu
bar, two toolbars, a map canvas as central widget, a message bar and a status bar, the parts of
the QGIS main window that take height from the docks. (No tests here.)
"""

from __future__ import annotations

from qgis.gui import QgsMapCanvas, QgsMessageBar
from qgis.PyQt.QtCore import QCoreApplication, QObject, QRect, Qt
from qgis.PyQt.QtWidgets import (
    QAbstractButton,
    QAbstractItemView,
    QAbstractScrollArea,
    QComboBox,
    QLabel,
    QMainWindow,
    QMenu,
    QToolBar,
    QVBoxLayout,
    QWidget,
)

SCREEN = (1366, 768)
COMBO_CHROME_PX = 32  # a combo box's frame, padding and arrow around its text


class LaptopIface(QObject):
    """The iface calls the plugin makes, on a real main window of SCREEN size."""

    def __init__(self, size=SCREEN) -> None:
        super().__init__()
        self.window = QMainWindow()
        self.window.setObjectName("QgisApp")
        self.window.resize(*size)
        self.window.setMaximumSize(*size)  # a maximised window on the screen: it cannot grow
        menu = self.window.menuBar()
        for name in ("Project", "Edit", "View", "Layer", "Settings", "Plugins", "Vector", "Raster", "Help"):
            menu.addMenu(name)
        self._raster_menu = QMenu("Raster", self.window)
        for name in ("Project", "Digitizing"):
            tb = QToolBar(name, self.window)
            tb.setObjectName(name + "Toolbar")
            for i in range(12):
                tb.addAction(f"{name[0]}{i}")
            self.window.addToolBar(tb)
        self.window.addToolBarBreak()  # QGIS's toolbars take two rows on a 1366 px screen
        central = QWidget(self.window)
        lay = QVBoxLayout(central)
        lay.setContentsMargins(0, 0, 0, 0)
        self.bar = QgsMessageBar(central)
        self.canvas = QgsMapCanvas(central)
        lay.addWidget(self.bar)
        lay.addWidget(self.canvas)
        self.window.setCentralWidget(central)
        self.window.statusBar().showMessage("Coordinate  651000, 241000   Scale 1:10000   Rotation 0.0°")

    # --- the iface API the plugin uses ---------------------------------------------
    def mainWindow(self):  # noqa: N802
        return self.window

    def mapCanvas(self):  # noqa: N802
        return self.canvas

    def messageBar(self):  # noqa: N802
        return self.bar

    def addDockWidget(self, area, dock) -> None:  # noqa: N802
        self.window.addDockWidget(area, dock)

    def removeDockWidget(self, dock) -> None:  # noqa: N802
        self.window.removeDockWidget(dock)

    def addToolBar(self, name):  # noqa: N802
        return self.window.addToolBar(name)

    def addPluginToRasterMenu(self, _name, action) -> None:  # noqa: N802
        self._raster_menu.addAction(action)

    def removePluginRasterMenu(self, _name, action) -> None:  # noqa: N802
        self._raster_menu.removeAction(action)

    def browserModel(self):  # noqa: N802 (what the Processing dialogs ask for)
        from qgis.gui import QgsBrowserGuiModel

        if not hasattr(self, "_browser_model"):
            self._browser_model = QgsBrowserGuiModel(self)
        return self._browser_model

    def activeLayer(self):  # noqa: N802
        return None

    def show(self) -> None:
        self.window.show()
        settle()


def settle(rounds: int = 6) -> None:
    for _ in range(rounds):
        QCoreApplication.processEvents()


def window_rect(widget) -> QRect:
    """`widget`'s rectangle in its top-level window's coordinates."""
    top_left = widget.mapTo(widget.window(), widget.rect().topLeft())
    return QRect(top_left, widget.size())


def visible_in_viewport(widget, scrollable=()) -> bool:
    """True when `widget` is not scrolled out of view by an enclosing scroll area — or only by
    one of `scrollable` (a long form that scrolls on purpose) whose scroll bar is shown."""
    r = window_rect(widget)
    p = widget.parentWidget()
    while p is not None:
        if isinstance(p, QAbstractScrollArea):
            if not window_rect(p.viewport()).contains(r):
                if not (p in scrollable and p.verticalScrollBar().isVisible()):
                    return False
                r = window_rect(p)  # reachable by scrolling: from here on, the area counts
        p = p.parentWidget()
    return True


def clipped_texts(root) -> list[str]:
    """The visible buttons, combo boxes and one-line labels under `root` narrower than their
    text needs (a button's sizeHint, a label's minimumSizeHint, a combo box's shown text):
    '<class> <name> "<text>" w×h < needed n'."""
    out = []
    for w in root.findChildren(QWidget):
        if not w.isVisibleTo(root.window()) or not w.isVisible():
            continue
        if isinstance(w, QAbstractButton) and w.text():
            need = w.sizeHint().width()
        elif isinstance(w, QLabel) and w.text() and not w.wordWrap():
            need = w.minimumSizeHint().width()
        elif isinstance(w, QComboBox):
            # the shown text (not the longest item's, which sizeHint takes) plus the arrow
            need = w.fontMetrics().horizontalAdvance(w.currentText()) + COMBO_CHROME_PX
        else:
            continue
        if w.width() < need or w.height() < min(w.sizeHint().height(), w.minimumSizeHint().height()):
            text = w.text() if hasattr(w, "text") else w.currentText()
            out.append(
                f'{type(w).__name__} {w.objectName()} "{text}" {w.width()}×{w.height()} < needed {need}'
            )
    return out


def outside_window(root, scrollable=()) -> list[str]:
    """Visible buttons under `root` whose rectangle lies outside the main window or is scrolled
    out of view (other than in one of `scrollable`, see `visible_in_viewport`)."""
    win = root.window()
    out = []
    for w in root.findChildren(QAbstractButton):
        if not w.isVisible() or _in_item_view(w):
            continue
        r = window_rect(w)
        if not visible_in_viewport(w, scrollable):
            out.append(f"{w.objectName() or type(w).__name__} {w.text()!r} at {r.getRect()}")
        elif not win.rect().contains(r) and not any(a.isAncestorOf(w) for a in scrollable):
            out.append(f"{w.objectName() or type(w).__name__} {w.text()!r} at {r.getRect()}")
    return out


def _in_item_view(widget) -> bool:
    """True for a table's own parts (its corner button): they scroll with the table."""
    p = widget.parentWidget()
    while p is not None:
        if isinstance(p, QAbstractItemView):
            return True
        p = p.parentWidget()
    return False


def tabified(window, a, b) -> bool:
    return b in window.tabifiedDockWidgets(a)


__all__ = [
    "SCREEN",
    "LaptopIface",
    "clipped_texts",
    "outside_window",
    "settle",
    "tabified",
    "visible_in_viewport",
    "window_rect",
    "Qt",
]
