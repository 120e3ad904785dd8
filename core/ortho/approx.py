"""GDAL's approximate transformer ``-et``, replayed and verified (the fallback method).

``GDALApproxTransform`` transforms the first, middle and last point of a row of output pixels
exactly and accepts the linear interpolation when ``|Δcol| + |Δrow|`` at the middle point is ≤
the threshold, else halves the row.  Tested only at middle points, the mapping's curvature and
a DEM kink can cancel there, so :func:`approximation_deviation` replays GDAL's algorithm on
whole output rows (for every chunk width the warper may use) against the exact transformer and
:func:`choose_error_threshold` lowers the threshold until the maximum is ≤ 0.05 px, jumping by
the measured trend and giving up after a few replays (``-et 0``, the exact transform, at once if
none passes: the planning must not cost more than it saves).  This is the method for DEMs in
another CRS than the target, or when a threshold is asked (``error_threshold_px``).
"""

from __future__ import annotations

import numpy as np
from osgeo import gdal

from .inputs import open_raster
from .plan import MAX_DEVIATION_PX, OrthoPlan
from .progress import _planning_stage, _planning_tick
from .verify import ET_TREND_MARGIN, _deviation_stats, _exact_rows, deviation_acceptable, sample_rows


def _approx_row(xs: np.ndarray, exact: np.ndarray, max_error: float) -> np.ndarray:
    """Replay GDALApproxTransform (GDAL 3.x) on one row: ``xs`` the destination x of each
    point, ``exact`` (n, 2) the exact source (col, row) of each; returns what GDAL's
    approximate transformer returns for the row."""
    n = len(xs)
    out = exact.copy()
    if max_error <= 0.0 or n <= 5:
        return out
    stack = [(0, n)]
    while stack:
        i0, m = stack.pop()
        mid = (m - 1) // 2
        s, c, e = i0, i0 + mid, i0 + m - 1
        slope = (exact[e] - exact[s]) / (xs[e] - xs[s])
        err = np.abs(exact[s] + slope * (xs[c] - xs[s]) - exact[c]).sum()
        if err > max_error:
            # first half: [i0, i0 + mid) ; second half: [i0 + mid, i0 + m)
            if mid > 5:
                stack.append((i0, mid))
            if m - mid > 5:
                stack.append((i0 + mid, m - mid))
            # halves of ≤ 5 points are transformed exactly: `out` already holds exact values
        else:
            seg = slice(s, e + 1)
            out[seg] = exact[s] + np.outer(xs[seg] - xs[s], slope)
    return out


