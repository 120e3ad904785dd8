"""The docks on a 1366 × 768 laptop screen (issue 16), in English and Hungarian.

A QGIS-like main window of the screen's size (tests/qgis/laptop.py: menu bar, two rows of
toolbars, map canvas, message bar, status bar) gets the plugin's docks as QGIS places them.
With the synthetic scene loaded (marks, GCPs, live residuals: real texts in every label):
- the docks come tabified, the main window does not grow past the screen, the status bar and
  every button of the shown dock (each tab of the Fiducials dock) lie inside the window, none
  scrolled out of view;
- no button, combo box or one-line label is narrower than its text (sizeHint);
- with the docks one above the other the window still does not grow (each dock scrolls);
- a plugin reload brings the layout back (tabified, or apart if the user had them apart).
"""

from __future__ import annotations

import os

import pytest
from qgis.core import QgsCoordinateReferenceSystem, QgsProject
from qgis.PyQt.QtCore import QCoreApplication, QEvent, QSettings, Qt
from qgis.PyQt.QtWidgets import QToolButton

from tests.qgis.laptop import (
    SCREEN,
    LaptopIface,
    clipped_texts,
    outside_window,
    settle,
    tabified,
    window_rect,
)
from tests.qgis.test_docks_support import camera_state, write_gcp_csv, write_scene_files


@pytest.fixture(params=["en", "hu"])
def locale(request):
    s = QSettings()
    old = s.value("locale/userLocale", None)
    s.setValue("locale/userLocale", "hu_HU" if request.param == "hu" else "en_US")
    s.remove("rpc_ortho/docks_tabified")
    yield request.param
    s.remove("rpc_ortho/docks_tabified")
    if old is None:
        s.remove("locale/userLocale")
    else:
        s.setValue("locale/userLocale", old)


@pytest.fixture
def iface():
    """The laptop main window; closed and deleted after the test (a window left open would take
    the next tests' simulated mouse moves)."""
    made = LaptopIface()
    yield made
    made.window.close()
    made.window.deleteLater()
    QCoreApplication.sendPostedEvents(None, QEvent.DeferredDelete)


def _load(iface, qgis_new_project):
    import rpc_ortho

    plugin = rpc_ortho.classFactory(iface)
    plugin.initGui()
    iface.show()
    for dock in plugin.docks:
        dock.show()
    settle()
    return plugin


def _unload(plugin):
    plugin.unload()
    QCoreApplication.sendPostedEvents(None, QEvent.DeferredDelete)


def _with_scene(plugin, folder):
    fid, gcp = plugin.docks
    gcp.open_reports = False
    scene, scan, dem = write_scene_files(folder)
    fid.open_scan(scan)
    fid._camera_edit("camera", lambda s: s.__setitem__("camera", camera_state(scene)))
    fid._camera_edit(
        "marks", lambda s: s.__setitem__("fiducials", {k: list(v) for k, v in scene.fiducials_px.items()})
    )
    gcp.crsWidget.setCrs(QgsCoordinateReferenceSystem(scene.crs))
    gcp.import_points(write_gcp_csv(os.path.join(folder, "g.csv"), scene))
    assert plugin.session.resection is not None
    settle()
    return scene


def _window_fits(iface):
    w = iface.window
    assert (w.width(), w.height()) == SCREEN, "the main window grew past the screen"
    assert w.minimumSizeHint().height() <= SCREEN[1] and w.minimumSizeHint().width() <= SCREEN[0]
    bar = w.statusBar()
    assert bar.isVisible() and w.rect().contains(window_rect(bar)), window_rect(bar).getRect()


def test_both_docks_fit_a_laptop_screen_and_no_text_is_clipped(
    qgis_app, qgis_new_project, locale, iface, tmp_path
):
    plugin = _load(iface, qgis_new_project)
    try:
        fid, gcp = plugin.docks
        if locale == "hu":
            assert fid.windowTitle() == "Keretjelek"  # the translation is on
        _with_scene(plugin, str(tmp_path))
        assert tabified(iface.window, fid, gcp)
        _window_fits(iface)
        views = [(fid, fid.tabs.widget(i)) for i in range(fid.tabs.count())] + [(gcp, None)]
        for dock, tab in views:
            dock.raise_()
            if tab is not None:
                dock.tabs.setCurrentWidget(tab)
            settle()
            assert dock.isVisible() and not dock.visibleRegion().isEmpty()
            assert dock.width() <= 0.4 * SCREEN[0], "the dock takes more than 40 % of the screen's width"
            where = f"{dock.objectName()} {tab.objectName() if tab else ''} ({locale})"
            # the Digital / known EO form is longer than a laptop dock: it scrolls (bar shown)
            forms = [fid.digitalScroll] if tab is getattr(fid, "digitalTab", None) else []
            assert outside_window(dock, forms) == [], (where, outside_window(dock, forms))
            assert clipped_texts(dock) == [], where
            # the canvas's navigation bar shows all its buttons (no » overflow menu)
            ext = [
                b for b in dock.scanBar.findChildren(QToolButton) if b.objectName() == "qt_toolbar_ext_button"
            ]
            assert not any(b.isVisible() for b in ext), f"{where}: the scan bar overflows"
            scroll = dock.widget()
            assert scroll.horizontalScrollBar().maximum() == 0, f"{where}: the dock scrolls sideways"
            assert scroll.verticalScrollBar().maximum() == 0, f"{where}: the tabified dock scrolls"
            _window_fits(iface)
        fid.raise_()
        fid.tabs.setCurrentWidget(fid.cameraTab)
        settle()
        width = fid.width()
        from rpc_ortho.ui.fiducials_dock import camera_library_dir

        # the camera library combo spans the tab (was the form's field column, ~50 % of it)
        combo, tab = fid.libraryCombo, fid.cameraTab
        assert combo.width() >= 0.8 * tab.width(), (combo.width(), tab.width(), locale)
        assert combo.toolTip() == (combo.currentData() or camera_library_dir())  # the full path
        fid.tabs.setCurrentWidget(fid.marksTab)
        settle()
        assert fid.width() == width  # the Camera tab does not widen the dock
    finally:
        _unload(plugin)


def test_docks_one_above_the_other_still_fit_and_reload_keeps_the_layout(
    qgis_app, qgis_new_project, locale, tmp_path
):
    iface = LaptopIface()
    plugin = _load(iface, qgis_new_project)
    try:
        fid, gcp = plugin.docks
        _with_scene(plugin, str(tmp_path))
        w = iface.window
        w.removeDockWidget(gcp)
        w.addDockWidget(Qt.RightDockWidgetArea, gcp)
        gcp.show()
        w.splitDockWidget(fid, gcp, Qt.Vertical)
        settle()
        assert not tabified(w, fid, gcp) and fid.isVisible() and gcp.isVisible()
        _window_fits(iface)
        for dock in (fid, gcp):
            assert dock.height() >= 150
            assert clipped_texts(dock) == [], dock.objectName()
    finally:
        _unload(plugin)
    # the user had them apart: a reload keeps them apart
    plugin = _load(iface, qgis_new_project)
    try:
        fid, gcp = plugin.docks
        assert not tabified(iface.window, fid, gcp)
        _window_fits(iface)
        iface.window.tabifyDockWidget(fid, gcp)
    finally:
        _unload(plugin)
    # tabified again: so after the next reload
    plugin = _load(iface, qgis_new_project)
    try:
        assert tabified(iface.window, *plugin.docks)
    finally:
        _unload(plugin)
    QgsProject.instance().removeAllMapLayers()
