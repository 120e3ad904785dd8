"""`rpcortho:detectfiducials` (provider/detect_fiducials.py): batch interior orientation of a
folder of 50 synthetic scans (tests/synthetic/scans.py) as one Processing run."""

from __future__ import annotations

import csv
import json
import math
import os

import pytest

from tests.synthetic.scans import CAMERAS, mark_spec_dict, random_scan

PIXEL_UM = 80.0  # 3 000 px square scans: small files, the same marks (1 mm = 12.5 px)
N_SCANS = 50


@pytest.fixture(scope="module")
def scan_folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("flight")
    scans = {}
    for i in range(N_SCANS):
        s = random_scan(700 + i, camera="wild_rc", pixel_size_um=PIXEL_UM, damage_rate=0.03)
        name = f"photo_{i:03d}.tif"
        s.write_geotiff(str(folder / name))
        scans[name] = s
    marks = CAMERAS["wild_rc"]["marks"]
    camera = {
        "name": "RC-10-like",
        "focal_mm": 152.0,
        "fiducials_mm": {k: list(v) for k, v in next(iter(scans.values())).layout_mm.items()},
        "fiducial_mark": mark_spec_dict(marks["2"]),
    }
    cam_path = tmp_path_factory.mktemp("camera") / "camera.json"
    cam_path.write_text(json.dumps(camera))
    return str(folder), scans, str(cam_path)


def test_registered_with_help_on_every_parameter(provider_loaded):
    from qgis.core import QgsApplication

    alg = QgsApplication.processingRegistry().algorithmById("rpcortho:detectfiducials")
    assert alg is not None
    missing = [p.name() for p in alg.parameterDefinitions() if not p.help()]
    assert not missing, missing


@pytest.mark.slow
def test_batch_of_50_scans(provider_loaded, scan_folder):
    """One run over the folder: a project per scan with its marks (RMS ≤ 0.15 px against the
    truth on these coarse 80 µm scans, no written mark off by 1 px), the summary table one row
    per scan matching the projects, time per scan reported."""
    import processing

    from core.project import document as cp

    folder, scans, camera = scan_folder
    res = processing.run(
        "rpcortho:detectfiducials", {"FOLDER": folder, "CAMERA": camera, "PIXEL_SIZE_UM": PIXEL_UM}
    )
    assert res["SCANS"] == N_SCANS and res["PROJECTS_WRITTEN"] == N_SCANS
    print(f"seconds per scan: {res['SECONDS_PER_SCAN']:.2f}, flagged marks: {res['MARKS_FLAGGED']}")
    assert 0 < res["SECONDS_PER_SCAN"] < 30
    with open(res["SUMMARY"], encoding="utf-8") as f:
        rows = {r["scan"]: r for r in csv.DictReader(f)}
    assert sorted(rows) == sorted(scans)
    found = total = 0
    errors = []
    for name, s in scans.items():
        r = rows[name]
        proj = cp.load(cp.default_project_path(os.path.join(folder, name)))
        assert r["status"] == "created" and int(r["marks_found"]) == len(proj.fiducials)
        det = proj.extensions[cp.FIDUCIAL_EXTENSION]["detection"]
        assert float(r["rms_px"]) == pytest.approx(det["interior"]["rms_px"], abs=1e-3)
        flagged = [m["id"] for m in det["marks"] if m["flag"]]
        assert len(flagged) == (len(r["flagged"].split("; ")) if r["flagged"] else 0)
        for f in proj.fiducials:
            errors.append(min(math.hypot(f.col - c, f.row - rr) for c, rr in s.truth.values()))
        undamaged = [k for k in s.truth if k not in s.damage]
        total += len(undamaged)
        found += sum(1 for f in proj.fiducials if f.id in undamaged)
    rms = math.sqrt(sum(e * e for e in errors) / len(errors))
    print(f"{found}/{total} undamaged marks written, RMS {rms:.3f} px, max {max(errors):.3f} px")
    assert found >= 0.97 * total, (found, total)
    assert rms <= 0.15 and max(errors) < 1.0


def test_refuses_camera_without_mark_kind(provider_loaded, scan_folder, tmp_path):
    import processing
    from qgis.core import QgsProcessingException

    folder, _, camera = scan_folder
    doc = json.loads(open(camera, encoding="utf-8").read())
    del doc["fiducial_mark"]
    bad = tmp_path / "cam.json"
    bad.write_text(json.dumps(doc))
    with pytest.raises(QgsProcessingException, match="fiducial_mark"):
        processing.run("rpcortho:detectfiducials", {"FOLDER": folder, "CAMERA": str(bad)})
