"""Push-broom metadata JSON: reading, validation messages, writing."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from core.errors import SensorModelError
from core.pushbroom.metadata import pushbroom_from_dict, read_pushbroom, write_pushbroom
from tests.synthetic.pushbroom_scene import synthetic_liss3_document


@pytest.fixture(scope="module")
def doc():
    return synthetic_liss3_document(lines=1200, samples=2000)


def _broken(doc, fn):
    d = copy.deepcopy(doc)
    fn(d)
    return d


def test_write_and_read_back(doc, tmp_path):
    path = str(tmp_path / "scene.json")
    write_pushbroom(doc, path)
    m = read_pushbroom(path)
    assert (m.width, m.height) == (2000, 1200)
    assert m.name.startswith("IRS-1C")
    ref = pushbroom_from_dict(doc)
    c, r = np.array([0.0, 1000.0, 2000.0]), np.array([0.0, 600.0, 1200.0])
    assert np.array_equal(
        np.array(m.pixel_to_ground(c, r, 250.0)), np.array(ref.pixel_to_ground(c, r, 250.0))
    )
    with pytest.raises(SensorModelError, match="exists"):
        write_pushbroom(doc, path)
    write_pushbroom(doc, path, overwrite=True)


def test_focal_plane_form_equals_the_ifov_form_near_the_centre(doc):
    """focal_length_mm + detector_pitch_um with pitch/f = IFOV: same geometry to second order."""
    ifov = doc["sensor"]["ifov_urad"] * 1e-6
    d = _broken(doc, lambda d: d["sensor"].pop("ifov_urad"))
    d["sensor"]["focal_length_mm"] = 10e-3 / ifov  # 10 µm pitch
    d["sensor"]["detector_pitch_um"] = 10.0
    a, b = pushbroom_from_dict(doc), pushbroom_from_dict(d)
    lon_a, lat_a = a.pixel_to_ground(1000.5, 600.5, 0.0)
    lon_b, lat_b = b.pixel_to_ground(1000.5, 600.5, 0.0)
    assert abs(lon_a - lon_b) < 1e-9 and abs(lat_a - lat_b) < 1e-9
    # at the edge the tangent and the angle differ: (ψ³/3)/IFOV of a detector
    col_a, _ = a.ground_to_pixel(*a.pixel_to_ground(0.5, 600.5, 0.0), 0.0)
    col_b, _ = b.ground_to_pixel(*a.pixel_to_ground(0.5, 600.5, 0.0), 0.0)
    psi = 999.5 * ifov
    assert abs(abs(col_b - col_a) - (psi**3 / 3) / ifov) < 0.01


def _position(v):
    return lambda d: d["ephemeris"]["samples"][2].__setitem__("position_m", v)


def _line_times(doc, jump=0.0):
    t = doc["timing"]
    times = [t["first_line_time_s"] + i * t["line_period_s"] for i in range(doc["image"]["lines"])]
    half = len(times) // 2
    times = times[:half] + [x + jump for x in times[half:]]  # a line-rate hiccup half-way
    d = copy.deepcopy(doc)
    d["timing"].pop("line_period_s")
    d["timing"]["line_times_s"] = times
    return d


def test_per_line_times(doc):
    uniform = pushbroom_from_dict(doc)
    table = pushbroom_from_dict(_line_times(doc))
    c, r = np.array([0.0, 700.3, 2000.0, 1500.0]), np.array([0.0, 333.7, 1200.0, -40.0])
    a, b = uniform.pixel_to_ground(c, r, 100.0), table.pixel_to_ground(c, r, 100.0)
    assert np.max(np.abs(np.array(a) - np.array(b))) < 1e-10
    jumpy = pushbroom_from_dict(_line_times(doc, jump=0.3 * doc["timing"]["line_period_s"]))
    col, row = np.meshgrid(np.linspace(0, 2000, 9), np.linspace(0, 1200, 25))
    lon, lat = jumpy.pixel_to_ground(col, row, 500.0)
    col2, row2 = jumpy.ground_to_pixel(lon, lat, 500.0)
    assert np.max(np.hypot(col2 - col, row2 - row)) < 1e-4
    # the later half of the image is imaged 0.3 line periods later: shifted along track
    lon_u, lat_u = uniform.pixel_to_ground(1000.0, 900.5, 500.0)
    lon_j, lat_j = jumpy.pixel_to_ground(1000.0, 900.5, 500.0)
    lon_u2, lat_u2 = uniform.pixel_to_ground(1000.0, 900.8, 500.0)
    assert abs(lat_j - lat_u2) < 1e-9 and abs(lat_j - lat_u) > 1e-6


def test_bad_line_times(doc):
    d = _line_times(doc)
    d["timing"]["line_times_s"] = d["timing"]["line_times_s"][:-1]
    with pytest.raises(SensorModelError, match="one time per line"):
        pushbroom_from_dict(d)
    d = _line_times(doc)
    d["timing"]["line_times_s"][10] = d["timing"]["line_times_s"][9]
    with pytest.raises(SensorModelError, match="not strictly increasing"):
        pushbroom_from_dict(d)


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda d: d.__setitem__("format", "something"), "'format' must be"),
        (lambda d: d.__setitem__("version", 99), "newer than this plugin"),
        (lambda d: d["image"].pop("lines"), "missing key 'image.lines'"),
        (lambda d: d["image"].__setitem__("samples", 1999), "2000 detectors but the image has 1999"),
        (lambda d: d["timing"].__setitem__("epoch_utc", "15/03/1996"), "not an ISO-8601 time"),
        (lambda d: d["timing"].__setitem__("line_period_s", -1.0), "line_period_s"),
        (lambda d: d["timing"].pop("line_period_s"), "line_period_s"),
        (lambda d: d["sensor"].pop("ifov_urad"), "give ifov_urad, or focal_length_mm"),
        (lambda d: d["sensor"].__setitem__("ifov_urad", 28760.0), "not plausible"),
        (_position([1.0, 2.0]), "list of 3 finite"),
        (
            lambda d: d["ephemeris"]["samples"][2].__setitem__("position_m", [7e6, 0.0, float("nan")]),
            "finite",
        ),
        (
            lambda d: d["ephemeris"]["samples"][2].__setitem__("position_m", [1e3, 0.0, 0.0]),
            "inside the Earth",
        ),
        (lambda d: d["ephemeris"]["samples"][2].pop("velocity_m_s"), "velocity_m_s"),
        (lambda d: d["ephemeris"].__setitem__("interpolation", "spline"), "must be 'lagrange'"),
        (lambda d: d["ephemeris"].__setitem__("points", 200), "at least 200 are needed"),
        (lambda d: d["attitude"]["samples"][0].__setitem__("roll_deg", "0.1"), "finite number"),
        (lambda d: d["attitude"].__setitem__("samples", []), "empty"),
    ],
)
def test_bad_documents_name_the_problem(doc, mutate, message):
    with pytest.raises(SensorModelError, match=message):
        pushbroom_from_dict(_broken(doc, mutate))


def test_unreadable_files(tmp_path):
    with pytest.raises(SensorModelError, match="not found"):
        read_pushbroom(str(tmp_path / "missing.json"))
    bad = tmp_path / "bad.json"
    bad.write_text("{ not json")
    with pytest.raises(SensorModelError, match="invalid JSON at line 1"):
        read_pushbroom(str(bad))
    bad.write_text(json.dumps([1, 2]))
    with pytest.raises(SensorModelError, match="JSON object"):
        read_pushbroom(str(bad))
