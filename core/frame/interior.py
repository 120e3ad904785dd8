"""Interior orientation of a scanned frame photo from its fiducial marks (method.md §2).

Pixel coordinates (col, row) follow GDAL: origin at the top-left *corner* of the top-left
pixel, col → right, row → down.  Image coordinates (ξ, η) are millimetres in the camera
calibration report's frame (η up).

Models, fitted by least squares in image space (mm):

* ``"affine"`` (default, 6 parameters)::

      ξ = a0 + a1·col + a2·row
      η = b0 + b1·col + b2·row

* ``"similarity"`` (4 parameters): the affine restricted to a rotation, one scale and a
  shift.  A mirrored scan is fitted with the reflected similarity (the one of the two with
  the smaller residuals is kept), so it works for any scan.
* ``"projective"`` (8 parameters, N ≥ 4)::

      ξ = (a0 + a1·col + a2·row) / (1 + c1·col + c2·row),   η = (b0 + b1·col + b2·row) / (…)

  linear (DLT) start, then Gauss–Newton on the true image-space residuals.

All three are held as one 3×3 matrix H with (ξ, η, 1) ~ H·(col, row, 1), so the inverse
image → pixel is exact.  Linear systems are solved by QR/SVD (``numpy.linalg.lstsq``) on
centred and scaled coordinates, never by inverting normal equations.

Residual sign: ``residuals_um`` = fitted − calibrated (image space, µm);
``residuals_px`` = measured − image_to_pixel(calibrated) (pixels).  Both describe the same
misfit, in the two spaces.  ``rms_*`` is the RMS residual *vector length* per mark,
sqrt(Σ(vξ² + vη²)/N); ``rms_*_xy`` the RMS per axis; σ0 = sqrt(vᵀv / redundancy) in µm with
redundancy = 2N − number of parameters (NaN when the redundancy is 0).

Handedness: the pixel frame (col right, row down) is left-handed, the image frame
right-handed, so an ordinary scan *reverses* orientation in (col, row).  ``determinant`` is
therefore taken relative to the canvas frame (col, −row): an ordinary scan gives a positive
value (mm²/px²), a mirrored scan (film scanned through the base, or flipped) a negative one,
and ``mirrored`` is ``determinant < 0``.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from ..errors import GeometryError, InputError

MODELS = {"affine": 6, "similarity": 4, "projective": 8}
_MIN_POINTS = {"affine": 3, "similarity": 3, "projective": 4}


def _as_points(a, name: str) -> np.ndarray:
    try:
        arr = np.asarray(a, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be numbers as an (N, 2) array; got {a!r}.") from exc
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise InputError(f"{name} must be an (N, 2) array of coordinate pairs; got shape {arr.shape}.")
    return arr


def _normaliser(p: np.ndarray) -> np.ndarray:
    """3×3 T with T·(p, 1) centred on the mean and scaled to unit RMS distance."""
    c = p.mean(axis=0)
    s = math.sqrt(float(np.mean(np.sum((p - c) ** 2, axis=1))))
    s = s if s > 0 else 1.0
    return np.array([[1 / s, 0, -c[0] / s], [0, 1 / s, -c[1] / s], [0, 0, 1.0]])


def _apply(h: np.ndarray, u, v) -> tuple[np.ndarray, np.ndarray]:
    u = np.asarray(u, dtype=float)
    v = np.asarray(v, dtype=float)
    w = h[2, 0] * u + h[2, 1] * v + h[2, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        x = (h[0, 0] * u + h[0, 1] * v + h[0, 2]) / w
        y = (h[1, 0] * u + h[1, 1] * v + h[1, 2]) / w
    return x, y


def _lstsq(a: np.ndarray, b: np.ndarray, what: str) -> np.ndarray:
    sol, _, rank, sv = np.linalg.lstsq(a, b, rcond=None)
    if rank < a.shape[1] or sv[-1] < 1e-10 * sv[0]:
        raise GeometryError(
            f"The fiducial marks cannot determine the {what} transform (their layout is degenerate: "
            "collinear or too few distinct marks). Measure marks spread over the frame, at least "
            "three not on one line (four, no three on one line, for projective)."
        )
    return sol


class InteriorOrientation:
    """Pixel (col, row) ↔ image (ξ, η mm) transform fitted to fiducial marks.

    Create with :meth:`fit`.  Attributes after a fit: ``model``, ``ids``, ``pixel`` (N, 2),
    ``image_mm`` (N, 2), ``matrix`` (3×3 H), ``residuals_um``, ``residuals_px``, ``rms_um``,
    ``rms_px``, ``rms_um_xy``, ``rms_px_xy``, ``sigma0_um``, ``redundancy``,
    ``pixel_size_um``, ``pixel_size_um_xy``, ``determinant``, ``mirrored``, ``rotation_deg``
    (direction of the col axis in image space, degrees counter-clockwise from +ξ, [0, 360):
    about 0/90/180/270 for an ordinary scan rotated by that much, +180 when mirrored).
    """

    def __init__(self, matrix, model: str = "affine", ids=None, pixel=None, image_mm=None):
        if model not in MODELS:
            raise InputError(f"Unknown interior orientation model {model!r}; use one of {sorted(MODELS)}.")
        h = np.asarray(matrix, dtype=float).reshape(3, 3)
        if not np.all(np.isfinite(h)):
            raise InputError("The interior orientation matrix contains NaN or infinite values.")
        h = h / h[2, 2]
        if abs(np.linalg.det(h)) < 1e-300:
            raise GeometryError("The interior orientation transform is singular (determinant 0).")
        self.model = model
        self.matrix = h
        self.inverse_matrix = np.linalg.inv(h)
        self.ids = None if ids is None else [str(i) for i in ids]
        self.pixel = None if pixel is None else np.asarray(pixel, float).reshape(-1, 2)
        self.image_mm = None if image_mm is None else np.asarray(image_mm, float).reshape(-1, 2)
        self._geometry()
        self._residuals()

    # ------------------------------------------------------------------ fitting
    @classmethod
    def fit(
        cls,
        pixel,
        image_mm,
        model: str = "affine",
        ids: Sequence | None = None,
    ) -> InteriorOrientation:
        """Least-squares fit of pixel (N, 2: col, row) → image (N, 2: ξ, η mm)."""
        if model not in MODELS:
            raise InputError(f"Unknown interior orientation model {model!r}; use one of {sorted(MODELS)}.")
        px = _as_points(pixel, "Fiducial pixel positions")
        im = _as_points(image_mm, "Fiducial image coordinates")
        n = px.shape[0]
        if im.shape[0] != n:
            raise InputError(
                f"{n} measured fiducial positions but {im.shape[0]} calibrated coordinates: "
                "give one calibrated (ξ, η) per measured mark."
            )
        if ids is None:
            ids = [str(i + 1) for i in range(n)]
        ids = [str(i) for i in ids]
        if len(ids) != n:
            raise InputError(f"{len(ids)} fiducial ids for {n} marks: give one id per mark.")
        if len(set(ids)) != n:
            dup = sorted({i for i in ids if ids.count(i) > 1})
            raise InputError(
                f"Fiducial id(s) {', '.join(dup)} used more than once: each mark needs its own id."
            )
        need = _MIN_POINTS[model]
        if n < need:
            raise InputError(
                f"Interior orientation ({model}) needs at least {need} fiducial marks; got {n}. "
                "Measure more fiducials."
            )
        bad = ~(np.all(np.isfinite(px), axis=1) & np.all(np.isfinite(im), axis=1))
        if bad.any():
            names = ", ".join(ids[i] for i in np.flatnonzero(bad))
            raise InputError(
                f"Fiducial mark(s) {names} have NaN or infinite coordinates: measure them or leave them out."
            )
        _check_distinct(px, ids, "measured pixel positions", tol=1e-6 * max(1.0, float(np.ptp(px))))
        _check_distinct(im, ids, "calibrated image coordinates", tol=1e-9 * max(1.0, float(np.ptp(im))))
        _check_not_collinear(px, "measured pixel positions")
        _check_not_collinear(im, "calibrated image coordinates")

        tp = _normaliser(px)
        ti = _normaliser(im)
        u, v = _apply(tp, px[:, 0], px[:, 1])
        x, y = _apply(ti, im[:, 0], im[:, 1])
        if model == "affine":
            hn = _fit_affine(u, v, x, y)
        elif model == "similarity":
            hn = _fit_similarity(u, v, x, y)
        else:
            hn = _fit_projective(u, v, x, y)
        h = np.linalg.inv(ti) @ hn @ tp
        return cls(h, model=model, ids=ids, pixel=px, image_mm=im)

    # ------------------------------------------------------------------ mapping
    def pixel_to_image(self, col, row) -> tuple[np.ndarray, np.ndarray]:
        """GDAL pixel (col, row) → image (ξ, η) mm."""
        return _apply(self.matrix, col, row)

    def image_to_pixel(self, xi, eta) -> tuple[np.ndarray, np.ndarray]:
        """Image (ξ, η) mm → GDAL pixel (col, row); the exact inverse of `pixel_to_image`."""
        return _apply(self.inverse_matrix, xi, eta)

    def jacobian(self, col, row) -> np.ndarray:
        """∂(ξ, η)/∂(col, row) in mm/px at one pixel (2×2)."""
        h = self.matrix
        w = h[2, 0] * col + h[2, 1] * row + h[2, 2]
        xi, eta = self.pixel_to_image(col, row)
        return np.array(
            [
                [(h[0, 0] - xi * h[2, 0]) / w, (h[0, 1] - xi * h[2, 1]) / w],
                [(h[1, 0] - eta * h[2, 0]) / w, (h[1, 1] - eta * h[2, 1]) / w],
            ]
        )

    @property
    def parameters(self) -> dict:
        """a0, a1, a2, b0, b1, b2 (mm, mm/px) and, for projective, c1, c2 (1/px)."""
        h = self.matrix
        p = {
            "a0": h[0, 2],
            "a1": h[0, 0],
            "a2": h[0, 1],
            "b0": h[1, 2],
            "b1": h[1, 0],
            "b2": h[1, 1],
        }
        if self.model == "projective":
            p.update(c1=h[2, 0], c2=h[2, 1])
        return {k: float(v) for k, v in p.items()}

    # ------------------------------------------------------------------ reports
    def _geometry(self) -> None:
        if self.pixel is not None and len(self.pixel):
            c, r = self.pixel.mean(axis=0)
        else:  # where the principal point (ξ, η) = (0, 0) falls
            c, r = _apply(self.inverse_matrix, 0.0, 0.0)
        j = self.jacobian(float(c), float(r))
        sx = 1000.0 * math.hypot(j[0, 0], j[1, 0])
        sy = 1000.0 * math.hypot(j[0, 1], j[1, 1])
        self.pixel_size_um_xy = (float(sx), float(sy))
        self.pixel_size_um = float(0.5 * (sx + sy))
        # relative to the right-handed canvas frame (col, −row): ordinary scan > 0
        self.determinant = float(-(j[0, 0] * j[1, 1] - j[0, 1] * j[1, 0]))
        self.mirrored = bool(self.determinant < 0)
        # direction of the scan's col axis in image space, counter-clockwise from +ξ
        self.rotation_deg = float(np.degrees(np.arctan2(j[1, 0], j[0, 0])) % 360.0)

    def _residuals(self) -> None:
        nan = float("nan")
        if self.pixel is None or self.image_mm is None:
            self.residuals_um = np.zeros((0, 2))
            self.residuals_px = np.zeros((0, 2))
            self.rms_um = self.rms_px = self.sigma0_um = nan
            self.rms_um_xy = self.rms_px_xy = (nan, nan)
            self.redundancy = 0
            return
        n = self.pixel.shape[0]
        xi, eta = self.pixel_to_image(self.pixel[:, 0], self.pixel[:, 1])
        self.residuals_um = 1000.0 * (np.column_stack([xi, eta]) - self.image_mm)
        col, row = self.image_to_pixel(self.image_mm[:, 0], self.image_mm[:, 1])
        self.residuals_px = self.pixel - np.column_stack([col, row])
        vv_um = float(np.sum(self.residuals_um**2))
        self.rms_um = math.sqrt(vv_um / n)
        self.rms_px = math.sqrt(float(np.sum(self.residuals_px**2)) / n)
        self.rms_um_xy = tuple(float(v) for v in np.sqrt(np.mean(self.residuals_um**2, axis=0)))
        self.rms_px_xy = tuple(float(v) for v in np.sqrt(np.mean(self.residuals_px**2, axis=0)))
        self.redundancy = int(2 * n - MODELS[self.model])
        self.sigma0_um = math.sqrt(vv_um / self.redundancy) if self.redundancy > 0 else nan

    def residual_table(self) -> list[dict]:
        """One row per mark: id, col, row, xi_mm, eta_mm, dxi_um, deta_um, dcol_px, drow_px."""
        rows = []
        if self.pixel is None:
            return rows
        for i, mark in enumerate(self.ids or range(len(self.pixel))):
            rows.append(
                {
                    "id": str(mark),
                    "col": float(self.pixel[i, 0]),
                    "row": float(self.pixel[i, 1]),
                    "xi_mm": float(self.image_mm[i, 0]),
                    "eta_mm": float(self.image_mm[i, 1]),
                    "dxi_um": float(self.residuals_um[i, 0]),
                    "deta_um": float(self.residuals_um[i, 1]),
                    "dcol_px": float(self.residuals_px[i, 0]),
                    "drow_px": float(self.residuals_px[i, 1]),
                }
            )
        return rows

    def to_dict(self) -> dict:
        """Parameters (and the observations they came from, if any) as plain JSON types."""
        d = {
            "model": self.model,
            "parameters": self.parameters,
            "matrix": self.matrix.tolist(),
            "pixel_size_um": self.pixel_size_um,
            "pixel_size_um_xy": list(self.pixel_size_um_xy),
            "determinant": self.determinant,
            "mirrored": self.mirrored,
            "rotation_deg": self.rotation_deg,
            "rms_um": _json_float(self.rms_um),
            "sigma0_um": _json_float(self.sigma0_um),
            "redundancy": self.redundancy,
        }
        if self.pixel is not None:
            d["ids"] = list(self.ids)
            d["pixel"] = self.pixel.tolist()
            d["image_mm"] = self.image_mm.tolist()
        return d

    @classmethod
    def from_dict(cls, d: dict) -> InteriorOrientation:
        """Rebuild from :meth:`to_dict` output (no refit: the stored parameters are used)."""
        try:
            model = d.get("model", "affine")
            if "matrix" in d:
                h = np.asarray(d["matrix"], float)
            else:
                p = d["parameters"]
                h = np.array(
                    [
                        [p["a1"], p["a2"], p["a0"]],
                        [p["b1"], p["b2"], p["b0"]],
                        [p.get("c1", 0.0), p.get("c2", 0.0), 1.0],
                    ],
                    float,
                )
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise InputError(f"Interior orientation record is incomplete or malformed: {exc!r}.") from exc
        return cls(h, model=model, ids=d.get("ids"), pixel=d.get("pixel"), image_mm=d.get("image_mm"))

    def __repr__(self) -> str:
        return (
            f"InteriorOrientation(model={self.model!r}, pixel_size_um={self.pixel_size_um:.4f}, "
            f"rms_um={self.rms_um:.3f}, mirrored={self.mirrored})"
        )


def _json_float(v: float):
    return None if v is None or not math.isfinite(v) else float(v)


def _check_distinct(p: np.ndarray, ids: list, what: str, tol: float) -> None:
    d = np.sqrt(np.sum((p[:, None, :] - p[None, :, :]) ** 2, axis=2))
    i, j = np.nonzero(np.triu(d <= tol, k=1))
    if len(i):
        pairs = ", ".join(f"{ids[a]} and {ids[b]}" for a, b in zip(i, j))
        raise GeometryError(
            f"Duplicate fiducial marks: {pairs} have the same {what}. "
            "Each mark must be measured at its own position; remove or re-measure the duplicate."
        )


def _check_not_collinear(p: np.ndarray, what: str) -> None:
    c = p - p.mean(axis=0)
    sv = np.linalg.svd(c, compute_uv=False)
    if sv[0] == 0 or sv[-1] < 1e-7 * sv[0]:
        raise GeometryError(
            f"The fiducial marks' {what} lie on one line, so the interior orientation is undetermined. "
            "Use marks spread over the frame (corners and/or side midpoints), at least three not on one line."
        )


def _fit_affine(u, v, x, y) -> np.ndarray:
    a = np.column_stack([u, v, np.ones_like(u)])
    sol = _lstsq(a, np.column_stack([x, y]), "affine")
    return np.array([sol[:, 0], sol[:, 1], [0.0, 0.0, 1.0]])


def _fit_similarity(u, v, x, y) -> np.ndarray:
    # Canvas frame (u, −v) is right-handed.  Ordinary scan: x = a·u + b·v + tx, y = b·u − a·v + ty
    # (a proper similarity of (u, −v)); mirrored: x = a·u − b·v + tx, y = b·u + a·v + ty.
    one, zero = np.ones_like(u), np.zeros_like(u)
    rhs = np.concatenate([x, y])
    best = None
    for s in (1.0, -1.0):
        a = np.vstack(
            [
                np.column_stack([u, s * v, one, zero]),
                np.column_stack([-s * v, u, zero, one]),
            ]
        )
        # x = p0·u + s·p1·v + p2 ; y = p1·u − s·p0·v + p3
        sol = _lstsq(a, rhs, "similarity")
        vv = float(np.sum((a @ sol - rhs) ** 2))
        if best is None or vv < best[0]:
            best = (vv, s, sol)
    _, s, p = best
    return np.array([[p[0], s * p[1], p[2]], [p[1], -s * p[0], p[3]], [0.0, 0.0, 1.0]])


def _fit_projective(u, v, x, y) -> np.ndarray:
    n = len(u)
    one, zero = np.ones(n), np.zeros(n)
    # DLT: a·(u, v, 1) − x·(c1·u + c2·v) = x, likewise for y
    a = np.vstack(
        [
            np.column_stack([u, v, one, zero, zero, zero, -x * u, -x * v]),
            np.column_stack([zero, zero, zero, u, v, one, -y * u, -y * v]),
        ]
    )
    p = _lstsq(a, np.concatenate([x, y]), "projective")
    # Gauss–Newton on the image-space residuals (the DLT minimises an algebraic error)
    for _ in range(20):
        w = 1.0 + p[6] * u + p[7] * v
        fx = (p[0] * u + p[1] * v + p[2]) / w
        fy = (p[3] * u + p[4] * v + p[5]) / w
        jx = np.column_stack([u / w, v / w, one / w, zero, zero, zero, -fx * u / w, -fx * v / w])
        jy = np.column_stack([zero, zero, zero, u / w, v / w, one / w, -fy * u / w, -fy * v / w])
        r = np.concatenate([x - fx, y - fy])
        dp = _lstsq(np.vstack([jx, jy]), r, "projective")
        p = p + dp
        if np.max(np.abs(dp)) < 1e-15 * max(1.0, float(np.max(np.abs(p)))):
            break
    return np.array([[p[0], p[1], p[2]], [p[3], p[4], p[5]], [p[6], p[7], 1.0]])
