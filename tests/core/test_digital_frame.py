"""Acceptance (issue 14 items 1–3): a synthetic digital frame camera — 7680 × 13824 px, 12 µm pixels,
c = 120 mm, Brown–Conrady distortion — with a known exterior orientation and no fiducials.

The truth is written here, independently of core/frame: OpenCV's `projectPoints` model in
GDAL pixels (pinhole camera x right / y down / z forward, the Brown polynomial on normalized
coordinates, fx = fy = c / pitch, pixel-corner origin) with its own ω-φ-κ rotation and pyproj
for the map projection. Checked against it:

* the rigorous model (digital interior + Brown lens + known EO) ≤ 1e-6 px;
* the RPC through GDAL's RPC transformer ≤ 0.01 px max (1 000 points over the image × heights);
* known EO without GCPs and resection from noise-free GCPs give the same RPC (≤ 0.001 px);
* the same lens written in the photogrammetric convention (coefficients converted by the
  published relations K_i = k_i/c^2i, P1 = p2/c, P2 = −p1/c) gives the same geometry (≤ 0.001 px).
"""

from __future__ import annotations

import math

import numpy as np
import pyproj
import pytest
from osgeo import gdal

from core.errors import InputError, ProjectFileError
from core.project import document as pj
from core.project.frame_records import KnownExterior, LensModel
from core.project.orientation import format_orientation_report, orientation_report, solve_project
from core.rpc import io as rpc_io
from core.rpc.fit import fit_rpc_terrain_independent

W, H = 7680, 13824
PITCH_UM = 12.0
FOCAL_MM = 120.0
PP_PX = (3852.7, 6897.4)  # GDAL col, row of the principal point
# OpenCV coefficients: −10 px radial at the corners (k1), 0.3 px of r⁵ (k2), decentering ≈ 0.5 px.
# RPC00B follows r³ but not r⁵: k2 = 2e-4 already gives 0.017 px, above the bar (measured).
K1, K2, K3, P1, P2 = -2.0e-3, 1.0e-4, 0.0, 1.5e-5, -1.0e-5
CRS = "EPSG:32634"
EO = dict(x=420_000.0, y=5_250_000.0, z=3_400.0, omega_deg=0.9, phi_deg=-1.3, kappa_deg=37.0)
HEIGHTS = (150.0, 450.0)


# ----------------------------------------------------------------- the independent truth


def _rot(omega_deg, phi_deg, kappa_deg):
    """R = Rx(ω) Ry(φ) Rz(κ), camera (x right, y image-up, z backwards) → map (E, N, up)."""
    o, p, k = (math.radians(v) for v in (omega_deg, phi_deg, kappa_deg))
    rx = np.array([[1, 0, 0], [0, math.cos(o), -math.sin(o)], [0, math.sin(o), math.cos(o)]])
    ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    rz = np.array([[math.cos(k), -math.sin(k), 0], [math.sin(k), math.cos(k), 0], [0, 0, 1]])
    return rx @ ry @ rz


_TO_MAP = pyproj.Transformer.from_crs("EPSG:4326", CRS, always_xy=True)


def truth_pixel(lon, lat, h, eo=EO, coeffs=(K1, K2, K3, P1, P2)):
    """OpenCV projectPoints in GDAL pixels (corner origin) — not our code."""
    x, y = _TO_MAP.transform(np.asarray(lon, float), np.asarray(lat, float))
    d = np.stack([x - eo["x"], y - eo["y"], np.asarray(h, float) - eo["z"]])
    u = _rot(eo["omega_deg"], eo["phi_deg"], eo["kappa_deg"]).T @ d.reshape(3, -1)
    cam_cv = np.array([u[0], -u[1], -u[2]])  # OpenCV camera frame: y down, z forward
    xn, yn = cam_cv[0] / cam_cv[2], cam_cv[1] / cam_cv[2]
    k1, k2, k3, p1, p2 = coeffs
    r2 = xn * xn + yn * yn
    radial = 1 + k1 * r2 + k2 * r2**2 + k3 * r2**3
    xd = xn * radial + 2 * p1 * xn * yn + p2 * (r2 + 2 * xn * xn)
    yd = yn * radial + p1 * (r2 + 2 * yn * yn) + 2 * p2 * xn * yn
    f_px = FOCAL_MM * 1000.0 / PITCH_UM
    return (f_px * xd + PP_PX[0]).reshape(np.shape(lon)), (f_px * yd + PP_PX[1]).reshape(np.shape(lon))


