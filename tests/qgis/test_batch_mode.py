"""Processing's batch mode (issue 14 item 4): QGIS's own BatchAlgorithmDialog runs Generate RPC VRT
over a folder of orientation projects with the outputs left empty (each VRT and report beside
its project), and the orthophotos of a batch become one VRT mosaic (Mosaic orthophotos)."""

from __future__ import annotations

import glob
import json
import os
import shutil

import numpy as np
import pytest
from osgeo import gdal

from tests.synthetic import block as bk
from tests.synthetic import frame_scene as sc


@pytest.fixture(scope="module")
def project_folder(tmp_path_factory):
    """Three scans of the synthetic scene with their projects in one folder, and a broken project."""
    from core.project import document as pj

    src = str(tmp_path_factory.mktemp("batch_src"))
    folder = str(tmp_path_factory.mktemp("batch_projects"))
    scene = sc.build_scene(pixel_size_um=250.0)
    paths = sc.write_scene(scene, src, truth_ortho=False)
    projects = []
    for i in (1, 2, 3):
        scan = os.path.join(folder, f"scan_{i}.tif")
        shutil.copy(paths["scan"], scan)
        path = os.path.join(folder, f"scan_{i}.rpcortho.json")
        pj.save(sc.scene_project(scene, scan, paths["dem"]), path)
        projects.append(path)
    broken = os.path.join(folder, "scan_0.rpcortho.json")
    with open(broken, "w", encoding="utf-8") as f:
        f.write('{"format": "rpc_ortho.project", "version": 1, "image": ')  # cut short
    return folder, sorted(projects + [broken])


def _run_batch_dialog(alg_id, rows, monkeypatch):
    """Fill QGIS's batch dialog (one row per parameter dict, outputs empty) and run it as the Run
    button does; returns (results, errors) as the dialog's summary gets them.

    The dialog's task-manager progress proxy (QgsScopedProxyProgressTask) is replaced by a
    stand-in: its feedback connection keeps it alive after the run, and its thread would then
    hold QGIS's exit in the test session (QThreadPool.waitForDone)."""
    from processing.gui import BatchAlgorithmDialog as batch_dialog
    from processing.gui.BatchAlgorithmDialog import BatchAlgorithmDialog
    from processing.tools import dataobjects
    from qgis.core import QgsApplication

    class _NoTask:
        def __init__(self, *args):
            pass

        def setProgress(self, value):
            pass

    monkeypatch.setattr(batch_dialog, "QgsScopedProxyProgressTask", _NoTask)
    alg = QgsApplication.processingRegistry().createAlgorithmById(alg_id)
    dlg = BatchAlgorithmDialog(alg)
    panel = dlg.mainWidget()
    context = dataobjects.createContext()
    while panel.batchRowCount() < len(rows):
        panel.addRow()
    for row, values in enumerate(rows):
        for name, value in values.items():
            panel.wrappers[row][panel.parameter_to_column[name]].setParameterValue(value, context)
    got = {}

    def finish(results, errors):
        got["results"], got["errors"] = results, errors

    monkeypatch.setattr(dlg, "finish", finish)
    dlg.runAlgorithm()
    dlg.close()
    return got["results"], got["errors"]


def test_generate_rpc_vrt_batch_over_a_folder(provider_loaded, project_folder, monkeypatch):
    folder, projects = project_folder
    # what "Add files by pattern" (*.rpcortho.json) puts in the PROJECT column
    assert projects == sorted(glob.glob(os.path.join(folder, "*.rpcortho.json")))
    results, errors = _run_batch_dialog(
        "rpcortho:generaterpcvrt", [{"PROJECT": p} for p in projects], monkeypatch
    )
    assert len(results) == 3 and len(errors) == 1
    assert errors[0]["parameters"]["PROJECT"].endswith("scan_0.rpcortho.json")
    assert any("scan_0.rpcortho.json" in e for e in errors[0]["errors"]), errors[0]["errors"]
    outputs = []
    for r in results:
        res, stem = r["results"], r["parameters"]["PROJECT"][: -len(".rpcortho.json")]
        assert res["OUTPUT"] == stem + ".vrt" and os.path.isfile(res["OUTPUT"])
        assert res["REPORT_HTML"] == stem + "_report.html" and os.path.isfile(res["REPORT_HTML"])
        assert os.path.isfile(stem + "_report.json")
        assert (
            res["GDAL_MAX_PX"] <= 0.05
        )  # the scene's camera (r⁵ distortion) at 250 µm: 2nd-order RPC default
        outputs.append(res["OUTPUT"])
    assert len(set(outputs)) == 3
    # each VRT is its own scan's
    for vrt in outputs:
        files = gdal.Open(vrt).GetFileList()
        assert os.path.basename(vrt)[:-4] + ".tif" in [os.path.basename(f) for f in files]


