"""solve_project against synthetic truth (tests/synthetic/__init__.py), the reports, and the errors
each step raises. Run as a module to regenerate the shipped example project:

    .venv/bin/python -m tests.core.test_orientation
"""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest

from core import OrientationError
from core.errors import GeometryError, InputError
from core.geodesy import HeightConverter, LocalEnuFrame, transformer
from core.project import document as pj
from core.project.orientation import format_orientation_report, orientation_report, solve_project
from tests.synthetic import fiducial_measurements, gcps_for, random_frame_photo, realistic_distortion

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXAMPLE = os.path.join(ROOT, "resources", "examples", "example.rpcortho.json")


def synthetic_project(
    seed,
    rotation_deg=90,
    mirrored=False,
    noise_px=0.0,
    n_gcps=10,
    n_checks=0,
    distortion=True,
    focal_mm=152.0,
    flying_height_m=1500.0,
    image_path="/data/scan.tif",
):
    """(truth FramePhoto, Project) — the project a user would build for the synthetic photo.

    The truth photo (tests/synthetic/__init__.py) is a flat-frame camera in vacuum: collinearity in
    the projected CRS, no atmosphere. So the project solves in that model (the flat
    projected frame, refraction off); the rigorous defaults are tested against a physical
    ECEF truth in tests/core/test_rigorous_truth.py."""
    photo = random_frame_photo(
        seed,
        focal_mm=focal_mm,
        flying_height_m=flying_height_m,
        scan_rotation_deg=rotation_deg,
        mirrored=mirrored,
        with_distortion=distortion,
    )
    fid = fiducial_measurements(photo, seed + 1000, noise_px)
    g = gcps_for(photo, n_gcps + n_checks, seed + 2000, noise_px)
    cam = photo.camera
    r_mm, dr_um = realistic_distortion()  # the very table the truth camera was fitted from
    project = pj.Project(
        image=pj.ImageInfo(image_path, photo.width, photo.height),
        camera=pj.CameraCalibration(
            focal_mm=cam.focal_mm,
            principal_point_mm=tuple(cam.principal_point_mm),
            symmetry_point_mm=tuple(cam.symmetry_point_mm),
            fiducials_mm=dict(cam.fiducials_mm),
            distortion=pj.DistortionTable([float(v) for v in r_mm], [float(v) for v in dr_um])
            if distortion
            else None,
            name=cam.name,
        ),
        object_crs="EPSG:23700",
        fiducials=[
            pj.FiducialMeasurement(i, float(c), float(r))
            for i, c, r in zip(fid["ids"], fid["col"], fid["row"])
        ],
        gcps=[
            pj.ControlPoint(str(i), float(c), float(r), float(x), float(y), float(z), check=k >= n_gcps)
            for k, (i, c, r, x, y, z) in enumerate(zip(g["ids"], g["col"], g["row"], g["x"], g["y"], g["z"]))
        ],
        settings=pj.Settings(frame="projected", refraction=False),
    )
    return photo, project


# ---------------------------------------------------------------- synthetic truth


@pytest.mark.parametrize("rotation_deg, mirrored", [(0, False), (90, False), (180, True), (270, False)])
def test_noise_free_project_solves_back_to_the_known_orientation(rotation_deg, mirrored):
    photo, project = synthetic_project(7 + rotation_deg, rotation_deg, mirrored)
    sol = solve_project(project)
    truth = photo.exterior
    assert np.linalg.norm(sol.exterior.centre - truth.centre) < 1e-3  # projection centre within 1 mm
    assert np.max(np.abs(sol.exterior.rotation - truth.rotation)) < 1e-7  # angles to 1e-7 rad
    assert sol.interior.mirrored is mirrored
    assert abs(sol.interior.pixel_size_um - 14.0) < 0.01
    assert sol.resection.rms_px < 1e-4
    # the distortion fitted from the project's table is the truth camera's
    r = np.linspace(0, 150, 31)
    assert np.max(np.abs(sol.distortion.delta_r_um(r) - photo.camera.distortion.delta_r_um(r))) < 1e-9
    # GCPs reproject through the solved photo onto their measured pixels
    col, row = sol.photo.ground_to_pixel(
        [g.x for g in sol.gcps], [g.y for g in sol.gcps], [g.z for g in sol.gcps]
    )
    assert np.max(np.abs(col - [g.col for g in sol.gcps])) < 1e-4
    assert np.max(np.abs(row - [g.row for g in sol.gcps])) < 1e-4
    if mirrored:
        assert any("mirrored" in w for w in sol.warnings)


