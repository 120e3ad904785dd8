"""A synthetic block of digital frame photos with known orientations, for the batch tests.

Built from first principles, independent of core/frame and core/project/batch*: its own
collinearity, its own rotation matrices (scipy's `Rotation`), its own radial distortion
polynomial and pixel formula, PROJ (pyproj) for UTM ↔ WGS84 and for the meridian
convergence (`Proj.get_factors`). The truth of each photo is a `BlockPhotoTruth`, a
SensorModel (lon°, lat°, h m ↔ GDAL col, row) against which the written RPCs are checked
through GDAL.

    block = build_block(n_strips=4, per_strip=5, seed=14)
    files = write_block(block, folder)   # photos (GeoTIFF), camera.json, photos.csv

Camera: 3000 × 2000 px of 12 µm (36 × 24 mm), c = 50 mm, principal point (+0.012, −0.018) mm
from the image centre (ξ right, η up), radial distortion Δr = 0.5·r − 6e-4·r³ µm (r mm,
observed − ideal, outward; 4.7 µm in the corner). Flying height ≈ 1500 m above terrain of
100–300 m, UTM 34N (EPSG:32634) near 22° E 47.5° N; strips alternate direction (κ ≈ 0°, 180°),
ω, φ within ±2°, 60 % forward and 30 % side overlap.
"""

from __future__ import annotations

import csv
import json
import os
from dataclasses import dataclass

import numpy as np
import pyproj
from scipy.spatial.transform import Rotation

CRS = "EPSG:32634"
WIDTH, HEIGHT = 3000, 2000
PIXEL_UM = 12.0
FOCAL_MM = 50.0
PP_MM = (0.012, -0.018)
K1, K2 = 0.5, -6e-4  # Δr = K1·r + K2·r³, µm of mm
TERRAIN_M = (100.0, 300.0)
_E = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # ENU ← NED; camera → body


def delta_r_um(r_mm):
    return K1 * np.asarray(r_mm, float) + K2 * np.asarray(r_mm, float) ** 3


@dataclass
class BlockPhotoTruth:
    """One photo's true orientation and its rigorous model as a SensorModel."""

    name: str
    x0: float
    y0: float
    z0: float
    omega_deg: float
    phi_deg: float
    kappa_deg: float
    width: int = WIDTH
    height: int = HEIGHT

    @property
    def rotation(self) -> np.ndarray:
        """R (grid ENU ← camera) = Rx(ω)·Ry(φ)·Rz(κ) (intrinsic X-Y-Z)."""
        return Rotation.from_euler(
            "XYZ", [self.omega_deg, self.phi_deg, self.kappa_deg], degrees=True
        ).as_matrix()

    def ypr_deg(self) -> tuple[float, float, float]:
        """The IMU attitude (yaw from true north, pitch, roll; degrees) of this rotation:
        R_ned←body(grid) = Eᵀ·R·Bᵀ, then the heading turned by PROJ's meridian convergence
        (grid north lies east of true north by it: heading from true north = grid heading +
        convergence), Z-Y-X Euler angles by scipy."""
        lon, lat = _to_geo.transform(self.x0, self.y0)
        conv = _proj.get_factors(lon, lat).meridian_convergence  # grid north east of true north: > 0
        r_ned_body_grid = _E.T @ self.rotation @ _E.T
        # heading from true north = heading from grid north + convergence
        r_true = Rotation.from_euler("Z", conv, degrees=True).as_matrix() @ r_ned_body_grid
        yaw, pitch, roll = Rotation.from_matrix(r_true).as_euler("ZYX", degrees=True)
        return float(yaw), float(pitch), float(roll)

    # ---- the model
    def ground_to_pixel(self, lon, lat, h):
        x, y = _to_utm.transform(np.asarray(lon, float), np.asarray(lat, float))
        d = np.stack([x - self.x0, y - self.y0, np.asarray(h, float) - self.z0 + 0 * x])
        u = np.tensordot(self.rotation.T, d, axes=1)
        xi = PP_MM[0] - FOCAL_MM * u[0] / u[2]
        eta = PP_MM[1] - FOCAL_MM * u[1] / u[2]
        dx, dy = xi - PP_MM[0], eta - PP_MM[1]
        r = np.hypot(dx, dy)
        f = np.where(r > 0, 1e-3 * delta_r_um(r) / np.where(r > 0, r, 1.0), 0.0)
        xo, yo = xi + f * dx, eta + f * dy
        return WIDTH / 2 + xo / (PIXEL_UM * 1e-3), HEIGHT / 2 - yo / (PIXEL_UM * 1e-3)

    def pixel_to_ground(self, col, row, h):
        col, row, h = np.broadcast_arrays(*(np.asarray(v, float) for v in (col, row, h)))
        xo = (col - WIDTH / 2) * PIXEL_UM * 1e-3
        yo = (HEIGHT / 2 - row) * PIXEL_UM * 1e-3
        ox, oy = xo - PP_MM[0], yo - PP_MM[1]
        r_obs = np.hypot(ox, oy)
        r = r_obs.copy()
        for _ in range(60):  # fixed point r + Δr(r) = r_obs
            r = r_obs - 1e-3 * delta_r_um(r)
        s = np.where(r_obs > 0, r / np.where(r_obs > 0, r_obs, 1.0), 1.0)
        v = np.stack([s * ox, s * oy, np.full(col.shape, -FOCAL_MM)])
        d = np.tensordot(self.rotation, v, axes=1)
        lam = (h - self.z0) / d[2]
        x, y = self.x0 + lam * d[0], self.y0 + lam * d[1]
        lon, lat = _to_geo.transform(x, y)
        return np.asarray(lon), np.asarray(lat)


