"""Brown–Conrady lens distortion (radial k1, k2, k3 and decentering p1, p2), in the two common
conventions (docs/method.md §3b states them side by side).

Both act about the principal point (ξ0, η0) of the camera (mm, calibration frame, η up).

``convention="opencv"`` — OpenCV's `calibrateCamera` / `undistortPoints` model, dimensionless
coefficients on *normalized* coordinates, x right and **y down**::

    x = (ξ − ξ0)/c,  y = −(η − η0)/c,  r² = x² + y²
    x_d = x·(1 + k1 r² + k2 r⁴ + k3 r⁶) + 2 p1 x y + p2 (r² + 2 x²)
    y_d = y·(1 + k1 r² + k2 r⁴ + k3 r⁶) + p1 (r² + 2 y²) + 2 p2 x y

``convention="photogrammetric"`` — the Australis / PhotoModeler / Agisoft-style term
arrangement in millimetres from the principal point, x right and **y up**; K1 mm⁻², K2 mm⁻⁴,
K3 mm⁻⁶, P1 and P2 mm⁻¹::

    x = ξ − ξ0,  y = η − η0,  r² = x² + y²
    x_d = x·(1 + K1 r² + K2 r⁴ + K3 r⁶) + P1 (r² + 2 x²) + 2 P2 x y
    y_d = y·(1 + K1 r² + K2 r⁴ + K3 r⁶) + 2 P1 x y + P2 (r² + 2 y²)

The two are the same model: K_i = k_i / c^(2i), P1 = p2 / c, P2 = −p1 / c (c the focal
length in mm; the swap of P1/P2 and the sign of P2 come from the term arrangement and the
flipped y axis). `to_convention` converts exactly.

``sense`` says which way the polynomial maps:

* ``"distortion"`` (OpenCV's and Agisoft's sense, the default): ideal → observed, the
  polynomial applied to the ideal (undistorted) point gives the observed one;
* ``"correction"`` (Australis' sense): observed → ideal, ideal = polynomial(observed), i.e. the
  correction Δ = polynomial(p) − p is evaluated at the *measured* point and added to it.
  Barrel distortion has k1 < 0 in the distortion sense and K1 > 0 in the correction sense.

The other direction is solved by Newton's method on the analytic 2×2 Jacobian to 1e-14 in
normalized coordinates (≈ 1e-12 mm); ConvergenceError if the polynomial is not invertible there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConvergenceError, InputError

CONVENTIONS = ("opencv", "photogrammetric")
SENSES = ("distortion", "correction")
COEFFICIENTS = ("k1", "k2", "k3", "p1", "p2")
UNITS = {
    "opencv": {"k1": "", "k2": "", "k3": "", "p1": "", "p2": ""},
    "photogrammetric": {"k1": "mm⁻²", "k2": "mm⁻⁴", "k3": "mm⁻⁶", "p1": "mm⁻¹", "p2": "mm⁻¹"},
}


def _poly(c: tuple, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The OpenCV-form polynomial (normalized, y down) at (x, y)."""
    k1, k2, k3, p1, p2 = c
    r2 = x * x + y * y
    radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
    return (
        x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
        y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y,
    )


def _poly_jacobian(c: tuple, x: np.ndarray, y: np.ndarray):
    """∂(x_d, y_d)/∂(x, y) of `_poly`: (a, b, c, d) = (∂x_d/∂x, ∂x_d/∂y, ∂y_d/∂x, ∂y_d/∂y)."""
    k1, k2, k3, p1, p2 = c
    r2 = x * x + y * y
    radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
    d_radial = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2)  # d radial / d(r²)
    a = radial + 2.0 * x * x * d_radial + 2.0 * p1 * y + 6.0 * p2 * x
    b = 2.0 * x * y * d_radial + 2.0 * p1 * x + 2.0 * p2 * y
    cc = 2.0 * x * y * d_radial + 2.0 * p1 * x + 2.0 * p2 * y
    d = radial + 2.0 * y * y * d_radial + 6.0 * p1 * y + 2.0 * p2 * x
    return a, b, cc, d


def _invert(c: tuple, xt: np.ndarray, yt: np.ndarray, max_iterations: int = 50):
    """(x, y) with _poly(c, x, y) = (xt, yt), by Newton from (xt, yt)."""
    x, y = xt.copy(), yt.copy()
    finite_in = np.isfinite(xt) & np.isfinite(yt)
    for _ in range(max_iterations):
        fx, fy = _poly(c, x, y)
        ex, ey = fx - xt, fy - yt
        a, b, cc, d = _poly_jacobian(c, x, y)
        det = a * d - b * cc
        with np.errstate(divide="ignore", invalid="ignore"):
            dx = (d * ex - b * ey) / det
            dy = (a * ey - cc * ex) / det
        x, y = x - dx, y - dy
        step = np.maximum(np.abs(dx), np.abs(dy))
        if np.any(finite_in & ~np.isfinite(step)):
            break
        if not np.any(step[finite_in] > 1e-14):
            a, b, cc, d = _poly_jacobian(c, x, y)
            # the physical preimage keeps orientation and direction: both eigenvalues > 0
            if np.all(((a * d - b * cc) > 0)[finite_in] & ((a + d) > 0)[finite_in]):
                return x, y
            break  # a preimage where the polynomial folds over: not the physical one
    raise ConvergenceError(
        f"Inverting the Brown–Conrady distortion did not converge in {max_iterations} iterations: "
        "the polynomial is not invertible over the image. Check the coefficients' convention "
        "(OpenCV: normalized, y down; photogrammetric: mm, y up) and their units."
    )


