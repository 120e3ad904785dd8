"""Rigorous sensors for the RPC tests: archive frame photos through the real camera code.

`archive_sensor()` is a `core.frame.sensor.FrameSensor` over a `core.geodesy.ProjectedFrame`
of a `tests.synthetic.random_frame_photo`: 152 mm camera, 230 mm film scanned at 20 µm
(≈ 12 000 px), 1:20 000 (flying height 3 040 m) over 100–400 m terrain in EOV
(EPSG:23700), ω, φ up to 5°, random κ and scan rotation.  Distortion options:

* ``"none"``;
* ``"cubic"`` — a realistic ±7 µm curve of the form Δr = k1·r + k2·r³ (+7 µm at 75 mm,
  −7 µm at 150 mm), which a 3rd-order RPC can represent exactly (x·r² is cubic);
* ``"realistic"`` — tests.synthetic's RC-10/RMK-like curve Δr ∝ t − 1.9 t³ + 0.6 t⁵,
  ±7 µm: its r⁵ term is beyond what any cubic (RPC00B) can represent, see
  `cubic_floor_um` and the exact LP certificate `rpc00b_can_reach` (no RPC00B comes
  within 0.03 px of this camera).

The tests in this file check the helpers themselves.
"""

from __future__ import annotations

import numpy as np
import pyproj
import pytest

from core.frame.camera import RadialDistortion
from core.frame.sensor import FrameSensor
from core.geodesy import ProjectedFrame
from tests.synthetic import random_frame_photo, realistic_distortion_k

FOCAL_MM = 152.0
PIXEL_UM = 20.0
HEIGHT_RANGE = (100.0, 400.0)
WEAK_R5_SHAPE = (1.0, -1.05, 0.05)  # ±7 µm, r⁵ term ≈ 0.9 µm at 150 mm
CUBIC_A = 0.14  # µm/mm: Δr = a·r·(1 − (r/130 mm)²) → +7.0 µm at 75 mm, −7.0 µm at 150 mm


def cubic_distortion() -> RadialDistortion:
    return RadialDistortion([CUBIC_A, -CUBIC_A / 130.0**2], terms=(1, 3))


def shaped_distortion(amplitude_um: float, shape, r0_mm: float = 150.0) -> RadialDistortion:
    """Δr ∝ a·t + b·t³ + c·t⁵ (t = r / r0_mm, shape = (a, b, c)) scaled to ±amplitude_um on
    [0, r0_mm]; no k0."""
    a, b, c = shape
    t = np.linspace(0.0, 1.0, 20001)
    s = amplitude_um / float(np.max(np.abs(a * t + b * t**3 + c * t**5)))
    return RadialDistortion.from_k(k1=s * a / r0_mm, k2=s * b / r0_mm**3, k3=s * c / r0_mm**5, with_k0=False)


def r5_term_um(distortion: RadialDistortion, r_mm: float = 150.0) -> float:
    """|k3|·r⁵ (µm): the size of the curve's r⁵ term at r_mm — what RPC00B cannot follow."""
    return abs(float(distortion.k.get("k3", 0.0))) * r_mm**5


def archive_photo(
    distortion: str = "none",
    seed: int = 1,
    scale: float = 20_000.0,
    pixel_um: float = PIXEL_UM,
    ground_origin=(650_000.0, 240_000.0),
    terrain_z=HEIGHT_RANGE,
):
    photo = random_frame_photo(
        seed,
        focal_mm=FOCAL_MM,
        flying_height_m=scale * FOCAL_MM / 1000.0,
        pixel_size_um=pixel_um,
        with_distortion=distortion != "none",
        ground_origin=ground_origin,
        terrain_z=terrain_z,
    )
    if distortion == "cubic":
        photo.camera.distortion = cubic_distortion()
    elif distortion == "weak_r5":
        photo.camera.distortion = shaped_distortion(7.0, WEAK_R5_SHAPE)
    elif distortion not in ("none", "realistic"):
        raise ValueError(distortion)
    return photo


def archive_sensor(distortion: str = "none", seed: int = 1, crs="EPSG:23700", **kw) -> FrameSensor:
    return FrameSensor(archive_photo(distortion, seed, **kw), ProjectedFrame(crs))


