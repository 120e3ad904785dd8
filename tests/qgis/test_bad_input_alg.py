"""Bad input to the Processing algorithms is a QgsProcessingException naming the problem —
never another exception, never a half-written or wrong result (issue 10 §4). The tests
named after a defect failed on 2030606 as their docstrings say."""

from __future__ import annotations

import json
import os
import random
import shutil

import pytest
from osgeo import gdal

from tests import fuzz
from tests.core.test_ortho import make_scene


@pytest.fixture(scope="module")
def scene_files(write_scene_project, tmp_path_factory):
    return write_scene_project(str(tmp_path_factory.mktemp("bad_input_scene")), pixel_size_um=200.0)


@pytest.fixture(scope="module")
def ortho_scene(tmp_path_factory):
    return make_scene(str(tmp_path_factory.mktemp("bad_input_ortho")))


def _raises(alg: str, params: dict, pattern: str) -> str:
    import processing
    from qgis.core import QgsProcessingException

    with pytest.raises(QgsProcessingException) as e:
        processing.run(alg, params)
    assert pattern in str(e.value), str(e.value)
    assert "Traceback" not in str(e.value), str(e.value)  # processing.run wraps any exception
    return str(e.value)


def _files_params(scene, paths, tmp_path, camera: str, **kw) -> dict:
    scan = str(tmp_path / "scan.tif")
    if not os.path.exists(scan):
        shutil.copy(paths["scan"], scan)
    p = {
        "RAW": scan,
        "CAMERA": camera,
        "FIDUCIALS": paths["fiducials_csv"],
        "GCPS": paths["gcps_csv"],
        "GCP_CRS": scene.crs,
        "OUTPUT": str(tmp_path / "out.vrt"),
    }
    p.update(kw)
    return p


def _camera(paths, tmp_path, edit) -> str:
    with open(paths["camera"], encoding="utf-8") as f:
        doc = json.load(f)
    doc = edit(doc)
    path = tmp_path / "cam.json"
    path.write_text(doc if isinstance(doc, str) else json.dumps(doc), encoding="utf-8")
    return str(path)


def _drop(key):
    def edit(d):
        d.pop(key)
        return d

    return edit


def _set(key, value):
    def edit(d):
        d[key] = value
        return d

    return edit


@pytest.mark.parametrize(
    "edit, pattern, old",
    [
        (_drop("focal_mm"), "camera.focal_mm is missing", "KeyError: 'focal_mm'"),
        (_set("focal_mm", "152,8"), "camera.focal_mm is not a number", "ValueError"),
        (lambda d: "[1, 2]", "the camera file must be a JSON object", "AttributeError"),
        (lambda d: "{", "invalid JSON at line 1", "JSONDecodeError"),
        (_set("fiducials_mm", [1, 2]), "camera.fiducials_mm must be a JSON object", "AttributeError"),
        (
            _set("distortion_table", {"r_mm": None, "delta_r_um": []}),
            "camera.distortion.r_mm must be a list",
            "TypeError",
        ),
        (_set("principal_point_mm", 5), "camera.principal_point_mm must be a list of two", "TypeError"),
        (
            lambda d: json.dumps(_set("focal_mm", "HUGE")(d)).replace('"HUGE"', "1" + "0" * 400),
            "camera.focal_mm must be a finite number",
            "OverflowError",
        ),
    ],
)
def test_camera_json_route_gives_a_clear_error(provider_loaded, scene_files, tmp_path, edit, pattern, old):
    """2030606: the exception in `old` from provider/generate_rpc_vrt.py's own camera reader."""
    scene, paths = scene_files
    msg = _raises(
        "rpcortho:generaterpcvrt",
        _files_params(scene, paths, tmp_path, _camera(paths, tmp_path, edit)),
        pattern,
    )
    assert "cam.json" in msg
    assert not os.path.exists(tmp_path / "out.vrt")


def test_camera_json_route_mutation_fuzz(provider_loaded, scene_files, tmp_path):
    """Mutated camera files through processing.run: only QgsProcessingException (2030606: 36 %
    of them raised AttributeError, KeyError, JSONDecodeError, TypeError, ValueError, OverflowError)."""
    import processing
    from qgis.core import QgsProcessingException

    scene, paths = scene_files
    with open(paths["camera"], encoding="utf-8") as f:
        seed = json.load(f)
    cam = str(tmp_path / "cam.json")
    rnd = random.Random(10)
    for i in range(60):
        with open(cam, "wb") as f:
            f.write(fuzz.mutate_json(seed, rnd))
        params = _files_params(scene, paths, tmp_path, cam, OUTPUT=str(tmp_path / f"o{i}.vrt"))
        params["REPORT_JSON"] = str(tmp_path / f"o{i}.json")

        def run(params=params):
            try:
                processing.run("rpcortho:generaterpcvrt", params)
            except QgsProcessingException as exc:
                # processing.run turns any exception into one, with the traceback in its text
                assert "Traceback" not in str(exc), str(exc)
                raise fuzz.ProcessingError(str(exc)) from None

        fuzz.run_case("generaterpcvrt camera (processing.run)", run)
    assert sum(fuzz.COUNTS["generaterpcvrt camera (processing.run)"].values()) == 60


