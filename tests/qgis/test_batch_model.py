"""Batch RPC VRTs inside a Processing model (the graphical modeler's algorithm, built in code): the
model's own inputs feed the child's table, camera, CRS and terrain range, its VRT folder and summary
report become model outputs, and the model validates and runs."""

from __future__ import annotations

import json
import os

from tests.synthetic import block as bk


def _model():
    from qgis.core import (
        QgsProcessingModelAlgorithm,
        QgsProcessingModelChildAlgorithm,
        QgsProcessingModelChildParameterSource,
        QgsProcessingModelOutput,
        QgsProcessingModelParameter,
        QgsProcessingParameterCrs,
        QgsProcessingParameterFile,
        QgsProcessingParameterNumber,
    )

    m = QgsProcessingModelAlgorithm("batch rpc model", "tests")
    inputs = [
        QgsProcessingParameterFile("table", "Photo table", extension="csv"),
        QgsProcessingParameterFile("camera", "Camera", extension="json"),
        QgsProcessingParameterCrs("crs", "CRS"),
        QgsProcessingParameterNumber("hmin", "Lowest terrain", QgsProcessingParameterNumber.Double),
        QgsProcessingParameterNumber("hmax", "Highest terrain", QgsProcessingParameterNumber.Double),
        QgsProcessingParameterNumber("pixel", "Pixel size", QgsProcessingParameterNumber.Double),
    ]
    for p in inputs:
        m.addModelParameter(p, QgsProcessingModelParameter(p.name()))
    child = QgsProcessingModelChildAlgorithm("rpcortho:batchrpc")
    child.setChildId("batchrpc")
    for name, source in (
        ("TABLE", "table"),
        ("CAMERA", "camera"),
        ("CRS", "crs"),
        ("HEIGHT_MIN", "hmin"),
        ("HEIGHT_MAX", "hmax"),
        ("PIXEL_SIZE_UM", "pixel"),
    ):
        child.addParameterSources(name, [QgsProcessingModelChildParameterSource.fromModelParameter(source)])
    child.addParameterSources("FRAME", [QgsProcessingModelChildParameterSource.fromStaticValue(1)])
    # what the modeler's dialog does: every other parameter at its default value
    from qgis.core import QgsApplication

    alg = QgsApplication.processingRegistry().algorithmById("rpcortho:batchrpc")
    for p in alg.parameterDefinitions():
        if p.name() not in child.parameterSources() and not p.isDestination():
            child.addParameterSources(
                p.name(), [QgsProcessingModelChildParameterSource.fromStaticValue(p.defaultValue())]
            )
    outputs = {}
    for name, label in (("OUTPUT_FOLDER", "VRT folder"), ("REPORT_JSON", "Summary JSON")):
        out = QgsProcessingModelOutput(label)
        out.setChildOutputName(name)
        out.setChildId("batchrpc")
        outputs[label] = out
    child.setModelOutputs(outputs)
    m.addChildAlgorithm(child)
    return m


def test_batch_rpc_runs_in_a_model(provider_loaded, tmp_path):
    import processing

    m = _model()
    ok, errors = m.validate()
    assert ok, errors
    photos = bk.build_block(1, 2)
    files = bk.write_block(photos, str(tmp_path / "block"))
    folder = tmp_path / "vrts"
    report = str(tmp_path / "summary.json")
    res = processing.run(
        m,
        {
            "table": files["table"],
            "camera": files["camera"],
            "crs": bk.CRS,
            "hmin": bk.TERRAIN_M[0],
            "hmax": bk.TERRAIN_M[1],
            "pixel": bk.PIXEL_UM,
            "batchrpc:VRT folder": str(folder),
            "batchrpc:Summary JSON": report,
        },
    )
    assert res["batchrpc:Summary JSON"] == report and res["batchrpc:VRT folder"] == str(folder)
    assert sorted(os.listdir(folder)) == ["p01.vrt", "p02.vrt"]
    doc = json.load(open(report, encoding="utf-8"))
    assert doc["counts"] == {"rows": 2, "succeeded": 2, "failed": 0, "cancelled": 0}
    assert doc["frame"] == "projected" and all(p["gdal_max_px"] <= 0.01 for p in doc["photos"])
