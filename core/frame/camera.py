"""Frame camera: focal length, principal points, radial distortion (method.md §3), and the
complete frame photo (camera + interior + exterior orientation).

Units: image coordinates ξ, η, focal length and radial distance r in millimetres; the
distortion value Δr in micrometres.

Radial distortion Δr(r) = k0 + k1·r + k2·r³ + k3·r⁵ (optionally without k0, optionally
+ k4·r⁷), r in mm, Δr in µm.  Internal sign convention: Δr is *observed (measured) minus
ideal, positive outward* — a positive Δr moves the observed point away from the principal
point of best symmetry s.  For an ideal point p the observed point is (method.md §3)

    p' = p + Δr(|p − s|) · (p − s)/|p − s|        (Δr converted to mm)

— the factor is the distortion value Δr(d), not the distance d.  `RadialDistortion.fit`
takes the calibration table's sign as an explicit option: ``sign=+1`` (default) when the
table is "measured minus ideal, positive outward" (the usual calibration-report form),
``sign=-1`` when it tabulates corrections (ideal minus measured).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConvergenceError, GeometryError, InputError
from .exterior import ExteriorOrientation, ground_to_image, image_to_ground
from .interior import InteriorOrientation
from .lens import BrownDistortion
from .refraction import AtmosphericRefraction

_K_NAMES = {0: "k0", 1: "k1", 3: "k2", 5: "k3", 7: "k4"}


class RadialDistortion:
    """Symmetric radial distortion Δr(r) in µm for r in mm (observed − ideal, positive outward).

    ``terms`` are the powers of r used, a subset of (0, 1, 3, 5, 7); ``coefficients`` the
    matching k values in µm/mmᵖ.  After :meth:`fit`, ``r_mm``, ``delta_r_um`` (the table with
    the sign applied), ``residuals_um`` (fitted − tabulated) and ``rms_um`` are set.
    """

    def __init__(self, coefficients, terms=(0, 1, 3, 5)):
        terms = tuple(int(t) for t in terms)
        if not terms or any(t not in _K_NAMES for t in terms) or len(set(terms)) != len(terms):
            raise InputError(
                f"Radial distortion terms must be distinct powers among 0, 1, 3, 5, 7; got {terms}."
            )
        coefficients = np.asarray(coefficients, dtype=float).reshape(-1)
        if coefficients.shape[0] != len(terms):
            raise InputError(
                f"{coefficients.shape[0]} distortion coefficients for {len(terms)} terms {terms}: "
                "give one coefficient per power of r."
            )
        if not np.all(np.isfinite(coefficients)):
            raise InputError("Radial distortion coefficients contain NaN or infinite values.")
        self.terms = terms
        self.coefficients = coefficients
        self.r_mm = np.zeros(0)
        self.delta_r_um_table = np.zeros(0)
        self.residuals_um = np.zeros(0)
        self.rms_um = float("nan")
        self.sign = 1

    @classmethod
    def from_k(cls, k0=0.0, k1=0.0, k2=0.0, k3=0.0, k4=None, with_k0=True) -> RadialDistortion:
        """Build from named coefficients: Δr = k0 + k1 r + k2 r³ + k3 r⁵ (+ k4 r⁷), µm of mm."""
        terms = ([0] if with_k0 else []) + [1, 3, 5] + ([7] if k4 is not None else [])
        vals = {0: k0, 1: k1, 3: k2, 5: k3, 7: k4}
        return cls([vals[t] for t in terms], terms)

    @classmethod
    def fit(
        cls, r_mm, delta_r_um, sign: int = +1, with_k0: bool = True, with_r7: bool = False
    ) -> RadialDistortion:
        """Least-squares fit to a calibration table (r in mm, Δr in µm).

        sign=+1: the table is "measured minus ideal, positive outward"; sign=−1: the table
        is the opposite (corrections, ideal minus measured) and is negated before the fit.
        """
        if sign not in (1, -1):
            raise InputError(f"Distortion table sign must be +1 or -1; got {sign!r}.")
        try:
            r = np.asarray(r_mm, dtype=float).reshape(-1)
            dr = np.asarray(delta_r_um, dtype=float).reshape(-1)
        except (TypeError, ValueError) as exc:
            raise InputError("The distortion table must contain numbers (r in mm, Δr in µm).") from exc
        if r.shape != dr.shape:
            raise InputError(
                f"The distortion table has {r.size} radii but {dr.size} Δr values: give one Δr per radius."
            )
        bad = ~(np.isfinite(r) & np.isfinite(dr))
        if bad.any():
            raise InputError(
                f"The distortion table has NaN or infinite values in row(s) "
                f"{', '.join(str(i + 1) for i in np.flatnonzero(bad))}: fix or remove them."
            )
        if np.any(r < 0):
            raise InputError("Radial distances in the distortion table must be ≥ 0 mm.")
        terms = ([0] if with_k0 else []) + [1, 3, 5] + ([7] if with_r7 else [])
        distinct = np.unique(r[r > 0] if not with_k0 else r)
        if distinct.size < len(terms):
            raise GeometryError(
                f"The distortion table has {distinct.size} distinct radii, fewer than the {len(terms)} "
                f"coefficients of Δr = {' + '.join(_K_NAMES[t] + '·r^' + str(t) for t in terms)}. "
                "Enter more rows or drop terms (k0, r⁷)."
            )
        scale = float(np.max(r))
        rn = r / scale
        a = np.column_stack([rn**t for t in terms])
        y = sign * dr
        sol, _, rank, sv = np.linalg.lstsq(a, y, rcond=None)
        if rank < len(terms) or sv[-1] < 1e-12 * sv[0]:
            raise GeometryError(
                "The distortion table cannot determine the polynomial coefficients (radii too few or too "
                "close together). Enter rows spread over the whole radius range or drop terms."
            )
        coeffs = np.array([c / scale**t for c, t in zip(sol, terms)])
        out = cls(coeffs, terms)
        out.sign = int(sign)
        out.r_mm = r
        out.delta_r_um_table = y
        out.residuals_um = out.delta_r_um(r) - y
        out.rms_um = float(np.sqrt(np.mean(out.residuals_um**2)))
        return out

    def delta_r_um(self, r_mm) -> np.ndarray:
        """Δr in µm at radial distance(s) r in mm (observed − ideal, positive outward)."""
        r = np.asarray(r_mm, dtype=float)
        out = np.zeros_like(r)
        for c, t in zip(self.coefficients, self.terms):
            out = out + c * r**t
        return out

    def derivative(self, r_mm) -> np.ndarray:
        """dΔr/dr in µm/mm."""
        r = np.asarray(r_mm, dtype=float)
        out = np.zeros_like(r)
        for c, t in zip(self.coefficients, self.terms):
            if t > 0:
                out = out + t * c * r ** (t - 1)
        return out

    @property
    def k(self) -> dict:
        """Named coefficients {k0, k1, k2, k3[, k4]} (absent terms omitted)."""
        return {_K_NAMES[t]: float(c) for c, t in zip(self.coefficients, self.terms)}

    def to_dict(self) -> dict:
        d = {"terms": list(self.terms), "coefficients": [float(c) for c in self.coefficients], **self.k}
        if self.r_mm.size:
            d["table"] = {
                "r_mm": self.r_mm.tolist(),
                "delta_r_um": (self.sign * self.delta_r_um_table).tolist(),
                "sign": self.sign,
            }
            d["rms_um"] = self.rms_um
        return d

    @classmethod
    def from_dict(cls, d: dict) -> RadialDistortion:
        try:
            out = cls(d["coefficients"], d.get("terms", (0, 1, 3, 5)))
        except (KeyError, TypeError) as exc:
            raise InputError(f"Radial distortion record is incomplete or malformed: {exc!r}.") from exc
        t = d.get("table")
        if t:
            out.sign = int(t.get("sign", 1))
            out.r_mm = np.asarray(t["r_mm"], float)
            out.delta_r_um_table = out.sign * np.asarray(t["delta_r_um"], float)
            out.residuals_um = out.delta_r_um(out.r_mm) - out.delta_r_um_table
            out.rms_um = float(np.sqrt(np.mean(out.residuals_um**2))) if out.r_mm.size else float("nan")
        return out

    def __repr__(self) -> str:
        ks = ", ".join(f"{k}={v:.6g}" for k, v in self.k.items())
        return f"RadialDistortion({ks})"


def _pair(v, name: str) -> tuple[float, float]:
    try:
        a, b = (float(x) for x in v)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be a pair of numbers (ξ, η) in mm; got {v!r}.") from exc
    if not (math.isfinite(a) and math.isfinite(b)):
        raise InputError(f"{name} contains NaN or infinite values: {v!r}.")
    return a, b


@dataclass
class FrameCamera:
    """Metric frame camera from its calibration report (all lengths mm).

    principal_point_mm: principal point of autocollimation (PPA, ξ0, η0) used in collinearity;
    symmetry_point_mm: principal point of best symmetry (PBS), the centre of radial
    distortion (default: the PPA); fiducials_mm: calibrated fiducial coordinates by id.
    distortion: the radial polynomial of a calibration table (about the PBS) or a Brown–Conrady
    model (core/frame/lens.py, about the PPA, with this focal length).
    """

    focal_mm: float
    principal_point_mm: tuple = (0.0, 0.0)
    symmetry_point_mm: tuple | None = None
    fiducials_mm: dict = field(default_factory=dict)
    distortion: RadialDistortion | BrownDistortion | None = None
    name: str = ""

    def __post_init__(self):
        try:
            self.focal_mm = float(self.focal_mm)
        except (TypeError, ValueError) as exc:
            raise InputError(f"Focal length must be a number in mm; got {self.focal_mm!r}.") from exc
        if not math.isfinite(self.focal_mm) or self.focal_mm <= 0:
            raise InputError(f"Focal length must be a positive number of mm; got {self.focal_mm!r}.")
        self.principal_point_mm = _pair(self.principal_point_mm, "Principal point")
        if self.symmetry_point_mm is None:
            self.symmetry_point_mm = self.principal_point_mm
        self.symmetry_point_mm = _pair(self.symmetry_point_mm, "Principal point of best symmetry")
        self.fiducials_mm = {str(k): _pair(v, f"Fiducial {k}") for k, v in dict(self.fiducials_mm).items()}

    # ---------------------------------------------------------------- distortion
    def distort(self, xi, eta) -> tuple[np.ndarray, np.ndarray]:
        """Ideal → observed image coordinates (mm): p' = p + Δr(|p − s|)·(p − s)/|p − s|."""
        xi = np.asarray(xi, dtype=float)
        eta = np.asarray(eta, dtype=float)
        if self.distortion is None:
            return xi + 0.0, eta + 0.0
        if isinstance(self.distortion, BrownDistortion):
            return self.distortion.distort(xi, eta, self.principal_point_mm, self.focal_mm)
        sx, sy = self.symmetry_point_mm
        dx, dy = xi - sx, eta - sy
        r = np.hypot(dx, dy)
        with np.errstate(divide="ignore", invalid="ignore"):
            f = np.where(r > 0, 1e-3 * self.distortion.delta_r_um(r) / r, 0.0)
        return xi + f * dx, eta + f * dy

    def undistort(
        self, xi, eta, tol_mm: float = 1e-12, max_iterations: int = 50
    ) -> tuple[np.ndarray, np.ndarray]:
        """Observed → ideal image coordinates (mm), the inverse of :meth:`distort`.

        Radial distortion keeps the direction from s, so the radius is solved by Newton's
        method on ρ + Δr(ρ)/1000 = ρ'; converged to `tol_mm` (far below the 1e-9 mm promised).
        """
        xi = np.asarray(xi, dtype=float)
        eta = np.asarray(eta, dtype=float)
        if self.distortion is None:
            return xi + 0.0, eta + 0.0
        if isinstance(self.distortion, BrownDistortion):
            return self.distortion.undistort(xi, eta, self.principal_point_mm, self.focal_mm)
        sx, sy = self.symmetry_point_mm
        dx, dy = xi - sx, eta - sy
        r_obs = np.hypot(dx, dy)
        rho = r_obs.copy()
        for _ in range(max_iterations):
            g = rho + 1e-3 * self.distortion.delta_r_um(rho) - r_obs
            dg = 1.0 + 1e-3 * self.distortion.derivative(rho)
            step = g / dg
            rho = np.maximum(rho - step, 0.0)
            if not np.any(np.abs(step) > tol_mm):
                break
        else:
            raise ConvergenceError(
                f"Removing the radial distortion did not converge in {max_iterations} iterations "
                f"(the curve {self.distortion!r} is not invertible over the image). Check the "
                "distortion table's units (µm against mm) and sign."
            )
        with np.errstate(divide="ignore", invalid="ignore"):
            f = np.where(r_obs > 0, rho / r_obs, 1.0)
        return sx + f * dx, sy + f * dy

    # ---------------------------------------------------------------- records
    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "focal_mm": self.focal_mm,
            "principal_point_mm": list(self.principal_point_mm),
            "symmetry_point_mm": list(self.symmetry_point_mm),
            "fiducials_mm": {k: list(v) for k, v in self.fiducials_mm.items()},
            "distortion": None if self.distortion is None else self.distortion.to_dict(),
        }

    @classmethod
    def from_dict(cls, d: dict) -> FrameCamera:
        try:
            dist = d.get("distortion")
            return cls(
                focal_mm=d["focal_mm"],
                principal_point_mm=tuple(d.get("principal_point_mm", (0.0, 0.0))),
                symmetry_point_mm=None
                if d.get("symmetry_point_mm") is None
                else tuple(d["symmetry_point_mm"]),
                fiducials_mm={k: tuple(v) for k, v in d.get("fiducials_mm", {}).items()},
                distortion=None
                if not dist
                else BrownDistortion.from_dict(dist)
                if dist.get("model") == "brown"
                else RadialDistortion.from_dict(dist),
                name=d.get("name", ""),
            )
        except (KeyError, TypeError, AttributeError) as exc:
            raise InputError(f"Camera record is incomplete or malformed: {exc!r}.") from exc