def scene_sensor(pixel_size_um: float = 100.0, photo_scale: float = 10_000.0):
    """tests.synthetic.frame_scene's RC-10-like camera (±4 µm curve to 160 mm, k3·r⁵ = 13 µm at 150 mm, scan
    turned 90°, anisotropic pixels) as a `FrameSensor` through core's camera code: the
    scene's own camera, scan affine (from its true fiducials) and exterior orientation.
    Returns (sensor, scene, height_range) — heights = the scene DEM's range."""
    from core.frame.camera import FrameCamera, FramePhoto
    from core.frame.interior import InteriorOrientation
    from tests.synthetic.frame_scene import build_scene

    scene = build_scene(pixel_size_um=pixel_size_um, photo_scale=photo_scale, n_gcps=4, n_checks=0)
    sc = scene.camera
    k0, k1, k2, k3 = sc.distortion_k
    camera = FrameCamera(
        focal_mm=sc.focal_mm,
        principal_point_mm=sc.principal_point_mm,
        symmetry_point_mm=sc.symmetry_point_mm,
        fiducials_mm=sc.fiducials_mm,
        distortion=RadialDistortion.from_k(k0=k0, k1=k1, k2=k2, k3=k3),
        name=sc.name,
    )
    ids = list(sc.fiducials_mm)
    mm = np.array([sc.fiducials_mm[i] for i in ids])
    px = np.column_stack(scene.scan.image_to_pixel(mm[:, 0], mm[:, 1]))
    interior = InteriorOrientation.fit(px, mm, model="affine", ids=ids)
    photo = FramePhoto(camera, interior, scene.exterior, scene.width, scene.height, use_distortion=True)
    heights = (float(np.min(scene.dem)), float(np.max(scene.dem)))
    return FrameSensor(photo, ProjectedFrame(scene.crs)), scene, heights


def random_ground_points(sensor, n: int, rng, height_range=HEIGHT_RANGE):
    """n random ground points whose pixels lie inside the image, heights inside the range.

    Returns lon, lat, h and the rigorous pixel (ground → pixel, the direction RPCs model).
    """
    rng = np.random.default_rng(rng)
    col = rng.uniform(0, sensor.width, n)
    row = rng.uniform(0, sensor.height, n)
    h = rng.uniform(height_range[0], height_range[1], n)
    lon, lat = sensor.pixel_to_ground(col, row, h)
    c, r = sensor.ground_to_pixel(lon, lat, h)
    return lon, lat, h, c, r


def cubic_floor_um(distortion: RadialDistortion, half_mm: float = 115.0) -> float:
    """Max error (µm) of the best least-squares cubic polynomial in (ξ, η) to the distortion
    field over the film square — a lower bound for what a cubic image mapping reproduces."""
    x, y = np.meshgrid(np.linspace(-half_mm, half_mm, 61), np.linspace(-half_mm, half_mm, 61))
    x, y = x.ravel(), y.ravel()
    r = np.hypot(x, y)
    with np.errstate(invalid="ignore", divide="ignore"):
        dx = np.where(r > 0, distortion.delta_r_um(r) * x / r, 0.0)
    t = np.column_stack([x**i * y**j for i in range(4) for j in range(4) if i + j <= 3])
    coef = np.linalg.lstsq(t, dx, rcond=None)[0]
    return float(np.max(np.abs(dx - t @ coef)))


# ---------------------------------------------------------------------------------------
# checks of the helpers


def test_distortion_curves_are_realistic():
    r = np.linspace(0, 150, 301)
    for d in (cubic_distortion(), RadialDistortion.from_k(**realistic_distortion_k(7.0))):
        amp = np.max(np.abs(d.delta_r_um(r)))
        assert 5.0 <= amp <= 10.0
    assert cubic_distortion().delta_r_um(75.0) == pytest.approx(7.0, abs=0.05)


def test_cubic_floor_separates_the_two_curves():
    # the r⁵ curve cannot be represented by a cubic to better than ~3 µm (0.15 px at 20 µm)
    assert cubic_floor_um(cubic_distortion()) < 1e-9
    assert cubic_floor_um(RadialDistortion.from_k(**realistic_distortion_k(7.0))) > 1.0


