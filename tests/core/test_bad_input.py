"""Bad input gets the project's own error naming the file and the field or line — never a
Python exception of the standard library (issue 10 §4). Each test here failed on 2030606
with the exception named in its docstring."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from core.errors import ProjectFileError, SensorModelError
from core.project import document as pj
from core.pushbroom.metadata import read_pushbroom
from tests.synthetic.pushbroom_scene import synthetic_liss3_document

EXAMPLE = os.path.join(
    os.path.dirname(__file__), "..", "..", "resources", "examples", "example.rpcortho.json"
)


@pytest.fixture
def example(tmp_path):
    """The example project's JSON text, and a path to write a variant of it to."""
    with open(EXAMPLE, encoding="utf-8") as f:
        return f.read(), tmp_path / "p.rpcortho.json"


def test_deeply_nested_project_is_a_project_error(example, tmp_path):
    """2030606: RecursionError from json.loads."""
    _, path = example
    path.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(ProjectFileError, match=r"p\.rpcortho\.json is corrupt: it is nested too deeply"):
        pj.load(str(path))


def test_moderately_nested_extensions_are_refused_at_load(example):
    """2030606: loaded, then `save` recursed in the pretty-printer (RecursionError at ~1000
    levels); now nesting deeper than MAX_JSON_DEPTH is refused when read."""
    text, path = example
    doc = json.loads(text)
    deep = 0
    for _ in range(900):
        deep = [deep]
    doc["extensions"] = {"x": deep}
    path.write_text(json.dumps(doc))
    with pytest.raises(ProjectFileError, match="nested too deeply"):
        pj.load(str(path))


def test_integer_beyond_a_float_names_the_field(example):
    """2030606: OverflowError (int too large to convert to float) in `_num`."""
    text, path = example
    doc = json.loads(text)
    doc["gcps"][0]["x"] = "HUGE"
    path.write_text(json.dumps(doc).replace('"HUGE"', "1" + "0" * 400))
    with pytest.raises(ProjectFileError, match=r"gcps\[0\]\.x must be a finite number"):
        pj.load(str(path))


def test_non_finite_number_in_extensions_is_refused_at_load(example, tmp_path):
    """2030606: loaded, then `save` raised ValueError (out-of-range float) from json.dumps."""
    text, path = example
    doc = json.loads(text)
    doc["extensions"] = {"tool": {"values": [1.0, "INF"]}}
    path.write_text(json.dumps(doc).replace('"INF"', "1e999"))
    with pytest.raises(ProjectFileError, match=r"extensions\.tool\.values\[1\] must be a finite number"):
        pj.load(str(path))


def test_lone_surrogate_is_refused_at_load(example):
    """2030606: loaded; later any use of the text as UTF-8 (a path, a report) raised UnicodeEncodeError."""
    text, path = example
    path.write_text(text.replace('"example_scan.tif"', '"scan\\ud800.tif"'))
    with pytest.raises(ProjectFileError, match="lone surrogate"):
        pj.load(str(path))


def test_nul_in_a_path_is_refused(example):
    """2030606: loaded; open() of the scan path raised ValueError (embedded null byte)."""
    text, path = example
    path.write_text(text.replace('"example_scan.tif"', '"scan\\u0000.tif"'))
    with pytest.raises(ProjectFileError, match=r"image\.path is not a valid path: it holds a NUL"):
        pj.load(str(path))


# ------------------------------------------------------------------ push-broom metadata


@pytest.fixture(scope="module")
def pb_text():
    return json.dumps(synthetic_liss3_document(), indent=1)


def _pb(tmp_path, data: bytes):
    path = tmp_path / "scene.json"
    path.write_bytes(data)
    return str(path)


@pytest.mark.parametrize(
    "token, old",
    [
        ("1e999", "OverflowError"),
        ("NaN", "ValueError"),
        ("Infinity", "OverflowError"),
        ("9" * 400, "OverflowError"),
    ],
)
def test_pushbroom_integer_field_not_finite(tmp_path, pb_text, token, old):
    """2030606: OverflowError / ValueError from int(v) on `image.lines`."""
    doc = json.loads(pb_text)
    doc["image"]["lines"] = "TOKEN"
    path = _pb(tmp_path, json.dumps(doc).replace('"TOKEN"', token).encode())
    with pytest.raises(SensorModelError, match=r"image\.lines|not a number JSON allows"):
        read_pushbroom(path)


