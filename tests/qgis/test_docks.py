"""The Fiducials and Ground control docks in a real QGIS (offscreen), driven by simulated clicks.

Truth comes from tests/synthetic/frame_scene.py's synthetic photo (fiducial and GCP pixels, ground
coordinates, DEM) and from pyproj for the canvas CRS; the live solutions are compared
with direct calls of the core.
"""

from __future__ import annotations

import math
import os

import pytest
from pyproj import Transformer
from qgis.core import QgsCoordinateReferenceSystem, QgsProject, QgsRasterLayer
from qgis.PyQt.QtCore import QCoreApplication, QEvent

from tests.qgis.test_docks_support import (
    camera_state,
    click_map_point,
    drag_map_points,
    prepare_canvas,
    write_gcp_csv,
    write_scene_files,
)

EOV = "EPSG:23700"
WEB = "EPSG:3857"


@pytest.fixture
def scene_files(tmp_path):
    return write_scene_files(str(tmp_path))


@pytest.fixture
def docks(make_docks):
    return make_docks()


def _set_camera(fid, scene):
    fid._camera_edit("camera", lambda s: s.__setitem__("camera", camera_state(scene)))


def _independent_resection(session):
    """The core's resection of the autosaved project file (what the Processing algorithms solve)."""
    from core.project.document import load
    from core.project.orientation import solve_project

    return solve_project(load(session.project_path)).resection


def test_fiducial_clicks_land_on_known_pixels_and_rms_is_the_cores(docks, scene_files):
    from core.frame.interior import InteriorOrientation

    session, stack, fid, _gcp = docks
    scene, scan, _dem = scene_files
    assert fid.open_scan(scan)
    assert (session.width, session.height) == (scene.width, scene.height)
    _set_camera(fid, scene)
    order = list(scene.camera.fiducials_mm)
    worst = 0.0
    for n, k in enumerate(order):
        if n == 2:  # two marks placed: the others are predicted (guided picking)
            pred = session.predict_fiducials()
            assert set(pred) == set(order[2:])
            for j in order[2:]:
                assert math.dist(pred[j], scene.fiducials_true_px[j]) < 3.0
        fid.select_mark(k)
        col, row = scene.fiducials_px[k]
        expected = click_map_point(fid.canvas, col, -row, map_units_per_px=0.01)
        got = session.fiducials[k]
        # the click lands exactly where the canvas transform puts it …
        assert got[0] == pytest.approx(expected.x(), abs=1e-9)
        assert got[1] == pytest.approx(-expected.y(), abs=1e-9)
        # … which is the known pixel to 0.01 px (half a screen pixel at 0.01 px/screen px)
        worst = max(worst, abs(got[0] - col), abs(got[1] - row))
    assert worst <= 0.01
    assert len(session.fiducials) == 8
    io = session.interior
    assert io is not None
    ids, pix, mm = session.fiducial_arrays()
    ref = InteriorOrientation.fit(pix, mm, ids=ids)
    assert io.rms_um == pytest.approx(ref.rms_um, rel=1e-12)
    assert io.rms_px == pytest.approx(ref.rms_px, rel=1e-12)
    assert f"{ref.rms_um:.1f} µm" in fid.rmsLabel.text()
    assert f"{ref.rms_px:.2f} px" in fid.rmsLabel.text()
    # 0.3 px measurement noise on 100 µm… here 200 µm pixels: RMS well below 1 px
    assert ref.rms_px < 1.0
    # the scene's scan is rotated by 90°: the dock says so
    assert "90" in fid.rotationLabel.text()
    # the residual table shows the core's residuals
    row0 = order.index(ids[0])
    assert fid.fiducialTable.item(row0, 5).text() == f"{ref.residuals_um[0, 0]:.1f}"
    # every mark is drawn on the scan canvas
    assert len(fid.canvas.marks("fiducials")) == 8