@dataclass
class FramePhoto:
    """A scanned frame photo: camera + interior orientation + exterior orientation.

    Ground coordinates are in the photo's object frame (m); pixels are GDAL (corner origin).
    ground → pixel: collinearity (ideal ξ, η) → distort → interior image_to_pixel;
    pixel + Z → ground: interior pixel_to_image → undistort → intersect with the plane Z.
    ``use_distortion=False`` ignores the camera's distortion (or there is none).
    ``refraction`` (core/frame/refraction.py, None = none): the atmosphere bends the ray; the
    collinearity is applied to the *apparent* direction (θ' = θ + K·tan θ from the frame's
    vertical, +z up), in both directions.
    """

    camera: FrameCamera
    interior: InteriorOrientation
    exterior: ExteriorOrientation
    width: int
    height: int
    use_distortion: bool = True
    refraction: AtmosphericRefraction | None = None

    def _distorting(self) -> bool:
        return bool(self.use_distortion and self.camera.distortion is not None)

    def ideal_to_pixel(self, xi, eta) -> tuple[np.ndarray, np.ndarray]:
        """Ideal image coordinates (mm) → pixel (col, row)."""
        if self._distorting():
            xi, eta = self.camera.distort(xi, eta)
        return self.interior.image_to_pixel(xi, eta)

    def pixel_to_ideal(self, col, row) -> tuple[np.ndarray, np.ndarray]:
        """Pixel (col, row) → ideal image coordinates (mm)."""
        xi, eta = self.interior.pixel_to_image(col, row)
        if self._distorting():
            xi, eta = self.camera.undistort(xi, eta)
        return xi, eta

    def ground_to_image(self, x, y, z) -> tuple[np.ndarray, np.ndarray]:
        """Object frame (m) → ideal image coordinates (mm); NaN behind the camera.

        With refraction the ground point is moved along the apparent ray (same distance), so
        that the collinearity images the direction the camera sees."""
        if self.refraction is not None and self.refraction.k_urad != 0.0:
            eo = self.exterior
            dx, dy, dz = self.refraction.apparent(
                np.asarray(x, float) - eo.x0, np.asarray(y, float) - eo.y0, np.asarray(z, float) - eo.z0
            )
            x, y, z = eo.x0 + dx, eo.y0 + dy, eo.z0 + dz
        return ground_to_image(self.exterior, self.camera.focal_mm, self.camera.principal_point_mm, x, y, z)

    def ground_to_pixel(self, x, y, z) -> tuple[np.ndarray, np.ndarray]:
        """Object frame (m) → GDAL pixel (col, row); NaN behind the camera."""
        xi, eta = self.ground_to_image(x, y, z)
        return self.ideal_to_pixel(xi, eta)

    def pixel_to_ground(self, col, row, z) -> tuple[np.ndarray, np.ndarray]:
        """GDAL pixel (col, row) + height Z (m) → object frame (x, y) in m."""
        xi, eta = self.pixel_to_ideal(col, row)
        if self.refraction is None or self.refraction.k_urad == 0.0:
            return image_to_ground(
                self.exterior, self.camera.focal_mm, self.camera.principal_point_mm, xi, eta, z
            )
        return self.ray_to_ground(*self.ideal_to_ray(xi, eta), z)

    def ideal_to_ray(self, xi, eta) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Ideal image coordinates (mm) → the true (refraction-corrected) ray direction from the
        projection centre in the object frame (unnormalized, metres-like)."""
        xi = np.asarray(xi, float)
        eta = np.asarray(eta, float)
        pp = self.camera.principal_point_mm
        u = np.stack([xi - pp[0], eta - pp[1], np.full_like(xi, -self.camera.focal_mm)])
        dx, dy, dz = np.tensordot(self.exterior.rotation, u, axes=1)
        if self.refraction is not None and self.refraction.k_urad != 0.0:
            dx, dy, dz = self.refraction.true(dx, dy, dz)
        return dx, dy, dz

    def ray_to_ground(self, dx, dy, dz, z) -> tuple[np.ndarray, np.ndarray]:
        """Where the ray (direction from the projection centre) meets the plane Z (m); NaN if never."""
        eo = self.exterior
        with np.errstate(divide="ignore", invalid="ignore"):
            lam = (np.asarray(z, float) - eo.z0) / dz
            lam = np.where(lam > 0, lam, np.nan)
        return eo.x0 + lam * dx, eo.y0 + lam * dy

    def refraction_corrected_ideal(self, xi, eta) -> tuple[np.ndarray, np.ndarray]:
        """Ideal image coordinates (mm) with the refraction removed: the image point of the
        true (chord) direction, what vacuum collinearity with this exterior orientation needs."""
        if self.refraction is None or self.refraction.k_urad == 0.0:
            return np.asarray(xi, float) + 0.0, np.asarray(eta, float) + 0.0
        dx, dy, dz = self.ideal_to_ray(xi, eta)
        eo = self.exterior
        return ground_to_image(
            eo, self.camera.focal_mm, self.camera.principal_point_mm, eo.x0 + dx, eo.y0 + dy, eo.z0 + dz
        )

    def inside(self, col, row, margin_px: float = 0.0) -> np.ndarray:
        """True where (col, row) lies inside the image (by at least `margin_px`)."""
        col = np.asarray(col, float)
        row = np.asarray(row, float)
        return (
            (col >= margin_px)
            & (row >= margin_px)
            & (col <= self.width - margin_px)
            & (row <= self.height - margin_px)
        )
