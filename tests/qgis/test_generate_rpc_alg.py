"""`rpcortho:generaterpcvrt` through processing.run on the synthetic scene (tests/synthetic/frame_scene.py).

Truth is the scene's own camera (its scan affine, distortion and collinearity), not the
orientation code under test: the written RPC, read back by GDAL's RPC transformer, must
put the check points where the scene's camera does, within the accuracy the noisy
fiducials and GCPs allow.
"""

from __future__ import annotations

import json
import os
import shutil

import numpy as np
import pytest
from osgeo import gdal

from tests.synthetic import frame_scene as sc

gdal.UseExceptions()


@pytest.fixture(scope="module")
def scene_files(write_scene_project, tmp_path_factory):
    return write_scene_project(str(tmp_path_factory.mktemp("gen_rpc_scene")), pixel_size_um=200.0)


def _gdal_rpc_pixels(raster, scene, points):
    """Check points projected by GDAL's RPC transformer of the written raster."""
    from core.geodesy import ProjectedFrame

    frame = ProjectedFrame(scene.crs)
    ds = gdal.Open(raster)
    out = []
    for p in points:
        lon, lat, h = frame.to_geodetic(p.x, p.y, p.z)
        tr = gdal.Transformer(ds, None, ["METHOD=RPC", f"RPC_HEIGHT={float(h):.4f}"])
        ok, q = tr.TransformPoint(1, float(lon), float(lat), 0.0)
        assert ok
        out.append((q[0], q[1]))
    return np.array(out)


def test_registered_with_help_on_every_parameter(provider_loaded):
    from qgis.core import QgsApplication

    alg = QgsApplication.processingRegistry().algorithmById("rpcortho:generaterpcvrt")
    assert alg is not None
    assert alg.displayName() == "Generate RPC VRT"
    missing = [p.name() for p in alg.parameterDefinitions() if not p.help()]
    assert not missing, missing


def test_vrt_from_project_reproduces_the_true_camera(provider_loaded, scene_files, tmp_path):
    import processing

    scene, paths = scene_files
    out = str(tmp_path / "scan_rpc.vrt")
    res = processing.run(
        "rpcortho:generaterpcvrt",
        {"PROJECT": paths["project"], "OUTPUT": out, "REPORT_JSON": str(tmp_path / "r.json")},
    )
    assert res["OUTPUT"] == out and os.path.exists(out)
    ds = gdal.Open(out)
    assert ds.GetMetadata("RPC")["LINE_OFF"]
    assert ds.RasterXSize == scene.width
    # GDAL's reading of the RPC vs the scene's true camera at the (unadjusted) check points
    got = _gdal_rpc_pixels(out, scene, scene.check_points)
    truth = np.array([(p.true_col, p.true_row) for p in scene.check_points])
    err = np.hypot(*(got - truth).T)
    rms = float(np.sqrt(np.mean(err**2)))
    # 12 GCPs at 0.4 px noise: the orientation error at check points is a few tenths of a pixel
    assert rms < 0.6, rms
    # the written RPC read by GDAL follows the rigorous model far below the measurement noise
    assert res["GDAL_MAX_PX"] < 0.05
    assert res["CHECK_GRID_MAX_PX"] < 0.05
    assert abs(res["GSD_M"] - scene.gsd_m) / scene.gsd_m < 0.03
    with open(str(tmp_path / "r.json"), encoding="utf-8") as f:
        rep = json.load(f)
    assert rep["accuracy"]["rigorous"]["count"] == len(scene.gcps)
    assert len(rep["check_points"]) == len(scene.check_points)
    # the projection centre (in the object CRS; the default frame is local ENU) recovered
    # within a few σ of the truth
    eo = rep["exterior"]
    centre = eo["centre_in_object_crs"]
    for k, c, truth_v in (
        ("x0_m", "x_m", scene.exterior.x0),
        ("y0_m", "y_m", scene.exterior.y0),
        ("z0_m", "z_m", scene.exterior.z0),
    ):
        assert abs(centre[c] - truth_v) < 4 * eo["std"][k] + 0.05, (k, centre[c], truth_v, eo["std"][k])