def test_scene_sensor_reproduces_the_scene_truth():
    """scene_sensor (core's camera code) = tests.synthetic.frame_scene's own first-principles projection."""
    sensor, scene, heights = scene_sensor()
    rng = np.random.default_rng(4)
    x = scene.exterior.x0 + rng.uniform(-800, 800, 200)
    y = scene.exterior.y0 + rng.uniform(-800, 800, 200)
    z = rng.uniform(*heights, 200)
    c0, r0 = scene.ground_to_pixel(x, y, z)
    c1, r1 = sensor.photo.ground_to_pixel(x, y, z)
    assert np.max(np.hypot(c1 - c0, r1 - r0)) < 1e-6


@pytest.mark.parametrize("distortion", ["none", "cubic"])
def test_sensor_round_trip_and_scale(distortion):
    s = archive_sensor(distortion)
    lon, lat, h, c, r = random_ground_points(s, 50, 3)
    lon2, lat2 = s.pixel_to_ground(c, r, h)
    c2, r2 = s.ground_to_pixel(lon2, lat2, h)
    assert np.max(np.hypot(c2 - c, r2 - r)) < 0.01
    # 1:20 000 with 20 µm pixels → 0.4 m ground pixels, 100 px ≈ 40 m
    lo, la = s.pixel_to_ground(np.array([5000.0, 5100.0]), np.array([5000.0, 5000.0]), np.full(2, 250.0))
    dist = pyproj.Geod(ellps="WGS84").inv(lo[0], la[0], lo[1], la[1])[2]
    assert dist == pytest.approx(40.0, rel=0.1)


def rpc00b_can_reach(sensor, eps_px: float, n: int = 8, layers: int = 6, height_range=HEIGHT_RANGE) -> dict:
    """Whether ANY 3rd-order RPC (RPC00B: cubic/cubic in normalized lon, lat, h, denominator
    without a zero) reproduces ``sensor`` within ``eps_px`` at every point of an n × n ×
    layers grid inside the image and the height range — decided exactly, per coordinate, by
    linear programming (the Chebyshev feasibility test of rational approximation):

        |N(t) − y·D(t)| ≤ ε·D(t),  D(t) ≥ 1   at every grid point t

    is linear in the 40 coefficients of N and D, and any pole-free rational with error ≤ ε
    can be scaled to satisfy it (then D's constant term is normalized to 1, as in RPC00B).
    Infeasible means no RPC00B can do it, on those points and hence anywhere that includes
    them.  Returns {"line": bool, "samp": bool}."""
    from scipy.optimize import linprog

    from core.rpc.fit import _image_side_points, fit_rpc_terrain_independent
    from core.rpc.model import pixel_to_rpc_image, rpc_terms

    # any RPC's normalization will do: the offsets and scales only condition the LP
    rpc = fit_rpc_terrain_independent(
        sensor, height_range, order=3, margin=0.0, refine=False, validate=False
    ).rpc
    lon, lat, h = _image_side_points(
        sensor,
        np.linspace(0, sensor.width, n),
        np.linspace(0, sensor.height, n),
        np.linspace(*height_range, layers),
    )
    col, row = sensor.ground_to_pixel(lon, lat, h)
    T = rpc_terms(*rpc.normalize_ground(lon, lat, h))
    samp, line = pixel_to_rpc_image(col, row)
    out = {}
    for name, y, scale in (
        ("line", (line - rpc.line_off) / rpc.line_scale, rpc.line_scale),
        ("samp", (samp - rpc.samp_off) / rpc.samp_scale, rpc.samp_scale),
    ):
        e = eps_px / scale
        A = np.vstack(
            [
                np.hstack([T, -(y + e)[:, None] * T]),
                np.hstack([-T, (y - e)[:, None] * T]),
                np.hstack([np.zeros_like(T), -T]),
            ]
        )
        b = np.concatenate([np.zeros(2 * len(y)), -np.ones(len(y))])
        res = linprog(np.zeros(40), A_ub=A, b_ub=b, bounds=[(-1e6, 1e6)] * 40, method="highs")
        if res.status not in (0, 2):
            raise RuntimeError(f"LP undecided: {res.message}")
        out[name] = res.status == 0
    return out
