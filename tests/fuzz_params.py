"""Parameter fuzzing of the algorithms' core entry points (used by tests/core/test_fuzz_params.py).

`ortho_kwargs(rnd)`: random keyword arguments for `core.ortho.plan_orthorectify` — each
one valid, out of range, of the wrong kind, non-finite or absurd; `fit_kwargs(rnd)`: the
same for the RPC fits' height range, order and regularization.
"""

from __future__ import annotations

import math
import random

NUMBERS = [0, -1, 1, 0.5, 1e-9, 1e9, 1e300, -1e300, math.nan, math.inf, -math.inf, 2**63]


def _pick(rnd: random.Random, valid: list, bad: list):
    return rnd.choice(valid) if rnd.random() < 0.6 else rnd.choice(bad)


def ortho_kwargs(rnd: random.Random, centre: tuple[float, float]) -> dict:
    """Arguments for `plan_orthorectify` besides the paths (scene centre in EPSG:23700)."""
    x, y = centre
    boxes = [
        None,
        (x - 100, y - 80, x + 100, y + 80),  # inside
        (x - 250, y - 250, x + 250, y + 250),  # around
        (x + 50_000, y + 50_000, x + 50_200, y + 50_200),  # off the image
        (x + 100, y - 80, x - 100, y + 80),  # inverted
        (x, y, x, y),  # empty
        (x - 1e9, y - 1e9, x + 1e9, y + 1e9),  # huge
        (math.nan, y, x, y + 1),
        (-math.inf, -math.inf, math.inf, math.inf),
    ]
    kw = {
        "target_crs": _pick(
            rnd, ["EPSG:23700"], ["EPSG:4326", "EPSG:3857", "", "EPSG:99999", "+proj=geocent", "x"]
        ),
        "resolution_m": _pick(rnd, [None, 1.0, 2.5, 5.0], [0.0, -1.0, 1e-6, 1e-3, 1e6, math.nan, math.inf]),
        "bounds": _pick(rnd, boxes[:3], boxes[3:]),
        "resampling": _pick(rnd, ["near", "bilinear", "cubic"], ["", "nearest", "Near", None]),
        "height_mode": _pick(rnd, [None, "auto", "consistent"], ["ellipsoidal", "geoid", "", 5]),
        "dem_missing_height_m": _pick(rnd, [None, 200.0], [math.nan, math.inf, -1e9, 1e9]),
        "nodata": _pick(rnd, [None, 0.0, 255.0], [math.nan, -1.0, 1e300, math.inf]),
        "alpha": rnd.random() < 0.3,
        "cog": rnd.random() < 0.2,
        "overviews": rnd.random() < 0.5,
        "error_threshold_px": _pick(rnd, [None, 0.0, 0.01], [0.05, 0.5, 5.0, -0.1, math.nan, math.inf]),
        "threads": _pick(rnd, [None, 1, 2], [0, -5, 10**9, 2.5]),
        "warp_memory_mb": _pick(rnd, [64, 128], [0, 15, 10**7, -1, 100.5]),
    }
    return {k: v for k, v in kw.items() if rnd.random() < 0.85 or k == "target_crs"}


def fit_kwargs(rnd: random.Random, z_range: tuple[float, float]) -> dict:
    lo, hi = z_range
    ranges = [
        (lo, hi),
        (lo - 500, hi + 500),
        (hi, lo),
        (lo, lo),
        (math.nan, hi),
        (lo, math.inf),
        (-1e7, 1e7),
        (1e300, 2e300),
        (lo - 1e-9, lo),
    ]
    return {
        "height_range": _pick(rnd, ranges[:2], ranges[2:]),
        "order": _pick(rnd, [1, 2, 3], [0, 4, -1, 2.5, 10**6]),
        "regularization": _pick(rnd, [0.0, 1e-6, 1e-3], [-1.0, math.nan, math.inf, 1e300, 1e6]),
    }
