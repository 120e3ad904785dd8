"""A refined RPC through Orthorectify: the orthophoto moves by the expected ground shift.

Scene: tests/core/test_ortho.py's raster with known (frame-like) RPCs over a DEM with relief,
1 m pixels.  The refined VRT carries correction ∘ RPC for a known image shift (3.0 px in
columns, 2.1 px in rows) from exact GCPs; both are orthorectified onto the same grid and the
shift between the two orthophotos is measured by least-squares image matching.  Expected: the scan
content at pixel p moves from the ground point RPC⁻¹(p) to RPC⁻¹(p − shift).
"""

from __future__ import annotations

import os

import numpy as np
from osgeo import gdal, osr

import core.ortho as ortho
from core.rpc import io as rpc_io
from core.rpc.model import RpcModel
from core.rpc.refine import refine_rpc, refined_rpc00b
from tests.core.test_ortho import make_scene

SHIFT = (3.0, 2.1)


def _measured_shift(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """(dx, dy) px with b(x) ≈ a(x − d): Gauss–Newton on the image difference (cubic-spline
    shifted a, inner region), from the whole-pixel peak of the phase correlation."""
    from scipy import ndimage

    F = np.fft.fft2(b - b.mean()) * np.conj(np.fft.fft2(a - a.mean()))
    corr = np.real(np.fft.ifft2(F / np.maximum(np.abs(F), 1e-12)))
    d = np.array(np.unravel_index(np.argmax(corr), corr.shape), float)  # (dy, dx)
    d = np.where(d > np.array(corr.shape) / 2, d - np.array(corr.shape), d)
    inner = (slice(20, -20), slice(20, -20))
    for _ in range(20):
        s = ndimage.shift(a, d, order=3, mode="nearest")
        gy, gx = np.gradient(s)
        r = (b - s)[inner].ravel()
        J = np.column_stack([gy[inner].ravel(), gx[inner].ravel()])  # ∂r/∂d (r = b − a(x − d))
        step = np.linalg.lstsq(J, -r, rcond=None)[0]
        d += step
        if np.max(np.abs(step)) < 1e-4:
            break
    return float(d[1]), float(d[0])


def test_orthorectify_on_the_refined_vrt_is_shifted_by_the_expected_amount(tmp_path):
    scene = make_scene(str(tmp_path))
    ds = gdal.Open(scene["src"])
    w, h = ds.RasterXSize, ds.RasterYSize
    rpc = RpcModel.from_gdal_metadata(ds.GetMetadata("RPC"), width=w, height=h)
    ds = None
    # exact GCPs of the shifted truth (the shift model recovers it exactly)
    col = np.array([100.0, 600.0, 350.0, 120.0, 580.0, 300.0])
    row = np.array([90.0, 110.0, 330.0, 560.0, 570.0, 200.0])
    hh = np.full(6, 200.0)
    lon, lat = rpc.pixel_to_ground(col - SHIFT[0], row - SHIFT[1], hh)
    res = refine_rpc(rpc, lon, lat, hh, col, row, "shift")
    assert (
        res.correction.col_coeffs[0] == np.float64(SHIFT[0])
        or abs(res.correction.col_coeffs[0] - SHIFT[0]) < 1e-6
    )
    fit, _ = refined_rpc00b(rpc, res.correction, w, h)
    refined = rpc_io.write_vrt(scene["src"], fit.rpc, out_path=str(tmp_path / "scan_refined.vrt"))

    # the common output grid: the middle of the footprint, 1 m
    cx, cy = scene["centre"]
    bounds = (cx - 160.0, cy - 160.0, cx + 160.0, cy + 160.0)
    outs = []
    for name, src in (("vendor", scene["src"]), ("refined", refined)):
        plan = ortho.plan_orthorectify(
            src, scene["dem"], str(tmp_path / f"{name}.tif"), "EPSG:23700",
            resolution_m=1.0, bounds=bounds, resampling="bilinear",
        )  # fmt: skip
        ortho.run_orthorectify(plan)
        o = gdal.Open(plan.output_path)
        outs.append(o.GetRasterBand(1).ReadAsArray().astype(float))
        gt = o.GetGeoTransform()
        o = None
    dx, dy = _measured_shift(outs[0], outs[1])  # in ortho pixels: x east, y south

    # expected ground shift at the grid centre: RPC⁻¹(p − shift) − RPC⁻¹(p), in EOV metres
    wgs, eov = osr.SpatialReference(), osr.SpatialReference()
    wgs.ImportFromEPSG(4326)
    eov.ImportFromEPSG(23700)
    for s in (wgs, eov):
        s.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    to_wgs = osr.CoordinateTransformation(eov, wgs)
    to_eov = osr.CoordinateTransformation(wgs, eov)
    mx, my = gt[0] + gt[1] * outs[0].shape[1] / 2, gt[3] + gt[5] * outs[0].shape[0] / 2
    lon0, lat0, _ = to_wgs.TransformPoint(mx, my)
    dem = gdal.Open(scene["dem"])
    dgt = dem.GetGeoTransform()
    z = float(dem.ReadAsArray()[int((my - dgt[3]) / dgt[5]), int((mx - dgt[0]) / dgt[1])])
    c, r = rpc.ground_to_pixel(lon0, lat0, z)
    lo2, la2 = rpc.pixel_to_ground(c - SHIFT[0], r - SHIFT[1], z)
    x2, y2, _ = to_eov.TransformPoint(float(lo2), float(la2))
    ex, ey = (x2 - mx) / gt[1], (y2 - my) / gt[5]
    print(f"ortho shift measured ({dx:.3f}, {dy:.3f}) px, expected ({ex:.3f}, {ey:.3f}) px")
    assert np.hypot(ex, ey) > 3.0  # a shift of several ortho pixels
    assert abs(dx - ex) < 0.05 and abs(dy - ey) < 0.05
    assert os.path.exists(scene["src"])