def test_undo_restores_the_previous_state_and_the_autosaved_file(docks, scene_files):
    from core.project import document as cp

    session, stack, fid, _gcp = docks
    scene, scan, _dem = scene_files
    fid.open_scan(scan)
    _set_camera(fid, scene)
    states = [session.state()]
    for k in ("1", "2", "3"):
        fid.select_mark(k)
        col, row = scene.fiducials_px[k]
        click_map_point(fid.canvas, col, -row, map_units_per_px=0.05)
        states.append(session.state())
    assert len(session.fiducials) == 3
    # drag mark 3 by (+4, −3) px
    c3, r3 = session.fiducials["3"]
    fid.canvas.zoom_to_pixel(c3, r3, half_width_px=20)
    drag_map_points(fid.canvas, c3, -r3, c3 + 4, -(r3 - 3))
    assert session.fiducials["3"][0] == pytest.approx(c3 + 4, abs=0.2)
    assert session.fiducials["3"][1] == pytest.approx(r3 - 3, abs=0.2)
    stack.undo()
    assert session.state() == states[3]
    stack.undo()
    assert session.state() == states[2]
    on_disk = cp.load(session.project_path)
    assert {f.id for f in on_disk.fiducials} == {"1", "2"}
    stack.redo()
    assert session.state() == states[3]
    assert {f.id for f in cp.load(session.project_path).fiducials} == {"1", "2", "3"}
    stack.setIndex(1)  # back to just after the camera was set
    assert session.state() == states[0]
    stack.undo()
    assert session.camera["fiducials_mm"] == {}