_to_utm = pyproj.Transformer.from_crs("EPSG:4326", CRS, always_xy=True)
_to_geo = pyproj.Transformer.from_crs(CRS, "EPSG:4326", always_xy=True)
_proj = pyproj.Proj(CRS)


def build_block(n_strips: int = 4, per_strip: int = 5, seed: int = 14) -> list[BlockPhotoTruth]:
    """The photos of the block, strip by strip (names p01, p02, …)."""
    rng = np.random.default_rng(seed)
    gsd = PIXEL_UM * 1e-6 * 1500.0 / (FOCAL_MM * 1e-3)
    base = 0.4 * HEIGHT * gsd
    spacing = 0.7 * WIDTH * gsd
    x_start, y_start = _to_utm.transform(22.0, 47.5)
    photos = []
    for s in range(n_strips):
        for k in range(per_strip):
            forward = s % 2 == 0
            y = y_start + (k if forward else per_strip - 1 - k) * base
            photos.append(
                BlockPhotoTruth(
                    name=f"p{len(photos) + 1:02d}",
                    x0=float(x_start + s * spacing + rng.uniform(-10, 10)),
                    y0=float(y + rng.uniform(-10, 10)),
                    z0=float(1700.0 + rng.uniform(-30, 30)),
                    omega_deg=float(rng.uniform(-2, 2)),
                    phi_deg=float(rng.uniform(-2, 2)),
                    kappa_deg=float((0.0 if forward else 180.0) + rng.uniform(-3, 3)),
                )
            )
    return photos


def camera_json() -> dict:
    """The camera file (docs/project-format.md "Camera files"): the distortion as a table."""
    r = np.arange(0.0, 23.0, 1.0)
    return {
        "name": "synthetic 36 × 24 mm digital frame",
        "focal_mm": FOCAL_MM,
        "principal_point_mm": list(PP_MM),
        "distortion_table": {"r_mm": r.tolist(), "delta_r_um": delta_r_um(r).tolist(), "sign": 1},
    }


def write_photo(path: str, width: int = WIDTH, height: int = HEIGHT) -> None:
    """A byte GeoTIFF (no georeference) with a coarse checker pattern, DEFLATE-compressed."""
    from osgeo import gdal

    col = np.arange(width) // 100
    row = np.arange(height) // 100
    img = (((row[:, None] + col[None, :]) % 2) * 200 + 30).astype(np.uint8)
    ds = gdal.GetDriverByName("GTiff").Create(path, width, height, 1, gdal.GDT_Byte, ["COMPRESS=DEFLATE"])
    ds.GetRasterBand(1).WriteArray(img)
    ds.FlushCache()
    ds = None


def write_dem(path: str, photos) -> str:
    """A DEM (GeoTIFF, EPSG:32634, 20 m cells, float32) 1.5 km beyond the photos' centres: a plane
    rising from 150 m to 250 m west to east."""
    from tests.synthetic.frame_scene import write_geotiff

    x0 = min(p.x0 for p in photos) - 1500
    y0 = max(p.y0 for p in photos) + 1500
    n = int((max(p.x0 for p in photos) + 1500 - x0) / 20) + 1
    m = int((y0 - min(p.y0 for p in photos) + 1500) / 20) + 1
    z = 150.0 + 100.0 * np.tile(np.linspace(0, 1, n), (m, 1))
    write_geotiff(path, z.astype(np.float32), (x0, 20.0, 0.0, y0, 0.0, -20.0), CRS)
    return path


def write_block(photos, folder: str, ypr_every: int = 4) -> dict:
    """Photos (photos/<name>.tif), camera.json and photos.csv (photo,x,y,z,omega,phi,kappa,
    yaw,pitch,roll,convention: every `ypr_every`-th row in the ypr convention, the others opk)
    in `folder`; returns their paths."""
    os.makedirs(os.path.join(folder, "photos"), exist_ok=True)
    cam = os.path.join(folder, "camera.json")
    with open(cam, "w", encoding="utf-8") as f:
        json.dump(camera_json(), f, indent=1)
    table = os.path.join(folder, "photos.csv")
    with open(table, "w", encoding="utf-8", newline="") as f:
        w = csv.writer(f)
        w.writerow(["photo", "x", "y", "z", "omega", "phi", "kappa", "yaw", "pitch", "roll", "convention"])
        for i, p in enumerate(photos):
            write_photo(os.path.join(folder, "photos", p.name + ".tif"))
            ypr = ypr_every and (i + 1) % ypr_every == 0
            y, pi, ro = p.ypr_deg() if ypr else ("", "", "")
            opk = ("", "", "") if ypr else (repr(p.omega_deg), repr(p.phi_deg), repr(p.kappa_deg))
            w.writerow(
                [f"photos/{p.name}.tif", repr(p.x0), repr(p.y0), repr(p.z0), *opk]
                + [repr(v) if v != "" else "" for v in (y, pi, ro)]
                + ["ypr" if ypr else "opk"]
            )
    return {"folder": folder, "camera": cam, "table": table, "photos": [p.name for p in photos]}


__all__ = [
    "CRS",
    "TERRAIN_M",
    "BlockPhotoTruth",
    "build_block",
    "camera_json",
    "write_block",
    "write_dem",
    "write_photo",
]
