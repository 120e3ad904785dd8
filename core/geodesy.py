"""Geodesy for the orientation: CRS parsing, transforms, object frames, geoid heights.

* `crs_from_user` turns what a user types (EPSG code, "EPSG:23700", WKT, PROJ string)
  into a `pyproj.CRS`, or raises InputError.
* `transformer(src, dst)` is a cached `pyproj.Transformer` with always_xy=True (x = east
  or longitude, y = north or latitude). It is built by `proj_create_crs_to_crs`, which
  picks per point the best *available* operation for the point's area of use — the same
  choice GDAL's `OGRCoordinateTransformation` makes (tests/core/test_geodesy.py checks
  the two agree to < 1 mm). Transformers are not thread-safe; use one thread per cache.
* Object frames (`GroundFrame`): the Cartesian-like frame in which collinearity is
  solved. `ProjectedFrame` uses projected coordinates and heights as they are (what the
  published method does); `LocalEnuFrame` is a topocentric east-north-up frame through
  ECEF, the rigorous choice for large footprints (method.md §4).
* geodetic ↔ ECEF ↔ ENU on an ellipsoid (default WGS84), vectorized.
* `projected_derivatives` — the two-sided numeric derivatives ∂(X, Y)/∂(φ, λ) of
  method.md §5a, in metres per degree.
* `HeightConverter` — orthometric ↔ ellipsoidal heights with a geoid grid
  (Debian's proj-data ships egm96_15.gtx): h = H + N.

Angles are degrees in every public function here; heights and coordinates metres.
"""

from __future__ import annotations

import functools
import os
import re
from typing import Protocol, runtime_checkable

import numpy as np
import pyproj
from pyproj.exceptions import CRSError, ProjError

from .errors import InputError

# --------------------------------------------------------------------------- CRS


def crs_from_user(value) -> pyproj.CRS:
    """A pyproj CRS from an EPSG int, "EPSG:xxxx", "xxxx", WKT, PROJ string or a CRS."""
    if isinstance(value, pyproj.CRS):
        return value
    if value is None or (isinstance(value, str) and not value.strip()):
        raise InputError("No coordinate reference system given; enter an EPSG code (e.g. EPSG:23700) or WKT.")
    text = value
    if isinstance(value, str):
        text = value.strip()
        if text.isdigit():
            text = int(text)
    elif hasattr(value, "toWkt"):  # a QgsCoordinateReferenceSystem handed through
        text = value.toWkt()
    try:
        return pyproj.CRS.from_user_input(text)
    except (CRSError, ProjError, TypeError, ValueError) as exc:
        raise InputError(
            f"Unknown coordinate reference system {value!r}: PROJ cannot interpret it. "
            "Give an EPSG code such as EPSG:23700, a WKT or a PROJ string."
        ) from exc


@functools.lru_cache(maxsize=64)
def _cached_transformer(src_wkt: str, dst_wkt: str) -> pyproj.Transformer:
    return pyproj.Transformer.from_crs(
        pyproj.CRS.from_wkt(src_wkt), pyproj.CRS.from_wkt(dst_wkt), always_xy=True
    )


def transformer(src, dst) -> pyproj.Transformer:
    """Cached always_xy transformer src → dst (best available operation, as GDAL picks)."""
    if isinstance(src, (str, int)) and isinstance(dst, (str, int)):
        return _transformer_by_name(src, dst)
    return _transformer(src, dst)


@functools.lru_cache(maxsize=64)
def _transformer_by_name(src, dst) -> pyproj.Transformer:
    return _transformer(src, dst)


def _transformer(src, dst) -> pyproj.Transformer:
    s = crs_from_user(src)
    d = crs_from_user(dst)
    try:
        return _cached_transformer(s.to_wkt(), d.to_wkt())
    except ProjError as exc:
        raise InputError(f"No coordinate operation from {s.name} to {d.name}: {exc}") from exc


