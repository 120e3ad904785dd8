"""What the docks tell the user (issue 16): σ0 without redundancy, messages that do not go
stale, where Z came from, what Export writes and says.

Truth: the synthetic scene (tests/synthetic/frame_scene.py) and the files written by the dock,
read back with the core's own readers.
"""

from __future__ import annotations

import os

import pytest
from qgis.core import QgsCoordinateReferenceSystem

from tests.qgis.test_docks_support import camera_state, write_gcp_csv, write_scene_files


@pytest.fixture
def docks(tmp_path, monkeypatch, make_docks):
    monkeypatch.setenv("RPC_ORTHO_CAMERA_LIBRARY", os.path.join(str(tmp_path), "cameras"))
    session, stack, fid, gcp = make_docks(shown=False)
    scene, scan, dem = write_scene_files(str(tmp_path))
    return scene, scan, session, stack, fid, gcp


def _camera(fid, scene):
    fid._camera_edit("camera", lambda s: s.__setitem__("camera", camera_state(scene)))


def test_sigma0_with_three_marks_or_three_gcps_is_no_nan(docks, tmp_path):
    scene, scan, session, stack, fid, gcp = docks
    fid.open_scan(scan)
    _camera(fid, scene)
    ids = list(scene.fiducials_px)
    for k in ids[:3]:  # affine: 6 parameters from 3 marks, redundancy 0
        fid.place_mark(k, *scene.fiducials_px[k])
    assert session.interior is not None and session.interior.redundancy == 0
    text = fid.rmsLabel.text()
    assert "nan" not in text.lower() and "σ0 not estimable" in text, text
    fid.place_mark(ids[3], *scene.fiducials_px[ids[3]])
    assert session.interior.redundancy == 2
    assert f"σ0 {session.interior.sigma0_um:.1f} µm" in fid.rmsLabel.text()
    for k in ids[4:]:
        fid.place_mark(k, *scene.fiducials_px[k])
    # three GCPs: 6 unknowns of the resection, redundancy 0
    path = os.path.join(str(tmp_path), "three.csv")
    with open(path, "w") as f:
        f.write("id,col,row,x,y,z,check\n")
        for p in scene.gcps[:3]:
            f.write(f"{p.id},{p.col},{p.row},{p.x},{p.y},{p.z},0\n")
    gcp.crsWidget.setCrs(QgsCoordinateReferenceSystem(scene.crs))
    assert gcp.import_points(path) == 3
    assert session.resection is not None and session.resection.redundancy == 0
    text = gcp.rmsLabel.text()
    assert "nan" not in text.lower() and "σ0 not estimable" in text, text


def test_messages_do_not_go_stale(docks, tmp_path):
    scene, scan, session, stack, fid, gcp = docks
    fid.open_scan(scan)
    _camera(fid, scene)
    assert fid.save_camera()
    assert "Camera saved" in fid.overviewLabel.text()
    k = next(iter(scene.fiducials_px))
    fid.place_mark(k, *scene.fiducials_px[k])  # the next edit: the message is history
    assert "Camera saved" not in fid.overviewLabel.text()
    assert fid.saveLabel.text() == "Saved scan.rpcortho.json"
    # another scan: the save line names its project, not the previous scan's
    import shutil

    other = os.path.join(str(tmp_path), "scan2.tif")
    shutil.copy(scan, other)
    fid.open_scan(other)
    for dock in (fid, gcp):
        assert "scan.rpcortho.json" not in dock.saveLabel.text(), dock.saveLabel.text()
    assert "scan2.rpcortho.json" in fid.saveLabel.text()
    fid.open_scan(scan)
    assert "scan2" not in fid.saveLabel.text() and "scan.rpcortho.json" in fid.saveLabel.text()


def test_imported_z_is_shown_as_imported_and_typed_z_as_typed(docks, tmp_path):
    from rpc_ortho.ui.gcp_dock import C_ZSRC

    scene, scan, session, stack, fid, gcp = docks
    fid.open_scan(scan)
    gcp.crsWidget.setCrs(QgsCoordinateReferenceSystem(scene.crs))
    gcp.import_points(write_gcp_csv(os.path.join(str(tmp_path), "g.csv"), scene))
    assert {g["z_source"] for g in session.gcps} == {"gcp file"}
    assert gcp.gcpTable.item(0, C_ZSRC).text() == "GCP file"
    gid = session.gcps[0]["id"]
    from rpc_ortho.ui.commands import EditGcpCommand

    stack.push(EditGcpCommand(session, gid, "z", z=101.0, z_source="manual"))
    row = session.gcp_index(gid)
    assert gcp.gcpTable.item(row, C_ZSRC).text() == "typed"


