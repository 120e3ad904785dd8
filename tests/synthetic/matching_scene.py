"""A textured synthetic scene for GCP matching: an archive scan and a modern reference orthophoto.

Built on `frame_scene.build_scene` (its camera, scan geometry, exterior orientation, DEM and
measured GCPs / exact check points), with a ground that has matchable, corner-rich texture:
the band-limited procedural ground of `frame_scene.GroundTexture` plus "buildings" —
rotated rectangles with blurred edges, one at most per 40 m cell of a ground grid (a cell
hash makes the texture a pure function of x, y, evaluated in O(points)).

Both images are rendered *physically*, independently of the matching code under test:

* the scan integrates the ground radiance over each scan pixel (k × k rays per pixel through
  the scene's own truth ray–DEM intersection, `SyntheticScene.pixel_to_ground`), then adds
  film grain; the dark film border and fiducial marks as in `render_scan`;
* the reference orthophoto integrates the texture over each ortho cell (k × k samples) at
  its own GSD, in the scene's CRS, then applies another era's radiometry: gamma, contrast,
  offset and sensor noise; a fraction of the buildings is changed (demolished or new), as
  decades apart.

Units: metres (ground), pixels (GDAL corner origin). Radiance t ∈ [0, 1] → DN 25 + 205·t.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from tests.synthetic.frame_scene import DEM_ORIGIN, GroundTexture, SyntheticScene, build_scene, write_geotiff

CELL_M = 40.0  # building grid cell (m)


def _hash01(i, j, salt: int) -> np.ndarray:
    """Deterministic pseudo-random numbers in [0, 1) for integer cell indices (i, j)."""
    h = (np.asarray(i, np.int64) * 73856093) ^ (np.asarray(j, np.int64) * 19349663) ^ (salt * 83492791)
    h = (h ^ (h >> 13)) * 1274126177
    h = h ^ (h >> 16)
    return (h & 0xFFFFFF).astype(float) / float(0x1000000)


@dataclass
class BuildingTexture:
    """Ground radiance t(x, y) ∈ [0, 1]: `GroundTexture` plus rectangular buildings.

    Per 40 m cell: a building with probability `density`, size 8–22 m × 8–22 m, rotated at
    random, centred within the cell so that it never crosses it, radiance 0.1–0.95 (roofs
    dark or bright), edges blurred by a Gaussian of `edge_sigma_m`. `era` selects which
    buildings exist: a building changes (exists in one era and not the other) with
    probability `changed` — era 0 is the scan, era 1 the reference.
    """

    base: GroundTexture
    density: float = 0.7
    edge_sigma_m: float = 0.6
    changed: float = 0.0
    era: int = 0

    def __call__(self, x, y) -> np.ndarray:
        from scipy.special import erf

        x = np.asarray(x, float)
        y = np.asarray(y, float)
        t = self.base(x, y)
        u = (x - DEM_ORIGIN[0]) / CELL_M
        v = (y - DEM_ORIGIN[1]) / CELL_M
        i, j = np.floor(u).astype(np.int64), np.floor(v).astype(np.int64)
        exists = _hash01(i, j, 1) < self.density
        if self.changed > 0 and self.era == 1:
            flip = _hash01(i, j, 7) < self.changed
            exists = exists ^ flip
        w = 8.0 + 14.0 * _hash01(i, j, 2)
        h = 8.0 + 14.0 * _hash01(i, j, 3)
        ang = np.pi * _hash01(i, j, 4)
        value = 0.1 + 0.85 * _hash01(i, j, 5)
        room = CELL_M / 2 - 0.5 * np.hypot(w, h) - 3 * self.edge_sigma_m  # free play of the centre
        room = np.maximum(room, 0.0)
        cx = (i + 0.5) * CELL_M + (2 * _hash01(i, j, 6) - 1) * room
        cy = (j + 0.5) * CELL_M + (2 * _hash01(i, j, 8) - 1) * room
        dx = (u * CELL_M) - cx
        dy = (v * CELL_M) - cy
        a = np.cos(ang) * dx + np.sin(ang) * dy
        b = -np.sin(ang) * dx + np.cos(ang) * dy
        s = np.sqrt(2.0) * self.edge_sigma_m
        cover = 0.25 * (1 + erf((w / 2 - np.abs(a)) / s)) * (1 + erf((h / 2 - np.abs(b)) / s))
        cover = np.where(exists, cover, 0.0)
        return t * (1 - cover) + value * cover


def textured_scene(pixel_size_um: float = 200.0, seed: int = 2026, **kw) -> SyntheticScene:
    """`frame_scene.build_scene(...)` with the building texture (era 0) as its ground."""
    scene = build_scene(pixel_size_um=pixel_size_um, seed=seed, **kw)
    scene.texture = BuildingTexture(scene.texture)
    return scene


def render_scan_physical(
    scene: SyntheticScene, rays: int = 2, grain: float = 2.0, seed: int = 11
) -> np.ndarray:
    """The 8-bit scan: the ground radiance integrated over each pixel (rays × rays sub-pixel rays
    through the truth's ray–DEM intersection), film grain σ = `grain` DN, dark film border
    (DN 18) outside the format, the scene's fiducial marks."""
    rng = np.random.default_rng(seed)
    out = np.empty((scene.height, scene.width), np.uint8)
    offs = (np.arange(rays) + 0.5) / rays
    cols = np.arange(scene.width)
    block = max(1, 65536 // scene.width)
    for r0 in range(0, scene.height, block):
        rows = np.arange(r0, min(r0 + block, scene.height))
        cc, rr = np.meshgrid(cols, rows)
        acc = np.zeros(cc.shape)
        inside_any = np.zeros(cc.shape, bool)
        for oy in offs:
            for ox in offs:
                c, r = cc + ox, rr + oy
                xi, eta = scene.scan.pixel_to_image(c, r)
                inside = (np.abs(xi) < scene.format_half_mm) & (np.abs(eta) < scene.format_half_mm)
                val = np.full(cc.shape, (18.0 - 25.0) / 205.0)
                if inside.any():
                    x, y, _ = scene.pixel_to_ground(c[inside], r[inside])
                    val[inside] = scene.texture(x, y)
                acc += val
                inside_any |= inside
        dn = 25.0 + 205.0 * acc / rays**2 + rng.normal(0.0, grain, cc.shape)
        out[r0 : r0 + rows.size] = np.clip(np.round(dn), 0, 255).astype(np.uint8)
    scene._draw_fiducials(out)
    return out


@dataclass
class Radiometry:
    """Another era's radiometry: DN = offset + contrast·205·t^gamma + N(0, noise)."""

    gamma: float = 0.7
    contrast: float = 0.8
    offset: float = 40.0
    noise: float = 4.0


def render_reference_ortho(
    scene: SyntheticScene,
    gsd_m: float = 1.0,
    radiometry: Radiometry | None = None,
    changed: float = 0.1,
    margin_m: float = 100.0,
    samples: int = 2,
    seed: int = 5,
) -> tuple[np.ndarray, tuple]:
    """The reference orthophoto over the scene's footprint (+ `margin_m`): (uint8 array, geotransform).

    Each cell integrates the era-1 ground (a fraction `changed` of the buildings differs) over
    samples × samples points, then `radiometry` is applied. North up, in `scene.crs`."""
    rad = radiometry or Radiometry()
    tex = BuildingTexture(scene.texture.base, changed=changed, era=1)
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = scene.footprint()
    x0, y0 = np.floor((x0 - margin_m) / gsd_m) * gsd_m, np.floor((y0 - margin_m) / gsd_m) * gsd_m
    x1, y1 = x1 + margin_m, y1 + margin_m
    nx, ny = int(np.ceil((x1 - x0) / gsd_m)), int(np.ceil((y1 - y0) / gsd_m))
    top = y0 + ny * gsd_m
    gt = (float(x0), gsd_m, 0.0, float(top), 0.0, -gsd_m)
    out = np.empty((ny, nx), np.uint8)
    offs = (np.arange(samples) + 0.5) / samples
    block = max(1, 262144 // nx)
    for r0 in range(0, ny, block):
        rows = np.arange(r0, min(r0 + block, ny))
        ii, jj = np.meshgrid(np.arange(nx), rows)
        acc = np.zeros(ii.shape)
        for oy in offs:
            for ox in offs:
                acc += tex(x0 + (ii + ox) * gsd_m, top - (jj + oy) * gsd_m)
        t = np.clip(acc / samples**2, 0.0, 1.0)
        dn = rad.offset + rad.contrast * 205.0 * t**rad.gamma + rng.normal(0.0, rad.noise, t.shape)
        out[r0 : r0 + rows.size] = np.clip(np.round(dn), 0, 255).astype(np.uint8)
    return out, gt


def write_matching_scene(
    scene: SyntheticScene, folder: str, ortho_gsd_m: float = 1.0, radiometry: Radiometry | None = None, **kw
) -> dict:
    """scan.tif (no georeference), dem.tif and reference_ortho.tif in `folder`; returns the paths."""
    os.makedirs(folder, exist_ok=True)
    paths = {
        "scan": os.path.join(folder, "scan.tif"),
        "dem": os.path.join(folder, "dem.tif"),
        "reference": os.path.join(folder, "reference_ortho.tif"),
    }
    write_geotiff(paths["scan"], render_scan_physical(scene))
    write_geotiff(paths["dem"], scene.dem, scene.dem_geotransform, scene.crs)
    arr, gt = render_reference_ortho(scene, ortho_gsd_m, radiometry, **kw)
    write_geotiff(paths["reference"], arr, gt, scene.crs)
    return paths


def _cached(params, write, names: dict, folder: str) -> dict:
    """`names` (key → file name) written by `write(tmp_folder)` once per content of the generators
    (the key hashes this file, frame_scene.py, satellite.py, the DEM sources and `params`) into a
    per-user cache, then copied into `folder`; returns key → path."""
    import hashlib
    import shutil
    import tempfile

    from tests.synthetic import frame_scene, satellite

    key = hashlib.sha1(repr(params).encode())
    sources = (
        __file__,
        frame_scene.__file__,
        satellite.__file__,
        frame_scene.SHIPPED_DEM,
        frame_scene.JACKSBORO_NPZ,
    )
    for src in sources:
        if os.path.exists(src):  # the DEM: the shipped one, else rebuilt from matplotlib's sample
            with open(src, "rb") as f:
                key.update(f.read())
    cache = os.path.join(tempfile.gettempdir(), f"rpc_ortho_matching_{os.getuid()}", key.hexdigest()[:16])
    if not os.path.isdir(cache):
        os.makedirs(os.path.dirname(cache), exist_ok=True)
        tmp = tempfile.mkdtemp(dir=os.path.dirname(cache))
        write(tmp)
        try:
            os.rename(tmp, cache)  # atomic: a concurrent run may have won, then its copy is used
        except OSError:
            shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(folder, exist_ok=True)
    return {k: shutil.copy(os.path.join(cache, n), os.path.join(folder, n)) for k, n in names.items()}


def cached_matching_scene(folder: str, pixel_size_um: float = 200.0, ortho_gsd_m: float = 1.0) -> tuple:
    """`(scene, paths)`: the textured scene's files (`write_matching_scene`, default radiometry)
    copied into `folder` from the per-user cache (`_cached`)."""
    scene = textured_scene(pixel_size_um)
    names = {"scan": "scan.tif", "dem": "dem.tif", "reference": "reference_ortho.tif"}
    paths = _cached(
        ("frame", pixel_size_um, ortho_gsd_m),
        lambda tmp: write_matching_scene(scene, tmp, ortho_gsd_m),
        names,
        folder,
    )
    return scene, paths


def cached_satellite_matching_scene(folder: str) -> dict:
    """`write_satellite_matching_scene`'s files in `folder`, from the per-user cache."""
    names = {k: f"{k}.tif" for k in ("scene", "dem", "reference_ortho")}
    return _cached(("satellite",), write_satellite_matching_scene, names, folder)


# ------------------------------------------------------------------ satellite scene
SAT_CRS = "EPSG:32634"  # UTM 34N, the satellite scene's map CRS
SAT_HEIGHT_M = 500.0  # its flat terrain (ellipsoidal heights, as the vendor RPC's)


@dataclass
class ScaledTexture:
    """`texture` stretched by `scale` (features `scale` × larger): the building ground for a
    23.5 m GSD satellite image instead of a 2 m air photo."""

    texture: BuildingTexture
    scale: float

    def __call__(self, x, y) -> np.ndarray:
        return self.texture(np.asarray(x, float) / self.scale, np.asarray(y, float) / self.scale)


def write_satellite_matching_scene(
    folder: str, width: int = 1200, height: int = 800, scale: float = 12.0
) -> dict:
    """A satellite scene for Find more GCPs on a raster with RPCs: `scene.tif` carries the vendor
    RPC of tests/synthetic/satellite.py in its TIFF tag, its content is rendered through the TRUE
    sensor (that RPC followed by the known (3.0, 2.1) px shift, `true_bias("shift")`) on flat
    terrain at 500 m (2 × 2 rays per pixel); `dem.tif` the flat DEM and `reference_ortho.tif` a
    20 m reference of another era (default `Radiometry`, 10 % changed), both in UTM 34N."""
    from osgeo import gdal

    from core.geodesy import transformer
    from tests.synthetic.satellite import true_bias, vendor_rpc

    rpc, corr = vendor_rpc(width, height), true_bias("shift", width, height)
    to_utm = transformer("EPSG:4326", SAT_CRS)
    base = GroundTexture()
    scan_tex = ScaledTexture(BuildingTexture(base), scale)
    rng = np.random.default_rng(17)
    acc = np.zeros((height, width))
    cc, rr = np.meshgrid(np.arange(width, dtype=float), np.arange(height, dtype=float))
    for oy in (0.25, 0.75):
        for ox in (0.25, 0.75):
            c, r = corr.invert(cc + ox, rr + oy)
            lon, lat = rpc.pixel_to_ground(c, r, np.full(c.shape, SAT_HEIGHT_M))
            acc += scan_tex(*to_utm.transform(lon, lat))
    scan = np.clip(np.round(25 + 205 * acc / 4 + rng.normal(0, 2.0, acc.shape)), 0, 255).astype(np.uint8)
    os.makedirs(folder, exist_ok=True)
    paths = {k: os.path.join(folder, f"{k}.tif") for k in ("scene", "dem", "reference_ortho")}
    ds = gdal.GetDriverByName("GTiff").Create(paths["scene"], width, height, 1, gdal.GDT_Byte, ["TILED=YES"])
    ds.GetRasterBand(1).WriteArray(scan)
    ds.SetMetadata(rpc.to_gdal_metadata(), "RPC")
    ds = None
    lon, lat = rpc.pixel_to_ground(
        np.array([0, width, 0, width]), np.array([0, 0, height, height]), SAT_HEIGHT_M
    )
    x, y = to_utm.transform(lon, lat)
    x0, y0, x1, y1 = x.min() - 2000, y.min() - 2000, x.max() + 2000, y.max() + 2000
    dem = np.full((int((y1 - y0) / 100), int((x1 - x0) / 100)), SAT_HEIGHT_M, np.float32)
    write_geotiff(paths["dem"], dem, (x0, 100.0, 0.0, y1, 0.0, -100.0), SAT_CRS)
    g = 20.0
    ref_tex = ScaledTexture(BuildingTexture(base, changed=0.1, era=1), scale)
    nx, ny = int((x1 - x0) / g), int((y1 - y0) / g)
    ii, jj = np.meshgrid(np.arange(nx), np.arange(ny))
    t = sum(ref_tex(x0 + (ii + ox) * g, y1 - (jj + oy) * g) for ox in (0.25, 0.75) for oy in (0.25, 0.75)) / 4
    rad = Radiometry()
    dn = rad.offset + rad.contrast * 205.0 * np.clip(t, 0, 1) ** rad.gamma + rng.normal(0, rad.noise, t.shape)
    ref = np.clip(np.round(dn), 0, 255).astype(np.uint8)
    write_geotiff(paths["reference_ortho"], ref, (x0, g, 0.0, y1, 0.0, -g), SAT_CRS)
    return paths