def truth_ground_points(n, seed):
    """n ground points (lon, lat, h) whose truth pixels fall inside the image."""
    rng = np.random.default_rng(seed)
    to_geo = pyproj.Transformer.from_crs(CRS, "EPSG:4326", always_xy=True)
    out = []
    while sum(len(o[0]) for o in out) < n:
        x = EO["x"] + rng.uniform(-3200, 3200, 4 * n)
        y = EO["y"] + rng.uniform(-3200, 3200, 4 * n)
        h = rng.uniform(*HEIGHTS, 4 * n)
        lon, lat = to_geo.transform(x, y)
        c, r = truth_pixel(lon, lat, h)
        ok = (c > 0) & (c < W) & (r > 0) & (r < H)
        out.append((lon[ok], lat[ok], h[ok]))
    lon, lat, h = (np.concatenate([o[i] for o in out])[:n] for i in range(3))
    return lon, lat, h


# ----------------------------------------------------------------- the project


def digital_project(tmp_path, lens=None, exterior=True, gcps=()):
    lens = lens or LensModel(K1, K2, K3, P1, P2, convention="opencv")
    camera = pj.CameraCalibration(
        focal_mm=FOCAL_MM,
        pixel_size_um=PITCH_UM,
        principal_point_px=PP_PX,
        lens=lens,
        name="synthetic DMC-like",
    )
    known = None
    if exterior:
        angles = (EO["omega_deg"], EO["phi_deg"], EO["kappa_deg"])
        known = KnownExterior(EO["x"], EO["y"], EO["z"], angles, "omega-phi-kappa", source="test truth")
    settings = pj.Settings(frame="projected", refraction=False, height_range_m=HEIGHTS)
    return pj.Project(
        image=pj.ImageInfo(str(tmp_path / "dmc.tif"), W, H),
        camera=camera,
        object_crs=CRS,
        gcps=list(gcps),
        settings=settings,
        exterior=known,
    )


def noise_free_gcps(n=12, seed=3):
    lon, lat, h = truth_ground_points(n, seed)
    col, row = truth_pixel(lon, lat, h)
    x, y = _TO_MAP.transform(lon, lat)
    return [
        pj.ControlPoint(f"G{i}", float(col[i]), float(row[i]), float(x[i]), float(y[i]), float(h[i]))
        for i in range(n)
    ]


def make_scan(path):
    gdal.GetDriverByName("GTiff").Create(str(path), W, H, 1, gdal.GDT_Byte, ["SPARSE_OK=YES", "TILED=YES"])
    return str(path)


@pytest.fixture(scope="module")
def known_solution(tmp_path_factory):
    return solve_project(digital_project(tmp_path_factory.mktemp("known")))


@pytest.fixture(scope="module")
def known_rpc(known_solution):
    return fit_rpc_terrain_independent(known_solution.sensor(), HEIGHTS).rpc


# ----------------------------------------------------------------- acceptance


def test_rigorous_model_reproduces_the_independent_truth(known_solution):
    lon, lat, h = truth_ground_points(2000, seed=1)
    col, row = known_solution.sensor().ground_to_pixel(lon, lat, h)
    tc, tr = truth_pixel(lon, lat, h)
    err = np.hypot(col - tc, row - tr)
    assert known_solution.resection.initial_method == "known"
    assert np.max(err) < 1e-6, np.max(err)
    # the distortion is real: without it the same points move by pixels
    nc, nr = truth_pixel(lon, lat, h, coeffs=(0, 0, 0, 0, 0))
    assert np.max(np.hypot(nc - tc, nr - tr)) > 5.0


def test_rpc_through_gdal_within_0_01_px(known_rpc, tmp_path):
    scan = make_scan(tmp_path / "dmc.tif")
    vrt = rpc_io.write_rpc(scan, known_rpc, "vrt")
    ds = gdal.Open(vrt)
    errs = []
    for k, layer in enumerate(np.linspace(*HEIGHTS, 10)):
        lon, lat, _ = truth_ground_points(100, seed=100 + k)
        tr = gdal.Transformer(ds, None, ["METHOD=RPC", f"RPC_HEIGHT={layer}"])
        pts, ok = tr.TransformPoints(1, list(zip(lon, lat)))
        tr = None
        assert all(ok)
        pts = np.array(pts)
        tc, trow = truth_pixel(lon, lat, np.full(lon.shape, layer))
        errs.append(np.hypot(pts[:, 0] - tc, pts[:, 1] - trow))
    errs = np.concatenate(errs)
    print(
        f"RPC through GDAL vs independent truth: max {errs.max():.5f} px, "
        f"RMS {np.sqrt(np.mean(errs**2)):.5f} px"
    )
    assert len(errs) == 1000
    assert errs.max() <= 0.01


