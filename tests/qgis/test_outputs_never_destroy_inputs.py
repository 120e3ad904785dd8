"""Every algorithm checks every output against every input and the other outputs by real file identity
(core.files.paths) before it writes anything: through processing.run, each case that replaced a user's file on
2030606 is now a clear QgsProcessingException and the file is byte-identical afterwards."""

from __future__ import annotations

import hashlib
import os
import shutil
import stat

import pytest
from osgeo import gdal

from core.files.paths import PROJECT_KEY
from core.pushbroom.metadata import write_pushbroom
from tests.core.test_ortho import make_scene
from tests.synthetic import frame_scene as sc
from tests.synthetic.pushbroom_scene import synthetic_liss3_document

gdal.UseExceptions()


def _digest(folder: str) -> dict:
    """{file name: sha256} of every file in ``folder`` (recursively)."""
    out = {}
    for root, _dirs, files in os.walk(folder):
        for f in files:
            p = os.path.join(root, f)
            with open(p, "rb") as fh:
                out[os.path.relpath(p, folder)] = hashlib.sha256(fh.read()).hexdigest()
    return out


def _refused(alg: str, params: dict, pattern: str, folder: str) -> str:
    import processing
    from qgis.core import QgsProcessingContext, QgsProcessingException

    before = _digest(folder)
    with pytest.raises(QgsProcessingException) as e:
        processing.run(alg, params, context=QgsProcessingContext())
    msg = str(e.value)
    assert pattern in msg, msg
    assert "Traceback" not in msg
    assert _digest(folder) == before, "a file was changed, added or removed"
    return msg


# ------------------------------------------------------------------------- orthorectify
@pytest.fixture(scope="module")
def ortho_scene(tmp_path_factory):
    """make_scene's raster with RPC tags (scan.tif) wrapped in a VRT marked for a project file."""
    s = make_scene(str(tmp_path_factory.mktemp("never_ortho")))
    folder = s["folder"]
    s["project"] = os.path.join(folder, "scan.rpcortho.json")
    with open(s["project"], "w", encoding="utf-8") as f:
        f.write('{"format": "rpcortho-project"}\n')
    s["vrt"] = os.path.join(folder, "scan.vrt")
    ds = gdal.Translate(s["vrt"], s["src"], format="VRT")
    ds.SetMetadata(gdal.Open(s["src"]).GetMetadata("RPC"), "RPC")
    ds.SetMetadataItem(PROJECT_KEY, "scan.rpcortho.json")
    ds = None
    s["link"] = os.path.join(str(tmp_path_factory.mktemp("never_links")), "linked")
    os.symlink(folder, s["link"])
    return s


def _ortho(s, out, **kw):
    p = {"INPUT": s["vrt"], "DEM": s["dem"], "TARGET_CRS": "EPSG:23700", "OUTPUT": out}
    p.update(kw)
    return p


def test_orthorectify_output_is_the_scan_the_vrt_wraps(provider_loaded, ortho_scene):
    s = ortho_scene
    _refused("rpcortho:orthorectify", _ortho(s, s["src"]), "same file as the INPUT", s["folder"])


def test_orthorectify_output_is_the_project_file(provider_loaded, ortho_scene, tmp_path):
    s = ortho_scene
    _refused("rpcortho:orthorectify", _ortho(s, s["project"]), "same file as the project input", s["folder"])
    # a project that no input names (a VRT without the marker) is refused by its name
    other = str(tmp_path / "other.rpcortho.json")
    with open(other, "w", encoding="utf-8") as f:
        f.write("{}\n")
    _refused("rpcortho:orthorectify", _ortho(s, other), "is an orientation project", str(tmp_path))


@pytest.mark.parametrize("spelling", ["double slash", "symlinked folder"])
def test_orthorectify_other_spellings_of_the_dem(provider_loaded, ortho_scene, spelling):
    s = ortho_scene
    name = os.path.basename(s["dem"])
    out = {
        "double slash": "/" + s["dem"],
        "symlinked folder": os.path.join(s["link"], name),
    }[spelling]
    _refused("rpcortho:orthorectify", _ortho(s, out), "same file as the DEM input", s["folder"])


def test_orthorectify_read_only_output_is_not_replaced(provider_loaded, ortho_scene, tmp_path):
    s = ortho_scene
    out = str(tmp_path / "old_ortho.tif")
    with open(out, "wb") as f:
        f.write(b"an earlier orthophoto")
    os.chmod(out, stat.S_IRUSR | stat.S_IRGRP)
    _refused("rpcortho:orthorectify", _ortho(s, out), "exists and is read-only", str(tmp_path))


# ------------------------------------------------------------------------- generate RPC VRT
@pytest.fixture(scope="module")
def rpc_scene(write_scene_project, tmp_path_factory):
    return write_scene_project(str(tmp_path_factory.mktemp("never_rpc")), pixel_size_um=200.0)


def _gen(paths, **kw):
    p = {"PROJECT": paths["project"]}
    p.update(kw)
    return p


def test_generate_reports_never_replace_inputs(provider_loaded, rpc_scene, tmp_path):
    _, paths = rpc_scene
    folder = os.path.dirname(paths["scan"])
    out = str(tmp_path / "r.vrt")
    for key, victim, label in (
        ("REPORT_HTML", paths["scan"], "scan"),
        ("REPORT_JSON", paths["project"], "PROJECT"),
        ("REPORT_JSON", paths["dem"], "DEM"),
    ):
        _refused(
            "rpcortho:generaterpcvrt",
            _gen(paths, OUTPUT=out, DEM=paths["dem"], **{key: victim}),
            f"{key} {victim} is the same file as the {label} input",
            folder,
        )
    assert not os.path.exists(out)