def test_noisy_project_lies_within_three_sigma_and_check_points_are_reported():
    photo, project = synthetic_project(21, 270, noise_px=0.5, n_gcps=12, n_checks=3)
    sol = solve_project(project)
    rep = orientation_report(sol)["exterior"]
    d = sol.exterior.centre - photo.exterior.centre
    sigma = np.array([rep["sigma_x0_m"], rep["sigma_y0_m"], rep["sigma_z0_m"]])
    assert np.all(np.abs(d) < 3 * sigma), (d, sigma)
    assert rep["gcp_count"] == 12 and rep["check_count"] == 3
    assert [c["id"] for c in rep["checks"]] == ["P13", "P14", "P15"]
    assert 0.1 < rep["rms_px"] < 1.0 and 0.1 < rep["check_rms_px"] < 2.0


def test_distortion_off_in_settings_is_not_used():
    photo, project = synthetic_project(5)
    project.settings.use_distortion = False
    sol = solve_project(project)
    assert sol.photo.use_distortion is False
    # ignoring ~7 µm of distortion leaves residuals of that order (14 µm pixels)
    assert 0.05 < sol.resection.rms_px < 1.0
    assert orientation_report(sol)["camera"]["distortion"]["used"] is False


def test_saved_project_solves_identically(tmp_path):
    photo, project = synthetic_project(3, noise_px=0.3)
    path = tmp_path / "scan.rpcortho.json"
    pj.save(project, str(path))
    a = solve_project(project)
    b = solve_project(pj.load(str(path)))
    assert np.array_equal(a.exterior.as_array(), b.exterior.as_array())


def test_gcps_in_their_own_crs_are_transformed_to_the_object_crs():
    photo, project = synthetic_project(11, noise_px=0.2)
    ref = solve_project(project)
    to_ll = transformer("EPSG:23700", "EPSG:4326")
    for g in project.gcps[::2]:
        lon, lat = to_ll.transform(g.x, g.y)
        g.x, g.y, g.crs = lon, lat, "EPSG:4326"
    sol = solve_project(project)
    assert np.linalg.norm(sol.exterior.centre - ref.exterior.centre) < 1e-3


def test_enu_frame_solves_and_reports_the_centre_in_the_object_crs():
    photo, project = synthetic_project(13, flying_height_m=3000.0, noise_px=0.2)
    project.settings.frame = "enu"
    sol = solve_project(project)
    assert isinstance(sol.frame, LocalEnuFrame)
    # the synthetic truth is collinear in EOV, not in ENU: the two frames differ by the map
    # projection's scale (≈ 1 − 7e-5 here) and Earth curvature, i.e. decimetres at most.
    assert np.linalg.norm(sol.centre_crs - photo.exterior.centre) < 1.0
    assert sol.resection.rms_px < 1.0
    rep = orientation_report(sol)
    assert rep["exterior"]["frame"]["kind"] == "enu"
    assert abs(rep["exterior"]["centre_in_object_crs"]["x_m"] - sol.centre_crs[0]) < 1e-9
    assert "ENU origin" in format_orientation_report(sol)


def test_ellipsoidal_mode_adds_the_geoid_undulation():
    photo, project = synthetic_project(17, noise_px=0.0)
    ref = solve_project(project)
    project.settings.height_mode = "ellipsoidal"
    project.settings.geoid_grid = "egm96_15.gtx"
    sol = solve_project(project)
    lon, lat = transformer("EPSG:23700", "EPSG:4326").transform(photo.exterior.x0, photo.exterior.y0)
    n = float(HeightConverter("egm96_15.gtx").geoid_undulation(lon, lat))
    assert 30 < n < 60  # EGM96 near Budapest ≈ 44 m
    assert abs((sol.exterior.z0 - ref.exterior.z0) - n) < 0.5
    assert orientation_report(sol)["exterior"]["heights"] == "ellipsoidal"
    # without a grid, ellipsoidal mode takes the heights as already ellipsoidal
    project.settings.geoid_grid = None
    assert abs(solve_project(project).exterior.z0 - ref.exterior.z0) < 1e-6


