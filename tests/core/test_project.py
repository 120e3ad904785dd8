"""The project file: round trip, atomic save with .bak, validation naming the field,
failed loads/saves that leave the file untouched, Georeferencer .points and CSV."""

from __future__ import annotations

import json
import os
import shutil

import pyproj
import pytest

from core import OrientationError
from core.errors import ProjectFileError
from core.files import tempfiles
from core.project import document as pj
from core.project.document import (
    CameraCalibration,
    ControlPoint,
    DistortionTable,
    FiducialMeasurement,
    ImageInfo,
    Project,
    Settings,
)


def make_project(folder) -> Project:
    image = os.path.join(str(folder), "scans", "photo_0412.tif")
    return Project(
        image=ImageInfo(path=image, width_px=17698, height_px=16880),
        camera=CameraCalibration(
            name="RC10 15/4 UAG #4031",
            focal_mm=152.817,
            principal_point_mm=(0.004, -0.011),
            symmetry_point_mm=(0.002, -0.009),
            fiducials_mm={
                "1": (-105.998, -106.004),
                "2": (106.003, 105.999),
                "3": (-106.001, 106.002),
                "4": (105.997, -106.0),
            },
            distortion=DistortionTable(
                r_mm=[0.0, 10.0, 20.0, 40.0, 80.0, 120.0, 148.0],
                delta_r_um=[0.0, 0.7, 1.1, 1.6, -0.4, -2.1, 0.3],
                sign=-1,
                with_k0=False,
                with_r7=True,
            ),
        ),
        object_crs="EPSG:23700",
        interior_model="projective",
        fiducials=[
            FiducialMeasurement("1", 512.25, 16371.5),
            FiducialMeasurement("2", 17190.125, 509.75),
            FiducialMeasurement("3", 505.0, 503.375, enabled=False),
            FiducialMeasurement("4", 17185.5, 16377.0),
        ],
        gcps=[
            ControlPoint("G1", 1200.5, 2300.25, 650123.41, 240987.12, 131.4),
            ControlPoint("G2", 15000.0, 1800.75, 655321.0, 241500.5, None, z_source="dem:dtm_eov.tif"),
            ControlPoint("chk", 9000.1, 9000.2, 19.0412345, 47.498765, 210.0, crs="EPSG:4326", check=True),
            ControlPoint(
                "G4", 3000.0, 15000.0, 650500.0, 236000.0, 98.25, enabled=False, z_source="gcp file"
            ),
        ],
        settings=Settings(
            frame="enu",
            height_mode="ellipsoidal",
            geoid_grid="egm96_15.gtx",
            use_distortion=False,
            blunder_threshold=2.5,
            max_iterations=30,
            rpc_order=2,
            height_range_m=(80.0, 320.5),
            height_margin_m=25.0,
            dem=os.path.join(str(folder), "dem", "dtm.tif"),
        ),
        extensions={"ui": {"last_tab": 2, "zoom": [1.5, None]}},
    )


def snapshot(path):
    with open(path, "rb") as f:
        data = f.read()
    return data, os.stat(path).st_mtime_ns


def leftovers(folder):
    return sorted(n for n in os.listdir(folder) if n.endswith(".tmp"))


# ---------------------------------------------------------------- round trip


def test_round_trip_is_exact_and_paths_are_relative(tmp_path):
    proj = make_project(tmp_path)
    path = tmp_path / "work" / "photo_0412.rpcortho.json"
    path.parent.mkdir()
    pj.save(proj, str(path))
    back = pj.load(str(path))
    assert back == proj
    doc = json.loads(path.read_text(encoding="utf-8"))
    assert doc["format"] == "rpc_ortho.project" and doc["version"] == 1
    assert doc["image"]["path"] == "../scans/photo_0412.tif"
    assert doc["settings"]["dem"] == "../dem/dtm.tif"
    assert doc["gcps"][1]["z"] is None
    # readable and diff-friendly: one line per GCP and per fiducial measurement
    lines = path.read_text(encoding="utf-8").splitlines()
    for g in proj.gcps:
        assert sum(f'"id": "{g.id}"' in ln and '"x": ' in ln for ln in lines) == 1
    assert sum('"col": ' in ln for ln in lines) == len(proj.gcps) + len(proj.fiducials)
    # saving what was loaded writes the same bytes
    first = path.read_bytes()
    pj.save(back, str(path))
    assert path.read_bytes() == first