def _dem_without_crs(src: str, dst: str) -> str:
    ds = gdal.Translate(dst, src)
    ds.SetProjection("")
    ds = None
    assert gdal.Open(dst).GetSpatialRef() is None
    return dst


def test_points_file_with_a_dem_without_crs(provider_loaded, scene_files, tmp_path):
    """2030606: AttributeError: 'NoneType' object has no attribute 'SetAxisMappingStrategy'."""
    scene, paths = scene_files
    dem = _dem_without_crs(paths["dem"], str(tmp_path / "dem_nocrs.tif"))
    params = _files_params(scene, paths, tmp_path, paths["camera"], GCPS=paths["gcps_points"], DEM=dem)
    _raises("rpcortho:generaterpcvrt", params, "The DEM has no CRS")
    assert not os.path.exists(tmp_path / "out.vrt")


def test_huge_regularization_writes_nothing(provider_loaded, scene_files, tmp_path):
    """2030606: λ = 1e300 wrote a VRT whose RPC misses the camera by ≈ 10⁴ px (and left it
    behind when a later step failed)."""
    scene, paths = scene_files
    out = str(tmp_path / "reg.vrt")
    msg = _raises(
        "rpcortho:generaterpcvrt",
        {"PROJECT": paths["project"], "OUTPUT": out, "REGULARIZATION": 1e300},
        "misses the rigorous model",
    )
    assert "1e+300" in msg
    assert not os.path.exists(out)
    assert [n for n in os.listdir(tmp_path) if n.startswith("reg")] == []


def _ortho_params(sc, out, **kw):
    p = {"INPUT": sc["src"], "DEM": sc["dem"], "TARGET_CRS": "EPSG:23700", "OUTPUT": out}
    p.update(kw)
    return p


def test_explicit_threshold_beyond_the_bound_is_an_error(provider_loaded, ortho_scene, tmp_path):
    """2030606: ERROR_THRESHOLD=0.5 reported a deviation of several px and succeeded."""
    import processing
    from qgis.core import QgsProcessingFeedback

    out = str(tmp_path / "et.tif")
    msg = _raises(
        "rpcortho:orthorectify", _ortho_params(ortho_scene, out, ERROR_THRESHOLD=0.5), "ACCEPT_DEVIATION"
    )
    assert "deviates from the exact transform by more than 0.05 px" in msg
    assert not os.path.exists(out)

    class Errors(QgsProcessingFeedback):
        def __init__(self):
            super().__init__()
            self.errors = []

        def reportError(self, error, fatalError=False):  # noqa: N802 - Qt's name
            self.errors.append(error)

    fb = Errors()
    res = processing.run(
        "rpcortho:orthorectify",
        _ortho_params(ortho_scene, out, ERROR_THRESHOLD=0.5, ACCEPT_DEVIATION=True),
        feedback=fb,
    )
    assert os.path.exists(out) and res["MAX_DEVIATION_PX"] > 0.05
    assert any("ACCEPT_DEVIATION" in e for e in fb.errors), fb.errors


def test_extent_that_misses_the_image(provider_loaded, ortho_scene, tmp_path):
    """2030606: AttributeError: 'NoneType' object has no attribute 'TransformPoints' (_grid_deviation)."""
    x, y = ortho_scene["centre"]
    far = f"{x + 50_000:.1f},{x + 50_500:.1f},{y + 50_000:.1f},{y + 50_400:.1f} [EPSG:23700]"
    out = str(tmp_path / "far.tif")
    _raises(
        "rpcortho:orthorectify",
        _ortho_params(ortho_scene, out, EXTENT=far),
        "does not overlap the image's footprint",
    )
    assert not os.path.exists(out)
    # an extent over part of the image still works
    near = f"{x - 100:.1f},{x + 100:.1f},{y - 80:.1f},{y + 80:.1f} [EPSG:23700]"
    import processing

    processing.run("rpcortho:orthorectify", _ortho_params(ortho_scene, out, EXTENT=near))
    ds = gdal.Open(out)
    gt = ds.GetGeoTransform()
    assert abs(gt[0] - (x - 100)) < 1.0 and ds.RasterXSize * gt[1] == pytest.approx(200, abs=1.0)