def _same_crs(a: pyproj.CRS, b: pyproj.CRS) -> bool:
    return a == b or a.equals(b, ignore_axis_order=True)


def _xform(t: pyproj.Transformer, x, y, inverse: bool = False) -> tuple[np.ndarray, np.ndarray]:
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    direction = (
        pyproj.enums.TransformDirection.INVERSE if inverse else pyproj.enums.TransformDirection.FORWARD
    )
    ox, oy = t.transform(x, y, direction=direction, errcheck=False)
    ox = np.asarray(ox, float)
    oy = np.asarray(oy, float)
    bad = ~(np.isfinite(ox) & np.isfinite(oy))
    if np.any(bad):
        ox = np.where(bad, np.nan, ox)
        oy = np.where(bad, np.nan, oy)
    return ox, oy


# --------------------------------------------------------------------------- ellipsoid


@functools.lru_cache(maxsize=8)
def ellipsoid_parameters(ellipsoid: str = "WGS84") -> tuple[float, float]:
    """(a m, f) of a PROJ ellipsoid name ("WGS84", "GRS80", "intl", ...)."""
    try:
        g = pyproj.Geod(ellps=ellipsoid)
    except (ProjError, CRSError, ValueError) as exc:
        raise InputError(f"Unknown ellipsoid {ellipsoid!r}; use a PROJ name such as WGS84 or GRS80.") from exc
    return float(g.a), float(g.f)


def geodetic_to_ecef(lon, lat, h, ellipsoid: str = "WGS84") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Geodetic (lon°, lat°, ellipsoidal h m) → ECEF (X, Y, Z) m."""
    a, f = ellipsoid_parameters(ellipsoid)
    e2 = f * (2 - f)
    lam = np.radians(np.asarray(lon, float))
    phi = np.radians(np.asarray(lat, float))
    h = np.asarray(h, float)
    sp, cp = np.sin(phi), np.cos(phi)
    n = a / np.sqrt(1 - e2 * sp**2)
    return (n + h) * cp * np.cos(lam), (n + h) * cp * np.sin(lam), (n * (1 - e2) + h) * sp


def ecef_to_geodetic(x, y, z, ellipsoid: str = "WGS84") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """ECEF (X, Y, Z) m → geodetic (lon°, lat°, h m): Bowring's start, then fixed-point
    iteration to < 1e-14 rad (sub-nanometre for terrestrial and orbital heights); NaN in, NaN out."""
    a, f = ellipsoid_parameters(ellipsoid)
    e2 = f * (2 - f)
    b = a * (1 - f)
    ep2 = e2 / (1 - e2)
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    z = np.asarray(z, float)
    p = np.hypot(x, y)
    lam = np.arctan2(y, x)
    th = np.arctan2(z * a, p * b)
    phi = np.arctan2(z + ep2 * b * np.sin(th) ** 3, p - e2 * a * np.cos(th) ** 3)
    for _ in range(10):
        sp, cp = np.sin(phi), np.cos(phi)
        n = a / np.sqrt(1 - e2 * sp**2)
        h = p * cp + z * sp - a * np.sqrt(1 - e2 * sp**2)
        new = np.arctan2(z, p * (1 - e2 * n / (n + h)))
        done = not np.any(np.abs(new - phi) >= 1e-14)  # NaN rows (rays that miss) do not hold it up
        phi = new
        if done:
            break
    sp, cp = np.sin(phi), np.cos(phi)
    h = p * cp + z * sp - a * np.sqrt(1 - e2 * sp**2)
    return np.degrees(lam), np.degrees(phi), h


def geodetic_to_ecef_xyz(lon, lat, h, ellipsoid: str = "WGS84") -> np.ndarray:
    """Geodetic (lon°, lat°, ellipsoidal h m) → ECEF (…, 3) m: :func:`geodetic_to_ecef`, stacked."""
    x, y, z = geodetic_to_ecef(lon, lat, h, ellipsoid)
    return np.stack(np.broadcast_arrays(x, y, z), axis=-1)


def ecef_xyz_to_geodetic(xyz, ellipsoid: str = "WGS84") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """ECEF (…, 3) m → geodetic (lon°, lat°, h m): :func:`ecef_to_geodetic` of the stacked form."""
    xyz = np.asarray(xyz, dtype=float)
    return ecef_to_geodetic(xyz[..., 0], xyz[..., 1], xyz[..., 2], ellipsoid)


def enu_rotation(lon0: float, lat0: float) -> np.ndarray:
    """3×3 matrix whose rows are the east, north and up unit vectors (ECEF) at lon0°, lat0°."""
    lam, phi = np.radians(lon0), np.radians(lat0)
    sl, cl, sp, cp = np.sin(lam), np.cos(lam), np.sin(phi), np.cos(phi)
    return np.array([[-sl, cl, 0.0], [-sp * cl, -sp * sl, cp], [cp * cl, cp * sl, sp]])


def ecef_to_enu(x, y, z, lon0: float, lat0: float, h0: float, ellipsoid: str = "WGS84"):
    """ECEF (m) → local east, north, up (m) at the origin (lon0°, lat0°, h0 m)."""
    o = np.array(geodetic_to_ecef(lon0, lat0, h0, ellipsoid), float)
    r = enu_rotation(lon0, lat0)
    d = np.stack([np.asarray(x, float) - o[0], np.asarray(y, float) - o[1], np.asarray(z, float) - o[2]])
    e, n, u = np.tensordot(r, d, axes=1)
    return e, n, u


def enu_to_ecef(e, n, u, lon0: float, lat0: float, h0: float, ellipsoid: str = "WGS84"):
    """Local east, north, up (m) at (lon0°, lat0°, h0 m) → ECEF (m)."""
    o = np.array(geodetic_to_ecef(lon0, lat0, h0, ellipsoid), float)
    r = enu_rotation(lon0, lat0)
    v = np.stack(np.broadcast_arrays(np.asarray(e, float), np.asarray(n, float), np.asarray(u, float)))
    x, y, z = np.tensordot(r.T, v, axes=1)
    return x + o[0], y + o[1], z + o[2]


# --------------------------------------------------------------------------- frames


@runtime_checkable
class GroundFrame(Protocol):
    """The photo's object frame: a Cartesian-like (x, y, z) in metres."""

    def from_geodetic(self, lon, lat, h) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...

    def to_geodetic(self, x, y, z) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...

    def from_crs(self, x, y, z, crs) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...

    def to_crs(self, x, y, z, crs) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...