def test_files_instead_of_project_and_rpb_sidecar(provider_loaded, scene_files, tmp_path):
    import processing

    scene, paths = scene_files
    scan = str(tmp_path / "copy.tif")
    shutil.copy(paths["scan"], scan)
    res = processing.run(
        "rpcortho:generaterpcvrt",
        {
            "RAW": scan,
            "CAMERA": paths["camera"],
            "FIDUCIALS": paths["fiducials_csv"],
            "GCPS": paths["gcps_csv"],
            "GCP_CRS": scene.crs,
            "ORDER": 0,
            "FORMAT": 1,
            "OUTPUT": str(tmp_path / "ignored.tif"),
        },
    )
    assert os.path.exists(str(tmp_path / "copy.RPB"))
    assert res["OUTPUT"] == scan
    assert gdal.Open(scan).GetMetadata("RPC")["LINE_OFF"]
    got = _gdal_rpc_pixels(scan, scene, scene.check_points)
    truth = np.array([(p.true_col, p.true_row) for p in scene.check_points])
    assert float(np.sqrt(np.mean(np.sum((got - truth) ** 2, axis=1)))) < 0.6


def test_gcp_only_and_closed_form_methods_report_their_errors(provider_loaded, scene_files, tmp_path):
    import processing

    _, paths = scene_files
    closed = processing.run(
        "rpcortho:generaterpcvrt",
        {"PROJECT": paths["project"], "METHOD": 1, "ORDER": 0, "OUTPUT": str(tmp_path / "closed.vrt")},
    )
    # the published closed form is a linearization: pixels, not hundredths
    assert closed["CHECK_GRID_MAX_PX"] > 0.05
    gcp = processing.run(
        "rpcortho:generaterpcvrt",
        {"PROJECT": paths["project"], "METHOD": 2, "ORDER": 0, "OUTPUT": str(tmp_path / "gcp.vrt")},
    )
    assert gcp["RPC_RMS_M"] is not None and gcp["RPC_RMS_M"] > 0


def test_bad_input_gives_clear_messages(provider_loaded, scene_files, tmp_path):
    import processing
    from qgis.core import QgsProcessingException

    _, paths = scene_files
    with pytest.raises(QgsProcessingException, match="orientation project"):
        processing.run("rpcortho:generaterpcvrt", {"OUTPUT": str(tmp_path / "x.vrt")})
    with pytest.raises(QgsProcessingException, match="folder does not exist"):
        processing.run(
            "rpcortho:generaterpcvrt",
            {"PROJECT": paths["project"], "OUTPUT": str(tmp_path / "missing" / "x.vrt")},
        )
    bad = tmp_path / "broken.rpcortho.json"
    bad.write_text('{"format": "rpc_ortho.project", "version": 99}')
    with pytest.raises(QgsProcessingException, match="version"):
        processing.run("rpcortho:generaterpcvrt", {"PROJECT": str(bad), "OUTPUT": str(tmp_path / "y.vrt")})
    out = str(tmp_path / "twice.vrt")
    processing.run("rpcortho:generaterpcvrt", {"PROJECT": paths["project"], "OUTPUT": out})
    with pytest.raises(QgsProcessingException, match="(?i)exist"):
        processing.run("rpcortho:generaterpcvrt", {"PROJECT": paths["project"], "OUTPUT": out})
    with pytest.raises(QgsProcessingException, match="height range is empty"):
        processing.run(
            "rpcortho:generaterpcvrt",
            {
                "PROJECT": paths["project"],
                "HEIGHT_MIN": 300,
                "HEIGHT_MAX": 100,
                "OUTPUT": str(tmp_path / "z.vrt"),
            },
        )


