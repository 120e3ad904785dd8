"""The published closed-form RPC (method.md §5a): first order, all scales 1, from a frame photo's
exterior orientation and camera linearized at the projection centre.  Kept for reproducibility;
its error is reported, it is not meant for production.

The photo and its ground frame are duck-typed (no import of core.frame: the layering rule).
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import RpcError
from .grids import _check_converged, _check_height_range, _footprint, _gsd_m, check_grid_error
from .model import RpcModel, pixel_to_rpc_image
from .result import RpcFit

__all__ = ["fit_rpc_closed_form"]


class _PhotoInFrame:
    """A frame photo seen through its ground frame as a SensorModel (lon, lat, h ↔ px)."""

    def __init__(self, photo, frame):
        self.photo = photo
        self.frame = frame
        self.width = int(photo.width)
        self.height = int(photo.height)

    def ground_to_pixel(self, lon, lat, h):
        x, y, z = self.frame.from_geodetic(lon, lat, h)
        return self.photo.ground_to_pixel(x, y, z)

    def pixel_to_ground(self, col, row, h):
        # iterate on the frame height so that it also works for frames where z ≠ h
        col, row, h = np.broadcast_arrays(*(np.asarray(v, float) for v in (col, row, h)))
        z = h.copy()
        for _ in range(5):
            x, y = self.photo.pixel_to_ground(col, row, z)
            lon, lat, hh = self.frame.to_geodetic(x, y, z)
            dz = np.asarray(h - hh, float)
            if np.all(~np.isfinite(dz) | (np.abs(dz) < 1e-6)):
                break
            z = z + dz
        return np.asarray(lon, float), np.asarray(lat, float)


def fit_rpc_closed_form(
    photo,
    frame,
    height_range: tuple[float, float],
    step_deg: float = 1e-5,
    step_m: float = 1.0,
    sensor=None,
    orientation=None,
    check_grid: tuple[int, int, int] = (40, 40, 10),
) -> RpcFit:
    """The published closed-form RPC (method.md §5a), first order, scales 1.

    photo: a `core.frame.camera.FramePhoto` (uses ``exterior``, ``camera.focal_mm``,
    ``camera.principal_point_mm``, ``interior.image_to_pixel``, ``width``/``height``);
    frame: its ground frame (``from_geodetic``/``to_geodetic``, e.g. ProjectedFrame).
    The map geodetic → frame is linearized at the projection centre with two-sided
    differences (``step_deg`` in lat/lon, ``step_m`` in h), d = M·(P, L, H) substituted
    into collinearity and the (affine) inverse interior orientation: numerators and the
    common denominator are linear and homogeneous in (L, P, H).  Offsets: projection
    centre (lat, lon, Z0) and the principal point's pixel; all scales 1.  Distortion is
    not modelled.  The error against the rigorous ``sensor`` (default: photo in frame)
    on the check grid is reported in the returned RpcFit.
    """
    t0 = time.perf_counter()
    _check_converged(orientation)
    hmin, hmax = _check_height_range(height_range)
    eo = photo.exterior
    c = float(photo.camera.focal_mm)
    xi0, eta0 = (float(v) for v in photo.camera.principal_point_mm)
    lon0, lat0, h0 = (float(np.asarray(v)) for v in frame.to_geodetic(eo.x0, eo.y0, eo.z0))
    if not all(np.isfinite([lon0, lat0, h0])):
        raise RpcError("The projection centre cannot be converted to geodetic coordinates.")

    def fd(dlat, dlon, dh):
        p = np.array(frame.from_geodetic(lon0 + dlon, lat0 + dlat, h0 + dh), float)
        m = np.array(frame.from_geodetic(lon0 - dlon, lat0 - dlat, h0 - dh), float)
        return (p - m) / (2 * (dlat + dlon + dh))

    # M: ∂(X, Y, Z)/∂(lat, lon, h), columns for P, L, H
    M = np.column_stack([fd(step_deg, 0, 0), fd(0, step_deg, 0), fd(0, 0, step_m)])
    G = eo.rotation.T @ M  # u = Rᵀ·M·(P, L, H)
    c0, r0 = (float(np.asarray(v)) for v in photo.interior.image_to_pixel(xi0, eta0))
    c1, r1 = (float(np.asarray(v)) for v in photo.interior.image_to_pixel(xi0 + 1.0, eta0))
    c2, r2 = (float(np.asarray(v)) for v in photo.interior.image_to_pixel(xi0, eta0 + 1.0))
    A = np.array([[c1 - c0, c2 - c0], [r1 - r0, r2 - r0]])  # ∂(col, row)/∂(ξ, η) per mm
    # col − col_pp = −c·(A00·u_x + A01·u_y)/u_z ; rows likewise
    num_c = -c * (A[0, 0] * G[0] + A[0, 1] * G[1])
    num_r = -c * (A[1, 0] * G[0] + A[1, 1] * G[1])
    den = G[2]

    def to20(v):  # (P, L, H) coefficients → RPC term order (1, L, P, H)
        out = np.zeros(20)
        out[1], out[2], out[3] = v[1], v[0], v[2]
        return out

    s_off, l_off = pixel_to_rpc_image(c0, r0)
    w, hgt = int(photo.width), int(photo.height)
    rpc = RpcModel(
        line_off=float(l_off), samp_off=float(s_off), lat_off=lat0, long_off=lon0, height_off=h0,
        line_scale=1.0, samp_scale=1.0, lat_scale=1.0, long_scale=1.0, height_scale=1.0,
        line_num=to20(num_r), line_den=to20(den), samp_num=to20(num_c), samp_den=to20(den),
        width=w, height=hgt,
    )  # fmt: skip
    sensor = _PhotoInFrame(photo, frame) if sensor is None else sensor
    fp_lon, fp_lat = _footprint(sensor, w, hgt, 0.0, hmin, hmax)
    rpc.min_long, rpc.max_long = float(np.min(fp_lon)), float(np.max(fp_lon))
    rpc.min_lat, rpc.max_lat = float(np.min(fp_lat)), float(np.max(fp_lat))
    chk = check_grid_error(rpc, sensor, (hmin, hmax), check_grid)
    gsd = _gsd_m(sensor, w, hgt, 0.5 * (hmin + hmax))
    rpc.err_bias_m = chk["max_px"] * gsd
    rpc.err_rand_m = chk["rms_px"] * gsd
    return RpcFit(
        rpc=rpc, method="closed-form", order=1, rms_px=chk["rms_px"], max_px=chk["max_px"],
        rms_col_px=chk["rms_col_px"], rms_row_px=chk["rms_row_px"], n_check=chk["n"],
        min_denominator=chk["min_denominator"], gsd_m=gsd, seconds=time.perf_counter() - t0,
    )  # fmt: skip
