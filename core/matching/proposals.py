"""Proposed GCPs: match the scan against a reference orthophoto through the current model.

Once a sensor model is known (≥ 3 GCPs, or an approximate orientation), ground points with
two-directional texture are chosen on the reference orthophoto, one per cell of a
`grid` × `grid` lattice over the scan's footprint (Shi–Tomasi strength: corners and blobs,
stable across decades, never a straight road alone). For each, the scan is orthorectified
through the model onto the reference's grid around the point (heights from the DEM,
bilinear), the reference patch is correlated with it (NCC, invariant to gain and offset) over
± `search_px`, and the peak is refined to sub-pixel by re-rendering the scan patch at the
estimated shift until the parabola's correction is < 0.01 px (which removes the pixel-locking
bias of a single parabola fit). A match is kept when its correlation ≥ `min_score`, it beats
the best competing peak by `min_margin`, and it agrees with one smooth model-error field
with the other matches (core/matching/consistency.py, RANSAC). Nothing enters an adjustment
here: the result lists proposals for the user to accept or reject.

Conventions: ground x, y in the reference orthophoto's CRS while matching (a projected CRS,
metres), returned in `ground_crs`; z = the DEM's height (its datum, as a GCP's Z sampled from
the DEM); model heights = z, plus the geoid undulation when `geoid` is given (ellipsoidal
mode). Pixels are GDAL (corner origin). Template shifts (dx, dy) are in matching-grid pixels,
x east, y down (south).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pyproj

from .. import OrientationError
from ..errors import InputError
from ..geodesy import crs_from_user
from .consistency import consistent_matches
from .correlate import corner_strength, ncc_surface, second_peak, subpixel_peak
from .rasters import GeoRaster, GridSampler, ScanReader

__all__ = ["MatchOptions", "ProposedGcp", "MatchResult", "MatchCancelledError", "propose_gcps"]


class MatchCancelledError(OrientationError):
    """The user cancelled "Find more GCPs"; nothing was proposed."""


@dataclass
class MatchOptions:
    """grid: cells per side (≤ grid² candidates); template_half_px: template (2h+1)² matching px;
    search_px: ± search radius (matching px; cover the model's error); min_score: NCC;
    min_margin: NCC peak − best competitor; consistency_tol_px: scan px; gsd_m: matching GSD
    (default: the coarser of the scan's GSD and the reference's pixel); min_separation_px: from
    existing GCPs (scan px; default: the template's size on the scan); edge_margin_px: from the
    scan's edges (default: 2 % of its size)."""

    grid: int = 10
    template_half_px: int = 12
    search_px: int = 10
    min_score: float = 0.6
    min_margin: float = 0.05
    consistency_tol_px: float = 1.0
    gsd_m: float | None = None
    min_separation_px: float | None = None
    edge_margin_px: float | None = None
    max_refinements: int = 6
    min_strength_fraction: float = 0.1  # of the candidates' median corner strength
    coarse_factor: float = 4.0  # a first pass at this × the GSD corrects a rough model (1: none)
    min_coarse_matches: int = 10  # consistent coarse matches needed to apply its correction


@dataclass
class ProposedGcp:
    """A matched point: scan (col, row) px ↔ ground (x, y) in `ground_crs`, z m (DEM).
    score: NCC; margin: over the best competing peak; residual_px: from the consensus field;
    model_shift_px: how far the current model put it; strength: Shi–Tomasi; reason: why it
    was rejected ('' for a proposal)."""

    id: str
    col: float
    row: float
    x: float
    y: float
    z: float
    score: float = float("nan")
    margin: float = float("nan")
    residual_px: float = float("nan")
    model_shift_px: float = float("nan")
    strength: float = float("nan")
    reason: str = ""

    def to_dict(self) -> dict:
        return {
            k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in self.__dict__.items()
        }


@dataclass
class MatchResult:
    proposals: list[ProposedGcp] = field(default_factory=list)
    rejected: list[ProposedGcp] = field(default_factory=list)
    counts: dict = field(default_factory=dict)  # features, matched, consistent, rejected by reason
    gsd_m: float = float("nan")  # matching grid
    scan_gsd_m: float = float("nan")
    reference_pixel_m: float = float("nan")
    consistency_rms_px: float = float("nan")
    coarse: dict = field(
        default_factory=dict
    )  # the coarse pass: gsd_m, matched, consistent, applied, median_shift_px

    def summary(self) -> str:
        """One line with units: what was tried, what passed, why the others did not."""
        c = self.counts
        why = ", ".join(f"{n} {r}" for r, n in sorted(c.get("rejected", {}).items(), key=lambda t: -t[1]))
        text = (
            f"{c.get('features', 0)} candidate points, {c.get('matched', 0)} matched, "
            f"{len(self.proposals)} consistent with the model"
        )
        if self.proposals and math.isfinite(self.consistency_rms_px):
            text += f" (RMS {self.consistency_rms_px:.2f} px)"
        text += (
            f"; matching at {self.gsd_m:.2f} m GSD (scan {self.scan_gsd_m:.2f} m, "
            f"reference {self.reference_pixel_m:.2f} m)"
        )
        k = self.coarse
        if k.get("applied"):
            text += (
                f"; a coarse pass at {k['gsd_m']:.1f} m corrected the model by "
                f"{k['median_shift_px']:.1f} px (median of {k['consistent']} matches)"
            )
        return text + (f"; rejected: {why}" if why else "")


class _Geometry:
    """Reference CRS ground (x, y) → DEM z → the model's scan pixel, and back.

    Its own pyproj transformers (made in the calling thread: the matcher may run in a worker)."""

    def __init__(self, sensor, ref_crs, dem: GeoRaster, geodetic_crs, geoid):
        self.sensor, self.geoid = sensor, geoid
        mk = lambda a, b: pyproj.Transformer.from_crs(a, b, always_xy=True)  # noqa: E731
        ref, geo, demc = crs_from_user(ref_crs), crs_from_user(geodetic_crs), crs_from_user(dem.crs)
        if not ref.is_projected:
            raise InputError(
                "The reference orthophoto's CRS is not projected: reproject it to a projected CRS "
                "(metres), e.g. the project's object CRS."
            )
        self.to_geo, self.from_geo, self.to_dem = mk(ref, geo), mk(geo, ref), mk(ref, demc)
        self.dem = dem
        self.dem_sampler: GridSampler | None = None
        self.scan_gsd = 1.0  # m per scan pixel (set once known): the sampling step of _render

    def load_dem(self, bounds) -> None:
        x0, y0, x1, y1 = bounds
        xs, ys = np.linspace(x0, x1, 21), np.linspace(y0, y1, 21)
        gx, gy = np.meshgrid(xs, ys)
        dx, dy = self.to_dem.transform(gx.ravel(), gy.ravel())
        px, py = self.dem.pixel
        win = self.dem.window(dx.min() - 2 * px, dy.min() - 2 * py, dx.max() + 2 * px, dy.max() + 2 * py)
        if win is None:
            raise InputError(
                f"The DEM {self.dem.path} does not cover the scan's footprint: choose a DEM that does."
            )
        self.dem_sampler = GridSampler(*win)

    def height(self, x, y) -> np.ndarray:
        dx, dy = self.to_dem.transform(np.asarray(x, float), np.asarray(y, float))
        return self.dem_sampler(dx, dy)

    def to_pixel(self, x, y, z=None, original: bool = False):
        """(col, row, z) of ground (x, y) at the DEM height (or `z`); NaN off the DEM. original:
        through the caller's model, without the coarse pass's correction."""
        x, y = np.asarray(x, float), np.asarray(y, float)
        z = self.height(x, y) if z is None else np.asarray(z, float)
        lon, lat = self.to_geo.transform(x, y)
        h = z if self.geoid is None else self.geoid.orthometric_to_ellipsoidal(lon, lat, z)
        sensor = getattr(self.sensor, "base", self.sensor) if original else self.sensor
        col, row = sensor.ground_to_pixel(lon, lat, h)
        return np.asarray(col, float), np.asarray(row, float), z

    def to_ground(self, col, row, h):
        lon, lat = self.sensor.pixel_to_ground(col, row, h)
        return self.from_geo.transform(np.asarray(lon, float), np.asarray(lat, float))


def _footprint(geom: _Geometry, heights: tuple[float, float]) -> tuple[float, float, float, float]:
    """Bounding box (reference CRS) of the scan's edges on the lowest and highest terrain."""
    w, hgt = geom.sensor.width, geom.sensor.height
    s = np.linspace(0, 1, 17)
    col = np.concatenate([s * w, s * w, np.zeros(17), np.full(17, w)])
    row = np.concatenate([np.zeros(17), np.full(17, hgt), s * hgt, s * hgt])
    xs, ys = [], []
    for h in heights:
        x, y = geom.to_ground(col, row, np.full(col.shape, h))
        xs.append(x)
        ys.append(y)
    x, y = np.concatenate(xs), np.concatenate(ys)
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() < 8:
        raise InputError(
            "The current model does not place the scan on the ground: check the orientation first."
        )
    return float(x[ok].min()), float(y[ok].min()), float(x[ok].max()), float(y[ok].max())


def _scan_gsd(geom: _Geometry, h: float) -> float:
    """Geometric mean of the ground size (m) of one scan pixel along col and row, at the centre."""
    c, r = geom.sensor.width / 2, geom.sensor.height / 2
    x, y = geom.to_ground(np.array([c, c + 1, c]), np.array([r, r, r + 1]), np.full(3, h))
    d1, d2 = math.hypot(x[1] - x[0], y[1] - y[0]), math.hypot(x[2] - x[0], y[2] - y[0])
    if not (d1 > 0 and d2 > 0):
        raise InputError(
            "The current model gives no ground pixel size at the scan's centre: check the orientation."
        )
    return math.sqrt(d1 * d2)


@dataclass
class _Feature:
    x: float
    y: float
    template: np.ndarray
    strength: float


def _cell_features(ref: GeoRaster, bounds, opt: MatchOptions, gsd: float, progress, span) -> list[_Feature]:
    """The strongest two-directional feature of each grid cell (with its template), or none."""
    from scipy import ndimage

    x0, y0, x1, y1 = bounds
    h = opt.template_half_px
    n = opt.grid
    out = []
    for j in range(n):
        for i in range(n):
            _tick(progress, span[0] + (span[1] - span[0]) * (j * n + i) / n**2, "Choosing feature points")
            cx0, cx1 = x0 + (x1 - x0) * i / n, x0 + (x1 - x0) * (i + 1) / n
            cy0, cy1 = y0 + (y1 - y0) * j / n, y0 + (y1 - y0) * (j + 1) / n
            m = (h + 2) * gsd
            win = ref.window(cx0 - m, cy0 - m, cx1 + m, cy1 + m, cell=gsd)
            if win is None:
                continue
            arr, gt = win
            if min(arr.shape) < 2 * h + 3:
                continue
            nan = ~np.isfinite(arr)
            filled = np.where(nan, np.nanmean(arr) if (~nan).any() else 0.0, arr)
            strength = corner_strength(filled, h / 2, scale=1.0)  # DN²/px²: comparable between cells
            bad = ndimage.binary_dilation(nan, iterations=h + 1) if nan.any() else nan
            strength[bad] = -np.inf
            xs = gt[0] + (np.arange(arr.shape[1]) + 0.5) * gt[1]
            ys = gt[3] + (np.arange(arr.shape[0]) + 0.5) * gt[5]
            inside = np.outer((ys >= cy0) & (ys < cy1), (xs >= cx0) & (xs < cx1))
            inside[: h + 1], inside[-h - 1 :], inside[:, : h + 1], inside[:, -h - 1 :] = (False,) * 4
            strength[~inside] = -np.inf  # the cell's own points, each with a whole template
            k, l = np.unravel_index(np.argmax(strength), strength.shape)
            if not np.isfinite(strength[k, l]):
                continue
            x, y = float(xs[l]), float(ys[k])
            out.append(
                _Feature(x, y, arr[k - h : k + h + 1, l - h : l + h + 1].copy(), float(strength[k, l]))
            )
    return out


def _tick(progress, fraction: float, message: str) -> None:
    if progress is not None and progress(min(max(fraction, 0.0), 1.0), message) is False:
        raise MatchCancelledError("Find more GCPs was cancelled: nothing was proposed.")


def _render(scan: ScanReader, geom: _Geometry, x, y, half: int, gsd: float, shift=(0.0, 0.0)) -> np.ndarray:
    """The scan orthorectified through the model on a (2·half + 1)² grid of `gsd` centred on
    ground (x, y) + shift·gsd (shift in grid px, x east, y south)."""
    o = np.arange(-half, half + 1, dtype=float)
    gx, gy = np.meshgrid(x + (o + shift[0]) * gsd, y - (o + shift[1]) * gsd)
    col, row, _ = geom.to_pixel(gx, gy)
    return scan.sample(col, row, step=gsd / geom.scan_gsd)


def _match_one(scan, geom, f: _Feature, opt: MatchOptions, gsd: float):
    """(shift (dx, dy) grid px, score, margin) or (None, reason)."""
    h, s = opt.template_half_px, opt.search_px
    search = _render(scan, geom, f.x, f.y, h + s, gsd)
    if not np.isfinite(search).all():
        return None, "off the scan or the DEM"
    surf = ncc_surface(f.template, search)
    if not np.isfinite(surf).any():
        return None, "flat scan patch"
    k, l = np.unravel_index(np.nanargmax(surf), surf.shape)
    score = float(surf[k, l])
    margin = score - second_peak(surf, k, l)
    if score < opt.min_score:
        return None, "low correlation"
    if margin < opt.min_margin:
        return None, "ambiguous (repeated pattern)"
    sp = subpixel_peak(surf, k, l)
    if sp is None:
        return None, "peak at the edge of the search window"
    d = np.array([l - s + sp[0], k - s + sp[1]])
    for _ in range(opt.max_refinements):
        local = _render(scan, geom, f.x, f.y, h + 1, gsd, shift=d)
        if not np.isfinite(local).all():
            return None, "off the scan or the DEM"
        surf3 = ncc_surface(f.template, local)
        sp = subpixel_peak(surf3, 1, 1)
        if sp is None:
            return None, "no stable sub-pixel peak"
        d = d + sp
        score = float(surf3[1, 1])
        if math.hypot(*sp) < 0.01:
            break
    if np.max(np.abs(d)) > s:
        return None, "peak at the edge of the search window"
    return (d, score, margin), ""


def _candidates(geom, scan, feats, opt, gsd, scan_gsd, existing):
    """Drop features that are flat, off the scan or near an existing GCP; the rest with their model pixel."""
    if not feats:
        return [], {}
    med = float(np.median([f.strength for f in feats]))
    rej: dict[str, int] = {}
    keep = []
    margin = opt.edge_margin_px if opt.edge_margin_px is not None else 0.02 * max(scan.width, scan.height)
    margin = max(margin, (opt.template_half_px + opt.search_px + 2) * gsd / scan_gsd)
    sep = (
        opt.min_separation_px
        if opt.min_separation_px is not None
        else (2 * opt.template_half_px + 1) * gsd / scan_gsd
    )
    ex = np.asarray(existing, float).reshape(-1, 2)
    for f in feats:
        col, row, z = (float(v) for v in geom.to_pixel(f.x, f.y))
        reason = ""
        if not f.strength >= opt.min_strength_fraction * med:
            reason = "no texture"
        elif not (math.isfinite(col) and math.isfinite(row) and math.isfinite(z)):
            reason = "off the scan or the DEM"
        elif not (margin <= col <= scan.width - margin and margin <= row <= scan.height - margin):
            reason = "near the scan's edge"
        elif len(ex) and np.min(np.hypot(ex[:, 0] - col, ex[:, 1] - row)) < sep:
            reason = "near an existing GCP"
        if reason:
            rej[reason] = rej.get(reason, 0) + 1
        else:
            keep.append((f, col, row, z))
    return keep, rej


def _match_pass(geom, scan, ref, bounds, opt, gsd, existing_px, result, progress, span):
    """Features, their candidates and matches at one GSD: (features, matched [(proposal, model
    col, model row)], rejected counts); rejected points appended to `result.rejected`."""
    a, b = span
    feats = _cell_features(ref, bounds, opt, gsd, progress, (a, a + 0.3 * (b - a)))
    cands, rejected = _candidates(geom, scan, feats, opt, gsd, geom.scan_gsd, existing_px)
    matched = []
    for n, (f, col, row, z) in enumerate(cands):
        _tick(progress, a + (b - a) * (0.3 + 0.7 * n / max(len(cands), 1)), "Matching")
        m, reason = _match_one(scan, geom, f, opt, gsd)
        if m is None:
            rejected[reason] = rejected.get(reason, 0) + 1
            result.rejected.append(ProposedGcp("", col, row, f.x, f.y, z, strength=f.strength, reason=reason))
            continue
        d, score, margin = m
        mc, mr, _ = geom.to_pixel(f.x + d[0] * gsd, f.y - d[1] * gsd)
        p = ProposedGcp("", float(mc), float(mr), f.x, f.y, z, score, margin, strength=f.strength)
        c0, r0, _ = geom.to_pixel(f.x, f.y, z, original=True)
        p.model_shift_px = math.hypot(float(mc) - float(c0), float(mr) - float(r0))
        matched.append((p, col, row))
    return feats, matched, rejected


class _CorrectedSensor:
    """A sensor model plus a smooth pixel correction (the coarse pass's consensus field)."""

    def __init__(self, base, field):
        self.base, self.field = base, field

    @property
    def width(self) -> int:
        return self.base.width

    @property
    def height(self) -> int:
        return self.base.height

    def ground_to_pixel(self, lon, lat, h):
        col, row = self.base.ground_to_pixel(lon, lat, h)
        dc, dr = self.field.predict(col, row, h)
        return np.asarray(col) + dc, np.asarray(row) + dr

    def pixel_to_ground(self, col, row, h):
        c, r = np.asarray(col, float), np.asarray(row, float)
        for _ in range(4):  # col = c + field(c): a fixed point (the field's slopes are ≪ 1)
            dc, dr = self.field.predict(c, r, h)
            c, r = np.asarray(col, float) - dc, np.asarray(row, float) - dr
        return self.base.pixel_to_ground(c, r, h)


def _coarse_correction(geom, scan, ref, bounds, opt, gsd, result, progress) -> None:
    """A first pass at `gsd` (coarser: its search covers `coarse_factor` × more ground); if at
    least `min_coarse_matches` of its matches agree on a model-error field, the model is
    corrected by it for the fine pass (`result.coarse` records what happened)."""
    scratch = MatchResult()
    _, matched, _ = _match_pass(geom, scan, ref, bounds, opt, gsd, (), scratch, progress, (0.02, 0.35))
    tol = opt.consistency_tol_px * gsd / geom.scan_gsd
    cons = consistent_matches(
        [(c, r) for _, c, r in matched],
        [(p.col, p.row) for p, _, _ in matched],
        [p.z for p, _, _ in matched],
        tol,
    )
    n = int(cons.inliers.sum())
    shift = float(np.median(np.hypot(*cons.field_px[cons.inliers].T))) if n else 0.0
    applied = cons.tested and n >= opt.min_coarse_matches
    if applied:
        geom.sensor = _CorrectedSensor(geom.sensor, cons)
    result.coarse = {
        "gsd_m": gsd,
        "matched": len(matched),
        "consistent": n,
        "applied": applied,
        "median_shift_px": shift,
    }


def _sort_out(result: MatchResult, matched, rejected: dict, tol_px: float) -> None:
    """The RANSAC test over the matches: inliers become the proposals (ids M1, M2, …), the rest
    rejected with their reason."""
    cons = consistent_matches(
        [(c, r) for _, c, r in matched],
        [(p.col, p.row) for p, _, _ in matched],
        [p.z for p, _, _ in matched],
        tol_px,
    )
    for k, (p, _, _) in enumerate(matched):
        p.residual_px = float(cons.residual_px[k])
        if cons.inliers[k]:
            p.id = f"M{len(result.proposals) + 1}"
            result.proposals.append(p)
        else:
            p.reason = "inconsistent with the model" if cons.tested else "too few matches to test"
            rejected[p.reason] = rejected.get(p.reason, 0) + 1
            result.rejected.append(p)
    result.consistency_rms_px = cons.rms_px


def propose_gcps(
    sensor,
    scan_path: str,
    reference_path: str,
    dem_path: str,
    ground_crs=None,
    geodetic_crs="EPSG:4326",
    geoid=None,
    existing_px=(),
    options: MatchOptions | None = None,
    progress=None,
) -> MatchResult:
    """Proposed GCPs of the scan from a reference orthophoto and a DEM through `sensor`.

    sensor: a SensorModel (core/sensor.py: lon°, lat° in `geodetic_crs`, h m ↔ GDAL pixel);
    ground_crs: CRS of the proposals' x, y (default: the reference's); geoid: an object with
    `orthometric_to_ellipsoidal(lon, lat, H)` (core.geodesy.HeightConverter) when the model
    takes ellipsoidal heights and the DEM is orthometric; existing_px: (col, row) of GCPs the
    user already has (no proposal within `min_separation_px`). progress(fraction, message) →
    False cancels (MatchCancelledError). InputError for unusable rasters or models.
    """
    opt = options or MatchOptions()
    _tick(progress, 0.0, "Reading the rasters")
    ref = GeoRaster(reference_path, "reference orthophoto")
    dem = GeoRaster(dem_path, "DEM")
    scan = ScanReader(scan_path)
    geom = _Geometry(sensor, ref.crs, dem, geodetic_crs, geoid)
    hmin, hmax = dem.value_range()
    bounds = _footprint(geom, (hmin, hmax))
    rb = ref.bounds
    if bounds[0] >= rb[2] or bounds[2] <= rb[0] or bounds[1] >= rb[3] or bounds[3] <= rb[1]:
        raise InputError(
            f"The reference orthophoto {ref.path} does not overlap the scan's footprint (where the "
            "current model places it): choose a reference that covers the scan, or check the orientation."
        )
    geom.load_dem(bounds)
    scan_gsd = _scan_gsd(geom, 0.5 * (hmin + hmax))
    ref_px = math.sqrt(ref.pixel[0] * ref.pixel[1])
    gsd = opt.gsd_m or max(scan_gsd, ref_px)
    geom.scan_gsd = scan_gsd
    result = MatchResult(gsd_m=gsd, scan_gsd_m=scan_gsd, reference_pixel_m=ref_px)
    if opt.coarse_factor > 1:
        _coarse_correction(geom, scan, ref, bounds, opt, gsd * opt.coarse_factor, result, progress)
    feats, matched, rejected = _match_pass(
        geom, scan, ref, bounds, opt, gsd, existing_px, result, progress, (0.35, 0.95)
    )
    _tick(progress, 0.95, "Testing consistency")
    _sort_out(result, matched, rejected, opt.consistency_tol_px * max(1.0, gsd / scan_gsd))
    _to_ground = pyproj.Transformer.from_crs(
        crs_from_user(ref.crs), crs_from_user(ground_crs or ref.crs), always_xy=True
    )
    for p in result.proposals + result.rejected:
        p.x, p.y = (float(v) for v in _to_ground.transform(p.x, p.y))
    result.counts = {
        "features": len(feats),
        "matched": len(matched),
        "consistent": len(result.proposals),
        "rejected": rejected,
    }
    _tick(progress, 1.0, "Done")
    return result
