"""A known exterior orientation (from an aerotriangulation or GNSS/IMU) in the photo's object frame.

The camera frame is the collinearity's (core/frame/exterior.py): x along the image's ξ (right),
y along η (image top), z out of the lens backwards (up for a vertical photo). R maps camera
vectors into the reference frame (u = Rᵀ·(X − X0)); every rotation below is the usual
right-handed one (counter-clockwise seen from the axis' positive end), angles in degrees.

Conventions (`ANGLE_CONVENTIONS`):

* ``"omega-phi-kappa"`` (default, Kraus; what aerotriangulation reports give): R = Rx(ω)·Ry(φ)·Rz(κ)
  about the axes of the object CRS's grid (x east, y north along the grid, z up);
* ``"phi-omega-kappa"``: R = Ry(φ)·Rx(ω)·Rz(κ), same axes (some European AT systems);
* ``"yaw-pitch-roll"`` (GNSS/IMU, aerospace z-y-x): the body frame x forward (the aircraft's nose),
  y right wing, z down, in the local north-east-down frame at the camera;
  R_ned,body = Rz(yaw)·Ry(pitch)·Rx(roll) — yaw clockwise from **true** north (seen from above),
  pitch nose up positive, roll right wing down positive. The camera is mounted looking down with
  the image top toward the nose and the image right toward the right wing (no boresight
  misalignment): level flight heading north gives ω = φ = κ = 0, heading east κ = −90°.

The grid axes (ω-φ-κ, φ-ω-κ) or the local level axes (yaw-pitch-roll) at the camera are
carried into the computation frame (projected, or the local ENU frame) by the frame's own
transformation: exact for ω-φ-κ in the projected frame of the same CRS; otherwise the nearest
rotation to the axes' images (central differences over ±0.1 m), which accounts for the
meridian convergence and the ENU frame's tilt away from its origin.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from .exterior import ExteriorOrientation, angles_from_rotation

ANGLE_CONVENTIONS = ("omega-phi-kappa", "phi-omega-kappa", "yaw-pitch-roll")
_ALIASES = {
    "opk": "omega-phi-kappa",
    "omega-phi-kappa": "omega-phi-kappa",
    "pok": "phi-omega-kappa",
    "phi-omega-kappa": "phi-omega-kappa",
    "ypr": "yaw-pitch-roll",
    "yaw-pitch-roll": "yaw-pitch-roll",
}
ANGLE_NAMES = {
    "omega-phi-kappa": ("omega_deg", "phi_deg", "kappa_deg"),
    "phi-omega-kappa": ("omega_deg", "phi_deg", "kappa_deg"),
    "yaw-pitch-roll": ("yaw_deg", "pitch_deg", "roll_deg"),
}
# camera → body (image right = right wing, image top = nose, lens axis back = up = −z_body),
# and NED → ENU: the same permutation matrix.
_CAMERA_TO_BODY = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
_NED_TO_ENU = _CAMERA_TO_BODY


def _rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def angle_convention(name, photo: str = "") -> str:
    """The canonical convention name; InputError naming the field (and the photo) otherwise."""
    key = str(name).strip().lower().replace("_", "-").replace(" ", "-") if name is not None else ""
    if key not in _ALIASES:
        where = f" of photo {photo}" if photo else ""
        raise InputError(
            f"Unknown angle convention {name!r} (angle_convention{where}); use one of "
            f"{', '.join(ANGLE_CONVENTIONS)}."
        )
    return _ALIASES[key]


def rotation_from_angles(a1_deg: float, a2_deg: float, a3_deg: float, convention: str) -> np.ndarray:
    """R (camera → the convention's reference axes: grid for ω-φ-κ / φ-ω-κ, local ENU for
    yaw-pitch-roll) from three angles in degrees, in the convention's order of `ANGLE_NAMES`."""
    convention = angle_convention(convention)
    a1, a2, a3 = (math.radians(float(v)) for v in (a1_deg, a2_deg, a3_deg))
    if convention == "omega-phi-kappa":
        return _rx(a1) @ _ry(a2) @ _rz(a3)
    if convention == "phi-omega-kappa":  # angles given as (ω, φ, κ), applied φ first
        return _ry(a2) @ _rx(a1) @ _rz(a3)
    r_nb = _rz(a1) @ _ry(a2) @ _rx(a3)
    return _NED_TO_ENU @ r_nb @ _CAMERA_TO_BODY