def test_export_writes_check_points_disabled_and_no_scan_says_so(docks, tmp_path):
    from core.project.document import read_georeferencer_points

    scene, scan, session, stack, fid, gcp = docks
    out = os.path.join(str(tmp_path), "none.points")
    assert gcp.export_points(out) == ""
    assert not os.path.exists(out)
    assert "Nothing to export" in gcp.saveLabel.text() and "Exported 0" not in gcp.saveLabel.text()
    fid.open_scan(scan)
    gcp.crsWidget.setCrs(QgsCoordinateReferenceSystem(scene.crs))
    path = os.path.join(str(tmp_path), "g.csv")
    with open(path, "w") as f:
        f.write("id,col,row,x,y,z,check\n")
        for i, p in enumerate(scene.gcps):
            f.write(f"{p.id},{p.col},{p.row},{p.x},{p.y},{p.z},{int(i < 2)}\n")
    assert gcp.import_points(path) == len(scene.gcps)
    assert gcp.export_points(out) == out
    back = read_georeferencer_points(out).gcps
    assert [g.enabled for g in back] == [i >= 2 for i in range(len(scene.gcps))]
    assert f"Exported {len(scene.gcps)} GCPs" in gcp.saveLabel.text()


def test_camera_library_follows_its_folder_and_the_scan_combo_tells_scans_apart(docks, tmp_path):
    import json
    import shutil

    from qgis.core import QgsProject, QgsRasterLayer
    from qgis.PyQt.QtCore import Qt
    from qgis.PyQt.QtTest import QTest

    scene, scan, session, stack, fid, gcp = docks
    folder = os.environ["RPC_ORTHO_CAMERA_LIBRARY"]
    os.makedirs(folder, exist_ok=True)
    fid.refresh_library()
    assert fid.libraryCombo.count() == 0
    with open(os.path.join(folder, "RC-10 153 mm.json"), "w", encoding="utf-8") as f:
        json.dump(camera_state(scene), f)  # a camera file copied into the library by hand
    for _ in range(50):
        QTest.qWait(20)
        if fid.libraryCombo.count():
            break
    assert [fid.libraryCombo.itemText(i) for i in range(fid.libraryCombo.count())] == ["RC-10 153 mm"]
    assert fid.libraryCombo.itemData(0, Qt.ToolTipRole).endswith("RC-10 153 mm.json")
    # two scans called scan.tif from two folders: told apart by their folder, full path as tooltip
    other_dir = os.path.join(str(tmp_path), "1962")
    os.makedirs(other_dir)
    other = shutil.copy(scan, os.path.join(other_dir, "scan.tif"))
    layers = [QgsRasterLayer(p, "scan.tif") for p in (scan, other)]
    QgsProject.instance().addMapLayers(layers)
    texts = [fid.scanCombo.itemText(i) for i in range(1, fid.scanCombo.count())]
    assert len(set(texts)) == len(texts) == 2 and any("1962/" in t for t in texts), texts
    tips = {fid.scanCombo.itemData(i, Qt.ToolTipRole) for i in range(1, fid.scanCombo.count())}
    assert tips == {scan, other}
    QgsProject.instance().removeAllMapLayers()


def test_reports_are_shown_inside_qgis_with_their_path_and_a_message_bar_button(docks, tmp_path, qgis_iface):
    from qgis.PyQt.QtWidgets import QPushButton

    scene, scan, session, stack, fid, gcp = docks
    fid.open_scan(scan)
    path = os.path.join(str(tmp_path), "scan_report.html")
    with open(path, "w", encoding="utf-8") as f:
        f.write("<html><body><h1>Accuracy</h1><p>RMS 0.31 px at 8 GCPs</p></body></html>")
    gcp.open_reports = True
    gcp.report_ready(path)
    viewer = gcp.report_viewer
    assert viewer.isVisible() and "RMS 0.31 px at 8 GCPs" in viewer.text()
    assert viewer.pathLabel.text() == os.path.abspath(path)
    assert path in gcp.saveLabel.text()
    item = qgis_iface.messageBar().currentItem()
    assert item is not None and path in item.text()
    viewer.close()
    buttons = [b for b in item.findChildren(QPushButton) if b.text() == "Show report"]
    assert buttons
    buttons[0].click()
    assert gcp.report_viewer is not viewer and gcp.report_viewer.isVisible()
    gcp.report_viewer.close()


def test_orthorectify_options_reach_the_algorithm(docks, tmp_path):
    from qgis.core import QgsApplication

    scene, scan, session, stack, fid, gcp = docks
    fid.open_scan(scan)
    alg = QgsApplication.processingRegistry().createAlgorithmById("rpcortho:orthorectify")
    if alg is None:
        from rpc_ortho.provider.orthorectify import OrthorectifyAlgorithm

        alg = OrthorectifyAlgorithm()
        alg.initAlgorithm()
    params = gcp.algorithm_parameters(alg)
    assert params["RESAMPLING"] == 0 and params["RESOLUTION"] == 0.0  # near, the GSD
    assert params["OUTPUT"] == gcp.default_ortho()
    assert gcp.ortho_options.outputWidget.lineEdit().placeholderText() == gcp.default_ortho()
    opts = gcp.ortho_options
    opts.resamplingCombo.setCurrentIndex(opts.resamplingCombo.findData("cubic"))
    opts.resolutionSpin.setValue(1.5)
    out = os.path.join(str(tmp_path), "mine")
    opts.outputWidget.setFilePath(out)
    params = gcp.algorithm_parameters(alg)
    names = [alg.parameterDefinition("RESAMPLING").options()[params["RESAMPLING"]]]
    assert names == ["cubic"] and params["RESOLUTION"] == 1.5 and params["OUTPUT"] == out + ".tif"
