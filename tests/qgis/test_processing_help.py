"""The Processing algorithms' Help button, icons and dialog defaults (issue 16).

- helpUrl() of every algorithm is a file:// URL of a page bundled in the plugin (help/en, and
  help/hu under a Hungarian QGIS) that exists and documents every parameter of the algorithm
  as it is now (its description) — not a docs.qgis.org address that does not exist;
- every algorithm has its own SVG icon (not the provider's);
- Orthorectify's dialog pre-selects the raster with RPCs as input, a DEM as DEM (never the active
  8-bit orthophoto) and the GCPs' CRS of the RPC raster's project as target CRS.
- Generate RPC VRT's dialog pre-selects the GCP CRS and the (checked) DEM of the scan's project.
"""

from __future__ import annotations

import html
import os

import pytest
from osgeo import gdal
from qgis.core import QgsCoordinateReferenceSystem, QgsProject, QgsRasterLayer
from qgis.PyQt.QtCore import QSettings, QUrl

from tests.conftest import ROOT


def _algorithms():
    from rpc_ortho.provider.provider import algorithm_classes

    out = []
    for cls in algorithm_classes():
        alg = cls()
        alg.initAlgorithm()
        out.append(alg)
    return out


def test_help_button_opens_a_bundled_page_that_documents_every_parameter(qgis_app):
    algs = _algorithms()
    assert len(algs) >= 4
    for alg in algs:
        url = QUrl(alg.helpUrl())
        assert url.isLocalFile(), (alg.name(), alg.helpUrl())
        path = url.toLocalFile()
        assert os.path.isfile(path), f"{alg.name()}: no bundled help page {path} (make help)"
        assert os.path.realpath(path).startswith(os.path.realpath(ROOT) + os.sep)
        assert os.path.basename(os.path.dirname(path)) == "en"
        text = open(path, encoding="utf-8").read()
        assert html.escape(alg.displayName()) in text
        for p in alg.parameterDefinitions():
            if not p.flags() & p.FlagHidden:
                assert html.escape(p.description()) in text, (
                    f"{alg.name()}: help page lacks parameter {p.name()} '{p.description()}': make help"
                )


def test_help_pages_in_hungarian_under_hu(qgis_app):
    s = QSettings()
    old = s.value("locale/userLocale", None)
    s.setValue("locale/userLocale", "hu_HU")
    try:
        for alg in _algorithms():
            path = QUrl(alg.helpUrl()).toLocalFile()
            assert os.path.isfile(path) and os.path.basename(os.path.dirname(path)) == "hu", path
    finally:
        if old is None:
            s.remove("locale/userLocale")
        else:
            s.setValue("locale/userLocale", old)


def test_every_algorithm_has_its_own_icon(qgis_app):
    from rpc_ortho.provider.help import icon_path

    algs = _algorithms()
    paths = [icon_path(a.name()) for a in algs]
    for alg, path in zip(algs, paths):
        assert os.path.isfile(path) and os.path.basename(path) != "icon.svg", alg.name()
        assert not alg.icon().isNull()
    assert len(set(paths)) == len(paths)


def _raster(path, dtype, bands=1, rpc=False, project=None, geo=True):
    ds = gdal.GetDriverByName("GTiff").Create(path, 20, 20, bands, dtype)
    if geo:
        ds.SetGeoTransform((650000.0, 10.0, 0.0, 240000.0, 0.0, -10.0))
    if rpc:
        ds.SetMetadata(
            {
                "LINE_OFF": "10",
                "SAMP_OFF": "10",
                "LAT_OFF": "47",
                "LONG_OFF": "19",
                "HEIGHT_OFF": "100",
                "LINE_SCALE": "10",
                "SAMP_SCALE": "10",
                "LAT_SCALE": "0.01",
                "LONG_SCALE": "0.01",
                "HEIGHT_SCALE": "100",
                "LINE_NUM_COEFF": " ".join(["0", "1"] + ["0"] * 18),
                "LINE_DEN_COEFF": " ".join(["1"] + ["0"] * 19),
                "SAMP_NUM_COEFF": " ".join(["0", "0", "1"] + ["0"] * 17),
                "SAMP_DEN_COEFF": " ".join(["1"] + ["0"] * 19),
            },
            "RPC",
        )
    if project:
        ds.SetMetadataItem("RPCORTHO_PROJECT", project)
    ds = None
    return path


