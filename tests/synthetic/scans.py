"""Synthetic scans of aerial film with fiducial marks, for the fiducial tests and benches.

Rendered from first principles, independent of ``core.frame.fiducials``: each mark is a union
of bars, disks and rings whose pixel values are the *area* covered, by 8 × 8 supersampling of
the exact shapes at full resolution (4 × 4 on overviews), so the true sub-pixel centres are
known exactly (``scan.truth``). Around them: the photo's content (a smooth random landscape
inside the image area), the dark film border, uneven illumination (a linear and a radial
ramp), dust (dark and bright specks), scratches (thin lines), a Gaussian blur and film grain.
The film lies on the scanner in any of the 8 turns/mirrorings, with a small extra rotation,
slightly different pixel sizes along the two axes and an offset.

``SyntheticScan`` is a mark-search source (``core.frame.fiducials.source``): ``read()``
renders any window at any overview factor on demand, so a 17 000 × 17 000 scan costs only
the windows read. ``write_geotiff()`` writes it as a tiled GeoTIFF with overviews.

Damage (the marks a detector must flag, never guess): ``damage`` maps a mark id to
"scratched" (a broad scratch across the centre), "dark" (contrast 3 % of normal),
"dust" (a big speck on the mark) or "cut_off" (the scan's edge crosses the mark).
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from . import scan_matrix, standard_fiducials_mm

# mark shapes: kind → parameters (mm): cross (span, width), dot (diameter),
# circle_dot (outer diameter, ring width, dot diameter), ring_cross (outer diameter, width)
CAMERAS = {
    "wild_rc": {  # Wild RC-10-like: 8 crosses, symmetric layout
        "marks": {k: ("cross", 1.0, 0.08, 0.0) for k in "12345678"},
    },
    "zeiss_rmk": {  # Zeiss RMK-like: dots in the corners, circle-dots on the sides
        "marks": {
            **{k: ("dot", 0.3, 0.0, 0.0) for k in "1234"},
            **{k: ("circle_dot", 1.0, 0.08, 0.2) for k in "5678"},
        },
    },
    "rc_asym": {  # RC-20-like: ring-crosses in the corners (mark 1 a dot), crosses on the sides
        # (mark 5 a circle-dot): no turn or mirroring maps the kinds onto themselves
        "marks": {
            **{k: ("ring_cross", 1.2, 0.06, 0.0) for k in "234"},
            "1": ("dot", 0.3, 0.0, 0.0),
            **{k: ("cross", 1.0, 0.08, 0.0) for k in "678"},
            "5": ("circle_dot", 1.0, 0.08, 0.2),
        },
    },
}
IMAGE_HALF_MM = 107.5  # the exposed image area: |ξ|, |η| ≤ 107.5 mm, corners cut at |ξ| + |η| ≤ 200
FILM_HALF_MM = 120.0


def camera_marks(name: str) -> dict:
    """{id: (kind, size_mm, line_mm, dot_mm)} of a camera of ``CAMERAS``."""
    return dict(CAMERAS[name]["marks"])


def mark_spec_dict(shape) -> dict:
    """The camera library's ``fiducial_mark`` object for a shape tuple of ``CAMERAS``."""
    kind, size, line, dot = shape
    return {"kind": kind, "size_mm": size, "line_mm": line, "dot_mm": dot, "polarity": "bright"}