def _rpc_difference(a, b, n=3000, seed=7):
    lon, lat, h = truth_ground_points(n, seed)
    ca, ra = a.ground_to_pixel(lon, lat, h)
    cb, rb = b.ground_to_pixel(lon, lat, h)
    return float(np.max(np.hypot(ca - cb, ra - rb)))


def test_known_orientation_without_gcps_equals_resection_from_noise_free_gcps(known_rpc, tmp_path):
    project = digital_project(tmp_path, exterior=False, gcps=noise_free_gcps())
    solution = solve_project(project)
    assert solution.resection.initial_method != "known"
    assert solution.resection.rms_px < 1e-5
    rpc = fit_rpc_terrain_independent(solution.sensor(), HEIGHTS).rpc
    diff = _rpc_difference(known_rpc, rpc)
    print(f"RPC known EO vs RPC resected from noise-free GCPs: max {diff:.2e} px")
    assert diff <= 0.001


def test_known_orientation_with_gcps_is_the_initial_value_and_is_compared(tmp_path):
    eo = dict(EO)
    given = KnownExterior(eo["x"] + 3.0, eo["y"] - 2.0, eo["z"] + 1.5, (0.95, -1.25, 37.1), "omega-phi-kappa")
    project = digital_project(tmp_path, gcps=noise_free_gcps())
    project.exterior = given
    solution = solve_project(project)
    assert solution.resection.initial_method == "user"
    c = solution.known_comparison
    assert c["dx0_m"] == pytest.approx(-3.0, abs=1e-4) and c["dy0_m"] == pytest.approx(2.0, abs=1e-4)
    assert c["dz0_m"] == pytest.approx(-1.5, abs=1e-4)
    assert c["domega_deg"] == pytest.approx(-0.05, abs=1e-7) and c["dkappa_deg"] == pytest.approx(
        -0.1, abs=1e-7
    )
    rep = orientation_report(solution)
    assert rep["exterior"]["known"]["used_as"] == "initial value"
    assert rep["exterior"]["known"]["resected_minus_known"]["dx0_m"] == pytest.approx(-3.0, abs=1e-4)
    assert "resected − known: dX0 -3.000 m" in format_orientation_report(solution)


def test_photogrammetric_convention_gives_the_same_geometry(known_solution, tmp_path):
    c = FOCAL_MM
    lens = LensModel(K1 / c**2, K2 / c**4, K3 / c**6, P2 / c, -P1 / c, convention="photogrammetric")
    other = solve_project(digital_project(tmp_path, lens=lens))
    lon, lat, h = truth_ground_points(3000, seed=11)
    ca, ra = known_solution.sensor().ground_to_pixel(lon, lat, h)
    cb, rb = other.sensor().ground_to_pixel(lon, lat, h)
    diff = float(np.max(np.hypot(ca - cb, ra - rb)))
    print(f"OpenCV vs photogrammetric coefficients: max {diff:.2e} px")
    assert diff <= 0.001
    # and the wrong mapping (P1/P2 not swapped) is visibly different: the check can fail
    wrong = LensModel(K1 / c**2, K2 / c**4, K3 / c**6, P1 / c, P2 / c, convention="photogrammetric")
    cw, rw = solve_project(digital_project(tmp_path, lens=wrong)).sensor().ground_to_pixel(lon, lat, h)
    assert float(np.max(np.hypot(ca - cw, ra - rw))) > 0.1


def test_report_of_a_digital_camera(known_solution):
    rep = orientation_report(known_solution)
    assert rep["interior"]["model"] == "digital"
    assert rep["interior"]["pixel_size_um"] == pytest.approx(PITCH_UM, abs=1e-9)
    assert rep["camera"]["distortion"]["opencv"]["k1"] == pytest.approx(K1)
    assert rep["camera"]["distortion"]["photogrammetric"]["k1_per_mm2"] == pytest.approx(K1 / FOCAL_MM**2)
    assert rep["exterior"]["known"]["used_as"] == "orientation"
    assert rep["exterior"]["omega_deg"] == pytest.approx(EO["omega_deg"], abs=1e-9)
    assert rep["exterior"]["image_scale_number"] == pytest.approx((EO["z"] - 300.0) / FOCAL_MM * 1000.0)
    text = format_orientation_report(known_solution)
    assert "Brown–Conrady lens" in text and "known exterior orientation" in text


