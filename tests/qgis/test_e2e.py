"""End to end: synthetic raw scan → project → Generate RPC VRT → Orthorectify → check points.

The scene (tests/synthetic/frame_scene.py) renders the raw scan from a known camera over a DEM with
200 m of relief; fiducials and GCPs are measured with 0.3/0.4 px noise; 20 check points
never enter the adjustment. The orthophoto's check points are *measured* on the ortho
by least-squares matching against the known ground texture and must be within 0.5 GSD
RMS of the truth with the exact DEM. The HTML report must say what the JSON says.
"""

from __future__ import annotations

import html.parser
import json
import os
import shutil

import numpy as np
import pytest
from osgeo import gdal

from core import report as rp
from scripts.demo import orthorectify_params
from tests.synthetic import frame_scene as sc

gdal.UseExceptions()


@pytest.fixture(scope="module")
def pipeline(provider_loaded, write_scene_project, tmp_path_factory):
    import processing

    out = str(tmp_path_factory.mktemp("e2e"))
    scene, paths = write_scene_project(out, pixel_size_um=150.0)
    html_path = os.path.join(out, "report.html")
    json_path = os.path.join(out, "report.json")
    gen = processing.run(
        "rpcortho:generaterpcvrt",
        {"PROJECT": paths["project"], "REPORT_HTML": html_path, "REPORT_JSON": json_path},
    )
    ortho = os.path.join(out, "ortho.tif")
    orth = processing.run("rpcortho:orthorectify", orthorectify_params(gen["OUTPUT"], paths["dem"], ortho))
    return {
        "scene": scene,
        "paths": paths,
        "gen": gen,
        "orth": orth,
        "ortho": ortho,
        "html": html_path,
        "json": json_path,
        "out": out,
    }


def test_vrt_beside_the_scan_with_relative_source(pipeline):
    vrt = pipeline["gen"]["OUTPUT"]
    assert vrt == os.path.join(pipeline["out"], "scan.vrt")
    with open(vrt, encoding="utf-8") as f:
        text = f.read()
    assert 'relativeToVRT="1"' in text and ">scan.tif<" in text


def test_ortho_check_points_within_half_a_gsd(pipeline):
    scene = pipeline["scene"]
    meas = sc.measure_ortho_check_points(pipeline["ortho"], scene)
    assert meas["count"] >= 15, meas["failed"]
    assert meas["rms_gsd"] <= 0.5, meas
    print(
        f"ortho check points: {meas['count']} measured, RMS {meas['rms_m']:.3f} m = {meas['rms_gsd']:.3f} GSD"
    )


def test_the_measurement_sees_a_displaced_ortho(pipeline, tmp_path):
    """The check is not vacuous: the same ortho shifted by one GSD east measures ≈ 1 GSD."""
    scene = pipeline["scene"]
    moved = str(tmp_path / "moved.tif")
    shutil.copy(pipeline["ortho"], moved)
    ds = gdal.Open(moved, gdal.GA_Update)
    gt = list(ds.GetGeoTransform())
    gt[0] += scene.gsd_m
    ds.SetGeoTransform(gt)
    ds = None
    base = sc.measure_ortho_check_points(pipeline["ortho"], scene)
    meas = sc.measure_ortho_check_points(moved, scene)
    dx = np.array([p["dx_m"] for p in meas["points"]]) - np.array([p["dx_m"] for p in base["points"]])
    assert np.allclose(dx, scene.gsd_m, atol=0.05 * scene.gsd_m)
    assert meas["rms_gsd"] > 0.8


def test_ortho_is_a_valid_georeferenced_geotiff(pipeline):
    ds = gdal.Open(pipeline["ortho"])
    assert ds.GetDriver().ShortName == "GTiff"
    assert ds.GetSpatialRef().GetName() == "HD72 / EOV"
    gt = ds.GetGeoTransform()
    assert gt != (0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    assert ds.GetRasterBand(1).GetOverviewCount() >= 1


class _Cells(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.cells: list[tuple[str, str]] = []
        self._key = None
        self._text = ""

    def handle_starttag(self, tag, attrs):
        key = dict(attrs).get("data-key")
        if key:
            self._key, self._text = key, ""

    def handle_data(self, data):
        if self._key:
            self._text += data

    def handle_endtag(self, tag):
        if self._key and tag in ("td", "span"):
            self.cells.append((self._key, self._text.strip()))
            self._key = None


def _check_html_equals_json(html_text: str, report: dict) -> int:
    parser = _Cells()
    parser.feed(html_text)
    assert parser.cells
    for key, text in parser.cells:
        value = rp._get(report, key)
        if value is None:
            assert text == "—", (key, text)
            continue
        decimals = len(text.split(".")[1]) if "." in text else 0
        assert abs(float(text) - float(value)) <= 0.5 * 10**-decimals + 1e-12, (key, text, value)
    return len(parser.cells)


def test_report_numbers_equal_the_json(pipeline):
    scene = pipeline["scene"]
    with open(pipeline["json"], encoding="utf-8") as f:
        report = json.load(f)
    meas = sc.measure_ortho_check_points(pipeline["ortho"], scene)
    rp.set_ortho_accuracy(report, meas, "test")
    rp.write_report(report, pipeline["json"], pipeline["html"])
    with open(pipeline["json"], encoding="utf-8") as f:
        report = json.load(f)
    with open(pipeline["html"], encoding="utf-8") as f:
        page = f.read()
    n = _check_html_equals_json(page, report)
    keys = {k for k, _ in _Cells_of(page)}
    for row in ("rigorous", "rpc", "ortho"):
        assert f"accuracy.{row}.rms_m" in keys
    for k in ("x0_m", "omega_deg", "kappa_deg"):
        assert f"exterior.{k}" in keys and f"exterior.std.{k}" in keys
    assert "<svg" in page and n > 50
    # the table's numbers are the real ones: rigorous RMS at GCPs ≈ noise × GSD
    rig = report["accuracy"]["rigorous"]
    assert 0.2 < rig["rms_px"] < 0.8
    assert report["accuracy"]["ortho"]["rms_m"] == pytest.approx(meas["rms_m"])


def _Cells_of(page):
    p = _Cells()
    p.feed(page)
    return p.cells