def test_sensor_maps_gcps_to_their_pixels_through_geodetic_coordinates():
    photo, project = synthetic_project(19)
    sol = solve_project(project)
    sensor = sol.sensor()
    assert (sensor.width, sensor.height) == (project.image.width_px, project.image.height_px)
    x = np.array([g.x for g in sol.gcps])
    y = np.array([g.y for g in sol.gcps])
    z = np.array([g.z for g in sol.gcps])
    lon, lat = transformer("EPSG:23700", "EPSG:4326").transform(x, y)
    col, row = sensor.ground_to_pixel(lon, lat, z)
    # PROJ's EOV ⇄ WGS84 pipeline is not an exact inverse of itself (≈ 0.4 mm here, 0.003 px)
    assert np.max(np.abs(col - [g.col for g in sol.gcps])) < 1e-2
    assert np.max(np.abs(row - [g.row for g in sol.gcps])) < 1e-2
    lon2, lat2 = sensor.pixel_to_ground(col, row, z)
    assert np.max(np.abs(lon2 - lon)) < 1e-8 and np.max(np.abs(lat2 - lat)) < 1e-8


def test_a_30_px_blunder_is_flagged_in_the_warnings():
    photo, project = synthetic_project(23, noise_px=0.3, n_gcps=8)
    project.gcps[4].col += 30.0
    sol = solve_project(project)
    assert sol.resection.blunders == [project.gcps[4].id]
    assert any(project.gcps[4].id in w and "blunder" in w for w in sol.warnings)
    assert "BLUNDER" in format_orientation_report(sol)


def test_gcps_without_height_are_left_out_with_a_warning():
    photo, project = synthetic_project(29, n_gcps=8)
    project.gcps[0].z = None
    sol = solve_project(project)
    assert sol.skipped_gcps == [project.gcps[0].id] and len(sol.resection.residuals) == 7
    assert any("no height" in w for w in sol.warnings)


# ---------------------------------------------------------------- reports

UNIT_SUFFIXES = ("_um", "_px", "_m", "_mm", "_deg", "_mm_per_px", "_per_px", "_mm2_per_px2")
UNIT_SUFFIXES += ("_um_per_mm", "_um_per_mm3", "_um_per_mm5", "_um_per_mm7", "_urad", "_gsd")
UNITLESS = {"redundancy", "iterations", "fiducial_count", "gcp_count", "check_count", "version"}
UNITLESS |= {"standardized", "image_scale_number", "rotation_matrix", "table_sign", "points"}


def numeric_keys(node, key=None):
    if isinstance(node, dict):
        for k, v in node.items():
            yield from numeric_keys(v, k)
    elif isinstance(node, list):
        for v in node:
            yield from numeric_keys(v, key)
    elif isinstance(node, (int, float)) and not isinstance(node, bool):
        yield key


def test_report_is_json_with_a_unit_in_every_number_key():
    photo, project = synthetic_project(31, noise_px=0.3, n_checks=2)
    keys = set()
    for frame in ("enu", "projected"):
        project.settings.frame = frame
        project.settings.refraction = frame == "enu"
        rep = orientation_report(solve_project(project))
        json.dumps(rep, allow_nan=False)
        keys |= set(numeric_keys(rep))
    bad = sorted(k for k in keys if k not in UNITLESS and not k.endswith(UNIT_SUFFIXES))
    assert bad == []
    assert {"rms_um", "x0_m", "omega_deg", "sigma_x0_m", "k1_um_per_mm", "dcol_px"} <= keys
    assert {"k_urad", "edge_um", "edge_px", "max_m", "max_gsd"} <= keys


