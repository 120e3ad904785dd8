"""Input checks and point grids of the RPC fits: the virtual image-side grid, the footprint,
the ground pixel size and the independent check grid (`check_grid_error`, method.md §5b).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import RpcError
from .model import RpcModel
from .rational import _errors, _min_denominator

__all__ = ["check_grid_error"]

_CHECK_EXTENSION = 0.05  # the check grid extends 5 % past the image edges and heights


def _check_converged(orientation) -> None:
    if orientation is None:
        return
    ok = getattr(orientation, "converged", orientation)
    if not bool(ok):
        raise RpcError(
            "The orientation has not converged, so RPCs from it would be meaningless: "
            "check the GCPs and fiducials (blunders, wrong IDs) and rerun the resection."
        )


def _check_height_range(height_range) -> tuple[float, float]:
    try:
        vals = [float(v) for v in np.asarray(height_range, float).ravel()]
    except (TypeError, ValueError) as exc:
        raise RpcError(f"Height range {height_range!r} is not a pair of numbers (m).") from exc
    if len(vals) == 0:
        raise RpcError("The height range is empty: give the lowest and highest terrain height (m).")
    if not all(np.isfinite(vals)):
        raise RpcError(
            "The height range contains NaN or infinite heights: check the DEM's nodata value "
            "or the GCP heights."
        )
    hmin, hmax = min(vals), max(vals)
    if len(vals) == 2 and vals[0] > vals[1]:
        raise RpcError(
            f"The height range is empty (minimum {vals[0]} m > maximum {vals[1]} m): "
            "give (lowest, highest) terrain height."
        )
    return hmin, hmax


def _check_footprint(lon: np.ndarray, lat: np.ndarray) -> None:
    if not (np.all(np.isfinite(lon)) and np.all(np.isfinite(lat))):
        raise RpcError(
            "The image footprint could not be computed: the sensor model gives no ground point "
            "for some image corners or edges (rays that miss the terrain, or — for a push-broom "
            "model — image times outside the ephemeris/attitude coverage). Check the sensor "
            "orientation (exterior orientation or orbit data) and the height range."
        )
    if np.max(np.abs(lat)) > 89.0:
        raise RpcError(
            f"The footprint reaches latitude {np.max(np.abs(lat)):.3f}°, at a pole: RPCs in "
            "longitude/latitude are singular there. Not supported."
        )
    if np.ptp(lon) > 180.0 or (np.any(lon > 179.0) and np.any(lon < -179.0)):
        raise RpcError(
            "The footprint crosses the antimeridian (±180° longitude): GDAL's RPC longitudes "
            "cannot wrap. Not supported; crop the scan so the footprint stays on one side."
        )


# ----------------------------------------------------------------------------------------
# grids


def _axis(n: int, lo: float, hi: float) -> np.ndarray:
    return np.linspace(lo, hi, max(int(n), 2))


def _check_axis(fit_axis: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Fit-grid positions shifted half a step, clipped to [lo, hi], plus lo and hi."""
    step = fit_axis[1] - fit_axis[0]
    mid = np.arange(fit_axis[0] - 0.5 * step, fit_axis[-1] + step, step)
    mid = mid[(mid > lo) & (mid < hi)]
    return np.unique(np.concatenate([[lo], mid, [hi]]))


def _image_side_points(sensor, cols, rows, heights, with_mask: bool = False):
    C, R, Hh = np.meshgrid(cols, rows, heights, indexing="ij")
    C, R, Hh = C.ravel(), R.ravel(), Hh.ravel()
    lon, lat = sensor.pixel_to_ground(C, R, Hh)
    lon = np.asarray(lon, float)
    lat = np.asarray(lat, float)
    ok = np.isfinite(lon) & np.isfinite(lat)
    if with_mask:
        return lon[ok], lat[ok], Hh[ok], ok
    return lon[ok], lat[ok], Hh[ok]


def _subgrid_mask(n0: int, n1: int, n2: int, max_points: int) -> np.ndarray:
    """Flat (ij-ordered) mask of ≤ max_points nodes of an n0 × n1 × n2 grid: every k-th node
    in flat order, so that every plan position keeps some height layers (staggered).
    (Adding the plan edges at the extreme layers was tried: it trades the error inside the
    image for the error in the margin — 0.094 → 0.11 px inside on the r⁵ case.)"""
    n = n0 * n1 * n2
    k = max(1, int(math.ceil(n / max_points)))
    return np.arange(n) % k == 0


