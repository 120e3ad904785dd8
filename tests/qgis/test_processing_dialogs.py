"""The Processing dialogs of every algorithm, in English and Hungarian, clip no text (issue 16).

QGIS's own algorithm dialog (processing.gui.AlgorithmDialog, as the Toolbox and the plugin's
menu open it) is built for each algorithm of the provider at its default size (688 × 523 px, it
fits a 1366 × 768 screen), the advanced parameters expanded, under the locale's translations
(the plugin's .qm; QGIS's own qgis_hu.qm too when installed, as a Hungarian QGIS loads it).
Then no button (check boxes of the boolean parameters, the dialog's buttons), one-line label or
combo box is narrower than its text (tests/qgis/laptop.py clipped_texts), and every option of
every enum parameter fits its combo box (the user may pick any of them); and each text of ours
(a parameter's label with QGIS's "[optional]", a check box, every enum option) is whole inside
the parameters pane as it opens (394 px beside the help, 376 px inside its scroll bar) — no
horizontal scrolling to read a label. (QGIS's own widgets are QGIS's: the CRS selector and "Open
output file after running algorithm" are wider than the pane in Hungarian.)
"""

from __future__ import annotations

import os

import pytest
from qgis.core import QgsProcessingParameterEnum
from qgis.PyQt.QtCore import QCoreApplication, QEvent, QPoint, QSettings, QTranslator
from qgis.PyQt.QtWidgets import QCheckBox, QComboBox, QLabel, QScrollArea, QSplitter

from tests.qgis.laptop import COMBO_CHROME_PX, SCREEN, clipped_texts, settle

QGIS_HU_QM = "/usr/share/qgis/i18n/qgis_hu.qm"
DEFAULT_DIALOG = (688, 523)  # QGIS 3.22's algorithm dialog as first opened (its .ui)
DEFAULT_SPLIT = (394, 256)  # the parameters pane and the help beside it


@pytest.fixture(params=["en", "hu"])
def dialogs_locale(request, qgis_iface, qgis_processing):
    """The plugin loaded under the locale (its translator installed by classFactory), its
    provider registered; QGIS's Hungarian translation too under hu when it is installed."""
    s = QSettings()
    old = s.value("locale/userLocale", None)
    s.setValue("locale/userLocale", "hu_HU" if request.param == "hu" else "en_US")
    qgis_tr = None
    if request.param == "hu" and os.path.exists(QGIS_HU_QM):
        qgis_tr = QTranslator()
        if qgis_tr.load(QGIS_HU_QM):
            QCoreApplication.installTranslator(qgis_tr)
    import rpc_ortho

    plugin = rpc_ortho.classFactory(qgis_iface)
    plugin.initProcessing()
    # pytest-qgis's iface answers browserModel() with a MagicMock; the dialog needs a real one
    from qgis.gui import QgsBrowserGuiModel

    model = QgsBrowserGuiModel()
    old_browser = qgis_iface.browserModel
    qgis_iface.browserModel = lambda: model
    yield request.param, plugin
    qgis_iface.browserModel = old_browser
    plugin.unload()
    if qgis_tr is not None:
        QCoreApplication.removeTranslator(qgis_tr)
    if old is None:
        s.remove("locale/userLocale")
    else:
        s.setValue("locale/userLocale", old)


def _enum_option_overflows(dlg, alg) -> list[str]:
    """Options of the algorithm's enum parameters wider than the combo box that shows them."""
    enums = [
        set(p.options()) for p in alg.parameterDefinitions() if isinstance(p, QgsProcessingParameterEnum)
    ]
    out = []
    for combo in dlg.findChildren(QComboBox):
        if not combo.isVisible():
            continue
        items = [combo.itemText(i) for i in range(combo.count())]
        if not items or not any(set(items) <= e for e in enums):
            continue  # not one of ours (a CRS, a layer list)
        for text in items:
            need = combo.fontMetrics().horizontalAdvance(text) + COMBO_CHROME_PX
            if need > combo.width():
                out.append(f'option "{text}" needs {need} px, combo {combo.width()} px')
    return out


def _ours_beyond_the_pane(dlg, alg) -> list[str]:
    """Texts of ours (labels, check boxes, enum options) that do not fit the visible width of the
    parameters pane: the widget's left edge in the pane + the width its text needs."""
    pane = [a for a in dlg.findChildren(QScrollArea) if a.isVisible() and a.widget() is not None][-1]
    view = pane.viewport().width()
    params = [p for p in alg.parameterDefinitions() if not p.flags() & p.FlagHidden]
    descriptions = {p.description() for p in params}
    enums = [set(p.options()) for p in params if isinstance(p, QgsProcessingParameterEnum)]
    out = []
    for w in pane.widget().findChildren(QLabel) + pane.widget().findChildren(QCheckBox):
        if not w.isVisible() or not any(w.text().startswith(d) for d in descriptions if d):
            continue
        need = w.sizeHint().width() if isinstance(w, QCheckBox) else w.minimumSizeHint().width()
        left = w.mapTo(pane.widget(), QPoint(0, 0)).x()
        if left + need > view:
            out.append(f'"{w.text()}" needs {left} + {need} px, pane {view} px')
    for combo in pane.widget().findChildren(QComboBox):
        items = [combo.itemText(i) for i in range(combo.count())]
        if not combo.isVisible() or not items or not any(set(items) <= e for e in enums):
            continue
        left = combo.mapTo(pane.widget(), QPoint(0, 0)).x()
        for text in items:
            need = combo.fontMetrics().horizontalAdvance(text) + COMBO_CHROME_PX
            if left + need > view:
                out.append(f'option "{text}" needs {left} + {need} px, pane {view} px')
    return out


