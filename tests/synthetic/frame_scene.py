"""End-to-end synthetic scene: a scanned archive frame photo with a known truth.

The scene is built from first principles, independently of the orientation and RPC
code it is used to test: its own scan affine (pixel ↔ film mm, scan rotated 90°),
its own radial distortion (method.md §3) and the collinearity of `core.frame.exterior`
(method.md §4). A procedural, band-limited ground texture (a road grid, field
patches and fine detail) is draped over a DEM with real relief (matplotlib's
Jacksboro fault sample, rescaled to ≈ 200 m of relief on a 10 m grid), and the raw
scan is rendered by intersecting every pixel's ray with the DEM — bilinear between
DEM cell centres, exactly as GDAL's ``RPC_DEM`` interpolates.

Conventions: pixel = GDAL (col → right, row → down, origin at the top-left corner,
centres at i + 0.5); image = film millimetres, calibration-report frame (ξ right,
η up); ground = projected CRS easting/northing (m) and height (m, the DEM's datum;
consistent-datum mode, method.md §6).

Check points are measured on a produced orthophoto by least-squares matching of
small ortho patches against the analytic texture (`measure_ortho_check_points`):
an honest measurement of where the ortho put each ground feature.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field

import numpy as np

from core.errors import InputError
from core.frame.exterior import ExteriorOrientation, ground_to_image, image_to_ground

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # the repository
JACKSBORO_NPZ = "/usr/share/matplotlib/mpl-data/sample_data/jacksboro_fault_dem.npz"
SHIPPED_DEM = os.path.join(ROOT, "resources", "dem", "jacksboro_eov_10m.tif")
DEM_CRS = "EPSG:23700"  # HD72 / EOV, the published example's CRS
DEM_ORIGIN = (648000.0, 242000.0)  # top-left corner, m (near Budapest)
DEM_CELL_M = 10.0
DEM_SIZE = 400  # cells per side: 4 km × 4 km


# --------------------------------------------------------------------------- DEM
def jacksboro_dem(size: int = DEM_SIZE, relief_m: float = 200.0, base_m: float = 120.0) -> np.ndarray:
    """A `size`² DEM (m, float32, north up) cut from the Jacksboro sample and rescaled.

    A 160 × 160 cell window (≈ 90 m cells) is resampled to `size` cells (cubic) and
    its heights mapped linearly to [base_m, base_m + relief_m]; slopes stay below ≈ 0.5
    so that rays at the photo's edge intersect the terrain once.
    """
    from scipy import ndimage

    if not os.path.exists(JACKSBORO_NPZ):
        raise InputError(
            f"The sample DEM {JACKSBORO_NPZ} is missing: install python3-matplotlib "
            f"or use the shipped {SHIPPED_DEM}."
        )
    with np.load(JACKSBORO_NPZ) as d:
        elev = d["elevation"].astype(float)
    win = elev[120:280, 180:340]
    dem = ndimage.zoom(win, size / win.shape[0], order=3)[:size, :size]
    dem = ndimage.gaussian_filter(dem, 2.0)
    dem = base_m + (dem - dem.min()) / (dem.max() - dem.min()) * relief_m
    return dem.astype(np.float32)


def dem_geotransform(cell_m: float = DEM_CELL_M) -> tuple[float, ...]:
    return (DEM_ORIGIN[0], cell_m, 0.0, DEM_ORIGIN[1], 0.0, -cell_m)


def write_geotiff(path: str, array: np.ndarray, geotransform=None, crs: str | None = None, nodata=None):
    """Write a single-band (or (bands, rows, cols)) GeoTIFF, tiled and DEFLATE-compressed:
    to a temporary file beside ``path``, checked, then renamed (RpcError when GDAL fails)."""
    from osgeo import gdal, osr

    from core.files.gdal_errors import GdalErrors, check_tiff_blocks
    from core.files.tempfiles import fsync_path, remove_stale, temp_path

    arr = np.asarray(array)
    bands = arr[None] if arr.ndim == 2 else arr
    dtype = {np.dtype("uint8"): gdal.GDT_Byte, np.dtype("float32"): gdal.GDT_Float32}[bands.dtype]
    opts = ["TILED=YES", "COMPRESS=DEFLATE", "PREDICTOR=" + ("3" if dtype == gdal.GDT_Float32 else "2")]
    remove_stale(path)
    tmp = temp_path(path, ".part.tif")
    try:
        with GdalErrors("Writing the raster", path) as g:
            ds = g.check(
                gdal.GetDriverByName("GTiff").Create(
                    tmp, bands.shape[2], bands.shape[1], bands.shape[0], dtype, opts
                )
            )
            if geotransform is not None:
                ds.SetGeoTransform(geotransform)
            if crs is not None:
                srs = osr.SpatialReference()
                srs.SetFromUserInput(crs)
                ds.SetProjection(srs.ExportToWkt())
            for i, b in enumerate(bands):
                band = ds.GetRasterBand(i + 1)
                if nodata is not None:
                    band.SetNoDataValue(nodata)
                g.check_code(band.WriteArray(b))
            ds.FlushCache()
            ds = None
            g.raise_if_failed()
        check_tiff_blocks(tmp, (bands.shape[2], bands.shape[1]), path, what="Writing the raster")
        fsync_path(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def load_dem() -> tuple[np.ndarray, tuple[float, ...], str]:
    """The scene's DEM: the shipped GeoTIFF if present, else rebuilt from matplotlib's sample."""
    if os.path.exists(SHIPPED_DEM):
        from osgeo import gdal

        ds = gdal.Open(SHIPPED_DEM)
        if ds is None:
            raise InputError(f"Cannot open the shipped DEM {SHIPPED_DEM}: {gdal.GetLastErrorMsg()}")
        return ds.ReadAsArray().astype(np.float32), ds.GetGeoTransform(), DEM_CRS
    return jacksboro_dem(), dem_geotransform(), DEM_CRS


def bilinear(grid: np.ndarray, geotransform, x, y) -> np.ndarray:
    """Bilinear height between cell centres (GDAL's RPC_DEMINTERPOLATION=bilinear), edge-clamped."""
    u = (np.asarray(x, float) - geotransform[0]) / geotransform[1] - 0.5
    v = (np.asarray(y, float) - geotransform[3]) / geotransform[5] - 0.5
    rows, cols = grid.shape
    u = np.clip(u, 0.0, cols - 1.000001)
    v = np.clip(v, 0.0, rows - 1.000001)
    i0 = np.floor(u).astype(int)
    j0 = np.floor(v).astype(int)
    fu = u - i0
    fv = v - j0
    g = grid.astype(float)
    top = g[j0, i0] * (1 - fu) + g[j0, i0 + 1] * fu
    bot = g[j0 + 1, i0] * (1 - fu) + g[j0 + 1, i0 + 1] * fu
    return top * (1 - fv) + bot * fv


# ----------------------------------------------------------------------- texture
@dataclass
class GroundTexture:
    """Band-limited procedural texture t(x, y) ∈ [0, 1] of ground metres.

    Road/field-boundary grid (Gaussian profile), low-frequency field patches and fine
    detail from random plane waves with wavelengths ≥ `min_wavelength_m` (set to a
    few GSD so that point sampling does not alias).
    """

    min_wavelength_m: float = 6.0
    seed: int = 7
    waves: np.ndarray = field(default=None, repr=False)  # (n, 4): kx, ky, phase, amplitude

    def __post_init__(self):
        rng = np.random.default_rng(self.seed)
        n = 28
        lam = np.exp(rng.uniform(np.log(self.min_wavelength_m), np.log(self.min_wavelength_m * 8), n))
        ang = rng.uniform(0, np.pi, n)
        k = 2 * np.pi / lam
        amp = 0.5 * (lam / lam.max()) ** 0.5
        amp /= amp.sum()
        self.waves = np.column_stack([k * np.cos(ang), k * np.sin(ang), rng.uniform(0, 2 * np.pi, n), amp])
        lam_f = rng.uniform(150, 600, 6)
        ang_f = rng.uniform(0, np.pi, 6)
        kf = 2 * np.pi / lam_f
        self.fields = np.column_stack(
            [kf * np.cos(ang_f), kf * np.sin(ang_f), rng.uniform(0, 2 * np.pi, 6), np.full(6, 1 / 6)]
        )

    def __call__(self, x, y) -> np.ndarray:
        x = np.asarray(x, float) - DEM_ORIGIN[0]
        y = np.asarray(y, float) - DEM_ORIGIN[1]
        fields = np.zeros(np.broadcast(x, y).shape)
        for kx, ky, ph, a in self.fields:
            fields += a * np.cos(kx * x + ky * y + ph)
        detail = np.zeros_like(fields)
        for kx, ky, ph, a in self.waves:
            detail += a * np.cos(kx * x + ky * y + ph)
        # roads on a grid rotated 20°, spacings 170 m and 130 m, half-width ≈ 1.5 wavelength units
        c, s = np.cos(np.radians(20)), np.sin(np.radians(20))
        u = c * x + s * y
        v = -s * x + c * y
        sigma = self.min_wavelength_m / 2.5
        du = (u % 170.0) - 85.0
        dv = (v % 130.0) - 65.0
        roads = np.maximum(np.exp(-0.5 * (du / sigma) ** 2), np.exp(-0.5 * (dv / sigma) ** 2))
        t = 0.45 + 0.18 * fields + 0.22 * detail
        return np.clip(t * (1 - roads) + 0.95 * roads, 0.0, 1.0)


# ------------------------------------------------------------------------ camera
@dataclass
class SceneCamera:
    """A calibrated metric camera (RC-10-like), calibration-report units."""

    focal_mm: float = 152.817
    principal_point_mm: tuple[float, float] = (-0.004, 0.012)
    symmetry_point_mm: tuple[float, float] = (0.002, -0.006)
    # Δr(r) = k0 + k1 r + k2 r³ + k3 r⁵, µm of mm, measured minus ideal, positive outward
    # ≈ +4 µm at r = 80 mm, 0 at 160 mm, tame beyond (+2 µm at 180 mm)
    distortion_k: tuple[float, float, float, float] = (0.0, 0.09375, -8.0566e-6, 1.7166e-10)
    fiducials_mm: dict = field(
        default_factory=lambda: {
            "1": (-106.004, 105.998),
            "2": (106.001, 106.003),
            "3": (106.002, -105.996),
            "4": (-105.999, -106.001),
            "5": (-110.003, 0.002),
            "6": (0.001, 110.004),
            "7": (110.002, -0.001),
            "8": (-0.002, -110.003),
        }
    )
    name: str = "Synthetic RC-10 152 mm"

    def delta_r_um(self, r_mm) -> np.ndarray:
        k0, k1, k2, k3 = self.distortion_k
        r = np.asarray(r_mm, float)
        return k0 + k1 * r + k2 * r**3 + k3 * r**5

    def distortion_table(self) -> list[tuple[float, float]]:
        """The calibration report's table: (r mm, Δr µm) every 10 mm to 160 mm, rounded to 0.1 µm."""
        return [(float(r), round(float(self.delta_r_um(r)), 1)) for r in range(10, 161, 10)]

    def distort(self, xi, eta):
        """Ideal → observed: p' = p + Δr(|p − s|)·(p − s)/|p − s| (method.md §3)."""
        sx, sy = self.symmetry_point_mm
        dx = np.asarray(xi, float) - sx
        dy = np.asarray(eta, float) - sy
        r = np.hypot(dx, dy)
        with np.errstate(invalid="ignore", divide="ignore"):
            f = np.where(r > 0, self.delta_r_um(r) * 1e-3 / r, 0.0)
        return xi + f * dx, eta + f * dy

    def undistort(self, xi, eta):
        """Observed → ideal by fixed-point iteration (converges to < 1e-12 mm)."""
        xi = np.asarray(xi, float)
        eta = np.asarray(eta, float)
        x, y = xi.copy(), eta.copy()
        for _ in range(8):
            dx, dy = self.distort(x, y)
            x, y = x - (dx - xi), y - (dy - eta)
        return x, y

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "focal_mm": self.focal_mm,
            "principal_point_mm": list(self.principal_point_mm),
            "symmetry_point_mm": list(self.symmetry_point_mm),
            "fiducials_mm": {k: list(v) for k, v in self.fiducials_mm.items()},
            "distortion_table": {
                "sign": "measured_minus_ideal_positive_outward",
                "r_mm": [r for r, _ in self.distortion_table()],
                "delta_r_um": [d for _, d in self.distortion_table()],
            },
        }