def test_generate_geotiff_onto_its_own_dem_with_overwrite(provider_loaded, rpc_scene):
    _, paths = rpc_scene
    folder = os.path.dirname(paths["scan"])
    _refused(
        "rpcortho:generaterpcvrt",
        _gen(paths, FORMAT=3, DEM=paths["dem"], OUTPUT=paths["dem"], OVERWRITE=True),
        "same file as the DEM input",
        folder,
    )


def test_generate_report_equal_to_the_output(provider_loaded, rpc_scene, tmp_path):
    _, paths = rpc_scene
    out = str(tmp_path / "r.vrt")
    _refused(
        "rpcortho:generaterpcvrt",
        _gen(paths, OUTPUT=out, REPORT_HTML=out),
        "REPORT_HTML and OUTPUT are the same file",
        str(tmp_path),
    )


def test_generate_read_only_report_is_not_replaced(provider_loaded, rpc_scene, tmp_path):
    _, paths = rpc_scene
    rep = str(tmp_path / "r.json")
    with open(rep, "w", encoding="utf-8") as f:
        f.write("{}\n")
    os.chmod(rep, stat.S_IRUSR)
    _refused(
        "rpcortho:generaterpcvrt",
        _gen(paths, OUTPUT=str(tmp_path / "r.vrt"), REPORT_JSON=rep),
        "exists and is read-only",
        str(tmp_path),
    )


def test_default_outputs_stay_beside_the_project(provider_loaded, rpc_scene, tmp_path):
    """A project whose image.path is "../victim/scan.tif": the default VRT and reports go beside the
    project file, nothing is written into (or replaced in) the scan's folder."""
    import processing

    scene, paths = rpc_scene
    victim = tmp_path / "victim"
    site = tmp_path / "site"
    victim.mkdir()
    site.mkdir()
    scan = str(victim / "scan.tif")
    shutil.copy(paths["scan"], scan)
    with open(str(victim / "scan_report.html"), "w", encoding="utf-8") as f:
        f.write("<p>someone's own report</p>")
    project = str(site / "site.rpcortho.json")
    sc.write_project(scene, {"scan": scan}, project)
    with open(project, encoding="utf-8") as f:
        assert '"../victim/scan.tif"' in f.read()
    before = _digest(str(victim))
    res = processing.run("rpcortho:generaterpcvrt", {"PROJECT": project})
    assert _digest(str(victim)) == before
    assert res["OUTPUT"] == str(site / "scan.vrt") and gdal.Open(res["OUTPUT"]).GetMetadata("RPC")
    assert res["REPORT_HTML"] == str(site / "scan_report.html") and os.path.exists(res["REPORT_HTML"])
    assert res["REPORT_JSON"] == str(site / "scan_report.json") and os.path.exists(res["REPORT_JSON"])
    # the VRT finds the scan in the other folder and names its project
    ds = gdal.Open(res["OUTPUT"])
    assert any(os.path.samefile(f, scan) for f in ds.GetFileList()[1:])
    assert ds.GetMetadataItem(PROJECT_KEY) == "site.rpcortho.json"


# ------------------------------------------------------------------------- push-broom
def test_pushbroom_reports_never_replace_the_metadata_or_the_scene(provider_loaded, tmp_path):
    doc = synthetic_liss3_document()
    meta = str(tmp_path / "liss3.json")
    write_pushbroom(doc, meta)
    raster = str(tmp_path / "liss3.tif")
    w, h = doc["image"]["samples"], doc["image"]["lines"]
    gdal.GetDriverByName("GTiff").Create(raster, w, h, 1, gdal.GDT_Byte, ["SPARSE_OK=TRUE"]).FlushCache()
    base = {"METADATA": meta, "RASTER": raster, "FORMAT": 0, "OUTPUT": str(tmp_path / "o.vrt")}
    _refused(
        "rpcortho:pushbroomrpc",
        dict(base, REPORT_JSON=meta),
        "REPORT_JSON " + meta + " is the same file as the METADATA input",
        str(tmp_path),
    )
    _refused(
        "rpcortho:pushbroomrpc",
        dict(base, REPORT_HTML=os.path.join(str(tmp_path), ".", "liss3.tif")),
        "same file as the RASTER input",
        str(tmp_path),
    )


def test_solve_orientation_reports_never_replace_the_project_or_scan(provider_loaded, rpc_scene):
    _, paths = rpc_scene
    folder = os.path.dirname(paths["scan"])
    p = {"PROJECT": paths["project"]}
    _refused(
        "rpcortho:solveorientation", dict(p, REPORT_JSON=paths["project"]), "same file as the PROJECT", folder
    )
    _refused("rpcortho:solveorientation", dict(p, REPORT_HTML=paths["scan"]), "same file as the scan", folder)


def test_generate_from_files_reports_never_replace_the_camera_or_gcps(provider_loaded, rpc_scene, tmp_path):
    scene, paths = rpc_scene
    folder = os.path.dirname(paths["scan"])
    p = {
        "RAW": paths["scan"],
        "CAMERA": paths["camera"],
        "FIDUCIALS": paths["fiducials_csv"],
        "GCPS": paths["gcps_csv"],
        "GCP_CRS": scene.crs,
        "OUTPUT": str(tmp_path / "r.vrt"),
    }
    _refused(
        "rpcortho:generaterpcvrt", dict(p, REPORT_JSON=paths["camera"]), "same file as the CAMERA", folder
    )
    _refused(
        "rpcortho:generaterpcvrt", dict(p, REPORT_HTML=paths["gcps_csv"]), "same file as the GCPS", folder
    )
