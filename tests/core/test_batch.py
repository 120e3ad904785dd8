"""Many photos at once (issue 14 item 4): a photo table with known orientations + one camera →
an RPC VRT per photo, checked through GDAL against the block's independent truth
(tests/synthetic/block.py), and a summary report listing every row."""

from __future__ import annotations

import json
import math
import os
import shutil
from dataclasses import replace

import numpy as np
import pytest

from core.errors import InputError, ProjectFileError
from core.frame import attitude
from core.geodesy import ProjectedFrame
from core.project import batch, batch_report, batch_table
from core.project import document as pj
from core.rpc import io as rpc_io
from tests.synthetic import block as bk


@pytest.fixture(scope="module")
def block(tmp_path_factory):
    folder = str(tmp_path_factory.mktemp("block"))
    photos = bk.build_block(4, 5)
    files = bk.write_block(photos, folder)
    return photos, files


def _settings(**kw):
    """The truth's own model: the projected frame (the block is Cartesian UTM), no refraction."""
    kw.setdefault("refraction", False)
    kw.setdefault("frame", "projected")
    return batch.BatchSettings(crs=bk.CRS, height_range_m=bk.TERRAIN_M, pixel_size_um=bk.PIXEL_UM, **kw)


def _camera(files):
    return pj.read_camera_json(files["camera"])


def _copy_table(files, tmp_path, extra_lines=(), edit=None):
    """The block's table in tmp_path (photo paths made absolute), with lines appended."""
    lines = open(files["table"], encoding="utf-8").read().splitlines()
    out = [lines[0]]
    for ln in lines[1:]:
        cells = ln.split(",")
        cells[0] = os.path.join(files["folder"], cells[0])
        out.append(",".join(cells))
    if edit:
        out = edit(out)
    path = str(tmp_path / "photos.csv")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(out + list(extra_lines)) + "\n")
    return path


def test_twenty_photo_batch_matches_the_truth_through_gdal(block, tmp_path):
    photos, files = block
    # a 21st row, deliberately broken: its kappa is not a number
    bad = f"{files['folder']}/photos/p01.tif".replace("p01", "broken")
    shutil.copy(os.path.join(files["folder"], "photos", "p01.tif"), bad)
    table = _copy_table(files, tmp_path, [f"{bad},350000,5260000,1700,0.1,0.2,abc,,,,opk"])
    rows, fails = batch_table.read_photo_table(table)
    assert len(rows) == 20 and len(fails) == 1
    out = tmp_path / "vrts"
    out.mkdir()
    settings = _settings(output_folder=str(out))
    seen = []
    result = batch.run_batch(
        rows, _camera(files), settings, fails, progress=lambda i, n, p: seen.append(i) or True
    )
    assert result.succeeded == 20 and result.failed == 1 and not result.cancelled
    assert seen == list(range(21))  # 20 photos + the final call
    (f,) = result.failures
    assert (f.line, f.field, f.stage) == (22, "kappa", "table")
    assert "'abc' is not a number" in f.reason and "broken.tif" in f.message()
    worst = 0.0
    truth = {p.name: p for p in photos}
    for r in result.results:
        name = os.path.splitext(os.path.basename(r.row.path))[0]
        assert r.output == str(out / f"{name}.vrt") and os.path.isfile(r.output)
        v = rpc_io.verify_with_gdal(r.output, truth[name], bk.TERRAIN_M, n_points=1000, inverse=False)
        worst = max(worst, v["max_px"])
        assert v["max_px"] <= 0.01, (name, v)
        assert r.gdal_max_px <= 0.01
    print(f"20 photos: max RPC (through GDAL) vs the independent truth {worst:.2e} px")
    assert {r.row.convention for r in result.results} == {"omega-phi-kappa", "yaw-pitch-roll"}
    # the summary report: every row once, in file order, the failure with its reason
    rep = batch_report.summary_report(result, settings, table, files["camera"], "omega-phi-kappa")
    jpath, hpath = str(tmp_path / "batch.json"), str(tmp_path / "batch.html")
    batch_report.write_batch_report(rep, jpath, hpath)
    doc = json.load(open(jpath, encoding="utf-8"))
    assert doc["counts"] == {"rows": 21, "succeeded": 20, "failed": 1, "cancelled": 0}
    assert doc["seconds"] == pytest.approx(sum(p["seconds"] for p in doc["photos"] if p["status"] == "ok"))
    print(f"{doc['seconds'] / 20:.2f} s per photo (orientation, RPC fit, VRT, GDAL check)")
    assert [p["line"] for p in doc["photos"]] == list(range(2, 23))
    assert doc["photos"][-1]["status"] == "failed" and doc["photos"][-1]["field"] == "kappa"
    assert doc["failures"][0]["message"].startswith("line 22 (photo ")
    text = open(hpath, encoding="utf-8").read()
    assert "20 succeeded" in text and "1 failed" in text and "is not a number" in text