class ProjectedFrame:
    """Projected coordinates (m) with heights unchanged — the published method's frame.

    Heights pass through as they are (consistent-datum mode, method.md §6): z = h.
    """

    def __init__(self, crs, geodetic_crs="EPSG:4326"):
        self.crs = crs_from_user(crs)
        self.geodetic_crs = crs_from_user(geodetic_crs)
        if not self.crs.is_projected:
            raise InputError(
                f"{self.crs.name} is not a projected CRS: collinearity needs metres. Choose a "
                "projected CRS (e.g. the national grid or UTM) or the local ENU frame."
            )
        if not self.geodetic_crs.is_geographic:
            raise InputError(f"{self.geodetic_crs.name} is not a geographic CRS (longitude, latitude).")
        self._to_proj = transformer(self.geodetic_crs, self.crs)

    def __repr__(self) -> str:
        return f"ProjectedFrame({self.crs.to_string()!r})"

    def from_geodetic(self, lon, lat, h):
        x, y = _xform(self._to_proj, lon, lat)
        return x, y, np.asarray(h, float) + 0.0

    def to_geodetic(self, x, y, z):
        lon, lat = _xform(self._to_proj, x, y, inverse=True)
        return lon, lat, np.asarray(z, float) + 0.0

    def from_crs(self, x, y, z, crs):
        c = crs_from_user(crs)
        if _same_crs(c, self.crs):
            return np.asarray(x, float) + 0.0, np.asarray(y, float) + 0.0, np.asarray(z, float) + 0.0
        ox, oy = _xform(transformer(c, self.crs), x, y)
        return ox, oy, np.asarray(z, float) + 0.0

    def to_crs(self, x, y, z, crs):
        c = crs_from_user(crs)
        if _same_crs(c, self.crs):
            return np.asarray(x, float) + 0.0, np.asarray(y, float) + 0.0, np.asarray(z, float) + 0.0
        ox, oy = _xform(transformer(self.crs, c), x, y)
        return ox, oy, np.asarray(z, float) + 0.0


