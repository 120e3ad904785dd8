"""Editing in the docks: spreadsheet paste, camera library, GCP drag, keyboard, layer list."""

from __future__ import annotations

import os

import pytest
from qgis.core import QgsProject, QgsRasterLayer
from qgis.PyQt.QtCore import Qt
from qgis.PyQt.QtTest import QTest

from tests.qgis.test_docks_support import click_map_point, drag_map_points, write_scene_files


@pytest.fixture
def docks(tmp_path, monkeypatch, make_docks):
    monkeypatch.setenv("RPC_ORTHO_CAMERA_LIBRARY", os.path.join(str(tmp_path), "cameras"))
    session, stack, fid, gcp = make_docks()
    scene, scan, dem = write_scene_files(str(tmp_path))
    fid.open_scan(scan)
    return scene, session, stack, fid, gcp


def test_paste_fiducials_and_distortion_from_a_spreadsheet(docks):
    scene, session, stack, fid, _gcp = docks
    text = "\n".join(f"{k}\t{xi}\t{eta}" for k, (xi, eta) in scene.camera.fiducials_mm.items())
    assert fid.paste_marks(text) == 8
    assert session.camera["fiducials_mm"]["3"] == [106.002, -105.996]
    assert fid.fiducialTable.rowCount() == 8
    # European spreadsheet: semicolons and decimal commas
    table = scene.camera.distortion_table()
    text = "\n".join(f"{r:.1f};{d:.1f}".replace(".", ",") for r, d in table)
    assert fid.paste_distortion(text) == len(table)
    assert session.camera["distortion_table"][3] == [pytest.approx(table[3][0]), pytest.approx(table[3][1])]
    assert fid.curve.curve is not None  # the fitted curve is drawn
    # the fitted Δr reproduces the calibration table (rounded to 0.1 µm) within 0.1 µm
    for r, d in table:
        assert abs(fid.curve.curve(r) - d) < 0.1
    stack.undo()
    assert session.camera["distortion_table"] == []
    assert fid.paste_marks("no numbers here") == 0


def test_camera_library_save_and_load(docks):
    scene, session, stack, fid, _gcp = docks
    fid.paste_marks("A\t-106\t106\nB\t106\t106\nC\t106\t-106")
    fid.focalSpin.setValue(88.123)
    fid._on_camera_field()
    fid.cameraNameEdit.setText("Wild RC-8 88 mm")
    fid._on_camera_field()
    path = fid.save_camera()
    assert os.path.exists(path)
    fid._camera_edit("reset", lambda s: s.__setitem__("camera", {"focal_mm": 152.0, "fiducials_mm": {}}))
    assert session.camera["focal_mm"] == 152.0
    fid.libraryCombo.setCurrentIndex(fid.libraryCombo.findText("Wild RC-8 88 mm"))
    fid.load_camera()
    assert session.camera["focal_mm"] == pytest.approx(88.123)
    assert set(session.camera["fiducials_mm"]) == {"A", "B", "C"}
    assert fid.focalSpin.value() == pytest.approx(88.123)
    # saving another camera under the same name asks first; yes keeps the previous file as .bak
    before = open(path, encoding="utf-8").read()
    fid.focalSpin.setValue(88.5)
    fid._on_camera_field()
    asked = []
    fid.confirm = lambda question: asked.append(question) or False  # no: nothing is written
    assert fid.save_camera() == ""
    assert asked and "Wild RC-8 88 mm" in asked[0] and open(path, encoding="utf-8").read() == before
    assert not os.path.exists(path + ".bak")
    fid.confirm = lambda question: True
    assert fid.save_camera() == path
    assert open(path + ".bak", encoding="utf-8").read() == before
    assert '"focal_mm": 88.5' in open(path, encoding="utf-8").read()
    assert sorted(os.listdir(os.path.dirname(path))) == ["Wild RC-8 88 mm.json", "Wild RC-8 88 mm.json.bak"]


