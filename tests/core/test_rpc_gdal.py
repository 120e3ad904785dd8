"""Acceptance: every written RPC (VRT, .RPB, _RPC.TXT, GeoTIFF tags), reopened by GDAL and
evaluated by GDAL's own RPC transformer, reproduces the rigorous camera (FramePhoto +
FrameSensor) at ≥ 1 000 random points inside the image and the height range.

Bars at 3rd order: max ≤ 0.001 px without distortion, ≤ 0.01 px with a realistic ±7 µm
radial distortion curve that RPC00B can follow: the cubic-form curve and a curve with a
small r⁵ term (``weak_r5``: t − 1.05 t³ + 0.05 t⁵, r⁵ term 0.9 µm at 150 mm).  Curves with
a strong r⁵ term (the RC-10-like t − 1.9 t³ + 0.6 t⁵, 14 µm) stay above the bar even after
the nonlinear refinement: measured and bounded below, limits in core/rpc/fit.py's docstring.
Forward = ground → pixel (TransformPoints(1, …)), the direction gdalwarp uses; the inverse
(pixel + height → ground) is checked too.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from osgeo import gdal

import core.rpc.model
from core.rpc import io as rpc_io
from core.rpc.fit import fit_rpc_terrain_independent
from tests.core.test_rpc_sensors import HEIGHT_RANGE, archive_sensor, random_ground_points

BARS = {"none": 0.001, "cubic": 0.01, "weak_r5": 0.01}
FORMATS = ("vrt", "rpb", "rpc_txt", "geotiff")
LAYERS = np.linspace(HEIGHT_RANGE[0], HEIGHT_RANGE[1], 10)


def make_scan(directory, sensor, name="photo.tif") -> str:
    path = os.path.join(directory, name)
    gdal.GetDriverByName("GTiff").Create(
        path, sensor.width, sensor.height, 1, gdal.GDT_Byte, ["SPARSE_OK=YES", "TILED=YES"]
    ).FlushCache()  # closed when the temporary goes away
    return path


def write(fmt, scan, rpc) -> str:
    """Write in `fmt`; return the path GDAL must open to see the RPCs."""
    if fmt == "geotiff":
        return rpc_io.write_geotiff(scan, rpc, creation_options=["TILED=YES", "SPARSE_OK=TRUE"])
    out = rpc_io.write_rpc(scan, rpc, fmt)
    return out if fmt == "vrt" else scan


def gdal_forward_errors(ds, sensor, n_per_layer=100, seed=0):
    """GDAL ground → pixel vs the rigorous model: 10 layers × n points with RPC_HEIGHT=h."""
    errs = []
    for k, h in enumerate(LAYERS):
        lon, lat, hh, col, row = random_ground_points(sensor, n_per_layer, seed + k, (h, h))
        tr = gdal.Transformer(ds, None, ["METHOD=RPC", f"RPC_HEIGHT={h}"])
        pts, ok = tr.TransformPoints(1, list(zip(lon, lat)))
        tr = None  # free GDAL's transformer before its dataset
        assert all(ok)
        pts = np.array(pts)
        errs.append(np.hypot(pts[:, 0] - col, pts[:, 1] - row))
    return np.concatenate(errs)


def gdal_inverse_errors(ds, sensor, n_per_layer=50, seed=100):
    """GDAL pixel + height → ground, measured in pixels through the rigorous forward model.

    GDAL's RPC inverse iterates to RPC_PIXEL_ERROR_THRESHOLD (default 0.1 px): ask for less."""
    errs = []
    rng = np.random.default_rng(seed)
    for h in LAYERS[::3]:
        col = rng.uniform(0, sensor.width, n_per_layer)
        row = rng.uniform(0, sensor.height, n_per_layer)
        opts = ["METHOD=RPC", f"RPC_HEIGHT={h}", "RPC_PIXEL_ERROR_THRESHOLD=1e-8", "RPC_MAX_ITERATIONS=50"]
        tr = gdal.Transformer(ds, None, opts)
        pts, ok = tr.TransformPoints(0, list(zip(col, row)))
        tr = None
        assert all(ok)
        pts = np.array(pts)
        c, r = sensor.ground_to_pixel(pts[:, 0], pts[:, 1], np.full(n_per_layer, h))
        errs.append(np.hypot(c - col, r - row))
    return np.concatenate(errs)


