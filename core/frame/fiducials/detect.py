"""Automatic fiducial detection on a scan from the camera's calibrated layout (method.md §2).

1. **Coarse**, on an overview in which a mark is about 8 px wide: NCC maps of each mark kind's
   template; candidates are the NCC maxima.
2. **Layout**: similarity hypotheses (proper and mirrored) from two candidates and two
   calibrated marks, kept when the scale is plausible and the turn lies within 10° of a
   multiple of 90° (the 8 turns/mirrorings of film on a scanner); the hypothesis with the
   most candidates on marks and the best kind-wise NCC wins. When the layout and the mark
   kinds are symmetric under some turns/mirrorings, the ids cannot be told apart: the result
   says so (``ambiguous``) and `orientation_hint` (e.g. marks placed by hand, or the previous
   scan of the flight) chooses.
3. **Fine**, a window at full resolution around each predicted mark: the NCC peak, then the
   centre of point symmetry (``refine.refine_symmetric``).
4. **Checks**: each mark is flagged — never silently guessed — when cut off by the scan's edge,
   weak (NCC), not symmetric (scratch, dust), imprecise, or inconsistent with the others
   (residual of the affine interior orientation through the other marks above
   ``max(residual_limit_px, 3 σ)``).

Only the overview and windows of (2·(mark radius + search) + 1)² px per mark are read.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from ...errors import GeometryError, InputError
from .marks import MarkSpec, MarkTemplate, render_template
from .refine import _cut_off, _score_at, ncc_map, ncc_peak, refine_symmetric, symmetry_radius
from .source import read_centred

MIN_SCORE = 0.5  # NCC of the refined mark with its template
MIN_SYMMETRY = 0.6
MAX_STD_PX = 0.1


@dataclass
class DetectedMark:
    """One calibrated mark on the scan: full-resolution pixel (col, row) or NaN."""

    id: str
    col: float
    row: float
    score: float  # NCC with the template at the refined centre
    symmetry: float  # 1 perfectly point-symmetric, ≈ 0 random
    std_px: float  # precision of the centre
    residual_px: float = float("nan")  # affine IO residual through the other marks
    flag: str = ""  # "" = good; else why the mark is not trusted

    @property
    def ok(self) -> bool:
        return not self.flag and math.isfinite(self.col)

    def to_dict(self) -> dict:
        return {
            "id": self.id,
            "col": self.col,
            "row": self.row,
            "score": round(self.score, 4),
            "symmetry": round(self.symmetry, 4),
            "std_px": round(self.std_px, 4),
            "residual_px": round(self.residual_px, 4),
            "flag": self.flag,
        }


@dataclass
class Detection:
    """All marks of the layout, flagged or not, and how the film lies on the scan."""

    marks: list
    matrix: np.ndarray  # 3×3: (col, row, 1) ~ M·(ξ, η, 1), full resolution, from the good marks
    rotation_deg: int  # the camera's +ξ axis, ° counter-clockwise from the scan's +col axis
    mirrored: bool
    ambiguous: list = field(default_factory=list)  # other (rotation_deg, mirrored) fitting as well
    overview_factor: float = 1.0
    seconds: float = 0.0
    full_resolution_px: int = 0  # full-resolution pixels read
    notes: list = field(default_factory=list)

    @property
    def good(self) -> list:
        return [m for m in self.marks if m.ok]

    @property
    def flagged(self) -> list:
        return [m for m in self.marks if not m.ok]

    @property
    def rms_px(self) -> float:
        r = [m.residual_px for m in self.good if math.isfinite(m.residual_px)]
        return math.sqrt(sum(v * v for v in r) / len(r)) if r else float("nan")


def _canvas(layout: np.ndarray) -> np.ndarray:
    """Calibrated (ξ, η) as (ξ, −η): the frame in which pixel (col, row) is a similarity."""
    return layout * np.array([1.0, -1.0])


def _hypotheses(cand: np.ndarray, layout: np.ndarray, scale_range: tuple):
    """Similarities canvas mm → overview px from two candidates and two calibrated marks, as
    complex (m, t, mirrored): z = m·a + t (or m·conj(a) + t), kept when the scale lies in
    `scale_range` and the turn within 10° of a multiple of 90°."""
    a = layout[:, 0] - 1j * layout[:, 1]  # canvas as complex
    z = cand[:, 0] + 1j * cand[:, 1]
    span = np.abs(a[:, None] - a[None])
    li, lj = np.nonzero(np.triu(span > 0.6 * span.max(), 1))
    ci, cj = np.nonzero(~np.eye(len(z), dtype=bool))
    out = []
    for mirrored in (False, True):
        aa = np.conj(a) if mirrored else a
        m = (z[cj][:, None] - z[ci][:, None]) / (aa[lj] - aa[li])[None, :]
        t = z[ci][:, None] - m * aa[li][None, :]
        s = np.abs(m)
        ang = np.degrees(np.angle(m)) % 90.0
        ok = (s >= scale_range[0]) & (s <= scale_range[1]) & (np.minimum(ang, 90.0 - ang) <= 10.0)
        out.append((m[ok], t[ok], mirrored))
    return out


def _score_hypotheses(hyps, cand: np.ndarray, layout: np.ndarray, tol: float):
    """[(inliers, m, t, mirrored)] for every hypothesis with ≥ 3 marks on a candidate."""
    a = layout[:, 0] - 1j * layout[:, 1]
    z = cand[:, 0] + 1j * cand[:, 1]
    out = []
    for m, t, mirrored in hyps:
        if not len(m):
            continue
        aa = np.conj(a) if mirrored else a
        p = m[:, None] * aa[None, :] + t[:, None]  # (H, N)
        d = np.abs(p[:, :, None] - z[None, None, :]).min(axis=2)
        n = (d <= tol).sum(axis=1)
        for k in np.nonzero(n >= 3)[0]:
            out.append((int(n[k]), m[k], t[k], mirrored))
    return out


def _as_matrix(m: complex, t: complex, mirrored: bool) -> np.ndarray:
    """2×3 S with (col, row) = S·(canvas ξ, canvas η, 1)."""
    f = -1.0 if mirrored else 1.0
    return np.array([[m.real, -m.imag * f, t.real], [m.imag, m.real * f, t.imag]])


def _project(S: np.ndarray, canvas: np.ndarray) -> np.ndarray:
    return canvas @ S[:, :2].T + S[:, 2]


def _choose(hyps, cand, layout, kind_maps, kinds, tol):
    """[(inliers, kind-wise NCC, S, mirrored)], best first."""
    scored = _score_hypotheses(hyps, cand, layout, tol)
    if not scored:
        raise GeometryError(
            "No arrangement of the camera's fiducial layout fits the marks found on the overview: "
            "check the camera (layout, mark kind and size) and the scan's pixel size."
        )
    top = max(n for n, *_ in scored)
    canvas = _canvas(layout)
    out = []
    for n, m, t, mirrored in scored:
        if n < top - 1:
            continue
        S = _as_matrix(m, t, mirrored)
        out.append((n, _kind_score(_project(S, canvas), kind_maps, kinds), S, mirrored))
    out.sort(key=lambda r: (r[0], r[1]), reverse=True)
    return out


def _kind_score(p: np.ndarray, kind_maps: dict, kinds: list) -> float:
    total = 0.0
    for (c, r), k in zip(p, kinds):
        m = kind_maps[k]
        ci, ri = int(math.floor(c)), int(math.floor(r))
        if 1 <= ri < m.shape[0] - 1 and 1 <= ci < m.shape[1] - 1:
            v = (
                np.nanmax(m[ri - 1 : ri + 2, ci - 1 : ci + 2])
                if np.isfinite(m[ri - 1 : ri + 2, ci - 1 : ci + 2]).any()
                else 0.0
            )
            total += float(v)
    return total


class DetectionCancelled(Exception):  # noqa: N818 (a cancel, not an error)
    """The caller's progress callback asked to stop."""


