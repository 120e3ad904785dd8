"""Find more GCPs in the Ground control dock (issue 15 item 3): proposals from matching the scan
against a reference orthophoto of another era's radiometry, shown for review, never in the
adjustment until accepted; accept / reject / undo / redo; autosaved; cancellable.

The scene is tests/synthetic/matching_scene.py (textured ground, physical rendering; reference
with gamma 0.7, contrast 0.8, noise 4 DN); the user has 3 manual GCPs and 20 check points.
"""

from __future__ import annotations

import gc
import os
import shutil

import pytest
from qgis.core import QgsCoordinateReferenceSystem, QgsProject, QgsRasterLayer
from qgis.PyQt.QtTest import QTest

from tests.qgis.test_docks_support import camera_state, close_docks, process_events_for, wait_for_no_tasks

MANUAL3 = ("G1", "G4", "G12")


@pytest.fixture(scope="module")
def scene_files(tmp_path_factory):
    from tests.synthetic.matching_scene import cached_matching_scene

    return cached_matching_scene(str(tmp_path_factory.mktemp("proposals_scene")))


def make_docks(qgis_iface, scene_files, tmp_path):
    """`(scene, session, stack, fid, gcp, ref)`: docks on a fresh copy of the scene: camera, marks,
    DEM and reference layers, CRS, 3 manual GCPs and the check points imported."""
    from rpc_ortho.ui import create_docks

    scene, files = scene_files
    paths = {k: shutil.copy(v, tmp_path / os.path.basename(v)) for k, v in files.items()}
    session, stack, fid, gcp = create_docks(qgis_iface)
    gcp.open_reports = False
    fid.open_scan(str(paths["scan"]))
    fid._camera_edit("camera", lambda s: s.__setitem__("camera", camera_state(scene)))
    fid._camera_edit(
        "marks", lambda s: s.__setitem__("fiducials", {k: list(v) for k, v in scene.fiducials_px.items()})
    )
    dem = QgsRasterLayer(str(paths["dem"]), "dem")
    ref = QgsRasterLayer(str(paths["reference"]), "reference 2020")
    QgsProject.instance().addMapLayer(dem)
    QgsProject.instance().addMapLayer(ref)
    gcp.demCombo.setLayer(dem)
    gcp.crsWidget.setCrs(QgsCoordinateReferenceSystem(scene.crs))
    csv = tmp_path / "gcps.csv"
    with open(csv, "w") as f:
        f.write("id,col,row,x,y,z,check\n")
        for p in [g for g in scene.gcps if g.id in MANUAL3] + scene.check_points:
            f.write(f"{p.id},{p.col},{p.row},{p.x},{p.y},{p.z},{int(p.check)}\n")
    gcp.import_points(str(csv))
    stack.clear()
    return scene, session, stack, fid, gcp, ref


@pytest.fixture
def docks(qgis_iface, qgis_new_project, scene_files, tmp_path):
    scene, session, stack, fid, gcp, ref = make_docks(qgis_iface, scene_files, tmp_path)
    yield scene, session, stack, gcp, ref
    close_docks(fid, gcp)


def _wait(panel, limit_s: float = 300.0) -> None:
    """Until the task has reported back (a safety limit, not a timing assertion)."""
    waited = 0.0
    while panel.running() and waited < limit_s:
        QTest.qWait(50)
        waited += 0.05
    assert not panel.running()


def test_find_more_gcps_review_and_undo(qgis_app, docks):
    from rpc_ortho.core.project.document import load
    from rpc_ortho.ui.session import OrientationSession

    scene, session, stack, gcp, ref = docks
    panel = gcp.proposals_panel
    assert len(session.resection.residuals) == 3
    check_rms_3 = session.resection.check_rms_m
    assert not panel.find_more()  # no reference layer chosen yet: a message, nothing started
    assert "reference orthophoto" in gcp.saveLabel.text()
    panel.referenceCombo.setLayer(ref)
    assert panel.find_more()
    _wait(panel)
    n = len(session.proposals)
    assert n >= 20, gcp.saveLabel.text()
    assert f"{n} proposals" in panel.summaryLabel.text()
    # proposals are shown, not adjusted: still 3 GCPs in the resection, and on disk
    assert len(session.gcps) == 23 and len(session.resection.residuals) == 3
    assert panel.table.rowCount() == n and len(gcp.canvas.marks("proposals")) == n
    assert len(panel._main_items) == n  # and on the main map
    panel._zoom_to_row(0)  # double-click: the scan canvas and the main map go to the proposal
    centre = gcp.map_canvas.center()
    first_p = session.proposals[0]
    assert abs(centre.x() - first_p["x"]) < 1.0 and abs(centre.y() - first_p["y"]) < 1.0
    scan_centre = gcp.canvas.extent().center()
    assert abs(scan_centre.x() - first_p["col"]) < 1.0 and abs(scan_centre.y() + first_p["row"]) < 1.0
    saved = load(session.project_path)
    assert len([g for g in saved.gcps if not g.check]) == 3
    assert len(saved.extensions["rpc_ortho_ui"]["proposed_gcps"]) == n
    reopened = OrientationSession()
    reopened.from_project(saved)
    assert reopened.proposals == session.proposals  # autosaved: a crash loses no proposal
    for p in session.proposals:  # ground truth of the scene: the proposal is where the scan shows it
        tc, tr = scene.ground_to_pixel(p["x"], p["y"], p["z"])
        assert abs(p["col"] - tc) < 1.0 and abs(p["row"] - tr) < 1.0

    first, second, third = (p["id"] for p in session.proposals[:3])
    panel.table.selectRow(0)
    panel.acceptButton.click()
    assert session.gcp(first) is not None and len(session.resection.residuals) == 4
    panel.table.clearSelection()
    panel.table.selectRow(0)  # now the former second row
    panel.rejectButton.click()
    assert session.gcp(second) is None and len(session.proposals) == n - 2
    assert panel.accept([third]) == 1 and len(session.resection.residuals) == 5

    for _ in range(3):
        stack.undo()
    assert len(session.proposals) == n and len(session.resection.residuals) == 3
    stack.undo()  # Find more GCPs itself
    assert session.proposals == [] and panel.table.rowCount() == 0
    assert load(session.project_path).extensions["rpc_ortho_ui"].get("proposed_gcps") is None
    for _ in range(4):
        stack.redo()
    assert len(session.proposals) == n - 3 and len(session.resection.residuals) == 5

    panel.acceptAllButton.click()
    assert session.proposals == [] and len(session.resection.residuals) == 5 + n - 3
    print(
        f"\ncheck points RMS: 3 manual {check_rms_3:.3f} m, with {n - 1} accepted proposals "
        f"{session.resection.check_rms_m:.3f} m"
    )
    assert session.resection.check_rms_m < check_rms_3
    assert len(load(session.project_path).gcps) == 23 + n - 1


