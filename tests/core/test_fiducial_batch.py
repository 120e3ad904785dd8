"""Batch interior orientation (core/project/fiducial_batch.py) on synthetic scan files."""

from __future__ import annotations

import csv
import io
import math
import os

import pytest

from core.frame.fiducials import MarkSpec
from core.project import document as cp
from core.project.fiducial_batch import batch_interior_orientation, scans_in, summary_csv
from tests.synthetic.scans import mark_spec_dict, random_scan


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    d = tmp_path_factory.mktemp("scans")
    scans = []
    for i in range(3):
        s = random_scan(300 + i, camera="wild_rc", pixel_size_um=70.0, damage_rate=0.0)
        if i == 2:
            s.damage = {"3": "dark"}
        s.write_geotiff(str(d / f"scan_{i}.tif"))
        scans.append(s)
    return str(d), scans


def _camera(scan):
    return cp.CameraCalibration(focal_mm=152.0, fiducials_mm={k: tuple(v) for k, v in scan.layout_mm.items()})


def test_batch_writes_projects_and_summary(folder):
    d, scans = folder
    camera = _camera(scans[0])
    mark = MarkSpec.from_dict(mark_spec_dict(scans[0].marks["1"]))
    # scan_1 already has a project with marks placed by hand: left alone
    manual = cp.Project(
        image=cp.ImageInfo(os.path.join(d, "scan_1.tif"), scans[1].width, scans[1].height),
        camera=camera,
        object_crs="EPSG:23700",
        fiducials=[cp.FiducialMeasurement("1", 10.0, 20.0)],
    )
    cp.save(manual, cp.default_project_path(os.path.join(d, "scan_1.tif")))
    paths = scans_in(d)
    assert [os.path.basename(p) for p in paths] == ["scan_0.tif", "scan_1.tif", "scan_2.tif"]
    rows = batch_interior_orientation(paths, camera, mark, pixel_size_um=70.0)
    table = list(csv.DictReader(io.StringIO(summary_csv(rows))))
    assert [r["status"] for r in table][0] == "created"
    assert table[1]["status"].startswith("skipped: the project holds 1 marks placed by hand")
    assert cp.load(cp.default_project_path(paths[1])).fiducials[0].col == 10.0  # untouched
    assert table[2]["marks_found"] == "7" and len(table[2]["flagged"].split("; ")) == 1
    for r, s, p in zip(table, scans, paths):
        assert float(r["seconds"]) > 0 and r["marks_total"] == "8"
        if r["status"] == "created":
            proj = cp.load(cp.default_project_path(p))
            det = proj.extensions[cp.FIDUCIAL_EXTENSION]["detection"]
            assert float(r["rms_px"]) == pytest.approx(det["interior"]["rms_px"], abs=1e-3)
            assert float(r["rms_px"]) < 0.2
            truth = sorted(s.truth.values())
            for f in proj.fiducials:  # within 0.3 px of a true mark centre
                assert min(math.hypot(f.col - c, f.row - rr) for c, rr in truth) < 0.3
    # a second run updates the detected projects and, asked to, replaces the manual marks
    again = batch_interior_orientation(paths, camera, mark, pixel_size_um=70.0, replace_manual=True)
    assert [r["status"] for r in again] == [
        "updated",
        "replaced manual marks (previous file kept as .bak)",
        "updated",
    ]
    assert os.path.exists(cp.default_project_path(paths[1]) + ".bak")
    assert cp.load(cp.default_project_path(paths[1])).object_crs == "EPSG:23700"  # the rest kept


def test_batch_reports_a_failed_scan(folder, tmp_path):
    d, scans = folder
    bad = tmp_path / "broken.tif"
    bad.write_bytes(b"not a tiff")
    rows = batch_interior_orientation([str(bad)], _camera(scans[0]), MarkSpec(), pixel_size_um=70.0)
    assert rows[0]["status"].startswith("failed: ") and "broken.tif" in rows[0]["status"]


def test_camera_with_several_mark_kinds(tmp_path):
    """fiducial_marks overrides fiducial_mark per id: a Zeiss-RMK-like camera (dots in the
    corners, circle-dots on the sides) is detected whole; the project records both kinds."""
    from core.errors import ProjectFileError
    from core.frame.fiducials import MarkSpec as Spec
    from core.project import fiducial_marks_from_json
    from tests.synthetic.scans import CAMERAS

    scan = random_scan(320, camera="zeiss_rmk", pixel_size_um=40.0, damage_rate=0.0)
    path = scan.write_geotiff(str(tmp_path / "rmk.tif"))
    marks = CAMERAS["zeiss_rmk"]["marks"]
    doc = {
        "focal_mm": 152.0,
        "fiducials_mm": {k: list(v) for k, v in scan.layout_mm.items()},
        "fiducial_mark": mark_spec_dict(marks["5"]),
        "fiducial_marks": {k: mark_spec_dict(marks[k]) for k in "1234"},
    }
    spec = fiducial_marks_from_json(doc)
    assert spec["1"].kind == "dot" and spec["6"].kind == "circle_dot"
    camera = cp.camera_from_json_dict(doc)
    row = batch_interior_orientation([path], camera, spec, pixel_size_um=40.0)[0]
    assert row["status"] == "created" and row["marks_found"] == 8, row
    ext = cp.load(cp.default_project_path(path)).extensions[cp.FIDUCIAL_EXTENSION]
    assert ext["mark"]["kind"] == "dot" or ext["mark"]["kind"] == "circle_dot"
    assert len(ext["marks"]) == 4 and isinstance(Spec.from_dict(next(iter(ext["marks"].values()))), Spec)
    with pytest.raises(ProjectFileError, match="fiducial_marks"):
        fiducial_marks_from_json(dict(doc, fiducial_marks={"9": mark_spec_dict(marks["1"])}))