def test_pushbroom_non_utf8_byte_names_its_offset(tmp_path, pb_text):
    """2030606: UnicodeDecodeError."""
    data = pb_text.encode()
    i = data.index(b"LISS")
    path = _pb(tmp_path, data[:i] + b"\xff" + data[i + 1 :])
    with pytest.raises(SensorModelError, match=rf"scene\.json is corrupt: byte {i} \(0xff\) is not UTF-8"):
        read_pushbroom(path)


def test_pushbroom_accepts_a_bom_like_the_project_loader(tmp_path, pb_text):
    """2030606: 'Unexpected UTF-8 BOM' refused the file (the project loader accepts a BOM)."""
    plain = read_pushbroom(_pb(tmp_path, pb_text.encode()))
    with_bom = read_pushbroom(_pb(tmp_path, b"\xef\xbb\xbf" + pb_text.encode()))
    assert (with_bom.lines, with_bom.samples, with_bom.line_period_s) == (
        plain.lines,
        plain.samples,
        plain.line_period_s,
    )


def test_pushbroom_deep_nesting(tmp_path):
    """2030606: RecursionError."""
    with pytest.raises(SensorModelError, match="nested too deeply"):
        read_pushbroom(_pb(tmp_path, b'{"a":' + b"[" * 50_000 + b"]" * 50_000 + b"}"))


# ------------------------------------------------------------------ CSV and .points


def test_csv_cell_over_128_kib(tmp_path):
    """2030606: _csv.Error (field larger than field limit (131072))."""
    path = tmp_path / "gcps.csv"
    path.write_text("id,col,row,x,y,z\nG1,1,2,3,4,5\nG2," + "7" * 200_000 + ",2,3,4,5\n")
    with pytest.raises(
        ProjectFileError, match=r"gcps\.csv line 3, col: '7777.*… \(200000 characters\) is not a"
    ):
        pj.read_gcp_csv(str(path))
    # a long text cell is read as it is
    path.write_text(
        "id,col,row,x,y,z,enabled,check,z_source,crs\nG1,1,2,3,4,5,1,0,manual," + "E" * 200_000 + "\n"
    )
    assert pj.read_gcp_csv(str(path))[0].crs == "E" * 200_000


@pytest.mark.parametrize("reader", [pj.read_gcp_csv, pj.read_fiducial_csv, pj.read_georeferencer_points])
def test_text_files_are_utf8_with_the_bad_byte_named(tmp_path, reader):
    """2030606: a non-UTF-8 byte was silently read as Latin-1 (ids and CRS text garbled)."""
    path = tmp_path / "pts.csv"
    path.write_bytes(b"id,col,row,x,y,z\nG\xe91,1,2,3,4,5\n")
    with pytest.raises(ProjectFileError, match=r"pts\.csv is corrupt: byte 18 \(0xe9\) is not UTF-8"):
        reader(str(path))


def test_csv_with_a_bom_reads_the_header(tmp_path):
    path = tmp_path / "fid.csv"
    path.write_bytes(b"\xef\xbb\xbfid,col,row\n1,10.5,20.25\n")
    assert [(f.id, f.col, f.row) for f in pj.read_fiducial_csv(str(path))] == [("1", 10.5, 20.25)]


# ------------------------------------------------------------------ saving through a symlink


def test_save_through_a_symlink_updates_the_target(tmp_path):
    """2030606: os.replace replaced the link itself by a regular file; the target kept the old
    project and the .bak went beside the link."""
    real_dir = tmp_path / "real"
    real_dir.mkdir()
    target = real_dir / "p.rpcortho.json"
    link = tmp_path / "p.rpcortho.json"
    project = pj.load(EXAMPLE)
    project.image.path = str(tmp_path / "example_scan.tif")
    pj.save(project, str(target))
    old = target.read_bytes()
    os.symlink(target, link)
    project.gcps[0].x += 1.0
    pj.save(project, str(link))
    assert os.path.islink(link) and os.readlink(link) == str(target)
    assert pj.load(str(target)).gcps[0].x == project.gcps[0].x
    assert (real_dir / "p.rpcortho.json.bak").read_bytes() == old
    assert not os.path.exists(str(link) + ".bak")


# ------------------------------------------------------------------ algorithm parameters