def test_gcp_clicks_on_scan_and_main_canvas_dem_z_and_live_resection(docks, scene_files, qgis_canvas):
    session, stack, fid, gcp = docks
    scene, scan, dem_path = scene_files
    fid.open_scan(scan)
    _set_camera(fid, scene)
    fid._camera_edit(
        "marks", lambda s: s.__setitem__("fiducials", {k: list(v) for k, v in scene.fiducials_px.items()})
    )
    assert session.interior is not None

    dem = QgsRasterLayer(dem_path, "dem")
    assert dem.isValid()
    QgsProject.instance().addMapLayer(dem)
    gcp.demCombo.setLayer(dem)
    gcp.crsWidget.setCrs(QgsCoordinateReferenceSystem(EOV))
    assert session.crs == EOV

    canvas = qgis_canvas
    canvas.setDestinationCrs(QgsCoordinateReferenceSystem(WEB))
    prepare_canvas(canvas)
    to_web = Transformer.from_crs(EOV, WEB, always_xy=True)
    to_eov = Transformer.from_crs(WEB, EOV, always_xy=True)

    points = scene.gcps[:6]
    for n, p in enumerate(points):
        if n == 5:  # from 3 GCPs on: guided picking — click the ground first, see the prediction
            ex, ey = to_web.transform(p.x, p.y)
            gcp.gcpTable.clearSelection()
            gcp.pickMapButton.setChecked(True)
            click_map_point(canvas, ex, ey, map_units_per_px=0.01)
            new = session.gcps[-1]
            assert new["col"] is None and new["x"] is not None
            assert gcp._predicted_pixel is not None
            assert math.dist(gcp._predicted_pixel, (p.true_col, p.true_row)) < 3.0
            assert len(gcp.canvas.marks("predicted")) == 1
            exp = click_map_point(gcp.canvas, p.col, -p.row, map_units_per_px=0.01)
            assert new["id"] == session.gcps[-1]["id"] and len(session.gcps) == 6
            assert session.gcps[-1]["col"] == pytest.approx(exp.x(), abs=1e-9)
            assert gcp._predicted_pixel is None and not gcp.canvas.marks("predicted")
            continue
        gcp.pickScanButton.setChecked(True)
        exp = click_map_point(gcp.canvas, p.col, -p.row, map_units_per_px=0.01)
        g = session.gcps[-1]
        assert len(session.gcps) == n + 1
        assert (g["col"], g["row"]) == (pytest.approx(exp.x(), abs=1e-9), pytest.approx(-exp.y(), abs=1e-9))
        assert abs(g["col"] - p.col) <= 0.01 and abs(g["row"] - p.row) <= 0.01
        # the scan click armed the main-canvas tool for the ground click
        assert gcp.pickMapButton.isChecked() and canvas.mapTool() is gcp.map_tool
        ex, ey = to_web.transform(p.x, p.y)
        clicked = click_map_point(canvas, ex, ey, map_units_per_px=0.01)
        g = session.gcps[-1]
        gx, gy = to_eov.transform(clicked.x(), clicked.y())
        assert g["x"] == pytest.approx(gx, abs=1e-4) and g["y"] == pytest.approx(gy, abs=1e-4)
        assert abs(g["x"] - p.x) < 0.02 and abs(g["y"] - p.y) < 0.02  # 0.01 m/screen px
        # Z: bilinear in the DEM (tests.synthetic.frame_scene's own interpolation as the truth)
        assert g["z_source"] == "dem:dem"
        assert g["z"] == pytest.approx(float(scene.dem_height(g["x"], g["y"])), abs=1e-3)
        if n >= 2:
            assert session.resection is not None, session.resection_error
            ref = _independent_resection(session)
            assert session.resection.rms_px == pytest.approx(ref.rms_px, rel=1e-9)
            assert session.resection.rms_m == pytest.approx(ref.rms_m, rel=1e-9)
            assert f"{ref.rms_px:.2f} px" in gcp.rmsLabel.text()
        else:
            assert session.resection is None
    # the live projection centre (in the object CRS: the default frame is local ENU) agrees
    # with the scene's truth within 4 reported σ
    centre, std = session.resection.centre_crs, session.resection.std
    for i, truth in enumerate((scene.exterior.x0, scene.exterior.y0, scene.exterior.z0)):
        est = centre[i]
        assert abs(est - truth) < 4 * std[i] + 0.01, (i, est, truth, std[i])
    # residual vectors are drawn on both canvases
    assert gcp.canvas._items.get("residuals")
    assert any(type(i).__name__ == "QgsRubberBand" for i in gcp._main_items)
    # the table shows the core's residuals in px and m
    ref = _independent_resection(session)
    r0 = ref.residual(session.gcps[0]["id"])
    assert gcp.gcpTable.item(0, 9).text() == f"{r0.length_px:.2f}"
    assert gcp.gcpTable.item(0, 10).text() == f"{r0.length_m:.3f}"
    # Z overridden by hand
    gcp.gcpTable.item(0, 5).setText("150.25")
    assert session.gcps[0]["z"] == 150.25 and session.gcps[0]["z_source"] == "manual"
    # delete, undo puts it back in place
    before = session.state()
    gcp.select_gcp(session.gcps[1]["id"])
    gcp.delete_selected()
    assert len(session.gcps) == 5
    stack.undo()
    assert session.state() == before
    gcp.pickMapButton.setChecked(False)
    assert canvas.mapTool() is not gcp.map_tool
    QgsProject.instance().removeMapLayer(dem.id())


def test_import_export_points_and_csv(docks, scene_files, tmp_path):
    session, stack, fid, gcp = docks
    scene, scan, _dem = scene_files
    fid.open_scan(scan)
    session.crs = EOV
    path = write_gcp_csv(os.path.join(str(tmp_path), "gcps.csv"), scene)
    assert gcp.import_points(path) == len(scene.gcps)
    assert [g["id"] for g in session.gcps] == [p.id for p in scene.gcps]
    out = gcp.export_points(os.path.join(str(tmp_path), "out.points"))
    assert out
    from core.project.document import read_georeferencer_points

    back = read_georeferencer_points(out)
    assert len(back.gcps) == len(scene.gcps)
    assert back.gcps[0].row == pytest.approx(scene.gcps[0].row, abs=1e-3)
    stack.undo()
    assert session.gcps == []


