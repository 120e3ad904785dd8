"""Push-broom LOS model: sidereal angle, geodesy, frames, interpolation, round trip, bad input."""

from __future__ import annotations

import copy
import datetime as dt
import math

import numpy as np
import pyproj
import pytest

from core.errors import SensorModelError
from core.pushbroom.metadata import pushbroom_from_dict
from core.pushbroom.model import (
    WGS84_A,
    WGS84_B,
    ecef_to_geodetic,
    geodetic_to_ecef,
    greenwich_sidereal_deg,
    julian_day_0,
    sidereal_angle_rad,
)
from core.sensor import SensorModel
from tests.synthetic.pushbroom_scene import circular_orbit_state

UTC = dt.timezone.utc


# ----------------------------------------------------------- sidereal angle


def test_curtis_example_5_6_tokyo():
    """Curtis, Orbital Mechanics for Engineering Students, Example 5.6: 2004-03-03 04:30 UT."""
    j0 = julian_day_0(2004, 3, 3)
    assert j0 == 2453067.5
    t0 = (j0 - 2451545.0) / 36525.0
    assert t0 == pytest.approx(0.041683778, abs=1e-9)
    theta_g = greenwich_sidereal_deg(2004, 3, 3, 4.5)
    assert round(theta_g, 2) == 228.79
    theta_g0 = greenwich_sidereal_deg(2004, 3, 3, 0.0)
    assert round(theta_g0, 2) == 161.11  # the example: 1601.1° reduced to [0, 360)
    # the example's local sidereal time of Tokyo, 139.78° E, from the rounded θG
    assert round((round(theta_g, 2) + 139.78) % 360.0, 2) == 8.57


def _gmst_iau1982_deg(t: dt.datetime) -> float:
    """IAU 1982 GMST (Vallado eq. 3-47), Julian date from the proleptic Gregorian ordinal."""
    day = dt.datetime(t.year, t.month, t.day, tzinfo=UTC)
    frac = (t - day).total_seconds() / 86400.0
    jd = t.toordinal() + 1721424.5 + frac
    tu = (jd - 2451545.0) / 36525.0
    sec = 67310.54841 + (876600.0 * 3600.0 + 8640184.812866) * tu + 0.093104 * tu**2 - 6.2e-6 * tu**3
    return (sec / 240.0) % 360.0


def test_sidereal_angle_agrees_with_iau1982_over_1901_2099():
    rng = np.random.default_rng(7)
    start = dt.datetime(1901, 1, 1, tzinfo=UTC)
    span_s = (dt.datetime(2099, 12, 31, 23, 59, 59, tzinfo=UTC) - start).total_seconds()
    worst = 0.0
    for s in rng.uniform(0.0, span_s, 400):
        t = start + dt.timedelta(seconds=float(s))
        ours = math.degrees(float(sidereal_angle_rad(t, 0.0)))
        diff = (ours - _gmst_iau1982_deg(t) + 180.0) % 360.0 - 180.0
        worst = max(worst, abs(diff))
    assert worst < 0.005, worst
    # both ends of the range, and an offset across midnight and across a year end
    for t in (dt.datetime(1901, 1, 1, 0, 0, 1, tzinfo=UTC), dt.datetime(2099, 12, 31, 23, 59, tzinfo=UTC)):
        diff = (math.degrees(float(sidereal_angle_rad(t, 0.0))) - _gmst_iau1982_deg(t) + 180) % 360 - 180
        assert abs(diff) < 0.005
    epoch = dt.datetime(1999, 12, 31, 23, 59, 50, tzinfo=UTC)
    later = math.degrees(float(sidereal_angle_rad(epoch, 20.0)))
    diff = (later - _gmst_iau1982_deg(epoch + dt.timedelta(seconds=20)) + 180) % 360 - 180
    assert abs(diff) < 0.005