@pytest.fixture(scope="module", params=["none", "cubic", "weak_r5"])
def case(request, tmp_path_factory):
    sensor = archive_sensor(request.param)
    fit = fit_rpc_terrain_independent(sensor, HEIGHT_RANGE, order=3)
    return request.param, sensor, fit


@pytest.mark.parametrize("fmt", FORMATS)
def test_written_rpc_matches_rigorous_model_through_gdal(case, fmt, tmp_path):
    kind, sensor, fit = case
    scan = make_scan(str(tmp_path), sensor)
    write_path = write(fmt, scan, fit.rpc)
    ds = gdal.Open(write_path)
    assert ds.GetMetadata("RPC"), f"GDAL sees no RPC in the {fmt} output"
    e = gdal_forward_errors(ds, sensor)
    ei = gdal_inverse_errors(ds, sensor)
    ds = None
    assert e.size >= 1000
    print(f"\n{kind:6s} {fmt:8s} GDAL forward: max {e.max():.2e} px, RMS {np.sqrt(np.mean(e**2)):.2e} px")
    assert e.max() <= BARS[kind]
    print(f"{kind:6s} {fmt:8s} GDAL inverse: max {ei.max():.2e} px")
    assert ei.max() <= BARS[kind]
    # the core helper the Generate step uses agrees with this independent check
    v = rpc_io.verify_with_gdal(write_path, sensor, HEIGHT_RANGE)
    assert v["n"] >= 1000 and v["max_px"] <= BARS[kind] and v["inverse_max_px"] <= BARS[kind]
    assert v["max_px"] == pytest.approx(e.max(), rel=0.5, abs=1e-9)


def test_gdal_3d_points_use_their_own_heights(case, tmp_path):
    kind, sensor, fit = case
    ds = gdal.Open(write("vrt", make_scan(str(tmp_path), sensor), fit.rpc))
    lon, lat, h, col, row = random_ground_points(sensor, 1000, 5)
    tr = gdal.Transformer(ds, None, ["METHOD=RPC", "RPC_HEIGHT=0"])
    pts, ok = tr.TransformPoints(1, list(zip(lon, lat, h)))
    tr = ds = None
    pts = np.array(pts)
    assert np.max(np.hypot(pts[:, 0] - col, pts[:, 1] - row)) <= BARS[kind]


@pytest.mark.parametrize("offset", [0.0, 1.0])
def test_half_pixel_offset_dropped_or_doubled_would_fail(offset, tmp_path, monkeypatch):
    """The same pipeline with the half-pixel shift dropped (0) or doubled (1): GDAL then
    disagrees with the rigorous model by 0.5 px — far above the bar, so the acceptance test
    above would fail."""
    sensor = archive_sensor("none")
    monkeypatch.setattr(core.rpc.model, "PIXEL_CENTRE_OFFSET", offset)
    fit = fit_rpc_terrain_independent(sensor, HEIGHT_RANGE, order=3, grid=(15, 15, 4))
    ds = gdal.Open(write("vrt", make_scan(str(tmp_path), sensor), fit.rpc))
    e = gdal_forward_errors(ds, sensor, n_per_layer=20)
    ds = None
    # half a pixel in both col and row: √2 / 2 px
    assert e.min() > 0.70 and e.max() < 0.71
    assert fit.max_px < 1e-3  # our own evaluation is self-consistent; only GDAL exposes it


@pytest.fixture(scope="module")
def r5_fits():
    sensor = archive_sensor("realistic")
    fits = {r: fit_rpc_terrain_independent(sensor, HEIGHT_RANGE, order=3, refine=r) for r in (False, True)}
    return sensor, fits