def test_gcp_fit_with_infinite_regularization():
    """2030606: SystemError (numpy's LinAlgError 'returned a result with an exception set')."""
    import numpy as np

    from core.errors import RpcError
    from core.project.orientation import solve_project
    from core.rpc import fit as rpc_fit

    s = solve_project(pj.load(EXAMPLE))
    g = s.gcps
    lon, lat, h = s.frame.to_geodetic(
        np.array([q.x for q in g]), np.array([q.y for q in g]), np.array([q.z for q in g])
    )
    with pytest.raises(RpcError, match="Regularization inf must be a finite number"):
        rpc_fit.fit_rpc_from_gcps(
            lon,
            lat,
            h,
            np.array([q.col for q in g]),
            np.array([q.row for q in g]),
            regularization=float("inf"),
        )


@pytest.fixture(scope="module")
def ortho_scene(tmp_path_factory):
    from tests.core.test_ortho import make_scene

    return make_scene(str(tmp_path_factory.mktemp("bad_plan")), width=240, height=220)


def test_extent_that_misses_the_footprint_is_an_input_error(ortho_scene):
    """2030606: AttributeError: 'NoneType' object has no attribute 'TransformPoints'."""
    import core.ortho as ortho
    from core.errors import InputError

    x, y = ortho_scene["centre"]
    out = os.path.join(ortho_scene["folder"], "o.tif")
    with pytest.raises(InputError, match="does not overlap the image's footprint"):
        ortho.plan_orthorectify(
            ortho_scene["src"],
            ortho_scene["dem"],
            out,
            "EPSG:23700",
            bounds=(x + 5e4, y + 5e4, x + 5e4 + 300, y + 5e4 + 200),
        )
    with pytest.raises(InputError, match="the extent must be four finite numbers"):
        ortho.plan_orthorectify(
            ortho_scene["src"],
            ortho_scene["dem"],
            out,
            "EPSG:23700",
            bounds=(-np.inf, -np.inf, np.inf, np.inf),
        )


def test_absurd_constant_height_is_refused_before_gdal_iterates(ortho_scene):
    """2030606: DEM_MISSING_HEIGHT = −1e9 m kept GDAL's RPC inverse iterating for minutes."""
    import core.ortho as ortho
    from core.errors import InputError

    out = os.path.join(ortho_scene["folder"], "o.tif")
    with pytest.raises(InputError, match=r"constant height for the missing DEM part must be -12000…10000 m"):
        ortho.plan_orthorectify(
            ortho_scene["src"], ortho_scene["dem"], out, "EPSG:23700", dem_missing_height_m=-1e9
        )


@pytest.mark.parametrize(
    "ui, pattern",
    [
        ({"orphan_fiducials": [1]}, r"extensions\.rpc_ortho_ui\.orphan_fiducials\[0\] must be a JSON object"),
        (
            {"orphan_fiducials": [{"id": "9", "col": "1", "row": 2}]},
            r"orphan_fiducials\[0\]\.col is not a number",
        ),
        (
            {"pending_gcps": [{"id": "G", "col": 1.0, "index": 1e9 + 0.5}]},
            r"pending_gcps\[0\]\.index is not a whole",
        ),
        ({"pending_gcps": {"id": "G"}}, r"pending_gcps must be a list"),
        ({"dem_layer": 5}, r"rpc_ortho_ui\.dem_layer must be text"),
    ],
)
def test_the_docks_extension_is_checked_at_load(example, ui, pattern):
    """2030606: loaded, then the docks' OrientationSession.from_project raised TypeError /
    ValueError on it when the scan was opened."""
    text, path = example
    doc = json.loads(text)
    doc["extensions"] = {"rpc_ortho_ui": ui}
    path.write_text(json.dumps(doc))
    with pytest.raises(ProjectFileError, match=pattern):
        pj.load(str(path))


def test_the_docks_extension_as_the_docks_write_it_loads(example):
    text, path = example
    doc = json.loads(text)
    ui = {
        "pending_gcps": [
            {
                "id": "G9",
                "col": 10.5,
                "row": None,
                "x": None,
                "y": None,
                "z": None,
                "z_source": "manual",
                "crs": None,
            }
            | {"enabled": True, "check": False, "index": 3}
        ],
        "orphan_fiducials": [{"id": "9", "col": 1.0, "row": 2.0}],
        "dem_layer": "",
    }
    doc["extensions"] = {"rpc_ortho_ui": ui}
    path.write_text(json.dumps(doc))
    assert pj.load(str(path)).extensions["rpc_ortho_ui"] == ui