def test_find_more_gcps_cancelled_proposes_nothing(qgis_app, docks):
    scene, session, stack, gcp, ref = docks
    panel = gcp.proposals_panel
    panel.referenceCombo.setLayer(ref)
    assert panel.find_more()
    panel.cancelButton.click()
    _wait(panel)
    assert session.proposals == [] and stack.count() == 0
    assert "cancelled" in gcp.saveLabel.text()
    assert panel.findButton.isEnabled() and not panel.cancelButton.isEnabled()


def test_find_more_gcps_needs_the_orientation(qgis_app, docks):
    scene, session, stack, gcp, ref = docks
    panel = gcp.proposals_panel
    panel.referenceCombo.setLayer(ref)
    for g in list(session.gcps)[:1]:
        session.update_gcp(g["id"], enabled=False)  # 2 GCPs left: no orientation
    assert session.solution is None
    assert not panel.find_more()
    assert "at least 3 GCPs" in gcp.saveLabel.text()


@pytest.mark.parametrize("when_s", [0.0, 0.3])
def test_docks_deleted_while_find_more_gcps_runs(
    qgis_app, qgis_iface, qgis_new_project, scene_files, tmp_path, when_s
):
    """Unload mid-run: the task is cancelled, ends, nothing crashes; the autosaved project keeps
    what it had (no proposals arrive after the docks are gone)."""
    from rpc_ortho.core.project.document import load

    scene, session, stack, fid, gcp, ref = make_docks(qgis_iface, scene_files, tmp_path)
    gcp.proposals_panel.referenceCombo.setLayer(ref)
    project = session.project_path
    assert gcp.proposals_panel.find_more()
    process_events_for(qgis_app, when_s)
    close_docks(fid, gcp)
    del fid, gcp, session, stack
    gc.collect()
    assert wait_for_no_tasks(qgis_app, 300) == 0
    for _ in range(10):
        qgis_app.processEvents()
    assert "proposed_gcps" not in load(project).extensions["rpc_ortho_ui"]


def test_find_more_gcps_on_a_satellite_scene_through_its_rpc(
    qgis_app, qgis_iface, qgis_new_project, tmp_path
):
    """A raster with a vendor RPC off by (3.0, 2.1) px and no GCPs at all: the RPC is the
    approximate orientation; the accepted proposals let the live refinement find the shift."""
    from rpc_ortho.ui import create_docks

    from tests.synthetic.matching_scene import SAT_CRS, cached_satellite_matching_scene

    paths = cached_satellite_matching_scene(str(tmp_path))
    session, stack, fid, gcp = create_docks(qgis_iface)
    gcp.open_reports = False
    try:
        fid.open_scan(paths["scene"])
        assert session.rpc_active and session.solution is None
        dem = QgsRasterLayer(paths["dem"], "dem")
        ref = QgsRasterLayer(paths["reference_ortho"], "reference")
        QgsProject.instance().addMapLayer(dem)
        QgsProject.instance().addMapLayer(ref)
        gcp.demCombo.setLayer(dem)
        gcp.crsWidget.setCrs(QgsCoordinateReferenceSystem(SAT_CRS))
        gcp.heightsCombo.setCurrentIndex(gcp.heightsCombo.findData("ellipsoidal"))  # the DEM's are
        panel = gcp.proposals_panel
        panel.referenceCombo.setLayer(ref)
        assert panel.find_more(), gcp.saveLabel.text()
        _wait(panel)
        n = len(session.proposals)
        assert n >= 20, gcp.saveLabel.text()
        assert session.gcps == []  # proposals only
        panel.acceptAllButton.click()
        assert len(session.gcps) == n and session.proposals == []
        corr = session.rpc_live.result.correction
        shift = corr.apply(600.0, 400.0)
        assert abs(float(shift[0]) - 603.0) < 0.1 and abs(float(shift[1]) - 402.1) < 0.1
        stack.undo()
        assert session.gcps == [] and len(session.proposals) == n
    finally:
        close_docks(fid, gcp)
        QgsProject.instance().removeAllMapLayers()