def test_report_numbers_are_the_solution_numbers():
    photo, project = synthetic_project(37, noise_px=0.4, n_checks=1)
    sol = solve_project(project)
    eo = orientation_report(sol)["exterior"]
    io = orientation_report(sol)["interior"]
    assert eo["x0_m"] == sol.exterior.x0 and eo["z0_m"] == sol.exterior.z0
    assert eo["kappa_deg"] == pytest.approx(math.degrees(sol.exterior.kappa), abs=1e-12)
    assert eo["sigma_phi_deg"] == pytest.approx(math.degrees(sol.resection.std[4]), rel=1e-12)
    assert eo["rms_px"] == sol.resection.rms_px and io["rms_um"] == sol.interior.rms_um
    assert io["pixel_size_um"] == sol.interior.pixel_size_um
    assert [f["id"] for f in io["fiducials"]] == [f.id for f in project.fiducials]
    assert eo["centre_in_object_crs"] == {
        "x_m": sol.exterior.x0,
        "y_m": sol.exterior.y0,
        "z_m": sol.exterior.z0,
    }


def test_text_report_has_units_and_every_point():
    photo, project = synthetic_project(41, noise_px=0.3, n_checks=2)
    sol = solve_project(project)
    text = format_orientation_report(sol)
    for g in project.gcps:
        assert f" {g.id} " in text
    for f in project.fiducials:
        assert f"\n  {f.id:>6} " in text
    x0_line = next(ln for ln in text.splitlines() if ln.strip().startswith("X0"))
    assert f"{sol.exterior.x0:.3f} m" in x0_line and x0_line.rstrip().endswith(" m")
    assert "kappa" in text and "°" in text and "µm" in text and "px" in text
    assert "check points (2): RMS" in text
    assert "scan pixel size 14.0" in text


def test_three_gcps_solve_exactly_and_the_report_has_no_nan():
    photo, project = synthetic_project(71, n_gcps=3)
    sol = solve_project(project)
    assert sol.resection.redundancy == 0
    assert np.linalg.norm(sol.exterior.centre - photo.exterior.centre) < 1e-3
    rep = orientation_report(sol)
    json.dumps(rep, allow_nan=False)
    assert rep["exterior"]["sigma_x0_m"] is None  # no redundancy: no σ
    assert "± — m" in format_orientation_report(sol)


# ---------------------------------------------------------------- errors


def test_too_few_fiducials_says_how_many_are_needed_and_enabled():
    photo, project = synthetic_project(43)
    for f in project.fiducials[2:]:
        f.enabled = False
    with pytest.raises(
        InputError, match=r"3 fiducials are needed for the affine interior orientation, 2 are enabled"
    ):
        solve_project(project)
    project.interior_model = "projective"
    project.fiducials[2].enabled = True
    with pytest.raises(InputError, match=r"4 fiducials are needed for the projective .* 3 are enabled"):
        solve_project(project)


def test_measured_fiducial_unknown_to_the_camera():
    photo, project = synthetic_project(47)
    project.fiducials[0].id = "X"
    with pytest.raises(InputError, match=r"Fiducial\(s\) X are measured but the camera calibration has no"):
        solve_project(project)


def test_too_few_gcps_lists_what_is_there():
    photo, project = synthetic_project(53, n_gcps=2, n_checks=1)
    project.gcps[1].z = None
    with pytest.raises(
        InputError, match=r"3 GCPs are needed .* 1 is enabled .*check points: P03.*without a height: P02"
    ):
        solve_project(project)


def test_unknown_crs_collinear_and_nan_gcps_raise_core_errors():
    photo, project = synthetic_project(59)
    project.object_crs = "EPSG:999999"
    with pytest.raises(InputError, match="EPSG:999999"):
        solve_project(project)
    photo, project = synthetic_project(59)
    for k, g in enumerate(project.gcps):  # all on one line in the image and on the ground
        g.col, g.row = 1000.0 + 1000.0 * k, 2000.0 + 500.0 * k
        g.x, g.y = 650000.0 + 100.0 * k, 240000.0 + 50.0 * k
    with pytest.raises(GeometryError):
        solve_project(project)
    photo, project = synthetic_project(59)
    project.gcps[3].x = float("nan")
    with pytest.raises(InputError, match="P04"):
        solve_project(project)