def test_gcp_drag_delete_key_and_undo(docks):
    scene, session, stack, _fid, gcp = docks
    p = scene.gcps[0]
    click_map_point(gcp.canvas, p.col, -p.row, map_units_per_px=0.05)
    assert len(session.gcps) == 1
    gid = session.gcps[0]["id"]
    c0, r0 = session.gcps[0]["col"], session.gcps[0]["row"]
    gcp.canvas.zoom_to_pixel(c0, r0, half_width_px=20)
    end = drag_map_points(gcp.canvas, c0, -r0, c0 - 5, -(r0 + 6))
    g = session.gcp(gid)
    assert (g["col"], g["row"]) == (pytest.approx(end.x(), abs=1e-9), pytest.approx(-end.y(), abs=1e-9))
    assert len(session.gcps) == 1  # a drag moves, it does not add
    stack.undo()
    assert (session.gcp(gid)["col"], session.gcp(gid)["row"]) == (c0, r0)
    gcp.select_gcp(gid)
    gcp.gcpTable.setFocus()
    QTest.keyClick(gcp.gcpTable, Qt.Key_Delete)
    assert session.gcps == []
    QTest.keyClick(gcp.gcpTable, Qt.Key_Z, Qt.ControlModifier)
    assert [g["id"] for g in session.gcps] == [gid]


def test_scan_list_follows_the_project_layers(docks, tmp_path):
    scene, session, stack, fid, _gcp = docks
    n = fid.scanCombo.count()
    layer = QgsRasterLayer(os.path.join(str(tmp_path), "dem.tif"), "another scan")
    QgsProject.instance().addMapLayer(layer)
    assert fid.scanCombo.count() == n + 1 and fid.scanCombo.findText("another scan") >= 0
    QgsProject.instance().removeMapLayer(layer.id())
    assert fid.scanCombo.findText("another scan") < 0


def test_changing_the_gcp_crs_transforms_the_gcps_and_undo_restores(docks):
    from pyproj import Transformer
    from qgis.core import QgsCoordinateReferenceSystem

    scene, session, stack, _fid, gcp = docks
    gcp.crsWidget.setCrs(QgsCoordinateReferenceSystem(scene.crs))
    p = scene.gcps[0]
    gcp.place_on_ground(p.x, p.y, p.z)
    before = session.state()
    gcp.crsWidget.setCrs(QgsCoordinateReferenceSystem("EPSG:4326"))
    g = session.gcps[0]
    lon, lat = Transformer.from_crs(scene.crs, "EPSG:4326", always_xy=True).transform(p.x, p.y)
    assert session.crs == "EPSG:4326"
    assert g["x"] == pytest.approx(lon, abs=1e-7) and g["y"] == pytest.approx(lat, abs=1e-7)
    assert g["z"] == p.z
    stack.undo()
    assert session.state() == before
    assert gcp.crsWidget.crs().authid() == scene.crs


def test_use_and_check_boxes_are_undoable_edits(docks):
    scene, session, stack, _fid, gcp = docks
    gcp.place_on_ground(1.0, 2.0, 3.0)
    item = gcp.gcpTable.item(0, 8)
    item.setCheckState(Qt.Checked)
    assert session.gcps[0]["check"] is True
    gcp.gcpTable.item(0, 7).setCheckState(Qt.Unchecked)
    assert session.gcps[0]["enabled"] is False
    stack.undo()
    stack.undo()
    assert session.gcps[0]["check"] is False and session.gcps[0]["enabled"] is True


def test_marks_identified_on_a_turned_scan_are_relabelled_without_reclicking(docks):
    from core.frame.interior import InteriorOrientation
    from tests.qgis.test_docks_support import camera_state

    scene, session, stack, fid, _gcp = docks
    fid._camera_edit("camera", lambda s: s.__setitem__("camera", camera_state(scene)))
    cal = scene.camera.fiducials_mm
    # the user took the scan's rotation the wrong way: each position got the id of the mark
    # 90° counter-clockwise of the right one (ξ, η) → (−η, ξ)
    wrong = {}
    for k, pos in scene.fiducials_px.items():
        xi, eta = cal[k]
        j = min(cal, key=lambda m: (cal[m][0] + eta) ** 2 + (cal[m][1] - xi) ** 2)
        wrong[j] = list(pos)
    fid._camera_edit("marks", lambda s: s.__setitem__("fiducials", wrong))
    assert session.fiducials != {k: list(v) for k, v in scene.fiducials_px.items()}
    assert "90" not in fid.rotationLabel.text()
    assert fid.relabel_marks(turn=True)
    assert session.fiducials == {k: list(v) for k, v in scene.fiducials_px.items()}
    assert "90" in fid.rotationLabel.text()
    ids, pix, mm = session.fiducial_arrays()
    assert session.interior.rms_um == pytest.approx(InteriorOrientation.fit(pix, mm, ids=ids).rms_um)
    stack.undo()
    assert session.fiducials == wrong
    assert fid.relabel_marks(turn=False)  # mirror twice is the identity
    assert fid.relabel_marks(turn=False)
    assert session.fiducials == wrong


