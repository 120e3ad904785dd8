"""Synthetic truth for tests: frame cameras, scans, photos, fiducials and GCPs with known
parameters.  Shared by the interior/camera, resection and RPC tests::

    from tests.synthetic import random_frame_photo, gcps_for, fiducial_measurements

Everything is generated from an explicit ``numpy.random.Generator`` (or an int seed), so a
test is reproducible.  Conventions as in docs/architecture.md: pixels are GDAL (corner
origin, row down), image coordinates mm (η up), ground metres in a projected-like frame.

API (kept stable):

* ``realistic_distortion(amplitude_um=7.0, decimals=1) -> (r_mm, dr_um)`` — a calibration
  table like RC-8/RC-10/RMK reports (r = 0…150 mm in 10 mm steps, Δr within ±amplitude,
  "measured minus ideal, positive outward", rounded to 0.1 µm);
  ``realistic_radial_distortion(...) -> RadialDistortion`` fits it;
  ``REALISTIC_SHAPE`` the exact polynomial behind it (see ``realistic_distortion_k``).
* ``standard_fiducials_mm(kind="corner+side") -> dict id → (ξ, η)`` — 230 mm film.
* ``random_frame_photo(rng, ...) -> FramePhoto`` with ``photo.synthetic`` (a dict of the
  truth: scan matrix, rotation, mirroring, pixel size, terrain heights).
* ``gcps_for(photo, n, rng, noise_px=0.0, z_range=None) -> dict`` of arrays ``ids, col, row,
  x, y, z, col_true, row_true, xi_true, eta_true`` (``xi/eta_true`` ideal, mm).
* ``fiducial_measurements(photo, rng, noise_px=0.0) -> dict`` with ``ids``, ``pixel`` (N, 2
  measured), ``pixel_true``, ``image_mm`` (N, 2 calibrated), ``col``, ``row``.
"""

from __future__ import annotations

import math
from typing import Union

import numpy as np

from core.frame.camera import FrameCamera, FramePhoto, RadialDistortion
from core.frame.exterior import ExteriorOrientation
from core.frame.interior import InteriorOrientation

FILM_MM = 230.0

# Δr(t) ∝ t − 1.9 t³ + 0.6 t⁵ with t = r / 150 mm: rises to ≈ +A near r ≈ 70 mm, crosses
# zero near 120 mm and reaches ≈ −A at 150 mm — the shape of typical RC-10 / RMK curves.
REALISTIC_SHAPE = (1.0, -1.9, 0.6)
REALISTIC_R_MAX_MM = 150.0


def _rng(rng) -> np.random.Generator:
    return rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)


def _shape_peak() -> float:
    t = np.linspace(0.0, 1.0, 20001)
    a, b, c = REALISTIC_SHAPE
    return float(np.max(np.abs(a * t + b * t**3 + c * t**5)))


def realistic_distortion_k(amplitude_um: float = 7.0) -> dict:
    """The exact coefficients k1, k2, k3 (µm/mmᵖ, k0 = 0) of the realistic curve."""
    a, b, c = REALISTIC_SHAPE
    s = amplitude_um / _shape_peak()
    r0 = REALISTIC_R_MAX_MM
    return {"k0": 0.0, "k1": s * a / r0, "k2": s * b / r0**3, "k3": s * c / r0**5}


def realistic_distortion(
    amplitude_um: float = 7.0, decimals: int | None = 1
) -> tuple[np.ndarray, np.ndarray]:
    """Calibration table (r mm, Δr µm), measured − ideal, positive outward, ±amplitude_um."""
    k = realistic_distortion_k(amplitude_um)
    r = np.arange(0.0, REALISTIC_R_MAX_MM + 1e-9, 10.0)
    dr = k["k1"] * r + k["k2"] * r**3 + k["k3"] * r**5
    if decimals is not None:
        dr = np.round(dr, decimals)
    return r, dr


def realistic_radial_distortion(
    amplitude_um: float = 7.0, decimals: int | None = 1, with_k0: bool = True
) -> RadialDistortion:
    """`RadialDistortion` fitted to :func:`realistic_distortion`'s table."""
    r, dr = realistic_distortion(amplitude_um, decimals)
    return RadialDistortion.fit(r, dr, sign=+1, with_k0=with_k0)