class LocalEnuFrame:
    """Topocentric east-north-up frame (m) at (lon0°, lat0°, h0 m), through ECEF.

    Heights are treated as ellipsoidal heights of `ellipsoid`; in consistent-datum mode
    (orthometric heights) the geoid's slow variation only tilts the frame negligibly.
    User coordinates reach it through `geodetic_crs` (horizontal only; z = h).
    """

    def __init__(
        self, lon0: float, lat0: float, h0: float = 0.0, ellipsoid: str = "WGS84", geodetic_crs="EPSG:4326"
    ):
        vals = np.array([lon0, lat0, h0], float)
        if not np.all(np.isfinite(vals)) or abs(lat0) > 90:
            raise InputError(
                f"The ENU origin (the local frame's centre) lon {lon0:.6g}°, lat {lat0:.6g}°, h {h0:.6g} m "
                "is not a place on Earth: check that the coordinates (GCPs, projection centres) are in the "
                "CRS they are declared in (projected metres declared as a geographic CRS such as EPSG:4326 "
                "give this)."
            )
        self.lon0, self.lat0, self.h0 = (float(v) for v in vals)
        self.ellipsoid = ellipsoid
        ellipsoid_parameters(ellipsoid)
        self.geodetic_crs = crs_from_user(geodetic_crs)
        if not self.geodetic_crs.is_geographic:
            raise InputError(f"{self.geodetic_crs.name} is not a geographic CRS (longitude, latitude).")

    def __repr__(self) -> str:
        return f"LocalEnuFrame({self.lon0:.8f}, {self.lat0:.8f}, {self.h0:.3f}, {self.ellipsoid!r})"

    @classmethod
    def centred_on(cls, x, y, z, crs, ellipsoid: str = "WGS84", geodetic_crs="EPSG:4326") -> LocalEnuFrame:
        """The ENU frame at the centroid of points given in `crs` (e.g. the GCPs)."""
        x = np.asarray(x, float)
        y = np.asarray(y, float)
        z = np.asarray(z, float)
        if x.size == 0 or not (np.all(np.isfinite(x)) and np.all(np.isfinite(y)) and np.all(np.isfinite(z))):
            raise InputError("Cannot centre a local ENU frame: the points are empty or contain NaN.")
        lon, lat = _xform(transformer(crs, geodetic_crs), [x.mean()], [y.mean()])
        if not (np.isfinite(lon[0]) and np.isfinite(lat[0])):
            raise InputError(
                f"The points' centre cannot be transformed from {crs_from_user(crs).name} to "
                "geographic coordinates; check the CRS."
            )
        return cls(float(lon[0]), float(lat[0]), float(z.mean()), ellipsoid, geodetic_crs)

    def from_geodetic(self, lon, lat, h):
        x, y, z = geodetic_to_ecef(lon, lat, h, self.ellipsoid)
        return ecef_to_enu(x, y, z, self.lon0, self.lat0, self.h0, self.ellipsoid)

    def to_geodetic(self, x, y, z):
        ex, ey, ez = enu_to_ecef(x, y, z, self.lon0, self.lat0, self.h0, self.ellipsoid)
        return ecef_to_geodetic(ex, ey, ez, self.ellipsoid)

    def from_crs(self, x, y, z, crs):
        lon, lat = _xform(transformer(crs, self.geodetic_crs), x, y)
        return self.from_geodetic(lon, lat, np.asarray(z, float))

    def to_crs(self, x, y, z, crs):
        lon, lat, h = self.to_geodetic(x, y, z)
        ox, oy = _xform(transformer(self.geodetic_crs, crs), lon, lat)
        return ox, oy, h


