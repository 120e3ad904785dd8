"""A fiducial mark switched off (FiducialMeasurement.enabled False) stays off through the dock:
project file → Fiducials dock (open_scan restores it) → autosaved project file → reopened dock.
The interior orientation the dock shows leaves it out, as core.project.orientation does."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.qgis.test_docks_support import camera_state, write_scene_files

BLUNDER_PX = (25.0, -15.0)  # the mark the user switched off was mis-measured by this much


def _fit(scene, marks: dict, ids: list[str]):
    from rpc_ortho.core.frame import InteriorOrientation

    pixel = np.array([marks[k] for k in ids])
    image = np.array([scene.camera.fiducials_mm[k] for k in ids])
    return InteriorOrientation.fit(pixel, image, model="affine", ids=ids)


def _saved_flags(path: str) -> dict[str, bool]:
    from rpc_ortho.core import project as cp

    return {f.id: f.enabled for f in cp.load(path).fiducials}


def test_a_switched_off_fiducial_stays_off_after_reopening(tmp_path, make_docks):
    import dataclasses

    from rpc_ortho.core import project as cp
    from rpc_ortho.ui.commands import PlaceFiducialCommand

    scene, scan, _dem = write_scene_files(str(tmp_path))
    session, _stack, fid, _gcp = make_docks(shown=False)
    fid.open_scan(scan)
    fid._camera_edit("camera", lambda s: s.__setitem__("camera", camera_state(scene)))
    marks = {k: list(v) for k, v in scene.fiducials_px.items()}
    ids = list(scene.camera.fiducials_mm)
    bad = ids[0]
    marks[bad] = [marks[bad][0] + BLUNDER_PX[0], marks[bad][1] + BLUNDER_PX[1]]
    fid._camera_edit("marks", lambda s: s.__setitem__("fiducials", marks))
    ppath = session.project_path
    # the user switches the mis-measured mark off in the project file
    project = cp.load(ppath)
    project.fiducials = [dataclasses.replace(f, enabled=f.id != bad) for f in project.fiducials]
    cp.save(project, ppath)
    good = [k for k in ids if k != bad]
    ref = _fit(scene, marks, good)  # independent: the 7 enabled marks fitted directly
    with_blunder = _fit(scene, marks, ids)
    assert with_blunder.rms_um > 10 * ref.rms_um  # the mark matters: leaving it in shows
    # the scene's scan pixel is 200 µm: the 7 marks find it, the blunder skews it
    assert abs(ref.pixel_size_um - 200.0) < 0.1 and abs(with_blunder.pixel_size_um - 200.0) > 1.0
    core_io, disabled = cp.fit_interior(cp.load(ppath))
    assert disabled == [bad] and core_io.ids == good

    # reopen the scan in fresh docks: the dock restores the project file
    session2, stack2, fid2, _gcp2 = make_docks(shown=False)
    assert fid2.open_scan(scan)
    io = session2.interior
    assert io is not None
    assert io.ids == good  # 7 marks, the switched-off one left out
    assert io.rms_um == pytest.approx(ref.rms_um, rel=1e-9)
    assert io.rms_um == pytest.approx(core_io.rms_um, rel=1e-9)
    assert io.redundancy == ref.redundancy == 2 * 7 - 6
    assert io.pixel_size_um == pytest.approx(ref.pixel_size_um, rel=1e-9)
    assert session2.fiducials[bad] == marks[bad]  # kept (measured), only excluded
    # an edit in the dock autosaves: the flag is written back, the other marks stay enabled
    k = good[1]
    stack2.push(PlaceFiducialCommand(session2, k, [marks[k][0] + 0.5, marks[k][1]]))
    flags = _saved_flags(ppath)
    assert flags[bad] is False and all(flags[g] for g in good)
    stack2.undo()  # back to the measured position: the flag unchanged
    assert _saved_flags(ppath) == flags
    assert session2.interior.ids == good
    assert session2.interior.rms_um == pytest.approx(ref.rms_um, rel=1e-9)
    # removing the mark and undoing the removal brings it back switched off
    stack2.push(PlaceFiducialCommand(session2, bad, None))
    assert bad not in session2.fiducials
    stack2.undo()
    assert session2.interior.ids == good and _saved_flags(ppath)[bad] is False

    # and once more: the file written by the dock, reopened
    session3, _stack3, fid3, _gcp3 = make_docks(shown=False)
    assert fid3.open_scan(scan)
    assert session3.interior.ids == good
    assert session3.interior.rms_um == pytest.approx(ref.rms_um, rel=1e-9)


def test_a_project_file_without_the_flag_loads_all_marks_enabled(tmp_path, make_docks):
    scene, scan, _dem = write_scene_files(str(tmp_path))
    session, _stack, fid, _gcp = make_docks(shown=False)
    fid.open_scan(scan)
    fid._camera_edit("camera", lambda s: s.__setitem__("camera", camera_state(scene)))
    marks = {k: list(v) for k, v in scene.fiducials_px.items()}
    fid._camera_edit("marks", lambda s: s.__setitem__("fiducials", marks))
    ppath = session.project_path
    with open(ppath, encoding="utf-8") as f:
        doc = json.load(f)
    for m in doc["fiducials"]:
        m.pop("enabled", None)  # an older project file
    with open(ppath, "w", encoding="utf-8") as f:
        json.dump(doc, f)
    session2, _stack2, fid2, _gcp2 = make_docks(shown=False)
    assert fid2.open_scan(scan)
    ids = list(scene.camera.fiducials_mm)
    assert session2.interior.ids == ids
    assert session2.interior.rms_um == pytest.approx(_fit(scene, marks, ids).rms_um, rel=1e-9)
