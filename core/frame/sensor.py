"""An oriented frame photo as a `SensorModel` (core/sensor.py): what the RPC engine fits.

`FrameSensor(photo, frame)` joins a `FramePhoto` (camera + interior + exterior, in the
object frame) and the `GroundFrame` (core/geodesy.py) in which its exterior orientation
was solved:

* ground_to_pixel(lon°, lat°, h m) → frame.from_geodetic → collinearity, distortion,
  inverse interior orientation → GDAL (col, row);
* pixel_to_ground(col, row, h m) → the ray meets the surface of constant height h.
  In a `ProjectedFrame` that surface is the plane z = h (one step); in a
  `LocalEnuFrame` it is curved, so the plane height is corrected until the geodetic
  height of the intersection equals h (Newton-like, |Δh| < `height_tol_m`).

Heights are those of the frame (ellipsoidal for ENU; consistent-datum mode otherwise,
method.md §6). Everything is vectorized; invisible points give NaN.
"""

from __future__ import annotations

import numpy as np


class FrameSensor:
    """Frame photo + ground frame → SensorModel (lon, lat, h ↔ col, row)."""

    def __init__(self, photo, frame, height_tol_m: float = 1e-6, max_iterations: int = 20):
        self.photo = photo
        self.frame = frame
        self.height_tol_m = float(height_tol_m)
        self.max_iterations = int(max_iterations)

    @property
    def width(self) -> int:
        return int(self.photo.width)

    @property
    def height(self) -> int:
        return int(self.photo.height)

    def ground_to_pixel(self, lon, lat, h) -> tuple[np.ndarray, np.ndarray]:
        """(lon°, lat°, h m) → GDAL (col, row); NaN behind the camera."""
        lon, lat, h = np.broadcast_arrays(
            np.asarray(lon, float), np.asarray(lat, float), np.asarray(h, float)
        )
        x, y, z = self.frame.from_geodetic(lon, lat, h)
        return self.photo.ground_to_pixel(x, y, z)

    def pixel_to_ground(self, col, row, h) -> tuple[np.ndarray, np.ndarray]:
        """(col, row, h m) → (lon°, lat°) where the pixel's ray reaches height h; NaN if it
        does not (ray pointing up, or no convergence)."""
        col, row, h = np.broadcast_arrays(
            np.asarray(col, float), np.asarray(row, float), np.asarray(h, float)
        )
        z = h.astype(float).copy()
        lon = lat = None
        done = np.zeros(h.shape, bool)
        for _ in range(self.max_iterations):
            x, y = self.photo.pixel_to_ground(col, row, z)
            lon, lat, hk = self.frame.to_geodetic(x, y, z)
            dh = h - np.asarray(hk, float)
            done = np.abs(dh) < self.height_tol_m
            if np.all(done | ~np.isfinite(dh)):
                break
            z = z + np.where(np.isfinite(dh), dh, 0.0)
        ok = done & np.isfinite(lon) & np.isfinite(lat)
        return np.where(ok, lon, np.nan), np.where(ok, lat, np.nan)