@dataclass
class ScanGeometry:
    """The scanner's affine pixel ↔ film mapping: pixel = A·(ξ, η) + t (A in px/mm)."""

    matrix_px_per_mm: np.ndarray
    offset_px: np.ndarray

    @classmethod
    def rotated(cls, pixel_size_um: float, size_px: int, rotation_deg: float = 90.0, seed: int = 3):
        """A scan rotated by `rotation_deg` (plus a 0.03° misalignment), slightly anisotropic pixels."""
        rng = np.random.default_rng(seed)
        a = np.radians(rotation_deg + 0.03)
        rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        flip = np.array([[1.0, 0.0], [0.0, -1.0]])  # η up → row down
        px = np.array([1000.0 / (pixel_size_um * 1.0002), 1000.0 / (pixel_size_um * 0.9997)])
        m = np.diag(px) @ flip @ rot
        t = np.array([size_px / 2 + rng.uniform(-5, 5), size_px / 2 + rng.uniform(-5, 5)])
        return cls(m, t)

    def image_to_pixel(self, xi, eta):
        m, t = self.matrix_px_per_mm, self.offset_px
        xi = np.asarray(xi, float)
        eta = np.asarray(eta, float)
        return m[0, 0] * xi + m[0, 1] * eta + t[0], m[1, 0] * xi + m[1, 1] * eta + t[1]

    def pixel_to_image(self, col, row):
        inv = np.linalg.inv(self.matrix_px_per_mm)
        c = np.asarray(col, float) - self.offset_px[0]
        r = np.asarray(row, float) - self.offset_px[1]
        return inv[0, 0] * c + inv[0, 1] * r, inv[1, 0] * c + inv[1, 1] * r


