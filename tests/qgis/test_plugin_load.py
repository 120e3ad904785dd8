"""The plugin loads in a real QGIS, and unload() leaves nothing behind."""

from qgis.core import QgsApplication
from qgis.PyQt.QtWidgets import QAction, QDockWidget, QToolBar


def _snapshot(iface):
    win = iface.mainWindow()
    return {
        "actions": {id(a) for a in win.findChildren(QAction) if a.objectName().startswith("rpc_ortho")},
        "docks": {id(d) for d in win.findChildren(QDockWidget)},
        "toolbars": {t.objectName() for t in win.findChildren(QToolBar)},
        "providers": {p.id() for p in QgsApplication.processingRegistry().providers()},
    }


def test_plugin_loads_and_unloads_cleanly(qgis_iface, qgis_app):
    import rpc_ortho

    before = _snapshot(qgis_iface)
    plugin = rpc_ortho.classFactory(qgis_iface)
    plugin.initGui()
    during = _snapshot(qgis_iface)
    assert "rpcortho" in during["providers"]
    assert "RpcOrthoToolbar" in during["toolbars"]
    assert len(plugin.actions) >= 2
    assert plugin._connections, "actions' signal connections are tracked"
    # every action shows its own icon (a missing file would render a null pixmap)
    images = []
    for action in plugin.actions:
        pixmap = action.icon().pixmap(24, 24)
        assert not pixmap.isNull(), action.text()
        images.append(bytes(pixmap.toImage().constBits().asstring(pixmap.toImage().sizeInBytes())))
    assert len(set(images)) == len(images), "two actions share one icon"

    plugin.unload()
    qgis_app.processEvents()
    from qgis.PyQt.QtCore import QCoreApplication, QEvent

    QCoreApplication.sendPostedEvents(None, QEvent.DeferredDelete)
    after = _snapshot(qgis_iface)
    assert "rpcortho" not in after["providers"]
    assert after["toolbars"] == before["toolbars"]
    assert after["docks"] == before["docks"]
    assert not after["actions"]
    assert not plugin.actions and not plugin.docks and not plugin._connections


def test_init_processing_is_idempotent(qgis_iface):
    import rpc_ortho

    plugin = rpc_ortho.classFactory(qgis_iface)
    plugin.initProcessing()
    plugin.initProcessing()
    ids = [p.id() for p in QgsApplication.processingRegistry().providers()]
    assert ids.count("rpcortho") == 1
    plugin.unload()
    assert "rpcortho" not in [p.id() for p in QgsApplication.processingRegistry().providers()]