def angles_from_rotation_deg(r: np.ndarray, convention: str) -> tuple[float, float, float]:
    """Inverse of `rotation_from_angles` (degrees, in the order of `ANGLE_NAMES`)."""
    convention = angle_convention(convention)
    r = np.asarray(r, float)
    if convention == "omega-phi-kappa":
        return tuple(math.degrees(a) for a in angles_from_rotation(r))
    if convention == "phi-omega-kappa":  # R = Ry(φ)Rx(ω)Rz(κ): r23 = −sin ω
        omega = math.asin(max(-1.0, min(1.0, -r[1, 2])))
        phi = math.atan2(r[0, 2], r[2, 2])
        kappa = math.atan2(r[1, 0], r[1, 1])
        return math.degrees(omega), math.degrees(phi), math.degrees(kappa)
    r_nb = _NED_TO_ENU.T @ r @ _CAMERA_TO_BODY.T  # R_nb = Rz(ψ)Ry(θ)Rx(φ): r31 = −sin θ
    pitch = math.asin(max(-1.0, min(1.0, -r_nb[2, 0])))
    yaw = math.atan2(r_nb[1, 0], r_nb[0, 0])
    roll = math.atan2(r_nb[2, 1], r_nb[2, 2])
    return math.degrees(yaw), math.degrees(pitch), math.degrees(roll)


def _nearest_rotation(m: np.ndarray) -> np.ndarray:
    u, _, vt = np.linalg.svd(m)
    r = u @ vt
    if np.linalg.det(r) < 0:  # pragma: no cover - a frame is never mirrored
        raise InputError("The ground frame's axes are mirrored; this cannot come from a CRS.")
    return r


def _same_crs(frame, crs) -> bool:
    """True for the projected frame of `crs` itself (its grid axes are the frame's axes)."""
    from ..geodesy import ProjectedFrame, crs_from_user

    return isinstance(frame, ProjectedFrame) and bool(
        frame.crs.equals(crs_from_user(crs), ignore_axis_order=True)
    )


def grid_axes(frame, crs, x: float, y: float, z: float, step_m: float = 0.1) -> np.ndarray:
    """Columns: the CRS coordinates' +x, +y, +z directions at (x, y, z) expressed in `frame`."""
    if _same_crs(frame, crs):
        return np.eye(3)
    cols = []
    for d in np.eye(3) * step_m:
        a = np.array(frame.from_crs([x + d[0]], [y + d[1]], [z + d[2]], crs), float).ravel()
        b = np.array(frame.from_crs([x - d[0]], [y - d[1]], [z - d[2]], crs), float).ravel()
        cols.append(a - b)
    return _nearest_rotation(np.column_stack(cols))


def level_axes(frame, lon: float, lat: float, h: float, step_m: float = 0.1) -> np.ndarray:
    """Columns: local east, north and up at (lon°, lat°, h m) expressed in `frame`."""
    dlat = math.degrees(step_m / 6_371_000.0)
    dlon = dlat / max(math.cos(math.radians(lat)), 1e-6)
    cols = []
    for dl, dp, dh in ((dlon, 0.0, 0.0), (0.0, dlat, 0.0), (0.0, 0.0, step_m)):
        a = np.array(frame.from_geodetic([lon + dl], [lat + dp], [h + dh]), float).ravel()
        b = np.array(frame.from_geodetic([lon - dl], [lat - dp], [h - dh]), float).ravel()
        cols.append((a - b) / np.linalg.norm(a - b))
    return _nearest_rotation(np.column_stack(cols))


def known_exterior(
    x: float,
    y: float,
    z: float,
    angles_deg,
    convention: str,
    frame,
    crs,
    photo: str = "",
) -> ExteriorOrientation:
    """The known orientation in `frame`: the projection centre (x, y, z) in `crs` (heights as the
    frame takes them), three angles in degrees in `convention` (module docstring)."""
    convention = angle_convention(convention, photo)
    where = f" of photo {photo}" if photo else ""
    names = ("x", "y", "z") + ANGLE_NAMES[convention]
    try:
        values = [float(v) for v in (x, y, z, *angles_deg)]
    except (TypeError, ValueError) as exc:
        raise InputError(
            f"The known exterior orientation{where} must be six numbers ({', '.join(names)})."
        ) from exc
    if len(values) != 6:
        raise InputError(f"The known exterior orientation{where} must be six numbers ({', '.join(names)}).")
    for name, v in zip(names, values):
        if not math.isfinite(v):
            raise InputError(
                f"The known exterior orientation's {name}{where} is NaN or infinite; enter a number."
            )
    c = np.array(frame.from_crs([values[0]], [values[1]], [values[2]], crs), float).ravel()
    if not np.all(np.isfinite(c)):
        raise InputError(
            f"The known projection centre{where} ({values[0]}, {values[1]}, {values[2]}) cannot be "
            "transformed into the ground frame; check its coordinates and the CRS."
        )
    r_ref = rotation_from_angles(*values[3:], convention)
    if convention == "yaw-pitch-roll":
        lon, lat, h = (float(np.ravel(v)[0]) for v in frame.to_geodetic([c[0]], [c[1]], [c[2]]))
        axes = level_axes(frame, lon, lat, h)
    else:
        axes = grid_axes(frame, crs, *values[:3])
    omega, phi, kappa = angles_from_rotation(axes @ r_ref)
    return ExteriorOrientation(float(c[0]), float(c[1]), float(c[2]), omega, phi, kappa)