@pytest.mark.parametrize("fmt", FORMATS)
def test_r5_curve_through_gdal_reports_its_floor(r5_fits, fmt, tmp_path):
    """The RC-10-like r⁵ curve: not representable to 0.01 px by RPC00B (proven by the LP
    certificate below: no RPC00B within 0.03 px); measured (linearized and refined, every
    format), bounded; the refinement's gain survives GDAL."""
    sensor, fits = r5_fits
    errs = {}
    for refine, fit in fits.items():
        d = tmp_path / f"refine_{refine}"
        d.mkdir()
        ds = gdal.Open(write(fmt, make_scan(str(d), sensor), fit.rpc))
        errs[refine] = gdal_forward_errors(ds, sensor)
        ds = None
    for refine, e in errs.items():
        print(
            f"\nrealistic r5 {fmt:8s} refine={refine!s:5s} GDAL forward: max {e.max():.4f} px, "
            f"RMS {np.sqrt(np.mean(e**2)):.4f} px"
        )
    assert errs[False].max() < 0.2
    assert errs[True].max() < 0.11 and np.sqrt(np.mean(errs[True] ** 2)) < 0.05  # measured 0.09 / 0.04
    assert errs[True].max() < 0.8 * errs[False].max()


def test_no_rpc00b_can_carry_the_r5_curve_to_the_bar():
    """Why the r⁵ curve misses 0.01 px, proven rather than assumed: a linear-programming
    certificate shows that NO 3rd-order RPC (any coefficients, no pole) reproduces this
    camera within 0.03 px even at just 8 × 8 × 6 points inside the image and the height
    range, in either coordinate; for the cubic-form and the weak-r⁵ ±7 µm curves the same
    test finds RPCs within 0.01 px (the certificate can come out either way)."""
    from tests.core.test_rpc_sensors import rpc00b_can_reach

    assert rpc00b_can_reach(archive_sensor("realistic"), 0.03) == {"line": False, "samp": False}
    assert rpc00b_can_reach(archive_sensor("realistic"), 0.01) == {"line": False, "samp": False}
    for kind in ("none", "cubic", "weak_r5"):
        assert rpc00b_can_reach(archive_sensor(kind), 0.01) == {"line": True, "samp": True}, kind


def test_closed_form_reproduces_itself_through_gdal(tmp_path):
    """The published closed form (constant terms 0, scales 1) survives the VRT: GDAL evaluates
    it exactly as RpcModel does; its error against the camera is the reported one (pixels)."""
    from core.frame.sensor import FrameSensor
    from core.geodesy import ProjectedFrame
    from core.rpc.fit import fit_rpc_closed_form
    from tests.core.test_rpc_sensors import archive_photo

    photo, frame = archive_photo("none"), ProjectedFrame("EPSG:23700")
    sensor = FrameSensor(photo, frame)
    fit = fit_rpc_closed_form(photo, frame, HEIGHT_RANGE)
    ds = gdal.Open(write("vrt", make_scan(str(tmp_path), sensor), fit.rpc))
    lon, lat, h, col, row = random_ground_points(sensor, 1000, 33)
    tr = gdal.Transformer(ds, None, ["METHOD=RPC", "RPC_HEIGHT=0"])
    pts, ok = tr.TransformPoints(1, list(zip(lon, lat, h)))
    tr = ds = None
    pts = np.array(pts)
    c, r = fit.rpc.ground_to_pixel(lon, lat, h)
    assert np.max(np.hypot(pts[:, 0] - c, pts[:, 1] - r)) < 1e-6
    e = np.hypot(pts[:, 0] - col, pts[:, 1] - row)
    print(f"\nclosed form through GDAL: max {e.max():.3f} px, RMS {np.sqrt(np.mean(e**2)):.3f} px")
    assert 0.05 < e.max() <= fit.max_px * 1.01