def test_moving_the_folder_tree_keeps_the_image_found(tmp_path):
    proj = make_project(tmp_path / "a")
    path = tmp_path / "a" / "p.rpcortho.json"
    path.parent.mkdir()
    pj.save(proj, str(path))
    shutil.move(str(tmp_path / "a"), str(tmp_path / "b"))
    back = pj.load(str(tmp_path / "b" / "p.rpcortho.json"))
    assert back.image.path == os.path.join(str(tmp_path), "b", "scans", "photo_0412.tif")


def test_default_project_path_is_beside_the_scan():
    assert pj.default_project_path("/data/scans/photo_0412.tif") == "/data/scans/photo_0412.rpcortho.json"
    assert pj.default_project_path("/d/x.y.tiff").endswith("/d/x.y.rpcortho.json")


def test_numpy_values_are_stored_as_plain_numbers(tmp_path):
    import numpy as np

    proj = make_project(tmp_path)
    proj.gcps[0].x = np.float64(650123.5)
    proj.image.width_px = np.int64(17698)
    path = tmp_path / "p.rpcortho.json"
    pj.save(proj, str(path))
    back = pj.load(str(path))
    assert back.gcps[0].x == 650123.5 and back.image.width_px == 17698


def test_project_file_error_is_an_orientation_error():
    assert issubclass(ProjectFileError, OrientationError)


# ---------------------------------------------------------------- atomic save


def test_save_keeps_the_previous_version_as_bak(tmp_path):
    proj = make_project(tmp_path)
    path = tmp_path / "p.rpcortho.json"
    pj.save(proj, str(path))
    v1 = path.read_bytes()
    assert not (tmp_path / "p.rpcortho.json.bak").exists()
    proj.gcps[0].x += 1.0
    pj.save(proj, str(path))
    assert (tmp_path / "p.rpcortho.json.bak").read_bytes() == v1
    assert pj.load(str(path)).gcps[0].x == proj.gcps[0].x
    assert pj.load(str(path) + ".bak").gcps[0].x == proj.gcps[0].x - 1.0
    assert leftovers(tmp_path) == []


def test_failed_save_unserializable_value_leaves_files_intact(tmp_path):
    proj = make_project(tmp_path)
    path = tmp_path / "p.rpcortho.json"
    pj.save(proj, str(path))
    proj.gcps[0].x += 1.0
    pj.save(proj, str(path))
    before, before_bak = path.read_bytes(), (tmp_path / "p.rpcortho.json.bak").read_bytes()
    proj.extensions["bad"] = object()
    with pytest.raises(ProjectFileError, match="cannot be stored|unchanged"):
        pj.save(proj, str(path))
    assert path.read_bytes() == before
    assert (tmp_path / "p.rpcortho.json.bak").read_bytes() == before_bak
    assert leftovers(tmp_path) == []


def test_failed_save_invalid_value_names_the_field(tmp_path):
    proj = make_project(tmp_path)
    path = tmp_path / "p.rpcortho.json"
    pj.save(proj, str(path))
    before = path.read_bytes()
    proj.gcps[2].x = float("nan")
    with pytest.raises(ProjectFileError, match=r"gcps\[2\]\.x"):
        pj.save(proj, str(path))
    proj.gcps[2].x = 19.0
    proj.settings.frame = "utm"
    with pytest.raises(ProjectFileError, match=r"settings\.frame must be one of"):
        pj.save(proj, str(path))
    assert path.read_bytes() == before