def test_ypr_rows_against_the_independent_truth(block):
    """core/frame/attitude.py's yaw-pitch-roll (through the projected frame's local level axes)
    against the block's scipy rotations with PROJ's meridian convergence."""
    photos, _ = block
    frame = ProjectedFrame(bk.CRS)
    # level flight to north: the camera frame is the grid frame at the central meridian
    r = attitude.rotation_from_angles(90.0, 0.0, 0.0, "ypr")
    assert np.allclose(r @ [1, 0, 0], [0, -1, 0]) and np.allclose(r @ [0, 1, 0], [1, 0, 0])
    # nose up (the belly turns forward): the optical axis (−z of the camera) looks 5° ahead of nadir
    axis = attitude.rotation_from_angles(0.0, 5.0, 0.0, "ypr") @ [0, 0, -1]
    assert axis[1] > 0 and math.isclose(math.degrees(math.atan2(axis[1], -axis[2])), 5.0)
    axis = attitude.rotation_from_angles(0.0, 0.0, 5.0, "ypr") @ [0, 0, -1]  # right wing down: looks left
    assert axis[0] < 0
    worst = 0.0
    for p in photos[:5]:
        eo = attitude.known_exterior(p.x0, p.y0, p.z0, p.ypr_deg(), "ypr", frame, bk.CRS)
        worst = max(worst, float(np.abs(eo.rotation - p.rotation).max()))
    assert worst < 1e-8, worst  # numerical level axes (±0.1 m differences)
    print(f"ypr vs the scipy/PROJ truth: max |ΔR| {worst:.1e}")


def test_rigorous_enu_frame_by_default(block, tmp_path):
    """The default frame is the rigorous local ENU (the known ω-φ-κ carried from the grid into it):
    the RPC matches that model through GDAL; against the flat projected truth it differs by the
    flat frame's cost (Earth curvature and map scale over the footprint), which is measured."""
    photos, files = block
    rows, _ = batch_table.read_photo_table(files["table"])
    settings = batch.BatchSettings(
        crs=bk.CRS, height_range_m=bk.TERRAIN_M, pixel_size_um=bk.PIXEL_UM, output_folder=str(tmp_path)
    )
    assert settings.frame == "enu" and settings.refraction
    settings.refraction = False
    result = batch.run_batch(rows[:2], _camera(files), settings)
    assert result.succeeded == 2
    for r, p in zip(result.results, photos):
        assert r.frame == "LocalEnuFrame" and r.gdal_max_px <= 0.01
        flat = rpc_io.verify_with_gdal(r.output, p, bk.TERRAIN_M, n_points=400, inverse=False)["max_px"]
        print(f"{p.name}: ENU RPC vs the flat projected truth {flat:.3f} px (the flat frame's cost)")
        assert 0.01 < flat < 20.0


