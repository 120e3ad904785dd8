"""core.files.paths: outputs against inputs and each other by real file identity."""

from __future__ import annotations

import os
import stat

import numpy as np
import pytest
from osgeo import gdal

from core.errors import InputError
from core.files import paths


def _tif(path: str) -> str:
    ds = gdal.GetDriverByName("GTiff").Create(path, 8, 8, 1, gdal.GDT_Byte)
    ds.GetRasterBand(1).WriteArray(np.full((8, 8), 7, np.uint8))
    ds = None
    return path


@pytest.fixture
def data(tmp_path):
    d = tmp_path / "data" / "photos"
    d.mkdir(parents=True)
    dem = _tif(str(d / "dem.tif"))
    scan = _tif(str(d / "scan.tif"))
    link = tmp_path / "linked"
    os.symlink(str(tmp_path / "data"), str(link))
    return {"tmp": tmp_path, "dir": d, "dem": dem, "scan": scan, "link": str(link)}


def _refused(outputs, inputs, pattern, rasters=()):
    with pytest.raises(InputError) as e:
        paths.check_outputs(outputs, inputs, rasters)
    assert pattern in str(e.value), str(e.value)
    return str(e.value)


def test_spellings_of_one_file_are_the_same_file(data, monkeypatch):
    dem = data["dem"]
    monkeypatch.chdir(data["dir"])
    spellings = [
        "/" + dem,  # //data/photos/dem.tif
        os.path.join(data["dir"], "..", "photos", "dem.tif"),
        os.path.join(data["link"], "photos", "dem.tif"),  # through a symlinked folder
        "dem.tif",  # relative
        "./../photos/./dem.tif",
    ]
    for s in spellings:
        assert paths.same_file(s, dem), s
        msg = _refused([("OUTPUT", s)], [("DEM", dem)], "is the same file as the DEM input")
        assert s in msg
    hard = str(data["tmp"] / "hard.tif")
    os.link(dem, hard)
    _refused([("OUTPUT", hard)], [("DEM", dem)], "same file as the DEM input")
    sym = str(data["tmp"] / "sym.tif")
    os.symlink(dem, sym)
    _refused([("OUTPUT", sym)], [("DEM", dem)], "same file as the DEM input")
    # another file is not the same file, an existing writable one may be replaced
    assert not paths.same_file(data["scan"], dem)
    paths.check_outputs([("OUTPUT", data["scan"])], [("DEM", dem)])
    paths.check_outputs([("OUTPUT", str(data["dir"] / "new.tif"))], [("DEM", dem)])


def test_new_outputs_against_each_other(data):
    a = str(data["dir"] / "out.tif")
    via_link = os.path.join(data["link"], "photos", "out.tif")
    _refused([("OUTPUT", a), ("REPORT_HTML", via_link)], [], "REPORT_HTML and OUTPUT are the same file")
    # one file on a case-insensitive filesystem: refused everywhere
    _refused([("OUTPUT", a), ("REPORT_JSON", str(data["dir"] / "OUT.TIF"))], [], "are the same file")
    paths.check_outputs([("OUTPUT", a), ("REPORT_JSON", str(data["dir"] / "out.json"))], [])
    assert not os.path.exists(a)


def test_vrt_source_files_are_inputs(data, tmp_path):
    vrt = str(data["dir"] / "scan.vrt")
    gdal.Translate(vrt, data["scan"], format="VRT")
    listed = paths.raster_files(vrt)
    assert any(paths.same_file(f, data["scan"]) for f in listed), listed
    _refused(
        [("OUTPUT", os.path.join(data["link"], "photos", "scan.tif"))],
        [("INPUT", vrt)],
        "same file as the INPUT (scan.tif, read for it) input",
        rasters=["INPUT"],
    )
    # not declared a raster: only the VRT itself counts
    paths.check_outputs([("OUTPUT", data["scan"])], [("INPUT", vrt)])
    assert paths.raster_files(str(tmp_path / "missing.tif")) == [str(tmp_path / "missing.tif")]


