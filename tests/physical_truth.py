"""A physically exact synthetic frame photo, built without the plugin's geometry code.

Nothing here imports `core`: the truth must be able to catch the plugin's simplifications.

* The Earth is the WGS84 ellipsoid (pyproj: EPSG:4979 ↔ EPSG:4978 ECEF); the terrain is
  a smooth function of longitude and latitude giving ellipsoidal heights (≥ 300 m relief).
* The camera sits at an ECEF position with an attitude given in the local east-north-up
  frame at its own position (so its nadir is the true vertical there), pinhole with focal
  length c, principal point at the film centre, no lens distortion.
* A pixel's ray leaves the camera and is traced in ECEF to the terrain: a straight line in
  vacuum, or, with `atmosphere=True`, the ray equation d/ds(n·t) = ∇n integrated by RK4
  (25 m steps) through the ICAO standard atmosphere's dry-air refractivity
  N = 77.6·P/T (T = 288.15 K − 6.5 K/km·h, P = 1013.25 hPa·(T/288.15)^5.25588), with h
  measured on the local osculating sphere (mm-exact over the scene for the refractivity).
  The last step is refined against the exact ellipsoidal height and the terrain by secant
  iteration to < 0.1 mm.
* Ground points come out geodetic (lon°, lat°, h m) and are turned into the user's CRS
  (EOV, UTM) with pyproj.

The scan: film millimetres ξ right, η up, centred; col = W/2 + ξ/p, row = H/2 − η/p
(GDAL pixel corner convention), p the pixel size in mm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pyproj

_TO_ECEF = pyproj.Transformer.from_crs("EPSG:4979", "EPSG:4978", always_xy=True)
_GEOD = pyproj.Geod(ellps="WGS84")
_A = 6378137.0
_F = 1 / 298.257223563


def to_ecef(lon, lat, h):
    x, y, z = _TO_ECEF.transform(np.asarray(lon, float), np.asarray(lat, float), np.asarray(h, float))
    return np.stack([np.asarray(x, float), np.asarray(y, float), np.asarray(z, float)], axis=-1)


def to_geodetic(p):
    p = np.asarray(p, float)
    lon, lat, h = _TO_ECEF.transform(p[..., 0], p[..., 1], p[..., 2], direction="INVERSE")
    return np.asarray(lon, float), np.asarray(lat, float), np.asarray(h, float)


def enu_basis(lon, lat) -> np.ndarray:
    """Rows: east, north, up unit vectors in ECEF at (lon°, lat°) (geodetic normal)."""
    lam, phi = math.radians(lon), math.radians(lat)
    return np.array(
        [
            [-math.sin(lam), math.cos(lam), 0.0],
            [-math.sin(phi) * math.cos(lam), -math.sin(phi) * math.sin(lam), math.cos(phi)],
            [math.cos(phi) * math.cos(lam), math.cos(phi) * math.sin(lam), math.sin(phi)],
        ]
    )


def isa_refractivity(h):
    """Dry-air refractivity N (n = 1 + N·1e-6) of the ICAO standard atmosphere at height h (m)."""
    t = 288.15 - 0.0065 * np.asarray(h, float)
    p = 1013.25 * (t / 288.15) ** 5.25588
    return 77.6 * p / t


def isa_refractivity_slope(h):
    """dN/dh (1/m), numerically exact enough (central difference, 1 m)."""
    return (isa_refractivity(np.asarray(h, float) + 0.5) - isa_refractivity(np.asarray(h, float) - 0.5)) / 1.0


@dataclass
class Terrain:
    """Ellipsoidal heights h(lon, lat) = base + a smooth sum of waves over the scene (m)."""

    lon0: float
    lat0: float
    base_m: float = 250.0
    relief_m: float = 460.0

    def height(self, lon, lat):
        e = (np.asarray(lon, float) - self.lon0) * math.cos(math.radians(self.lat0)) * 111_320.0
        n = (np.asarray(lat, float) - self.lat0) * 110_950.0
        w = (
            0.45 * np.sin(2 * math.pi * e / 9000.0 + 0.3) * np.cos(2 * math.pi * n / 11000.0 - 0.2)
            + 0.30 * np.sin(2 * math.pi * (e + 0.6 * n) / 6500.0 + 1.1)
            + 0.25 * np.cos(2 * math.pi * (n - 0.3 * e) / 14000.0)
        )
        return self.base_m + 0.5 * self.relief_m * (1.0 + w)


class PhysicalPhoto:
    """A vertical-ish frame photo over `terrain`, camera at (lon°, lat°, h m ellipsoidal)."""

    def __init__(
        self,
        lon: float,
        lat: float,
        h: float,
        tilt_deg: tuple[float, float, float],
        focal_mm: float,
        pixel_um: float,
        terrain: Terrain,
        atmosphere: bool = False,
        format_mm: float = 230.0,
    ):
        self.focal_mm = float(focal_mm)
        self.pixel_mm = pixel_um * 1e-3
        self.width = self.height = int(round(format_mm / self.pixel_mm))
        self.terrain = terrain
        self.atmosphere = atmosphere
        self.centre = to_ecef(lon, lat, h)
        # attitude: camera axes in the local ENU at the camera (tilts about east, north, then
        # a heading rotation about up), then into ECEF
        a, b, k = (math.radians(v) for v in tilt_deg)
        rx = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
        ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
        rz = np.array([[math.cos(k), -math.sin(k), 0], [math.sin(k), math.cos(k), 0], [0, 0, 1]])
        self.cam_to_ecef = enu_basis(lon, lat).T @ (rz @ ry @ rx)
        # the local osculating sphere for the refractivity heights (Gaussian radius)
        e2 = _F * (2 - _F)
        s = math.sin(math.radians(lat))
        m = _A * (1 - e2) / (1 - e2 * s * s) ** 1.5
        nn = _A / math.sqrt(1 - e2 * s * s)
        self.sphere_r = math.sqrt(m * nn)
        foot = to_ecef(lon, lat, 0.0)
        self.sphere_c = foot - self.sphere_r * enu_basis(lon, lat)[2]

    # ------------------------------------------------------------- image geometry
    def pixel_to_mm(self, col, row):
        return (np.asarray(col, float) - self.width / 2) * self.pixel_mm, (
            self.height / 2 - np.asarray(row, float)
        ) * self.pixel_mm

    def mm_to_pixel(self, xi, eta):
        return self.width / 2 + np.asarray(xi, float) / self.pixel_mm, self.height / 2 - np.asarray(
            eta, float
        ) / self.pixel_mm

    def direction(self, col, row):
        """Unit ECEF direction of the ray leaving the camera for pixel (col, row)."""
        xi, eta = self.pixel_to_mm(col, row)
        u = np.stack([xi, eta, np.full(np.shape(xi), -self.focal_mm)], axis=-1)
        v = u @ self.cam_to_ecef.T
        return v / np.linalg.norm(v, axis=-1, keepdims=True)

    # ------------------------------------------------------------- ray tracing
    def _index(self, p):
        d = p - self.sphere_c
        r = np.linalg.norm(d, axis=-1, keepdims=True)
        h = r[..., 0] - self.sphere_r
        n = 1.0 + 1e-6 * isa_refractivity(h)
        grad = (1e-6 * isa_refractivity_slope(h))[..., None] * d / r
        return n, grad

    def _above(self, p):
        lon, lat, h = to_geodetic(p)
        return h - self.terrain.height(lon, lat)

    def pixel_to_ground(self, col, row, step_m: float = 25.0):
        """Trace pixels to the terrain: (lon°, lat°, h m) arrays."""
        col, row = np.broadcast_arrays(np.asarray(col, float), np.asarray(row, float))
        shape = col.shape
        t = self.direction(col.ravel(), row.ravel())
        p = np.broadcast_to(self.centre, t.shape).copy()
        if not self.atmosphere:
            return self._straight_hit(p, t, shape)
        n, _ = self._index(p)
        q = n[:, None] * t  # n·t, the ray "momentum"
        hit = np.zeros(len(p), bool)
        out = np.full(p.shape, np.nan)
        above = self._above(p)

        def deriv(pp, qq):
            nn, g = self._index(pp)
            return qq / nn[:, None], g

        for _ in range(200000):
            if hit.all():
                break
            act = ~hit
            pa, qa = p[act], q[act]
            k1p, k1q = deriv(pa, qa)
            k2p, k2q = deriv(pa + 0.5 * step_m * k1p, qa + 0.5 * step_m * k1q)
            k3p, k3q = deriv(pa + 0.5 * step_m * k2p, qa + 0.5 * step_m * k2q)
            k4p, k4q = deriv(pa + step_m * k3p, qa + step_m * k3q)
            pn = pa + step_m / 6 * (k1p + 2 * k2p + 2 * k3p + k4p)
            qn = qa + step_m / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
            an = self._above(pn)
            crossed = an <= 0
            if np.any(crossed):
                # the path is straight to ~1e-5 m over one step: refine on the chord
                idx = np.flatnonzero(act)[crossed]
                out[idx] = self._chord_hit(pa[crossed], pn[crossed], above[idx], an[crossed])
                hit[idx] = True
            keep = np.flatnonzero(act)[~crossed]
            p[keep], q[keep], above[keep] = pn[~crossed], qn[~crossed], an[~crossed]
        lon, lat, h = to_geodetic(out)
        return lon.reshape(shape), lat.reshape(shape), h.reshape(shape)

    def _chord_hit(self, a, b, fa, fb):
        """Secant on the segment a→b for height above terrain = 0 (< 0.1 mm)."""
        lo, hi = np.zeros(len(a)), np.ones(len(a))
        flo, fhi = fa.copy(), fb.copy()
        s = hi
        for _ in range(60):
            s = lo + (hi - lo) * flo / (flo - fhi)
            p = a + s[:, None] * (b - a)
            f = self._above(p)
            upper = f > 0
            lo, flo = np.where(upper, s, lo), np.where(upper, f, flo)
            hi, fhi = np.where(upper, hi, s), np.where(upper, fhi, f)
            if np.all(np.abs(f) < 1e-4):
                break
        return a + s[:, None] * (b - a)

    def _straight_hit(self, p, t, shape):
        """Vacuum: march along the straight ray in 200 m steps, then the secant."""
        step = 200.0
        s0 = np.zeros(len(p))
        f0 = self._above(p)
        out = np.full(p.shape, np.nan)
        done = np.zeros(len(p), bool)
        while not done.all():
            s1 = s0 + step
            f1 = self._above(p + s1[:, None] * t)
            crossed = (f1 <= 0) & ~done
            if np.any(crossed):
                out[crossed] = self._chord_hit(
                    p[crossed] + s0[crossed, None] * t[crossed],
                    p[crossed] + s1[crossed, None] * t[crossed],
                    f0[crossed],
                    f1[crossed],
                )
                done |= crossed
            s0, f0 = s1, f1
        lon, lat, h = to_geodetic(out)
        return lon.reshape(shape), lat.reshape(shape), h.reshape(shape)


def horizontal_distance_m(lon1, lat1, lon2, lat2):
    """Geodesic distance (m) on WGS84."""
    return np.asarray(_GEOD.inv(lon1, lat1, lon2, lat2)[2], float)