def test_terrain_range_from_a_dem_over_each_footprint(block, tmp_path):
    """Without a height range each photo's comes from the DEM over its footprint (a plane rising
    100 m west to east: the photos of the first strip see its western part)."""
    photos, files = block
    dem = bk.write_dem(str(tmp_path / "dem.tif"), photos)
    rows, _ = batch_table.read_photo_table(files["table"])
    settings = _settings(output_folder=str(tmp_path), dem=dem)
    settings.height_range_m = None
    result = batch.run_batch(rows[:2], _camera(files), settings)
    assert result.succeeded == 2, result.failures
    for r, p in zip(result.results, photos):
        lo, hi = r.height_range_m
        assert r.height_source == "DEM over the footprint" and 150.0 <= lo < hi <= 250.0 and hi - lo > 5
        v = rpc_io.verify_with_gdal(r.output, p, (lo, hi), n_points=400, inverse=False)
        assert v["max_px"] <= 0.01 and r.gdal_max_px <= 0.01
    # a DEM that misses the photos fails each row with why; no DEM and no range: the settings say so
    far = str(tmp_path / "far.tif")
    from tests.synthetic import frame_scene as sc

    sc.write_geotiff(
        far, np.full((5, 5), 100.0, np.float32), (100000.0, 20.0, 0.0, 5000000.0, 0.0, -20.0), bk.CRS
    )
    (tmp_path / "x").mkdir()
    out = batch.run_batch(
        rows[:1], _camera(files), replace(settings, dem=far, output_folder=str(tmp_path / "x"))
    )
    (f,) = out.failures
    assert "no height over this photo's footprint" in f.reason
    settings.dem = None
    with pytest.raises(InputError, match="or a DEM"):
        settings.check()


def test_a_camera_below_the_terrain_fails_its_row_naming_z(block, tmp_path):
    photos, files = block
    p = photos[0]
    table = tmp_path / "t.csv"
    photo = os.path.join(files["folder"], "photos", "p01.tif")
    table.write_text(f"photo,x,y,z,omega,phi,kappa\n{photo},{p.x0},{p.y0},120,0,0,0\n", encoding="utf-8")
    rows, _ = batch_table.read_photo_table(str(table))
    result = batch.run_batch(rows, _camera(files), _settings(output_folder=str(tmp_path), refraction=True))
    (f,) = result.failures
    assert (f.line, f.field, f.stage) == (2, "z", "orientation") and "above the terrain" in f.reason
    assert not os.path.exists(tmp_path / "p01.vrt")


def test_an_os_error_fails_its_row_only(block, tmp_path, monkeypatch):
    """A file system error while one photo is written (here the second VRT) fails that row with its
    reason; the batch goes on."""
    from core.rpc import io as rpc_io_module

    photos, files = block
    rows, _ = batch_table.read_photo_table(files["table"])
    real = rpc_io_module.write_vrt

    def write_vrt(scan, rpc, out_path=None, **kw):
        if out_path.endswith("p02.vrt"):
            raise PermissionError(13, "Permission denied", out_path)
        return real(scan, rpc, out_path=out_path, **kw)

    monkeypatch.setattr(rpc_io_module, "write_vrt", write_vrt)
    result = batch.run_batch(rows[:3], _camera(files), _settings(output_folder=str(tmp_path)))
    assert result.succeeded == 2
    (f,) = result.failures
    assert f.line == 3 and f.reason.startswith("Permission denied: ") and f.reason.endswith("p02.vrt")


def _fail_for(table_text, tmp_path, photo_dir, convention="opk"):
    path = tmp_path / "t.csv"
    path.write_text(table_text, encoding="utf-8")
    rows, fails = batch_table.read_photo_table(str(path), convention)
    return rows, {f.line: f for f in fails}


