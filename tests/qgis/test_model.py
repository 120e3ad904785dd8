"""resources/models/rpc_ortho_pipeline.model3 chains Generate RPC VRT and Orthorectify and runs."""

from __future__ import annotations

import os

from osgeo import gdal

from tests.synthetic import frame_scene as sc

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MODEL = os.path.join(ROOT, "resources", "models", "rpc_ortho_pipeline.model3")

gdal.UseExceptions()


def _model():
    from qgis.core import QgsProcessingModelAlgorithm

    m = QgsProcessingModelAlgorithm()
    assert m.fromFile(MODEL)
    return m


def test_model_chains_the_two_algorithms(provider_loaded):
    m = _model()
    ok, errors = m.validate()
    assert ok, errors
    algs = sorted(c.algorithmId() for c in m.childAlgorithms().values())
    assert algs == ["rpcortho:generaterpcvrt", "rpcortho:orthorectify"]
    ortho = m.childAlgorithm("orthorectify")
    src = ortho.parameterSources()["INPUT"][0]
    assert src.outputChildId() == "generaterpcvrt" and src.outputName() == "OUTPUT"
    assert {p.name() for p in m.parameterDefinitions()} >= {"PROJECT", "DEM", "orthorectify:Orthophoto"}
    missing = [
        p.name()
        for p in m.parameterDefinitions()
        if not p.isDestination() and not m.helpContent().get(p.name())
    ]
    assert not missing, missing


def test_model_runs_end_to_end(provider_loaded, write_scene_project, tmp_path):
    import processing

    scene, paths = write_scene_project(str(tmp_path), pixel_size_um=250.0)
    ortho = str(tmp_path / "model_ortho.tif")
    html = str(tmp_path / "model_report.html")
    res = processing.run(
        _model(),
        {
            "PROJECT": paths["project"],
            "DEM": paths["dem"],
            "TARGET_CRS": scene.crs,
            "RESOLUTION": 0.0,
            "orthorectify:Orthophoto": ortho,
            "generaterpcvrt:Report (HTML)": html,
            "generaterpcvrt:Report (JSON)": str(tmp_path / "model_report.json"),
        },
    )
    assert res["orthorectify:Orthophoto"] == ortho and os.path.exists(ortho)
    assert os.path.exists(html)
    ds = gdal.Open(ortho)
    assert ds.GetSpatialRef().GetName() == "HD72 / EOV"
    meas = sc.measure_ortho_check_points(ortho, scene)
    assert meas["count"] >= 15
    assert meas["rms_gsd"] <= 0.5, meas
