"""Reverse RPC (image → ground) and the published validation tables of RPC against a rigorous model.

Reverse RPC (method.md §10): (samp, line, h) → (lat, lon) as ratios of cubic polynomials in the
normalized image coordinates, in the RPC00B term order with L → samp, P → line::

    X = (samp − SAMP_OFF)/SAMP_SCALE,  Y = (line − LINE_OFF)/LINE_SCALE,  H = (h − HEIGHT_OFF)/HEIGHT_SCALE
    lat = LAT_NUM(X, Y, H)/LAT_DEN(X, Y, H)·LAT_SCALE + LAT_OFF      (same for lon)

samp, line are RPC image coordinates (centre of the top-left pixel = 0, 0); the public methods
take GDAL pixels (col, row) like every `SensorModel`. The fit is the linearized least squares
with 1/D reweighting of core/rpc/rational.py (its `solve_rational`), on an image-side grid × height
layers through the rigorous model; the check points are an independent grid offset by half a step.

Validation table (the published form): mean, RMSE and max of the line and the sample
differences RPC − rigorous at the check points, in pixels; for the reverse RPC the same for
the ground differences, in metres (north, east and horizontal).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import RpcError
from ..geodesy import geodetic_to_ecef_xyz
from .model import n_terms, pixel_to_rpc_image, rpc_terms
from .rational import _solve_rational


@dataclass
class ReverseRpc:
    """An image → ground rational polynomial model; `pixel_to_ground(col, row, h) → (lon°, lat°)`."""

    samp_off: float
    samp_scale: float
    line_off: float
    line_scale: float
    height_off: float
    height_scale: float
    lat_off: float
    lat_scale: float
    long_off: float
    long_scale: float
    lat_num: np.ndarray
    lat_den: np.ndarray
    long_num: np.ndarray
    long_den: np.ndarray
    order: int = 3

    def pixel_to_ground(self, col, row, h) -> tuple[np.ndarray, np.ndarray]:
        samp, line = pixel_to_rpc_image(col, row)
        t = rpc_terms(
            (samp - self.samp_off) / self.samp_scale,
            (line - self.line_off) / self.line_scale,
            (np.asarray(h, float) - self.height_off) / self.height_scale,
        )
        with np.errstate(divide="ignore", invalid="ignore"):
            lat = (t @ self.lat_num) / (t @ self.lat_den) * self.lat_scale + self.lat_off
            lon = (t @ self.long_num) / (t @ self.long_den) * self.long_scale + self.long_off
        return lon, lat

    _SCALARS = (
        "samp_off samp_scale line_off line_scale height_off height_scale "
        "lat_off lat_scale long_off long_scale"
    ).split()

    def to_dict(self) -> dict:
        """JSON-ready: offsets/scales and the four 20-coefficient lists (RPC00B term order)."""
        d = {k.upper(): float(getattr(self, k)) for k in self._SCALARS}
        for k in ("lat_num", "lat_den", "long_num", "long_den"):
            d[k.upper() + "_COEFF"] = [float(c) for c in getattr(self, k)]
        d["ORDER"] = self.order
        d["TERMS"] = "1 X Y H XY XH YH X2 Y2 H2 YXH X3 XY2 XH2 X2Y Y3 YH2 X2H Y2H H3 (X = samp, Y = line)"
        return d

    @classmethod
    def from_dict(cls, d: dict) -> ReverseRpc:
        try:
            kw = {k: float(d[k.upper()]) for k in cls._SCALARS}
            for k in ("lat_num", "lat_den", "long_num", "long_den"):
                kw[k] = np.asarray(d[k.upper() + "_COEFF"], float).reshape(20)
        except (KeyError, ValueError, TypeError) as exc:
            raise RpcError(f"reverse RPC is incomplete or malformed ({exc}); regenerate it") from exc
        return cls(**kw, order=int(d.get("ORDER", 3)))


def _half(values) -> tuple[float, float]:
    lo, hi = float(np.min(values)), float(np.max(values))
    return 0.5 * (lo + hi), max(0.5 * (hi - lo), 1e-9)


def _image_grid(width, height, heights, n_col, n_row, margin):
    cols = np.linspace(-margin * width, (1 + margin) * width, n_col)
    rows = np.linspace(-margin * height, (1 + margin) * height, n_row)
    c, r, h = np.meshgrid(cols, rows, heights, indexing="ij")
    return c.ravel(), r.ravel(), h.ravel()


def fit_reverse_rpc(
    sensor,
    height_range: tuple[float, float],
    order: int = 3,
    grid: tuple[int, int, int] = (40, 40, 10),
    margin: float = 0.1,
    height_margin_m: float | None = None,
    regularization: float = 0.0,
) -> ReverseRpc:
    """Fit (col, row, h) → (lon, lat) to a SensorModel's pixel_to_ground on an image grid × heights."""
    n_terms(order)
    hmin, hmax = float(min(height_range)), float(max(height_range))
    hm = max(0.1 * (hmax - hmin), 20.0) if height_margin_m is None else float(height_margin_m)
    hs = np.linspace(hmin - hm, hmax + hm, max(grid[2], 2))
    c, r, h = _image_grid(sensor.width, sensor.height, hs, grid[0], grid[1], margin)
    lon, lat = sensor.pixel_to_ground(c, r, h)
    ok = np.isfinite(lon) & np.isfinite(lat)
    if ok.sum() < 80:
        raise RpcError("too few grid rays reach the ground to fit a reverse RPC; check the sensor model")
    c, r, h, lon, lat = c[ok], r[ok], h[ok], lon[ok], lat[ok]
    samp, line = pixel_to_rpc_image(c, r)
    (s_off, s_s), (l_off, l_s), (h_off, h_s) = _half(samp), _half(line), _half(h)
    (la_off, la_s), (lo_off, lo_s) = _half(lat), _half(lon)
    t = rpc_terms((samp - s_off) / s_s, (line - l_off) / l_s, (h - h_off) / h_s)
    lat_num, lat_den, _ = _solve_rational(t, (lat - la_off) / la_s, order, regularization)
    lon_num, lon_den, _ = _solve_rational(t, (lon - lo_off) / lo_s, order, regularization)
    return ReverseRpc(
        s_off,
        s_s,
        l_off,
        l_s,
        h_off,
        h_s,
        la_off,
        la_s,
        lo_off,
        lo_s,
        lat_num,
        lat_den,
        lon_num,
        lon_den,
        order,
    )