def test_missing_algorithm_gives_a_message_not_a_traceback(docks, scene_files):
    session, stack, fid, gcp = docks
    fid.open_scan(scene_files[1])
    assert gcp.run_algorithm("rpcortho:no_such_algorithm") is False
    assert "rpcortho:no_such_algorithm" in gcp.saveLabel.text()


def test_overview_task_builds_overviews_in_the_background(tmp_path, qgis_app):
    from osgeo import gdal
    from qgis.core import QgsApplication
    from rpc_ortho.ui.tasks import BuildOverviewsTask, has_overviews

    path = os.path.join(str(tmp_path), "big.tif")
    ds = gdal.GetDriverByName("GTiff").Create(path, 1500, 1200, 1, gdal.GDT_Byte)
    ds.GetRasterBand(1).Fill(7)
    ds = None
    assert not has_overviews(path)
    task = BuildOverviewsTask(path)
    done = []
    task.finished_ok.connect(done.append)
    QgsApplication.taskManager().addTask(task)
    for _ in range(500):
        qgis_app.processEvents()
        if done:
            break
        import time

        time.sleep(0.01)
    assert done == [path]
    assert has_overviews(path)
    assert os.path.exists(path + ".ovr")


def test_unload_leaves_nothing_behind(qgis_iface, qgis_app, qgis_canvas, qgis_new_project):
    import rpc_ortho

    from tests.qgis.test_plugin_load import _snapshot

    canvas = qgis_canvas
    before = _snapshot(qgis_iface)
    items_before = len(canvas.scene().items())
    tool_before = canvas.mapTool()
    plugin = rpc_ortho.classFactory(qgis_iface)
    plugin.initGui()
    assert len(plugin.docks) == 2
    titles = {d.windowTitle() for d in plugin.docks}
    assert len(titles) == 2
    toggles = [a for a in plugin.actions if a.isCheckable()]
    assert len(toggles) == 2
    toggles[0].trigger()
    assert not plugin.docks[0].isHidden()
    gcp = plugin.docks[1]
    gcp.pickMapButton.setChecked(True)
    assert canvas.mapTool() is gcp.map_tool
    gcp.session.gcps.append({"id": "1", "col": None, "row": None, "x": 0.0, "y": 0.0, "z": None})
    gcp.refresh()
    assert len(canvas.scene().items()) > items_before
    plugin.unload()
    qgis_app.processEvents()
    QCoreApplication.sendPostedEvents(None, QEvent.DeferredDelete)
    after = _snapshot(qgis_iface)
    assert after["docks"] == before["docks"]
    assert not after["actions"]
    assert after["toolbars"] == before["toolbars"]
    assert len(canvas.scene().items()) == items_before
    assert canvas.mapTool() is tool_before
    assert not plugin.docks and not plugin._connections


def test_loupe_magnifies_the_scan_under_the_cursor(docks, scene_files):
    from qgis.core import QgsPointXY
    from qgis.PyQt.QtCore import QPoint
    from qgis.PyQt.QtTest import QTest

    session, stack, fid, _gcp = docks
    scene, scan, _dem = scene_files
    fid.open_scan(scan)
    canvas = fid.canvas
    canvas.zoom_to_pixel(300.0, 400.0, half_width_px=100.0)
    pos = QPoint(150, 220)
    QTest.mouseMove(canvas.viewport(), pos)
    under = canvas.getCoordinateTransform().toMapCoordinates(pos.x(), pos.y())
    loupe = canvas.loupe
    assert not loupe.isHidden()
    c = loupe.extent().center()
    assert (c.x(), c.y()) == (pytest.approx(under.x(), abs=1e-6), pytest.approx(under.y(), abs=1e-6))
    assert loupe.mapUnitsPerPixel() == pytest.approx(canvas.mapUnitsPerPixel() / loupe.zoom, rel=1e-3)
    assert loupe.cross.center() == QgsPointXY(under)
    fid.loupeCheck.setChecked(False)
    assert loupe.isHidden()
    QTest.mouseMove(canvas.viewport(), QPoint(100, 100))
    assert loupe.isHidden()