def _provider_case(kind: str, alg: str, params: dict) -> None:
    """One processing.run case: success, or a QgsProcessingException without a traceback."""
    import processing
    from qgis.core import QgsProcessingException

    def run():
        try:
            processing.run(alg, params)
        except QgsProcessingException as exc:
            # processing.run turns any exception into one, with the traceback in its text
            assert "Traceback" not in str(exc), str(exc)
            raise fuzz.ProcessingError(str(exc)) from None

    fuzz.run_case(kind, run)


def _any(rnd, valid, bad):
    return rnd.choice(valid) if rnd.random() < 0.85 else rnd.choice(bad)


ORTHO_RUN_CASES = 30
GENERATE_RUN_CASES = 30


def test_orthorectify_parameter_fuzz(provider_loaded, ortho_scene, tmp_path):
    """processing.run with random parameter values (valid, out of range, of the wrong kind)."""
    x, y = ortho_scene["centre"]
    nan, inf = float("nan"), float("inf")
    rnd = random.Random(20)
    kind = "orthorectify parameters (processing.run)"
    for i in range(ORTHO_RUN_CASES):
        p = {
            "INPUT": ortho_scene["src"],
            "DEM": _any(rnd, [ortho_scene["dem"]], [ortho_scene["src"], str(tmp_path / "none.tif"), ""]),
            "TARGET_CRS": _any(rnd, ["EPSG:23700"], ["EPSG:4326", "EPSG:99999", "", "nonsense"]),
            "RESOLUTION": _any(rnd, [0, 2.0, 4.0], [-1, 1e-6, 1e9, nan, inf, "abc"]),
            "RESAMPLING": _any(rnd, [0, 1, 2], [-1, 7, 99, "cubic"]),
            "HEIGHT_MODE": _any(rnd, [0, 1], [2, 3, -1]),
            "EXTENT": _any(
                rnd,
                [None, f"{x - 150},{x + 150},{y - 100},{y + 100} [EPSG:23700]"],
                [
                    f"{x + 9e4},{x + 9e4 + 10},{y},{y + 10} [EPSG:23700]",
                    "1,2,3",
                    "a,b,c,d",
                    f"{x},{x},{y},{y}",
                ],
            ),
            "NODATA": _any(rnd, [None, 0, 255], [nan, -1e300]),
            "DEM_MISSING_HEIGHT": _any(rnd, [None, 150.0], [nan, inf, -1e9]),
            "ERROR_THRESHOLD": _any(rnd, [-1, 0.01], [0.5, 5, -2, nan]),
            "ACCEPT_DEVIATION": rnd.random() < 0.3,
            "THREADS": _any(rnd, [0, 1], [-3, 10**6]),
            "WARP_MEMORY": _any(rnd, [64], [0, 10**7]),
            "ALPHA": rnd.random() < 0.3,
            "COG": rnd.random() < 0.2,
            "OUTPUT": str(tmp_path / f"o{i}.tif"),
        }
        _provider_case(kind, "rpcortho:orthorectify", {k: v for k, v in p.items() if v is not None})
    assert sum(fuzz.COUNTS[kind].values()) == ORTHO_RUN_CASES


def test_generate_rpc_parameter_fuzz(provider_loaded, scene_files, tmp_path):
    scene, paths = scene_files
    nan, inf = float("nan"), float("inf")
    rnd = random.Random(21)
    kind = "generaterpcvrt parameters (processing.run)"
    for i in range(GENERATE_RUN_CASES):
        p = {
            "PROJECT": paths["project"],
            "METHOD": _any(rnd, [0, 1, 2], [3, -1]),
            "ORDER": _any(rnd, [0, 1, 2], [3, -1, 2.5]),
            "FORMAT": _any(rnd, [0, 3], [4, -1]),
            "HEIGHT_MIN": _any(rnd, [None, 100.0], [nan, inf, 1e9, 400.0]),
            "HEIGHT_MAX": _any(rnd, [None, 350.0], [nan, -inf, -1e9, 90.0]),
            "REGULARIZATION": _any(rnd, [None, 1e-6], [1e300, -1, nan, inf]),
            "USE_DISTORTION": rnd.random() < 0.7,
            "DEM": _any(rnd, [None, paths["dem"]], [paths["scan"], str(tmp_path / "none.tif")]),
            "OUTPUT": str(tmp_path / f"g{i}.vrt"),
            "REPORT_JSON": str(tmp_path / f"g{i}.json"),
            "REPORT_HTML": str(tmp_path / f"g{i}.html"),
        }
        _provider_case(kind, "rpcortho:generaterpcvrt", {k: v for k, v in p.items() if v is not None})
    assert sum(fuzz.COUNTS[kind].values()) == GENERATE_RUN_CASES