def test_failed_rename_leaves_old_file_and_no_temp_files(tmp_path, monkeypatch):
    proj = make_project(tmp_path)
    path = tmp_path / "p.rpcortho.json"
    pj.save(proj, str(path))
    before = path.read_bytes()
    real_replace = os.replace

    def failing_replace(src, dst):
        if os.path.abspath(dst) == str(path):
            raise OSError(28, "No space left on device")
        return real_replace(src, dst)

    proj.gcps[0].x += 1.0
    pj.save(proj, str(path))  # now there is a .bak
    before, before_bak = path.read_bytes(), (tmp_path / "p.rpcortho.json.bak").read_bytes()
    monkeypatch.setattr(pj.os, "replace", failing_replace)
    proj.gcps[0].x += 5.0
    with pytest.raises(ProjectFileError, match="No space left on device.*unchanged"):
        pj.save(proj, str(path))
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert (tmp_path / "p.rpcortho.json.bak").read_bytes() == before_bak
    assert leftovers(tmp_path) == []


def test_backup_rename_failure_is_reported_after_the_save(tmp_path, monkeypatch):
    proj = make_project(tmp_path)
    path = tmp_path / "p.rpcortho.json"
    pj.save(proj, str(path))
    real_replace = os.replace

    def failing_replace(src, dst):
        if str(dst).endswith(".bak"):
            raise OSError(28, "No space left on device")
        return real_replace(src, dst)

    monkeypatch.setattr(pj.os, "replace", failing_replace)
    proj.gcps[0].x += 5.0
    with pytest.raises(
        ProjectFileError, match=r"Project saved to .*could not be kept as p\.rpcortho\.json\.bak"
    ):
        pj.save(proj, str(path))
    monkeypatch.undo()
    assert pj.load(str(path)).gcps[0].x == proj.gcps[0].x
    assert leftovers(tmp_path) == []


def test_failed_fsync_leaves_old_file(tmp_path, monkeypatch):
    proj = make_project(tmp_path)
    path = tmp_path / "p.rpcortho.json"
    pj.save(proj, str(path))
    before = path.read_bytes()

    def failing_fsync(fd):
        raise OSError(5, "Input/output error")

    monkeypatch.setattr(pj.os, "fsync", failing_fsync)
    with pytest.raises(ProjectFileError, match="Input/output error"):
        pj.save(proj, str(path))
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert leftovers(tmp_path) == []


@pytest.mark.skipif(hasattr(os, "geteuid") and os.geteuid() == 0, reason="root ignores folder permissions")
def test_read_only_folder_gives_a_clear_error(tmp_path):
    proj = make_project(tmp_path)
    folder = tmp_path / "ro"
    folder.mkdir()
    path = folder / "p.rpcortho.json"
    pj.save(proj, str(path))
    before = path.read_bytes()
    os.chmod(folder, 0o555)
    try:
        with pytest.raises(ProjectFileError, match="folder you can write to"):
            pj.save(proj, str(path))
    finally:
        os.chmod(folder, 0o755)
    assert path.read_bytes() == before


def test_permission_denied_gives_a_clear_error(tmp_path, monkeypatch):
    # what a read-only folder does for a normal user (root ignores folder permissions)
    proj = make_project(tmp_path)
    path = tmp_path / "p.rpcortho.json"
    pj.save(proj, str(path))
    before = path.read_bytes()

    def denied(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfiles.tempfile, "mkstemp", denied)
    with pytest.raises(
        ProjectFileError, match="Permission denied. The file on disk is unchanged; choose a folder"
    ):
        pj.save(proj, str(path))
    monkeypatch.undo()
    assert path.read_bytes() == before


def test_new_file_gets_normal_permissions(tmp_path):
    path = tmp_path / "p.rpcortho.json"
    pj.save(make_project(tmp_path), str(path))
    mask = os.umask(0)
    os.umask(mask)
    assert os.stat(path).st_mode & 0o777 == 0o666 & ~mask


# ---------------------------------------------------------------- failed loads


@pytest.fixture
def saved(tmp_path):
    path = tmp_path / "p.rpcortho.json"
    pj.save(make_project(tmp_path), str(path))
    return path


def rewrite(path, doc):
    path.write_text(json.dumps(doc, indent=1), encoding="utf-8")


def assert_load_fails_untouched(path, pattern):
    before = snapshot(path)
    with pytest.raises(ProjectFileError, match=pattern) as info:
        pj.load(str(path))
    assert snapshot(path) == before
    assert leftovers(path.parent) == []
    return str(info.value)