def test_bad_rows_fail_alone_naming_photo_and_field(tmp_path):
    text = "\n".join(
        [
            "photo,x,y,z,omega,phi,kappa,convention",
            "a.tif,1,2,3,0,0,0,",  # good
            "b.tif,1,2,,0,0,0,",  # empty z
            "c.tif,1,2,3,0,0,x1,",  # non-numeric kappa
            "d.tif,1,2,3,0,0,0,hpr",  # unknown convention
            "e.tif,1,2,3,0,0",  # missing fields (short row)
            "a.tif,1,2,3,0,0,0,",  # listed twice
            ",1,2,3,0,0,0,",  # no photo
            "f.tif,1,2,3,0,0,0,ypr",  # ypr needs yaw: no such column
            "g.tif,1,2,3,0,0,nan,",  # not finite
            "h.tif,1,2,3,0,0,0,,9",  # too many values
        ]
    )
    rows, f = _fail_for(text, tmp_path, tmp_path)
    assert [r.photo for r in rows] == ["a.tif"]
    expect = {
        3: ("b.tif", "z", "empty"),
        4: ("c.tif", "kappa", "'x1' is not a number"),
        5: ("d.tif", "convention", "unknown angle convention 'hpr'"),
        6: ("e.tif", "kappa", "missing"),
        7: ("a.tif", "photo", "listed twice (also on line 2)"),
        8: ("", "photo", "empty"),
        9: ("f.tif", "yaw", "no such column"),
        10: ("g.tif", "kappa", "not a finite number"),
        11: ("h.tif", None, "has 9 values"),
    }
    assert sorted(f) == sorted(expect)
    for line, (photo, field, words) in expect.items():
        assert (f[line].photo, f[line].field) == (photo, field), f[line]
        assert words in f[line].reason, f[line]
        assert f[line].message().startswith(f"line {line}")
    assert "(photo 'c.tif'): kappa: " in f[4].message()


