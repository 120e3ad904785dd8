"""Synthetic IRS-1C LISS-III-like push-broom scene (metadata document) for tests, docs and benches.

A circular Keplerian orbit (≈ 817 km, inclination ≈ 98.7°, descending pass, sun-synchronous
node placed so the scene centre passes over the chosen point at ≈ 10:30 local solar time),
a 6000-detector line with a 23.5 m GSD (IFOV = GSD / altitude), a line period matching the
ground-track speed, and a smooth attitude (bias + linear drift + small quadratic term).
The output is a document in the format of docs/pushbroom-format.md; read it with
`core.pushbroom.metadata.pushbroom_from_dict`.
"""

from __future__ import annotations

import datetime as _dt
import math

import numpy as np

from core.pushbroom.model import geodetic_to_ecef, greenwich_sidereal_deg_from_j0, julian_day_0, parse_utc

MU_EARTH_M3_S2 = 3.986004418e14


def circular_orbit_state(t_s, radius_m, inclination_rad, raan_rad, u0_rad, t0_s):
    """ECI position and velocity (m, m/s) on a circular orbit, argument of latitude u0 at t0."""
    n = math.sqrt(MU_EARTH_M3_S2 / radius_m**3)
    u = u0_rad + n * (np.asarray(t_s, dtype=float) - t0_s)
    co, so = math.cos(raan_rad), math.sin(raan_rad)
    ci, si = math.cos(inclination_rad), math.sin(inclination_rad)
    cu, su = np.cos(u), np.sin(u)
    r = radius_m * np.stack([co * cu - so * su * ci, so * cu + co * su * ci, su * si], axis=-1)
    v = radius_m * n * np.stack([-co * su - so * cu * ci, -so * su + co * cu * ci, cu * si], axis=-1)
    return r, v


def _sidereal_deg(epoch: _dt.datetime, t_s: float) -> float:
    t = epoch + _dt.timedelta(seconds=t_s)
    ut = t.hour + t.minute / 60 + (t.second + t.microsecond * 1e-6) / 3600
    return float(greenwich_sidereal_deg_from_j0(julian_day_0(t.year, t.month, t.day), ut))


def synthetic_liss3_document(
    lines: int = 4000,
    samples: int = 6000,
    altitude_m: float = 817e3,
    inclination_deg: float = 98.69,
    gsd_m: float = 23.5,
    centre_lon_deg: float = 19.0,
    centre_lat_deg: float = 47.5,
    epoch_utc: str = "1996-03-15T09:13:30.000Z",
    margin_s: float = 20.0,
    ephemeris_step_s: float = 2.0,
    attitude_step_s: float = 0.25,
    attitude_deg: tuple = ((0.05, 2e-4, 1e-6), (-0.03, -1e-4, -2e-6), (0.02, 5e-5, 1e-6)),
    alignment_deg: tuple = (0.01, -0.005, 0.02),
    ascending: bool = False,
) -> dict:
    """The metadata document of a synthetic scene.

    attitude_deg: for roll, pitch, yaw, (bias °, drift °/s, quadratic °/s²) about the scene centre time.
    The epoch is the UTC time of t = 0; the first line is imaged margin_s later, and the ephemeris
    and attitude samples cover margin_s before and after the image.
    """
    epoch = parse_utc(epoch_utc)
    # altitude above the ellipsoid at the scene centre
    radius = float(np.linalg.norm(geodetic_to_ecef(centre_lon_deg, centre_lat_deg, 0.0))) + altitude_m
    inc = math.radians(inclination_deg)
    v_orbit = math.sqrt(MU_EARTH_M3_S2 / radius)
    ground_speed = v_orbit * (radius - altitude_m) / radius
    line_period = gsd_m / ground_speed
    ifov = gsd_m / altitude_m

    first = margin_s
    t_centre = first + (lines / 2.0 - 0.5) * line_period
    t_end = first + lines * line_period + margin_s
    lat_c = math.radians(centre_lat_deg)
    s = math.sin(lat_c) / math.sin(inc)
    u_c = math.asin(max(-1.0, min(1.0, s)))
    if not ascending:
        u_c = math.pi - u_c
    theta_c = math.radians(_sidereal_deg(epoch, t_centre))
    raan = math.radians(centre_lon_deg) + theta_c - math.atan2(math.cos(inc) * math.sin(u_c), math.cos(u_c))

    t_eph = np.arange(0.0, t_end + ephemeris_step_s, ephemeris_step_s)
    r, v = circular_orbit_state(t_eph, radius, inc, raan, u_c, t_centre)
    t_att = np.arange(0.0, t_end + attitude_step_s, attitude_step_s)
    tau = t_att - t_centre
    ang = [c[0] + c[1] * tau + c[2] * tau**2 for c in attitude_deg]

    return {
        "format": "rpcortho-pushbroom",
        "version": 1,
        "mission": {"satellite": "IRS-1C (synthetic)", "sensor": "LISS-III", "scene_id": "SYNTH-0001"},
        "image": {"lines": int(lines), "samples": int(samples)},
        "timing": {
            "epoch_utc": epoch.strftime("%Y-%m-%dT%H:%M:%S.%fZ"),
            "first_line_time_s": first,
            "line_period_s": line_period,
        },
        "sensor": {
            "detectors": int(samples),
            "ifov_urad": ifov * 1e6,
            "centre_detector": (samples - 1) / 2.0,
            "along_track_angle_deg": 0.0,
        },
        "alignment_deg": dict(zip(("roll", "pitch", "yaw"), map(float, alignment_deg))),
        "ephemeris": {
            "frame": "ECI (true of date; ECEF = Rz(θG)·ECI)",
            "interpolation": "lagrange",
            "points": 8,
            "samples": [
                {"t_s": float(t), "position_m": [float(x) for x in p], "velocity_m_s": [float(x) for x in q]}
                for t, p, q in zip(t_eph, r, v)
            ],
        },
        "attitude": {
            "convention": "body → orbital, R = Rz(yaw)·Ry(pitch)·Rx(roll)",
            "interpolation": "lagrange",
            "points": 4,
            "samples": [
                {"t_s": float(t), "roll_deg": float(a), "pitch_deg": float(b), "yaw_deg": float(c)}
                for t, a, b, c in zip(t_att, *ang)
            ],
        },
        "orbit_truth": {
            "radius_m": radius,
            "inclination_deg": inclination_deg,
            "raan_deg": math.degrees(raan) % 360.0,
            "argument_of_latitude_deg": math.degrees(u_c),
            "at_t_s": t_centre,
        },
    }


def synthetic_liss3_model(**kwargs):
    """The PushbroomModel of `synthetic_liss3_document(**kwargs)`."""
    from core.pushbroom.metadata import pushbroom_from_dict

    return pushbroom_from_dict(synthetic_liss3_document(**kwargs))