def test_georeferencer_points_with_heights_from_the_dem(provider_loaded, scene_files, tmp_path):
    import processing

    scene, paths = scene_files
    scan = str(tmp_path / "pts.tif")
    shutil.copy(paths["scan"], scan)
    js = str(tmp_path / "pts.json")
    processing.run(
        "rpcortho:generaterpcvrt",
        {
            "RAW": scan,
            "CAMERA": paths["camera"],
            "FIDUCIALS": paths["fiducials_csv"],
            "GCPS": paths["gcps_points"],
            "DEM": paths["dem"],
            "OUTPUT": str(tmp_path / "pts.vrt"),
            "REPORT_JSON": js,
        },
    )
    with open(js, encoding="utf-8") as f:
        rep = json.load(f)
    assert rep["accuracy"]["rigorous"]["count"] == len(scene.gcps)
    # the DEM heights match the surveyed ones (cm), so the adjustment is as good as with them
    assert rep["accuracy"]["rigorous"]["rms_px"] < 0.8
    got = _gdal_rpc_pixels(str(tmp_path / "pts.vrt"), scene, scene.check_points)
    truth = np.array([(p.true_col, p.true_row) for p in scene.check_points])
    assert float(np.sqrt(np.mean(np.sum((got - truth) ** 2, axis=1)))) < 0.6


def test_solve_orientation_report_only(provider_loaded, scene_files, tmp_path):
    import processing
    from qgis.core import QgsProcessingException

    scene, paths = scene_files
    html = str(tmp_path / "o.html")
    res = processing.run("rpcortho:solveorientation", {"PROJECT": paths["project"], "REPORT_HTML": html})
    assert os.path.exists(html) and os.path.exists(res["REPORT_JSON"])
    # residuals at GCPs with 0.4 px noise and 18 redundant observations of 24
    assert 0.2 < res["RIGOROUS_RMS_PX"] < 0.8
    assert res["CHECK_RMS_M"] < 0.6 * scene.gsd_m
    assert res["BLUNDERS"] == ""
    with pytest.raises(QgsProcessingException, match="does not exist"):
        processing.run("rpcortho:solveorientation", {"PROJECT": str(tmp_path / "nope.rpcortho.json")})


@pytest.mark.parametrize("fmt, sidecar", [(2, "fmt_RPC.TXT"), (3, None)])
def test_rpc_txt_and_geotiff_tags(provider_loaded, scene_files, tmp_path, fmt, sidecar):
    import processing

    from core.project import document as pj

    scene, paths = scene_files
    scan = str(tmp_path / "fmt.tif")
    shutil.copy(paths["scan"], scan)
    project = pj.load(paths["project"])
    project.image.path = scan
    proj_path = str(tmp_path / "fmt.rpcortho.json")
    pj.save(project, proj_path)
    res = processing.run(
        "rpcortho:generaterpcvrt",
        {"PROJECT": proj_path, "FORMAT": fmt, "OUTPUT": str(tmp_path / "fmt_tags.tif")},
    )
    if sidecar:
        assert os.path.exists(str(tmp_path / sidecar)) and res["OUTPUT"] == scan
    else:
        assert res["OUTPUT"] == str(tmp_path / "fmt_tags.tif")
        assert gdal.Open(res["OUTPUT"]).GetDriver().ShortName == "GTiff"
    got = _gdal_rpc_pixels(res["OUTPUT"], scene, scene.check_points)
    truth = np.array([(p.true_col, p.true_row) for p in scene.check_points])
    assert float(np.sqrt(np.mean(np.sum((got - truth) ** 2, axis=1)))) < 0.6
    assert res["GDAL_MAX_PX"] < 0.05


