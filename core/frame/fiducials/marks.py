"""Fiducial mark kinds and their templates.

A mark is a union of primitives centred on the mark's centre, sized in film millimetres:

* ``"cross"`` — two bars (Wild RC-like), span `size_mm`, width `line_mm`;
* ``"dot"`` — a filled disk (Zeiss RMK-like), diameter `size_mm`;
* ``"circle_dot"`` — a ring of outer diameter `size_mm` and width `line_mm` around a dot of
  diameter `dot_mm` (Zeiss/Wild-like);
* ``"ring_cross"`` — a ring with a cross inside (RC-10/RC-20 corner-like).

Every kind is symmetric under 90° turns and mirroring, so its template does not depend on how
the film lies on the scanner. ``polarity`` "bright" is a light mark on a dark border (a
positive scan), "dark" the reverse.

Templates are rendered with an anti-aliased coverage clip(0.5 − signed distance, 0, 1) per
pixel (pixel centres at i + 0.5, GDAL). They serve only to *find* a mark (normalised
cross-correlation); the sub-pixel centre comes from the mark's point symmetry
(``core.frame.fiducials.refine``), which no template model biases.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ...errors import InputError

KINDS = ("cross", "dot", "circle_dot", "ring_cross")
POLARITIES = ("bright", "dark")
_DEFAULTS = {  # (size_mm, line_mm, dot_mm)
    "cross": (1.0, 0.08, 0.0),
    "dot": (0.3, 0.0, 0.0),
    "circle_dot": (1.0, 0.08, 0.2),
    "ring_cross": (1.2, 0.06, 0.0),
}


@dataclass(frozen=True)
class MarkSpec:
    """The shape of a camera's fiducial marks, film millimetres."""

    kind: str = "cross"
    size_mm: float = 1.0
    line_mm: float = 0.08
    dot_mm: float = 0.0
    polarity: str = "bright"

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise InputError(f"Unknown fiducial mark kind {self.kind!r}: use one of {', '.join(KINDS)}.")
        if self.polarity not in POLARITIES:
            raise InputError(f"Fiducial mark polarity must be 'bright' or 'dark', not {self.polarity!r}.")
        for name in ("size_mm", "line_mm", "dot_mm"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and 0 <= v <= 20):
                raise InputError(f"Fiducial mark {name} must be a length of 0 to 20 mm, not {v!r}.")
        if self.size_mm <= 0:
            raise InputError("Fiducial mark size_mm must be positive.")
        if self.kind in ("cross", "circle_dot", "ring_cross") and not 0 < self.line_mm < self.size_mm / 2:
            raise InputError(
                f"A {self.kind} mark needs a line width line_mm between 0 and half its size "
                f"({self.size_mm:g} mm); found {self.line_mm:g} mm."
            )
        if self.kind == "circle_dot" and not 0 < self.dot_mm < self.size_mm - 2 * self.line_mm:
            raise InputError("A circle_dot mark needs a dot (dot_mm) smaller than the ring's inside.")

    @classmethod
    def default(cls, kind: str, polarity: str = "bright") -> MarkSpec:
        if kind not in _DEFAULTS:
            raise InputError(f"Unknown fiducial mark kind {kind!r}: use one of {', '.join(KINDS)}.")
        size, line, dot = _DEFAULTS[kind]
        return cls(kind, size, line, dot, polarity)

    @property
    def radius_mm(self) -> float:
        return self.size_mm / 2.0

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d) -> MarkSpec:
        """From the camera library's ``fiducial_mark`` object; InputError naming the field."""
        if not isinstance(d, dict):
            raise InputError("fiducial_mark must be an object {kind, size_mm, line_mm, dot_mm, polarity}.")
        unknown = set(d) - {"kind", "size_mm", "line_mm", "dot_mm", "polarity"}
        if unknown:
            raise InputError(f"fiducial_mark has unknown fields: {', '.join(sorted(unknown))}.")
        base = cls.default(str(d.get("kind", "cross")), str(d.get("polarity", "bright")))
        values = {k: d.get(k, getattr(base, k)) for k in ("size_mm", "line_mm", "dot_mm")}
        for k, v in values.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise InputError(f"fiducial_mark.{k} must be a number of mm, not {v!r}.")
        return cls(
            base.kind,
            float(values["size_mm"]),
            float(values["line_mm"]),
            float(values["dot_mm"]),
            base.polarity,
        )


