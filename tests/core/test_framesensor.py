"""FrameSensor: the oriented photo as a SensorModel, checked with independent transforms."""

from __future__ import annotations

import numpy as np
import pyproj
from osgeo import osr

from core.frame.sensor import FrameSensor
from core.geodesy import LocalEnuFrame, ProjectedFrame
from core.sensor import SensorModel
from tests.synthetic import random_frame_photo

EOV = "EPSG:23700"


def gdal_wgs84_to(dst: str):
    s = osr.SpatialReference()
    s.ImportFromEPSG(4326)
    d = osr.SpatialReference()
    d.SetFromUserInput(dst)
    for r in (s, d):
        r.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    return osr.CoordinateTransformation(s, d)


def test_projected_frame_sensor_against_gdal_transform():
    rng = np.random.default_rng(1)
    photo = random_frame_photo(rng, focal_mm=152.0, flying_height_m=3000.0, with_distortion=True)
    sensor = FrameSensor(photo, ProjectedFrame(EOV))
    assert isinstance(sensor, SensorModel)
    assert (sensor.width, sensor.height) == (photo.width, photo.height)

    col = rng.uniform(0, photo.width, 300)
    row = rng.uniform(0, photo.height, 300)
    h = rng.uniform(100, 300, 300)
    lon, lat = sensor.pixel_to_ground(col, row, h)
    assert np.all(np.isfinite(lon)) and 18 < lon.min() and lat.max() < 48.5
    # independent: GDAL's transformer to EOV, then the photo's own collinearity
    ct = gdal_wgs84_to(EOV)
    xy = np.array([ct.TransformPoint(float(a), float(b), 0.0)[:2] for a, b in zip(lon, lat)])
    c2, r2 = photo.ground_to_pixel(xy[:, 0], xy[:, 1], h)
    # WGS84 ↔ EOV round trips only to ≈ 0.4 mm (PROJ's approximate HD72 Helmert inverse):
    # allow 1 mm on the ground, in pixels
    gsd_m = photo.interior.pixel_size_um * 1e-6 * (photo.exterior.z0 - 200.0) / photo.camera.focal_mm
    tol_px = 1e-3 / gsd_m
    assert np.max(np.hypot(c2 - col, r2 - row)) < tol_px
    # and the sensor's own forward model inverts its backward one
    c3, r3 = sensor.ground_to_pixel(lon, lat, h)
    assert np.max(np.hypot(c3 - col, r3 - row)) < tol_px


def test_enu_frame_sensor_curved_height_surface():
    """In ENU the surface h = const is curved: the sensor must meet it, not the plane."""
    rng = np.random.default_rng(2)
    frame = LocalEnuFrame(19.05, 47.45, 0.0)
    photo = random_frame_photo(
        rng, focal_mm=152.0, flying_height_m=4500.0, ground_origin=(0.0, 0.0), terrain_z=(0, 0)
    )
    sensor = FrameSensor(photo, frame)
    col = rng.uniform(0, photo.width, (20, 15))
    row = rng.uniform(0, photo.height, (20, 15))
    h = 250.0
    lon, lat = sensor.pixel_to_ground(col, row, h)
    assert lon.shape == (20, 15)
    # independent ENU of (lon, lat, h): PROJ's cart + topocentric pipeline
    topo = pyproj.Transformer.from_pipeline(
        "+proj=pipeline +step +proj=cart +ellps=WGS84 +step +proj=topocentric +ellps=WGS84 "
        "+lon_0=19.05 +lat_0=47.45 +h_0=0"
    )
    e, n, u = topo.transform(np.radians(lon), np.radians(lat), np.full(lon.shape, h), radians=True)
    c2, r2 = photo.ground_to_pixel(e, n, u)
    assert np.max(np.hypot(c2 - col, r2 - row)) < 1e-5
    # the naive plane z = h would be wrong by metres at the footprint edge
    x_plane, y_plane = photo.pixel_to_ground(col, row, h)
    lo_p, la_p, h_p = frame.to_geodetic(x_plane, y_plane, np.full(col.shape, h))
    assert np.max(np.abs(h_p - h)) > 1.0
    # forward model
    c3, r3 = sensor.ground_to_pixel(lon, lat, np.full(lon.shape, h))
    assert np.max(np.hypot(c3 - col, r3 - row)) < 1e-5


def test_scalar_inputs_and_invisible_points():
    rng = np.random.default_rng(3)
    photo = random_frame_photo(rng, flying_height_m=1500.0)
    sensor = FrameSensor(photo, ProjectedFrame(EOV))
    lon, lat = sensor.pixel_to_ground(photo.width / 2, photo.height / 2, 200.0)
    assert np.ndim(lon) == 0 and np.isfinite(lon)
    col, row = sensor.ground_to_pixel(lon, lat, 200.0)
    assert abs(col - photo.width / 2) < 0.01 and abs(row - photo.height / 2) < 0.01  # see above
    # a height above the camera: the ray never gets there
    lon, lat = sensor.pixel_to_ground(100.0, 100.0, photo.exterior.z0 + 100.0)
    assert np.isnan(lon) and np.isnan(lat)
    # a ground point above the camera is behind it: NaN pixel
    col, row = sensor.ground_to_pixel(*sensor.pixel_to_ground(100.0, 100.0, 200.0), photo.exterior.z0 + 50)
    assert np.isnan(col) and np.isnan(row)