def standard_fiducials_mm(kind: str = "corner+side") -> dict:
    """Calibrated fiducial coordinates (mm) of a 230 mm frame camera.

    Corners 1–4 at (±106, ±106) from the top-left clockwise, side midpoints 5–8 at
    (0, 110), (110, 0), (0, −110), (−110, 0).  kind: "corner", "side" or "corner+side".
    """
    corners = {"1": (-106.0, 106.0), "2": (106.0, 106.0), "3": (106.0, -106.0), "4": (-106.0, -106.0)}
    sides = {"5": (0.0, 110.0), "6": (110.0, 0.0), "7": (0.0, -110.0), "8": (-110.0, 0.0)}
    if kind == "corner":
        return dict(corners)
    if kind == "side":
        return dict(sides)
    if kind == "corner+side":
        return {**corners, **sides}
    raise ValueError(f"unknown fiducial kind {kind!r}")


def scan_matrix(
    width: int,
    height: int,
    pixel_size_um: Union[float, tuple],
    rotation_deg: float,
    mirrored: bool,
    centre_px: tuple | None = None,
) -> np.ndarray:
    """3×3 H with (ξ, η, 1) = H·(col, row, 1) for a scan rotated by `rotation_deg` and optionally
    mirrored (left–right flip of the film before the rotation)."""
    sx, sy = (pixel_size_um, pixel_size_um) if np.isscalar(pixel_size_um) else pixel_size_um
    c0, r0 = (width / 2.0, height / 2.0) if centre_px is None else centre_px
    t = math.radians(rotation_deg)
    rot = np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])
    mir = np.diag([-1.0, 1.0]) if mirrored else np.eye(2)
    # pixel → canvas (col, −row) → mirror → scale (mm/px) → rotate
    a = rot @ mir @ np.diag([sx / 1000.0, sy / 1000.0]) @ np.diag([1.0, -1.0])
    h = np.eye(3)
    h[:2, :2] = a
    h[:2, 2] = -a @ np.array([c0, r0])
    return h


def random_frame_photo(
    rng,
    focal_mm: float = 152.0,
    flying_height_m: float = 1500.0,
    scan_rotation_deg: float = 0,
    mirrored: bool = False,
    omega_phi_max_deg: float = 5,
    pixel_size_um: float = 14.0,
    with_distortion: bool = False,
    ground_origin: tuple = (650000.0, 240000.0),
    terrain_z: tuple = (100, 300),
    fiducial_kind: str = "corner+side",
    distortion_amplitude_um: float = 7.0,
) -> FramePhoto:
    """A random, realistic scanned frame photo with known truth.

    Camera: PPA within ±20 µm of the fiducial centre, PBS within ±10 µm of the PPA, the
    realistic distortion if `with_distortion`.  Scan: the 230 mm film plus a margin at
    `pixel_size_um` (per-axis scale differing by up to 2e-4), rotated by `scan_rotation_deg`
    plus up to ±0.3°, optionally mirrored, centre within ±1 mm of the image centre.
    Exterior: X0, Y0 within ±200 m of `ground_origin`, Z0 = mean terrain + flying height,
    ω, φ uniform within ±`omega_phi_max_deg`, κ uniform in [0°, 360°).
    ``photo.synthetic`` holds the truth (scan_matrix, pixel_size_um_xy, scan_rotation_deg,
    mirrored, terrain_z, flying_height_m).
    """
    rng = _rng(rng)
    ppa = tuple(rng.uniform(-0.02, 0.02, 2))
    pbs = (ppa[0] + rng.uniform(-0.01, 0.01), ppa[1] + rng.uniform(-0.01, 0.01))
    camera = FrameCamera(
        focal_mm=focal_mm,
        principal_point_mm=ppa,
        symmetry_point_mm=pbs,
        fiducials_mm=standard_fiducials_mm(fiducial_kind),
        distortion=realistic_radial_distortion(distortion_amplitude_um) if with_distortion else None,
        name=f"synthetic {focal_mm:g} mm",
    )
    p_mm = pixel_size_um / 1000.0
    width = int(round((FILM_MM + 10.0) / p_mm)) + int(rng.integers(0, 21))
    height = int(round((FILM_MM + 10.0) / p_mm)) + int(rng.integers(0, 21))
    sxy = (pixel_size_um * (1 + rng.uniform(-1e-4, 1e-4)), pixel_size_um * (1 + rng.uniform(-1e-4, 1e-4)))
    rot = float(scan_rotation_deg) + rng.uniform(-0.3, 0.3)
    centre = (width / 2.0 + rng.uniform(-1, 1) / p_mm, height / 2.0 + rng.uniform(-1, 1) / p_mm)
    h = scan_matrix(width, height, sxy, rot, mirrored, centre)
    ids = list(camera.fiducials_mm)
    fid = np.array([camera.fiducials_mm[i] for i in ids])
    hinv = np.linalg.inv(h)
    fid_px = (hinv[:2, :2] @ fid.T).T + hinv[:2, 2]
    interior = InteriorOrientation.fit(fid_px, fid, model="affine", ids=ids)

    zmean = 0.5 * (terrain_z[0] + terrain_z[1])
    t = math.radians(omega_phi_max_deg)
    exterior = ExteriorOrientation(
        x0=ground_origin[0] + rng.uniform(-200, 200),
        y0=ground_origin[1] + rng.uniform(-200, 200),
        z0=zmean + flying_height_m,
        omega=rng.uniform(-t, t),
        phi=rng.uniform(-t, t),
        kappa=rng.uniform(0.0, 2 * math.pi),
    )
    photo = FramePhoto(camera, interior, exterior, width, height, use_distortion=True)
    photo.synthetic = {
        "scan_matrix": h,
        "pixel_size_um_xy": sxy,
        "scan_rotation_deg": rot,
        "mirrored": bool(mirrored),
        "terrain_z": tuple(terrain_z),
        "flying_height_m": flying_height_m,
    }
    return photo


