"""Atmospheric refraction (core/frame/refraction.py) against independent physics and the textbook form."""

from __future__ import annotations

import numpy as np
import pytest

from core.errors import InputError
from core.frame.camera import FrameCamera, FramePhoto
from core.frame.exterior import ExteriorOrientation
from core.frame.interior import InteriorOrientation
from core.frame.refraction import AtmosphericRefraction, bertram_k_urad
from tests.physical_truth import isa_refractivity


@pytest.mark.parametrize("flying_m, terrain_m", [(1800, 200), (3300, 300), (6400, 400), (8000, 0)])
def test_bertram_k_agrees_with_the_standard_atmosphere_refractivity(flying_m, terrain_m):
    """Flat-layer refraction: K = mean over the path of N(z) − N(H) (1e-6), N the ICAO standard
    atmosphere's dry-air refractivity — an independent route to the same number."""
    z = np.linspace(terrain_m, flying_m, 20001)
    k_isa = float(np.mean(isa_refractivity(z) - isa_refractivity(flying_m)))
    k = bertram_k_urad(flying_m, terrain_m)
    assert abs(k - k_isa) < 0.1 * k_isa, (k, k_isa)


def test_bertram_k_refuses_a_camera_below_the_terrain():
    with pytest.raises(InputError, match="above the terrain"):
        bertram_k_urad(300.0, 500.0)


def test_apparent_and_true_directions_are_inverse_and_bend_away_from_the_nadir():
    refr = AtmosphericRefraction(45.0)
    rng = np.random.default_rng(3)
    d = np.column_stack(
        [rng.uniform(-4000, 4000, 200), rng.uniform(-4000, 4000, 200), -rng.uniform(2000, 6000, 200)]
    )
    a = np.column_stack(refr.apparent(*d.T))
    back = np.column_stack(refr.true(*a.T))
    assert np.max(np.abs(back - d)) < 1e-8
    theta = np.arctan2(np.hypot(d[:, 0], d[:, 1]), -d[:, 2])
    theta_a = np.arctan2(np.hypot(a[:, 0], a[:, 1]), -a[:, 2])
    assert np.max(np.abs(theta_a - theta - 45e-6 * np.tan(theta))) < 1e-13


def test_vertical_photo_image_displacement_is_the_textbook_radial_formula():
    """dr = K·(r + r³/c²) outward (ASPRS Manual) for a vertical photo, to first order in K."""
    c = 88.0
    cam = FrameCamera(focal_mm=c)
    io = InteriorOrientation.fit(
        np.array([[0.0, 0.0], [1000.0, 0.0], [0.0, 1000.0], [1000.0, 1000.0]]),
        np.array([[-100.0, 100.0], [100.0, 100.0], [-100.0, -100.0], [100.0, -100.0]]),
        model="affine",
    )
    eo = ExteriorOrientation(0.0, 0.0, 3000.0, 0.0, 0.0, 0.3)
    vac = FramePhoto(cam, io, eo, 1000, 1000, refraction=None)
    refr = AtmosphericRefraction.standard(3300.0, 300.0)
    air = FramePhoto(cam, io, eo, 1000, 1000, refraction=refr)
    x, y = np.meshgrid(np.linspace(-5000, 5000, 11), np.linspace(-5000, 5000, 11))
    z = np.zeros(x.shape)
    xi0, eta0 = vac.ground_to_image(x, y, z)
    xi1, eta1 = air.ground_to_image(x, y, z)
    r0 = np.hypot(xi0, eta0)
    dr_um = 1e3 * (np.hypot(xi1, eta1) - r0)
    expect = refr.k_urad * 1e-3 * (r0 + r0**3 / c**2)
    assert np.max(np.abs(dr_um - expect)) < 1e-3 * np.max(expect)
    assert np.max(expect) > 20.0  # tens of µm at the corners of a wide-angle photo from 3 km
    # the radial direction is kept, and pixel → ground inverts ground → pixel
    assert np.allclose(np.arctan2(eta1, xi1)[r0 > 1], np.arctan2(eta0, xi0)[r0 > 1], atol=1e-12)
    col, row = air.ground_to_pixel(x, y, z)
    gx, gy = air.pixel_to_ground(col, row, z)
    assert np.max(np.hypot(gx - x, gy - y)) < 1e-6