def test_no_text_is_clipped_in_any_algorithm_dialog(dialogs_locale):
    from processing.gui.AlgorithmDialog import AlgorithmDialog
    from qgis.gui import QgsCollapsibleGroupBoxBasic

    lang, plugin = dialogs_locale
    algs = plugin.provider.algorithms()
    assert len(algs) >= 8
    names = {a.displayName() for a in algs}
    assert ("RPC VRT készítése" if lang == "hu" else "Generate RPC VRT") in names  # the locale took
    problems = {}
    for alg in algs:
        dlg = AlgorithmDialog(alg.create(), parent=None)
        try:
            dlg.show()
            settle()
            assert dlg.width() <= SCREEN[0] and dlg.height() <= SCREEN[1]
            # as QGIS opens it the first time (a size or splitter saved by another run aside)
            dlg.resize(*DEFAULT_DIALOG)
            dlg.findChild(QSplitter).setSizes(list(DEFAULT_SPLIT))
            settle()
            for group in dlg.findChildren(QgsCollapsibleGroupBoxBasic):
                group.setCollapsed(False)  # the advanced parameters
            settle()
            found = clipped_texts(dlg) + _enum_option_overflows(dlg, alg) + _ours_beyond_the_pane(dlg, alg)
            if found:
                problems[alg.id()] = found
        finally:
            dlg.close()
            dlg.deleteLater()
            QCoreApplication.sendPostedEvents(None, QEvent.DeferredDelete)
    assert not problems, "\n".join(f"{k}: {x}" for k, v in problems.items() for x in v)


def test_orthorectify_dialog_never_offers_the_orthophoto_as_dem(
    dialogs_locale, qgis_iface, qgis_new_project, tmp_path, monkeypatch, write_scene_project
):
    """The project holds the RPC raster and an 8-bit orthophoto (active), no DEM layer: the DEM is
    a required parameter, so QGIS's dialog would show the orthophoto as DEM; it shows the DEM file
    of the RPC raster's project (the dock's DEM) instead, and the GCPs' CRS as target CRS."""
    from osgeo import gdal
    from processing.gui.AlgorithmDialog import AlgorithmDialog
    from qgis.core import QgsApplication, QgsProject, QgsRasterLayer
    from rpc_ortho.provider import dialog_defaults

    from tests.qgis.test_processing_help import _raster

    lang, _plugin = dialogs_locale
    if lang == "hu":
        pytest.skip("the defaults do not depend on the language")
    scene, paths = write_scene_project(str(tmp_path), 200.0)
    rpc = _raster(
        str(tmp_path / "scan_rpc.tif"), gdal.GDT_Byte, rpc=True, project=paths["project"], geo=False
    )
    ortho = _raster(str(tmp_path / "scan_ortho.tif"), gdal.GDT_Byte)
    layers = [QgsRasterLayer(p, os.path.basename(p)) for p in (rpc, ortho)]
    QgsProject.instance().addMapLayers(layers)
    rpc_id = layers[0].id()
    monkeypatch.setattr(qgis_iface, "activeLayer", lambda: layers[1])
    monkeypatch.setattr(dialog_defaults, "in_desktop", lambda: True)
    alg = QgsApplication.processingRegistry().createAlgorithmById("rpcortho:orthorectify")
    dlg = AlgorithmDialog(alg, parent=None)
    try:
        dlg.show()
        settle()
        values = dlg.mainWidget().createProcessingParameters()
    finally:
        dlg.close()
        dlg.deleteLater()
        QgsProject.instance().removeAllMapLayers()
    assert values["INPUT"] == rpc_id
    assert values["DEM"] == paths["dem"], values["DEM"]  # not the orthophoto
    assert values["TARGET_CRS"].authid() == scene.crs


def test_bundled_help_pages_are_the_algorithms_current_help(qgis_app):
    """help/en and help/hu hold exactly what the algorithms say now (provider/help.py
    help_page_html; the Hungarian with the plugin's .qm): a help text, option or default changed
    in provider/ without `make help-pages` would leave the Help button showing the old one."""
    from rpc_ortho.provider.help import HELP_DIR, help_page_html
    from rpc_ortho.provider.provider import algorithm_classes

    stale = []
    for lang in ("en", "hu"):
        translator = None
        if lang == "hu":
            translator = QTranslator()
            assert translator.load(os.path.join(os.path.dirname(HELP_DIR), "i18n", "rpc_ortho_hu.qm"))
            QCoreApplication.installTranslator(translator)
        try:
            for cls in algorithm_classes():
                alg = cls()
                alg.initAlgorithm()
                path = os.path.join(HELP_DIR, lang, alg.name() + ".html")
                with open(path, encoding="utf-8") as f:
                    if f.read() != help_page_html(alg):
                        stale.append(os.path.relpath(path, os.path.dirname(HELP_DIR)))
        finally:
            if translator is not None:
                QCoreApplication.removeTranslator(translator)
    assert not stale, f"stale help pages (run `make help-pages`): {stale}"