def test_gcps_with_a_known_orientation_but_fewer_than_three_are_check_points(tmp_path):
    project = digital_project(tmp_path, gcps=noise_free_gcps(2))
    solution = solve_project(project)
    assert solution.resection.initial_method == "known"
    assert [r.id for r in solution.resection.checks] == ["G0", "G1"]
    assert solution.resection.check_rms_px < 1e-6


# ----------------------------------------------------------------- project file


def test_project_file_round_trip_and_version(tmp_path):
    project = digital_project(tmp_path)
    path = str(tmp_path / "dmc.rpcortho.json")
    pj.save(project, path)
    doc = pj.json.loads(open(path, encoding="utf-8").read())
    assert doc["version"] == 2
    assert doc["camera"]["pixel_size_um"] == PITCH_UM and doc["camera"]["lens"]["k1"] == K1
    assert doc["exterior"]["kappa_deg"] == EO["kappa_deg"]
    back = pj.load(path)
    assert back.camera.lens == project.camera.lens and back.exterior == project.exterior
    assert back.camera.principal_point_px == PP_PX
    # a project without the new fields is still written as version 1 (older plugins read it)
    plain = pj.Project(pj.ImageInfo(str(tmp_path / "a.tif"), 100, 100), pj.CameraCalibration(152.0), CRS)
    assert pj.project_to_dict(plain, str(tmp_path))["version"] == 1


def test_old_version_1_file_still_loads(tmp_path):
    doc = {
        "format": "rpc_ortho.project",
        "version": 1,
        "image": {"path": "scan.tif", "width_px": 2000, "height_px": 2000},
        "camera": {
            "name": "RC-10",
            "focal_mm": 152.0,
            "principal_point_mm": [0.01, -0.02],
            "fiducials_mm": {"1": [-106.0, -106.0], "2": [106.0, 106.0], "3": [-106.0, 106.0]},
            "distortion": {"r_mm": [0, 50, 100, 150], "delta_r_um": [0, 2, 3, -1], "sign": 1},
        },
        "interior": {"model": "affine"},
        "fiducials": [{"id": "1", "col": 10.0, "row": 1990.0}],
        "gcps": [{"id": "A", "col": 5.0, "row": 6.0, "x": 1.0, "y": 2.0, "z": 3.0}],
        "object_crs": "EPSG:23700",
    }
    path = tmp_path / "old.rpcortho.json"
    path.write_text(pj.json.dumps(doc), encoding="utf-8")
    p = pj.load(str(path))
    assert p.camera.pixel_size_um is None and p.camera.lens is None and p.exterior is None
    assert p.camera.fiducials_mm["2"] == (106.0, 106.0)
    doc["exterior"] = {"x": 1, "y": 2, "z": 3, "omega_deg": 0, "phi_deg": 0, "kappa_deg": 0}
    path.write_text(pj.json.dumps(doc), encoding="utf-8")
    with pytest.raises(ProjectFileError, match="exterior needs project format version 2"):
        pj.load(str(path))


# ----------------------------------------------------------------- bad input


def _doc(tmp_path, edit):
    doc = pj.project_to_dict(digital_project(tmp_path), str(tmp_path))
    edit(doc)
    path = tmp_path / "bad.rpcortho.json"
    path.write_text(pj.json.dumps(doc), encoding="utf-8")
    return str(path)


