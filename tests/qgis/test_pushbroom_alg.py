"""`rpcortho:pushbroomrpc` through processing.run: VRT beside the raster, RPB without a raster, errors."""

from __future__ import annotations

import json
import os

import pytest
from osgeo import gdal

from core.pushbroom.metadata import write_pushbroom
from tests.synthetic.pushbroom_scene import synthetic_liss3_document

gdal.UseExceptions()


def _scene(tmp_path, name, with_raster=True, **kw):
    doc = synthetic_liss3_document(**kw)
    meta = str(tmp_path / f"{name}.json")
    write_pushbroom(doc, meta)
    raster = None
    if with_raster:
        raster = str(tmp_path / f"{name}.tif")
        w, h = doc["image"]["samples"], doc["image"]["lines"]
        ds = gdal.GetDriverByName("GTiff").Create(raster, w, h, 1, gdal.GDT_Byte, ["SPARSE_OK=TRUE"])
        del ds
    return meta, raster


def test_algorithm_is_registered(provider_loaded):
    from qgis.core import QgsApplication

    alg = QgsApplication.processingRegistry().algorithmById("rpcortho:pushbroomrpc")
    assert alg is not None
    assert alg.displayName() == "Generate RPC from push-broom metadata"


def test_vrt_beside_the_raw_liss3_scene(provider_loaded, tmp_path):
    import processing

    meta, raster = _scene(tmp_path, "liss3")
    res = processing.run(
        "rpcortho:pushbroomrpc",
        {
            "METADATA": meta,
            "RASTER": raster,
            "FORMAT": 0,
            "HEIGHT_MIN": -100.0,
            "HEIGHT_MAX": 1500.0,
            "ORDER": 2,
        },
    )
    vrt = res["OUTPUT"]
    assert vrt == str(tmp_path / "liss3.vrt") and os.path.exists(vrt)
    ds = gdal.Open(vrt)
    assert ds.RasterXSize == 6000 and ds.RasterYSize == 4000
    assert ds.GetMetadata("RPC")["LINE_NUM_COEFF"]
    assert "ellipsoidal" in " ".join(ds.GetMetadata().values())
    with open(vrt, encoding="utf-8") as f:
        assert 'relativeToVRT="1"' in f.read()
    for key in ("LINE_RMSE_PX", "SAMPLE_RMSE_PX"):
        assert res[key] <= 0.01
    assert res["LINE_MAX_PX"] <= 0.05 and res["SAMPLE_MAX_PX"] <= 0.05
    assert res["GDAL_MAX_PX"] <= 0.05
    assert res["REVERSE_RMSE_M"] < 0.05
    with open(res["REPORT_JSON"], encoding="utf-8") as f:
        report = json.load(f)
    for table in (report["forward"], report["gdal"]):
        for axis in ("line", "sample"):
            assert set(table[axis]) == {"mean", "rmse", "max"}
            assert table[axis]["rmse"] <= 0.01 and table[axis]["max"] <= 0.05
    assert report["reverse"]["unit"] == "m" and "reverse_rpc" in report
    with open(res["REPORT_HTML"], encoding="utf-8") as f:
        html = f.read()
    assert "<table" in html and "RMSE" in html and "GDAL" in html
    # the VRT orthorectifies with gdalwarp -rpc
    out = str(tmp_path / "ortho.tif")
    gdal.Warp(
        out, vrt, rpc=True, dstSRS="EPSG:4326", width=60, height=40, transformerOptions=["RPC_HEIGHT=300"]
    )
    assert gdal.Open(out).GetGeoTransform()[1] > 0

    # an existing output is not overwritten unasked
    from qgis.core import QgsProcessingException

    with pytest.raises(QgsProcessingException, match="overwriting is off"):
        processing.run("rpcortho:pushbroomrpc", {"METADATA": meta, "RASTER": raster, "FORMAT": 0})


def test_rpb_for_a_raster_to_be_given(provider_loaded, tmp_path):
    import processing

    meta, _ = _scene(tmp_path, "small", with_raster=False, lines=1200, samples=2000)
    rpb = str(tmp_path / "future_scene.RPB")
    res = processing.run(
        "rpcortho:pushbroomrpc",
        {"METADATA": meta, "FORMAT": 1, "OUTPUT": rpb, "HEIGHT_MIN": 0.0, "HEIGHT_MAX": 1000.0, "ORDER": 2},
    )
    assert res["OUTPUT"] == rpb and os.path.exists(rpb)
    assert res["GDAL_MAX_PX"] <= 0.05
    # GDAL picks the RPB up once the raster arrives under the same base name
    raster = str(tmp_path / "future_scene.tif")
    ds = gdal.GetDriverByName("GTiff").Create(raster, 2000, 1200, 1, gdal.GDT_Byte, ["SPARSE_OK=TRUE"])
    del ds
    assert gdal.Open(raster).GetMetadata("RPC")["SAMP_OFF"]


def test_rpb_beside_the_raster(provider_loaded, tmp_path):
    import processing

    meta, raster = _scene(tmp_path, "beside", lines=1200, samples=2000)
    res = processing.run("rpcortho:pushbroomrpc", {"METADATA": meta, "RASTER": raster, "FORMAT": 1})
    assert res["OUTPUT"] == str(tmp_path / "beside.RPB")
    assert gdal.Open(raster).GetMetadata("RPC")["LINE_OFF"]
    assert res["GDAL_MAX_PX"] <= 0.05


def test_clear_errors(provider_loaded, tmp_path):
    import processing
    from qgis.core import QgsProcessingException

    meta, _ = _scene(tmp_path, "err", with_raster=False, lines=1200, samples=2000)
    with pytest.raises(QgsProcessingException, match="A VRT wraps the raster"):
        processing.run("rpcortho:pushbroomrpc", {"METADATA": meta, "FORMAT": 0})
    with pytest.raises(QgsProcessingException, match="give the RPB file name"):
        processing.run("rpcortho:pushbroomrpc", {"METADATA": meta, "FORMAT": 1})
    with open(meta, encoding="utf-8") as f:
        doc = json.load(f)
    doc["timing"]["epoch_utc"] = "2100-01-01T00:00:00Z"
    bad = str(tmp_path / "bad.json")
    with open(bad, "w", encoding="utf-8") as f:
        json.dump(doc, f)
    with pytest.raises(QgsProcessingException, match="outside 1901–2099"):
        processing.run(
            "rpcortho:pushbroomrpc", {"METADATA": bad, "FORMAT": 1, "OUTPUT": str(tmp_path / "b.RPB")}
        )