def _signed_distance(spec: MarkSpec, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Signed distance (mm, negative inside) to the mark's shape, centre at (0, 0)."""
    r = np.hypot(x, y)
    half, w2 = spec.size_mm / 2.0, spec.line_mm / 2.0

    def bar(u, v):  # a bar along u of half length `half`, half width w2
        du, dv = np.abs(u) - half, np.abs(v) - w2
        return np.hypot(np.maximum(du, 0), np.maximum(dv, 0)) + np.minimum(np.maximum(du, dv), 0)

    def ring(outer):
        return np.abs(r - (outer - w2)) - w2

    if spec.kind == "dot":
        return r - half
    if spec.kind == "cross":
        return np.minimum(bar(x, y), bar(y, x))
    if spec.kind == "circle_dot":
        return np.minimum(ring(half), r - spec.dot_mm / 2.0)
    inner = half - 2 * w2 - 0.5 * w2  # ring_cross: the cross stops short of the ring
    cross = np.minimum(bar(x * half / inner, y), bar(y * half / inner, x))
    return np.minimum(ring(half), cross)


@dataclass
class MarkTemplate:
    """A mark's image for the search: `image` (odd square, the mark centre at its centre),
    zero mean and unit norm; `radius_px` the mark's radius in the template's pixels."""

    image: np.ndarray
    radius_px: float
    source: str = "spec"  # "spec" (rendered from a MarkSpec) | "learned" (cut from a scan)

    @property
    def half(self) -> int:
        return self.image.shape[0] // 2

    def scaled(self, factor: float) -> MarkTemplate:
        """The template for an overview `factor` times coarser (block mean, re-centred)."""
        from scipy import ndimage

        if factor <= 1.0:
            return self
        smooth = ndimage.gaussian_filter(self.image, 0.5 * factor, mode="nearest")  # ≈ the block mean
        img = ndimage.zoom(smooth, 1.0 / factor, order=1, grid_mode=True, mode="nearest")
        n = img.shape[0] | 1
        img = _centre_crop(img, n)
        return MarkTemplate(_normalise(img), self.radius_px / factor, self.source)


def _centre_crop(img: np.ndarray, n: int) -> np.ndarray:
    if img.shape[0] < n:
        pad = n - img.shape[0]
        img = np.pad(img, ((pad // 2, pad - pad // 2),) * 2, mode="edge")
    o = (img.shape[0] - n) // 2
    return img[o : o + n, o : o + n]


def _normalise(img: np.ndarray) -> np.ndarray:
    img = np.asarray(img, float) - float(np.mean(img))
    n = float(np.sqrt(np.sum(img * img)))
    return img / n if n > 0 else img


def render_template(spec: MarkSpec, px_per_mm: float, margin: float = 0.35) -> MarkTemplate:
    """The template of `spec` at `px_per_mm` (1000 / pixel size in µm): anti-aliased coverage,
    the mark bright (or dark) on a plain background, `margin` × the mark's radius around it."""
    if not (math.isfinite(px_per_mm) and px_per_mm > 0):
        raise InputError(f"The scan's pixel size must be positive; got {px_per_mm!r} px/mm.")
    radius_px = spec.radius_mm * px_per_mm
    half = max(2, int(math.ceil(radius_px * (1.0 + margin))) + 1)
    c = (np.arange(2 * half + 1) - half) / px_per_mm  # pixel centres about the mark centre, mm
    x, y = np.meshgrid(c, -c)
    cover = np.clip(0.5 - _signed_distance(spec, x, y) * px_per_mm, 0.0, 1.0)
    if spec.polarity == "dark":
        cover = -cover
    return MarkTemplate(_normalise(cover), radius_px, "spec")


def learned_template(window: np.ndarray, col: float, row: float, radius_px: float) -> MarkTemplate:
    """A template cut from a scan window around a placed mark at window pixel (col, row)
    (GDAL convention, centre of pixel i at i + 0.5): the mark's own look, for scans whose
    camera has no mark kind set. ``InputError`` when the mark lies too close to the edge."""
    half = max(2, int(math.ceil(radius_px * 1.35)) + 1)
    ci, ri = int(math.floor(col)), int(math.floor(row))
    patch = window[ri - half : ri + half + 1, ci - half : ci + half + 1]
    if (
        ri - half < 0
        or ci - half < 0
        or patch.shape != (2 * half + 1, 2 * half + 1)
        or not np.all(np.isfinite(patch))
    ):
        raise InputError("The placed mark lies too close to the scan's edge to learn its look from it.")
    return MarkTemplate(_normalise(patch), radius_px, "learned")


def estimate_radius_px(window: np.ndarray, col: float, row: float, max_radius_px: float) -> float:
    """The radius (px) of the mark centred at window pixel (col, row): the largest radius at
    which the strongest deviations (95th percentile per 1 px ring) from the background (the
    median of the outer ring up to `max_radius_px`) still reach a quarter of their peak. For
    templates learned from a placed mark."""
    rr, cc = np.mgrid[0 : window.shape[0], 0 : window.shape[1]]
    r = np.hypot(cc + 0.5 - col, rr + 0.5 - row)
    ok = np.isfinite(window) & (r <= max_radius_px)
    ring = ok & (r >= 0.85 * max_radius_px)
    if not ring.any():
        raise InputError("The placed mark lies too close to the scan's edge to learn its size.")
    dev = np.abs(window - float(np.median(window[ring])))
    bins = np.arange(0, int(max_radius_px) + 1)
    prof = np.zeros(len(bins))
    for i, b in enumerate(bins):  # the strongest deviations of each ring (thin cross arms too)
        sel = ok & (r >= b) & (r < b + 1)
        prof[i] = np.percentile(dev[sel], 95) if sel.any() else 0.0
    prof -= np.median(prof[bins >= 0.85 * max_radius_px])
    strong = np.nonzero(prof >= 0.25 * prof.max())[0]
    return float(max(3.0, strong.max() + 1.0)) if len(strong) else 3.0
