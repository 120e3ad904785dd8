"""`rpcortho:batchrpc` through processing.run: the synthetic block (tests/synthetic/block.py),
20 photos + a deliberately broken row → 20 VRTs matching the block's independent truth through
GDAL, one summary report listing the broken row with its reason; progress and cancel."""

from __future__ import annotations

import json
import os

import pytest
from qgis.core import QgsProcessingException, QgsProcessingFeedback

from core.rpc import io as rpc_io
from tests.synthetic import block as bk


@pytest.fixture(scope="module")
def block(tmp_path_factory):
    folder = str(tmp_path_factory.mktemp("batch_block"))
    photos = bk.build_block(4, 5)
    files = bk.write_block(photos, folder)
    # a 21st row, deliberately broken: no z
    with open(files["table"], "a", encoding="utf-8") as f:
        f.write("photos/p21.tif,575000,5262000,,0,0,0,,,,opk\n")
    return photos, files


def _params(files, out, **kw):
    p = {
        "TABLE": files["table"],
        "CAMERA": files["camera"],
        "CRS": bk.CRS,
        "ANGLES": 0,
        "PIXEL_SIZE_UM": bk.PIXEL_UM,
        "HEIGHT_MIN": bk.TERRAIN_M[0],
        "HEIGHT_MAX": bk.TERRAIN_M[1],
        "REFRACTION": False,
        "FRAME": 1,  # the truth's own model: the projected frame (the block is Cartesian UTM)
        "OUTPUT_FOLDER": str(out),
        "REPORT_HTML": str(out / "batch.html"),
        "REPORT_JSON": str(out / "batch.json"),
    }
    p.update(kw)
    return p


class _Progress(QgsProcessingFeedback):
    def __init__(self, cancel_at=None):
        super().__init__()
        self.values, self.cancel_at = [], cancel_at
        self.progressChanged.connect(self._seen)

    def _seen(self, v):
        self.values.append(v)
        if self.cancel_at is not None and v >= self.cancel_at:
            self.cancel()


def test_registered_with_help_on_every_parameter(provider_loaded):
    from qgis.core import QgsApplication

    alg = QgsApplication.processingRegistry().algorithmById("rpcortho:batchrpc")
    assert alg is not None
    assert not [p.name() for p in alg.parameterDefinitions() if not p.help()]


def test_twenty_photos_and_a_broken_row(provider_loaded, block, tmp_path):
    import processing

    photos, files = block
    fb = _Progress()
    res = processing.run("rpcortho:batchrpc", _params(files, tmp_path), feedback=fb)
    assert res["SUCCEEDED"] == 20 and res["FAILED"] == 1
    assert len(res["VRTS"]) == 20 and fb.values[-1] == 100.0 and len(set(fb.values)) >= 20
    truth = {p.name: p for p in photos}
    worst = 0.0
    for vrt in res["VRTS"]:
        name = os.path.splitext(os.path.basename(vrt))[0]
        v = rpc_io.verify_with_gdal(vrt, truth[name], bk.TERRAIN_M, n_points=500, inverse=False)
        worst = max(worst, v["max_px"])
    assert worst <= 0.01
    print(f"batchrpc: 20 VRTs, max {worst:.2e} px through GDAL vs the truth")
    doc = json.load(open(res["REPORT_JSON"], encoding="utf-8"))
    assert doc["counts"] == {"rows": 21, "succeeded": 20, "failed": 1, "cancelled": 0}
    (f,) = doc["failures"]
    assert (f["line"], f["field"], f["photo"]) == (22, "z", "photos/p21.tif") and "empty" in f["reason"]
    html = open(res["REPORT_HTML"], encoding="utf-8").read()
    assert "20 succeeded" in html and "z: the field is empty" in html
    # again without OVERWRITE: every VRT exists, each row fails with that reason, nothing replaced
    before = {v: os.stat(v).st_mtime_ns for v in res["VRTS"]}
    first = {p: open(p, "rb").read() for p in (res["REPORT_JSON"], res["REPORT_HTML"])}
    with pytest.raises(QgsProcessingException, match="No photo succeeded"):
        processing.run("rpcortho:batchrpc", _params(files, tmp_path))
    assert before == {v: os.stat(v).st_mtime_ns for v in res["VRTS"]}
    doc = json.load(open(res["REPORT_JSON"], encoding="utf-8"))
    assert doc["counts"]["failed"] == 21 and all("exists" in f["reason"] for f in doc["failures"][:-1])
    # the first run's reports are kept as .bak (regression: they were replaced unasked)
    for p, data in first.items():
        assert open(p + ".bak", "rb").read() == data
    assert json.load(open(res["REPORT_JSON"] + ".bak", encoding="utf-8"))["counts"]["succeeded"] == 20