# ------------------------------------------------------------------------- scene
@dataclass
class ScenePoint:
    id: str
    col: float  # measured (noisy) pixel for GCPs; true pixel for check points
    row: float
    x: float
    y: float
    z: float
    check: bool = False
    true_col: float = 0.0
    true_row: float = 0.0


@dataclass
class SyntheticScene:
    """Everything known about the synthetic photo; truth and 'measurements'."""

    camera: SceneCamera
    scan: ScanGeometry
    exterior: ExteriorOrientation
    width: int
    height: int
    pixel_size_um: float
    photo_scale: float
    crs: str
    dem: np.ndarray
    dem_geotransform: tuple
    texture: GroundTexture
    gcps: list = field(default_factory=list)
    check_points: list = field(default_factory=list)
    fiducials_px: dict = field(default_factory=dict)  # measured (noisy)
    fiducials_true_px: dict = field(default_factory=dict)
    noise_px: float = 0.4
    fiducial_noise_px: float = 0.3
    format_half_mm: float = 114.0

    @property
    def gsd_m(self) -> float:
        """Nominal ground sample distance: scan pixel × photo scale (m)."""
        return self.pixel_size_um * 1e-6 * self.photo_scale

    def dem_height(self, x, y) -> np.ndarray:
        return bilinear(self.dem, self.dem_geotransform, x, y)

    def ground_to_pixel(self, x, y, z):
        """Truth: ground (m) → ideal image → distorted → scan pixel (GDAL convention)."""
        c = self.camera
        xi, eta = ground_to_image(self.exterior, c.focal_mm, c.principal_point_mm, x, y, z)
        xi, eta = c.distort(xi, eta)
        return self.scan.image_to_pixel(xi, eta)

    def pixel_to_ground(self, col, row, max_iter: int = 60):
        """Truth: scan pixel → ray → intersection with the DEM surface → (x, y, z)."""
        c = self.camera
        xi, eta = self.scan.pixel_to_image(col, row)
        xi, eta = c.undistort(xi, eta)
        shape = np.broadcast(xi, eta).shape
        xi, eta = np.broadcast_to(xi, shape).ravel(), np.broadcast_to(eta, shape).ravel()
        z = np.full(xi.shape, float(np.mean(self.dem)))
        x = np.empty_like(z)
        y = np.empty_like(z)
        todo = np.arange(z.size)
        for _ in range(max_iter):
            xx, yy = image_to_ground(
                self.exterior, c.focal_mm, c.principal_point_mm, xi[todo], eta[todo], z[todo]
            )
            zn = self.dem_height(xx, yy)
            # damped fixed point: the terrain slope × tan(off-nadir) stays < 1 here
            step = zn - z[todo]
            x[todo], y[todo] = xx, yy
            z[todo] = z[todo] + 0.8 * step
            keep = np.abs(step) > 1e-4
            if not keep.any():
                break
            todo = todo[keep]
        xx, yy = image_to_ground(self.exterior, c.focal_mm, c.principal_point_mm, xi, eta, z)
        return xx.reshape(shape), yy.reshape(shape), z.reshape(shape)

    def render_scan(self, seed: int = 11, block_rows: int = 256) -> np.ndarray:
        """The raw 8-bit scan: ground texture inside the image format, dark film border, fiducial marks."""
        rng = np.random.default_rng(seed)
        out = np.empty((self.height, self.width), np.uint8)
        cols = np.arange(self.width) + 0.5
        for r0 in range(0, self.height, block_rows):
            rows = np.arange(r0, min(r0 + block_rows, self.height)) + 0.5
            cc, rr = np.meshgrid(cols, rows)
            xi, eta = self.scan.pixel_to_image(cc, rr)
            inside = (np.abs(xi) < self.format_half_mm) & (np.abs(eta) < self.format_half_mm)
            val = np.full(cc.shape, 18.0)
            if inside.any():
                x, y, _ = self.pixel_to_ground(cc[inside], rr[inside])
                val[inside] = 25.0 + 205.0 * self.texture(x, y)
            val += rng.normal(0.0, 1.5, val.shape)
            out[r0 : r0 + rows.size] = np.clip(np.round(val), 0, 255).astype(np.uint8)
        self._draw_fiducials(out)
        return out

    def _draw_fiducials(self, img: np.ndarray) -> None:
        """Bright dot-and-cross marks (1 mm arms) centred on the true fiducial pixels."""
        px_per_mm = np.sqrt(abs(np.linalg.det(self.scan.matrix_px_per_mm)))
        half = int(np.ceil(2.5 * px_per_mm))
        for c, r in self.fiducials_true_px.values():
            c0, r0 = int(c), int(r)
            j, i = np.mgrid[r0 - half : r0 + half + 1, c0 - half : c0 + half + 1]
            ok = (j >= 0) & (i >= 0) & (j < img.shape[0]) & (i < img.shape[1])
            dx = i + 0.5 - c
            dy = j + 0.5 - r
            w = 0.08 * px_per_mm + 0.6
            arm = 1.0 * px_per_mm
            cross = np.maximum(
                np.exp(-0.5 * (dx / w) ** 2) * (np.abs(dy) < arm),
                np.exp(-0.5 * (dy / w) ** 2) * (np.abs(dx) < arm),
            )
            dot = np.exp(-0.5 * (dx**2 + dy**2) / (0.15 * px_per_mm + 0.8) ** 2)
            val = 10.0 + 235.0 * np.maximum(cross, dot)
            img[j[ok], i[ok]] = np.clip(val[ok], 0, 255).astype(np.uint8)

    def footprint(self, z=None) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of the image format on the terrain (m)."""
        h = self.format_half_mm
        s = np.linspace(-h, h, 21)
        xi = np.concatenate([s, s, np.full(21, -h), np.full(21, h)])
        eta = np.concatenate([np.full(21, -h), np.full(21, h), s, s])
        col, row = self.scan.image_to_pixel(*self.camera.distort(xi, eta))
        x, y, _ = self.pixel_to_ground(col, row)
        return float(x.min()), float(y.min()), float(x.max()), float(y.max())

    def render_truth_ortho(self, gsd_m: float | None = None):
        """The truth orthophoto texture over the footprint: (uint8 array, geotransform)."""
        g = gsd_m or self.gsd_m
        x0, y0, x1, y1 = self.footprint()
        x0, y1 = np.floor(x0 / g) * g, np.ceil(y1 / g) * g
        nx, ny = int(np.ceil((x1 - x0) / g)), int(np.ceil((y1 - y0) / g))
        gt = (x0, g, 0.0, y1, 0.0, -g)
        out = np.empty((ny, nx), np.uint8)
        xs = x0 + (np.arange(nx) + 0.5) * g
        for r0 in range(0, ny, 512):
            ys = y1 - (np.arange(r0, min(r0 + 512, ny)) + 0.5) * g
            xx, yy = np.meshgrid(xs, ys)
            out[r0 : r0 + ys.size] = np.round(25.0 + 205.0 * self.texture(xx, yy)).astype(np.uint8)
        return out, gt

    def interior_truth(self) -> dict:
        return {
            "matrix_px_per_mm": self.scan.matrix_px_per_mm.tolist(),
            "offset_px": self.scan.offset_px.tolist(),
        }


def build_scene(
    pixel_size_um: float = 100.0,
    photo_scale: float = 10000.0,
    n_gcps: int = 12,
    n_checks: int = 20,
    noise_px: float = 0.4,
    fiducial_noise_px: float = 0.3,
    seed: int = 2026,
) -> SyntheticScene:
    """A 230 mm film scanned at `pixel_size_um` (100 µm → 2300 px), photo scale 1:`photo_scale`.

    GCPs are well-distributed terrain points "measured" with Gaussian pixel noise of
    `noise_px`; check points are separate terrain points never used in the adjustment;
    the fiducials are measured with `fiducial_noise_px`.
    """
    if pixel_size_um < 10 or pixel_size_um > 500:
        raise InputError(f"Scan pixel size {pixel_size_um} µm is outside 10–500 µm: choose e.g. 100 µm.")
    rng = np.random.default_rng(seed)
    size = int(round(230_000.0 / pixel_size_um))
    dem, gt, crs = load_dem()
    camera = SceneCamera()
    scan = ScanGeometry.rotated(pixel_size_um, size)
    xc = gt[0] + gt[1] * dem.shape[1] / 2 + 40.0
    yc = gt[3] + gt[5] * dem.shape[0] / 2 - 30.0
    zc = float(bilinear(dem, gt, xc, yc))
    mean_z = float(np.mean(dem))
    z0 = mean_z + camera.focal_mm * 1e-3 * photo_scale
    exterior = ExteriorOrientation(xc, yc, z0, np.radians(1.2), np.radians(-0.8), np.radians(87.0))
    del zc
    min_wl = max(6.0, 4.0 * pixel_size_um * 1e-6 * photo_scale)
    scene = SyntheticScene(
        camera=camera,
        scan=scan,
        exterior=exterior,
        width=size,
        height=size,
        pixel_size_um=pixel_size_um,
        photo_scale=photo_scale,
        crs=crs,
        dem=dem,
        dem_geotransform=gt,
        texture=GroundTexture(min_wavelength_m=min_wl),
        noise_px=noise_px,
        fiducial_noise_px=fiducial_noise_px,
    )
    for fid, (xi, eta) in camera.fiducials_mm.items():
        c, r = scan.image_to_pixel(xi, eta)
        scene.fiducials_true_px[fid] = (float(c), float(r))
        n = rng.normal(0.0, fiducial_noise_px, 2)
        scene.fiducials_px[fid] = (float(c + n[0]), float(r + n[1]))

    def grid_points(nx, ny, margin, prefix, check):
        h = 0.92 * scene.format_half_mm
        pts = []
        gx = np.linspace(-h * margin, h * margin, nx)
        gy = np.linspace(-h * margin, h * margin, ny)
        k = 1
        for yv in gy:
            for xv in gx:
                xi, eta = xv + rng.uniform(-6, 6), yv + rng.uniform(-6, 6)
                col, row = scan.image_to_pixel(*camera.distort(xi, eta))
                x, y, z = scene.pixel_to_ground(col, row)
                x, y = float(np.round(x, 2)), float(np.round(y, 2))
                z = float(np.round(scene.dem_height(x, y), 2))
                tc, tr = (float(v) for v in scene.ground_to_pixel(x, y, z))
                noise = rng.normal(0.0, noise_px, 2) if not check else np.zeros(2)
                pts.append(ScenePoint(f"{prefix}{k}", tc + noise[0], tr + noise[1], x, y, z, check, tc, tr))
                k += 1
        return pts

    nx = 4 if n_gcps >= 12 else 3
    ny = int(np.ceil(n_gcps / nx))
    scene.gcps = grid_points(nx, ny, 1.0, "G", False)[:n_gcps]
    cx = 5 if n_checks >= 20 else 4
    cy = int(np.ceil(n_checks / cx))
    scene.check_points = grid_points(cx, cy, 0.82, "C", True)[:n_checks]
    return scene


# ------------------------------------------------------------------------- files
def write_points_file(path: str, points, crs: str) -> None:
    """QGIS Georeferencer `.points`: mapX,mapY,sourceX,sourceY (sourceY = −row), `#CRS:` line."""
    from osgeo import osr

    srs = osr.SpatialReference()
    srs.SetFromUserInput(crs)
    with open(path, "w", encoding="utf-8") as f:
        f.write("#CRS: " + srs.ExportToWkt() + "\n")
        f.write("mapX,mapY,sourceX,sourceY,enable,dX,dY,residual\n")
        for p in points:
            f.write(f"{p.x:.3f},{p.y:.3f},{p.col:.3f},{-p.row:.3f},1,0,0,0\n")


def write_scene(scene: SyntheticScene, out_dir: str, truth_ortho: bool = True) -> dict:
    """Write the scene: raw scan (no georeference), DEM, truth ortho, camera, measurements, truth.

    Returns a dict of the paths written. The orientation project itself is written by
    `write_project` (it needs core.project).
    """
    os.makedirs(out_dir, exist_ok=True)
    paths = {
        "scan": os.path.join(out_dir, "scan.tif"),
        "dem": os.path.join(out_dir, "dem.tif"),
        "camera": os.path.join(out_dir, "camera.json"),
        "gcps_points": os.path.join(out_dir, "gcps.points"),
        "gcps_csv": os.path.join(out_dir, "gcps.csv"),
        "fiducials_csv": os.path.join(out_dir, "fiducials.csv"),
        "truth": os.path.join(out_dir, "scene_truth.json"),
    }
    write_geotiff(paths["scan"], scene.render_scan())
    write_geotiff(paths["dem"], scene.dem, scene.dem_geotransform, scene.crs)
    if truth_ortho:
        paths["truth_ortho"] = os.path.join(out_dir, "truth_ortho.tif")
        arr, gt = scene.render_truth_ortho()
        write_geotiff(paths["truth_ortho"], arr, gt, scene.crs)
    with open(paths["camera"], "w", encoding="utf-8") as f:
        json.dump(scene.camera.to_dict(), f, indent=2)
    write_points_file(paths["gcps_points"], scene.gcps, scene.crs)
    with open(paths["gcps_csv"], "w", encoding="utf-8") as f:
        f.write("id,col,row,x,y,z,check\n")
        for p in scene.gcps + scene.check_points:
            f.write(f"{p.id},{p.col:.3f},{p.row:.3f},{p.x:.3f},{p.y:.3f},{p.z:.3f},{int(p.check)}\n")
    with open(paths["fiducials_csv"], "w", encoding="utf-8") as f:
        f.write("id,col,row,xi_mm,eta_mm\n")
        for fid, (c, r) in scene.fiducials_px.items():
            xi, eta = scene.camera.fiducials_mm[fid]
            f.write(f"{fid},{c:.3f},{r:.3f},{xi:.3f},{eta:.3f}\n")
    truth = {
        "crs": scene.crs,
        "width": scene.width,
        "height": scene.height,
        "pixel_size_um": scene.pixel_size_um,
        "photo_scale": scene.photo_scale,
        "gsd_m": scene.gsd_m,
        "exterior": {
            "x0_m": scene.exterior.x0,
            "y0_m": scene.exterior.y0,
            "z0_m": scene.exterior.z0,
            "omega_deg": float(np.degrees(scene.exterior.omega)),
            "phi_deg": float(np.degrees(scene.exterior.phi)),
            "kappa_deg": float(np.degrees(scene.exterior.kappa)),
        },
        "interior": scene.interior_truth(),
        "check_points": [p.__dict__ for p in scene.check_points],
        "gcps": [p.__dict__ for p in scene.gcps],
        "texture_seed": scene.texture.seed,
        "texture_min_wavelength_m": scene.texture.min_wavelength_m,
    }
    with open(paths["truth"], "w", encoding="utf-8") as f:
        json.dump(truth, f, indent=2)
    return paths


# --------------------------------------------------------------- measurement
def measure_ortho_check_points(
    ortho_path: str, scene: SyntheticScene, points=None, half_window_px: int = 15
) -> dict:
    """Measure where the orthophoto shows each check point's ground feature.

    Least-squares matching of an ortho window against the analytic texture sampled
    at the window's pixel centres shifted by (dx, dy) with gain/offset: the ortho
    shows ground point P + d at map position P, so its planimetric error there is
    −d. Returns per-point errors (m), RMS (m) and RMS in units of the nominal GSD and
    of the ortho pixel. Points whose window touches nodata or does not converge are
    listed in `failed`.
    """
    from osgeo import gdal

    pts = scene.check_points if points is None else points
    ds = gdal.Open(ortho_path)
    if ds is None:
        raise InputError(f"Cannot open the orthophoto {ortho_path}.")
    gt = ds.GetGeoTransform()
    band = ds.GetRasterBand(1)
    nodata = band.GetNoDataValue()
    mask_band = band.GetMaskBand()
    res = abs(gt[1])
    h = half_window_px
    errors, failed = [], []
    for p in pts:
        ci = int(np.floor((p.x - gt[0]) / gt[1]))
        ri = int(np.floor((p.y - gt[3]) / gt[5]))
        if ci - h < 0 or ri - h < 0 or ci + h >= ds.RasterXSize or ri + h >= ds.RasterYSize:
            failed.append(p.id)
            continue
        win = band.ReadAsArray(ci - h, ri - h, 2 * h + 1, 2 * h + 1).astype(float)
        valid = mask_band.ReadAsArray(ci - h, ri - h, 2 * h + 1, 2 * h + 1) > 0
        if nodata is not None:
            valid &= win != nodata
        if not valid.all():
            failed.append(p.id)
            continue
        jj, ii = np.mgrid[ri - h : ri + h + 1, ci - h : ci + h + 1]
        xs = gt[0] + (ii + 0.5) * gt[1]
        ys = gt[3] + (jj + 0.5) * gt[5]
        obs = win.ravel()
        d = np.zeros(2)
        a, b = 205.0, 25.0
        ok = False
        eps = 0.05 * res
        for _ in range(30):
            x = xs.ravel() + d[0]
            y = ys.ravel() + d[1]
            t = scene.texture(x, y)
            tx = (scene.texture(x + eps, y) - scene.texture(x - eps, y)) / (2 * eps)
            ty = (scene.texture(x, y + eps) - scene.texture(x, y - eps)) / (2 * eps)
            jac = np.column_stack([a * tx, a * ty, t, np.ones_like(t)])
            r = obs - (a * t + b)
            delta, *_ = np.linalg.lstsq(jac, r, rcond=None)
            d += delta[:2]
            a += delta[2]
            b += delta[3]
            if np.hypot(*delta[:2]) < 1e-5 * res:
                ok = True
                break
        if not ok or np.hypot(*d) > 5 * res:
            failed.append(p.id)
            continue
        errors.append((p.id, -d[0], -d[1]))
    if not errors:
        raise InputError(f"No check point could be measured on {ortho_path}: does it cover the scene?")
    e = np.array([[ex, ey] for _, ex, ey in errors])
    rms_m = float(np.sqrt(np.mean(np.sum(e**2, axis=1))))
    return {
        "points": [{"id": i, "dx_m": float(ex), "dy_m": float(ey)} for i, ex, ey in errors],
        "failed": failed,
        "count": len(errors),
        "rms_m": rms_m,
        "rms_x_m": float(np.sqrt(np.mean(e[:, 0] ** 2))),
        "rms_y_m": float(np.sqrt(np.mean(e[:, 1] ** 2))),
        "max_m": float(np.max(np.hypot(e[:, 0], e[:, 1]))),
        "gsd_m": scene.gsd_m,
        "ortho_pixel_m": res,
        "rms_gsd": rms_m / scene.gsd_m,
        "rms_px": rms_m / res,
    }


def scene_project(scene: SyntheticScene, scan_path: str, dem_path: str | None = None):
    """The orientation project (core.project.Project) a user would have built for this scan.

    Camera from the calibration report (distortion *table*, not the coefficients),
    fiducials and GCPs as measured (noisy), check points flagged `check`.
    """
    from core.project import document as pj

    cam = scene.camera
    table = cam.distortion_table()
    camera = pj.CameraCalibration(
        focal_mm=cam.focal_mm,
        principal_point_mm=tuple(cam.principal_point_mm),
        symmetry_point_mm=tuple(cam.symmetry_point_mm),
        fiducials_mm={k: tuple(v) for k, v in cam.fiducials_mm.items()},
        distortion=pj.DistortionTable(r_mm=[r for r, _ in table], delta_r_um=[d for _, d in table], sign=1),
        name=cam.name,
    )
    fiducials = [pj.FiducialMeasurement(fid, c, r) for fid, (c, r) in scene.fiducials_px.items()]
    gcps = [
        pj.ControlPoint(p.id, p.col, p.row, p.x, p.y, p.z, check=p.check, z_source="gcp file")
        for p in scene.gcps + scene.check_points
    ]
    settings = pj.Settings(dem=os.path.abspath(dem_path) if dem_path else None)
    return pj.Project(
        image=pj.ImageInfo(os.path.abspath(scan_path), scene.width, scene.height),
        camera=camera,
        object_crs=scene.crs,
        fiducials=fiducials,
        gcps=gcps,
        settings=settings,
    )


def write_project(scene: SyntheticScene, paths: dict, project_path: str | None = None) -> str:
    """Save the scene's orientation project beside the scan; returns its path."""
    from core.project import document as pj

    path = project_path or pj.default_project_path(paths["scan"])
    pj.save(scene_project(scene, paths["scan"], paths.get("dem")), path)
    paths["project"] = path
    return path