def test_a_damaged_project_file_is_reported_and_never_overwritten(docks, scene_files):
    session, stack, fid, _gcp = docks
    scene, scan, _dem = scene_files
    project = os.path.splitext(scan)[0] + ".rpcortho.json"
    with open(project, "w") as f:
        f.write('{"format": "rpc_ortho.project", "version": 1, "image": ')  # truncated
    before = open(project, "rb").read()
    assert fid.open_scan(scan)
    assert "cannot be read" in fid.overviewLabel.text()
    _set_camera(fid, scene)
    fid.select_mark("1")
    click_map_point(fid.canvas, 100.0, -100.0, map_units_per_px=0.05)
    assert "Autosave off" in fid.saveLabel.text()
    assert "1" in session.fiducials  # the user can keep working …
    assert open(project, "rb").read() == before  # … but the file is left as it was


def test_pick_on_map_takes_one_click_and_clicks_outside_the_scan_are_refused(docks, scene_files, qgis_canvas):
    """Regression (issue 10 §5): Pick on map stayed on after a pick, so every later click on the
    main map silently added a ground-only GCP; clicks outside the scan (col −1639) were accepted."""
    from qgis.gui import QgsMapToolPan

    session, stack, fid, gcp = docks
    scene, scan, _dem = scene_files
    fid.open_scan(scan)
    _set_camera(fid, scene)
    gcp.crsWidget.setCrs(QgsCoordinateReferenceSystem(EOV))
    canvas = qgis_canvas
    canvas.setDestinationCrs(QgsCoordinateReferenceSystem(EOV))
    prepare_canvas(canvas)
    pan = QgsMapToolPan(canvas)
    canvas.setMapTool(pan)

    # a click left of the scan on the scan canvas: refused, with a message
    gcp.pickScanButton.setChecked(True)
    exp = click_map_point(gcp.canvas, -1639.0, -500.0, map_units_per_px=0.5)
    assert exp.x() < 0
    assert session.gcps == [] and "outside the scan" in gcp.saveLabel.text()
    click_map_point(gcp.canvas, scene.width + 10.0, -500.0, map_units_per_px=0.5)
    assert session.gcps == []
    assert canvas.mapTool() is pan  # nothing armed the main map
    # the same on the Fiducials dock's canvas
    fid.select_mark("1")
    click_map_point(fid.canvas, 500.0, 30.0, map_units_per_px=0.5)  # row −30
    assert session.fiducials == {} and "outside the scan" in fid.overviewLabel.text()

    # scan click → the main map's pick tool is armed; one ground click → back to the pan tool
    p = scene.gcps[0]
    click_map_point(gcp.canvas, p.col, -p.row, map_units_per_px=0.05)
    assert len(session.gcps) == 1 and canvas.mapTool() is gcp.map_tool and gcp.pickMapButton.isChecked()
    click_map_point(canvas, p.x, p.y, map_units_per_px=0.01)
    g = session.gcps[0]
    assert abs(g["x"] - p.x) < 0.01 and abs(g["y"] - p.y) < 0.01
    assert not gcp.pickMapButton.isChecked()
    assert canvas.mapTool() is pan
    # later clicks on the main map add nothing
    for dx in (100.0, 200.0):
        click_map_point(canvas, p.x + dx, p.y, map_units_per_px=0.01)
    assert len(session.gcps) == 1
    assert session.gcps[0]["x"] == g["x"]
    # a typed col off the scan is refused too
    gcp.gcpTable.item(0, 1).setText("-1639")
    assert session.gcps[0]["col"] == g["col"] and "outside the scan" in gcp.saveLabel.text()
