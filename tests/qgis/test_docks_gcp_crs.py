"""A GCP keeps its own CRS through the docks: session state, undo, autosave, display, import.

The project's object CRS is the scene's EPSG:23700 (EOV); two GCPs are given in other
CRSs (WGS 84 lon/lat and UTM 34N), as a `.points` file or a CSV with a `crs` column
would bring them. Truth: the project file as written before the docks touched it
(bit-identical x, y, crs after the autosave) and `core.project.orientation.solve_project` on
that original file (the same orientation after the autosave).
"""

from __future__ import annotations

import dataclasses
import os

import pytest
from pyproj import Transformer
from qgis.core import QgsCoordinateReferenceSystem
from qgis.PyQt.QtCore import Qt

from tests.qgis.test_docks_support import write_scene_files

FOREIGN = {0: "EPSG:4326", 1: "EPSG:32634"}  # index in project.gcps → the GCP's own CRS
C_X, C_Y = 3, 4  # gcp_dock's table columns


@pytest.fixture
def foreign_project(tmp_path):
    """The scene's project (object CRS EPSG:23700), GCPs 0 and 1 in their own CRS, saved beside the scan."""
    from core.project.document import default_project_path, save
    from tests.synthetic.frame_scene import scene_project

    scene, scan, dem = write_scene_files(str(tmp_path))
    project = scene_project(scene, scan)
    assert project.object_crs == "EPSG:23700"
    for i, crs in FOREIGN.items():
        g = project.gcps[i]
        g.x, g.y = Transformer.from_crs(project.object_crs, crs, always_xy=True).transform(g.x, g.y)
        g.crs = crs
    path = default_project_path(scan)
    save(project, path)
    return scene, scan, path


def _ground(project) -> dict:
    return {g.id: (g.x, g.y, g.z, g.crs) for g in project.gcps}


def _orientation(solution) -> list[float]:
    e = solution.resection.exterior
    return [e.x0, e.y0, e.z0, e.omega, e.phi, e.kappa, solution.resection.rms_px]


@pytest.fixture
def docks(make_docks):
    return make_docks(shown=False)


def test_own_crs_gcps_survive_session_undo_and_autosave(docks, foreign_project):
    from core.project.document import load
    from core.project.orientation import solve_project

    session, stack, fid, gcp = docks
    scene, scan, path = foreign_project
    original = load(path)
    reference = solve_project(original)
    assert fid.open_scan(scan)
    # edits through the dock, each autosaved; undo puts the state back
    start = session.state()
    other = session.gcps[2]["id"]
    gcp.gcpTable.item(2, 8).setCheckState(Qt.Checked)  # GCP 2 becomes a check point
    assert session.gcp(other)["check"] is True
    stack.undo()
    assert session.state() == start
    stack.redo()
    stack.undo()
    session.set_state(session.state())  # a snapshot round trip, autosaved
    back = load(path)
    assert _ground(back) == _ground(original)  # x, y, z and crs bit-identical in the file
    assert _orientation(solve_project(back)) == pytest.approx(_orientation(reference), rel=1e-12, abs=1e-12)
    # the session carries each GCP's CRS (state snapshots for undo included)
    own = {g["id"]: g["crs"] for g in session.gcps if g.get("crs")}
    assert own == {original.gcps[i].id: crs for i, crs in FOREIGN.items()}
    # the live orientation is the core's on the original file
    assert _orientation(session.solution) == pytest.approx(_orientation(reference), rel=1e-12, abs=1e-12)
    # reopened in fresh state: still the same
    session.gcps = []
    assert fid.open_scan(scan)
    assert _ground(session.to_project()) == _ground(original)  # (rpc_ortho.core is another module than core)


