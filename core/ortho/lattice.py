"""Helpers of the per-pixel method's node lattice (core/ortho/pixelmap.py): transforms in batches
that report progress, every second node, linear interpolation from every second node to all."""

from __future__ import annotations

import numpy as np
from osgeo import gdal

from .demgrid import NODE_BATCH_POINTS
from .inputs import _transform
from .progress import _planning_tick


def _batched(tr: gdal.Transformer, pts: np.ndarray, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    """Output → source through ``tr`` in batches of NODE_BATCH_POINTS, the planning's progress
    moving from ``lo`` to ``hi`` (and a cancel seen) between them."""
    out, ok = np.empty((len(pts), 2)), np.empty(len(pts), dtype=bool)
    for i in range(0, len(pts), NODE_BATCH_POINTS):
        _planning_tick(lo + (hi - lo) * i / len(pts), "the per-pixel map")
        out[i : i + NODE_BATCH_POINTS], ok[i : i + NODE_BATCH_POINTS] = _transform(
            tr, 1, pts[i : i + NODE_BATCH_POINTS]
        )
    return out, ok


def _every_second(n: int) -> np.ndarray:
    """Node indices 0, 2, 4, … and the last one."""
    idx = np.arange(0, n, 2)
    return idx if idx[-1] == n - 1 else np.append(idx, n - 1)


def _upsample(a: np.ndarray, cj: np.ndarray, ci: np.ndarray, ny: int, nx: int) -> np.ndarray:
    """Linear interpolation of ``a`` (…, len(cj), len(ci), 2), given at the nodes ``cj`` × ``ci``,
    to every node (…, ny, nx, 2)."""

    def along(arr: np.ndarray, given: np.ndarray, n: int, axis: int) -> np.ndarray:
        k = np.clip(np.searchsorted(given, np.arange(n), side="right") - 1, 0, len(given) - 2)
        w = (np.arange(n) - given[k]) / (given[k + 1] - given[k])
        shape = [1] * arr.ndim
        shape[axis] = n
        lo, hi = np.take(arr, k, axis=axis), np.take(arr, k + 1, axis=axis)
        return lo + w.reshape(shape) * (hi - lo)

    return along(along(a, cj, ny, a.ndim - 3), ci, nx, a.ndim - 2)