def _edge_pixels(width: float, height: float, margin: float, n: int = 9):
    t = np.linspace(0.0, 1.0, n)
    c0, c1 = -margin * width, (1 + margin) * width
    r0, r1 = -margin * height, (1 + margin) * height
    cols = np.concatenate([c0 + t * (c1 - c0), np.full(n, c1), c1 - t * (c1 - c0), np.full(n, c0)])
    rows = np.concatenate([np.full(n, r0), r0 + t * (r1 - r0), np.full(n, r1), r1 - t * (r1 - r0)])
    return cols, rows


def _footprint(sensor, width, height, margin, h_lo, h_hi):
    cols, rows = _edge_pixels(width, height, margin)
    lons, lats = [], []
    for hh in (h_lo, h_hi):
        lo, la = sensor.pixel_to_ground(cols, rows, np.full(cols.shape, hh))
        lons.append(np.asarray(lo, float))
        lats.append(np.asarray(la, float))
    lon = np.concatenate(lons)
    lat = np.concatenate(lats)
    _check_footprint(lon, lat)
    return lon, lat


def _gsd_m(sensor, width, height, h) -> float:
    c = np.array([0.5 * width, 0.5 * width + 1.0, 0.5 * width])
    r = np.array([0.5 * height, 0.5 * height, 0.5 * height + 1.0])
    lon, lat = sensor.pixel_to_ground(c, r, np.full(3, h))
    lon = np.asarray(lon, float)
    lat = np.asarray(lat, float)
    m_lat = 111_132.95
    m_lon = m_lat * math.cos(math.radians(float(lat[0])))
    dx = np.hypot((lon[1:] - lon[0]) * m_lon, (lat[1:] - lat[0]) * m_lat)
    return float(np.mean(dx))


def _check_points(sensor, height_range, grid=(40, 40, 10), extension=_CHECK_EXTENSION, offset_half_step=True):
    """The check grid's ground points and their rigorous pixels (see `check_grid_error`)."""
    hmin, hmax = _check_height_range(height_range)
    w, hgt = float(sensor.width), float(sensor.height)
    ext_h = extension * max(hmax - hmin, 100.0)
    lo_c, hi_c = -extension * w, (1 + extension) * w
    lo_r, hi_r = -extension * hgt, (1 + extension) * hgt
    lo_h, hi_h = hmin - ext_h, hmax + ext_h
    cols = _axis(grid[0], lo_c, hi_c)
    rows = _axis(grid[1], lo_r, hi_r)
    hs = _axis(grid[2], lo_h, hi_h)
    if offset_half_step:
        cols, rows, hs = (
            _check_axis(cols, lo_c, hi_c),
            _check_axis(rows, lo_r, hi_r),
            _check_axis(hs, lo_h, hi_h),
        )
    lon, lat, h = _image_side_points(sensor, cols, rows, hs)
    col, row = sensor.ground_to_pixel(lon, lat, h)
    return lon, lat, h, np.asarray(col, float), np.asarray(row, float)


def _check_stats(rpc: RpcModel, pts, inside=None) -> dict:
    """Error statistics on check points; with a boolean ``inside`` mask also
    ``inside_max_px``/``inside_rms_px`` (e.g. the points inside the image and height range)."""
    lon, lat, h, col, row = pts
    dc, dr = _errors(rpc, lon, lat, h, col, row)
    e = np.hypot(dc, dr)
    out = {
        "rms_px": float(np.sqrt(np.mean(e * e))),
        "max_px": float(np.max(e)),
        "rms_col_px": float(np.sqrt(np.mean(dc * dc))),
        "rms_row_px": float(np.sqrt(np.mean(dr * dr))),
        "n": int(e.size),
        "min_denominator": _min_denominator(rpc, lon, lat, h),
    }
    if inside is not None and np.any(inside):
        out["inside_max_px"] = float(np.max(e[inside]))
        out["inside_rms_px"] = float(np.sqrt(np.mean(e[inside] ** 2)))
    return out


def check_grid_error(
    rpc: RpcModel,
    sensor,
    height_range: tuple[float, float],
    grid: tuple[int, int, int] = (40, 40, 10),
    extension: float = _CHECK_EXTENSION,
    offset_half_step: bool = True,
) -> dict:
    """RPC vs rigorous model on an image-side check grid.

    The grid covers the image plus ``extension`` (fraction) on every side and the height
    range plus ``extension`` of its span (at least ``extension`` × 100 m) at both ends.
    Truth is ``sensor.ground_to_pixel`` of the grid's ground points.  Returns a dict with
    rms_px, max_px, rms_col_px, rms_row_px, n, min_denominator.
    """
    return _check_stats(rpc, _check_points(sensor, height_range, grid, extension, offset_half_step))