def test_the_table_shows_own_crs_gcps_in_the_dock_crs_and_a_crs_change_keeps_them(docks, foreign_project):
    from core.project.document import load

    session, stack, fid, gcp = docks
    scene, scan, path = foreign_project
    original = load(path)
    fid.open_scan(scan)
    assert gcp.gcp_crs().authid() == "EPSG:23700"
    # the table: every GCP in the dock's CRS (the WGS 84 and UTM points transformed for display)
    for i, p in enumerate(scene.gcps[:3]):
        assert float(gcp.gcpTable.item(i, C_X).text()) == pytest.approx(p.x, abs=1e-3)
        assert float(gcp.gcpTable.item(i, C_Y).text()) == pytest.approx(p.y, abs=1e-3)
    assert "EPSG:4326" in gcp.gcpTable.item(0, C_X).toolTip()
    assert gcp.gcpTable.item(2, C_X).toolTip() == ""  # in the object CRS
    # the main-canvas markers: each GCP where it lies (canvas in Web Mercator)
    gcp.map_canvas.setDestinationCrs(QgsCoordinateReferenceSystem("EPSG:3857"))
    gcp.refresh()
    markers = [m for m in gcp._main_items if type(m).__name__ == "QgsVertexMarker"]
    assert len(markers) == len(session.gcps)
    to_web = Transformer.from_crs("EPSG:23700", "EPSG:3857", always_xy=True)
    for m, p in zip(markers[:3], scene.gcps[:3]):
        assert (m.center().x(), m.center().y()) == pytest.approx(to_web.transform(p.x, p.y), abs=2e-3)
    # another dock CRS: the object-CRS GCPs are transformed into it, the own-CRS ones keep theirs
    before = session.state()
    gcp.crsWidget.setCrs(QgsCoordinateReferenceSystem("EPSG:3857"))
    assert session.crs == "EPSG:3857"
    for i, p in enumerate(scene.gcps[:3]):
        wx, wy = to_web.transform(p.x, p.y)
        assert float(gcp.gcpTable.item(i, C_X).text()) == pytest.approx(wx, abs=2e-3)
        assert float(gcp.gcpTable.item(i, C_Y).text()) == pytest.approx(wy, abs=2e-3)
    now = _ground(load(path))
    for i in FOREIGN:
        g = original.gcps[i]
        assert now[g.id] == (g.x, g.y, g.z, g.crs)
    g2 = original.gcps[2]
    assert now[g2.id][:2] == pytest.approx(to_web.transform(g2.x, g2.y), abs=1e-6)
    assert now[g2.id][3] is None  # in the (new) object CRS
    stack.undo()
    assert session.state() == before
    assert _ground(load(path)) == _ground(original)


def test_typing_x_of_an_own_crs_gcp_stores_it_in_the_dock_crs(docks, foreign_project):
    from core.project.document import load

    session, stack, fid, gcp = docks
    scene, scan, path = foreign_project
    fid.open_scan(scan)
    gid = session.gcps[0]["id"]
    p = scene.gcps[0]
    gcp.gcpTable.item(0, C_X).setText(f"{p.x + 10.0:.3f}")
    g = session.gcp(gid)
    assert g["crs"] is None  # now in the object CRS, as typed
    # y: the WGS 84 value transformed back (the EOV ⇄ WGS 84 round trip is good to 0.2 mm)
    assert g["x"] == pytest.approx(p.x + 10.0, abs=1e-3) and g["y"] == pytest.approx(p.y, abs=1e-3)
    stack.undo()
    assert session.gcp(gid)["crs"] == "EPSG:4326"
    assert _ground(load(path))[gid][3] == "EPSG:4326"


def test_imported_gcps_keep_the_crs_of_their_file(docks, foreign_project, tmp_path):
    from core.project.document import load, read_georeferencer_points, write_gcp_csv
    from core.project.orientation import solve_project

    session, stack, fid, gcp = docks
    scene, scan, path = foreign_project
    original = load(path)
    reference = solve_project(original)
    fid.open_scan(scan)
    # all GCPs re-imported from a CSV in UTM 34N (crs column), replacing the project's
    to_utm = Transformer.from_crs("EPSG:23700", "EPSG:32634", always_xy=True)
    from_own = {crs: Transformer.from_crs(crs, "EPSG:32634", always_xy=True) for crs in FOREIGN.values()}
    utm = []
    for g in original.gcps:
        xf = from_own[g.crs] if g.crs else to_utm
        x, y = xf.transform(g.x, g.y)
        utm.append(dataclasses.replace(g, x=x, y=y, crs="EPSG:32634"))
    csv_path = os.path.join(str(tmp_path), "utm.csv")
    write_gcp_csv(csv_path, utm)
    session.set_state(dict(session.state(), gcps=[]))
    assert gcp.import_points(csv_path) == len(utm)
    assert {g["crs"] for g in session.gcps} == {"EPSG:32634"}
    solution = solve_project(load(path))
    # the same orientation up to the EOV ⇄ UTM ⇄ WGS 84 round trips (below a millimetre)
    assert _orientation(solution)[:3] == pytest.approx(_orientation(reference)[:3], abs=1e-3)
    assert _orientation(solution)[3:6] == pytest.approx(_orientation(reference)[3:6], abs=1e-6)
    # a .points file's #CRS: the GCPs keep it; exported again as .points they are transformed to the dock CRS
    out = gcp.export_points(os.path.join(str(tmp_path), "out.points"))
    assert out, gcp.saveLabel.text()
    pf = read_georeferencer_points(out)
    assert QgsCoordinateReferenceSystem(pf.crs).authid() == "EPSG:23700"
    p0 = scene.gcps[0]
    assert (pf.gcps[0].x, pf.gcps[0].y) == pytest.approx((p0.x, p0.y), abs=1e-3)
    stack.undo()
    session.set_state(dict(session.state(), gcps=[]))
    assert gcp.import_points(out) == len(utm)
    assert all(QgsCoordinateReferenceSystem(g["crs"]).authid() == "EPSG:23700" for g in session.gcps)
