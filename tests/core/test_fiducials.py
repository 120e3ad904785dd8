"""Fiducial marks: snap to the mark, automatic detection (core/frame/fiducials), against the
synthetic scans of tests/synthetic/scans.py (area-sampled marks with known centres)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from core.errors import GeometryError, InputError, ProjectFileError
from core.frame.fiducials import (
    GdalScan,
    MarkSpec,
    detect_fiducials,
    learned_template,
    render_template,
    snap_to_mark,
)
from core.project import document as cp
from tests.synthetic.scans import mark_spec_dict, random_scan


def _specs(scan):
    return {k: MarkSpec.from_dict(mark_spec_dict(v)) for k, v in scan.marks.items()}


def _truth_id(scan, det, mark_id):
    """The true mark at the place the detection's layout fit puts `mark_id`."""
    c, r, _ = det.matrix @ np.array([*scan.layout_mm[mark_id], 1.0])
    return min(scan.truth, key=lambda k: math.hypot(scan.truth[k][0] - c, scan.truth[k][1] - r))


def test_snap_from_15_px_sub_pixel():
    errors = []
    for seed in range(6):
        scan = random_scan(100 + seed, damage_rate=0.0)
        rng = np.random.default_rng(seed)
        for k, (c, r) in scan.truth.items():
            tpl = render_template(_specs(scan)[k], 1000 / scan.pixel_size_um)
            a, d = rng.uniform(0, 2 * math.pi), rng.uniform(5, 15)
            res = snap_to_mark(scan, c + d * math.cos(a), r + d * math.sin(a), tpl)
            assert res.ok, (seed, k, res.reason)
            errors.append(math.hypot(res.col - c, res.row - r))
    rms = math.sqrt(float(np.mean(np.square(errors))))
    print(f"snap from ≤ 15 px: {len(errors)} marks, RMS {rms:.3f} px, max {max(errors):.3f} px")
    assert rms <= 0.15 and max(errors) < 0.4


def test_snap_by_symmetry_alone_and_learned_template():
    """No mark kind known: the point of symmetry; then a template learned from that mark
    finds the next mark as well as the rendered one."""
    scan = random_scan(7, damage_rate=0.0)
    c, r = scan.truth["5"]
    radius = _specs(scan)["5"].radius_mm * 1000 / scan.pixel_size_um
    res = snap_to_mark(scan, c + 9, r - 6, None, radius_px=radius, search_px=15)
    assert res.ok and math.hypot(res.col - c, res.row - r) < 0.15, res
    half = int(radius * 2.5)
    win = scan.read(int(res.col) - half, int(res.row) - half, 2 * half + 1, 2 * half + 1)
    tpl = learned_template(win, res.col - (int(res.col) - half), res.row - (int(res.row) - half), radius)
    assert tpl.source == "learned"
    c7, r7 = scan.truth["7"]
    res7 = snap_to_mark(scan, c7 - 12, r7 + 4, tpl)
    assert res7.ok and math.hypot(res7.col - c7, res7.row - r7) < 0.15, res7


def test_snap_refuses_off_scan_and_empty():
    scan = random_scan(3, damage_rate=0.0)
    tpl = render_template(_specs(scan)["1"], 1000 / scan.pixel_size_um)
    assert not snap_to_mark(scan, -50.0, 30.0, tpl).ok
    empty = snap_to_mark(scan, scan.width / 2, scan.height / 2, tpl)  # the photo's centre: no mark
    assert not empty.ok and empty.reason


def _detection_statistics(seeds):
    found = total = bad_unflagged = id_errors = 0
    errors, damaged_ok = [], 0
    for seed in seeds:
        scan = random_scan(seed)
        det = detect_fiducials(scan, scan.layout_mm, _specs(scan))
        for m in det.marks:
            j = _truth_id(scan, det, m.id)
            damaged = scan.damage.get(j)
            total += not damaged
            if not m.ok:
                continue
            err = math.hypot(m.col - scan.truth[j][0], m.row - scan.truth[j][1])
            if err > 1.0:
                bad_unflagged += 1
            if damaged:
                damaged_ok += 1
            else:
                found += 1
                errors.append(err)
            if j != m.id and not det.ambiguous:
                id_errors += 1
    rms = math.sqrt(float(np.mean(np.square(errors))))
    return found, total, rms, bad_unflagged, id_errors, damaged_ok


@pytest.mark.slow
def test_detection_on_synthetic_scans():
    """24 scans (the 200-scan figure: bench/fiducials.py): every camera kind, the 8
    orientations, damage; undamaged marks found, sub-pixel, no unflagged error > 1 px."""
    found, total, rms, bad, id_errors, damaged_ok = _detection_statistics(range(24))
    print(
        f"detection: {found}/{total} undamaged marks found, RMS {rms:.3f} px, unflagged > 1 px: {bad}, "
        f"id errors {id_errors}, damaged marks kept (within 1 px): {damaged_ok}"
    )
    assert found >= 0.99 * total
    assert rms <= 0.15
    assert bad == 0 and id_errors == 0