def test_orthorectify_dialog_defaults_are_the_rpc_raster_a_dem_and_the_gcp_crs(
    qgis_app, qgis_new_project, tmp_path, monkeypatch, write_scene_project
):
    from rpc_ortho.provider import dialog_defaults

    scene, paths = write_scene_project(str(tmp_path), 200.0)
    d = str(tmp_path)
    rpc = _raster(
        os.path.join(d, "scan_rpc.tif"), gdal.GDT_Byte, rpc=True, project=paths["project"], geo=False
    )
    dem = _raster(os.path.join(d, "dtm.tif"), gdal.GDT_Float32)
    ortho = _raster(os.path.join(d, "scan_ortho.tif"), gdal.GDT_Byte)  # 8-bit, georeferenced: not a DEM
    layers = [QgsRasterLayer(p, os.path.basename(p)) for p in (rpc, dem, ortho)]
    assert all(lyr.isValid() for lyr in layers)
    QgsProject.instance().addMapLayers(layers)  # the orthophoto last: what QGIS would pre-select
    QgsProject.instance().setCrs(QgsCoordinateReferenceSystem("EPSG:3857"))
    monkeypatch.setattr(dialog_defaults, "in_desktop", lambda: True)
    alg = [a for a in _algorithms() if a.name() == "orthorectify"][0]
    assert alg.parameterDefinition("INPUT").defaultValue() == layers[0].id()
    assert alg.parameterDefinition("DEM").defaultValue() == layers[1].id()
    crs = alg.parameterDefinition("TARGET_CRS").defaultValue()
    assert crs == scene.crs, crs  # the GCPs' (object) CRS of the RPC raster's project
    # under qgis_process (no desktop): no guessed layers at all
    monkeypatch.setattr(dialog_defaults, "in_desktop", lambda: False)
    alg = [a for a in _algorithms() if a.name() == "orthorectify"][0]
    assert alg.parameterDefinition("INPUT").defaultValue() is None
    assert alg.parameterDefinition("DEM").defaultValue() is None
    QgsProject.instance().removeAllMapLayers()


@pytest.mark.parametrize("name", ["generaterpcvrt"])
def test_the_dem_of_generate_rpc_vrt_says_when_it_is_needed(qgis_app, name):
    alg = [a for a in _algorithms() if a.name() == name][0]
    p = alg.parameterDefinition("DEM")
    assert p.flags() & p.FlagOptional
    assert ".points" in p.help() and "height range" in p.help()


def test_no_text_is_clipped_in_the_algorithm_dialogs_in_hungarian(
    qgis_app, qgis_processing, provider_loaded, monkeypatch, qgis_new_project
):
    """Every algorithm's Processing dialog on a laptop screen (1000 × 700 px) under the Hungarian
    translation: no button, combo box or one-line label narrower than its text."""
    from processing.gui import ParametersPanel
    from processing.gui.AlgorithmDialog import AlgorithmDialog
    from qgis.core import QgsApplication
    from qgis.PyQt.QtCore import QCoreApplication, QTranslator

    from tests.qgis.laptop import LaptopIface, clipped_texts, settle

    laptop = LaptopIface()
    monkeypatch.setattr(ParametersPanel, "iface", laptop)  # a real browser model for the file widgets

    tr = QTranslator()
    assert tr.load(os.path.join(ROOT, "i18n", "rpc_ortho_hu.qm"))
    QCoreApplication.installTranslator(tr)
    try:
        provider = QgsApplication.processingRegistry().providerById("rpcortho")
        assert provider is not None and len(provider.algorithms()) >= 4
        for alg in provider.algorithms():
            dialog = AlgorithmDialog(alg.create(), parent=laptop.window)
            dialog.resize(1000, 700)
            dialog.show()
            settle()
            assert dialog.windowTitle() == alg.create().displayName()  # Hungarian
            assert clipped_texts(dialog) == [], alg.name()
            dialog.close()
            dialog.deleteLater()
    finally:
        QCoreApplication.removeTranslator(tr)
        laptop.window.close()
        laptop.window.deleteLater()


