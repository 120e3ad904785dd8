"""The QGIS plugin shell: actions, docks and the Processing provider.

Everything added in `initGui` is recorded and removed again in `unload`; the
Processing provider is registered by `initProcessing`, which `qgis_process` calls
without `initGui` and which is safe to call twice.
"""

from __future__ import annotations

import os

from qgis.core import QgsApplication
from qgis.PyQt.QtCore import QCoreApplication, QLocale, QSettings, QTranslator
from qgis.PyQt.QtGui import QIcon
from qgis.PyQt.QtWidgets import QAction

PLUGIN_DIR = os.path.dirname(__file__)
MENU = "&RPC Ortho"


def tr(text: str) -> str:
    return QCoreApplication.translate("RpcOrtho", text)


class RpcOrthoPlugin:
    """Plugin instance created by `classFactory`."""

    def __init__(self, iface) -> None:
        self.iface = iface
        self.provider = None
        self.actions: list[QAction] = []
        self.docks: list = []
        self.toolbar = None
        self._connections: list[tuple[object, object]] = []
        self.translator = None
        self._install_translator()

    # --- translation -------------------------------------------------------
    def _install_translator(self) -> None:
        locale = (QSettings().value("locale/userLocale", "") or QLocale().name())[:2]
        path = os.path.join(PLUGIN_DIR, "i18n", f"rpc_ortho_{locale}.qm")
        if os.path.exists(path):
            self.translator = QTranslator()
            if self.translator.load(path):
                QCoreApplication.installTranslator(self.translator)
            else:
                self.translator = None

    # --- Processing ----------------------------------------------------------
    def initProcessing(self) -> None:  # noqa: N802 (QGIS API name)
        """Register the Processing provider once; no GUI code here."""
        if self.provider is not None:
            return
        from .provider.provider import RpcOrthoProvider

        self.provider = RpcOrthoProvider()
        QgsApplication.processingRegistry().addProvider(self.provider)

    # --- GUI ----------------------------------------------------------------
    def _connect(self, signal, slot) -> None:
        signal.connect(slot)
        self._connections.append((signal, slot))

    def add_action(self, text: str, callback, icon: str = "icon.svg", checkable=False) -> QAction:
        action = QAction(QIcon(os.path.join(PLUGIN_DIR, "resources", icon)), text, self.iface.mainWindow())
        action.setObjectName("rpc_ortho_" + "".join(c for c in text.lower() if c.isalnum()))
        action.setCheckable(checkable)
        self._connect(action.triggered, callback)
        self.iface.addPluginToRasterMenu(MENU, action)
        if self.toolbar is not None:
            self.toolbar.addAction(action)
        self.actions.append(action)
        return action

    def initGui(self) -> None:  # noqa: N802 (QGIS API name)
        self.initProcessing()
        self.toolbar = self.iface.addToolBar(tr("RPC Ortho"))
        self.toolbar.setObjectName("RpcOrthoToolbar")
        self.add_action(tr("Generate RPC VRT…"), self.run_generate_rpc, icon="generate_rpc.svg")
        self.add_action(tr("Orthorectify…"), self.run_orthorectify, icon="orthorectify.svg")
        try:
            from .ui import docks_for_plugin
        except ImportError:  # the docks are optional until ui/ provides them
            docks_for_plugin = None
        if docks_for_plugin is not None:
            docks_for_plugin(self)

    def run_algorithm_dialog(self, algorithm_id: str) -> None:
        import processing

        processing.execAlgorithmDialog(algorithm_id)

    def run_generate_rpc(self) -> None:
        self.run_algorithm_dialog("rpcortho:generaterpcvrt")

    def run_orthorectify(self) -> None:
        self.run_algorithm_dialog("rpcortho:orthorectify")

    def unload(self) -> None:
        for signal, slot in self._connections:
            try:
                signal.disconnect(slot)
            except (TypeError, RuntimeError):
                pass
        self._connections.clear()
        if self.docks:
            from .ui import save_dock_layout

            save_dock_layout(self)
        for dock in self.docks:
            if hasattr(dock, "cleanup"):
                dock.cleanup()
            self.iface.removeDockWidget(dock)
            dock.setParent(None)
            dock.deleteLater()
        self.docks.clear()
        for action in self.actions:
            self.iface.removePluginRasterMenu(MENU, action)
            if self.toolbar is not None:
                self.toolbar.removeAction(action)
            action.deleteLater()
        self.actions.clear()
        if self.toolbar is not None:
            self.toolbar.setParent(None)
            self.toolbar.deleteLater()
            self.toolbar = None
        if self.provider is not None:
            QgsApplication.processingRegistry().removeProvider(self.provider)
            self.provider = None
        if self.translator is not None:
            QCoreApplication.removeTranslator(self.translator)
            self.translator = None
