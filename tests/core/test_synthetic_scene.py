"""The synthetic frame scene (tests/synthetic/frame_scene.py) finds its shipped DEM."""

import os

import numpy as np

from tests.synthetic import frame_scene as sc


def test_the_shipped_dem_is_found_and_is_the_rebuilt_one():
    """Regression: after the move out of core/ the scene looked for resources/ under tests/ and
    silently rebuilt the DEM from matplotlib's sample on every run (and would fail without
    matplotlib). The shipped GeoTIFF is the repository's, and it holds the same heights."""
    assert os.path.exists(sc.SHIPPED_DEM), sc.SHIPPED_DEM
    assert os.path.dirname(os.path.dirname(os.path.dirname(sc.SHIPPED_DEM))) == os.path.dirname(
        os.path.dirname(os.path.dirname(os.path.abspath(sc.__file__)))
    )
    grid, gt, crs = sc.load_dem()
    rebuilt = sc.jacksboro_dem()
    assert grid.shape == rebuilt.shape
    assert np.max(np.abs(grid - rebuilt)) < 1e-3  # float32 GeoTIFF vs the rebuilt float32 grid
    assert tuple(gt) == tuple(sc.dem_geotransform())