def _spread_points(rng: np.random.Generator, n: int, half_mm: float, candidates: int = 24) -> np.ndarray:
    """n points in [−half, half]², well spread (Mitchell's best-candidate sampling)."""
    pts = np.empty((0, 2))
    for _ in range(n):
        c = rng.uniform(-half_mm, half_mm, (candidates, 2))
        if len(pts):
            d = np.min(np.sum((c[:, None, :] - pts[None, :, :]) ** 2, axis=2), axis=1)
            c = c[[int(np.argmax(d))]]
        else:
            c = c[:1]
        pts = np.vstack([pts, c])
    return pts


def gcps_for(photo: FramePhoto, n: int, rng, noise_px: float = 0.0, z_range: tuple | None = None) -> dict:
    """n ground control points spread over the photo (ideal image |ξ|, |η| ≤ 100 mm) at
    heights uniform in `z_range` (default: the photo's synthetic terrain, else 100–300 m).

    Returns arrays: ids (str), col, row (measured = true + N(0, noise_px)), x, y, z (m),
    col_true, row_true, xi_true, eta_true (ideal mm).
    """
    rng = _rng(rng)
    if z_range is None:
        z_range = getattr(photo, "synthetic", {}).get("terrain_z", (100.0, 300.0))
    ideal = _spread_points(rng, n, 100.0)
    pp = np.asarray(photo.camera.principal_point_mm)
    xi, eta = ideal[:, 0] + pp[0], ideal[:, 1] + pp[1]
    z = rng.uniform(z_range[0], z_range[1], n)
    x, y = photo.pixel_to_ground(*photo.ideal_to_pixel(xi, eta), z)
    col_t, row_t = photo.ground_to_pixel(x, y, z)
    return {
        "ids": np.array([f"P{i + 1:02d}" for i in range(n)]),
        "col": col_t + rng.normal(0.0, noise_px, n) if noise_px else col_t.copy(),
        "row": row_t + rng.normal(0.0, noise_px, n) if noise_px else row_t.copy(),
        "x": x,
        "y": y,
        "z": z,
        "col_true": col_t,
        "row_true": row_t,
        "xi_true": xi,
        "eta_true": eta,
    }


def fiducial_measurements(photo: FramePhoto, rng, noise_px: float = 0.0) -> dict:
    """Measured pixel positions of the camera's fiducials (true + N(0, noise_px))."""
    rng = _rng(rng)
    ids = list(photo.camera.fiducials_mm)
    image_mm = np.array([photo.camera.fiducials_mm[i] for i in ids], float)
    col, row = photo.interior.image_to_pixel(image_mm[:, 0], image_mm[:, 1])
    true = np.column_stack([col, row])
    meas = true + (rng.normal(0.0, noise_px, true.shape) if noise_px else 0.0)
    return {
        "ids": ids,
        "pixel": meas,
        "pixel_true": true,
        "image_mm": image_mm,
        "col": meas[:, 0],
        "row": meas[:, 1],
    }