def _inside_shape(shape, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Membership of points (u, v) mm relative to the mark's centre (exact shapes)."""
    kind, size, line, dot = shape
    half, w2 = size / 2, line / 2
    r = np.hypot(u, v)
    if kind == "dot":
        return r <= half
    ring = (r <= half) & (r >= half - line)
    if kind == "circle_dot":
        return ring | (r <= dot / 2)
    inner = half if kind == "cross" else half - 2.5 * w2
    cross = ((np.abs(u) <= inner) & (np.abs(v) <= w2)) | ((np.abs(v) <= inner) & (np.abs(u) <= w2))
    return cross if kind == "cross" else cross | ring


@dataclass
class SyntheticScan:
    """A scan: `h` (3×3, (ξ, η, 1) = h·(col, row, 1)), marks with true pixel centres."""

    width: int
    height: int
    h: np.ndarray
    layout_mm: dict
    marks: dict  # id → shape tuple
    seed: int
    blur_px: float = 0.8
    grain: float = 4.0
    illumination: tuple = (0.1, -0.08, 0.15)
    mark_level: float = 205.0
    border_level: float = 28.0
    damage: dict = field(default_factory=dict)
    dust: list = field(default_factory=list)  # (ξ, η, radius_mm, value)
    scratches: list = field(default_factory=list)  # (ξ0, η0, angle_rad, width_mm, value)
    rotation_quarter: int = 0
    mirrored: bool = False
    truth: dict = field(default_factory=dict)  # id → (col, row), full-resolution pixels

    def __post_init__(self) -> None:
        inv = np.linalg.inv(self.h)
        for k, (xi, eta) in self.layout_mm.items():
            c, r, w = inv @ np.array([xi, eta, 1.0])
            self.truth[k] = (c / w, r / w)
        rng = np.random.default_rng(self.seed + 7)
        self._texture = ndimage.gaussian_filter(rng.normal(0, 1, (260, 260)), 2.0)
        self._texture *= 45 / self._texture.std()

    @property
    def pixel_size_um(self) -> float:
        return 1000.0 * math.sqrt(abs(np.linalg.det(self.h[:2, :2])))

    def overview_factors(self) -> list[float]:
        f, out = 1, []
        while max(self.width, self.height) / f >= 256:
            out.append(float(f))
            f *= 2
        return out

    # --- rendering -----------------------------------------------------------------
    def _mm(self, col, row):
        h = self.h
        return h[0, 0] * col + h[0, 1] * row + h[0, 2], h[1, 0] * col + h[1, 1] * row + h[1, 2]

    def _background(self, xi, eta, px_mm):
        inside = (
            (np.abs(xi) <= IMAGE_HALF_MM) & (np.abs(eta) <= IMAGE_HALF_MM) & (np.abs(xi) + np.abs(eta) <= 200)
        )
        tex = ndimage.map_coordinates(
            self._texture, [(eta + 130) / 1.0, (xi + 130) / 1.0], order=1, mode="nearest"
        )
        img = np.where(inside, 120 + tex, self.border_level)
        for x0, y0, rad, val in self.dust:
            near = np.nonzero((np.abs(xi - x0) <= rad + 2 * px_mm) & (np.abs(eta - y0) <= rad + 2 * px_mm))
            if len(near[0]):
                d = np.hypot(xi[near] - x0, eta[near] - y0) - rad
                cover = np.clip(0.5 - d / px_mm, 0, 1)
                img[near] = img[near] + cover * (val - img[near])
        for x0, y0, ang, wid, val in self.scratches:
            d = np.abs(-(xi - x0) * math.sin(ang) + (eta - y0) * math.cos(ang)) - wid / 2
            cover = np.clip(0.5 - d / px_mm, 0, 1)
            img = img + cover * 0.8 * (val - img)
        return img

    def _illum(self, xi, eta):
        a, b, c = self.illumination
        return 1 + a * xi / 115 + b * eta / 115 + c * (np.hypot(xi, eta) / 160) ** 2

    def render(self, col0: int, row0: int, w: int, h: int, factor: float = 1.0) -> np.ndarray:
        """The region (pixels of the `factor` grid) as float grey values, NaN off the scan."""
        pad = int(math.ceil(3 * self.blur_px / factor)) + 1 if self.blur_px / factor > 0.3 else 0
        cc = (np.arange(col0 - pad, col0 + w + pad) + 0.5) * factor
        rr = (np.arange(row0 - pad, row0 + h + pad) + 0.5) * factor
        C, R = np.meshgrid(cc, rr)
        xi, eta = self._mm(C, R)
        px_mm = self.pixel_size_um / 1000.0 * factor
        img = self._background(xi, eta, px_mm)
        ss = 8 if factor <= 2 else 4
        for k, shape in self.marks.items():
            self._paint_mark(img, k, shape, cc, rr, factor, ss)
        img = img * self._illum(xi, eta)
        if pad:
            img = ndimage.gaussian_filter(img, self.blur_px / factor)[pad:-pad, pad:-pad]
            C, R = C[pad:-pad, pad:-pad], R[pad:-pad, pad:-pad]
        key = zlib.crc32(np.array([self.seed, col0, row0, w, h, int(factor * 16)], np.int64).tobytes())
        noise = np.random.default_rng(key).normal(0, self.grain / factor, img.shape)
        img = np.clip(img + noise, 0, 255)
        img[(C >= self.width) | (R >= self.height) | (C < 0) | (R < 0)] = np.nan
        return img

    def _paint_mark(self, img, k, shape, cc, rr, factor, ss) -> None:
        c, r = self.truth[k]
        reach = (shape[1] * 0.75) * 1000 / self.pixel_size_um  # full-resolution px
        j = np.nonzero(np.abs(cc - c) <= reach + factor)[0]
        i = np.nonzero(np.abs(rr - r) <= reach + factor)[0]
        if not len(i) or not len(j):
            return
        sub = (np.arange(ss) + 0.5) / ss - 0.5
        sc = (cc[j][:, None] + sub[None, :] * factor).ravel()
        sr = (rr[i][:, None] + sub[None, :] * factor).ravel()
        SC, SR = np.meshgrid(sc, sr)
        xi, eta = self._mm(SC, SR)
        x0, y0 = self.layout_mm[k]
        inside = _inside_shape(shape, xi - x0, eta - y0).astype(float)
        cover = inside.reshape(len(i), ss, len(j), ss).mean(axis=(1, 3))
        level = self.mark_level * (0.03 if self.damage.get(k) == "dark" else 1.0)
        block = img[i[0] : i[-1] + 1, j[0] : j[-1] + 1]
        top = self.border_level + level * (1 - self.border_level / 255)
        img[i[0] : i[-1] + 1, j[0] : j[-1] + 1] = block + cover * (top - block)
        if self.damage.get(k) in ("scratched", "dust"):  # the damage lies over the mark
            xi_b, eta_b = self._mm(*np.meshgrid(cc[j], rr[i]))
            px_mm = self.pixel_size_um / 1000.0 * factor
            if self.damage[k] == "scratched":
                ang = (self.seed % 7) * 0.4 + 0.3
                d = np.abs(-(xi_b - x0) * math.sin(ang) + (eta_b - y0 - 0.12) * math.cos(ang)) - 0.05
                cover2 = np.clip(0.5 - d / px_mm, 0, 1)
                val = 255.0
            else:
                d = np.hypot(xi_b - x0 - 0.15, eta_b - y0 + 0.1) - 0.22
                cover2 = np.clip(0.5 - d / px_mm, 0, 1)
                val = 0.0
            cur = img[i[0] : i[-1] + 1, j[0] : j[-1] + 1]
            img[i[0] : i[-1] + 1, j[0] : j[-1] + 1] = cur + cover2 * (val - cur)

    def read(self, col0: int, row0: int, w: int, h: int, factor: float = 1.0) -> np.ndarray:
        return self.render(col0, row0, w, h, factor).astype(np.float32)

    def write_geotiff(self, path: str, overviews: bool = True, strip: int = 512, coarse: int = 8) -> str:
        """A tiled, DEFLATE-compressed 8-bit GeoTIFF (no georeference), overviews by GDAL
        (AVERAGE). For speed the scene away from the marks is rendered at 1/`coarse` of the
        resolution (then film grain at full resolution); windows of 2.5 × the mark's size
        around every mark are rendered at full resolution (``coarse=1``: everything)."""
        from osgeo import gdal

        drv = gdal.GetDriverByName("GTiff")
        opts = ["TILED=YES", "BLOCKXSIZE=512", "BLOCKYSIZE=512", "COMPRESS=DEFLATE", "BIGTIFF=IF_SAFER"]
        ds = drv.Create(path, self.width, self.height, 1, gdal.GDT_Byte, opts)
        band = ds.GetRasterBand(1)
        boxes = []
        for k, shape in self.marks.items():
            c, r = self.truth[k]
            half = int(2.5 * shape[1] * 1000 / self.pixel_size_um) + 8
            c0, r0 = int(c) - half, int(r) - half
            boxes.append((c0, r0, self.render(c0, r0, 2 * half + 1, 2 * half + 1)))
        strip = strip // coarse * coarse
        rng = np.random.default_rng(self.seed + 11)
        for r0 in range(0, self.height, strip):
            h = min(strip, self.height - r0)
            if coarse == 1:
                img = self.render(0, r0, self.width, h)
            else:
                low = self.render(0, r0 // coarse, -(-self.width // coarse), -(-h // coarse), float(coarse))
                img = np.repeat(np.repeat(low, coarse, axis=0), coarse, axis=1)[:h, : self.width]
                img = img + rng.normal(0, self.grain, img.shape).astype(np.float32)
            for c0, b0, box in boxes:
                self._paste(img, r0, c0, b0, box)
            band.WriteArray(np.round(np.clip(np.nan_to_num(img), 0, 255)).astype(np.uint8), 0, r0)
        if overviews:
            levels = [int(f) for f in self.overview_factors()[1:]]
            ds.BuildOverviews("AVERAGE", levels)
        ds.FlushCache()
        ds = None
        return path

    @staticmethod
    def _paste(img: np.ndarray, r0: int, c0: int, b0: int, box: np.ndarray) -> None:
        """Copy `box` (top-left at full-resolution c0, b0) into the strip `img` starting at row r0."""
        top, bottom = max(b0, r0), min(b0 + box.shape[0], r0 + img.shape[0])
        left, right = max(c0, 0), min(c0 + box.shape[1], img.shape[1])
        if top >= bottom or left >= right:
            return
        part = box[top - b0 : bottom - b0, left - c0 : right - c0]
        dst = img[top - r0 : bottom - r0, left:right]
        dst[np.isfinite(part)] = part[np.isfinite(part)]


def random_scan(
    seed: int,
    camera: str | None = None,
    pixel_size_um: float | None = None,
    orientation: int | None = None,
    damage_rate: float = 0.04,
    size_px: int | None = None,
) -> SyntheticScan:
    """A random scan: camera of ``CAMERAS``, pixel size 12–25 µm, one of the 8 orientations
    (0–3: turned by 90° steps, 4–7: the same mirrored), ±0.4° extra rotation, ±0.1 %
    differential scale, offset ±2 mm, blur 0.4–1.3 px, grain 2–6 grey values, 12 specks of
    dust and 4 scratches on the film (some near marks), and each mark damaged with
    probability `damage_rate`."""
    rng = np.random.default_rng(seed)
    camera = camera or list(CAMERAS)[seed % len(CAMERAS)]
    pix = float(pixel_size_um or rng.uniform(12, 25))
    orientation = int(rng.integers(8) if orientation is None else orientation)
    size = int(size_px or round(240_000 / pix))
    rot = 90.0 * (orientation % 4) + rng.uniform(-0.4, 0.4)
    aniso = 1 + rng.uniform(-1e-3, 1e-3)
    centre = (size / 2 + rng.uniform(-2, 2) * 1000 / pix, size / 2 + rng.uniform(-2, 2) * 1000 / pix)
    h = scan_matrix(size, size, (pix * aniso, pix / aniso), rot, orientation >= 4, centre_px=centre)
    layout = standard_fiducials_mm("corner+side")
    marks = camera_marks(camera)
    damage = {}
    for k in layout:
        if rng.random() < damage_rate:
            damage[k] = str(rng.choice(["scratched", "dark", "dust"]))
    dust = [
        (rng.uniform(-118, 118), rng.uniform(-118, 118), rng.uniform(0.01, 0.08), rng.choice([0.0, 255.0]))
        for _ in range(12)
    ]
    for k in rng.choice(list(layout), 3, replace=False):  # specks near (not on) marks
        xi, eta = layout[k]
        a = rng.uniform(0, 2 * math.pi)
        dust.append((xi + 1.1 * math.cos(a), eta + 1.1 * math.sin(a), rng.uniform(0.02, 0.06), 0.0))
    scratches = [
        (
            rng.uniform(-110, 110),
            rng.uniform(-110, 110),
            rng.uniform(0, math.pi),
            rng.uniform(0.005, 0.02),
            rng.choice([0.0, 255.0]),
        )
        for _ in range(4)
    ]
    scan = SyntheticScan(
        size,
        size,
        h,
        layout,
        marks,
        seed,
        blur_px=float(rng.uniform(0.4, 1.3)),
        grain=float(rng.uniform(2, 6)),
        illumination=(
            float(rng.uniform(-0.15, 0.15)),
            float(rng.uniform(-0.15, 0.15)),
            float(rng.uniform(-0.2, 0.2)),
        ),
        mark_level=float(rng.uniform(150, 225)),
        border_level=float(rng.uniform(15, 45)),
        damage=damage,
        dust=dust,
        scratches=scratches,
        rotation_quarter=orientation % 4,
        mirrored=orientation >= 4,
    )
    if rng.random() < damage_rate * 2:  # the scan's edge crosses a mark
        _cut_at_side_mark(scan, rng)
    return scan


def shape_reach_px(scan: SyntheticScan, k: str) -> float:
    """Half the size of mark `k` in full-resolution pixels."""
    return scan.marks[k][1] / 2 * 1000 / scan.pixel_size_um


def _cut_at_side_mark(scan: SyntheticScan, rng: np.random.Generator) -> None:
    """Crop the scan so that its left or right edge runs just beside a side mark's centre;
    every mark the edge then touches is damaged "cut_off"."""
    size = scan.height
    side = sorted(scan.truth, key=lambda j: scan.truth[j][0])  # a side mark at the left or right
    k = side[0] if rng.random() < 0.5 else side[-1]
    c = scan.truth[k][0]
    keep = 0.2 * shape_reach_px(scan, k)
    if c > size / 2:
        scan.width = int(math.ceil(c + keep))
    else:  # the grid starts just left of the mark's centre
        shift = int(math.floor(c - keep))
        scan.h = scan.h @ np.array([[1, 0, shift], [0, 1, 0], [0, 0, 1.0]])
        scan.width -= shift
        scan.truth = {}
        scan.__post_init__()
    for j, (cj, rj) in scan.truth.items():
        if min(cj, scan.width - cj, rj, scan.height - rj) < shape_reach_px(scan, j):
            scan.damage[j] = "cut_off"