def test_input_files_expands_the_rasters_once_for_many_checks(data, tmp_path):
    """core.files.input_files (batch's plan_outputs expands every photo once for all rows):
    a raster input stands for the files GDAL reads for it, other inputs as given, empty
    paths skipped; check_outputs on the expanded list refuses what it refuses unexpanded."""
    vrt = str(data["dir"] / "scan.vrt")
    gdal.Translate(vrt, data["scan"], format="VRT")
    table = str(tmp_path / "table.csv")
    got = paths.input_files([("INPUT", vrt), ("TABLE", table), ("DEM", "")], rasters=["INPUT"])
    assert got[0] == ("INPUT", vrt)
    assert ("TABLE", table) in got and all(label != "DEM" for label, _ in got)
    read_for = [(label, f) for label, f in got if label.startswith("INPUT (")]
    assert [label for label, _ in read_for] == ["INPUT (scan.tif, read for it)"], got
    assert paths.same_file(read_for[0][1], data["scan"])
    _refused(
        [("OUTPUT", os.path.join(data["link"], "photos", "scan.tif"))],
        got,
        "same file as the INPUT (scan.tif, read for it) input",
    )


def test_read_only_output_and_folder_are_refused(data):
    ro = _tif(str(data["dir"] / "old_ortho.tif"))
    os.chmod(ro, stat.S_IRUSR | stat.S_IRGRP)
    before = open(ro, "rb").read()
    _refused([("OUTPUT", ro)], [], "exists and is read-only")
    _refused([("OUTPUT", str(data["dir"]))], [], "is a folder")
    assert open(ro, "rb").read() == before


def test_output_in_a_missing_folder_or_under_a_file_is_refused(data):
    """Checked before anything is written (regression: Refine RPC wrote the VRT and the JSON
    report, then failed on an HTML report under a file and left both at their final paths)."""
    ok = str(data["dir"] / "refined.vrt")
    under_file = os.path.join(data["scan"], "report.html")
    _refused([("OUTPUT", ok), ("REPORT_HTML", under_file)], [], "is a file, not a folder")
    _refused([("REPORT_JSON", str(data["dir"] / "no such" / "r.json"))], [], "does not exist")
    paths.check_outputs([("OUTPUT", ok), ("REPORT_HTML", "relative.html")], [])  # the working folder


def test_own_output_marker_and_backup(data):
    project = str(data["dir"] / "scan.rpcortho.json")
    other = str(data["dir"] / "other.rpcortho.json")
    for p in (project, other):
        with open(p, "w") as f:
            f.write("{}")
    vrt = str(data["dir"] / "scan.vrt")
    ds = gdal.Translate(vrt, data["scan"], format="VRT")
    ds.SetMetadataItem(paths.PROJECT_KEY, paths.project_marker(vrt, project))
    ds = None
    assert paths.project_marker(vrt, project) == "scan.rpcortho.json"
    assert paths.is_own_output(vrt, project)
    assert paths.is_own_output(os.path.join(data["link"], "photos", "scan.vrt"), project)
    assert not paths.is_own_output(vrt, other)
    assert not paths.is_own_output(data["scan"], project)  # no marker: not ours
    assert not paths.is_own_output(vrt, None)

    before = open(vrt, "rb").read()
    bak = paths.keep_backup(vrt)
    assert bak == vrt + ".bak" and open(bak, "rb").read() == before
    # the writer replaces by renaming: the .bak keeps the previous content
    tmp = vrt + ".new"
    with open(tmp, "w") as f:
        f.write("new")
    os.replace(tmp, vrt)
    assert open(bak, "rb").read() == before
    assert paths.keep_backup(str(data["dir"] / "none.vrt")) is None
    # twice in a row on an unchanged file (a cancelled run in between): the .bak is already a hard
    # link to it, rename() of another link onto it does nothing — no temporary link may stay behind
    listing = sorted(os.listdir(os.path.dirname(vrt)))
    assert paths.keep_backup(vrt) == bak and paths.keep_backup(vrt) == bak
    assert sorted(os.listdir(os.path.dirname(vrt))) == listing
    assert open(bak, "rb").read() == open(vrt, "rb").read()
    # the .bak is an output: never an input's file
    os.rename(data["dem"], vrt + ".bak")
    with pytest.raises(InputError, match="backup .*scan.vrt.bak is the same file as the DEM input"):
        paths.keep_backup(vrt, [("DEM", vrt + ".bak")], rasters=["DEM"])