def _tick(progress, fraction: float, message: str) -> None:
    if progress is not None and progress(fraction, message) is False:
        raise DetectionCancelled(message)


def _mark_specs(layout_mm: dict, marks) -> dict:
    """id → MarkSpec or MarkTemplate (one for all, or per id)."""
    if isinstance(marks, (MarkSpec, MarkTemplate)):
        return {k: marks for k in layout_mm}
    if isinstance(marks, dict):
        missing = [k for k in layout_mm if k not in marks]
        if missing:
            raise InputError(f"No mark kind is given for fiducial(s) {', '.join(missing)}.")
        return {k: marks[k] for k in layout_mm}
    raise InputError("The marks must be a MarkSpec, a learned MarkTemplate or a dict id → MarkSpec.")


def _templates(specs: dict, px_per_mm: float, factor: float) -> dict:
    """Distinct spec → (full-resolution template, overview template)."""
    out = {}
    for s in specs.values():
        if _key(s) in out:
            continue
        full = render_template(s, px_per_mm) if isinstance(s, MarkSpec) else s
        out[_key(s)] = (full, _overview_template(s, full, px_per_mm, factor))
    return out


def _key(s):
    return s if isinstance(s, MarkSpec) else id(s)


def _overview_template(spec, full: MarkTemplate, px_per_mm: float, factor: float) -> MarkTemplate:
    if factor <= 1:
        return full
    if isinstance(spec, MarkSpec):  # a rendered template, blurred like an averaged overview
        t = render_template(spec, px_per_mm / factor, margin=0.6)
        img = ndimage.gaussian_filter(t.image, 0.4)
        return MarkTemplate(img / np.sqrt(np.sum(img * img)), t.radius_px, t.source)
    return full.scaled(factor)


