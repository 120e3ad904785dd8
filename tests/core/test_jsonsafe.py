"""core.files.jsonsafe.sanitize: the one JSON-safety pass of the reports and of the RPC refinement."""

from __future__ import annotations

import json
import math

import numpy as np

from core.files import sanitize


def test_sanitize_gives_strict_json_with_the_same_numbers():
    doc = {
        "rms_px": np.float32(0.25),
        "nan": float("nan"),
        "inf": np.float64(-np.inf),
        "n": np.int64(7),
        "ok": np.bool_(True),
        "grid": np.array([[1.5, np.nan], [3.0, 4.0]]),
        "points": ({"dcol_px": np.float64(-0.125)},),
        "name": "scan.tif",
        "none": None,
    }
    out = sanitize(doc)
    text = json.dumps(out, allow_nan=False)  # raises on a NaN left behind
    back = json.loads(text)
    assert back == {
        "rms_px": 0.25,
        "nan": None,
        "inf": None,
        "n": 7,
        "ok": True,
        "grid": [[1.5, None], [3.0, 4.0]],
        "points": [{"dcol_px": -0.125}],
        "name": "scan.tif",
        "none": None,
    }
    assert type(out["n"]) is int and type(out["ok"]) is bool and type(out["rms_px"]) is float
    assert math.isnan(doc["nan"])  # the input is left as it was


def test_the_report_and_the_refinement_use_the_same_sanitizer():
    from core.report import sanitize as report_sanitize
    from core.rpc import refine

    assert report_sanitize is sanitize
    assert refine.sanitize is sanitize