@pytest.mark.parametrize(
    "edit, pattern",
    [
        (lambda d: d["camera"].update(pixel_size_um=0), r"camera\.pixel_size_um must be greater than 0"),
        (lambda d: d["camera"].update(pixel_size_um=-12), r"camera\.pixel_size_um must be greater than 0"),
        (
            lambda d: d["camera"].update(principal_point_px=[9000, 10]),
            r"camera\.principal_point_px .* outside",
        ),
        (
            lambda d: (
                d["camera"].pop("principal_point_px"),
                d["camera"].update(principal_point_mm=[50.0, 0]),
            ),
            r"camera\.principal_point_mm .*outside",
        ),
        (
            lambda d: d["exterior"].update(convention="heading-tilt-swing"),
            r"exterior\.convention must be one of",
        ),
        (
            lambda d: d["camera"]["lens"].update(convention="matlab"),
            r"camera\.lens\.convention must be one of",
        ),
        (lambda d: d["exterior"].pop("kappa_deg"), r"exterior\.kappa_deg is missing"),
    ],
)
def test_bad_project_fields_are_named(tmp_path, edit, pattern):
    with pytest.raises(ProjectFileError, match=pattern):
        pj.load(_doc(tmp_path, edit))


def test_bad_input_in_core_names_the_field_and_the_photo(tmp_path):
    from core.frame.attitude import known_exterior
    from core.frame.digital import check_principal_point, digital_interior
    from core.geodesy import ProjectedFrame

    with pytest.raises(InputError, match=r"pixel_size_um of photo dmc\.tif must be a positive number of µm"):
        digital_interior(W, H, pixel_size_um=0.0, photo="dmc.tif")
    with pytest.raises(InputError, match=r"sensor_size_mm \(width\) of photo dmc\.tif must be a positive"):
        digital_interior(W, H, sensor_size_mm=(-92.16, 165.888), photo="dmc.tif")
    with pytest.raises(InputError, match=r"principal point of photo dmc\.tif .* lies outside"):
        check_principal_point((-47.0, 0.0), W, H, (12.0, 12.0), photo="dmc.tif")
    with pytest.raises(
        InputError, match=r"Unknown angle convention 'euler' \(angle_convention of photo dmc\.tif\)"
    ):
        known_exterior(0, 0, 1000, (0, 0, 0), "euler", ProjectedFrame(CRS), CRS, photo="dmc.tif")
    project = digital_project(tmp_path)
    project.camera.pixel_size_um = -1.0
    with pytest.raises(InputError, match=r"pixel_size_um of photo dmc\.tif"):
        solve_project(project)


def test_accuracy_report_carries_the_known_comparison(tmp_path):
    from core.report import render_html, report_from_orientation

    given = KnownExterior(EO["x"] + 3.0, EO["y"], EO["z"], (0.9, -1.3, 37.0), "omega-phi-kappa")
    project = digital_project(tmp_path, gcps=noise_free_gcps())
    project.exterior = given
    rep = report_from_orientation(orientation_report(solve_project(project)), project)
    assert rep["exterior"]["known"]["resected_minus_known"]["dx0_m"] == pytest.approx(-3.0, abs=1e-4)
    page = render_html(rep)
    assert 'data-key="exterior.known.resected_minus_known.dx0_m">-3.000<' in page


def test_known_orientation_in_the_rigorous_enu_frame_equals_its_resection(tmp_path):
    """In the ENU frame the known ω-φ-κ (about the UTM grid) is carried into the local frame at the
    camera's nadir; GCPs projected through that model and resected in the ENU frame at their own
    centroid (another origin) give the same sensor — the frame handling is rigorous."""
    project = digital_project(tmp_path)
    project.settings.frame = "enu"
    known = solve_project(project)
    sensor = known.sensor()
    lon, lat, h = truth_ground_points(12, seed=5)
    col, row = sensor.ground_to_pixel(lon, lat, h)
    x, y = _TO_MAP.transform(lon, lat)
    gcps = [pj.ControlPoint(f"E{i}", col[i], row[i], x[i], y[i], h[i]) for i in range(12)]
    other = digital_project(tmp_path, exterior=False, gcps=gcps)
    other.settings.frame = "enu"
    resected = solve_project(other)
    glon, glat, gh = truth_ground_points(3000, seed=6)
    ca, ra = sensor.ground_to_pixel(glon, glat, gh)
    cb, rb = resected.sensor().ground_to_pixel(glon, glat, gh)
    diff = float(np.max(np.hypot(ca - cb, ra - rb)))
    print(f"known EO (ENU at the nadir) vs resection (ENU at the GCPs): max {diff:.2e} px")
    assert diff < 1e-5
    # and the ENU frame is not the flat one: the two known-EO models differ by Earth curvature
    cf, rf = solve_project(digital_project(tmp_path)).sensor().ground_to_pixel(glon, glat, gh)
    assert float(np.max(np.hypot(ca - cf, ra - rf))) > 0.05