def check_points(
    sensor,
    height_range,
    grid: tuple[int, int, int] = (40, 40, 10),
    margin: float = 0.1,
    height_margin_m: float | None = None,
):
    """Independent check points (col, row, h, lon, lat) through pixel_to_ground.

    The midpoints of the fit grid (same grid, margin and height margin as the fitters use),
    kept inside the image and the height range, plus the image edges and the two extreme heights:
    every check point is half a step from the fit points."""
    hmin, hmax = float(min(height_range)), float(max(height_range))
    hm = max(0.1 * (hmax - hmin), 20.0) if height_margin_m is None else float(height_margin_m)

    def mids(lo, hi, n, a, b):
        axis = np.linspace(lo, hi, max(n, 2))
        m = 0.5 * (axis[1:] + axis[:-1])
        return np.unique(np.concatenate([[a], m[(m > a) & (m < b)], [b]]))

    w, ht = float(sensor.width), float(sensor.height)
    cols = mids(-margin * w, (1 + margin) * w, grid[0], 0.0, w)
    rows = mids(-margin * ht, (1 + margin) * ht, grid[1], 0.0, ht)
    hs = mids(hmin - hm, hmax + hm, grid[2], hmin, hmax)
    c, r, h = (a.ravel() for a in np.meshgrid(cols, rows, hs, indexing="ij"))
    lon, lat = sensor.pixel_to_ground(c, r, h)
    ok = np.isfinite(lon) & np.isfinite(lat)
    return c[ok], r[ok], h[ok], lon[ok], lat[ok]


def difference_stats(d) -> dict:
    """mean, RMSE and max |d| of differences."""
    d = np.asarray(d, float)
    return {
        "mean": float(np.mean(d)),
        "rmse": float(math.sqrt(np.mean(d * d))),
        "max": float(np.max(np.abs(d))),
    }


def forward_validation(rpc, col, row, h, lon, lat) -> dict:
    """Line and sample differences RPC − rigorous (pixels) at check points with known truth."""
    c2, r2 = rpc.ground_to_pixel(lon, lat, h)
    return {
        "n": int(np.size(col)),
        "unit": "px",
        "line": difference_stats(np.asarray(r2) - row),
        "sample": difference_stats(np.asarray(c2) - col),
    }


def reverse_validation(reverse, col, row, h, lon, lat) -> dict:
    """Ground differences reverse RPC − rigorous at check points, in metres (north, east, horizontal)."""
    lo2, la2 = reverse.pixel_to_ground(col, row, h)
    p_true = geodetic_to_ecef_xyz(lon, lat, h)
    p_rpc = geodetic_to_ecef_xyz(lo2, la2, h)
    lam, phi = np.radians(lon), np.radians(lat)
    east = np.stack([-np.sin(lam), np.cos(lam), np.zeros_like(lam)], -1)
    north = np.stack([-np.sin(phi) * np.cos(lam), -np.sin(phi) * np.sin(lam), np.cos(phi)], -1)
    d = p_rpc - p_true
    de = np.einsum("ij,ij->i", d, east)
    dn = np.einsum("ij,ij->i", d, north)
    return {
        "n": int(np.size(col)),
        "unit": "m",
        "north": difference_stats(dn),
        "east": difference_stats(de),
        "horizontal": difference_stats(np.hypot(de, dn)),
    }


