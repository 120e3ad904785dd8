"""The plugin's docks: Fiducials and Ground control, sharing one orientation session.

`docks_for_plugin(plugin)` is called by `plugin.initGui`: it creates the docks, adds
them to the main window, records them in `plugin.docks` (whose `cleanup()` the
plugin's `unload` calls before removing them) and adds one checkable toggle action
per dock through `plugin.add_action`, so that unload removes everything again.
"""

from __future__ import annotations

from qgis.PyQt.QtCore import QCoreApplication, QSettings, Qt
from qgis.PyQt.QtWidgets import QMainWindow, QUndoStack


def tr(text: str) -> str:
    return QCoreApplication.translate("RpcOrtho", text)


def create_docks(iface, parent=None):
    """The two docks on one shared session and undo stack (also used by tests/screenshots)."""
    from .fiducials_dock import FiducialsDock
    from .gcp_dock import GcpDock
    from .session import OrientationSession

    session = OrientationSession()
    undo_stack = QUndoStack()
    fid = FiducialsDock(session, undo_stack, iface, parent)
    gcp = GcpDock(session, undo_stack, iface, parent)
    # the session and the stack live as long as the docks
    session.setParent(fid)
    undo_stack.setParent(fid)
    return session, undo_stack, fid, gcp


TABIFIED_KEY = "rpc_ortho/docks_tabified"  # QSettings: the two docks share one place, as tabs
DOCK_WIDTH_PX = 480  # the dock area on a 1366 px screen: 35 %, the map keeps the rest


def docks_for_plugin(plugin) -> list:
    """The docks in the right dock area, tabified (the default: on a laptop screen two docks one
    above the other leave each too little height) unless the user had them apart when the plugin
    was last unloaded (`save_dock_layout`); so a plugin reload brings back the same layout."""
    iface = plugin.iface
    session, undo_stack, fid, gcp = create_docks(iface, iface.mainWindow())
    plugin.session = session
    plugin.undo_stack = undo_stack
    for dock, area, text, icon in (
        (fid, Qt.RightDockWidgetArea, tr("Fiducials dock"), "fiducials.svg"),
        (gcp, Qt.RightDockWidgetArea, tr("Ground control dock"), "gcp.svg"),
    ):
        iface.addDockWidget(area, dock)
        plugin.docks.append(dock)
        action = plugin.add_action(text, dock.setVisible, icon=icon, checkable=True)
        action.setChecked(dock.isVisible())
        plugin._connect(dock.visibilityChanged, action.setChecked)
        dock.hide()
    window = iface.mainWindow()
    if isinstance(window, QMainWindow) and fid.parent() is window:
        if QSettings().value(TABIFIED_KEY, True, type=bool):
            window.tabifyDockWidget(fid, gcp)
        window.resizeDocks([fid, gcp], [DOCK_WIDTH_PX, DOCK_WIDTH_PX], Qt.Horizontal)
    return [fid, gcp]


def save_dock_layout(plugin) -> None:
    """Remember whether the docks are tabified (called by the plugin's unload)."""
    window = plugin.iface.mainWindow() if plugin.iface is not None else None
    if len(plugin.docks) != 2 or not isinstance(window, QMainWindow):
        return
    fid, gcp = plugin.docks
    try:
        if fid.parent() is window and not fid.isFloating() and not gcp.isFloating():
            QSettings().setValue(TABIFIED_KEY, gcp in window.tabifiedDockWidgets(fid))
    except RuntimeError:  # a dock already deleted by QGIS: nothing to remember
        pass
