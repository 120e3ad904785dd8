"""Rational Polynomial Coefficients (RPC00B, GDAL's term order) as a sensor model.

Normalization and evaluation (method.md §5)::

    L = (lon − LONG_OFF)/LONG_SCALE,  P = (lat − LAT_OFF)/LAT_SCALE,  H = (h − HEIGHT_OFF)/HEIGHT_SCALE
    line = LINE_NUM(L, P, H)/LINE_DEN(L, P, H) · LINE_SCALE + LINE_OFF      (same for samp)
    terms: 1, L, P, H, LP, LH, PH, L², P², H², PLH, L³, LP², LH², L²P, P³, PH², L²H, P²H, H³

Ground is (lon°, lat°, h m); h is whatever height the RPC was fitted in (GDAL treats it
as ellipsoidal, method.md §6).  Pixel coordinates at the public API are GDAL's
(col, row) with the origin at the top-left *corner* of the top-left pixel.  RPC image
coordinates (samp, line) have their origin at the *centre* of the top-left pixel:
``samp = col − 0.5``, ``line = row − 0.5`` (GDAL ≥ 2.1 adds the 0.5 back when it
evaluates RPCs).  That shift lives only in `pixel_to_rpc_image` / `rpc_image_to_pixel`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import RpcError

__all__ = [
    "PIXEL_CENTRE_OFFSET",
    "RPC_TERMS",
    "RPC_TERM_NAMES",
    "RpcModel",
    "n_terms",
    "pixel_to_rpc_image",
    "rpc_image_to_pixel",
    "rpc_terms",
]

#: Offset between GDAL pixel coordinates (corner origin) and RPC image coordinates
#: (centre origin).  The ONLY place the half-pixel convention is written down.
PIXEL_CENTRE_OFFSET = 0.5

#: Exponents (of L, P, H) of the 20 RPC00B terms in GDAL's order.
RPC_TERMS = np.array(
    [
        (0, 0, 0),  # 1
        (1, 0, 0),  # L
        (0, 1, 0),  # P
        (0, 0, 1),  # H
        (1, 1, 0),  # LP
        (1, 0, 1),  # LH
        (0, 1, 1),  # PH
        (2, 0, 0),  # L²
        (0, 2, 0),  # P²
        (0, 0, 2),  # H²
        (1, 1, 1),  # PLH
        (3, 0, 0),  # L³
        (1, 2, 0),  # LP²
        (1, 0, 2),  # LH²
        (2, 1, 0),  # L²P
        (0, 3, 0),  # P³
        (0, 1, 2),  # PH²
        (2, 0, 1),  # L²H
        (0, 2, 1),  # P²H
        (0, 0, 3),  # H³
    ],
    dtype=int,
)
RPC_TERM_NAMES = "1 L P H LP LH PH L2 P2 H2 PLH L3 LP2 LH2 L2P P3 PH2 L2H P2H H3".split()

_GDAL_SCALARS = (
    ("LINE_OFF", "line_off"),
    ("SAMP_OFF", "samp_off"),
    ("LAT_OFF", "lat_off"),
    ("LONG_OFF", "long_off"),
    ("HEIGHT_OFF", "height_off"),
    ("LINE_SCALE", "line_scale"),
    ("SAMP_SCALE", "samp_scale"),
    ("LAT_SCALE", "lat_scale"),
    ("LONG_SCALE", "long_scale"),
    ("HEIGHT_SCALE", "height_scale"),
)
_GDAL_COEFFS = (
    ("LINE_NUM_COEFF", "line_num"),
    ("LINE_DEN_COEFF", "line_den"),
    ("SAMP_NUM_COEFF", "samp_num"),
    ("SAMP_DEN_COEFF", "samp_den"),
)
_GDAL_OPTIONAL = (
    ("MIN_LONG", "min_long"),
    ("MIN_LAT", "min_lat"),
    ("MAX_LONG", "max_long"),
    ("MAX_LAT", "max_lat"),
    ("ERR_BIAS", "err_bias_m"),
    ("ERR_RAND", "err_rand_m"),
)


def n_terms(order: int) -> int:
    """Number of polynomial terms of total degree ≤ order (1 → 4, 2 → 10, 3 → 20)."""
    if order not in (1, 2, 3):
        raise RpcError(f"RPC order {order!r} is not supported: choose 1, 2 or 3.")
    return {1: 4, 2: 10, 3: 20}[order]


def rpc_terms(L, P, H) -> np.ndarray:
    """The 20 RPC00B terms of normalized (L, P, H), shape (..., 20)."""
    L = np.asarray(L, float)
    P = np.asarray(P, float)
    H = np.asarray(H, float)
    L, P, H = np.broadcast_arrays(L, P, H)
    L2, P2, H2 = L * L, P * P, H * H
    one = np.ones_like(L)
    return np.stack(
        [
            one, L, P, H, L * P, L * H, P * H, L2, P2, H2,
            P * L * H, L2 * L, L * P2, L * H2, L2 * P, P2 * P, P * H2, L2 * H, P2 * H, H2 * H,
        ],
        axis=-1,
    )  # fmt: skip


def _rpc_terms_dlp(L, P, H) -> tuple[np.ndarray, np.ndarray]:
    """∂terms/∂L and ∂terms/∂P, shape (..., 20) each."""
    L, P, H = np.broadcast_arrays(np.asarray(L, float), np.asarray(P, float), np.asarray(H, float))
    z = np.zeros_like(L)
    o = np.ones_like(L)
    dL = np.stack(
        [z, o, z, z, P, H, z, 2 * L, z, z, P * H, 3 * L * L, P * P, H * H, 2 * L * P, z, z, 2 * L * H, z, z],
        axis=-1,
    )
    dP = np.stack(
        [z, z, o, z, L, z, H, z, 2 * P, z, L * H, z, 2 * L * P, z, L * L, 3 * P * P, H * H, z, 2 * P * H, z],
        axis=-1,
    )
    return dL, dP


def pixel_to_rpc_image(col, row) -> tuple[np.ndarray, np.ndarray]:
    """GDAL pixel (col, row), corner origin → RPC image (samp, line), centre origin."""
    return np.asarray(col, float) - PIXEL_CENTRE_OFFSET, np.asarray(row, float) - PIXEL_CENTRE_OFFSET


def rpc_image_to_pixel(samp, line) -> tuple[np.ndarray, np.ndarray]:
    """RPC image (samp, line), centre origin → GDAL pixel (col, row), corner origin."""
    return np.asarray(samp, float) + PIXEL_CENTRE_OFFSET, np.asarray(line, float) + PIXEL_CENTRE_OFFSET


def _coeff20(values, name: str) -> np.ndarray:
    a = np.asarray(values, float).ravel()
    if a.size > 20:
        raise RpcError(f"{name} has {a.size} coefficients; an RPC00B polynomial has 20.")
    out = np.zeros(20)
    out[: a.size] = a
    if not np.all(np.isfinite(out)):
        raise RpcError(f"{name} contains NaN or infinite coefficients; refit the RPC.")
    return out


def _fmt(v: float) -> str:
    return repr(float(v))


@dataclass
class RpcModel:
    """An RPC00B model.  Implements the `core.sensor.SensorModel` protocol.

    Offsets/scales in degrees (lat/long), metres (height) and RPC image pixels
    (line/samp, centre origin).  ``err_bias_m``/``err_rand_m`` are the RPC00B error
    estimates in metres; ``min_long``… the footprint in degrees; ``width``/``height``
    the image size in pixels when known (``height`` is the number of rows, not a
    ground height).
    """

    line_off: float
    samp_off: float
    lat_off: float
    long_off: float
    height_off: float
    line_scale: float
    samp_scale: float
    lat_scale: float
    long_scale: float
    height_scale: float
    line_num: np.ndarray
    line_den: np.ndarray
    samp_num: np.ndarray
    samp_den: np.ndarray
    min_long: float | None = None
    min_lat: float | None = None
    max_long: float | None = None
    max_lat: float | None = None
    err_bias_m: float | None = None
    err_rand_m: float | None = None
    width: int | None = None
    height: int | None = None
    extra_metadata: dict = field(default_factory=dict)

    def __post_init__(self):
        for _key, attr in _GDAL_SCALARS:
            v = float(getattr(self, attr))
            if not np.isfinite(v):
                raise RpcError(f"RPC {attr} is not finite; refit the RPC.")
            setattr(self, attr, v)
        for attr in ("line_scale", "samp_scale", "lat_scale", "long_scale", "height_scale"):
            if getattr(self, attr) == 0.0:
                raise RpcError(f"RPC {attr} is zero; the model cannot be normalized.")
        for _key, attr in _GDAL_COEFFS:
            setattr(self, attr, _coeff20(getattr(self, attr), attr))

    # -- evaluation ------------------------------------------------------------------

    def normalize_ground(self, lon, lat, h) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(lon°, lat°, h m) → normalized (L, P, H)."""
        return (
            (np.asarray(lon, float) - self.long_off) / self.long_scale,
            (np.asarray(lat, float) - self.lat_off) / self.lat_scale,
            (np.asarray(h, float) - self.height_off) / self.height_scale,
        )

    def ground_to_rpc_image(self, lon, lat, h) -> tuple[np.ndarray, np.ndarray]:
        """(lon°, lat°, h m) → RPC image (samp, line), centre-of-pixel origin."""
        t = rpc_terms(*self.normalize_ground(lon, lat, h))
        with np.errstate(divide="ignore", invalid="ignore"):
            line = (t @ self.line_num) / (t @ self.line_den) * self.line_scale + self.line_off
            samp = (t @ self.samp_num) / (t @ self.samp_den) * self.samp_scale + self.samp_off
        return samp, line

    def ground_to_pixel(self, lon, lat, h) -> tuple[np.ndarray, np.ndarray]:
        """(lon°, lat°, h m) → GDAL pixel (col, row), corner origin."""
        return rpc_image_to_pixel(*self.ground_to_rpc_image(lon, lat, h))

    def pixel_to_ground(
        self, col, row, h, tol_px: float = 1e-10, max_iterations: int = 30
    ) -> tuple[np.ndarray, np.ndarray]:
        """GDAL pixel (col, row) and height h (m) → (lon°, lat°), by Newton iteration.

        Starts from the RPC's ground offset; points that do not converge give NaN.
        """
        samp, line = pixel_to_rpc_image(col, row)
        samp, line, h = np.broadcast_arrays(samp, line, np.asarray(h, float))
        shape = samp.shape
        s = samp.ravel().astype(float)
        ln = line.ravel().astype(float)
        H = ((h.ravel() - self.height_off) / self.height_scale).astype(float)
        L = np.zeros_like(s)
        P = np.zeros_like(s)
        done = np.zeros(s.shape, bool)
        for _ in range(max_iterations):
            t = rpc_terms(L, P, H)
            dL, dP = _rpc_terms_dlp(L, P, H)
            with np.errstate(divide="ignore", invalid="ignore"):
                rows = []
                for num, den, scale, off, target in (
                    (self.samp_num, self.samp_den, self.samp_scale, self.samp_off, s),
                    (self.line_num, self.line_den, self.line_scale, self.line_off, ln),
                ):
                    n, d = t @ num, t @ den
                    val = n / d * scale + off
                    dn_l, dd_l = dL @ num, dL @ den
                    dn_p, dd_p = dP @ num, dP @ den
                    j_l = (dn_l * d - n * dd_l) / (d * d) * scale
                    j_p = (dn_p * d - n * dd_p) / (d * d) * scale
                    rows.append((target - val, j_l, j_p))
                (r0, a, b), (r1, c, e) = rows
                det = a * e - b * c
                dl = (r0 * e - b * r1) / det
                dp = (a * r1 - c * r0) / det
            dl = np.where(done, 0.0, dl)
            dp = np.where(done, 0.0, dp)
            L = L + dl
            P = P + dp
            done = done | (np.hypot(r0, r1) < tol_px)
            if np.all(done | ~np.isfinite(L) | ~np.isfinite(P)):
                break
        # final residual check
        s_chk, l_chk = self.ground_to_rpc_image(L * self.long_scale + self.long_off,
                                                P * self.lat_scale + self.lat_off,
                                                H * self.height_scale + self.height_off)  # fmt: skip
        bad = ~(np.hypot(s_chk - s, l_chk - ln) < max(tol_px, 1e-6))
        lon = L * self.long_scale + self.long_off
        lat = P * self.lat_scale + self.lat_off
        lon[bad] = np.nan
        lat[bad] = np.nan
        return lon.reshape(shape), lat.reshape(shape)

    # -- GDAL metadata -----------------------------------------------------------------

    def to_gdal_metadata(self) -> dict:
        """GDAL's RPC metadata dict (domain "RPC"): every key, full precision strings."""
        md = {key: _fmt(getattr(self, attr)) for key, attr in _GDAL_SCALARS}
        for key, attr in _GDAL_COEFFS:
            md[key] = " ".join(_fmt(c) for c in getattr(self, attr))
        for key, attr in _GDAL_OPTIONAL:
            v = getattr(self, attr)
            if v is not None:
                md[key] = _fmt(v)
        return md

    @classmethod
    def from_gdal_metadata(cls, md: dict, width: int | None = None, height: int | None = None) -> RpcModel:
        """Build from GDAL's RPC metadata (a dict or a list of "KEY=VALUE" strings)."""
        if md is None:
            raise RpcError("The dataset has no RPC metadata; write RPCs first or choose another file.")
        if isinstance(md, (list, tuple)):
            md = dict(item.split("=", 1) for item in md if "=" in item)
        missing = [k for k, _ in _GDAL_SCALARS + _GDAL_COEFFS if k not in md]
        if missing:
            raise RpcError(f"RPC metadata lacks {', '.join(missing)}; the RPC file is incomplete.")
        kw = {}
        try:
            for key, attr in _GDAL_SCALARS:
                kw[attr] = float(str(md[key]).strip().split()[0])
            for key, attr in _GDAL_COEFFS:
                vals = [float(v) for v in str(md[key]).replace(",", " ").split()]
                if len(vals) != 20:
                    raise RpcError(f"RPC {key} has {len(vals)} values; 20 are required.")
                kw[attr] = np.array(vals)
            for key, attr in _GDAL_OPTIONAL:
                if key in md and str(md[key]).strip():
                    kw[attr] = float(str(md[key]).strip().split()[0])
        except ValueError as exc:
            raise RpcError(f"RPC metadata has a value that is not a number ({exc}).") from exc
        known = {k for k, _ in _GDAL_SCALARS + _GDAL_COEFFS + _GDAL_OPTIONAL}
        extra = {k: v for k, v in md.items() if k not in known}
        return cls(**kw, width=width, height=height, extra_metadata=extra)

    def copy_with(self, **changes) -> RpcModel:
        """A copy with some fields replaced (coefficient arrays are copied)."""
        d = {f: getattr(self, f) for f in self.__dataclass_fields__}
        for _key, attr in _GDAL_COEFFS:
            d[attr] = np.array(d[attr], float)
        d["extra_metadata"] = dict(d["extra_metadata"])
        d.update(changes)
        return RpcModel(**d)