@dataclass
class BrownDistortion:
    """Brown–Conrady distortion: k1, k2, k3, p1, p2 in `convention`, mapping in `sense`.

    For the photogrammetric convention k1..p2 stand for K1, K2, K3 (mm⁻², mm⁻⁴, mm⁻⁶), P1,
    P2 (mm⁻¹). Works in image millimetres (ξ, η, η up) about the principal point with the
    camera's focal length (`distort` / `undistort`).
    """

    k1: float = 0.0
    k2: float = 0.0
    k3: float = 0.0
    p1: float = 0.0
    p2: float = 0.0
    convention: str = "opencv"
    sense: str = "distortion"

    def __post_init__(self):
        if self.convention not in CONVENTIONS:
            raise InputError(
                f"Unknown lens distortion convention {self.convention!r}; use 'opencv' (normalized, "
                "y down) or 'photogrammetric' (mm, y up)."
            )
        if self.sense not in SENSES:
            raise InputError(
                f"Unknown lens distortion sense {self.sense!r}; use 'distortion' (ideal → observed) "
                "or 'correction' (observed → ideal)."
            )
        for name in COEFFICIENTS:
            try:
                value = float(getattr(self, name))
            except (TypeError, ValueError) as exc:
                raise InputError(
                    f"Lens coefficient {name} must be a number; got {getattr(self, name)!r}."
                ) from exc
            if not math.isfinite(value):
                raise InputError(f"Lens coefficient {name} is NaN or infinite; enter a number.")
            setattr(self, name, value)

    @property
    def coefficients(self) -> tuple[float, float, float, float, float]:
        return (self.k1, self.k2, self.k3, self.p1, self.p2)

    def opencv_coefficients(self, focal_mm: float) -> tuple[float, float, float, float, float]:
        """(k1, k2, k3, p1, p2) in the OpenCV convention for focal length `focal_mm`."""
        if self.convention == "opencv":
            return self.coefficients
        c = float(focal_mm)
        return (self.k1 * c**2, self.k2 * c**4, self.k3 * c**6, -self.p2 * c, self.p1 * c)

    def to_convention(self, convention: str, focal_mm: float) -> BrownDistortion:
        """The same distortion with coefficients in `convention` (same sense); exact."""
        k1, k2, k3, p1, p2 = self.opencv_coefficients(focal_mm)
        if convention == "opencv":
            return BrownDistortion(k1, k2, k3, p1, p2, "opencv", self.sense)
        if convention == "photogrammetric":
            c = float(focal_mm)
            return BrownDistortion(
                k1 / c**2, k2 / c**4, k3 / c**6, p2 / c, -p1 / c, "photogrammetric", self.sense
            )
        return BrownDistortion(k1, k2, k3, p1, p2, convention, self.sense)  # raises InputError

    def _map(self, xi, eta, centre_mm, focal_mm: float, forward: bool):
        xi = np.asarray(xi, dtype=float)
        eta = np.asarray(eta, dtype=float)
        c = float(focal_mm)
        x = (xi - centre_mm[0]) / c
        y = -(eta - centre_mm[1]) / c
        coeffs = self.opencv_coefficients(c)
        if forward:
            xd, yd = _poly(coeffs, x, y)
        else:
            xd, yd = _invert(coeffs, np.atleast_1d(x), np.atleast_1d(y))
            xd, yd = xd.reshape(x.shape), yd.reshape(y.shape)
        return centre_mm[0] + c * xd, centre_mm[1] - c * yd

    def distort(self, xi, eta, centre_mm, focal_mm: float) -> tuple[np.ndarray, np.ndarray]:
        """Ideal → observed image coordinates (mm)."""
        return self._map(xi, eta, centre_mm, focal_mm, forward=self.sense == "distortion")

    def undistort(self, xi, eta, centre_mm, focal_mm: float) -> tuple[np.ndarray, np.ndarray]:
        """Observed → ideal image coordinates (mm)."""
        return self._map(xi, eta, centre_mm, focal_mm, forward=self.sense == "correction")

    def to_dict(self) -> dict:
        return {
            "model": "brown",
            "convention": self.convention,
            "sense": self.sense,
            **{k: float(getattr(self, k)) for k in COEFFICIENTS},
        }

    @classmethod
    def from_dict(cls, d: dict) -> BrownDistortion:
        try:
            return cls(
                *(d.get(k, 0.0) for k in COEFFICIENTS),
                convention=d.get("convention", "opencv"),
                sense=d.get("sense", "distortion"),
            )
        except AttributeError as exc:
            raise InputError(f"Lens distortion record is malformed: {exc!r}.") from exc
