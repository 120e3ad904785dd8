"""Interior orientation of a digital frame camera: known pixel pitch, no fiducials.

Image coordinates (ξ, η) in mm have their origin at the **centre of the pixel array** (the
point col = width/2, row = height/2 in GDAL pixels, whose origin is the top-left corner of the
top-left pixel), ξ along +col (right), η along −row (up) — the calibration-report frame of a
film camera, so everything downstream is shared::

    ξ = (col − width/2) · pitch_x,   η = (height/2 − row) · pitch_y      (pitch in mm)

The pixel pitch comes from ``pixel_size_um`` (square pixels, µm) or from the sensor size
``sensor_size_mm = (width_mm, height_mm)`` divided by the image size (pitch_x, pitch_y).

The principal point is given either in mm in that frame (ξ0, η0: offset from the array
centre, η up — what calibration reports and Australis give) or in pixels
(col, row: GDAL pixel coordinates, origin at the top-left corner, row down — what OpenCV's
cx, cy are, up to OpenCV's pixel-centre origin: col = cx + 0.5, row = cy + 0.5).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from .interior import InteriorOrientation


def _of(photo: str) -> str:
    return f" of photo {photo}" if photo else ""


def pixel_pitch_um(
    width_px: int,
    height_px: int,
    pixel_size_um: float | None = None,
    sensor_size_mm=None,
    photo: str = "",
) -> tuple[float, float]:
    """(pitch_x, pitch_y) in µm from the pixel size or the sensor size; InputError naming the field."""
    if (pixel_size_um is None) == (sensor_size_mm is None):
        raise InputError(
            f"The digital camera{_of(photo)} needs exactly one of pixel_size_um (µm) and "
            "sensor_size_mm (width, height in mm)."
        )
    for name, v in (("image width_px", width_px), ("image height_px", height_px)):
        if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v <= 0:
            raise InputError(f"The {name}{_of(photo)} must be a positive whole number of pixels; got {v!r}.")
    if pixel_size_um is not None:
        p = _positive(pixel_size_um, "pixel_size_um", "µm", photo)
        return p, p
    try:
        w_mm, h_mm = sensor_size_mm
    except (TypeError, ValueError) as exc:
        raise InputError(
            f"sensor_size_mm{_of(photo)} must be a pair (width, height) in mm; got {sensor_size_mm!r}."
        ) from exc
    w_mm = _positive(w_mm, "sensor_size_mm (width)", "mm", photo)
    h_mm = _positive(h_mm, "sensor_size_mm (height)", "mm", photo)
    return 1000.0 * w_mm / width_px, 1000.0 * h_mm / height_px


def _positive(value, field: str, unit: str, photo: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{field}{_of(photo)} must be a number of {unit}; got {value!r}.") from exc
    if not math.isfinite(v) or v <= 0:
        raise InputError(f"{field}{_of(photo)} must be a positive number of {unit}; got {value!r}.")
    return v


def digital_interior(
    width_px: int,
    height_px: int,
    pixel_size_um: float | None = None,
    sensor_size_mm=None,
    photo: str = "",
) -> InteriorOrientation:
    """The exact pixel ↔ image-mm transform of a digital frame (module docstring); no residuals."""
    px, py = pixel_pitch_um(width_px, height_px, pixel_size_um, sensor_size_mm, photo)
    ax, ay = px / 1000.0, py / 1000.0
    h = np.array([[ax, 0.0, -ax * width_px / 2.0], [0.0, -ay, ay * height_px / 2.0], [0.0, 0.0, 1.0]])
    io = InteriorOrientation(h, model="affine")
    io.digital = True
    return io


def principal_point_mm_from_pixels(
    col: float, row: float, width_px: int, height_px: int, pitch_um: tuple[float, float]
) -> tuple[float, float]:
    """GDAL pixel (col, row) of the principal point → (ξ0, η0) mm (origin at the array centre, η up)."""
    return (
        (float(col) - width_px / 2.0) * pitch_um[0] / 1000.0,
        (height_px / 2.0 - float(row)) * pitch_um[1] / 1000.0,
    )


def principal_point_pixels_from_mm(
    xi0: float, eta0: float, width_px: int, height_px: int, pitch_um: tuple[float, float]
) -> tuple[float, float]:
    """Inverse of `principal_point_mm_from_pixels`: (ξ0, η0) mm → GDAL (col, row)."""
    return (
        width_px / 2.0 + float(xi0) * 1000.0 / pitch_um[0],
        height_px / 2.0 - float(eta0) * 1000.0 / pitch_um[1],
    )


def check_principal_point(
    principal_point_mm,
    width_px: int,
    height_px: int,
    pitch_um: tuple[float, float],
    photo: str = "",
    given_px: tuple[float, float] | None = None,
) -> None:
    """InputError when the principal point lies outside the image (names the field and the photo;
    `given_px`: it was given in pixels, as principal_point_px)."""
    col, row = principal_point_pixels_from_mm(*principal_point_mm, width_px, height_px, pitch_um)
    given = (
        f"principal_point_px col {given_px[0]:g}, row {given_px[1]:g} px"
        if given_px is not None
        else f"principal_point_mm ξ0 {principal_point_mm[0]:g} mm, η0 {principal_point_mm[1]:g} mm "
        f"= pixel col {col:.1f}, row {row:.1f}"
    )
    if not (0.0 <= col <= width_px and 0.0 <= row <= height_px):
        raise InputError(
            f"The principal point{_of(photo)} ({given}) lies outside the "
            f"{width_px} × {height_px} px image. Give it as an offset from the image centre in mm "
            "(η up) or as pixel col, row from the top-left corner (row down)."
        )
