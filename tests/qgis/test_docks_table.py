"""The GCP table (issue 16): sortable by any column with rows still tied to their GCP, dX/dY
columns, the ids always in view, a context menu (zoom to, recenter, rename, delete); the
Fiducials table in natural id order, also after Turn ids.

Truth: the live resection's own residuals (session.resection) and the synthetic scene.
"""

from __future__ import annotations

import math
import os

import pytest
from qgis.core import QgsCoordinateReferenceSystem, QgsProject
from qgis.PyQt.QtGui import QColor

from tests.qgis.test_docks_support import camera_state, prepare_canvas, write_gcp_csv, write_scene_files


@pytest.fixture
def docks(tmp_path, make_docks, qgis_canvas):
    session, stack, fid, gcp = make_docks()
    scene, scan, dem = write_scene_files(str(tmp_path))
    fid.open_scan(scan)
    fid._camera_edit("camera", lambda s: s.__setitem__("camera", camera_state(scene)))
    fid._camera_edit(
        "marks", lambda s: s.__setitem__("fiducials", {k: list(v) for k, v in scene.fiducials_px.items()})
    )
    QgsProject.instance().setCrs(QgsCoordinateReferenceSystem(scene.crs))
    qgis_canvas.setDestinationCrs(QgsCoordinateReferenceSystem(scene.crs))
    prepare_canvas(qgis_canvas)
    gcp.crsWidget.setCrs(QgsCoordinateReferenceSystem(scene.crs))
    gcp.import_points(write_gcp_csv(os.path.join(str(tmp_path), "g.csv"), scene))
    return scene, session, stack, fid, gcp


def _texts(table, col):
    return [table.item(r, col).text() for r in range(table.rowCount())]


def test_sorting_keeps_rows_tied_to_their_gcps_and_dx_dy_are_the_residuals(docks):
    from rpc_ortho.ui.gcp_dock import C_DX, C_DY, C_VPX, C_Z

    scene, session, stack, fid, gcp = docks
    res = {r.id: r for r in session.resection.residuals}
    assert len(res) == len(scene.gcps) >= 6
    t = gcp.gcpTable
    t.sortByColumn(C_VPX, 1)  # descending |v|
    order = [gcp.gcp_id_at(r) for r in range(t.rowCount())]
    assert order == sorted(res, key=lambda k: -res[k].length_px)
    assert order != [g["id"] for g in session.gcps]  # the sort did reorder
    for row, gid in enumerate(order):
        assert t.verticalHeaderItem(row).text() == gid  # the row header follows its row
        assert t.item(row, C_DX).text() == f"{res[gid].dx_m:.3f}"
        assert t.item(row, C_DY).text() == f"{res[gid].dy_m:.3f}"
    # numbers sort as numbers, not as text ("10.5" < "9.1" as text)
    vals = [float(v) for v in _texts(t, C_VPX)]
    assert vals == sorted(vals, reverse=True)
    # an edit in a sorted row changes that row's GCP, and the selection follows it
    worst = order[0]
    t.selectRow(0)
    assert gcp.selected_gcp() == worst
    t.item(0, C_Z).setText("123.5")
    assert session.gcp(worst)["z"] == 123.5
    assert gcp.selected_gcp() == worst
    assert t.item(gcp.gcp_row(worst), C_Z).text() == "123.50"
    # back to the session's order
    gcp.table_menu("").actions()[-1].trigger()
    assert [gcp.gcp_id_at(r) for r in range(t.rowCount())] == [g["id"] for g in session.gcps]


def test_the_ids_stay_in_view_when_the_table_is_scrolled_right(docks):
    from rpc_ortho.ui.gcp_dock import C_ID

    scene, session, stack, fid, gcp = docks
    t = gcp.gcpTable
    t.resize(380, 300)  # narrower than the columns: a horizontal scroll bar
    gcp.show()
    t.horizontalScrollBar().setValue(t.horizontalScrollBar().maximum())
    assert t.horizontalScrollBar().maximum() > 0
    assert t.isColumnHidden(C_ID)
    assert t.verticalHeader().isVisible() and t.verticalHeader().width() > 0
    assert [t.verticalHeaderItem(r).text() for r in range(t.rowCount())] == [g["id"] for g in session.gcps]