def test_height_range_from_the_dem_over_the_footprint(provider_loaded, scene_files, tmp_path):
    import processing

    scene, paths = scene_files
    js = str(tmp_path / "h.json")
    processing.run(
        "rpcortho:generaterpcvrt",
        {
            "PROJECT": paths["project"],
            "DEM": paths["dem"],
            "OUTPUT": str(tmp_path / "h.vrt"),
            "REPORT_JSON": js,
        },
    )
    with open(js, encoding="utf-8") as f:
        rpc = json.load(f)["rpc"]
    # the terrain under the photo (+10 %), not the whole 4 km DEM (120–320 m)
    x0, y0, x1, y1 = scene.footprint()
    xs, ys = np.meshgrid(np.linspace(x0, x1, 200), np.linspace(y0, y1, 200))
    z = scene.dem_height(xs, ys)
    assert rpc["height_min_m"] <= z.min() + 1e-6 and rpc["height_max_m"] >= z.max() - 1e-6
    assert rpc["height_min_m"] > 120.0 + 1.0 or rpc["height_max_m"] < 320.0 - 1.0
    # a DEM that misses the footprint: warn and fall back to the GCP heights
    far = str(tmp_path / "far_dem.tif")
    gt = list(scene.dem_geotransform)
    gt[0] += 100_000.0
    sc.write_geotiff(far, scene.dem, tuple(gt), scene.crs)
    processing.run(
        "rpcortho:generaterpcvrt",
        {"PROJECT": paths["project"], "DEM": far, "OUTPUT": str(tmp_path / "far.vrt"), "REPORT_JSON": js},
    )
    with open(js, encoding="utf-8") as f:
        rpc = json.load(f)["rpc"]
    zs = [p.z for p in scene.gcps + scene.check_points]
    assert rpc["height_min_m"] == pytest.approx(min(zs) - 50.0)
    assert rpc["height_max_m"] == pytest.approx(max(zs) + 50.0)


def test_report_gives_the_regularization_the_fit_used(provider_loaded, scene_files, tmp_path):
    """3rd order (the default) on the scene (distortion with an r⁵ term): the unregularized fit
    comes near a pole, core.rpc.fit's artefact guard refits with λ = 1e-6 — the report must say
    so (it said 0), and agree with an independent core fit of the same orientation and heights."""
    import processing

    from core.project import document as pj
    from core.project.orientation import solve_project
    from core.rpc.fit import fit_rpc_terrain_independent

    _, paths = scene_files
    # the situation under test (the unregularized fit near a pole) arises with the scene in the
    # flat projected frame without refraction; the default ENU frame's fit stays far from a pole
    flat = pj.load(paths["project"])
    flat.settings.frame, flat.settings.refraction = "projected", False
    project_path = str(tmp_path / "flat.rpcortho.json")
    pj.save(flat, project_path)
    from qgis.core import QgsProcessingFeedback

    class Recorder(QgsProcessingFeedback):
        def __init__(self):
            super().__init__()
            self.infos, self.warnings = [], []

        def pushInfo(self, info):
            self.infos.append(info)

        def pushWarning(self, warning):
            self.warnings.append(warning)

    fb = Recorder()
    js = str(tmp_path / "o3.json")
    res = processing.run(
        "rpcortho:generaterpcvrt",
        {"PROJECT": project_path, "OUTPUT": str(tmp_path / "o3.vrt"), "REPORT_JSON": js},
        feedback=fb,
    )
    with open(js, encoding="utf-8") as f:
        rpc = json.load(f)["rpc"]
    assert rpc["order"] == 3
    assert rpc["regularization"] == pytest.approx(1e-6)
    assert rpc["artefact_guard_triggered"] is True
    # the guard's refit worked (a pole averted, as faithful): a note in the log and the report,
    # once — not a warning on every run of such a photo (issue 16)
    assert not any("Tikhonov" in w for w in rpc["warnings"] + fb.warnings), fb.warnings
    assert any("Tikhonov" in n for n in rpc["notes"])
    assert sum("Tikhonov" in i for i in fb.infos) == 1, [i for i in fb.infos if "Tikhonov" in i]
    with open(str(tmp_path / "o3_report.html"), encoding="utf-8") as f:
        assert "λ = 1e-06" in f.read()
    sol = solve_project(pj.load(project_path))
    ref = fit_rpc_terrain_independent(
        sol.sensor(),
        (rpc["height_min_m"], rpc["height_max_m"]),
        order=3,
        orientation=sol.resection,
        adjustment_rms_m=sol.resection.rms_m,
    )
    assert ref.guard_triggered and rpc["regularization"] == ref.regularization
    assert res["CHECK_GRID_MAX_PX"] == pytest.approx(ref.max_px, rel=1e-6)
    assert (
        rpc["min_denominator"] == pytest.approx(ref.min_denominator, rel=1e-6) and ref.min_denominator > 0.2
    )
    # the user's explicit λ > 0 is used as given (no guard), and reported as such
    js7 = str(tmp_path / "o3_l7.json")
    processing.run(
        "rpcortho:generaterpcvrt",
        {
            "PROJECT": project_path,
            "ORDER": 2,
            "REGULARIZATION": 1e-7,
            "OUTPUT": str(tmp_path / "o3_l7.vrt"),
            "REPORT_JSON": js7,
        },
    )
    with open(js7, encoding="utf-8") as f:
        rpc7 = json.load(f)["rpc"]
    assert rpc7["regularization"] == pytest.approx(1e-7, rel=1e-12)
    assert rpc7["artefact_guard_triggered"] is False and rpc7["refined"] is False