def test_table_level_errors(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("photo,x,y,z,omega,phi\na.tif,1,2,3,0,0\n", encoding="utf-8")
    with pytest.raises(ProjectFileError, match="lacks column.*kappa"):
        batch_table.read_photo_table(str(p))
    p.write_text("photo,x_m,y_m,z_m,yaw_deg,pitch_deg,roll_deg\n", encoding="utf-8")
    with pytest.raises(ProjectFileError, match="no photo rows"):
        batch_table.read_photo_table(str(p), "ypr")
    with pytest.raises(ProjectFileError, match="Unknown angle convention 'euler'"):
        batch_table.read_photo_table(str(p), "euler")
    p.write_text("photo,x_m,y_m,z_m,yaw_deg,pitch_deg,roll_deg\na.tif,1,2,3,4,5,6\n", encoding="utf-8")
    rows, fails = batch_table.read_photo_table(str(p), "Yaw-Pitch-Roll")
    assert not fails and rows[0].angles_deg == (4.0, 5.0, 6.0) and rows[0].convention == "yaw-pitch-roll"
    assert rows[0].path == str(tmp_path / "a.tif")


def test_paths_missing_photo_and_cancel(block, tmp_path):
    """A VRT that would be an input or another row's VRT fails its row before anything is written;
    a missing photo file fails alone; a cancel lists the rows not run."""
    photos, files = block
    other = tmp_path / "other"
    other.mkdir()
    shutil.copy(os.path.join(files["folder"], "photos", "p01.tif"), other / "p01.tif")
    out = tmp_path / "vrts"
    out.mkdir()
    # a photo that is a VRT in the output folder: it would be its own output
    vrt_photo = out / "q02.vrt"
    rpc_io.write_vrt(
        os.path.join(files["folder"], "photos", "p02.tif"), _dummy_rpc(), out_path=str(vrt_photo)
    )

    def edit(lines):
        extra = lines[1].replace(os.path.join(files["folder"], "photos", "p01.tif"), str(other / "p01.tif"))
        vrt = lines[2].replace(os.path.join(files["folder"], "photos", "p02.tif"), str(vrt_photo))
        gone = lines[3].replace("p03.tif", "missing.tif")
        return lines[:4] + [extra, vrt, gone]

    table = _copy_table(files, tmp_path, edit=edit)
    rows, fails = batch_table.read_photo_table(table)
    assert not fails and len(rows) == 6
    result = batch.run_batch(rows, _camera(files), _settings(output_folder=str(out)))
    by_line = {f.line: f for f in result.failures}
    assert sorted(by_line) == [5, 6, 7], result.failures
    assert by_line[5].stage == "paths" and "same file" in by_line[5].reason  # p01.vrt twice
    assert by_line[6].stage == "paths" and "same file as the photo" in by_line[6].reason
    assert by_line[7].field == "photo" and "does not exist" in by_line[7].reason
    assert result.succeeded == 3
    assert not os.path.exists(out / "missing.vrt")
    # cancel after the first photo: the others are listed, none written
    out2 = tmp_path / "vrts2"
    out2.mkdir()
    result = batch.run_batch(
        rows[:3], _camera(files), _settings(output_folder=str(out2)), progress=lambda i, n, p: i < 1
    )
    assert result.cancelled and result.succeeded == 1
    assert [(f.line, f.stage) for f in result.failures] == [(3, "cancelled"), (4, "cancelled")]
    assert sorted(os.listdir(out2)) == ["p01.vrt"]


def test_refraction_and_existing_vrt(block, tmp_path):
    """With refraction (the default) the RPC follows the refracted rigorous model, which differs
    from the vacuum truth by a measurable amount; an existing VRT is not replaced unasked."""
    photos, files = block
    rows, _ = batch_table.read_photo_table(files["table"])
    rows = rows[:1]
    out = tmp_path / "v"
    out.mkdir()
    settings = _settings(output_folder=str(out), refraction=True)
    (r,) = batch.run_batch(rows, _camera(files), settings).results
    assert r.gdal_max_px <= 0.01
    sensor, _ = batch.photo_model(rows[0], _camera(files), settings, bk.WIDTH, bk.HEIGHT)
    assert sensor.photo.refraction is not None and sensor.photo.refraction.k_urad > 0
    vac = rpc_io.verify_with_gdal(r.output, photos[0], bk.TERRAIN_M, n_points=400, inverse=False)
    # refraction's effect: K·(r + r³/c²) at the corner (r = 21.6 mm), 12 µm pixels
    corner_px = sensor.photo.refraction.radial_um(math.hypot(18.0, 12.0), bk.FOCAL_MM) / bk.PIXEL_UM
    print(
        f"refraction: corner {corner_px:.4f} px (vertical-photo formula), "
        f"RPC vs vacuum truth {vac['max_px']:.4f} px"
    )
    assert 0.01 < corner_px and 0.5 * corner_px < vac["max_px"] < 2.0 * corner_px, vac
    before = open(r.output, "rb").read()
    again = batch.run_batch(rows, _camera(files), settings)
    (f,) = again.failures
    assert f.stage == "rpc" and "exists" in f.reason
    assert open(r.output, "rb").read() == before


def test_film_scan_row_with_fiducials(tmp_path):
    """A row with a fiducials CSV gets the affine interior orientation fitted to the camera's
    calibrated marks (a film scan); without a pixel size a row without one fails with why."""
    from tests.synthetic import fiducial_measurements, random_frame_photo

    rng = np.random.default_rng(3)
    photo = random_frame_photo(
        rng, pixel_size_um=200.0, with_distortion=False, ground_origin=(350000.0, 5260000.0)
    )
    fm = fiducial_measurements(photo, rng)
    fid = tmp_path / "fid.csv"
    fid.write_text(
        "id,col,row\n" + "".join(f"{i},{c!r},{r!r}\n" for i, (c, r) in zip(fm["ids"], fm["pixel"])),
        encoding="utf-8",
    )
    bk.write_photo(str(tmp_path / "scan.tif"), photo.width, photo.height)
    eo = photo.exterior
    om, ph, ka = eo.angles_deg()
    (tmp_path / "t.csv").write_text(
        "photo,x,y,z,omega,phi,kappa,fiducials\n"
        f"scan.tif,{eo.x0!r},{eo.y0!r},{eo.z0!r},{om!r},{ph!r},{ka!r},fid.csv\n"
        f"scan2.tif,{eo.x0!r},{eo.y0!r},{eo.z0!r},{om!r},{ph!r},{ka!r},\n",
        encoding="utf-8",
    )
    shutil.copy(tmp_path / "scan.tif", tmp_path / "scan2.tif")
    rows, _ = batch_table.read_photo_table(str(tmp_path / "t.csv"))
    settings = batch.BatchSettings(
        crs=bk.CRS, height_range_m=(0.0, 300.0), refraction=False, frame="projected"
    )
    c = photo.camera
    camera = pj.CameraCalibration(c.focal_mm, c.principal_point_mm, c.symmetry_point_mm, dict(c.fiducials_mm))
    result = batch.run_batch(rows, camera, settings)
    (ok,) = result.results
    (bad,) = result.failures
    assert "pixel size" in bad.reason and bad.line == 3
    sensor, _ = batch.photo_model(rows[0], camera, settings, photo.width, photo.height)
    assert np.allclose(sensor.photo.interior.matrix, photo.interior.matrix, atol=1e-9)
    assert ok.gdal_max_px <= 0.01


def _dummy_rpc():
    from core.rpc.model import RpcModel

    num = np.zeros(20)
    num[1] = 1.0
    den = np.zeros(20)
    den[0] = 1.0
    num2 = np.zeros(20)
    num2[2] = -1.0
    return RpcModel(
        line_off=1000, samp_off=1500, lat_off=47.5, long_off=22.0, height_off=200,
        line_scale=1000, samp_scale=1500, lat_scale=0.01, long_scale=0.01, height_scale=100,
        line_num=num2, line_den=den, samp_num=num, samp_den=den,
    )  # fmt: skip


def _report(reason: str) -> dict:
    """A summary report of a batch whose one row failed with `reason` (no photo run)."""
    failure = batch_table.RowFailure(2, "p01.tif", "z", reason, "table")
    settings = batch.BatchSettings(crs=bk.CRS, height_range_m=bk.TERRAIN_M, pixel_size_um=bk.PIXEL_UM)
    result = batch.BatchResult([], [failure])
    return batch_report.summary_report(result, settings, "photos.csv", "camera.json", "omega-phi-kappa")


def test_a_second_run_keeps_the_first_report_as_bak(tmp_path):
    """Regression: a second run replaced the first run's summary report without a trace. Now
    the previous report (ours, recognised by its content) is kept as <report>.bak."""
    jpath, hpath = str(tmp_path / "batch.json"), str(tmp_path / "batch.html")
    batch_report.write_batch_report(_report("reason of the first run"), jpath, hpath)
    first = {p: open(p, "rb").read() for p in (jpath, hpath)}
    batch_report.write_batch_report(_report("reason of the second run"), jpath, hpath)
    for p in (jpath, hpath):
        assert open(p + ".bak", "rb").read() == first[p]
        assert "reason of the second run" in open(p, encoding="utf-8").read()
    assert (
        json.load(open(jpath + ".bak", encoding="utf-8"))["failures"][0]["reason"]
        == "reason of the first run"
    )
    assert sorted(os.listdir(tmp_path)) == ["batch.html", "batch.html.bak", "batch.json", "batch.json.bak"]
    assert batch_report.is_own_report(jpath, "json") and batch_report.is_own_report(hpath, "html")


@pytest.mark.parametrize("foreign", ["json", "html"])
def test_a_foreign_file_of_a_report_name_is_left_untouched(tmp_path, foreign):
    """Regression: a file of the report's name that the plugin did not write (another program's
    JSON or HTML) was replaced. Now InputError naming it; nothing written (neither report)."""
    jpath, hpath = str(tmp_path / "batch.json"), str(tmp_path / "batch.html")
    theirs = {
        "json": (jpath, b'{"format": "someone else", "counts": 3}\n'),
        "html": (hpath, b"<html>mine</html>"),
    }
    path, data = theirs[foreign]
    with open(path, "wb") as f:
        f.write(data)
    with pytest.raises(InputError, match="not a summary report written by RPC Ortho") as err:
        batch_report.write_batch_report(_report("a reason"), jpath, hpath)
    assert path in str(err.value) and "left untouched" in str(err.value)
    assert open(path, "rb").read() == data
    assert os.listdir(tmp_path) == [os.path.basename(path)]  # the other report not written, no temp file
    assert not batch_report.is_own_report(path, foreign)
    with pytest.raises(InputError, match="not a summary report"):
        batch_report.check_report_paths(jpath, hpath)