@pytest.mark.parametrize("year", [1900, 2100, 1850])
def test_sidereal_angle_refuses_dates_outside_1901_2099(year):
    with pytest.raises(SensorModelError, match="1901–2099"):
        julian_day_0(year, 6, 1)
    with pytest.raises(SensorModelError, match="1901–2099"):
        sidereal_angle_rad(dt.datetime(year, 6, 1, tzinfo=UTC), 0.0)


# --------------------------------------------------------------- geodesy


def test_geodesy_matches_pyproj():
    rng = np.random.default_rng(3)
    lon = rng.uniform(-180, 180, 500)
    lat = rng.uniform(-89.9, 89.9, 500)
    h = rng.uniform(-500, 900e3, 500)
    tr = pyproj.Transformer.from_crs("EPSG:4979", "EPSG:4978", always_xy=True)
    x, y, z = tr.transform(lon, lat, h)
    p = geodetic_to_ecef(lon, lat, h)
    assert np.max(np.abs(p - np.c_[x, y, z])) < 1e-6
    lon2, lat2, h2 = ecef_to_geodetic(np.c_[x, y, z])
    assert np.max(np.abs(lon2 - lon)) < 1e-11
    assert np.max(np.abs(lat2 - lat)) < 1e-11
    assert np.max(np.abs(h2 - h)) < 1e-6


# -------------------------------------------------- synthetic scene truth


