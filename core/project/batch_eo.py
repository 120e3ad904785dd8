"""Known exterior orientations of a batch row → a `FramePhoto` in the table's projected CRS.

Object frame: `ProjectedFrame(crs)` — x, y the projected coordinates, z the height in the
table's datum — the frame in which an aerotriangulation's ω-φ-κ are given.

Angle conventions (degrees in the table, radians in code):

* ``opk``: ω, φ, κ of method.md §4 (Kraus): R = Rω·Rφ·Rκ turns camera-frame vectors (ξ right,
  η up in the image, z out of the back of the camera) into the object frame (east, north, up
  of the grid); ω = φ = κ = 0 is a vertical photo with its top (+η) to grid north.
* ``ypr``: yaw (heading), pitch, roll of a GNSS/IMU: aerospace Z-Y-X angles of the aircraft
  body (x forward, y right wing, z down) against the local level frame north-east-down —
  R_ned←body = Rz(yaw)·Ry(pitch)·Rx(roll); yaw clockwise from north seen from above, pitch
  nose up, roll right wing down. The camera is mounted looking down with its image top
  (+η) forward and +ξ to the right wing: camera → body = [[0,1,0],[1,0,0],[0,0,−1]]; no
  boresight misalignment and no lever arm (apply them before: the table gives the projection
  centre and the camera's attitude). Yaw is from *true* north; the grid's north differs by
  the meridian convergence at the photo, which is added (`true_north_azimuth_deg`).
  So R_object←camera = E·Rz(yaw + γ)·Ry(pitch)·Rx(roll)·B with E = B = [[0,1,0],[1,0,0],[0,0,−1]];
  level flight to north (0, 0, 0) is ω = φ = κ = 0, heading east (90°) is κ = −90°.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..frame.exterior import ExteriorOrientation, angles_from_rotation
from ..frame.interior import InteriorOrientation
from ..geodesy import crs_from_user, transformer

_SWAP = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
"""ENU ← NED, and camera → body (image top forward, ξ to the right wing, looking down)."""


def _rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def ypr_rotation(
    yaw_deg: float, pitch_deg: float, roll_deg: float, convergence_deg: float = 0.0
) -> np.ndarray:
    """R (object frame ← camera) of a yaw-pitch-roll attitude (degrees, module docstring);
    convergence_deg: the azimuth of true north in the grid (°, clockwise), added to the yaw."""
    y, p, r = (math.radians(v) for v in (yaw_deg + convergence_deg, pitch_deg, roll_deg))
    return _SWAP @ _rz(y) @ _ry(p) @ _rx(r) @ _SWAP


def true_north_azimuth_deg(crs, x: float, y: float) -> float:
    """Azimuth (°, clockwise from grid north) of the true north direction at (x, y) of a
    projected CRS: the meridian convergence, measured through PROJ (10 m along the meridian)."""
    crs = crs_from_user(crs)
    geo = crs.geodetic_crs
    fwd = transformer(crs, geo)
    inv = transformer(geo, crs)
    lon, lat = fwd.transform(x, y)
    x1, y1 = inv.transform(lon, lat + 1e-4)
    x0, y0 = inv.transform(lon, lat - 1e-4)
    az = math.degrees(math.atan2(x1 - x0, y1 - y0))
    if not math.isfinite(az):
        raise InputError(f"The point ({x}, {y}) lies outside the CRS's area: check the CRS and coordinates.")
    return az


def exterior_from_angles(
    x: float, y: float, z: float, angles_deg, convention: str, crs=None
) -> tuple[ExteriorOrientation, float]:
    """(ExteriorOrientation in the projected frame, the meridian convergence used in °: 0 for opk).

    crs: the projected CRS of x, y (needed for ypr, for the meridian convergence)."""
    a, b, c = (float(v) for v in angles_deg)
    if convention == "opk":
        return ExteriorOrientation(x, y, z, math.radians(a), math.radians(b), math.radians(c)), 0.0
    if convention != "ypr":
        raise InputError(f"Unknown angle convention {convention!r}: use opk or ypr.")
    gamma = true_north_azimuth_deg(crs, x, y)
    omega, phi, kappa = angles_from_rotation(ypr_rotation(a, b, c, gamma))
    return ExteriorOrientation(x, y, z, omega, phi, kappa), gamma


def digital_interior(width_px: int, height_px: int, pixel_size_um: float) -> InteriorOrientation:
    """Interior orientation of a digital frame (square pixels of `pixel_size_um`, no fiducials):
    image-space origin at the image centre (col = width/2, row = height/2, GDAL corner origin),
    ξ = (col − width/2)·p to the right, η = (height/2 − row)·p up, p in mm. The camera's
    principal point (mm) is given in this frame."""
    p = float(pixel_size_um)
    if not (math.isfinite(p) and p > 0):
        raise InputError(f"The pixel size must be a positive number of µm; got {pixel_size_um!r}.")
    if int(width_px) <= 0 or int(height_px) <= 0:
        raise InputError(f"The image size must be positive; got {width_px} × {height_px} px.")
    mm = p * 1e-3
    h = [[mm, 0.0, -0.5 * width_px * mm], [0.0, -mm, 0.5 * height_px * mm], [0.0, 0.0, 1.0]]
    return InteriorOrientation(h, model="affine")