def test_orthophotos_of_a_batch_become_one_mosaic(provider_loaded, tmp_path):
    """batchrpc → Orthorectify for each VRT (as its batch mode runs it) → Mosaic orthophotos."""
    import processing

    photos = bk.build_block(1, 3)
    files = bk.write_block(photos, str(tmp_path / "block"))
    dem = bk.write_dem(str(tmp_path / "dem.tif"), photos)
    res = processing.run(  # the terrain heights from the DEM over each footprint
        "rpcortho:batchrpc",
        {
            "TABLE": files["table"],
            "CAMERA": files["camera"],
            "CRS": bk.CRS,
            "PIXEL_SIZE_UM": bk.PIXEL_UM,
            "DEM": dem,
        },
    )
    assert res["SUCCEEDED"] == 3
    doc = json.load(open(res["REPORT_JSON"], encoding="utf-8"))
    assert {p["height_source"] for p in doc["photos"]} == {"DEM over the footprint"}
    assert all(150.0 <= p["height_range_m"][0] < p["height_range_m"][1] <= 250.0 for p in doc["photos"])
    orthos = []
    for vrt in res["VRTS"]:
        out = os.path.splitext(vrt)[0] + "_ortho.tif"
        processing.run(
            "rpcortho:orthorectify",
            {"INPUT": vrt, "DEM": dem, "TARGET_CRS": bk.CRS, "RESOLUTION": 4.0, "OUTPUT": out},
        )
        orthos.append(out)
    mosaic = str(tmp_path / "mosaic.vrt")
    m = processing.run("rpcortho:mosaicorthophotos", {"INPUTS": orthos, "OUTPUT": mosaic})
    assert m["OUTPUT"] == mosaic and m["COUNT"] == 3
    ds = gdal.Open(mosaic)
    assert sorted(os.path.realpath(f) for f in ds.GetFileList()[1:]) == sorted(map(os.path.realpath, orthos))
    # the mosaic spans the union of the orthophotos, and shows the last one where it has data
    boxes = []
    for o in orthos:
        g = gdal.Open(o).GetGeoTransform()
        w, h = gdal.Open(o).RasterXSize, gdal.Open(o).RasterYSize
        boxes.append((g[0], g[3] + h * g[5], g[0] + w * g[1], g[3]))
    gt = ds.GetGeoTransform()
    assert gt[0] == pytest.approx(min(b[0] for b in boxes)) and gt[3] == pytest.approx(
        max(b[3] for b in boxes)
    )
    top = gdal.Open(orthos[-1])
    a = top.GetRasterBand(1).ReadAsArray()
    tg = top.GetGeoTransform()
    r, c = np.argwhere(a > 0)[len(np.argwhere(a > 0)) // 2]
    x, y = tg[0] + (c + 0.5) * tg[1], tg[3] + (r + 0.5) * tg[5]
    mc, mr = int((x - gt[0]) / gt[1]), int((y - gt[3]) / gt[5])
    assert ds.GetRasterBand(1).ReadAsArray(mc, mr, 1, 1)[0, 0] == a[r, c]
    # the mosaic never replaces one of its inputs (even with OVERWRITE), nor writes a non-VRT name
    from qgis.core import QgsProcessingException

    with pytest.raises(QgsProcessingException, match="same file as the orthophoto mosaic.vrt"):
        processing.run(
            "rpcortho:mosaicorthophotos", {"INPUTS": [mosaic] + orthos, "OUTPUT": mosaic, "OVERWRITE": True}
        )
    with pytest.raises(QgsProcessingException, match="ending in .vrt"):
        processing.run("rpcortho:mosaicorthophotos", {"INPUTS": orthos, "OUTPUT": str(tmp_path / "m.tif")})