def test_generate_rpc_vrt_dialog_defaults_are_the_gcp_crs_and_dem_of_the_scans_project(
    qgis_app, qgis_new_project, tmp_path, monkeypatch, write_scene_project
):
    """The dialog's GCP CRS and DEM come from the project of the scan in the QGIS project (even
    when an orthophoto was added after it); a project DEM that is not a DEM (8-bit) is not
    offered; no desktop (qgis_process): no defaults."""
    from rpc_ortho.core import project as pj
    from rpc_ortho.provider import dialog_defaults

    scene, paths = write_scene_project(str(tmp_path), 200.0)
    project = pj.load(paths["project"])
    assert project.settings.dem and os.path.isfile(project.settings.dem)
    ds = gdal.Open(project.settings.dem)
    assert ds.RasterCount == 1 and ds.GetRasterBand(1).DataType != gdal.GDT_Byte
    ds = None
    ortho = _raster(os.path.join(str(tmp_path), "other_ortho.tif"), gdal.GDT_Byte)  # no project
    layers = [QgsRasterLayer(p, os.path.basename(p)) for p in (paths["scan"], ortho)]
    assert all(lyr.isValid() for lyr in layers)
    QgsProject.instance().addMapLayers(layers)  # the orthophoto last
    QgsProject.instance().setCrs(QgsCoordinateReferenceSystem("EPSG:3857"))
    monkeypatch.setattr(dialog_defaults, "in_desktop", lambda: True)

    def defaults():
        alg = [a for a in _algorithms() if a.name() == "generaterpcvrt"][0]
        crs = alg.parameterDefinition("GCP_CRS").defaultValue()
        return (QgsCoordinateReferenceSystem(crs).authid() if crs else None), alg.parameterDefinition(
            "DEM"
        ).defaultValue()

    crs, dem = defaults()
    assert crs == QgsCoordinateReferenceSystem(scene.crs).authid() != "EPSG:3857", crs  # the GCPs' CRS
    assert dem == project.settings.dem
    # a project whose DEM is an 8-bit raster: the CRS still, no DEM
    project.settings.dem = _raster(os.path.join(str(tmp_path), "byte_dem.tif"), gdal.GDT_Byte)
    pj.save(project, paths["project"])
    assert defaults() == (crs, None)
    monkeypatch.setattr(dialog_defaults, "in_desktop", lambda: False)
    assert defaults() == (None, None)
    QgsProject.instance().removeAllMapLayers()


def test_generate_rpc_vrt_defaults_prefer_the_selected_scans_project(
    qgis_app, qgis_new_project, tmp_path, monkeypatch, write_scene_project
):
    """Two scans with projects in different GCP CRSs: the selected one (the active layer) gives
    the defaults, not the newest."""
    import shutil

    from rpc_ortho.core import project as pj
    from rpc_ortho.provider import dialog_defaults

    scene, paths = write_scene_project(str(tmp_path), 200.0)
    other_scan = os.path.join(str(tmp_path), "other_scan.tif")
    shutil.copyfile(paths["scan"], other_scan)
    other = pj.load(paths["project"])
    other.object_crs = "EPSG:32634"
    other.settings.dem = None
    pj.save(other, pj.default_project_path(other_scan))
    layers = [QgsRasterLayer(p, os.path.basename(p)) for p in (paths["scan"], other_scan)]
    assert all(lyr.isValid() for lyr in layers)
    for lyr in layers:  # one by one, as a user adds them: the other scan is the newest, on top
        QgsProject.instance().addMapLayer(lyr)
    monkeypatch.setattr(dialog_defaults, "in_desktop", lambda: True)

    def gcp_crs():
        alg = [a for a in _algorithms() if a.name() == "generaterpcvrt"][0]
        return QgsCoordinateReferenceSystem(alg.parameterDefinition("GCP_CRS").defaultValue()).authid()

    monkeypatch.setattr(dialog_defaults, "_active_layer", lambda: None)
    assert gcp_crs() == "EPSG:32634"  # nothing selected: the newest scan's project
    monkeypatch.setattr(dialog_defaults, "_active_layer", lambda: layers[0])
    assert gcp_crs() == QgsCoordinateReferenceSystem(scene.crs).authid() != "EPSG:32634"
    QgsProject.instance().removeAllMapLayers()
