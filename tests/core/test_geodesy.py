"""core/geodesy.py against GDAL's own transformer, pyproj's geocent, published values."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import numpy as np
import pyproj
import pytest
from pyproj.exceptions import DataDirError

from core.errors import InputError
from core.geodesy import (
    GroundFrame,
    HeightConverter,
    LocalEnuFrame,
    ProjectedFrame,
    crs_from_user,
    ecef_to_enu,
    ecef_to_geodetic,
    enu_to_ecef,
    geodetic_to_ecef,
    projected_derivatives,
    transformer,
)
from tests.core.test_framesensor import gdal_wgs84_to

RNG = np.random.default_rng(2026)


def test_crs_from_user_forms():
    wkt = pyproj.CRS.from_epsg(23700).to_wkt()
    for value in (23700, "23700", "EPSG:23700", " epsg:23700 ", wkt):
        assert crs_from_user(value).to_epsg() == 23700
    proj4 = crs_from_user("+proj=utm +zone=34 +datum=WGS84 +units=m +no_defs")
    assert proj4.is_projected and proj4.utm_zone == "34N"
    for bad in ("EPSG:999999", "not a crs", "", None, 999999):
        with pytest.raises(InputError, match="coordinate reference system"):
            crs_from_user(bad)


def test_transformer_cached_and_always_xy():
    t1 = transformer("EPSG:4326", 23700)
    assert transformer(4326, "EPSG:23700") is t1
    x, y = t1.transform(19.05, 47.5)  # lon, lat in: always_xy
    assert 600_000 < x < 700_000 and 200_000 < y < 300_000


@pytest.mark.parametrize("dst", ["EPSG:23700", "EPSG:32634", "EPSG:3035"])
def test_transformer_matches_gdal(dst):
    """The same pipeline as GDAL's OGRCoordinateTransformation (< 1 mm)."""
    ct = gdal_wgs84_to(dst)
    lon = RNG.uniform(16.2, 22.8, 200)
    lat = RNG.uniform(45.8, 48.5, 200)
    ref = np.array([ct.TransformPoint(float(a), float(b), 0.0)[:2] for a, b in zip(lon, lat)])
    x, y = transformer("EPSG:4326", dst).transform(lon, lat)
    err = np.hypot(ref[:, 0] - x, ref[:, 1] - y)
    print(f"\nEPSG:4326 → {dst}: max difference to GDAL {err.max():.2e} m")
    assert err.max() < 1e-3
    # and the pipeline is not a trivial/ballpark one for EOV: HD72 ≠ WGS84 by tens of metres
    if dst == "EPSG:23700":
        bp = pyproj.Transformer.from_pipeline(
            "+proj=pipeline +step +proj=unitconvert +xy_in=deg "
            "+xy_out=rad +step +proj=somerc +lat_0=47.1443937222222 +lon_0=19.0485717777778 "
            "+k_0=0.99993 +x_0=650000 +y_0=200000 +ellps=GRS67"
        )
        xb, yb = bp.transform(lon, lat)
        assert np.median(np.hypot(xb - x, yb - y)) > 10.0


def test_ecef_against_pyproj_geocent():
    lon = RNG.uniform(-180, 180, 500)
    lat = RNG.uniform(-90, 90, 500)
    h = RNG.uniform(-500, 800_000, 500)
    t = pyproj.Transformer.from_crs("EPSG:4979", "EPSG:4978", always_xy=True)
    xr, yr, zr = t.transform(lon, lat, h)
    x, y, z = geodetic_to_ecef(lon, lat, h)
    assert np.max(np.abs(np.array([x - xr, y - yr, z - zr]))) < 1e-6
    lo, la, hh = ecef_to_geodetic(xr, yr, zr)
    dlon = (lo - lon + 180) % 360 - 180
    assert np.max(np.abs(dlon * np.cos(np.radians(lat)))) < 1e-11
    assert np.max(np.abs(la - lat)) < 1e-11
    assert np.max(np.abs(hh - h)) < 1e-6
    # poles and equator exactly
    lo, la, hh = ecef_to_geodetic([0.0, 6378137.0], [0.0, 0.0], [6356752.314245179, 0.0])
    assert np.allclose(la, [90.0, 0.0], atol=1e-12) and np.allclose(hh, [0.0, 0.0], atol=1e-6)


def test_ecef_hand_example():
    """Hand example: lat 45°, lon 0°, h 0 on WGS84.
    N = a/√(1 − e² sin²φ) = 6388838.2901 m; X = N cos φ = 4517590.8786 m; Y = 0;
    Z = N (1 − e²) sin φ = 4487348.4086 m."""
    x, y, z = geodetic_to_ecef(0.0, 45.0, 0.0)
    assert x == pytest.approx(4517590.8786, abs=1e-3)
    assert y == pytest.approx(0.0, abs=1e-9)
    assert z == pytest.approx(4487348.4086, abs=1e-3)


