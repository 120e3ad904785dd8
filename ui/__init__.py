"""The plugin's docks: Fiducials and Ground control, sharing one orientation session.

`docks_for_plugin(plugin)` is called by `plugin.initGui`: it creates the docks, adds
them to the main window, records them in `plugin.docks` (whose `cleanup()` the
plugin's `unload` calls before removing them) and adds one checkable toggle action
per dock through `plugin.add_action`, so that unload removes everything again.
"""

from __future__ import annotations

from qgis.PyQt.QtCore import QCoreApplication, Qt
from qgis.PyQt.QtWidgets import QUndoStack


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


def docks_for_plugin(plugin) -> list:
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
    return [fid, gcp]