def test_geographic_object_crs_needs_the_enu_frame():
    photo, project = synthetic_project(61)
    to_ll = transformer("EPSG:23700", "EPSG:4326")
    for g in project.gcps:
        g.x, g.y = to_ll.transform(g.x, g.y)
    project.object_crs = "EPSG:4326"
    with pytest.raises(InputError, match="not a projected CRS"):
        solve_project(project)
    project.settings.frame = "enu"
    sol = solve_project(project)
    lon, lat = to_ll.transform(photo.exterior.x0, photo.exterior.y0)
    c = orientation_report(sol)["exterior"]["centre_in_object_crs"]
    assert set(c) == {"lon_deg", "lat_deg", "h_m"}
    assert abs(c["lon_deg"] - lon) < 1e-4 and abs(c["lat_deg"] - lat) < 1e-4


def test_every_error_is_an_orientation_error():
    photo, project = synthetic_project(67)
    project.fiducials = project.fiducials[:1]
    with pytest.raises(OrientationError):
        solve_project(project)


# ---------------------------------------------------------------- the shipped example


def make_example_project() -> tuple[pj.Project, dict]:
    """The shipped example: a 1:10 000 photo of a 152 mm camera over EOV, scan rotated 90°,
    8 fiducials (0.3 px noise) and 10 GCPs + 2 check points (0.5 px noise), 0.01 px rounding."""
    photo, project = synthetic_project(
        2024, rotation_deg=90, noise_px=0.0, n_gcps=10, n_checks=2, image_path=EXAMPLE_IMAGE
    )
    rng = np.random.default_rng(99)
    for f in project.fiducials:
        f.col = round(f.col + rng.normal(0, 0.3), 2)
        f.row = round(f.row + rng.normal(0, 0.3), 2)
    for g in project.gcps:
        g.col = round(g.col + rng.normal(0, 0.5), 2)
        g.row = round(g.row + rng.normal(0, 0.5), 2)
        g.x, g.y, g.z = round(g.x, 3), round(g.y, 3), round(g.z, 3)
        g.z_source = "gcp file"
    project.camera.name = "synthetic RC10 152 mm (example)"
    eo = photo.exterior
    truth = {"x0_m": eo.x0, "y0_m": eo.y0, "z0_m": eo.z0}
    truth.update(zip(("omega_deg", "phi_deg", "kappa_deg"), eo.angles_deg()))
    project.extensions = {"example_truth": truth}
    return project, truth


EXAMPLE_IMAGE = os.path.join(ROOT, "resources", "examples", "example_scan.tif")


def test_shipped_example_solves_to_its_truth():
    shipped = pj.load(EXAMPLE)
    truth = shipped.extensions["example_truth"]
    sol = solve_project(shipped)
    rep = orientation_report(sol)["exterior"]
    for k in ("x0_m", "y0_m", "z0_m"):
        assert abs(rep[k] - truth[k]) < 3 * rep["sigma_" + k], k
    for k in ("omega_deg", "phi_deg", "kappa_deg"):
        assert abs(rep[k] - truth[k]) < 3 * rep["sigma_" + k], k
    assert rep["check_rms_px"] < 1.5 and rep["check_count"] == 2


if __name__ == "__main__":
    proj, _ = make_example_project()
    os.makedirs(os.path.dirname(EXAMPLE), exist_ok=True)
    pj.save(proj, EXAMPLE, keep_backup=False)
    print("wrote", EXAMPLE)
    print(format_orientation_report(solve_project(proj)))


def test_flat_frame_cost_failure_leaves_the_flat_solution_with_a_warning(monkeypatch):
    from core.errors import ConvergenceError
    from core.project import orientation

    photo, project = synthetic_project(41, noise_px=0.2)
    ref = solve_project(project)
    assert ref.frame_cost is not None and ref.frame_cost["max_m"] >= 0.0

    def fail(_solution):
        raise ConvergenceError("the ENU resection did not converge")

    monkeypatch.setattr(orientation, "flat_frame_cost", fail)
    sol = solve_project(project)
    assert sol.frame_cost is None and sol.frame_warning is None
    assert np.array_equal(sol.exterior.as_array(), ref.exterior.as_array())
    assert any("could not be computed: the ENU resection did not converge" in w for w in sol.warnings)
    rep = orientation_report(sol)
    assert rep["exterior"]["frame"]["flat_frame_cost"] is None