# --------------------------------------------------------------------------- derivatives


def projected_derivatives(crs, lon, lat, step_deg: float = 1e-5, geodetic_crs="EPSG:4326") -> np.ndarray:
    """Two-sided numeric derivatives of the projection at (lon°, lat°), metres per degree:

        [[∂X/∂φ, ∂X/∂λ],
         [∂Y/∂φ, ∂Y/∂λ]]     (φ = latitude, λ = longitude; method.md §5a)

    Shape (2, 2) for scalars, (..., 2, 2) for arrays. Error O(step²).
    """
    t = transformer(geodetic_crs, crs)
    lon = np.asarray(lon, float)
    lat = np.asarray(lat, float)
    xp, yp = _xform(t, lon, lat + step_deg)
    xm, ym = _xform(t, lon, lat - step_deg)
    xe, ye = _xform(t, lon + step_deg, lat)
    xw, yw = _xform(t, lon - step_deg, lat)
    h2 = 2.0 * step_deg
    out = np.empty(lon.shape + (2, 2))
    out[..., 0, 0] = (xp - xm) / h2
    out[..., 0, 1] = (xe - xw) / h2
    out[..., 1, 0] = (yp - ym) / h2
    out[..., 1, 1] = (ye - yw) / h2
    if np.any(~np.isfinite(out)):
        raise InputError(
            f"The projection {crs_from_user(crs).name} cannot be evaluated near the given point; "
            "check that the point lies inside the CRS's area."
        )
    return out


# --------------------------------------------------------------------------- heights


def proj_search_paths() -> list[str]:
    """The existing folders PROJ searches for grids (for messages and PROJ_DATA); never raises.

    pyproj's `get_data_dir()` raises `DataDirError` inside a virtual environment when the
    `proj` program (Debian package proj-bin, not a dependency) is not on PATH and
    PROJ_DATA/PROJ_LIB are unset, although PROJ itself still finds Debian's proj-data
    through its built-in path; GDAL reports that path (the same PROJ library). Folders that do
    not exist (e.g. an absent ~/.local/share/proj) are left out: with such an entry in PROJ_DATA,
    PROJ did not find a grid in the listed folders (tests/core/test_dem_heights.py).
    """
    try:
        return [pyproj.datadir.get_data_dir()]
    except Exception:  # DataDirError, or any failure while only building a message
        pass
    try:
        from osgeo import osr

        return [p for p in (osr.GetPROJSearchPaths() or []) if p and os.path.isdir(p)]
    except Exception:
        return []


_PROJ_SYNTAX = re.compile(r"(^|\s)[+@]|[\",\x00-\x1f]")


def check_grid_name(grid) -> str:
    """`grid` if it is a geoid grid file name (``egm96_15.gtx``) or a path, else InputError.

    PROJ syntax is refused (``"egm96_15.gtx +step +proj=affine +zoff=100"`` would otherwise
    add 100 m to every height): a ``+`` or ``@`` starting a word, quotes, commas (grid lists)
    and control characters.  Spaces inside a path are allowed (the grid is quoted for PROJ).
    """
    if not isinstance(grid, str) or not grid.strip():
        raise InputError("The geoid grid must be a grid file name (e.g. egm96_15.gtx) or a path.")
    grid = grid.strip()
    if _PROJ_SYNTAX.search(grid):
        raise InputError(
            f"The geoid grid {grid!r} is not a grid file name or path: give only the file "
            "(e.g. egm96_15.gtx, us_nga_egm08_25.tif or /path/to/geoid.gtx), without PROJ options, "
            "quotes or commas."
        )
    return grid


