"""Fiducials dock: Detect marks (a QgsTask, undoable, autosaved), a flagged mark corrected by
hand, undo; snap on click. On a synthetic scan of tests/synthetic/scans.py (known centres)."""

from __future__ import annotations

import json
import math
import time

import pytest

from tests.synthetic.scans import mark_spec_dict, random_scan

PIXEL_UM = 40.0  # 6 000 px square


@pytest.fixture(scope="module")
def scan_file(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fid_detect")
    scan = random_scan(811, camera="wild_rc", pixel_size_um=PIXEL_UM, orientation=1, damage_rate=0.0)
    scan.damage = {"6": "dark"}
    path = scan.write_geotiff(str(folder / "scan.tif"))
    camera = {
        "name": "RC-10-like",
        "focal_mm": 152.0,
        "fiducials_mm": {k: list(v) for k, v in scan.layout_mm.items()},
        "fiducial_mark": mark_spec_dict(scan.marks["1"]),
    }
    cam = folder / "camera.json"
    cam.write_text(json.dumps(camera))
    return scan, path, str(cam)


def _wait(fid, qgis_app, seconds=300.0):
    t0 = time.time()
    while fid._detect_task is not None and time.time() - t0 < seconds:
        qgis_app.processEvents()
        time.sleep(0.02)
    assert fid._detect_task is None, "the detection task did not finish"


def _nearest_truth(scan, col, row):
    return min(scan.truth, key=lambda k: math.hypot(scan.truth[k][0] - col, scan.truth[k][1] - row))


def test_detect_marks_correct_a_flagged_one_by_hand_and_undo(make_docks, scan_file, qgis_app):
    from core.project import document as cp

    session, stack, fid, _gcp = make_docks()
    scan, path, camera = scan_file
    assert fid.open_scan(path)
    assert fid.load_camera(camera)
    assert fid.markKindCombo.currentText() == "Cross"  # the camera's mark kind is shown
    assert fid.detect_marks()
    assert fid.detectProgress.isVisible() and not fid.detectButton.isEnabled()
    _wait(fid, qgis_app)
    placed = dict(session.fiducials)
    assert len(placed) == 7  # the dark mark is flagged, not placed
    for col, row in placed.values():
        k = _nearest_truth(scan, col, row)
        assert math.hypot(col - scan.truth[k][0], row - scan.truth[k][1]) < 0.15
    flagged = [k for k in session.camera["fiducials_mm"] if k not in placed]
    assert len(flagged) == 1 and "Flagged" in fid.overviewLabel.text()
    # the autosaved project holds the detected marks and the camera's mark kind
    saved = cp.load(session.project_path)
    assert len(saved.fiducials) == 7
    assert saved.extensions[cp.FIDUCIAL_EXTENSION]["mark"]["kind"] == "cross"
    # the flagged mark corrected by hand: a click where the faint mark is (snap cannot centre it)
    xi, eta = session.camera["fiducials_mm"][flagged[0]]
    truth_id = _nearest_truth(scan, *map(float, session.interior.image_to_pixel(xi, eta)))
    assert truth_id == "6"  # the damaged one
    tc, tr_ = scan.truth[truth_id]
    fid.select_mark(flagged[0])
    fid._on_pick(tc + 0.2, -(tr_ - 0.1))
    assert len(session.fiducials) == 8
    assert math.hypot(session.fiducials[flagged[0]][0] - tc, session.fiducials[flagged[0]][1] - tr_) < 0.5
    assert session.interior is not None and session.interior.rms_px < 0.5
    assert len(cp.load(session.project_path).fiducials) == 8
    # undo: the hand correction, then the whole detection in one step
    stack.undo()
    assert session.fiducials == placed
    stack.undo()
    assert session.fiducials == {}
    assert cp.load(session.project_path).fiducials == []
    stack.redo()
    stack.redo()
    assert len(session.fiducials) == 8


def test_snap_on_click_places_the_mark_at_its_centre(make_docks, scan_file):
    session, _stack, fid, _gcp = make_docks()
    scan, path, camera = scan_file
    assert fid.open_scan(path)
    assert fid.load_camera(camera)
    fid.snapCheck.setChecked(True)
    errors = []
    for n, (k, (c, r)) in enumerate(list(scan.truth.items())[:4]):
        fid.select_mark(k)
        a = n * 1.3
        fid._on_pick(c + 12 * math.cos(a), -(r + 12 * math.sin(a)))  # 12 px away
        col, row = session.fiducials[k]
        errors.append(math.hypot(col - c, row - r))
    assert max(errors) < 0.15, errors
    assert "Snapped" in fid.overviewLabel.text()
    fid.snapCheck.setChecked(False)  # snapping off: placed where clicked
    k, (c, r) = list(scan.truth.items())[5]
    fid.select_mark(k)
    fid._on_pick(c + 7.0, -r)
    assert session.fiducials[k][0] == pytest.approx(c + 7.0, abs=1e-6)


def test_detect_marks_can_be_cancelled(make_docks, scan_file, qgis_app, monkeypatch):
    """Cancelled (as from the task bar) at its first progress report: deterministic, unlike a
    cancel() racing the ~1 s task."""
    from rpc_ortho.ui import tasks as ui_tasks

    progress = ui_tasks.DetectMarksTask._progress

    def cancel_first(task, fraction, message):
        task.cancel()
        return progress(task, fraction, message)

    monkeypatch.setattr(ui_tasks.DetectMarksTask, "_progress", cancel_first)
    session, stack, fid, _gcp = make_docks()
    scan, path, camera = scan_file
    assert fid.open_scan(path)
    assert fid.load_camera(camera)
    before, marks = stack.count(), dict(session.fiducials)  # (restored from the autosave, if any)
    assert fid.detect_marks()
    _wait(fid, qgis_app)
    assert session.fiducials == marks and stack.count() == before
    assert "cancelled" in fid.overviewLabel.text() and fid.detectButton.isEnabled()
