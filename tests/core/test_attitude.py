"""Known exterior orientation conventions (core/frame/attitude.py) against independent truths:
ω-φ-κ = core/frame/exterior.rotation_matrix, φ-ω-κ and yaw-pitch-roll written out here, and
yaw measured from true north checked with pyproj's geodesic (the grid azimuth of the image's
top direction on the ground), which includes the meridian convergence."""

from __future__ import annotations

import math

import numpy as np
import pyproj
import pytest

from core.errors import InputError
from core.frame.attitude import (
    ANGLE_CONVENTIONS,
    angles_from_rotation_deg,
    known_exterior,
    rotation_from_angles,
)
from core.frame.exterior import rotation_matrix
from core.geodesy import LocalEnuFrame, ProjectedFrame

CRS = "EPSG:32634"


def test_omega_phi_kappa_is_the_collinearity_rotation():
    r = rotation_from_angles(1.5, -2.0, 33.0, "omega-phi-kappa")
    assert np.max(np.abs(r - rotation_matrix(*np.radians([1.5, -2.0, 33.0])))) < 1e-15


def test_phi_omega_kappa_applies_phi_first():
    o, p, k = np.radians([1.5, -2.0, 33.0])
    rx = rotation_matrix(o, 0, 0)
    ry = rotation_matrix(0, p, 0)
    rz = rotation_matrix(0, 0, k)
    assert np.max(np.abs(rotation_from_angles(1.5, -2.0, 33.0, "phi-omega-kappa") - ry @ rx @ rz)) < 1e-15


@pytest.mark.parametrize("convention", ANGLE_CONVENTIONS)
def test_angles_round_trip(convention):
    for a in [(0.0, 0.0, 0.0), (3.0, -4.0, 123.0), (-10.0, 7.5, -170.0)]:
        back = angles_from_rotation_deg(rotation_from_angles(*a, convention), convention)
        assert back == pytest.approx(a, abs=1e-10)


def test_yaw_pitch_roll_level_flight():
    """Heading north level: ω = φ = κ = 0 (image top to the north); heading east: κ = −90°;
    nose up (pitch > 0) turns the lens axis forward; right wing down (roll > 0) turns it left."""
    assert angles_from_rotation_deg(rotation_from_angles(0, 0, 0, "yaw-pitch-roll"), "opk") == pytest.approx(
        (0, 0, 0), abs=1e-12
    )
    assert angles_from_rotation_deg(rotation_from_angles(90, 0, 0, "ypr"), "opk")[2] == pytest.approx(-90.0)
    r = rotation_from_angles(0, 5.0, 0, "ypr")  # heading north, nose up
    view = -r[:, 2]  # the lens looks along −z of the camera
    assert view[1] > 0 and view[2] < 0  # looks down and forward (north)
    r = rotation_from_angles(0, 0, 5.0, "ypr")  # right wing (east) down
    view = -r[:, 2]
    assert view[0] < 0  # the lens axis swings to the west (left)


def test_yaw_from_true_north_includes_the_meridian_convergence():
    """At 23.5° E in UTM 34N (central meridian 21° E) grid north differs from true north by ≈ 1.8°;
    the image top of a level photo with yaw 30° must point along the grid azimuth of the geodesic
    leaving the camera's nadir at azimuth 30°."""
    to_map = pyproj.Transformer.from_crs("EPSG:4326", CRS, always_xy=True)
    lon, lat, h = 23.5, 47.2, 3000.0
    x, y = to_map.transform(lon, lat)
    eo = known_exterior(x, y, h, (30.0, 0.0, 0.0), "yaw-pitch-roll", ProjectedFrame(CRS), CRS)
    top = eo.rotation[:, 1]  # the image's +η direction in the grid frame
    lon2, lat2, _ = pyproj.Geod(ellps="WGS84").fwd(lon, lat, 30.0, 10.0)
    x2, y2 = to_map.transform(lon2, lat2)
    expected = math.degrees(math.atan2(x2 - x, y2 - y))
    measured = math.degrees(math.atan2(top[0], top[1]))
    assert abs(expected - 30.0) > 1.5  # the convergence is there
    assert measured == pytest.approx(expected, abs=1e-4)
    assert (eo.x0, eo.y0, eo.z0) == pytest.approx((x, y, h), abs=1e-9)


def test_omega_phi_kappa_in_an_enu_frame_carries_the_grid_axes():
    """The same known orientation in a local ENU frame: the image of a ground point is the same
    ray (up to the grid's scale) — the camera sees the ground point through the same pixel."""
    to_map = pyproj.Transformer.from_crs("EPSG:4326", CRS, always_xy=True)
    x, y = to_map.transform(23.5, 47.2)
    angles = (2.0, -1.0, 40.0)
    flat = known_exterior(x, y, 3000.0, angles, "opk", ProjectedFrame(CRS), CRS)
    enu = LocalEnuFrame.centred_on([x], [y], [300.0], CRS)
    rig = known_exterior(x, y, 3000.0, angles, "opk", enu, CRS)
    # the grid's +y direction at the camera, in ENU, is the rigorous R's image of flat R's +y
    gy = (
        np.array(enu.from_crs([x], [y + 1.0], [3000.0], CRS)).ravel()
        - np.array(enu.from_crs([x], [y], [3000.0], CRS)).ravel()
    )
    gy /= np.linalg.norm(gy)
    col_flat = flat.rotation[:, 2]  # lens axis in grid terms
    v_grid = np.array([np.dot(col_flat, [0, 1, 0])])
    v_enu = np.array([np.dot(rig.rotation[:, 2], gy)])
    assert v_enu == pytest.approx(v_grid, abs=1e-6)


def test_unknown_convention_names_the_field_and_the_photo():
    with pytest.raises(
        InputError, match=r"Unknown angle convention 'hpr' \(angle_convention of photo 12\.tif\)"
    ):
        known_exterior(0, 0, 1, (0, 0, 0), "hpr", ProjectedFrame(CRS), CRS, photo="12.tif")
    with pytest.raises(InputError, match=r"kappa_deg of photo 12\.tif is NaN"):
        known_exterior(
            400000, 5200000, 1000, (0, 0, float("nan")), "opk", ProjectedFrame(CRS), CRS, photo="12.tif"
        )