def _choose_factor(source, radius_px: float) -> float:
    """The coarsest overview on which the largest mark is still about 5 px wide (a decimated
    read of the full resolution when the scan has none that coarse and is large)."""
    want = max(1.0, 2 * radius_px / 5.0)
    have = [f for f in source.overview_factors() if f <= want * 1.5]
    best = max(have) if have else 1.0
    if best < want / 2 and max(source.width, source.height) > 4000:
        return float(int(want))
    return best


def _candidates(maps: dict, min_ncc: float = 0.3, per_kind: int = 24, spacing: float = 3.0) -> np.ndarray:
    """(N, 3) col, row, NCC of the maxima of every kind's NCC map (overview pixel centres)."""
    pts = []
    for m in maps.values():
        v = np.nan_to_num(m, nan=-1.0)
        peak = (v == ndimage.maximum_filter(v, size=5)) & (v > min_ncc)
        r, c = np.nonzero(peak)
        order = np.argsort(-v[r, c])[:per_kind]
        pts += [(c[i] + 0.5, r[i] + 0.5, v[r[i], c[i]]) for i in order]
    pts.sort(key=lambda p: -p[2])
    keep: list = []
    for p in pts:
        if all(math.hypot(p[0] - q[0], p[1] - q[1]) > spacing for q in keep):
            keep.append(p)
    return np.array(keep, float).reshape(-1, 3)


def _orientation(S: np.ndarray, mirrored: bool) -> tuple[int, bool]:
    ang = math.degrees(math.atan2(-S[1, 0], S[0, 0]))
    return int(round(ang / 90.0)) % 4 * 90, bool(mirrored)


def _coarse(source, layout, specs, px_per_mm, scale_range, progress):
    """The layout on the overview: ({orientation: affine 2×3 canvas mm → full px} of the
    orientations fitting equally well, the overview's factor)."""
    radius = max(s.radius_mm * px_per_mm if isinstance(s, MarkSpec) else s.radius_px for s in specs.values())
    f = _choose_factor(source, radius)
    w, h = int(math.ceil(source.width / f)), int(math.ceil(source.height / f))
    ovr = source.read(0, 0, w, h, f)
    _tick(progress, 0.1, "overview read")
    temps = _templates(specs, px_per_mm, f)
    maps = {k: ncc_map(ovr, t[1]) for k, t in temps.items()}
    _tick(progress, 0.3, "marks searched on the overview")
    cand = _candidates(maps)
    if len(cand) < 3:
        raise GeometryError(
            "Fewer than 3 fiducial-like marks were found on the scan's overview: "
            "check the camera's mark kind, size and polarity."
        )
    kinds = [_key(specs[k]) for k in layout]
    lay = np.array([layout[k] for k in layout], float)
    hyps = _hypotheses(cand[:, :2], lay, (scale_range[0] * px_per_mm / f, scale_range[1] * px_per_mm / f))
    scored = _choose(hyps, cand[:, :2], lay, maps, kinds, tol=2.5)
    best_n, best_s = scored[0][0], scored[0][1]
    equals: dict = {}
    for n, s, S, mirrored in scored:
        if n < best_n:
            break
        o = _orientation(S, mirrored)
        if n == best_n and s >= best_s - max(0.15, 0.05 * abs(best_s)) and o not in equals:
            equals[o] = S
    f_equals = {o: _refit(S, cand[:, :2], lay) * f for o, S in equals.items()}
    return f_equals, f