def test_camera_json_of_generate_rpc_vrt_loads_and_bad_files_are_refused_in_the_dock(docks, tmp_path):
    """Regression (issue 10 §5): the camera.json that Generate RPC VRT reads (distortion_table
    {r_mm, delta_r_um, sign: "measured_minus_ideal…"}) raised ValueError in the dock's refresh."""
    import json

    from rpc_ortho.ui.fiducials_dock import camera_library_dir

    scene, session, stack, fid, _gcp = docks
    lib = camera_library_dir()
    os.makedirs(lib, exist_ok=True)
    cam = (
        scene.camera.to_dict()
    )  # what tests.synthetic.frame_scene writes as camera.json for the Processing algorithm
    assert isinstance(cam["distortion_table"], dict)
    with open(os.path.join(lib, "rc10.json"), "w", encoding="utf-8") as f:
        json.dump(cam, f)
    fid.refresh_library()
    fid.libraryCombo.setCurrentIndex(fid.libraryCombo.findText("rc10"))
    assert fid.load_camera()
    c = session.camera
    assert c["focal_mm"] == scene.camera.focal_mm
    assert c["principal_point_mm"] == list(scene.camera.principal_point_mm)
    assert c["symmetry_point_mm"] == list(scene.camera.symmetry_point_mm)
    assert c["fiducials_mm"] == {k: list(v) for k, v in scene.camera.fiducials_mm.items()}
    assert c["distortion_table"] == [list(t) for t in scene.camera.distortion_table()]
    assert c["distortion_sign"] == 1
    assert fid.focalSpin.value() == pytest.approx(scene.camera.focal_mm)
    assert fid.distortionTable.rowCount() == len(scene.camera.distortion_table())
    # the fitted curve reproduces the scene's Δr(r) (the table is rounded to 0.1 µm)
    for r in (20.0, 80.0, 150.0):
        assert abs(fid.curve.curve(r) - float(scene.camera.delta_r_um(r))) < 0.1
    # the opposite convention ("ideal minus measured") gives sign −1, as the algorithm reads it
    cam["distortion_table"]["sign"] = "ideal_minus_measured"
    with open(os.path.join(lib, "rc10.json"), "w", encoding="utf-8") as f:
        json.dump(cam, f)
    assert fid.load_camera()
    assert session.camera["distortion_sign"] == -1
    # an orientation project file's camera (distortion {r_mm, delta_r_um, sign}) loads too
    from core.project.document import save

    session.camera["name"] = "from the project"
    project = session.to_project()
    ppath = os.path.join(str(tmp_path), "other.rpcortho.json")
    save(project, ppath)
    stack.undo()
    assert fid.load_camera(ppath)
    assert session.camera["distortion_sign"] == -1 and len(session.camera["distortion_table"]) == 16
    # files the dock cannot use: a message in the dock, the camera unchanged, no exception
    before = session.state()
    bad = {
        "garbage.json": "{not json",
        "list.json": "[1, 2]",
        "nofocal.json": json.dumps({"name": "x"}),
        "rows.json": json.dumps({"focal_mm": 152, "distortion_table": [[10, 1, 2]]}),
        "sign.json": json.dumps(
            {"focal_mm": 152, "distortion_table": {"r_mm": [1], "delta_r_um": [1], "sign": "?"}}
        ),
        "film.json": json.dumps({"focal_mm": 152, "fiducials_mm": {"1": [86.0, 2208.0]}}),
        "nan.json": '{"focal_mm": NaN}',
    }
    for name, text in bad.items():
        p = os.path.join(str(tmp_path), name)
        with open(p, "w", encoding="utf-8") as f:
            f.write(text)
        fid.overviewLabel.setText("")
        assert fid.load_camera(p) is False, name
        assert name in fid.overviewLabel.text() and "not loaded" in fid.overviewLabel.text(), name
        assert session.state() == before, name
        if name == "film.json":
            assert "outside the film" in fid.overviewLabel.text()


