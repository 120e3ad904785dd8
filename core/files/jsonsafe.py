"""JSON-safe values: what every report, summary and ``to_dict`` of the core writes as JSON."""

from __future__ import annotations

import math

import numpy as np


def sanitize(obj):
    """Replace NaN/inf by None and numpy scalars by Python numbers, recursively (dicts,
    lists, tuples → lists, numpy arrays → lists); anything else unchanged."""
    if isinstance(obj, dict):
        return {k: sanitize(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [sanitize(v) for v in obj]
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        f = float(obj)
        return f if math.isfinite(f) else None
    if isinstance(obj, np.ndarray):
        return sanitize(obj.tolist())
    return obj