def test_synthetic_scene_is_liss3_like(doc, model):
    assert isinstance(model, SensorModel)
    assert (model.width, model.height) == (6000, 4000)
    truth = doc["orbit_truth"]
    r = np.array([s["position_m"] for s in doc["ephemeris"]["samples"]])
    v = np.array([s["velocity_m_s"] for s in doc["ephemeris"]["samples"]])
    n = np.cross(r, v)
    inc = np.degrees(np.arccos(n[:, 2] / np.linalg.norm(n, axis=1)))
    assert np.allclose(inc, 98.69, atol=1e-9)
    assert np.allclose(np.linalg.norm(r, axis=1), truth["radius_m"], rtol=1e-12)
    lon, lat, alt = ecef_to_geodetic(r[len(r) // 2])
    assert 800e3 < alt < 835e3
    gsd_across, gsd_along = model.ground_sample_distance_m(0.0)
    assert gsd_across == pytest.approx(23.5, rel=0.01)
    assert gsd_along == pytest.approx(23.5, rel=0.02)
    # descending pass, not mirrored: first line north of the last, columns increase eastward
    lon_fp, lat_fp = model.pixel_to_ground(np.array([0.0, 6000.0, 0.0]), np.array([0.0, 0.0, 4000.0]), 0.0)
    assert lat_fp[0] > lat_fp[2] and lon_fp[1] > lon_fp[0]
    assert abs(np.mean(lat_fp) - 47.5) < 1.0 and abs(np.mean(lon_fp) - 19.0) < 1.0


def _true_orbit(truth: dict, t):
    """ECI (r, v) at times t on the analytic circular orbit the synthetic scene was made from."""
    return circular_orbit_state(
        t,
        truth["radius_m"],
        math.radians(truth["inclination_deg"]),
        math.radians(truth["raan_deg"]),
        math.radians(truth["argument_of_latitude_deg"]),
        truth["at_t_s"],
    )


def test_ephemeris_interpolation_against_the_analytic_orbit(doc, model):
    truth = doc["orbit_truth"]
    t = np.linspace(model.ephemeris.times_s[0], model.ephemeris.times_s[-1], 301)
    r_true, v_true = _true_orbit(truth, t)
    r, v = model.ephemeris.interpolate(t)
    assert np.max(np.linalg.norm(r - r_true, axis=1)) < 1e-4  # metres
    assert np.max(np.linalg.norm(v - v_true, axis=1)) < 1e-6  # m/s


def _nadir_doc(doc, roll_deg=0.0):
    d = copy.deepcopy(doc)
    d["alignment_deg"] = {"roll": 0.0, "pitch": 0.0, "yaw": 0.0}
    for s in d["attitude"]["samples"]:
        s["roll_deg"], s["pitch_deg"], s["yaw_deg"] = roll_deg, 0.0, 0.0
    return d


def test_boresight_points_to_the_earth_centre_and_detectors_fan_by_ifov(doc):
    """Zero attitude: the boresight is −r (geocentric nadir); detector rays are IFOV apart."""
    m = pushbroom_from_dict(_nadir_doc(doc))
    truth = doc["orbit_truth"]
    row = np.array([0.5, 2000.5, 3999.5])
    t = m.row_to_time(row)
    r_eci, _ = _true_orbit(truth, t)
    theta = np.radians([_gmst_iau1982_deg(m.epoch + dt.timedelta(seconds=float(x))) for x in t])
    c, s = np.cos(theta), np.sin(theta)
    r_ecef = np.stack([c * r_eci[:, 0] + s * r_eci[:, 1], -s * r_eci[:, 0] + c * r_eci[:, 1], r_eci[:, 2]], 1)
    k = 1.0 / np.sqrt((r_ecef[:, 0] ** 2 + r_ecef[:, 1] ** 2) / WGS84_A**2 + r_ecef[:, 2] ** 2 / WGS84_B**2)
    expected = r_ecef * k[:, None]
    centre_col = m.sensor.centre_detector + 0.5
    lon, lat = m.pixel_to_ground(np.full(3, centre_col), row, 0.0)
    got = geodetic_to_ecef(lon, lat, 0.0)
    # IAU 1982 and Curtis differ by < 1e-5° here: ~1 m at the ground radius
    assert np.max(np.linalg.norm(got - expected, axis=1)) < 2.0
    _, u = m.line_of_sight(np.array([centre_col, centre_col + 1000.0]), np.array([2000.5, 2000.5]))
    angle = math.acos(float(np.dot(u[0], u[1])))
    assert angle == pytest.approx(1000 * m.sensor.ifov_rad, rel=1e-9)


def test_roll_by_k_ifov_shifts_the_image_by_k_detectors(doc):
    base = pushbroom_from_dict(_nadir_doc(doc))
    k = 10
    rolled = pushbroom_from_dict(_nadir_doc(doc, roll_deg=math.degrees(k * base.sensor.ifov_rad)))
    col = np.array([100.5, 3000.5, 5800.5])
    row = np.array([10.5, 2000.5, 3900.5])
    lon1, lat1 = rolled.pixel_to_ground(col, row, 300.0)
    lon0, lat0 = base.pixel_to_ground(col + k, row, 300.0)
    d = geodetic_to_ecef(lon1, lat1, 300.0) - geodetic_to_ecef(lon0, lat0, 300.0)
    assert np.max(np.linalg.norm(d, axis=1)) < 1e-3


def test_ground_point_lies_at_the_requested_height(model):
    col, row = np.meshgrid(np.linspace(0, 6000, 7), np.linspace(0, 4000, 5))
    for h in (-400.0, 0.0, 4500.0):
        lon, lat = model.pixel_to_ground(col, row, h)
        s, u = model.line_of_sight(col, row)
        p = geodetic_to_ecef(lon, lat, h)
        # the point is on the ray ...
        w = p - s
        off = np.linalg.norm(np.cross(w, u), axis=-1)
        assert np.max(off) < 1e-4
        # ... at the exact ellipsoidal height (independently: pyproj)
        tr = pyproj.Transformer.from_crs("EPSG:4978", "EPSG:4979", always_xy=True)
        _, _, hh = tr.transform(p[..., 0], p[..., 1], p[..., 2])
        assert np.max(np.abs(hh - h)) < 1e-5


# ----------------------------------------------------------- round trip


def test_round_trip_image_ground_image_whole_scene_and_height_range(model):
    col, row, h = np.meshgrid(
        np.linspace(0.0, 6000.0, 31), np.linspace(0.0, 4000.0, 21), np.linspace(-500.0, 5000.0, 6)
    )
    lon, lat = model.pixel_to_ground(col, row, h)
    assert np.all(np.isfinite(lon))
    col2, row2 = model.ground_to_pixel(lon, lat, h)
    err = np.hypot(col2 - col, row2 - row)
    assert np.all(np.isfinite(err))
    assert np.max(err) < 1e-4, np.max(err)


def test_ground_to_pixel_outside_coverage_is_nan(model):
    lon, lat = model.pixel_to_ground(3000.0, 2000.0, 0.0)
    col, row = model.ground_to_pixel(lon + 5.0, lat + 5.0, 0.0)  # hundreds of km away along track
    assert np.isnan(col) and np.isnan(row)


# ------------------------------------------------------------ bad input


def _with(doc, fn):
    d = copy.deepcopy(doc)
    fn(d)
    return d


def test_ephemeris_not_covering_the_image_is_refused(doc):
    def cut(d):
        d["ephemeris"]["samples"] = [s for s in d["ephemeris"]["samples"] if s["t_s"] < 30.0]

    with pytest.raises(SensorModelError, match="ephemeris covers .* the image spans"):
        pushbroom_from_dict(_with(doc, cut))


def test_attitude_not_covering_the_image_is_refused(doc):
    def cut(d):
        d["attitude"]["samples"] = [s for s in d["attitude"]["samples"] if s["t_s"] > 25.0]

    with pytest.raises(SensorModelError, match="attitude covers .* the image spans"):
        pushbroom_from_dict(_with(doc, cut))


@pytest.mark.parametrize("series", ["ephemeris", "attitude"])
def test_non_monotonic_times_are_refused(doc, series):
    def swap(d):
        s = d[series]["samples"]
        s[3], s[4] = s[4], s[3]

    with pytest.raises(SensorModelError, match="not strictly increasing"):
        pushbroom_from_dict(_with(doc, swap))

    def dup(d):
        d[series]["samples"][5]["t_s"] = d[series]["samples"][4]["t_s"]

    with pytest.raises(SensorModelError, match="not strictly increasing"):
        pushbroom_from_dict(_with(doc, dup))


def test_ray_missing_the_earth(doc):
    m = pushbroom_from_dict(_nadir_doc(doc, roll_deg=70.0))  # Earth's limb is ~63° off nadir at 817 km
    lon, lat = m.pixel_to_ground(np.array([0.5, 5999.5]), np.array([10.5, 10.5]), 0.0)
    assert np.all(np.isnan(lon)) and np.all(np.isnan(lat))
    with pytest.raises(SensorModelError, match="misses the Earth"):
        m.pixel_to_ground_checked(np.array([0.5]), np.array([10.5]), 0.0)
    with pytest.raises(SensorModelError, match="misses the Earth"):
        m.footprint(0.0)


@pytest.mark.parametrize("epoch", ["1899-12-31T23:00:00Z", "2100-01-01T00:00:10Z", "2099-12-31T23:59:30Z"])
def test_dates_outside_1901_2099_are_refused(doc, epoch):
    # the last case starts in 2099 but its ephemeris runs into 2100
    d = _with(doc, lambda d: d["timing"].__setitem__("epoch_utc", epoch))
    with pytest.raises(SensorModelError, match="outside 1901–2099"):
        pushbroom_from_dict(d)


def test_sidereal_angle_far_time_offsets_are_a_sensor_model_error():
    """Found by the reader fuzz: ephemeris times of 5.6e301 s raised OverflowError from
    datetime.timedelta instead of the error naming the validity range."""
    import datetime as dt

    from core.errors import SensorModelError
    from core.pushbroom.model import sidereal_angle_rad

    epoch = dt.datetime(1996, 3, 15, 9, 13, 30, tzinfo=dt.timezone.utc)
    for t in (5.6e301, -1e12, float("nan")):
        with pytest.raises(SensorModelError, match="1901"):
            sidereal_angle_rad(epoch, np.array([0.0, t]))
    assert np.isfinite(sidereal_angle_rad(epoch, np.array([0.0, 86400.0 * 365]))).all()
