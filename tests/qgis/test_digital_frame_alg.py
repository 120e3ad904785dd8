"""Generate RPC VRT on a digital frame with a known exterior orientation and no GCPs (issue 14):
the project file (version 2) alone gives the RPC directly; GDAL's reading of the written VRT
follows the independent OpenCV truth of tests/core/test_digital_frame.py."""

from __future__ import annotations

import json

import numpy as np
import pytest
from osgeo import gdal

from core.project import document as pj
from tests.core import test_digital_frame as df


def test_known_orientation_without_gcps_gives_the_rpc(provider_loaded, tmp_path):
    import processing

    project = df.digital_project(tmp_path)
    df.make_scan(tmp_path / "dmc.tif")
    path = str(tmp_path / "dmc.rpcortho.json")
    pj.save(project, path)
    out = str(tmp_path / "dmc.vrt")
    res = processing.run(
        "rpcortho:generaterpcvrt", {"PROJECT": path, "OUTPUT": out, "REPORT_JSON": str(tmp_path / "r.json")}
    )
    assert res["GDAL_MAX_PX"] < 0.01
    ds = gdal.Open(out)
    lon, lat, h = df.truth_ground_points(200, seed=21)
    errs = []
    for x, y, z in zip(lon, lat, h):
        tr = gdal.Transformer(ds, None, ["METHOD=RPC", f"RPC_HEIGHT={z:.4f}"])
        ok, q = tr.TransformPoint(1, float(x), float(y), 0.0)
        assert ok
        tc, trow = df.truth_pixel(np.array([x]), np.array([y]), np.array([z]))
        errs.append(np.hypot(q[0] - tc[0], q[1] - trow[0]))
    assert max(errs) <= 0.01, max(errs)
    rep = json.loads(open(str(tmp_path / "r.json"), encoding="utf-8").read())
    assert rep["image"]["width_px"] == df.W


def test_known_orientation_without_gcps_or_heights_asks_for_the_height_range(provider_loaded, tmp_path):
    import processing
    from qgis.core import QgsProcessingException

    project = df.digital_project(tmp_path)
    project.settings.height_range_m = None
    df.make_scan(tmp_path / "dmc.tif")
    path = str(tmp_path / "dmc.rpcortho.json")
    pj.save(project, path)
    with pytest.raises(QgsProcessingException, match="no GCP heights to take the height range from"):
        processing.run("rpcortho:generaterpcvrt", {"PROJECT": path, "OUTPUT": str(tmp_path / "dmc.vrt")})
