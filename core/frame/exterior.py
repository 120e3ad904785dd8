"""Exterior orientation of a frame photo: rotation ω-φ-κ and the collinearity equations.

Convention (method.md §4, Kraus): R = Rω·Rφ·Rκ; the camera-frame vector of a ground
point is u = Rᵀ·(X − X0, Y − Y0, Z − Z0) and

    ξ = ξ0 − c·u_x/u_z,   η = η0 − c·u_y/u_z

with ξ, η, ξ0, η0 and c in millimetres and (ξ, η) *ideal* (distortion-free) image
coordinates. Angles are radians internally; `*_deg` helpers exist for reports.
Ground coordinates are in the photo's Cartesian-like object frame (a projected CRS
with heights, or a local ENU frame), metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def rotation_factors(omega: float, phi: float, kappa: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rω, Rφ, Rκ (R = Rω·Rφ·Rκ) for scalar angles in radians; the adjustment's Jacobian
    (core/frame/collinearity.py) needs the factors, not only their product."""
    co, so = math.cos(omega), math.sin(omega)
    cp, sp = math.cos(phi), math.sin(phi)
    ck, sk = math.cos(kappa), math.sin(kappa)
    r_omega = np.array([[1.0, 0.0, 0.0], [0.0, co, -so], [0.0, so, co]])
    r_phi = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    r_kappa = np.array([[ck, -sk, 0.0], [sk, ck, 0.0], [0.0, 0.0, 1.0]])
    return r_omega, r_phi, r_kappa


def rotation_matrix(omega: float, phi: float, kappa: float) -> np.ndarray:
    """R = Rω·Rφ·Rκ for angles in radians (method.md §4)."""
    r_omega, r_phi, r_kappa = rotation_factors(omega, phi, kappa)
    return r_omega @ r_phi @ r_kappa


def angles_from_rotation(r: np.ndarray) -> tuple[float, float, float]:
    """Inverse of `rotation_matrix`: (ω, φ, κ) in radians, φ in [−π/2, π/2]."""
    # R = Rω Rφ Rκ  ⇒  r13 = sin φ, r23 = −sin ω cos φ, r33 = cos ω cos φ,
    #                  r12 = −cos φ sin κ, r11 = cos φ cos κ
    phi = float(np.arcsin(np.clip(r[0, 2], -1.0, 1.0)))
    omega = float(np.arctan2(-r[1, 2], r[2, 2]))
    kappa = float(np.arctan2(-r[0, 1], r[0, 0]))
    return omega, phi, kappa


@dataclass
class ExteriorOrientation:
    """Projection centre (m, object frame) and attitude (rad) of a frame photo."""

    x0: float
    y0: float
    z0: float
    omega: float
    phi: float
    kappa: float

    @property
    def centre(self) -> np.ndarray:
        return np.array([self.x0, self.y0, self.z0], dtype=float)

    @property
    def rotation(self) -> np.ndarray:
        return rotation_matrix(self.omega, self.phi, self.kappa)

    def as_array(self) -> np.ndarray:
        """(X0, Y0, Z0, ω, φ, κ) — metres and radians."""
        return np.array([self.x0, self.y0, self.z0, self.omega, self.phi, self.kappa])

    @classmethod
    def from_array(cls, p) -> ExteriorOrientation:
        p = [float(v) for v in p]
        return cls(*p)

    def angles_deg(self) -> tuple[float, float, float]:
        return tuple(float(np.degrees(a)) for a in (self.omega, self.phi, self.kappa))


def ground_to_image(
    eo: ExteriorOrientation,
    focal_mm: float,
    principal_point_mm: tuple[float, float],
    x,
    y,
    z,
) -> tuple[np.ndarray, np.ndarray]:
    """Collinearity: ground (object frame, m) → ideal image coordinates (ξ, η) in mm.

    Points behind the camera (u_z ≥ 0) give NaN.
    """
    d = np.stack([np.asarray(x, float) - eo.x0, np.asarray(y, float) - eo.y0, np.asarray(z, float) - eo.z0])
    u = np.tensordot(eo.rotation.T, d, axes=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        uz = np.where(u[2] < 0, u[2], np.nan)
        xi = principal_point_mm[0] - focal_mm * u[0] / uz
        eta = principal_point_mm[1] - focal_mm * u[1] / uz
    return xi, eta


def image_to_ground(
    eo: ExteriorOrientation,
    focal_mm: float,
    principal_point_mm: tuple[float, float],
    xi,
    eta,
    z,
) -> tuple[np.ndarray, np.ndarray]:
    """Inverse collinearity: ideal (ξ, η) mm and ground height Z (m) → (X, Y) in m.

    Intersects the ray with the horizontal plane Z; rays that do not reach it give NaN.
    """
    xi = np.asarray(xi, float)
    eta = np.asarray(eta, float)
    u = np.stack([xi - principal_point_mm[0], eta - principal_point_mm[1], np.full_like(xi, -focal_mm)])
    d = np.tensordot(eo.rotation, u, axes=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = (np.asarray(z, float) - eo.z0) / d[2]
        lam = np.where(lam > 0, lam, np.nan)
    return eo.x0 + lam * d[0], eo.y0 + lam * d[1]
