"""FRAME and REFRACTION of Generate RPC VRT and Solve orientation: the project's setting unless
the user chooses, and the choice reaches the solution (frame, flat-frame cost, refraction) and the
written RPCs; the project file itself is never changed by it."""

from __future__ import annotations

import hashlib
import json

import pytest
from osgeo import gdal


@pytest.fixture(scope="module")
def scene_files(write_scene_project, tmp_path_factory):
    return write_scene_project(str(tmp_path_factory.mktemp("geometry_scene")), pixel_size_um=200.0)


def _sha(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def _solve(paths, tmp_path, name, **choices):
    import processing

    out = str(tmp_path / f"{name}.json")
    processing.run(
        "rpcortho:solveorientation",
        dict(
            {"PROJECT": paths["project"], "REPORT_JSON": out, "REPORT_HTML": str(tmp_path / f"{name}.html")},
            **choices,
        ),
    )
    with open(out, encoding="utf-8") as f:
        return json.load(f)


def test_frame_and_refraction_follow_the_project_unless_chosen(provider_loaded, scene_files, tmp_path):
    scene, paths = scene_files
    with open(paths["project"], encoding="utf-8") as f:
        settings = json.load(f)["settings"]
    before = _sha(paths["project"])

    same = _solve(paths, tmp_path, "same")
    assert same["geometry"]["frame"] == settings["frame"]
    assert same["geometry"]["refraction"]["applied"] is settings["refraction"]

    enu = _solve(paths, tmp_path, "enu", FRAME=1, REFRACTION=2)
    assert enu["geometry"]["frame"] == "enu" and not enu["geometry"]["flat_frame_cost"]
    assert enu["geometry"]["refraction"]["applied"] is False
    assert enu["exterior"]["frame_origin"]["lat_deg"] == pytest.approx(47.0, abs=3.0)

    flat = _solve(paths, tmp_path, "flat", FRAME=2, REFRACTION=1)
    assert flat["geometry"]["frame"] == "projected"
    cost = flat["geometry"]["flat_frame_cost"]
    assert cost and cost["max_m"] > 0.0 and cost["max_gsd"] > 0.0
    refr = flat["geometry"]["refraction"]
    assert refr["applied"] is True and refr["k_urad"] > 0.0
    # the same GCPs, another frame: the camera centres agree in the object CRS within a few dm,
    # but not to the mm (the frames really differ)
    a, b = enu["exterior"]["centre_in_object_crs"], flat["exterior"]["centre_in_object_crs"]
    d = max(abs(a[k] - b[k]) for k in ("x_m", "y_m", "z_m"))
    assert 1e-4 < d < 5.0, d
    assert _sha(paths["project"]) == before


def test_generate_rpc_vrt_frame_choice_changes_the_rpcs(provider_loaded, scene_files, tmp_path):
    import processing

    scene, paths = scene_files
    rpcs = {}
    for frame in (1, 2):
        out = str(tmp_path / f"f{frame}.vrt")
        processing.run(
            "rpcortho:generaterpcvrt",
            {
                "PROJECT": paths["project"],
                "OUTPUT": out,
                "FRAME": frame,
                "REPORT_JSON": str(tmp_path / f"f{frame}.json"),
            },
        )
        rpcs[frame] = gdal.Open(out).GetMetadata("RPC")
        with open(str(tmp_path / f"f{frame}.json"), encoding="utf-8") as f:
            assert json.load(f)["geometry"]["frame"] == ("enu" if frame == 1 else "projected")
    assert rpcs[1]["LINE_NUM_COEFF"] != rpcs[2]["LINE_NUM_COEFF"]


def test_ellipsoidal_mode_without_geoid_grid_writes_native_ellipsoidal_heights(
    provider_loaded, scene_files, tmp_path
):
    """settings.geoid_grid null in ellipsoidal mode means the GCP heights are ellipsoidal as given
    (project-format.md): the VRT records ellipsoidal heights, nothing converted (it failed after
    the whole fit with 'Ellipsoidal height mode needs the geoid grid …')."""
    import processing

    from core.rpc import io as rpc_io

    scene, paths = scene_files
    with open(paths["project"], encoding="utf-8") as f:
        doc = json.load(f)
    doc["settings"].update(height_mode="ellipsoidal", geoid_grid=None)
    project = tmp_path / "ell.rpcortho.json"
    doc["image"]["path"] = paths["scan"]
    project.write_text(json.dumps(doc), encoding="utf-8")
    out = str(tmp_path / "ell.vrt")
    processing.run("rpcortho:generaterpcvrt", {"PROJECT": str(project), "OUTPUT": out})
    mode = rpc_io.read_height_mode(out)
    assert mode.mode == "ellipsoidal" and mode.native and not mode.geoid_grid
