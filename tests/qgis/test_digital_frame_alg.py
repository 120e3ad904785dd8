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


def test_files_route_takes_a_digital_camera_without_a_fiducial_csv(provider_loaded, tmp_path):
    """RAW + CAMERA (a digital camera JSON with a Brown lens) + GCPS, no FIDUCIALS: the resection
    from noise-free GCPs in the truth's flat projected frame (FRAME 2, no refraction: REFRACTION 2)
    reproduces the truth through GDAL."""
    import processing

    scan = df.make_scan(tmp_path / "dmc.tif")
    camera = {
        "name": "DMC-like",
        "focal_mm": df.FOCAL_MM,
        "pixel_size_um": df.PITCH_UM,
        "principal_point_px": list(df.PP_PX),
        "lens": {
            "model": "brown",
            "convention": "opencv",
            "k1": df.K1,
            "k2": df.K2,
            "p1": df.P1,
            "p2": df.P2,
        },
    }
    cam_path = tmp_path / "camera.json"
    cam_path.write_text(json.dumps(camera), encoding="utf-8")
    gcp_path = str(tmp_path / "gcps.csv")
    pj.write_gcp_csv(gcp_path, df.noise_free_gcps())
    out = str(tmp_path / "dmc_files.vrt")
    res = processing.run(
        "rpcortho:generaterpcvrt",
        {
            "RAW": scan,
            "CAMERA": str(cam_path),
            "GCPS": gcp_path,
            "GCP_CRS": df.CRS,
            "FRAME": 2,
            "REFRACTION": 2,
            "OUTPUT": out,
        },
    )
    assert res["GDAL_MAX_PX"] < 0.01
    ds = gdal.Open(out)
    lon, lat, h = df.truth_ground_points(50, seed=22)
    for x, y, z in zip(lon, lat, h):
        tr = gdal.Transformer(ds, None, ["METHOD=RPC", f"RPC_HEIGHT={z:.4f}"])
        ok, q = tr.TransformPoint(1, float(x), float(y), 0.0)
        tc, trow = df.truth_pixel(np.array([x]), np.array([y]), np.array([z]))
        assert ok and np.hypot(q[0] - tc[0], q[1] - trow[0]) < 0.01
