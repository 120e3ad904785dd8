"""The measurement every fast method is accepted by: its deviation from the exact transform.

The exact transform is GDAL's own RPC transformer with the plan's options, output pixel →
source pixel, as the plain command uses it.  It is evaluated at every pixel centre of whole
output rows spread over the grid (:func:`_exact_rows`, ``SAMPLE_POINTS`` transforms); a
candidate method's deviation from it is summarised by :func:`_deviation_stats` and accepted by
one rule, :func:`deviation_acceptable`: the maximum ≤ ``MAX_DEVIATION_PX``.
"""

from __future__ import annotations

import contextvars
import queue
import threading
from contextlib import contextmanager
from typing import Iterator

import numpy as np
from osgeo import gdal

from .inputs import _rpc_transformer, _transform
from .plan import MAX_DEVIATION_PX, OrthoPlan
from .progress import _planning_tick

_SHARED: contextvars.ContextVar[dict | None] = contextvars.ContextVar("shared_transformers", default=None)


@contextmanager
def shared_output_transformer() -> Iterator[None]:
    """Inside the block :func:`_output_transformer` builds one transformer per plan, source and
    options and hands it out again (building one costs 3–15 ms: PROJ and the DEM opened); it is
    freed when the block ends, so no dataset outlives the planning."""
    token = _SHARED.set({})
    try:
        yield
    finally:
        _SHARED.reset(token)


def _output_transformer(plan: OrthoPlan, src_ds: gdal.Dataset) -> gdal.Transformer:
    """The exact transformer the plain command uses: output pixel ↔ source pixel."""
    shared = _SHARED.get()
    key = (id(plan), id(src_ds), tuple(plan.geotransform), plan.target_wkt, tuple(plan.transformer_options))
    if shared is not None and key in shared:
        return shared[key][0]
    tr = _new_output_transformer(plan, src_ds)
    if shared is not None:
        shared[key] = (tr, src_ds)  # the dataset too: the id stays its own while shared
    return tr


def _new_output_transformer(plan: OrthoPlan, src_ds: gdal.Dataset) -> gdal.Transformer:
    dst = gdal.GetDriverByName("MEM").Create("", 1, 1, 1, gdal.GDT_Byte)
    dst.SetGeoTransform(plan.geotransform)
    dst.SetProjection(plan.target_wkt)
    return _rpc_transformer(src_ds, dst, plan.transformer_options)


def _sample_ys(h: int, rows: int) -> np.ndarray:
    """Pixel-centre y of ``rows`` output rows spread over an output of height ``h``."""
    return np.floor((np.arange(rows) + 0.5) / rows * h) + 0.5


def _exact_rows(
    plan: OrthoPlan, src_ds: gdal.Dataset, rows: int
) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Exact source (col, row) at every pixel centre of ``rows`` output rows spread over the
    grid: (exact (w, 2), transform ok (w,), inside the source image (w,)) per row.  In
    ``plan.threads`` threads, each with its own transformer (GDAL's TransformPoints releases the
    GIL), built here; progress and cancel between rows in the calling thread."""
    w, h = plan.size
    ys = _sample_ys(h, rows)
    size = (src_ds.RasterXSize, src_ds.RasterYSize)
    n = max(1, min(int(plan.threads or 1), rows))
    trs = [_output_transformer(plan, src_ds)] + [_new_output_transformer(plan, src_ds) for _ in range(n - 1)]
    out: list = [None] * rows
    if n == 1:
        for i, y in enumerate(ys):
            _planning_tick(i / rows, "verifying the geometry")
            out[i] = _exact_row(trs[0], w, y, size)
        return out
    done: queue.Queue = queue.Queue()
    stop = threading.Event()

    def work(k: int) -> None:
        try:
            for i in range(k, rows, n):
                if stop.is_set():
                    return
                done.put((i, _exact_row(trs[k], w, ys[i], size)))
        except BaseException as e:  # handed to the calling thread
            done.put((-1, e))

    workers = [threading.Thread(target=work, args=(k,), daemon=True) for k in range(n)]
    for t in workers:
        t.start()
    try:
        for count in range(rows):
            _planning_tick(count / rows, "verifying the geometry")
            i, result = done.get()
            if i < 0:
                raise result
            out[i] = result
    finally:
        stop.set()
        for t in workers:
            t.join()
    return out


def _exact_row(tr: gdal.Transformer, w: int, y: float, size: tuple[int, int]) -> tuple:
    exact, ok = _transform(tr, 1, np.column_stack([np.arange(w) + 0.5, np.full(w, y)]))
    inside = ok & (exact[:, 0] >= 0) & (exact[:, 1] >= 0)
    inside &= (exact[:, 0] <= size[0]) & (exact[:, 1] <= size[1])
    return exact, ok, inside


def _deviation_stats(parts: list, rows: int, error_threshold_px: float) -> dict:
    """max / 99.9th percentile / RMS (source px) of the deviations in ``parts``."""
    d = np.concatenate(parts) if parts else np.zeros(0)
    return {
        "error_threshold_px": error_threshold_px,
        "max_px": float(d.max()) if d.size else 0.0,
        "p999_px": float(np.percentile(d, 99.9)) if d.size else 0.0,
        "rms_px": float(np.sqrt((d**2).mean())) if d.size else 0.0,
        "points": int(d.size),
        "rows": rows,
    }


SAMPLE_POINTS = 400_000
"""Exact evaluations spent on verifying a threshold: whole output rows, at least 16 rows."""


def sample_rows(plan: OrthoPlan) -> int:
    """Rows to replay: the SAMPLE_POINTS budget in whole rows, at least 16, at most all."""
    w, h = plan.size
    return int(min(h, max(16, SAMPLE_POINTS // max(w, 1))))


def deviation_acceptable(dev: dict, max_deviation_px: float = MAX_DEVIATION_PX) -> bool:
    """The acceptance rule: the maximum deviation from the exact transform on the sampled
    pixels is ≤ ``max_deviation_px``.

    With GDAL's approximate transformer this needs small thresholds: it tests the
    interpolation only at the middle point of each row segment, and the smooth curvature of
    the mapping and a DEM kink of opposite sign can cancel there (measured on the bench
    scene: max ≈ 0.06 px at -et 0.02, 0.044 px at -et 0.01, 0.030 px at -et 0.005).  The
    DEM-grid method (:func:`choose_dem_grid`) does not have this weakness."""
    return dev["max_px"] <= max_deviation_px


ET_TREND_MARGIN = 1.5
"""After a threshold ``et`` fails with maximum ``d``, the next threshold tried is the largest rung
≤ ``et · max_deviation / d ·`` this margin.  Measured, the deviation shrinks at most about in
proportion to the threshold (tests' scene, Web-Mercator DEM: 0.073 px at -et 0.05, 0.039 at
0.035, 0.028 at 0.018, 0.012 at 0.009) or more slowly (bench 3000 × 2850, EPSG:4326 DEM: 0.169,
0.112 at 0.018, 0.098 at 0.009), so the rungs skipped would fail; the margin keeps a rung
that could still pass."""