def chunk_widths(width: int, min_width: int = 512, levels: int = 4) -> list[int]:
    """Output chunk widths the warper may use: it halves the destination window until a
    chunk fits the warp memory, so widths are W, W/2, W/4, … (``levels`` of them)."""
    widths = [width]
    while len(widths) < levels and widths[-1] // 2 >= min_width:
        widths.append((widths[-1] + 1) // 2)
    return widths


def _approx_rows(xs: np.ndarray, exact: np.ndarray, max_error: float) -> np.ndarray:
    """:func:`_approx_row` on many rows at once (``exact`` (rows, n, 2)), all segments of one
    halving level in one array operation: the same arithmetic, so the same numbers, 2–7× faster
    than the per-row loop (bench 3000 × 2850, EPSG:4326 DEM, 127 rows: 0.17–0.27 s CPU per
    threshold against 0.5–1.7 s, the exact rows themselves 0.5 s)."""
    out = exact.copy()
    nrows, n = exact.shape[:2]
    if max_error <= 0.0 or n <= 5 or nrows == 0:
        return out
    rr = np.arange(nrows)
    i0 = np.zeros(nrows, dtype=np.int64)
    m = np.full(nrows, n, dtype=np.int64)
    while rr.size:
        mid = (m - 1) // 2
        s, c, e = i0, i0 + mid, i0 + m - 1
        es, ec, ee = exact[rr, s], exact[rr, c], exact[rr, e]
        slope = (ee - es) / (xs[e] - xs[s])[:, None]
        err = np.abs(es + slope * (xs[c] - xs[s])[:, None] - ec).sum(axis=1)
        bad = err > max_error
        good = ~bad
        if good.any():
            length = m[good]
            seg = np.repeat(np.arange(int(good.sum())), length)
            offset = np.arange(int(length.sum())) - np.repeat(np.cumsum(length) - length, length)
            s_good = s[good][seg]
            cols = s_good + offset
            out[rr[good][seg], cols] = es[good][seg] + (xs[cols] - xs[s_good])[:, None] * slope[good][seg]
        b_rr, b_i0, b_m, b_mid = rr[bad], i0[bad], m[bad], mid[bad]
        first, second = b_mid > 5, (b_m - b_mid) > 5  # halves of ≤ 5 points stay exact
        rr = np.concatenate([b_rr[first], b_rr[second]])
        i0 = np.concatenate([b_i0[first], (b_i0 + b_mid)[second]])
        m = np.concatenate([b_mid[first], (b_m - b_mid)[second]])
    return out


def _deviation(rows_data, width: int, error_threshold_px: float) -> dict:
    """GDAL's approximate transformer at ``error_threshold_px`` replayed on the exact rows of
    :func:`_exact_rows`, for every chunk width the warper may use: the deviation's statistics."""
    xs = np.arange(width) + 0.5
    parts = []
    if not rows_data:
        return _deviation_stats(parts, 0, error_threshold_px)
    exact = np.stack([r[0] for r in rows_data])
    ok = np.stack([r[1] for r in rows_data])
    inside = np.stack([r[2] for r in rows_data])
    chunks = [(cw, start) for cw in chunk_widths(width) for start in range(0, width, cw)]
    for i, (cw, start) in enumerate(chunks):
        _planning_tick(i / len(chunks), "verifying the geometry")
        seg = slice(start, min(start + cw, width))
        rows = ok[:, seg].all(axis=1)  # GDAL falls back to the exact transform when an end point fails
        if not rows.any():
            continue
        ex = exact[rows, seg]
        diff = _approx_rows(xs[seg], ex, error_threshold_px) - ex
        d = np.hypot(diff[..., 0], diff[..., 1])[inside[rows, seg]]
        if d.size:
            parts.append(d)
    return _deviation_stats(parts, len(rows_data), error_threshold_px)


def approximation_deviation(
    plan: OrthoPlan, src_ds: gdal.Dataset | None = None, rows: int | None = None
) -> dict:
    """Measured deviation (source pixels) of GDAL's approximate transformer at
    ``plan.error_threshold_px`` from the exact transformer, on ``rows`` whole output rows.

    Each row is split as the warper's chunks may split it (:func:`chunk_widths`) and GDAL's
    algorithm is replayed on every piece against the exact ``GenImgProjTransformer``
    evaluated at every pixel centre of the row (pixels whose exact position falls outside
    the source image are not counted: they are nodata in both)."""
    src_ds = src_ds or open_raster(plan.source_path)
    rows = rows or sample_rows(plan)
    with _planning_stage(0.0, 0.8):
        rows_data = _exact_rows(plan, src_ds, rows)
    with _planning_stage(0.8, 1.0):
        return _deviation(rows_data, plan.size[0], plan.error_threshold_px)


ERROR_THRESHOLD_LADDER_PX = (0.05, 0.035, 0.025, 0.018, 0.0125, 0.009, 0.00625, 0.0045, 0.003, 0.002)


ET_MAX_VERIFICATIONS = 3
"""At most this many thresholds of the ladder are replayed.  The verification then costs the
exact sample rows (SAMPLE_POINTS transforms: ≈ 1 % of the plain command's at 6000 × 5700 px) and
≤ 3 replays (:func:`_approx_rows`, each ≈ 0.3–0.5 × the rows' time on the bench at 3000 × 2850);
the old search replayed all 10 rungs, row by row in Python, when none passed."""


def choose_error_threshold(
    plan: OrthoPlan,
    src_ds: gdal.Dataset | None = None,
    max_deviation_px: float = MAX_DEVIATION_PX,
    rows: int | None = None,
    rows_data: list | None = None,
) -> tuple[float, dict]:
    """The largest ``-et`` of ``ERROR_THRESHOLD_LADDER_PX`` whose measured deviation from the
    exact transform on the sampled rows passes :func:`deviation_acceptable`; 0 (the exact
    transformer) if none does.  The search is bounded (issue 12: the planning must not cost
    more than it saves): after a failure it jumps to the largest rung the measured trend lets
    pass (``ET_TREND_MARGIN``), stops when no rung can (the next would be below the ladder, or
    the deviation did not shrink with the threshold) and after ``ET_MAX_VERIFICATIONS``
    replays; then the exact transform is used at once.  ``plan.method_reason`` says why,
    ``plan.verifications`` counts the replays.  ``rows_data``: the exact sample rows already
    computed (:func:`_exact_rows`)."""
    src_ds = src_ds or open_raster(plan.source_path)
    if rows_data is None:
        with _planning_stage(0.0, 0.6):
            rows_data = _exact_rows(plan, src_ds, rows or sample_rows(plan))
    ladder = ERROR_THRESHOLD_LADDER_PX
    tried: list[str] = []
    k, prev = 0, None
    why = ""
    plan.verifications = 0
    while True:
        et = ladder[k]
        n = ET_MAX_VERIFICATIONS
        with _planning_stage(0.6 + 0.4 * plan.verifications / n, 0.6 + 0.4 * (plan.verifications + 1) / n):
            dev = _deviation(rows_data, plan.size[0], et)
        plan.verifications += 1
        if deviation_acceptable(dev, max_deviation_px):
            plan.error_threshold_px = et
            plan.method_reason = (
                f"-et {et:g} px verified at max {dev['max_px']:.4f} px ≤ {max_deviation_px:g} px"
            )
            if tried:
                plan.method_reason += f" (larger thresholds: {'; '.join(tried)})"
            return et, dev
        d = dev["max_px"]
        tried.append(f"-et {et:g}: max {d:.4f} px")
        if prev is not None and d > 0.9 * prev[1] and et < 0.75 * prev[0]:
            why = "the deviation does not shrink with the threshold"
            break
        prev = (et, d)
        limit = et * max_deviation_px / d * ET_TREND_MARGIN
        nxt = [j for j in range(k + 1, len(ladder)) if ladder[j] <= limit]
        if not nxt:
            why = "by the measured trend no smaller threshold of the ladder can pass"
            break
        if plan.verifications >= ET_MAX_VERIFICATIONS:
            why = f"{ET_MAX_VERIFICATIONS} thresholds measured (the planning's bound)"
            break
        k = nxt[0]
    plan.error_threshold_px = 0.0
    plan.method_reason = (
        f"no -et verified ≤ {max_deviation_px:g} px ({'; '.join(tried)}); {why}: the exact transform at once"
    )
    return 0.0, _deviation_stats([], 0, 0.0)