@pytest.mark.parametrize("cancel_at", [0.0, 20.0])
def test_cancel_before_the_write_leaves_nothing_and_says_so(
    provider_loaded, scene_files, tmp_path, cancel_at
):
    """Regression (issue 10 §5): a cancel returned an empty result as a success (the dock then
    said "finished"); now it is a "Cancelled" error with nothing written: no raster, no report,
    no temporary file, an existing output untouched."""
    import processing
    from qgis.core import QgsProcessingException, QgsProcessingFeedback

    _scene, paths = scene_files
    out = str(tmp_path / "scan_rpc.vrt")

    class CancelAt(QgsProcessingFeedback):
        def __init__(self):
            super().__init__()
            self.progressChanged.connect(self._check)

        def _check(self, p):
            if p >= cancel_at:
                self.cancel()

    fb = CancelAt()
    with pytest.raises(QgsProcessingException, match="Cancelled: no RPC raster was written"):
        processing.run("rpcortho:generaterpcvrt", {"PROJECT": paths["project"], "OUTPUT": out}, feedback=fb)
    fb.progressChanged.disconnect()
    assert os.listdir(tmp_path) == []


def test_the_dem_is_asked_for_only_when_the_gcps_have_no_heights(provider_loaded, scene_files, tmp_path):
    """Issue 16: 'DEM [optional]' — the dialog's check (checkParameterValues, also run by
    processing.run and qgis_process) names the DEM before a run exactly when the files route's
    GCPs lack heights (.points); a CSV with heights or a project needs none, and a DEM given
    satisfies it."""
    from qgis.core import QgsApplication, QgsProcessingContext, QgsProject

    scene, paths = scene_files
    alg = QgsApplication.processingRegistry().algorithmById("rpcortho:generaterpcvrt")
    context = QgsProcessingContext()
    context.setProject(QgsProject.instance())
    files = {"RAW": paths["scan"], "CAMERA": paths["camera"], "FIDUCIALS": paths["fiducials_csv"]}
    ok, msg = alg.checkParameterValues({**files, "GCPS": paths["gcps_points"]}, context)
    assert not ok and "DEM" in msg and ".points" in msg, msg
    for params in (
        {**files, "GCPS": paths["gcps_points"], "DEM": paths["dem"]},
        {**files, "GCPS": paths["gcps_csv"]},
        {"PROJECT": paths["project"]},
    ):
        ok, msg = alg.checkParameterValues(params, context)
        assert ok, (params, msg)
