"""Processing with the rigorous default and with the flat frame, on the physically exact photo
of tests/physical_truth.py (c = 88 mm, 1:30 000): the flat frame's cost reaches the log as a
warning and the reports as numbers; the default needs no warning and gives the refraction."""

from __future__ import annotations

import json

import pytest

from core.project import document as pj


class _Recorder:
    """A QgsProcessingFeedback that keeps the warnings (built lazily: QGIS must be up)."""

    @staticmethod
    def make():
        from qgis.core import QgsProcessingFeedback

        class Recorder(QgsProcessingFeedback):
            def __init__(self):
                super().__init__()
                self.warnings = []

            def pushWarning(self, text):
                self.warnings.append(text)
                super().pushWarning(text)

        return Recorder()


@pytest.fixture(scope="module")
def truth_scene(tmp_path_factory):
    from tests.core.test_rigorous_truth import Scene

    return Scene("c88_1:30000_eov", True, str(tmp_path_factory.mktemp("rigorous_alg")))


@pytest.mark.parametrize("alg", ["rpcortho:solveorientation", "rpcortho:generaterpcvrt"])
def test_flat_frame_warns_in_the_log_and_reports_its_cost(provider_loaded, truth_scene, tmp_path, alg):
    import processing

    flat = str(tmp_path / "flat.rpcortho.json")
    pj.save(truth_scene.project(frame="projected"), flat)
    js = str(tmp_path / "flat.json")
    params = {"PROJECT": flat, "REPORT_JSON": js, "REPORT_HTML": str(tmp_path / "flat.html")}
    if alg.endswith("generaterpcvrt"):
        params["OUTPUT"] = str(tmp_path / "flat.vrt")
    fb = _Recorder.make()
    processing.run(alg, params, feedback=fb)
    assert any("flat projected frame" in w and "GSD" in w for w in fb.warnings), fb.warnings
    with open(js, encoding="utf-8") as f:
        rep = json.load(f)
    cost = rep["geometry"]["flat_frame_cost"]
    assert rep["geometry"]["frame"] == "projected" and cost["warning"] is True
    assert 1.8 < cost["max_m"] < 2.8 and cost["max_gsd"] > 0.2  # the truth test measures 2.31 m
    with open(str(tmp_path / "flat.html"), encoding="utf-8") as f:
        assert 'data-key="geometry.flat_frame_cost.max_m"' in f.read()

    default = str(tmp_path / "default.rpcortho.json")
    pj.save(truth_scene.project(), default)
    params.update(PROJECT=default, REPORT_JSON=str(tmp_path / "d.json"), REPORT_HTML=str(tmp_path / "d.html"))
    if alg.endswith("generaterpcvrt"):
        params["OUTPUT"] = str(tmp_path / "default.vrt")
    fb = _Recorder.make()
    processing.run(alg, params, feedback=fb)
    assert not any("flat projected frame" in w for w in fb.warnings)
    with open(str(tmp_path / "d.json"), encoding="utf-8") as f:
        geo = json.load(f)["geometry"]
    assert geo["frame"] == "enu" and geo["flat_frame_cost"] is None
    assert geo["refraction"]["applied"] is True and 20.0 < geo["refraction"]["edge_um"] < 24.0
