"""Push-broom line-of-sight (LOS) sensor model (method.md §10), a `SensorModel`.

Chain for one pixel (image line i, detector j):

1. time t = first_line_time_s + i·line_period_s (seconds after the UTC epoch);
   look vector in the sensor frame from the detector's across-track angle
   ψ = (j − j_centre)·IFOV (or from focal length and detector pitch);
2. sensor → body (payload alignment), body → orbital (attitude interpolated at t),
   orbital → ECI from the interpolated position r and velocity v
   (z toward the Earth's centre, y opposite the orbit normal r × v, x = y × z);
3. ECI → ECEF by a rotation about z through the Greenwich sidereal angle θG
   (Curtis, *Orbital Mechanics for Engineering Students*, eqs. 5.48–5.50, valid 1901–2099);
4. intersection with the WGS84 ellipsoid raised by h (a + h, b + h: a quadratic), refined
   along the ray by Newton steps to the exact ellipsoidal height h; ECEF → geodetic.

Frames and conventions (docs/pushbroom-format.md has the full text):

* sensor frame: x along track (flight direction), z the boresight, y = z × x (to the right
  of the flight direction). Detector index j increases to the *left* of the flight direction,
  so the raw scene displayed with lines downward in time order is not mirrored. The look
  vector of detector j is (tan α, −tan ψ_j, 1) (IFOV form) or (x0, −(j − j_c)·pitch, f)
  (focal-plane form), α being the along-track look angle.
* attitude and alignment: R = Rz(yaw)·Ry(pitch)·Rx(roll) takes body (sensor) vectors to
  the orbital (body) frame; zero angles = sensor aligned with the orbital frame (nadir).
* ECI is the frame whose rotation to ECEF is θG alone (no precession, nutation or polar
  motion are applied); UTC is used for UT1 (|UT1 − UTC| < 0.9 s).
* pixel (GDAL): line i is the row [i, i + 1), its centre at row = i + 0.5, so
  t(row) = first_line_time_s + (row − 0.5)·line_period_s; detector j is the column [j, j + 1),
  its centre at col = j + 0.5.
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass, field

import numpy as np

from ..errors import SensorModelError
from ..geodesy import ecef_xyz_to_geodetic as ecef_to_geodetic  # WGS84, ECEF stacked (…, 3)
from ..geodesy import geodetic_to_ecef_xyz as geodetic_to_ecef

WGS84_A = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_B = WGS84_A * (1.0 - WGS84_F)

SIDEREAL_RATE_DEG_PER_DAY = 360.98564724  # Curtis eq. 5.50: θG = θG0 + 360.98564724·UT/24
SIDEREAL_VALID_YEARS = (1901, 2099)


# --------------------------------------------------------------------------- time


def julian_day_0(year: int, month: int, day: int) -> float:
    """Julian day number at 0 h UT (Curtis eq. 5.48), valid for 1901–2099."""
    _check_year(year)
    return 367 * year - int(7 * (year + int((month + 9) / 12)) / 4) + int(275 * month / 9) + day + 1721013.5


def _check_year(year) -> None:
    lo, hi = SIDEREAL_VALID_YEARS
    years = np.atleast_1d(year)
    if np.any(years < lo) or np.any(years > hi):
        bad = int(years[(years < lo) | (years > hi)][0])
        raise SensorModelError(
            f"date in year {bad} is outside {lo}–{hi}, the validity range of the Greenwich "
            "sidereal-angle formula (Curtis eq. 5.48); check the scene's UTC epoch and time offsets"
        )


def greenwich_sidereal_deg_from_j0(j0, ut_hours) -> np.ndarray:
    """θG in degrees [0, 360) from J0 (0 h UT of the day) and UT in hours (Curtis 5.49–5.50)."""
    t0 = (np.asarray(j0, dtype=float) - 2451545.0) / 36525.0
    theta_g0 = 100.4606184 + 36000.77004 * t0 + 0.000387933 * t0**2 - 2.583e-8 * t0**3
    theta_g0 = np.mod(theta_g0, 360.0)
    return np.mod(theta_g0 + SIDEREAL_RATE_DEG_PER_DAY * np.asarray(ut_hours, dtype=float) / 24.0, 360.0)


def greenwich_sidereal_deg(year: int, month: int, day: int, ut_hours: float) -> float:
    """Greenwich sidereal angle θG in degrees [0, 360) at a UT date and hour (Curtis Algorithm 5.3)."""
    return float(greenwich_sidereal_deg_from_j0(julian_day_0(year, month, day), ut_hours))


def parse_utc(text: str) -> _dt.datetime:
    """ISO-8601 UTC time ('1996-03-15T09:14:00.25Z', offset '+00:00' or none) → aware datetime."""
    s = str(text).strip()
    if s.endswith(("Z", "z")):
        s = s[:-1] + "+00:00"
    try:
        t = _dt.datetime.fromisoformat(s)
    except ValueError as exc:
        raise SensorModelError(
            f"epoch_utc {text!r} is not an ISO-8601 time; write e.g. '1996-03-15T09:14:00.000Z'"
        ) from exc
    if t.tzinfo is None:
        t = t.replace(tzinfo=_dt.timezone.utc)
    return t.astimezone(_dt.timezone.utc)


def sidereal_angle_rad(epoch: _dt.datetime, t_s) -> np.ndarray:
    """θG (radians) at epoch + t_s seconds, each instant taken on its own UT day (Curtis 5.48–5.50)."""
    t_s = np.asarray(t_s, dtype=float)
    day0 = _dt.datetime(epoch.year, epoch.month, epoch.day, tzinfo=_dt.timezone.utc)
    ut0_h = (epoch - day0).total_seconds() / 3600.0
    ut_h = ut0_h + t_s / 3600.0
    shift = np.floor(ut_h / 24.0)
    lo, hi = SIDEREAL_VALID_YEARS
    if not np.all(np.abs(shift) <= 366.0 * (hi - lo + 1)):  # NaN, or beyond any valid date
        raise SensorModelError(
            f"time offsets up to {np.nanmax(np.abs(t_s)):.3g} s from the epoch reach outside {lo}–{hi}, "
            "the validity range of the Greenwich sidereal-angle formula (Curtis eq. 5.48); check the "
            "scene's ephemeris and attitude times"
        )
    for s in np.unique(shift):  # the calendar days the instants fall on must be valid
        _check_year((day0 + _dt.timedelta(days=float(s))).year)
    j0 = julian_day_0(epoch.year, epoch.month, epoch.day) + shift
    return np.radians(greenwich_sidereal_deg_from_j0(j0, ut_h - 24.0 * shift))


# ----------------------------------------------------------------------- geodesy


def _up_vector(lon_deg, lat_deg) -> np.ndarray:
    lon, lat = np.radians(lon_deg), np.radians(lat_deg)
    return np.stack([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)], axis=-1)


def intersect_ellipsoid(origin, direction, h_m, refine: int = 3) -> np.ndarray:
    """First intersection of rays origin + s·direction (ECEF, (N, 3)) with ellipsoidal height h.

    The quadratic on the WGS84 ellipsoid raised by h (semi-axes a + h, b + h) gives the start;
    `refine` Newton steps along the ray then make the geodetic height exactly h (the raised
    ellipsoid departs from the height-h surface by up to ~f·h/2). NaN rows where the ray misses.
    """
    o = np.asarray(origin, dtype=float)
    d = np.asarray(direction, dtype=float)
    h = np.broadcast_to(np.asarray(h_m, dtype=float), o.shape[:-1])
    ah2 = (WGS84_A + h) ** 2
    bh2 = (WGS84_B + h) ** 2
    qa = (d[..., 0] ** 2 + d[..., 1] ** 2) / ah2 + d[..., 2] ** 2 / bh2
    qb = 2.0 * ((o[..., 0] * d[..., 0] + o[..., 1] * d[..., 1]) / ah2 + o[..., 2] * d[..., 2] / bh2)
    qc = (o[..., 0] ** 2 + o[..., 1] ** 2) / ah2 + o[..., 2] ** 2 / bh2 - 1.0
    disc = qb**2 - 4.0 * qa * qc
    with np.errstate(invalid="ignore"):
        s = (-qb - np.sqrt(disc)) / (2.0 * qa)
    s = np.where((disc >= 0.0) & (s > 0.0), s, np.nan)
    for _ in range(refine):
        p = o + s[..., None] * d
        lon, lat, hp = ecef_to_geodetic(p)
        rate = np.einsum("...i,...i->...", d, _up_vector(lon, lat))  # dh/ds (< 0 going down)
        s = s - (hp - h) / rate
    return o + s[..., None] * d


# ------------------------------------------------------------------ rotations


def rotation_rpy(roll, pitch, yaw) -> np.ndarray:
    """R = Rz(yaw)·Ry(pitch)·Rx(roll) (radians, broadcast) → (…, 3, 3); body vector → reference frame."""
    roll, pitch, yaw = np.broadcast_arrays(
        np.asarray(roll, float), np.asarray(pitch, float), np.asarray(yaw, float)
    )
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    r = np.empty(roll.shape + (3, 3))
    r[..., 0, 0] = cy * cp
    r[..., 0, 1] = cy * sp * sr - sy * cr
    r[..., 0, 2] = cy * sp * cr + sy * sr
    r[..., 1, 0] = sy * cp
    r[..., 1, 1] = sy * sp * sr + cy * cr
    r[..., 1, 2] = sy * sp * cr - cy * sr
    r[..., 2, 0] = -sp
    r[..., 2, 1] = cp * sr
    r[..., 2, 2] = cp * cr
    return r


def orbital_to_eci(r_eci, v_eci) -> np.ndarray:
    """(…, 3, 3) whose columns are the orbital axes in ECI: z = −r/|r|, y = −(r×v)/|r×v|, x = y × z."""
    r = np.asarray(r_eci, dtype=float)
    v = np.asarray(v_eci, dtype=float)
    z = -r / np.linalg.norm(r, axis=-1, keepdims=True)
    n = np.cross(r, v)
    y = -n / np.linalg.norm(n, axis=-1, keepdims=True)
    x = np.cross(y, z)
    return np.stack([x, y, z], axis=-1)


def _rot_z_eci_to_ecef(theta) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    m = np.zeros(np.shape(theta) + (3, 3))
    m[..., 0, 0] = c
    m[..., 0, 1] = s
    m[..., 1, 0] = -s
    m[..., 1, 1] = c
    m[..., 2, 2] = 1.0
    return m


# -------------------------------------------------------------- interpolation


def lagrange_interpolate(times, values, t, points: int) -> np.ndarray:
    """Lagrange interpolation through the `points` samples nearest each t (sliding window).

    times (n,) strictly increasing; values (n, k); t (m,) → (m, k). Windows are shifted
    inward at the ends, so no extrapolation happens inside [times[0], times[-1]].
    """
    times = np.asarray(times, dtype=float)
    values = np.asarray(values, dtype=float)
    t = np.atleast_1d(np.asarray(t, dtype=float))
    n = times.size
    k = min(points, n)
    idx = np.searchsorted(times, t) - k // 2
    start = np.clip(idx, 0, n - k)
    win = start[:, None] + np.arange(k)[None, :]
    tw = times[win]  # (m, k)
    # Lagrange basis weights
    diff = t[:, None] - tw  # (m, k)
    w = np.ones_like(tw)
    for a in range(k):
        for b in range(k):
            if a != b:
                w[:, a] *= diff[:, b] / (tw[:, a] - tw[:, b])
    return np.einsum("mk,mkc->mc", w, values[win])


def _check_series(name: str, times: np.ndarray, minimum: int) -> None:
    if times.ndim != 1 or times.size < minimum:
        raise SensorModelError(
            f"{name}: {times.size} samples, at least {minimum} are needed for the interpolation; "
            "supply more samples or lower the interpolation order"
        )
    if not np.all(np.isfinite(times)):
        raise SensorModelError(f"{name}: a sample time is not a finite number; fix the t_s values")
    steps = np.diff(times)
    if np.any(steps <= 0.0):
        i = int(np.argmax(steps <= 0.0))
        raise SensorModelError(
            f"{name}: sample times are not strictly increasing (sample {i + 1} at t = {times[i + 1]} s "
            f"follows t = {times[i]} s); sort the samples and remove duplicates"
        )


@dataclass
class Ephemeris:
    """ECI positions (m) and velocities (m/s) at times t_s (s after the epoch), Lagrange-interpolated."""

    times_s: np.ndarray
    positions_m: np.ndarray
    velocities_m_s: np.ndarray
    points: int = 8

    def __post_init__(self) -> None:
        self.times_s = np.asarray(self.times_s, dtype=float)
        self.positions_m = np.asarray(self.positions_m, dtype=float).reshape(-1, 3)
        self.velocities_m_s = np.asarray(self.velocities_m_s, dtype=float).reshape(-1, 3)
        if self.points < 2:
            raise SensorModelError("ephemeris: interpolation needs at least 2 points; use e.g. 8")
        _check_series("ephemeris", self.times_s, self.points)
        if len(self.positions_m) != self.times_s.size or len(self.velocities_m_s) != self.times_s.size:
            raise SensorModelError("ephemeris: every sample needs t_s, position_m [x,y,z] and velocity_m_s")
        if not (np.all(np.isfinite(self.positions_m)) and np.all(np.isfinite(self.velocities_m_s))):
            raise SensorModelError("ephemeris: a position or velocity is not a finite number")
        radius = np.linalg.norm(self.positions_m, axis=1)
        if np.any(radius < WGS84_B):
            raise SensorModelError(
                "ephemeris: a position lies inside the Earth (|r| < 6357 km); positions must be ECI in metres"
            )

    def interpolate(self, t_s) -> tuple[np.ndarray, np.ndarray]:
        """(r, v) in ECI at times t_s, each (m, 3)."""
        pv = np.hstack([self.positions_m, self.velocities_m_s])
        out = lagrange_interpolate(self.times_s, pv, t_s, self.points)
        return out[:, :3], out[:, 3:]


@dataclass
class Attitude:
    """Roll, pitch, yaw (radians) of the body in the orbital frame at times t_s, Lagrange-interpolated."""

    times_s: np.ndarray
    roll_rad: np.ndarray
    pitch_rad: np.ndarray
    yaw_rad: np.ndarray
    points: int = 4

    def __post_init__(self) -> None:
        self.times_s = np.asarray(self.times_s, dtype=float)
        self.roll_rad = np.asarray(self.roll_rad, dtype=float)
        self.pitch_rad = np.asarray(self.pitch_rad, dtype=float)
        self.yaw_rad = np.asarray(self.yaw_rad, dtype=float)
        if self.points < 2:
            raise SensorModelError("attitude: interpolation needs at least 2 points (2 = linear)")
        _check_series("attitude", self.times_s, self.points)
        angles = np.stack([self.roll_rad, self.pitch_rad, self.yaw_rad], axis=1)
        if angles.shape[0] != self.times_s.size or not np.all(np.isfinite(angles)):
            raise SensorModelError("attitude: every sample needs finite t_s, roll, pitch and yaw")

    def interpolate(self, t_s) -> np.ndarray:
        """(m, 3) roll, pitch, yaw in radians."""
        angles = np.stack([self.roll_rad, self.pitch_rad, self.yaw_rad], axis=1)
        return lagrange_interpolate(self.times_s, angles, t_s, self.points)


@dataclass
class LinearArray:
    """The detector line: look vectors in the sensor frame.

    Give either ifov_rad (angular detector spacing) or focal_length_mm and detector_pitch_um.
    centre_detector j_c is the (fractional) detector index on the boresight; default (n − 1)/2.
    along_track_angle_rad α tilts the line forward (+) or backward (−) along track.
    """

    detectors: int
    ifov_rad: float | None = None
    focal_length_mm: float | None = None
    detector_pitch_um: float | None = None
    centre_detector: float | None = None
    along_track_angle_rad: float = 0.0

    def __post_init__(self) -> None:
        if int(self.detectors) < 2:
            raise SensorModelError("sensor: detectors must be ≥ 2")
        self.detectors = int(self.detectors)
        if self.centre_detector is None:
            self.centre_detector = (self.detectors - 1) / 2.0
        if self.ifov_rad is None:
            if not self.focal_length_mm or not self.detector_pitch_um:
                raise SensorModelError(
                    "sensor: give ifov_urad, or focal_length_mm and detector_pitch_um (both > 0)"
                )
            if self.focal_length_mm <= 0 or self.detector_pitch_um <= 0:
                raise SensorModelError("sensor: focal_length_mm and detector_pitch_um must be > 0")
        elif not (0.0 < self.ifov_rad < 1e-2):
            raise SensorModelError(
                f"sensor: IFOV {self.ifov_rad} rad is not plausible (0 < IFOV < 0.01 rad); give it in µrad"
            )

    def _tan_across(self, j) -> np.ndarray:
        dj = np.asarray(j, dtype=float) - self.centre_detector
        if self.ifov_rad is not None:
            return np.tan(dj * self.ifov_rad)
        return dj * (self.detector_pitch_um * 1e-3) / self.focal_length_mm

    def _detector_from_tan(self, tan_psi) -> np.ndarray:
        if self.ifov_rad is not None:
            return self.centre_detector + np.arctan(tan_psi) / self.ifov_rad
        return self.centre_detector + tan_psi * self.focal_length_mm / (self.detector_pitch_um * 1e-3)

    def look_vectors(self, j) -> np.ndarray:
        """Unit look vectors (m, 3) in the sensor frame for fractional detector indices j."""
        tan_psi = np.atleast_1d(self._tan_across(j))
        u = np.stack(np.broadcast_arrays(np.tan(self.along_track_angle_rad), -tan_psi, 1.0), axis=-1)
        return u / np.linalg.norm(u, axis=-1, keepdims=True)


@dataclass
class PushbroomModel:
    """The LOS model of one push-broom scene; implements core.sensor.SensorModel.

    Times are seconds after `epoch` (UTC). The ephemeris and the attitude must cover
    [t(row = 0), t(row = lines)], the whole image time span.
    """

    lines: int
    samples: int
    epoch: _dt.datetime
    first_line_time_s: float
    line_period_s: float
    sensor: LinearArray
    ephemeris: Ephemeris
    attitude: Attitude
    alignment_rad: tuple = (0.0, 0.0, 0.0)  # roll, pitch, yaw: sensor → body
    name: str = ""
    max_iterations: int = 30
    line_times_s: np.ndarray | None = None  # optional time of every line (overrides the period)
    _alignment: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if int(self.lines) < 2 or int(self.samples) < 2:
            raise SensorModelError("image: lines and samples must be ≥ 2")
        self.lines, self.samples = int(self.lines), int(self.samples)
        if self.sensor.detectors != self.samples:
            raise SensorModelError(
                f"sensor has {self.sensor.detectors} detectors but the image has {self.samples} samples; "
                "one detector per image column is expected"
            )
        if self.line_times_s is not None:
            lt = np.asarray(self.line_times_s, dtype=float).ravel()
            if lt.size != self.lines or not np.all(np.isfinite(lt)):
                raise SensorModelError(
                    f"timing: line_times_s has {lt.size} finite values but the image has {self.lines} lines; "
                    "give one time per line"
                )
            if np.any(np.diff(lt) <= 0):
                raise SensorModelError(
                    "timing: line_times_s are not strictly increasing; lines must be in time order"
                )
            self.line_times_s = lt
            self.first_line_time_s = float(lt[0])
            self.line_period_s = float((lt[-1] - lt[0]) / (lt.size - 1))
        if not (np.isfinite(self.line_period_s) and self.line_period_s > 0):
            raise SensorModelError("timing: line_period_s must be a positive number of seconds")
        if isinstance(self.epoch, str):
            self.epoch = parse_utc(self.epoch)
        t_a, t_b = self.time_span_s
        for name, times in (("ephemeris", self.ephemeris.times_s), ("attitude", self.attitude.times_s)):
            if times[0] > t_a or times[-1] < t_b:
                raise SensorModelError(
                    f"{name} covers t = {times[0]:.3f} … {times[-1]:.3f} s but the image spans "
                    f"t = {t_a:.3f} … {t_b:.3f} s after the epoch; supply {name} samples over the "
                    "whole image (with a margin) or correct first_line_time_s / line_period_s"
                )
        # validity of the sidereal formula over everything the model may evaluate
        sidereal_angle_rad(self.epoch, np.array([self.ephemeris.times_s[0], self.ephemeris.times_s[-1]]))
        self._alignment = rotation_rpy(*self.alignment_rad)

    # SensorModel protocol ------------------------------------------------------
    @property
    def width(self) -> int:
        return self.samples

    @property
    def height(self) -> int:
        return self.lines

    @property
    def time_span_s(self) -> tuple[float, float]:
        """Times of the image's top edge (row 0) and bottom edge (row = lines)."""
        t = self.row_to_time(np.array([0.0, float(self.lines)]))
        return float(t[0]), float(t[1])

    @property
    def coverage_s(self) -> tuple[float, float]:
        """Times where both ephemeris and attitude can be interpolated."""
        return (
            max(self.ephemeris.times_s[0], self.attitude.times_s[0]),
            min(self.ephemeris.times_s[-1], self.attitude.times_s[-1]),
        )

    def row_to_time(self, row) -> np.ndarray:
        """t = first_line_time_s + (row − 0.5)·line_period_s, or the line-time table interpolated
        linearly (extrapolated with the end intervals)."""
        i = np.asarray(row, dtype=float) - 0.5
        if self.line_times_s is None:
            return self.first_line_time_s + i * self.line_period_s
        lt = self.line_times_s
        t = np.interp(i, np.arange(lt.size), lt)
        t = np.where(i < 0, lt[0] + i * (lt[1] - lt[0]), t)
        return np.where(i > lt.size - 1, lt[-1] + (i - (lt.size - 1)) * (lt[-1] - lt[-2]), t)

    def time_to_row(self, t_s) -> np.ndarray:
        """Inverse of row_to_time."""
        t = np.asarray(t_s, dtype=float)
        if self.line_times_s is None:
            return (t - self.first_line_time_s) / self.line_period_s + 0.5
        lt = self.line_times_s
        i = np.interp(t, lt, np.arange(lt.size, dtype=float))
        i = np.where(t < lt[0], (t - lt[0]) / (lt[1] - lt[0]), i)
        i = np.where(t > lt[-1], lt.size - 1 + (t - lt[-1]) / (lt[-1] - lt[-2]), i)
        return i + 0.5

    def _sensor_to_ecef(self, t_s) -> tuple[np.ndarray, np.ndarray]:
        """Satellite ECEF position (m, 3) and sensor → ECEF rotation (m, 3, 3) at times t_s."""
        r, v = self.ephemeris.interpolate(t_s)
        att = self.attitude.interpolate(t_s)
        m_b2o = rotation_rpy(att[:, 0], att[:, 1], att[:, 2])
        m_o2i = orbital_to_eci(r, v)
        m_i2e = _rot_z_eci_to_ecef(sidereal_angle_rad(self.epoch, t_s))
        m = m_i2e @ m_o2i @ m_b2o @ self._alignment
        return np.einsum("mij,mj->mi", m_i2e, r), m

    def line_of_sight(self, col, row) -> tuple[np.ndarray, np.ndarray]:
        """Satellite ECEF position and unit look vector (ECEF), each (m, 3), for pixels (col, row)."""
        col, row = np.broadcast_arrays(np.asarray(col, float), np.asarray(row, float))
        shape = col.shape
        t = self.row_to_time(row.ravel())
        s_ecef, m = self._sensor_to_ecef(t)
        u = np.einsum("mij,mj->mi", m, self.sensor.look_vectors(col.ravel() - 0.5))
        return s_ecef.reshape(shape + (3,)), u.reshape(shape + (3,))

    def pixel_to_ground(self, col, row, h) -> tuple[np.ndarray, np.ndarray]:
        """(col, row, h m) → (lon°, lat°). NaN where the time is outside the ephemeris/attitude
        coverage or the ray misses the raised ellipsoid."""
        col, row, h = np.broadcast_arrays(
            np.asarray(col, float), np.asarray(row, float), np.asarray(h, float)
        )
        shape = col.shape
        c, r, hh = col.ravel(), row.ravel(), h.ravel()
        t = self.row_to_time(r)
        lo, hi = self.coverage_s
        ok = (t >= lo) & (t <= hi) & np.isfinite(c) & np.isfinite(hh)
        lon = np.full(c.shape, np.nan)
        lat = np.full(c.shape, np.nan)
        if np.any(ok):
            s, u = self.line_of_sight(c[ok], r[ok])
            p = intersect_ellipsoid(s, u, hh[ok])
            lo_, la_, _ = ecef_to_geodetic(p)
            lon[ok], lat[ok] = lo_, la_
        return lon.reshape(shape), lat.reshape(shape)

    def pixel_to_ground_checked(self, col, row, h) -> tuple[np.ndarray, np.ndarray]:
        """As pixel_to_ground but raises SensorModelError where a ray misses the Earth."""
        lon, lat = self.pixel_to_ground(col, row, h)
        bad = ~np.isfinite(lon)
        if np.any(bad):
            i = int(np.argmax(bad.ravel()))
            c = np.broadcast_to(col, bad.shape).ravel()[i]
            r = np.broadcast_to(row, bad.shape).ravel()[i]
            raise SensorModelError(
                f"the line of sight of pixel (col {c:.1f}, row {r:.1f}) misses the Earth (or lies outside "
                "the ephemeris/attitude time coverage); check the attitude angles, the alignment and the IFOV"
            )
        return lon, lat

    def ground_to_pixel(self, lon, lat, h) -> tuple[np.ndarray, np.ndarray]:
        """(lon°, lat°, h m) → (col, row), solving for the imaging time by Newton iteration.

        NaN where the point is behind the sensor or its imaging time falls outside the
        ephemeris/attitude coverage."""
        lon, lat, h = np.broadcast_arrays(
            np.asarray(lon, float), np.asarray(lat, float), np.asarray(h, float)
        )
        shape = lon.shape
        p = geodetic_to_ecef(lon.ravel(), lat.ravel(), h.ravel())
        m = p.shape[0]
        lo, hi = self.coverage_s
        tan_a = np.tan(self.sensor.along_track_angle_rad)

        def residual(t):
            s, rot = self._sensor_to_ecef(t)
            # the ground point co-rotates with the Earth: use the ECEF frame at time t throughout
            u = np.einsum("mji,mj->mi", rot, p - s)
            return u[:, 0] / u[:, 2] - tan_a, u

        # start from the linear interpolation between the two ends of the image
        t_a, t_b = self.time_span_s
        f_a, _ = residual(np.full(m, t_a))
        f_b, _ = residual(np.full(m, t_b))
        with np.errstate(invalid="ignore", divide="ignore"):
            t = t_a + (t_b - t_a) * f_a / (f_a - f_b)
        t = np.clip(np.where(np.isfinite(t), t, 0.5 * (t_a + t_b)), lo, hi)
        dt = 1e-3 * self.line_period_s
        converged = np.zeros(m, dtype=bool)
        for _ in range(self.max_iterations):
            f, _ = residual(t)
            f2, _ = residual(t + dt)
            deriv = (f2 - f) / dt
            with np.errstate(invalid="ignore", divide="ignore"):
                step = -f / deriv
            step = np.where(np.isfinite(step), step, 0.0)
            t_new = np.clip(t + step, lo, hi)
            converged = np.abs(t_new - t) < 1e-9 * self.line_period_s
            t = t_new
            if np.all(converged | ~np.isfinite(f)):
                break
        f, u = residual(t)
        with np.errstate(invalid="ignore", divide="ignore"):
            j = self.sensor._detector_from_tan(-u[:, 1] / u[:, 2])
        good = (u[:, 2] > 0) & (np.abs(f) < 1e-7) & np.isfinite(j)  # 1e-7 ≈ 0.003 IFOV: a real solution
        col = np.where(good, j + 0.5, np.nan)
        row = np.where(good, self.time_to_row(t), np.nan)
        return col.reshape(shape), row.reshape(shape)

    # helpers -------------------------------------------------------------------
    def footprint(self, h: float = 0.0, n: int = 5) -> tuple[np.ndarray, np.ndarray]:
        """lon, lat of n points per image edge (clockwise from the top-left corner) at height h."""
        e = np.linspace(0.0, 1.0, n)
        w, ht = float(self.samples), float(self.lines)
        col = np.concatenate([e * w, np.full(n, w), (1 - e) * w, np.zeros(n)])
        row = np.concatenate([np.zeros(n), e * ht, np.full(n, ht), (1 - e) * ht])
        return self.pixel_to_ground_checked(col, row, h)

    def ground_sample_distance_m(self, h: float = 0.0) -> tuple[float, float]:
        """(across-track, along-track) ground distance between neighbouring pixels at the scene centre."""
        c, r = self.samples / 2.0, self.lines / 2.0
        lon, lat = self.pixel_to_ground(np.array([c, c + 1, c]), np.array([r, r, r + 1]), h)
        p = geodetic_to_ecef(lon, lat, h)
        return float(np.linalg.norm(p[1] - p[0])), float(np.linalg.norm(p[2] - p[0]))