@pytest.mark.parametrize("damage", ["dark", "scratched", "dust"])
def test_damaged_mark_flagged_not_guessed(damage):
    scan = random_scan(11, camera="wild_rc", damage_rate=0.0)
    scan.damage = {"6": damage}
    det = detect_fiducials(scan, scan.layout_mm, _specs(scan))
    for m in det.marks:
        j = _truth_id(scan, det, m.id)
        if j == "6":
            err = math.hypot(m.col - scan.truth[j][0], m.row - scan.truth[j][1]) if m.ok else 0.0
            assert not m.ok or err < 1.0, (damage, m)
        else:
            assert m.ok, m


@pytest.mark.slow
def test_orientation_found_for_an_asymmetric_camera():
    """rc_asym: no turn or mirroring maps its mark kinds onto themselves — every one of
    the 8 orientations gives the right ids, not ambiguous."""
    for orientation in range(8):
        scan = random_scan(40 + orientation, camera="rc_asym", orientation=orientation, damage_rate=0.0)
        det = detect_fiducials(scan, scan.layout_mm, _specs(scan))
        assert not det.ambiguous, orientation
        for m in det.marks:
            assert m.ok and math.hypot(m.col - scan.truth[m.id][0], m.row - scan.truth[m.id][1]) < 0.5


def test_symmetric_layout_is_reported_ambiguous_and_hint_decides():
    scan = random_scan(5, camera="wild_rc", orientation=1, damage_rate=0.0)
    det = detect_fiducials(scan, scan.layout_mm, _specs(scan))
    assert len(det.ambiguous) == 7 and det.notes
    for rot, mirrored in [(det.rotation_deg, det.mirrored)] + det.ambiguous[:3]:
        again = detect_fiducials(scan, scan.layout_mm, _specs(scan), orientation_hint=(rot, mirrored))
        assert (again.rotation_deg, again.mirrored) == (rot, mirrored)


def test_gdal_scan_read_from_overviews_and_windows(tmp_path):
    scan = random_scan(21, pixel_size_um=45.0, damage_rate=0.0)
    path = scan.write_geotiff(str(tmp_path / "scan.tif"))
    src = GdalScan(path)
    assert src.overview_factors()[0] == 1.0 and len(src.overview_factors()) > 2
    det = detect_fiducials(src, scan.layout_mm, _specs(scan), pixel_size_um=45.0)
    errs = [
        math.hypot(
            m.col - scan.truth[_truth_id(scan, det, m.id)][0],
            m.row - scan.truth[_truth_id(scan, det, m.id)][1],
        )
        for m in det.marks
    ]
    assert all(m.ok for m in det.marks) and max(errs) < 0.3, errs
    share = det.full_resolution_px / (scan.width * scan.height)
    print(f"full-resolution pixels read: {share:.1%} of the scan")
    assert share < 0.05


def test_detection_errors():
    scan = random_scan(2, damage_rate=0.0)
    with pytest.raises(InputError, match="at least 3"):
        detect_fiducials(scan, {"1": (0, 0), "2": (1, 1)}, MarkSpec())
    with pytest.raises(InputError, match="pixel size"):
        detect_fiducials(scan, scan.layout_mm, _specs(scan), pixel_size_um=-3)
    with pytest.raises(GeometryError):  # a tiny dot that is no mark of this camera
        detect_fiducials(scan, scan.layout_mm, MarkSpec("dot", 3.0, 0.0, 0.0, "dark"), pixel_size_um=8.0)


def test_mark_spec_validation_and_camera_file(tmp_path):
    with pytest.raises(InputError, match="kind"):
        MarkSpec.from_dict({"kind": "star"})
    with pytest.raises(InputError, match="line width"):
        MarkSpec("cross", 1.0, 0.6)
    spec = MarkSpec.from_dict({"kind": "circle_dot", "size_mm": 1.1})
    assert spec.dot_mm > 0 and MarkSpec.from_dict(spec.to_dict()) == spec
    cam = {"focal_mm": 152.0, "fiducials_mm": {"1": [-106, 106]}, "fiducial_mark": spec.to_dict()}
    path = tmp_path / "cam.json"
    path.write_text(json.dumps(cam))
    assert cp.read_camera_json(str(path)).focal_mm == 152.0
    assert cp.fiducial_mark_from_json(cam) == spec
    cam["fiducial_mark"] = {"kind": "cross", "size_mm": "big"}
    path.write_text(json.dumps(cam))
    with pytest.raises(ProjectFileError, match="fiducial_mark"):
        cp.read_camera_json(str(path))


def test_detection_with_a_template_learned_from_one_placed_mark():
    """No mark kind known: the look (and size) of one mark placed by hand finds all the others."""
    from core.frame import estimate_radius_px, read_centred

    scan = random_scan(5, camera="wild_rc", damage_rate=0.0)
    c, r = scan.truth["1"]
    half = int(1.5 * 1000 / scan.pixel_size_um) + 8
    win, (c0, r0) = read_centred(scan, c, r, half)
    radius = estimate_radius_px(win, c - c0, r - r0, half - 2)
    assert radius == pytest.approx(_specs(scan)["1"].radius_mm * 1000 / scan.pixel_size_um, rel=0.15)
    det = detect_fiducials(scan, scan.layout_mm, learned_template(win, c - c0, r - r0, radius))
    for m in det.marks:
        j = _truth_id(scan, det, m.id)
        assert m.ok and math.hypot(m.col - scan.truth[j][0], m.row - scan.truth[j][1]) < 0.15, m