def test_enu_known_geometry_and_round_trip():
    lon0, lat0, h0 = 19.05, 47.45, 120.0
    # a point 1 000 m straight up is (0, 0, 1000); one on the meridian to the north has e = 0
    x, y, z = geodetic_to_ecef(lon0, lat0, h0 + 1000.0)
    e, n, u = ecef_to_enu(x, y, z, lon0, lat0, h0)
    assert np.allclose([e, n, u], [0, 0, 1000.0], atol=1e-8)
    x, y, z = geodetic_to_ecef(lon0, lat0 + 0.05, h0)
    e, n, u = ecef_to_enu(x, y, z, lon0, lat0, h0)
    assert abs(e) < 1e-8 and 5500 < n < 5600
    # earth curvature: the drop at distance d is ≈ d²/(2R)
    assert u == pytest.approx(-(n**2) / (2 * 6_371_000.0), rel=0.01)
    pts = RNG.uniform(-5000, 5000, (3, 100))
    back = ecef_to_enu(*enu_to_ecef(*pts, lon0, lat0, h0), lon0, lat0, h0)
    assert np.max(np.abs(np.array(back) - pts)) < 1e-8
    # against pyproj's topocentric conversion
    topo = pyproj.Transformer.from_pipeline(
        f"+proj=pipeline +step +proj=cart +ellps=WGS84 +step +proj=topocentric +ellps=WGS84 "
        f"+lon_0={lon0} +lat_0={lat0} +h_0={h0}"
    )
    lon = lon0 + RNG.uniform(-0.1, 0.1, 50)
    lat = lat0 + RNG.uniform(-0.1, 0.1, 50)
    h = RNG.uniform(0, 3000, 50)
    er, nr, ur = topo.transform(np.radians(lon), np.radians(lat), h, radians=True)
    frame = LocalEnuFrame(lon0, lat0, h0)
    e, n, u = frame.from_geodetic(lon, lat, h)
    assert np.max(np.abs(np.array([e - er, n - nr, u - ur]))) < 1e-6


def test_frames_round_trip_and_protocol():
    eov = "EPSG:23700"
    pf = ProjectedFrame(eov)
    ef = LocalEnuFrame.centred_on([650_000.0, 652_000.0], [240_000.0, 242_000.0], [100.0, 200.0], eov)
    assert isinstance(pf, GroundFrame) and isinstance(ef, GroundFrame)
    assert ef.h0 == pytest.approx(150.0)
    x = 651_000.0 + RNG.uniform(-3000, 3000, 50)
    y = 241_000.0 + RNG.uniform(-3000, 3000, 50)
    z = RNG.uniform(0, 500, 50)
    for f in (pf, ef):
        back = f.to_crs(*f.from_crs(x, y, z, eov), eov)
        assert np.max(np.abs(np.array(back) - [x, y, z])) < 1e-3
        lon, lat, h = f.to_geodetic(*f.from_geodetic(19.1, 47.5, 300.0))
        # ENU is exact; WGS84 ↔ EOV goes through PROJ's approximate Helmert inverse (≈ 0.4 mm)
        tol = 1e-11 if f is ef else 1e-8
        assert (lon, lat, h) == pytest.approx((19.1, 47.5, 300.0), abs=tol)
    # projected frame: identity for its own CRS, heights pass through
    assert np.allclose(pf.from_crs(x, y, z, eov), [x, y, z], atol=0, rtol=0)
    # the ENU centre is (0, 0, 0)
    cx, cy, cz = ef.from_crs([651_000.0], [241_000.0], [150.0], eov)
    assert np.allclose([cx, cy, cz], 0.0, atol=1e-6)
    with pytest.raises(InputError, match="not a projected CRS"):
        ProjectedFrame("EPSG:4326")
    with pytest.raises(InputError, match="ENU origin"):
        LocalEnuFrame(19.0, 95.0, 0.0)


def test_projected_derivatives_mercator_formula_and_factors():
    """Web Mercator: X = Rλ, Y = R ln tan(π/4 + φ/2) ⇒ ∂X/∂λ = R·π/180, ∂Y/∂φ = R/cos φ·π/180."""
    r = 6378137.0
    lat = np.array([0.0, 30.0, 47.5, 60.0])
    d = projected_derivatives("EPSG:3857", np.array([19.0, 0.0, -70.0, 100.0]), lat)
    k = np.pi / 180
    assert d.shape == (4, 2, 2)
    assert np.allclose(d[:, 0, 1], r * k, rtol=1e-9)
    assert np.allclose(d[:, 1, 0], r * k / np.cos(np.radians(lat)), rtol=1e-8)
    assert np.allclose(d[:, 0, 0], 0.0, atol=1e-4) and np.allclose(d[:, 1, 1], 0.0, atol=1e-4)
    # a conformal, rotated case (EOV) against PROJ's analytic partial derivatives
    lon, lat = 17.5, 46.6
    d = projected_derivatives("EPSG:23700", lon, lat, geodetic_crs="EPSG:4237")
    f = pyproj.Proj("EPSG:23700").get_factors(lon, lat)
    assert d.shape == (2, 2)
    ref = np.array([[f.dx_dphi, f.dx_dlam], [f.dy_dphi, f.dy_dlam]]) * k * r_major("EPSG:23700")
    assert np.allclose(d, ref, rtol=1e-6)
    with pytest.raises(InputError):
        projected_derivatives("EPSG:32634", 19.0, 91.0)