GRID_SUFFIXES = (".gtx", ".tif", ".tiff", ".byn", ".gsb", ".gvb", ".asc", ".grd", ".nc")
"""File endings of PROJ geoid grids: a geoid named with one is a grid file, not a CRS."""


def is_grid_name(text: str) -> bool:
    """Whether `text` names a grid file: a known grid ending, a path, or an existing file."""
    t = text.strip()
    if t.lower().endswith(GRID_SUFFIXES) or os.sep in t or "/" in t:
        return True
    try:
        return os.path.isfile(t)
    except (ValueError, OSError):  # e.g. an embedded NUL: not a file (check_grid_name refuses it)
        return False


def vertical_crs(text: str) -> pyproj.CRS | None:
    """The vertical CRS `text` names (a compound CRS's vertical part), else None."""
    try:
        crs = pyproj.CRS.from_user_input(text)
    except (CRSError, ProjError, TypeError, ValueError):
        return None
    if crs.is_vertical and not crs.is_compound:
        return crs
    if crs.is_compound:
        sub = [c for c in crs.sub_crs_list if c.is_vertical]
        return sub[0] if sub else None
    return None


def check_geoid(geoid: str) -> str:
    """`geoid` if it is a grid file name/path (no PROJ syntax) or a vertical CRS, else InputError."""
    if not isinstance(geoid, str) or not geoid.strip():
        raise InputError(
            "Name the geoid: a grid file (e.g. egm96_15.gtx) or a vertical CRS (e.g. EPSG:3855)."
        )
    text = geoid.strip()
    if is_grid_name(text):
        return check_grid_name(text)
    if vertical_crs(text) is not None:
        return text
    raise InputError(
        f"The geoid {geoid!r} is neither a grid file name or path (e.g. egm96_15.gtx, "
        "us_nga_egm08_25.tif, /path/geoid.gtx) nor a vertical CRS (e.g. EPSG:3855 EGM2008 height)."
    )


class HeightConverter:
    """Orthometric H ↔ ellipsoidal h with a geoid grid: h = H + N(lon, lat).

    `grid` is a PROJ grid file name (searched in PROJ's data directories) or a path
    (`check_grid_name`: no PROJ syntax).
    Longitudes and latitudes in degrees of the grid's geographic frame (WGS84 for EGM96).
    """

    def __init__(self, grid: str = "egm96_15.gtx"):
        grid = check_grid_name(grid)
        self.grid = grid
        pipe = (
            "+proj=pipeline +step +proj=unitconvert +xy_in=deg +xy_out=rad "
            f'+step +proj=vgridshift +grids="{grid}" +multiplier=1 '
            "+step +proj=unitconvert +xy_in=rad +xy_out=deg"
        )
        try:
            self._t = pyproj.Transformer.from_pipeline(pipe)
        except ProjError as exc:
            searched = "; ".join(proj_search_paths()) or "PROJ's default data directories"
            raise InputError(
                f"The geoid grid {grid!r} was not found or cannot be read "
                f"(searched {searched}). "
                "Install it (Debian: apt install proj-data, which ships egm96_15.gtx) or give the "
                "grid file's full path."
            ) from exc

    def geoid_undulation(self, lon, lat) -> np.ndarray:
        """N (m) at (lon°, lat°); NaN outside the grid."""
        lon = np.asarray(lon, float)
        lat = np.asarray(lat, float)
        zero = np.zeros(np.broadcast(lon, lat).shape)
        _, _, h = self._t.transform(lon + zero, lat + zero, zero, errcheck=False)
        h = np.asarray(h, float)
        return np.where(np.isfinite(h) & (np.abs(h) < 1e3), h, np.nan)

    def orthometric_to_ellipsoidal(self, lon, lat, height_m) -> np.ndarray:
        return np.asarray(height_m, float) + self.geoid_undulation(lon, lat)

    def ellipsoidal_to_orthometric(self, lon, lat, height_m) -> np.ndarray:
        return np.asarray(height_m, float) - self.geoid_undulation(lon, lat)
