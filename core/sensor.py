"""The sensor-model protocol that every RPC fitter and validator works against.

A sensor model maps RPC-ground coordinates to GDAL pixel coordinates and back:

* ground: longitude and latitude in degrees in the RPC's geodetic CRS (WGS84 unless
  stated), height h in metres in the height system the RPC will carry
  (ellipsoidal, or the user's vertical datum in consistent-datum mode, method.md §6);
* pixel: GDAL convention, col → right, row → down, origin at the top-left *corner*
  of the top-left pixel (pixel centres at i + 0.5).  The RPC's half-pixel shift
  (samp = col − 0.5) is applied only in core/rpc/model.py.

The frame camera (core/frame/camera.py `FramePhoto` + a ground frame from core/geodesy.py)
and the push-broom line-of-sight model (core/pushbroom/model.py) both implement it.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class SensorModel(Protocol):
    """What the RPC engine needs from a rigorous sensor model."""

    @property
    def width(self) -> int:
        """Image width in pixels (columns)."""

    @property
    def height(self) -> int:
        """Image height in pixels (rows)."""

    def ground_to_pixel(self, lon, lat, h) -> tuple[np.ndarray, np.ndarray]:
        """(lon°, lat°, h m) → (col, row) GDAL pixel coordinates; NaN where invisible."""

    def pixel_to_ground(self, col, row, h) -> tuple[np.ndarray, np.ndarray]:
        """(col, row, h m) → (lon°, lat°); NaN where the ray misses."""