def grid_margin(sensor, wanted: float = 0.1) -> float:
    """The fit grid's margin past the image (fraction of its size): `wanted`, reduced when the
    sensor's ephemeris/attitude (`coverage_s` vs `time_span_s`) do not reach that far past the
    first and last lines."""
    cov = getattr(sensor, "coverage_s", None)
    span = getattr(sensor, "time_span_s", None)
    if cov is None or span is None:
        return wanted
    t_a, t_b = span
    room = min(t_a - cov[0], cov[1] - t_b) / (t_b - t_a)
    return float(max(0.0, min(wanted, 0.95 * room)))


def fit_and_validate(
    sensor,
    height_range: tuple[float, float],
    order: int = 3,
    grid: tuple[int, int, int] = (40, 40, 10),
    regularization: float = 0.0,
) -> dict:
    """Forward RPC (core.rpc.fit terrain-independent, image-side grid) and reverse RPC of a rigorous
    sensor, both validated at the same independent check points. Returns
    {"rpc_fit": RpcFit, "reverse": ReverseRpc, "report": JSON-ready dict}."""
    from .fit import fit_rpc_terrain_independent

    margin = grid_margin(sensor)
    fit = fit_rpc_terrain_independent(
        sensor,
        height_range,
        order=order,
        grid=grid,
        margin=margin,
        regularization=regularization,
        image_side=True,
    )
    reverse = fit_reverse_rpc(
        sensor, height_range, order=order, grid=grid, margin=margin, regularization=regularization
    )
    pts = check_points(sensor, height_range, grid, margin=margin)
    report = {
        "order": order,
        "grid_margin": margin,
        "height_range_m": [float(min(height_range)), float(max(height_range))],
        "fit_grid": list(grid),
        "check_points": int(pts[0].size),
        "forward": forward_validation(fit.rpc, *pts),
        "reverse": reverse_validation(reverse, *pts),
        "rpc_fit_check_grid": {"rms_px": fit.rms_px, "max_px": fit.max_px, "n": fit.n_check},
        "gsd_m": fit.gsd_m,
    }
    return {"rpc_fit": fit, "reverse": reverse, "report": report}


def validation_html(report: dict, title: str = "RPC validation against the line-of-sight model") -> str:
    """The published-style table (mean, RMSE, max of line/sample differences) as a small HTML page."""
    from html import escape

    def rows(block, keys, unit):
        out = []
        for k in keys:
            s = block[k]
            out.append(
                f"<tr><td>{escape(k)}</td><td>{s['mean']:.6f}</td><td>{s['rmse']:.6f}</td>"
                f"<td>{s['max']:.6f}</td><td>{unit}</td></tr>"
            )
        return "\n".join(out)

    f, r = report["forward"], report["reverse"]
    head = "<tr><th>difference</th><th>mean</th><th>RMSE</th><th>max |·|</th><th>unit</th></tr>"
    extra = ""
    if "gdal" in report:
        g = report["gdal"]
        extra = (
            f"<h2>GDAL RPC transformer on the written file − LOS ({g['n']} check points)</h2>"
            f"<table border='1' cellpadding='4'>{head}{rows(g, ('line', 'sample'), 'px')}</table>"
        )
    return (
        "<!DOCTYPE html><html><head><meta charset='utf-8'>"
        f"<title>{escape(title)}</title></head><body>"
        f"<h1>{escape(title)}</h1>"
        f"<p>Order {report['order']}; heights {report['height_range_m'][0]:.1f} … "
        f"{report['height_range_m'][1]:.1f} m; {report['check_points']} independent check points "
        f"(half-step offset from the fit grid); GSD {report['gsd_m']:.2f} m.</p>"
        f"<h2>Forward RPC (ground → image) − LOS</h2>"
        f"<table border='1' cellpadding='4'>{head}{rows(f, ('line', 'sample'), 'px')}</table>"
        f"<h2>Reverse RPC (image → ground) − LOS</h2>"
        f"<table border='1' cellpadding='4'>{head}{rows(r, ('north', 'east', 'horizontal'), 'm')}</table>"
        f"{extra}</body></html>"
    )