def r_major(crs) -> float:
    return pyproj.CRS(crs).ellipsoid.semi_major_metre


def test_height_converter_against_nga_egm96_test_values():
    """NGA's published EGM96 test points (lat, lon E, N m) from the EGM96 distribution."""
    pts = [
        (38.6281550, 269.7791550, -31.628),
        (-14.6212170, 305.0211140, -2.969),
        (46.8743190, 102.4487290, -43.575),
        (-23.6174460, 133.8747120, 15.871),
        (38.6254730, 359.9995000, 50.066),
        (-0.4667440, 0.0023000, 17.329),
    ]
    hc = HeightConverter()
    lat = np.array([p[0] for p in pts])
    lon = (np.array([p[1] for p in pts]) + 180) % 360 - 180
    n_ref = np.array([p[2] for p in pts])
    n = hc.geoid_undulation(lon, lat)
    print("\nEGM96 N − NGA test values (m):", np.round(n - n_ref, 3))
    assert np.max(np.abs(n - n_ref)) < 0.1  # bilinear 15' grid vs the point values
    h = hc.orthometric_to_ellipsoidal(lon, lat, 100.0)
    assert np.allclose(h, 100.0 + n) and np.allclose(hc.ellipsoidal_to_orthometric(lon, lat, h), 100.0)
    # same as PROJ's own EGM96 height CRS → ellipsoidal
    t = pyproj.Transformer.from_crs("EPSG:4326+5773", "EPSG:4979", always_xy=True)
    _, _, h2 = t.transform(lon, lat, np.full(len(lon), 100.0))
    assert np.max(np.abs(h2 - h)) < 1e-3


def test_height_converter_missing_grid():
    with pytest.raises(InputError, match="geoid grid 'no_such_geoid.gtx' was not found"):
        HeightConverter("no_such_geoid.gtx")


def _searched_folders(message: str) -> list[str]:
    m = re.search(r"\(searched (.*?)\)\. ", message)
    assert m, message
    return m.group(1).split("; ")


def test_height_converter_missing_grid_when_pyproj_has_no_data_dir(monkeypatch):
    """In a venv without the `proj` program (proj-bin) on PATH, pyproj's get_data_dir() raises
    DataDirError: the error stays an InputError that names real PROJ data folders."""

    def no_data_dir():
        raise DataDirError("Valid PROJ data directory not found.")

    monkeypatch.setattr(pyproj.datadir, "get_data_dir", no_data_dir)
    with pytest.raises(InputError, match="geoid grid 'no_such_geoid.gtx' was not found") as exc:
        HeightConverter("no_such_geoid.gtx")
    searched = _searched_folders(str(exc.value))
    assert any(os.path.exists(os.path.join(d, "proj.db")) for d in searched), searched


def test_height_converter_missing_grid_without_proj_program(tmp_path):
    """The same in a child process of this Python with PATH free of `proj` and PROJ_DATA/PROJ_LIB unset
    (a fresh machine with only the Makefile's packages): an InputError, and EGM96 still works."""
    env = {k: v for k, v in os.environ.items() if k not in ("PROJ_DATA", "PROJ_LIB")}
    env["PATH"] = os.pathsep.join(
        d for d in env.get("PATH", "").split(os.pathsep) if d and not os.path.exists(os.path.join(d, "proj"))
    )
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    code = (
        "from core.errors import InputError\n"
        "from core.geodesy import HeightConverter\n"
        "print('N', round(float(HeightConverter().geoid_undulation(19.0, 47.0)), 2))\n"
        "try:\n"
        "    HeightConverter('no_such_geoid.gtx')\n"
        "except InputError as e:\n"
        "    print('InputError', e)\n"
    )
    out = subprocess.run(
        [sys.executable, "-W", "ignore", "-c", code],
        cwd=root,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    # EGM96 undulation at 19° E 47° N (Hungary) is about +43.7 m
    assert abs(float(lines[0].split()[1]) - 43.7) < 0.1, out.stdout
    assert lines[1].startswith("InputError The geoid grid 'no_such_geoid.gtx' was not found"), out.stdout
    assert any(os.path.exists(os.path.join(d, "proj.db")) for d in _searched_folders(lines[1]))


def test_enu_origin_off_the_earth_says_to_check_the_crs():
    """UTM metres declared as EPSG:4326 (Generate RPC VRT from files, GCP_CRS wrong) make an
    origin at 'lat 5 249 979°': the message says what to check (regression: 'Invalid ENU origin')."""
    with pytest.raises(InputError, match="in the CRS they are declared in"):
        LocalEnuFrame(419870.54, 5249979.32, 297.9)