def _kinds_at_full_resolution(source, layout_mm: dict, specs: dict, equals: dict, search: float) -> dict:
    """The orientations of `equals` whose mark kinds fit best at full resolution: the NCC of
    every kind's template at each mark position (the positions are the same for all of them,
    only the ids differ), summed per orientation; those within 0.25 of the best are kept."""
    ids = list(layout_mm)
    canvas = _canvas(np.array([layout_mm[k] for k in ids], float))
    first = next(iter(equals.values()))
    pos = _project(first, canvas)
    scale = math.sqrt(abs(np.linalg.det(first[:, :2])))
    temps = {}
    for spec in specs.values():
        if _key(spec) not in temps:
            temps[_key(spec)] = render_template(spec, scale) if isinstance(spec, MarkSpec) else spec
    radius = max(t.radius_px for t in temps.values())
    half = int(math.ceil(search + max(symmetry_radius(radius), max(t.half for t in temps.values())) + 4))
    scores = []
    for c, r in pos:
        win, (c0, r0) = read_centred(source, c, r, half)
        scores.append({k: ncc_peak(ncc_map(win, t), c - c0, r - r0, search)[2] for k, t in temps.items()})
    totals = {}
    for o, S in equals.items():
        p = _project(S, canvas)
        total = 0.0
        for k, q in zip(ids, p):
            m = int(np.argmin(np.linalg.norm(pos - q, axis=1)))
            v = scores[m][_key(specs[k])]
            total += v if math.isfinite(v) else 0.0
        totals[o] = total
    best = max(totals.values())
    order = sorted(totals, key=lambda o: -totals[o])
    return {o: equals[o] for o in order if totals[o] >= best - 0.25}


def _refit(S: np.ndarray, cand: np.ndarray, layout: np.ndarray) -> np.ndarray:
    """The affine canvas mm → px through the candidates nearest to the projected marks."""
    canvas = _canvas(layout)
    p = _project(S, canvas)
    d = np.linalg.norm(p[:, None] - cand[None], axis=2)
    j = d.argmin(axis=1)
    near = d[np.arange(len(p)), j] <= 3.0
    if near.sum() < 3:
        return S
    A = np.column_stack([canvas[near], np.ones(near.sum())])
    X, *_ = np.linalg.lstsq(A, cand[j[near]], rcond=None)
    return X.T


def _fine(
    source, mark_id: str, col: float, row: float, template: MarkTemplate, search: float
) -> DetectedMark:
    """The mark near full-resolution (col, row): NCC peak within `search`, symmetric centre, checks."""
    nan = float("nan")
    if not (0 <= col < source.width and 0 <= row < source.height):
        return DetectedMark(mark_id, nan, nan, nan, 0.0, nan, flag="outside the scan")
    radius = template.radius_px
    half = int(math.ceil(search + max(symmetry_radius(radius), template.half) + 4))
    win, (c0, r0) = read_centred(source, col, row, half)
    lc, lr = col - c0, row - r0
    pc, pr, score = ncc_peak(ncc_map(win, template), lc, lr, search)
    if not math.isfinite(pc):
        edge = _cut_off(win, lc, lr, radius)
        return DetectedMark(mark_id, nan, nan, nan, 0.0, nan, flag=edge or "no mark found")
    fit = refine_symmetric(win, pc, pr, symmetry_radius(radius))
    score = _score_at(win, template, fit.col, fit.row)
    flag = _cut_off(win, fit.col, fit.row, radius)
    if not flag and not fit.converged:
        flag = "the centring did not converge"
    if not flag and math.hypot(fit.col - pc, fit.row - pr) > max(2.0, 0.3 * radius):
        flag = "the centre ran away from the best match"
    if not flag and not score >= MIN_SCORE:
        flag = f"weak match (NCC {score:.2f} < {MIN_SCORE:.2f}): dark, faded or not this mark kind"
    if not flag and fit.symmetry < MIN_SYMMETRY:
        flag = f"not point-symmetric ({fit.symmetry:.2f} < {MIN_SYMMETRY:.2f}): scratched or dusty"
    if not flag and fit.std_px > MAX_STD_PX:
        flag = f"imprecise centre (±{fit.std_px:.2f} px > {MAX_STD_PX:.2f} px)"
    return DetectedMark(mark_id, fit.col + c0, fit.row + r0, score, fit.symmetry, fit.std_px, flag=flag)


def _affine(mm: np.ndarray, px: np.ndarray) -> np.ndarray:
    A = np.column_stack([mm, np.ones(len(mm))])
    X, *_ = np.linalg.lstsq(A, px, rcond=None)
    return X.T