def test_corrupt_json_is_a_clear_error_and_the_file_is_untouched(saved):
    data = saved.read_bytes()
    saved.write_bytes(data[: len(data) // 2])
    msg = assert_load_fails_untouched(saved, r"corrupt: invalid JSON at line \d+, column \d+")
    assert str(saved) in msg


def test_corrupt_bytes_and_empty_file(saved):
    saved.write_bytes(b"\xff\xfe\x00garbage")
    assert_load_fails_untouched(saved, "not UTF-8")
    saved.write_bytes(b"")
    assert_load_fails_untouched(saved, "invalid JSON at line 1, column 1")


def test_corrupt_file_mentions_the_backup(saved, tmp_path):
    pj.save(make_project(tmp_path), str(saved))  # now a .bak exists
    saved.write_text("{", encoding="utf-8")
    assert_load_fails_untouched(saved, r"previously saved version is kept in p\.rpcortho\.json\.bak")


def test_future_version_says_which_version_this_plugin_reads(saved):
    doc = json.loads(saved.read_text())
    doc["version"] = 3
    doc["new_thing"] = {"a": 1}
    rewrite(saved, doc)
    msg = assert_load_fails_untouched(saved, "newer RPC Ortho")
    assert "version 3" in msg and "reads version 2" in msg


@pytest.mark.parametrize(
    "edit, pattern",
    [
        (lambda d: d.pop("camera"), r"camera is missing"),
        (lambda d: d["gcps"][1].pop("x"), r"gcps\[1\]\.x is missing"),
        (lambda d: d["gcps"][3].__setitem__("x", "650500,0"), r"gcps\[3\]\.x is not a number"),
        (lambda d: d["gcps"][0].__setitem__("z", True), r"gcps\[0\]\.z is not a number"),
        (lambda d: d["gcps"][0].__setitem__("check", "yes"), r"gcps\[0\]\.check must be true or false"),
        (lambda d: d["gcps"][0].__setitem__("z_source", "lidar"), r"gcps\[0\]\.z_source must be"),
        (lambda d: d["gcps"][1].__setitem__("id", "G1"), r"gcps\[1\]\.id 'G1' is used by two GCPs"),
        (lambda d: d["fiducials"][2].pop("row"), r"fiducials\[2\]\.row is missing"),
        (lambda d: d["fiducials"][0].__setitem__("id", "9"), r"fiducials\[0\]\.id '9' is not a fiducial"),
        (lambda d: d["image"].__setitem__("width_px", 0), r"image\.width_px must be at least 1"),
        (lambda d: d["image"].__setitem__("height_px", 12.5), r"image\.height_px is not a whole number"),
        (lambda d: d["camera"].__setitem__("focal_mm", -152.8), r"camera\.focal_mm must be greater than 0"),
        (lambda d: d["camera"]["fiducials_mm"]["2"].pop(), r"camera\.fiducials_mm\.2 must be a list of two"),
        (lambda d: d["camera"]["distortion"]["r_mm"].pop(), r"camera\.distortion has 6 r_mm values but 7"),
        (
            lambda d: d["camera"]["distortion"].__setitem__("sign", 0),
            r"camera\.distortion\.sign must be 1 or -1",
        ),
        (lambda d: d["interior"].__setitem__("model", "helmert"), r"interior\.model must be one of"),
        (lambda d: d["settings"].__setitem__("rpc_order", 4), r"settings\.rpc_order must be one of"),
        (
            lambda d: d["settings"].__setitem__("height_range_m", [300, 100]),
            r"height_range_m must be \[min, max\]",
        ),
        (lambda d: d["settings"].__setitem__("fram", "enu"), r"settings\.fram is not a field of this format"),
        (lambda d: d.__setitem__("object_crs", ""), r"object_crs must not be empty"),
        (lambda d: d.__setitem__("format", "qgis.project"), r"not an RPC Ortho project: 'format' is"),
        (lambda d: d.pop("version"), r"version is missing"),
        (lambda d: d.__setitem__("version", "1"), r"version must be a whole number"),
    ],
)
def test_invalid_field_is_named_and_the_file_is_untouched(saved, edit, pattern):
    doc = json.loads(saved.read_text())
    edit(doc)
    rewrite(saved, doc)
    assert_load_fails_untouched(saved, pattern)


def test_nan_and_huge_numbers_are_rejected(saved):
    text = saved.read_text()
    doc = json.loads(text)
    x = doc["gcps"][0]["x"]
    saved.write_text(text.replace(repr(x), "NaN", 1))
    assert_load_fails_untouched(saved, "NaN is not a number JSON allows")
    saved.write_text(text.replace(repr(x), "1e999", 1))
    assert_load_fails_untouched(saved, r"gcps\[0\]\.x must be a finite number")


def test_missing_file_is_a_project_file_error(tmp_path):
    with pytest.raises(ProjectFileError, match="does not exist"):
        pj.load(str(tmp_path / "nothing.rpcortho.json"))


def test_minimal_file_gets_the_defaults(tmp_path):
    path = tmp_path / "m.rpcortho.json"
    path.write_text(
        json.dumps(
            {
                "format": "rpc_ortho.project",
                "version": 1,
                "image": {"path": "scan.tif", "width_px": 100, "height_px": 80},
                "camera": {"focal_mm": 152.0},
                "object_crs": "EPSG:32633",
            }
        )
    )
    p = pj.load(str(path))
    assert p.image.path == str(tmp_path / "scan.tif")
    # a file without the frame / refraction keys was written before the rigorous defaults:
    # it keeps the flat projected frame without refraction; everything else is the default
    assert p.settings == Settings(frame="projected", refraction=False)
    assert p.interior_model == "affine" and p.gcps == [] and p.fiducials == []
    assert p.camera.principal_point_mm == (0.0, 0.0) and p.camera.distortion is None


def test_new_projects_are_rigorous_and_saved_files_keep_their_frame(tmp_path):
    assert Settings().frame == "enu" and Settings().refraction is True
    base = {
        "format": "rpc_ortho.project",
        "version": 1,
        "image": {"path": "scan.tif", "width_px": 100, "height_px": 80},
        "camera": {"focal_mm": 152.0},
        "object_crs": "EPSG:32633",
    }
    for stored, frame, refraction in (
        ({"height_mode": "consistent"}, "projected", False),  # an old file: no frame, no refraction key
        ({"frame": "enu"}, "enu", False),  # an old ENU file: solved without refraction
        ({"frame": "projected", "refraction": True}, "projected", True),
        ({"frame": "enu", "refraction": True}, "enu", True),
    ):
        path = tmp_path / "s.rpcortho.json"
        path.write_text(json.dumps(dict(base, settings=stored)))
        p = pj.load(str(path))
        assert (p.settings.frame, p.settings.refraction) == (frame, refraction), stored
        pj.save(p, str(path))
        saved = json.loads(path.read_text())["settings"]
        assert (saved["frame"], saved["refraction"]) == (frame, refraction)
        assert pj.load(str(path)).settings == p.settings


def test_example_project_loads():
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    path = os.path.join(root, "resources", "examples", "example.rpcortho.json")
    p = pj.load(path)
    assert len(p.camera.fiducials_mm) == 8 and len(p.fiducials) == 8 and len(p.gcps) >= 6
    assert p.image.path == os.path.join(root, "resources", "examples", "example_scan.tif")


# ---------------------------------------------------------------- Georeferencer .points


def qgis_322_reader(text):
    """An independent re-statement of QGIS 3.22's loadGCPs(): the first line, if it holds
    '#CRS: ', is the CRS and the next line is skipped as the header; else the first line is the
    header. Every following line is split on ',' (or tab) and read as mapX, mapY, pixelX, pixelY."""
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    it = iter(lines)
    line = next(it)
    crs = None
    if "#CRS: " in line:
        crs = line.replace("#CRS: ", "")
        next(it)
    pts = []
    for line in it:
        ls = line.split(",") if "," in line else line.split("\t")
        assert len(ls) >= 4, line
        pts.append(tuple(float(v) for v in ls[:4]))
    return crs, pts


def test_points_export_is_what_qgis_reads_and_sourcey_is_minus_row(tmp_path):
    proj = make_project(tmp_path)
    gcps = [g for g in proj.gcps if g.crs is None]
    path = tmp_path / "photo_0412.tif.points"
    pj.write_georeferencer_points(str(path), gcps, "EPSG:23700", residuals_px={"G1": (0.3, -0.4)})
    text = path.read_text(encoding="utf-8")
    lines = text.splitlines()
    assert lines[0].startswith("#CRS: PROJCRS[") and "\n" not in lines[0]
    assert lines[1] == "mapX,mapY,sourceX,sourceY,enable,dX,dY,residual"
    assert lines[2] == "650123.41,240987.12,1200.5,-2300.25,1,0.3,-0.4,0.5"
    assert lines[4].split(",")[4] == "0"  # G4 disabled
    crs, pts = qgis_322_reader(text)
    assert pyproj.CRS.from_wkt(crs) == pyproj.CRS.from_epsg(23700)
    assert pts == [(g.x, g.y, g.col, -g.row) for g in gcps]

    back = pj.read_georeferencer_points(str(path))
    assert pyproj.CRS.from_wkt(back.crs) == pyproj.CRS.from_epsg(23700)
    assert [(g.col, g.row, g.x, g.y, g.enabled) for g in back.gcps] == [
        (g.col, g.row, g.x, g.y, g.enabled) for g in gcps
    ]
    assert [g.id for g in back.gcps] == ["1", "2", "3"]
    assert all(g.z is None and g.crs == back.crs for g in back.gcps)


def test_points_files_without_crs_line_and_old_tab_format(tmp_path):
    path = tmp_path / "old.points"
    path.write_text(
        "mapX,mapY,pixelX,pixelY,enable,dX,dY,residual\n"
        "19.5,47.25,100,-200.5,1,0,0,0\n"
        "19.75,47.5,300.25,-50,0,0,0,0\n"
    )
    pf = pj.read_georeferencer_points(str(path), id_prefix="P")
    assert pf.crs is None
    assert [(g.id, g.col, g.row, g.enabled) for g in pf.gcps] == [
        ("P1", 100.0, 200.5, True),
        ("P2", 300.25, 50.0, False),
    ]
    path.write_text("mapX\tmapY\tpixelX\tpixelY\n650000\t240000\t12.5\t-7.25\n")
    pf = pj.read_georeferencer_points(str(path))
    assert (pf.gcps[0].x, pf.gcps[0].col, pf.gcps[0].row, pf.gcps[0].enabled) == (650000.0, 12.5, 7.25, True)


def test_points_bad_line_names_the_line(tmp_path):
    path = tmp_path / "bad.points"
    path.write_text(
        "#CRS: EPSG:23700\nmapX,mapY,sourceX,sourceY,enable,dX,dY,residual\n"
        "1,2,3,-4,1,0,0,0\n1,2,x3,-4,1,0,0,0\n"
    )
    with pytest.raises(ProjectFileError, match=r"bad\.points line 4, sourceX: 'x3' is not a number"):
        pj.read_georeferencer_points(str(path))
    path.write_text("mapX,mapY,sourceX,sourceY\n1,2,3\n")
    with pytest.raises(ProjectFileError, match=r"line 2: expected mapX,mapY,sourceX,sourceY"):
        pj.read_georeferencer_points(str(path))


def test_points_refuses_gcps_in_another_crs(tmp_path):
    proj = make_project(tmp_path)
    with pytest.raises(ProjectFileError, match="chk are in another CRS"):
        pj.write_georeferencer_points(str(tmp_path / "x.points"), proj.gcps, "EPSG:23700")
    assert not (tmp_path / "x.points").exists()


# ---------------------------------------------------------------- CSV


def test_gcp_csv_round_trip(tmp_path):
    proj = make_project(tmp_path)
    path = tmp_path / "gcps.csv"
    pj.write_gcp_csv(str(path), proj.gcps)
    assert path.read_text().splitlines()[0] == "id,col,row,x,y,z,enabled,check,z_source,crs"
    assert pj.read_gcp_csv(str(path)) == proj.gcps


def test_gcp_csv_minimal_columns_any_order_and_semicolons(tmp_path):
    path = tmp_path / "g.csv"
    path.write_text(
        "# surveyed 1998\nX;Y;Z;ID;Col;Row;Check\n"
        "650000.5;240000;101.25;A;10;20;yes\n\n650100;240050;;B;30;40;\n"
    )
    gcps = pj.read_gcp_csv(str(path))
    assert [(g.id, g.col, g.row, g.x, g.y, g.z, g.check, g.enabled) for g in gcps] == [
        ("A", 10.0, 20.0, 650000.5, 240000.0, 101.25, True, True),
        ("B", 30.0, 40.0, 650100.0, 240050.0, None, False, True),
    ]


@pytest.mark.parametrize(
    "body, pattern",
    [
        ("id,col,row,x,y,z\nA,1,2,3,4,5\nB,1,2,three,4,5\n", r"g\.csv line 3, x: 'three' is not a number"),
        ("id,col,row,x,y,z\nA,1,2,3,4,5\nB,1,2\n", r"g\.csv line 3: has 3 value\(s\), column 'x' is missing"),
        ("id,col,row,x\nA,1,2,3\n", r"g\.csv line 1: the header lacks column\(s\) y"),
        ("id,col,row,x,y\nA,1,2,3,4\nA,5,6,7,8\n", r"line 3: id 'A' appears twice"),
        ("id,col,row,x,y,enabled\nA,1,2,3,4,maybe\n", r"line 2, enabled: 'maybe' is not a yes/no value"),
        ("id,col,row,x,y\n,1,2,3,4\n", r"line 2: the id is empty"),
        ("\n\n", r"g\.csv is empty"),
        ("id,col,row,x,y,z\n\nA,1,2,3,4,nan\n", r"line 3, z: 'nan' is not a finite number"),
    ],
)
def test_gcp_csv_errors_give_the_line_number(tmp_path, body, pattern):
    path = tmp_path / "g.csv"
    path.write_text(body)
    with pytest.raises(ProjectFileError, match=pattern):
        pj.read_gcp_csv(str(path))


def test_fiducial_csv_round_trip_and_errors(tmp_path):
    proj = make_project(tmp_path)
    path = tmp_path / "fid.csv"
    pj.write_fiducial_csv(str(path), proj.fiducials)
    assert pj.read_fiducial_csv(str(path)) == proj.fiducials
    path.write_text("id,col,row\n1,10,20\n2,30,\n")
    with pytest.raises(ProjectFileError, match=r"fid\.csv line 3, row: '' is not a number"):
        pj.read_fiducial_csv(str(path))


def test_calibration_and_distortion_csv(tmp_path):
    cal = tmp_path / "cal.csv"
    cal.write_text("id,xi_mm,eta_mm\n1,-106.0,-106.0\n2,106.0,106.0\n")
    assert pj.read_fiducial_calibration_csv(str(cal)) == {"1": (-106.0, -106.0), "2": (106.0, 106.0)}
    dist = tmp_path / "dist.csv"
    dist.write_text("r_mm,delta_r_um\n10,0.5\n20,1.5\n")
    assert pj.read_distortion_csv(str(dist)) == ([10.0, 20.0], [0.5, 1.5])
    dist.write_text("r_mm,delta_r_um\n10,0.5\n20,1,5\n")  # a decimal comma splits the cell
    with pytest.raises(
        ProjectFileError, match=r"dist\.csv line 3: has 3 values but the header has 2 columns"
    ):
        pj.read_distortion_csv(str(dist))
    dist.write_text("r_mm;delta_r_um\n10;0,5\n")
    with pytest.raises(ProjectFileError, match=r"line 2, delta_r_um: '0,5' is not a number \(use '\.'"):
        pj.read_distortion_csv(str(dist))


def test_the_example_in_docs_project_format_loads(tmp_path):
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    with open(os.path.join(root, "docs", "project-format.md"), encoding="utf-8") as f:
        text = f.read()
    block = text.split("```json\n", 1)[1].split("```", 1)[0]
    path = tmp_path / "photo_0412.rpcortho.json"
    path.write_text(block, encoding="utf-8")
    p = pj.load(str(path))
    assert p.image.path == str(tmp_path / "photo_0412.tif")
    assert p.gcps[1].check and p.gcps[1].crs == "EPSG:4326"
    assert p.settings.dem == os.path.normpath(str(tmp_path / ".." / "dem" / "dtm_eov.tif"))


# ---------------------------------------------------------------- property: any valid project round-trips

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

finite = st.floats(allow_nan=False, allow_infinity=False)
ident = st.text(min_size=1, max_size=12).filter(lambda t: t.strip() != "")
pair = st.tuples(finite, finite)


@st.composite
def projects(draw):
    fid_ids = draw(st.lists(ident, min_size=0, max_size=6, unique=True))
    cam = CameraCalibration(
        focal_mm=draw(st.floats(min_value=1e-3, max_value=1e4)),
        principal_point_mm=draw(pair),
        symmetry_point_mm=draw(st.none() | pair),
        fiducials_mm={i: draw(pair) for i in fid_ids},
        distortion=draw(
            st.none()
            | st.integers(0, 8).flatmap(
                lambda n: st.builds(
                    DistortionTable,
                    st.lists(st.floats(min_value=0, max_value=200), min_size=n, max_size=n),
                    st.lists(finite, min_size=n, max_size=n),
                    st.sampled_from([1, -1]),
                    st.booleans(),
                    st.booleans(),
                )
            )
        ),
        name=draw(st.text(max_size=20)),
    )
    fids = [FiducialMeasurement(i, draw(finite), draw(finite), draw(st.booleans())) for i in fid_ids]
    gcp_ids = draw(st.lists(ident, max_size=6, unique=True))
    gcps = [
        ControlPoint(
            i,
            draw(finite),
            draw(finite),
            draw(finite),
            draw(finite),
            draw(st.none() | finite),
            draw(st.none() | st.sampled_from(["EPSG:4326", "EPSG:32633"])),
            draw(st.booleans()),
            draw(st.booleans()),
            draw(st.sampled_from(["manual", "gcp file", "dem:dtm.tif", "dem:layer name"])),
        )
        for i in gcp_ids
    ]
    lo = draw(finite)
    settings_ = Settings(
        frame=draw(st.sampled_from(pj.FRAMES)),
        height_mode=draw(st.sampled_from(pj.HEIGHT_MODES)),
        geoid_grid=draw(st.none() | st.just("egm96_15.gtx")),
        use_distortion=draw(st.booleans()),
        blunder_threshold=draw(st.floats(min_value=0.1, max_value=100)),
        max_iterations=draw(st.integers(1, 1000)),
        rpc_order=draw(st.sampled_from(pj.RPC_ORDERS)),
        height_range_m=draw(st.none() | st.just((lo, lo + 1.0)).filter(lambda p: p[0] < p[1])),
        height_margin_m=draw(st.floats(min_value=0, max_value=1e4)),
    )
    return cam, fids, gcps, settings_, draw(st.integers(1, 10**6)), draw(st.integers(1, 10**6))


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(parts=projects())
def test_any_valid_project_round_trips_exactly(tmp_path, parts):
    cam, fids, gcps, settings_, w, h = parts
    proj = Project(
        image=ImageInfo(str(tmp_path / "img" / "scan.tif"), w, h),
        camera=cam,
        object_crs="EPSG:23700",
        interior_model="similarity",
        fiducials=fids,
        gcps=gcps,
        settings=settings_,
    )
    path = tmp_path / "h.rpcortho.json"
    pj.save(proj, str(path))
    assert pj.load(str(path)) == proj


def test_a_lone_surrogate_in_a_name_is_refused_cleanly(tmp_path):
    proj = make_project(tmp_path)
    path = tmp_path / "p.rpcortho.json"
    pj.save(proj, str(path))
    before = path.read_bytes()
    proj.camera.name = "RC10 \ud800"
    with pytest.raises(ProjectFileError, match="not valid Unicode"):
        pj.save(proj, str(path))
    assert path.read_bytes() == before
