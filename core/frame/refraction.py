"""Atmospheric refraction of a frame photo's rays (docs/method.md, "Atmospheric refraction").

A ray from the ground to the camera curves through air whose density falls with height;
the camera sees it arrive from farther off the nadir than the straight chord. With θ
the chord's angle from the nadir, the apparent angle is

    θ' = θ + K·tan θ          (K in radians)

which, for a vertical photo (r = c·tan θ), is the textbook radial image displacement
dr = K·(r + r³/c²), outward from the principal point.  K for the ICAO standard
atmosphere (Bertram 1966; ASPRS Manual of Photogrammetry):

    K = 2410·H/(H² − 6·H + 250) − 2410·h²/((h² − 4·h + 250)·H)   µrad

with H the camera's and h the terrain's height above sea level in km.

Here the correction is applied to object-space ray directions about the object
frame's vertical (+z up), so a tilted photo is corrected about its nadir, not its
principal point.  One K per photo (the mean terrain height); over ±200 m of relief the
per-point K changes by < 1 µrad (< 1 µm at the edge of a 23 cm frame).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError


def bertram_k_urad(flying_height_m: float, terrain_height_m: float) -> float:
    """K (µrad) of the ICAO standard atmosphere for a camera at `flying_height_m` above
    sea level looking at terrain at `terrain_height_m` (Bertram's formula, H, h in km)."""
    hh = float(flying_height_m) / 1000.0
    h = float(terrain_height_m) / 1000.0
    if not (math.isfinite(hh) and math.isfinite(h)) or hh <= h or hh <= 0:
        raise InputError(
            f"Atmospheric refraction needs the camera above the terrain (camera {flying_height_m!r} m, "
            f"terrain {terrain_height_m!r} m above sea level); check the GCP heights or turn refraction off."
        )
    return 2410.0 * hh / (hh * hh - 6.0 * hh + 250.0) - 2410.0 * h * h / ((h * h - 4.0 * h + 250.0) * hh)


@dataclass
class AtmosphericRefraction:
    """Refraction of one photo: K (µrad) and the heights (m above sea level) it came from."""

    k_urad: float
    flying_height_m: float = float("nan")
    terrain_height_m: float = float("nan")

    @classmethod
    def standard(cls, flying_height_m: float, terrain_height_m: float) -> AtmosphericRefraction:
        """The ICAO standard atmosphere's refraction (Bertram) for these heights."""
        k = bertram_k_urad(flying_height_m, terrain_height_m)
        return cls(k, float(flying_height_m), float(terrain_height_m))

    @property
    def k_rad(self) -> float:
        return 1e-6 * float(self.k_urad)

    def radial_um(self, r_mm, focal_mm: float) -> np.ndarray:
        """Radial image displacement dr = K·(r + r³/c²) (µm, outward) at r (mm) of a vertical photo."""
        r = np.asarray(r_mm, float)
        return 1e3 * self.k_rad * (r + r**3 / float(focal_mm) ** 2)

    def apparent(self, dx, dy, dz) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """True chord directions (camera → ground, object frame, +z up) → apparent directions
        (as the camera sees them): θ' = θ + K·tan θ from the nadir; lengths kept."""
        return self._turn(dx, dy, dz, forward=True)

    def true(self, dx, dy, dz) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Inverse of `apparent`: θ from θ + K·tan θ = θ' (Newton, to 1e-15 rad)."""
        return self._turn(dx, dy, dz, forward=False)

    def _turn(self, dx, dy, dz, forward: bool):
        dx, dy, dz = np.broadcast_arrays(*(np.asarray(v, float) for v in (dx, dy, dz)))
        rho = np.hypot(dx, dy)
        length = np.sqrt(rho**2 + dz**2)
        theta = np.arctan2(rho, -dz)  # angle from the nadir (−z)
        k = self.k_rad
        with np.errstate(invalid="ignore", over="ignore"):
            if forward:
                new = theta + k * np.tan(theta)
            else:
                new = theta.copy()
                for _ in range(8):
                    step = (new + k * np.tan(new) - theta) / (1.0 + k / np.cos(new) ** 2)
                    new = new - step
                    if not np.any(np.abs(step) > 1e-15):
                        break
            up = theta >= 0.5 * np.pi  # horizontal or upward rays: no model, leave unchanged
            new = np.where(up, theta, new)
            s = np.where(rho > 0, length * np.sin(new) / np.where(rho > 0, rho, 1.0), 0.0)
        return (
            np.where(up, dx, dx * s),
            np.where(up, dy, dy * s),
            np.where(up, dz, -length * np.cos(new)),
        )