def test_context_menu_zooms_recenters_renames_and_deletes(docks, qgis_canvas):
    scene, session, stack, fid, gcp = docks
    g = session.gcps[2]
    gid = g["id"]
    actions = {a.text(): a for a in gcp.table_menu(gid).actions() if a.text()}
    assert set(actions) >= {f"Zoom to {gid}", f"Recenter on {gid}", f"Rename {gid}…", f"Delete {gid}"}
    actions[f"Zoom to {gid}"].trigger()
    ext = gcp.canvas.extent()
    assert ext.center().x() == pytest.approx(g["col"], abs=1.0)
    assert ext.center().y() == pytest.approx(-g["row"], abs=1.0)
    assert ext.width() <= 400.0  # zoomed in: ~200 px of the scan around the GCP
    assert gcp.map_canvas is qgis_canvas
    c = qgis_canvas.center()
    assert (c.x(), c.y()) == (pytest.approx(g["x"], abs=0.5), pytest.approx(g["y"], abs=0.5))
    # recenter on another GCP keeps the scale
    h = session.gcps[4]
    width = gcp.canvas.extent().width()
    gcp.table_menu(h["id"]).actions()[1].trigger()
    assert gcp.canvas.extent().width() == pytest.approx(width, rel=1e-6)
    assert gcp.canvas.extent().center().x() == pytest.approx(h["col"], abs=1.0)
    assert gcp.rename_gcp(gid, "P-renamed")
    assert session.gcp("P-renamed") is not None and session.gcp(gid) is None
    assert not gcp.rename_gcp("P-renamed", h["id"])  # taken: refused
    n = len(session.gcps)
    menu = gcp.table_menu("P-renamed")
    [a for a in menu.actions() if a.text() == "Delete P-renamed"][0].trigger()
    assert len(session.gcps) == n - 1 and session.gcp("P-renamed") is None
    stack.undo()
    assert session.gcp("P-renamed") is not None


def test_fiducial_rows_are_in_natural_order_after_turn_ids(docks):
    from rpc_ortho.ui.fiducials_dock import COL_ID

    scene, session, stack, fid, gcp = docks
    cal = scene.camera.fiducials_mm
    wrong = {}
    for k, pos in scene.fiducials_px.items():
        xi, eta = cal[k]
        j = min(cal, key=lambda m: (cal[m][0] + eta) ** 2 + (cal[m][1] - xi) ** 2)
        wrong[j] = list(pos)
    # the camera's marks listed in another order than 1…8 (as a camera file may list them)
    cam = camera_state(scene)
    cam["fiducials_mm"] = dict(reversed(list(cam["fiducials_mm"].items())))
    cam["name"] = "reordered"
    fid._camera_edit("cam", lambda s: s.__setitem__("camera", cam))
    assert list(session.camera["fiducials_mm"])[0] == "8"
    fid._camera_edit("marks", lambda s: s.__setitem__("fiducials", wrong))
    assert fid.relabel_marks(turn=True)
    ids = _texts(fid.fiducialTable, COL_ID)
    assert ids == sorted(cal, key=int), ids


def _screen_lengths(canvas, group):
    from qgis.gui import QgsRubberBand

    mupp = canvas.mapUnitsPerPixel()
    return [
        b.asGeometry().length() / mupp for b in canvas._items.get(group, []) if isinstance(b, QgsRubberBand)
    ]


def test_residual_vectors_show_at_full_view_with_a_scale_and_labels_stay_in_view(docks):
    from qgis.PyQt.QtTest import QTest

    scene, session, stack, fid, gcp = docks
    for dock, rms in ((fid, session.interior.rms_px), (gcp, session.resection.rms_px)):
        c = dock.canvas
        c.zoomToFullExtent()
        dock._draw()
        QTest.qWait(20)
        lengths = _screen_lengths(c, "residuals")
        assert lengths, dock.objectName()
        rms_screen = (sum(v * v for v in lengths) / len(lengths)) ** 0.5
        assert rms_screen >= 10.0, (dock.objectName(), rms_screen)  # was < 1 px in the Fiducials dock
        scale = c.residual_scale
        assert scale.isVisible() and "px residual" in scale.text()
        value, bar = scale.bar()
        assert 20.0 <= bar <= 200.0
        assert bar == value * scale.exaggeration / c.mapUnitsPerPixel()
        # the scale's claim holds: the RMS vector's screen length is rms × exaggeration
        assert rms_screen == pytest.approx(rms * scale.exaggeration / c.mapUnitsPerPixel(), rel=0.05)
    # a mark at the scan's top-right corner keeps its label inside the canvas
    c = fid.canvas
    c.zoomToFullExtent()
    c.add_mark("edge", session.width - 1.0, 0.5, "EDGE-LABEL", QColor(255, 0, 0))
    label = [i for i in c._items["edge"] if hasattr(i, "detach")][0]
    r = label.sceneBoundingRect()
    assert r.top() >= 0 and r.right() <= c.viewport().width() + 1, (r, c.viewport().size())
    c.clear_marks("edge")