def test_pasted_marks_are_read_by_their_header_and_values_off_the_film_are_refused(docks, tmp_path):
    """Regression (issue 10 §5): a pasted `id,col,row,…` fiducial CSV was taken as ξ, η
    (ξ = 86 mm, η = 2208 mm); now the header names the columns and values off the film or the
    scan are refused with a message, nothing changed."""
    from tests.synthetic import frame_scene as sc

    scene, session, stack, fid, _gcp = docks
    paths = sc.write_scene(scene, str(tmp_path / "files"), truth_ortho=False)
    csv_text = open(paths["fiducials_csv"], encoding="utf-8").read()  # id,col,row,xi_mm,eta_mm
    assert csv_text.startswith("id,col,row,")
    assert fid.paste_marks(csv_text) == 8
    for k, (c, r) in scene.fiducials_px.items():
        assert session.fiducials[k] == [pytest.approx(c, abs=5e-4), pytest.approx(r, abs=5e-4)]
        xi, eta = scene.camera.fiducials_mm[k]
        assert session.camera["fiducials_mm"][k] == [
            pytest.approx(xi, abs=5e-4),
            pytest.approx(eta, abs=5e-4),
        ]
    assert "ξ, η (mm) and measured col, row (px)" in fid.overviewLabel.text()
    # with the calibration and the positions, the interior orientation is the core's
    assert session.interior is not None and session.interior.rms_px < 1.0
    stack.undo()
    assert session.fiducials == {} and session.camera["fiducials_mm"] == {}

    # only col, row (the Processing algorithm's fiducial CSV): measured positions, calibration untouched
    only = "id;col;row;enabled\n" + "\n".join(f"{k};{c};{r};1" for k, (c, r) in scene.fiducials_px.items())
    assert fid.paste_marks(only) == 8
    assert session.camera["fiducials_mm"] == {} and len(session.fiducials) == 8
    stack.undo()
    # headers in the calibration report's words: "Mark, ξ (mm), η (mm)"
    text = "Mark\tξ (mm)\tη (mm)\n" + "\n".join(
        f"{k}\t{x}\t{y}" for k, (x, y) in scene.camera.fiducials_mm.items()
    )
    assert fid.paste_marks(text) == 8
    assert session.camera["fiducials_mm"]["3"] == [106.002, -105.996] and session.fiducials == {}
    stack.undo()

    before = session.state()
    refused = {
        # the old trap: pixel positions without a header are not film millimetres
        "1,86.0,2208.0\n2,2214.0,2210.0": "outside the film",
        "id,x_mm,y_mm\n1,-106,106\n2,160.5,0": "outside the film",
        "id,col,row\n1,-1639,500": "outside the scan",
        f"id,col,row\n1,100,{scene.height + 5}": "outside the scan",
        "id,col,row\n1,abc,500": "not a number",
        "id,foo,bar\n1,2,3": "names no column",
        "id,xi\n1,2": "without",
    }
    for text, why in refused.items():
        fid.overviewLabel.setText("")
        assert fid.paste_marks(text) == 0, text
        assert why in fid.overviewLabel.text(), (text, fid.overviewLabel.text())
        assert session.state() == before, text
    assert "header row such as id,col,row" in (fid.paste_marks("1,86.0,2208.0") or fid.overviewLabel.text())
    # a typed ξ beyond the film is refused as well
    fid.paste_marks("A\t-106\t106")
    fid.fiducialTable.item(0, 1).setText("2208")
    assert session.camera["fiducials_mm"]["A"] == [-106.0, 106.0]
    assert "outside the film" in fid.overviewLabel.text()