def check_consistency(marks: list, layout_mm: dict, residual_limit_px: float = 1.0) -> None:
    """Set each mark's ``residual_px`` (distance from where the affine interior orientation
    through the *other* good marks puts it) and flag, one at a time, the worst above
    ``max(residual_limit_px, 3 √2 σ)``, σ the per-axis RMS residual of the affine through the
    others (σ0 of that fit)."""
    while True:
        good = [m for m in marks if m.ok]
        if len(good) < 4:
            for m in good:
                m.residual_px = float("nan")
            return
        mm = np.array([layout_mm[m.id] for m in good], float)
        px = np.array([(m.col, m.row) for m in good], float)
        loo = []
        for i in range(len(good)):
            keep = np.arange(len(good)) != i
            X = _affine(mm[keep], px[keep])
            loo.append(float(np.linalg.norm(X[:, :2] @ mm[i] + X[:, 2] - px[i])))
        worst = int(np.argmax(loo))
        for m, v in zip(good, loo):
            m.residual_px = v
        keep = np.arange(len(good)) != worst  # σ without the suspect, so it cannot hide itself
        X = _affine(mm[keep], px[keep])
        res = px[keep] - (mm[keep] @ X[:, :2].T + X[:, 2])
        red = 2 * int(keep.sum()) - 6
        sigma = math.sqrt(float(np.sum(res * res)) / red) if red > 0 else 0.0
        limit = max(residual_limit_px, 3.0 * sigma * math.sqrt(2))
        if loo[worst] <= limit:
            return
        good[worst].flag = f"inconsistent with the other marks (off by {loo[worst]:.2f} px > {limit:.2f} px)"


def detect_fiducials(
    source,
    layout_mm: dict,
    marks,
    pixel_size_um: float | None = None,
    orientation_hint: tuple | None = None,
    residual_limit_px: float = 1.0,
    progress=None,
) -> Detection:
    """Find every mark of the camera's calibrated layout (id → (ξ, η) mm) on `source`.

    `marks`: one MarkSpec (all marks alike), a dict id → MarkSpec, or a learned MarkTemplate.
    `pixel_size_um`: the scan's pixel size if known (scale searched within ±10 %); None guesses
    it from the scan's size (240 mm of film across the shorter side, searched within −40 %/+50 %).
    `orientation_hint` (rotation_deg, mirrored) decides between equally good orientations.
    `progress(fraction, message)` returning False cancels (DetectionCancelled).
    InputError / GeometryError when no arrangement of the layout fits."""
    t0 = time.perf_counter()
    if len(layout_mm) < 3:
        raise InputError("The camera needs at least 3 calibrated fiducials for the detection.")
    specs = _mark_specs(layout_mm, marks)
    if pixel_size_um is not None and not (math.isfinite(pixel_size_um) and pixel_size_um > 0):
        raise InputError(f"The scan's pixel size must be a positive number of µm, not {pixel_size_um!r}.")
    guess = pixel_size_um or 240_000.0 / min(source.width, source.height)
    px_per_mm = 1000.0 / guess
    scale_range = (0.9, 1.1) if pixel_size_um else (0.67, 1.5)
    equals, f = _coarse(source, layout_mm, specs, px_per_mm, scale_range, progress)
    if len(equals) > 1 and len({_key(v) for v in specs.values()}) > 1:
        equals = _kinds_at_full_resolution(source, layout_mm, specs, equals, 2.5 * f + 3.0)
    rot, mirrored = next(iter(equals))
    if orientation_hint is not None and tuple(orientation_hint) in equals:
        rot, mirrored = tuple(orientation_hint)
    S = equals[(rot, mirrored)]
    others = [o for o in equals if o != (rot, mirrored)]
    scale = math.sqrt(abs(np.linalg.det(S[:, :2])))  # full px per mm, measured
    temps = {}
    out = []
    search = 2.5 * f + 3.0
    for n, k in enumerate(layout_mm):
        spec = specs[k]
        if _key(spec) not in temps:
            temps[_key(spec)] = render_template(spec, scale) if isinstance(spec, MarkSpec) else spec
        c, r = _project(S, _canvas(np.array([layout_mm[k]], float)))[0]
        out.append(_fine(source, k, float(c), float(r), temps[_key(spec)], search))
        _tick(progress, 0.35 + 0.6 * (n + 1) / len(layout_mm), f"mark {k}")
    check_consistency(out, layout_mm, residual_limit_px)
    good = [m for m in out if m.ok]
    M = np.eye(3)
    if len(good) >= 3:
        X = _affine(
            np.array([layout_mm[m.id] for m in good], float), np.array([(m.col, m.row) for m in good])
        )
        M[:2] = X
    else:
        M[:2] = S @ np.diag([1.0, -1.0, 1.0])
    notes = []
    if others:
        notes.append(
            "The layout and mark kinds look the same turned/mirrored as "
            + ", ".join(f"{o[0]}°{' mirrored' if o[1] else ''}" for o in others)
            + ": the ids follow the orientation chosen; check them (Turn / Mirror ids)."
        )
    full = getattr(source, "full_reads_px", 0)
    return Detection(out, M, rot, mirrored, others, f, time.perf_counter() - t0, full, notes)