def test_the_scan_pops_out_into_a_large_window_with_its_marks_and_tools_and_comes_back(docks):
    from qgis.PyQt.QtTest import QTest

    scene, session, stack, fid, gcp = docks
    bar, canvas = gcp.scanBar, gcp.canvas
    n_marks = len(canvas.marks("gcps"))
    assert n_marks == len(session.gcps)
    bar.popOutAction.setChecked(True)
    window = bar.popup
    assert window is not None and window.isVisible()
    assert canvas.window() is window and bar.window() is window  # the very canvas moved
    assert window.width() > gcp.width()
    assert canvas.mapTool() is gcp.tool and len(canvas.marks("gcps")) == n_marks
    # navigation there: zoom to the selected GCP, pan on and off
    g = session.gcps[3]
    gcp.select_gcp(g["id"])
    bar.zoomSelectionAction.trigger()
    assert canvas.extent().center().x() == pytest.approx(g["col"], abs=1.0)
    w0 = canvas.extent().width()
    bar.zoomOutAction.trigger()
    assert canvas.extent().width() > w0
    bar.zoomInAction.trigger()
    bar.panAction.setChecked(True)
    assert canvas.mapTool() is bar.pan_tool
    bar.panAction.setChecked(False)
    assert canvas.mapTool() is gcp.tool
    window.close()  # closing the window gives the canvas back to the dock
    QTest.qWait(10)
    assert not bar.popOutAction.isChecked() and bar.popup is None
    assert canvas.window() is gcp.window() and gcp.canvasHost.isAncestorOf(canvas)
    bar.zoomFullAction.trigger()
    assert canvas.extent().contains(canvas.layer.extent()) or canvas.extent().width() >= session.width


def test_the_scan_follows_the_main_map_when_linked(docks, qgis_canvas):
    from qgis.core import QgsPointXY, QgsRectangle

    scene, session, stack, fid, gcp = docks
    g = session.gcps[5]
    zs = [p["z"] for p in session.gcps]
    gcp.canvas.zoom_to_pixel(100.0, 100.0, half_width_px=150.0)
    width = gcp.canvas.extent().width()
    gcp.linkAction.setChecked(True)
    qgis_canvas.setExtent(QgsRectangle(g["x"] - 300, g["y"] - 300, g["x"] + 300, g["y"] + 300))
    c = gcp.canvas.extent().center()
    expected = session.predict_gcp_pixel(g["x"], g["y"], sum(zs) / len(zs))  # the live orientation's
    assert (c.x(), -c.y()) == (pytest.approx(expected[0], abs=0.5), pytest.approx(expected[1], abs=0.5))
    assert abs(c.x() - g["col"]) < 60 and abs(-c.y() - g["row"]) < 60  # near the GCP on the scan
    assert gcp.canvas.extent().width() == pytest.approx(width, rel=1e-6)  # the scan's zoom is kept
    gcp.linkAction.setChecked(False)
    qgis_canvas.setCenter(QgsPointXY(g["x"] + 2000, g["y"]))
    assert gcp.canvas.extent().center() == c  # unlinked: the scan stays


def test_the_main_map_follows_the_scan_when_linked_without_a_feedback_loop(docks, qgis_canvas):
    """Two-way link: panning/zooming the scan recentres the main map (its scale kept) on the
    ground point of the scan's centre through the live orientation — the map centre projects
    back onto the scan centre (< 0.05 px) and lies near the GCP whose pixel was centred; each
    view moves once per user action (no ping-pong between the two extentsChanged signals)."""
    from qgis.core import QgsPointXY, QgsRectangle

    scene, session, stack, fid, gcp = docks
    g = session.gcps[5]
    zs = [p["z"] for p in session.gcps]
    qgis_canvas.setExtent(QgsRectangle(g["x"] - 3000, g["y"] - 3000, g["x"] + 3000, g["y"] + 3000))
    gcp.linkAction.setChecked(True)
    map_width = qgis_canvas.extent().width()
    moves = {"map": 0, "scan": 0}
    qgis_canvas.extentsChanged.connect(lambda: moves.__setitem__("map", moves["map"] + 1))
    gcp.canvas.extentsChanged.connect(lambda: moves.__setitem__("scan", moves["scan"] + 1))
    gcp.canvas.setCenter(QgsPointXY(g["col"], -g["row"]))  # the user pans the scan onto GCP g
    assert moves == {"map": 1, "scan": 1}, moves
    m = qgis_canvas.extent().center()
    back = session.predict_gcp_pixel(m.x(), m.y(), sum(zs) / len(zs))
    assert back[0] == pytest.approx(g["col"], abs=0.05) and back[1] == pytest.approx(g["row"], abs=0.05)
    assert math.hypot(m.x() - g["x"], m.y() - g["y"]) < 30.0  # metres: the mean height, not g's
    assert qgis_canvas.extent().width() == pytest.approx(map_width, rel=1e-6)  # the map's scale kept
    gcp.canvas.zoom_to_pixel(g["col"] + 200.0, g["row"], half_width_px=50.0)  # a zoom moves it too
    m2 = qgis_canvas.extent().center()
    assert math.hypot(m2.x() - m.x(), m2.y() - m.y()) > 1.0
    gcp.linkAction.setChecked(False)
    c = qgis_canvas.extent().center()
    gcp.canvas.setCenter(QgsPointXY(g["col"] - 300.0, -g["row"]))
    assert qgis_canvas.extent().center() == c  # unlinked: the map stays