def test_cancel_lists_the_rows_not_run(provider_loaded, block, tmp_path):
    import processing

    _, files = block
    fb = _Progress(cancel_at=10.0)
    with pytest.raises(QgsProcessingException, match="Cancelled"):
        processing.run("rpcortho:batchrpc", _params(files, tmp_path), feedback=fb)
    doc = json.load(open(tmp_path / "batch.json", encoding="utf-8"))
    c = doc["counts"]
    assert c["rows"] == 21 and c["cancelled"] > 0 and c["succeeded"] + c["failed"] + c["cancelled"] == 21
    assert len([n for n in os.listdir(tmp_path) if n.endswith(".vrt")]) == c["succeeded"]


def test_bad_input_names_the_problem(provider_loaded, block, tmp_path):
    import processing

    _, files = block
    # the report may not replace an input
    with pytest.raises(QgsProcessingException, match="same file as the TABLE"):
        processing.run("rpcortho:batchrpc", _params(files, tmp_path, REPORT_HTML=files["table"]))
    # the table in the other convention lacks its columns
    bad = tmp_path / "t.csv"
    bad.write_text("photo,x,y,z,omega,phi,kappa\n", encoding="utf-8")
    with pytest.raises(QgsProcessingException, match="lacks column.*yaw"):
        processing.run("rpcortho:batchrpc", _params(files, tmp_path, TABLE=str(bad), ANGLES=1))
    with pytest.raises(QgsProcessingException, match="must be projected"):
        processing.run("rpcortho:batchrpc", _params(files, tmp_path, CRS="EPSG:4326"))


def test_an_output_folder_under_a_file_is_a_clear_error(provider_loaded, block, tmp_path):
    """Regression: OUTPUT_FOLDER under a file (or not creatable) escaped as a Python
    traceback (NotADirectoryError from os.makedirs)."""
    import processing

    _, files = block
    under = os.path.join(files["camera"], "vrts")
    with pytest.raises(QgsProcessingException, match="OUTPUT_FOLDER .*the folder cannot be created"):
        processing.run("rpcortho:batchrpc", _params(files, tmp_path, OUTPUT_FOLDER=under))
    assert os.path.isfile(files["camera"])


def test_a_foreign_file_of_the_report_name_is_never_replaced(provider_loaded, block, tmp_path):
    """Regression: a file of REPORT_JSON's name that RPC Ortho did not write was replaced by the
    summary report. Now the run is refused before anything is written, naming the file."""
    import processing

    _, files = block
    theirs = tmp_path / "batch.json"
    theirs.write_bytes(b'{"results": [1, 2, 3]}\n')
    with pytest.raises(QgsProcessingException, match="not a summary report written by RPC Ortho") as err:
        processing.run("rpcortho:batchrpc", _params(files, tmp_path))
    assert str(theirs) in str(err.value)
    assert theirs.read_bytes() == b'{"results": [1, 2, 3]}\n'
    assert os.listdir(tmp_path) == ["batch.json"]  # no VRT, no HTML report, no temp file
