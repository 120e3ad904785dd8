"""`rpcortho:refinerpc` through processing.run: CSV, .points and a point layer; the refined VRT
through Orthorectify; errors.  Scene: tests/synthetic/satellite.py (vendor RPC of the push-broom
model, 1200 × 800 px, affine bias, 0.3 px noise)."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
from osgeo import gdal

from core.geodesy import transformer
from tests.core.test_rpc_refine_ortho import _measured_shift
from tests.synthetic.satellite import measured_gcps, true_bias, vendor_rpc, write_flat_dem, write_rpc_raster

gdal.UseExceptions()
W, H = 1200, 800
UTM = "EPSG:32634"


@pytest.fixture()
def scene(tmp_path):
    rpc = vendor_rpc(W, H)
    raster = write_rpc_raster(str(tmp_path / "scene.tif"), rpc, texture=True)
    rng = np.random.default_rng(21)
    lon, lat, h, col, row = measured_gcps(rpc, true_bias("affine", W, H), 12, rng)
    x, y = transformer("EPSG:4326", UTM).transform(lon, lat)
    csv = str(tmp_path / "gcps.csv")
    with open(csv, "w", encoding="utf-8") as f:
        f.write("id,col,row,x,y,z,check\n")
        for i in range(12):
            f.write(
                f"P{i},{col[i]!r},{row[i]!r},{x[i]!r},{y[i]!r},{h[i]!r},{'true' if i >= 9 else 'false'}\n"
            )
    return {"rpc": rpc, "raster": raster, "csv": csv, "x": x, "y": y, "h": h, "col": col, "row": row,
            "folder": str(tmp_path)}  # fmt: skip


def _run(params):
    import processing

    return processing.run("rpcortho:refinerpc", params)


def test_algorithm_is_registered(provider_loaded):
    from qgis.core import QgsApplication

    alg = QgsApplication.processingRegistry().algorithmById("rpcortho:refinerpc")
    assert alg is not None and alg.displayName() == "Refine RPC with GCPs"


def test_csv_affine_then_orthorectify(provider_loaded, scene):
    """The refined VRT beside the image; the report's numbers; Orthorectify runs on it unchanged
    and its orthophoto differs from the vendor RPC's by the correction's ground shift."""
    import processing

    res = _run({"INPUT": scene["raster"], "GCPS": scene["csv"], "GCP_CRS": UTM, "HEIGHTS": 1, "MODEL": 2})
    vrt = res["OUTPUT"]
    assert vrt == os.path.join(scene["folder"], "scene_refined.vrt") and os.path.exists(vrt)
    assert res["RMS_BEFORE_PX"] > 2.0 and res["RMS_AFTER_PX"] < 0.6 and res["CHECK_RMS_PX"] < 1.0
    assert 0.1 < res["SIGMA0_PX"] < 0.6 and res["LOO_RMS_PX"] > 0 and res["LOO_RMS_M"] > 0
    doc = json.load(open(res["REPORT_JSON"]))
    assert doc["refinement"]["n_fit"] == 9 and doc["refinement"]["n_check"] == 3
    assert doc["refined_rpc"]["gdal_max_px"] <= 1e-3
    assert os.path.exists(res["REPORT_HTML"]) and res["REPORT_HTML"].endswith("scene_refined_report.html")
    # the check points through GDAL's RPC transformer on the refined VRT: within the noise
    for i in range(9, 12):
        lon, lat = transformer(UTM, "EPSG:4326").transform(scene["x"][i], scene["y"][i])
        tr = gdal.Transformer(gdal.Open(vrt), None, ["METHOD=RPC", f"RPC_HEIGHT={scene['h'][i]!r}"])
        (pt,), _ = tr.TransformPoints(1, [(lon, lat)])
        assert np.hypot(pt[0] - scene["col"][i], pt[1] - scene["row"][i]) < 1.5
    # Orthorectify on both (flat DEM at 500 m, ellipsoidal heights declared)
    dem = write_flat_dem(os.path.join(scene["folder"], "dem.tif"), scene["rpc"], 500.0, UTM)
    outs = {}
    for name, src in (("vendor", scene["raster"]), ("refined", vrt)):
        out = os.path.join(scene["folder"], f"ortho_{name}.tif")
        processing.run("rpcortho:orthorectify", {
            "INPUT": src, "DEM": dem, "TARGET_CRS": UTM, "RESOLUTION": 25.0, "RESAMPLING": 1,
            "DEM_HEIGHTS": 1, "OUTPUT": out,
        })  # fmt: skip
        o = gdal.Open(out)
        outs[name] = (o.GetGeoTransform(), o.GetRasterBand(1).ReadAsArray().astype(float))
        o = None
    # measured: the shift between the two orthophotos in a window at the image centre (where the
    # affine correction is its shift); expected: RPC⁻¹(A⁻¹(p)) − RPC⁻¹(p) at the centre p, h 500 m
    rpc = scene["rpc"]
    corr = true_bias("affine", W, H)
    lon0, lat0 = rpc.pixel_to_ground(W / 2, H / 2, 500.0)
    lon1, lat1 = rpc.pixel_to_ground(*corr.invert(W / 2, H / 2), 500.0)
    to_utm = transformer("EPSG:4326", UTM)
    x0, y0 = to_utm.transform(lon0, lat0)
    x1, y1 = to_utm.transform(lon1, lat1)
    windows = []
    for gt, arr in outs.values():
        i0, j0 = int(round((x0 - gt[0]) / gt[1])), int(round((y0 - gt[3]) / gt[5]))
        windows.append(arr[j0 - 100 : j0 + 100, i0 - 100 : i0 + 100])
    dx, dy = _measured_shift(*windows)
    ex, ey = (x1 - x0) / 25.0, (y1 - y0) / -25.0
    assert np.hypot(ex, ey) > 2.0
    assert abs(dx - ex) < 0.1 and abs(dy - ey) < 0.1, (dx, dy, ex, ey)


def test_points_file_and_point_layer(provider_loaded, scene):
    from qgis.core import QgsFeature, QgsField, QgsGeometry, QgsPointXY, QgsVectorLayer
    from qgis.PyQt.QtCore import QVariant

    from core.project.document import ControlPoint, write_georeferencer_points

    c, r, x, y = scene["col"], scene["row"], scene["x"], scene["y"]
    gcps = [ControlPoint(id=str(i + 1), col=c[i], row=r[i], x=x[i], y=y[i]) for i in range(8)]
    pts = os.path.join(scene["folder"], "scene.points")
    write_georeferencer_points(pts, gcps, UTM)
    # the .points file has no heights: from a DEM
    dem = write_flat_dem(os.path.join(scene["folder"], "flat.tif"), scene["rpc"], 500.0, UTM, cell_m=1000.0)
    res = _run({"INPUT": scene["raster"], "GCPS": pts, "DEM": dem, "HEIGHTS": 1, "MODEL": 0,
                "OUTPUT": os.path.join(scene["folder"], "from_points.vrt")})  # fmt: skip
    doc = json.load(open(res["REPORT_JSON"]))
    assert doc["refinement"]["n_fit"] == 8 and os.path.exists(res["OUTPUT"])
    assert res["RMS_BEFORE_PX"] > 2.0  # heights wrong by up to 500 m, a shift still removes most
    # a point layer with a height field
    layer = QgsVectorLayer(f"Point?crs={UTM}", "gcps", "memory")
    pr = layer.dataProvider()
    pr.addAttributes([QgsField("name", QVariant.String), QgsField("col", QVariant.Double),
                      QgsField("row", QVariant.Double), QgsField("hgt", QVariant.Double)])  # fmt: skip
    layer.updateFields()
    for i in range(12):
        f = QgsFeature(layer.fields())
        f.setGeometry(QgsGeometry.fromPointXY(QgsPointXY(scene["x"][i], scene["y"][i])))
        f.setAttributes([f"L{i}", float(scene["col"][i]), float(scene["row"][i]), float(scene["h"][i])])
        pr.addFeature(f)
    res = _run({"INPUT": scene["raster"], "GCP_LAYER": layer, "HEIGHT_FIELD": "hgt", "ID_FIELD": "name",
                "HEIGHTS": 1, "MODEL": 2, "CHECK_IDS": "L9, L10,L11",
                "OUTPUT": os.path.join(scene["folder"], "from_layer.vrt")})  # fmt: skip
    doc = json.load(open(res["REPORT_JSON"]))
    assert doc["refinement"]["n_check"] == 3 and res["CHECK_RMS_PX"] < 1.0
    assert [p["id"] for p in doc["refinement"]["points"]][:2] == ["L0", "L1"]


def test_clear_errors(provider_loaded, scene, tmp_path):
    from qgis.core import QgsProcessingException

    plain = str(tmp_path / "plain.tif")
    gdal.GetDriverByName("GTiff").Create(plain, 100, 100, 1, gdal.GDT_Byte)
    with pytest.raises(QgsProcessingException, match="has no RPCs GDAL reads"):
        _run({"INPUT": plain, "GCPS": scene["csv"], "GCP_CRS": UTM, "HEIGHTS": 1})
    two = str(tmp_path / "two.csv")
    with open(scene["csv"]) as f:
        lines = f.read().splitlines()
    with open(two, "w") as f:
        f.write("\n".join(lines[:3]) + "\n")
    with pytest.raises(QgsProcessingException, match="needs at least 3"):
        _run({"INPUT": scene["raster"], "GCPS": two, "GCP_CRS": UTM, "HEIGHTS": 1, "MODEL": 2})
    with pytest.raises(QgsProcessingException, match="name the geoid"):
        _run({"INPUT": scene["raster"], "GCPS": scene["csv"], "GCP_CRS": UTM, "HEIGHTS": 0, "GEOID": ""})
    with pytest.raises(QgsProcessingException, match="No GCPs"):
        _run({"INPUT": scene["raster"], "HEIGHTS": 1})
    base = {"INPUT": scene["raster"], "GCPS": scene["csv"], "GCP_CRS": UTM, "HEIGHTS": 1}
    with pytest.raises(QgsProcessingException, match="same file as the GCPS input"):
        _run({**base, "REPORT_HTML": scene["csv"]})
    with pytest.raises(QgsProcessingException, match="same file as the INPUT"):
        _run({**base, "REPORT_JSON": scene["raster"]})
    assert os.path.getsize(scene["csv"]) > 100 and gdal.Open(scene["raster"]).GetMetadata("RPC")
    assert not os.path.exists(os.path.join(scene["folder"], "scene_refined.vrt"))  # nothing written


def test_a_report_under_a_file_fails_before_anything_is_written(provider_loaded, scene):
    """Regression: the VRT and the JSON report were written, then the HTML report failed
    ('[Errno 20] Not a directory' on its temp file) and both stayed at their final paths."""
    from qgis.core import QgsProcessingException

    vrt = os.path.join(scene["folder"], "ok.vrt")
    with pytest.raises(QgsProcessingException, match="is a file, not a folder"):
        _run({"INPUT": scene["raster"], "GCPS": scene["csv"], "GCP_CRS": UTM, "HEIGHTS": 1, "OUTPUT": vrt,
              "REPORT_HTML": os.path.join(scene["csv"], "r.html")})  # fmt: skip
    assert sorted(os.listdir(scene["folder"])) == ["gcps.csv", "scene.tif"]


def test_an_unknown_check_point_id_is_an_error(provider_loaded, scene):
    """Regression: CHECK_IDS 'P99, P1' (a typo) silently made only P1 a check point."""
    from qgis.core import QgsProcessingException

    with pytest.raises(QgsProcessingException, match="not among the GCPs.*: P99$"):
        _run({"INPUT": scene["raster"], "GCPS": scene["csv"], "GCP_CRS": UTM, "HEIGHTS": 1,
              "CHECK_IDS": "P99, P1"})  # fmt: skip
    assert not os.path.exists(os.path.join(scene["folder"], "scene_refined.vrt"))


def test_qgis_process_runs_it(scene, tmp_path):
    """From a shell: `qgis_process run rpcortho:refinerpc` (the plugin in a temporary profile)."""
    from scripts.demo import QGIS_PROCESS, qgis_process_env, run_qgis_process

    if not os.path.exists(QGIS_PROCESS):
        pytest.skip("qgis_process.bin is not installed")
    env = qgis_process_env(str(tmp_path / "qp"))
    out = run_qgis_process(
        env, "rpcortho:refinerpc",
        {"INPUT": scene["raster"], "GCPS": scene["csv"], "GCP_CRS": UTM, "HEIGHTS": 1, "MODEL": 0},
    )  # fmt: skip
    res = out["results"]
    assert os.path.exists(res["OUTPUT"]) and res["OUTPUT"].endswith("scene_refined.vrt")
    assert res["RMS_AFTER_PX"] < res["RMS_BEFORE_PX"]


def test_in_a_model_refine_then_orthorectify(provider_loaded, scene):
    """A Processing model: Refine RPC's OUTPUT feeds Orthorectify's INPUT unchanged."""
    import processing
    from qgis.core import (
        QgsApplication,
        QgsProcessingModelAlgorithm,
        QgsProcessingModelChildAlgorithm,
        QgsProcessingModelOutput,
        QgsProcessingModelParameter,
        QgsProcessingParameterFile,
        QgsProcessingParameterRasterLayer,
    )
    from qgis.core import QgsProcessingModelChildParameterSource as Src

    m = QgsProcessingModelAlgorithm("refine and ortho", "test")
    for p in (
        QgsProcessingParameterRasterLayer("RASTER", "RPC raster"),
        QgsProcessingParameterFile("GCPS", "GCPs"),
        QgsProcessingParameterRasterLayer("DEM", "DEM"),
    ):
        m.addModelParameter(p, QgsProcessingModelParameter(p.name()))
    refine = QgsProcessingModelChildAlgorithm("rpcortho:refinerpc")
    refine.setChildId("refine")
    refine.addParameterSources("INPUT", [Src.fromModelParameter("RASTER")])
    refine.addParameterSources("GCPS", [Src.fromModelParameter("GCPS")])
    refine.addParameterSources("GCP_CRS", [Src.fromStaticValue(UTM)])
    refine.addParameterSources("HEIGHTS", [Src.fromStaticValue(1)])
    refine.addParameterSources("MODEL", [Src.fromStaticValue(2)])
    ortho = QgsProcessingModelChildAlgorithm("rpcortho:orthorectify")
    ortho.setChildId("ortho")
    ortho.addParameterSources("INPUT", [Src.fromChildOutput("refine", "OUTPUT")])
    ortho.addParameterSources("DEM", [Src.fromModelParameter("DEM")])
    ortho.addParameterSources("TARGET_CRS", [Src.fromStaticValue(UTM)])
    ortho.addParameterSources("RESOLUTION", [Src.fromStaticValue(50.0)])
    ortho.addParameterSources("DEM_HEIGHTS", [Src.fromStaticValue(1)])
    out = QgsProcessingModelOutput("ortho_out", "Orthophoto")
    out.setChildOutputName("OUTPUT")
    ortho.setModelOutputs({"ortho_out": out})
    for child in (refine, ortho):  # every other parameter at its default, as the modeler sets them
        alg = QgsApplication.processingRegistry().algorithmById(child.algorithmId())
        for p in alg.parameterDefinitions():
            if not p.isDestination() and p.name() not in child.parameterSources():
                child.addParameterSources(p.name(), [Src.fromStaticValue(p.defaultValue())])
    m.addChildAlgorithm(refine)
    m.addChildAlgorithm(ortho)
    m.updateDestinationParameters()
    ok, errors = m.validate()
    assert ok, errors
    dem = write_flat_dem(os.path.join(scene["folder"], "dem_model.tif"), scene["rpc"], 500.0, UTM)
    target = os.path.join(scene["folder"], "model_ortho.tif")
    res = processing.run(
        m, {"RASTER": scene["raster"], "GCPS": scene["csv"], "DEM": dem, "ortho:ortho_out": target}
    )
    assert os.path.exists(target) and res["ortho:ortho_out"] == target
    o = gdal.Open(target)  # the intermediate refined VRT went to Processing's temporary folder
    assert o.GetRasterBand(1).ReadAsArray().max() > 0
    o = None


def test_an_output_named_tif_is_refused_before_the_run(provider_loaded, scene):
    """Regression: OUTPUT=x.tif wrote x.vrt (and x_report.*) silently, the file named never
    appeared.  Now checkParameterValues (the dialog, processing.run, qgis_process) refuses it
    naming x.vrt, nothing is written; x.vrt is written as asked; the file dialog offers VRT only."""
    from qgis.core import QgsApplication, QgsProcessingContext, QgsProcessingException

    tif = os.path.join(scene["folder"], "mine.tif")
    vrt = os.path.join(scene["folder"], "mine.vrt")
    params = {"INPUT": scene["raster"], "GCPS": scene["csv"], "GCP_CRS": UTM, "HEIGHTS": 1, "MODEL": 0}
    alg = QgsApplication.processingRegistry().algorithmById("rpcortho:refinerpc")
    ok, msg = alg.checkParameterValues({**params, "OUTPUT": tif}, QgsProcessingContext())
    assert not ok and f"name the output {vrt} instead of {tif}" in msg and "is a VRT" in msg
    assert alg.checkParameterValues({**params, "OUTPUT": vrt}, QgsProcessingContext())[0]
    with pytest.raises(QgsProcessingException, match="is a VRT"):
        _run({**params, "OUTPUT": tif})
    assert sorted(os.listdir(scene["folder"])) == ["gcps.csv", "scene.tif"]  # nothing written
    res = _run({**params, "OUTPUT": vrt})
    assert res["OUTPUT"] == vrt and gdal.Open(vrt).GetMetadata("RPC")["LINE_OFF"]
    param = alg.parameterDefinition("OUTPUT")
    assert (
        param.createFileFilter() == "VRT (*.vrt *.VRT)"
        and param.clone().createFileFilter() == "VRT (*.vrt *.VRT)"
    )
