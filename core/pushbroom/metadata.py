"""Read, validate and write push-broom scene metadata (JSON, docs/pushbroom-format.md).

`read_pushbroom(path)` / `pushbroom_from_dict(doc)` return a `core.pushbroom.PushbroomModel`;
every problem raises `SensorModelError` naming the offending key and the fix.
"""

from __future__ import annotations

import json
import math
import os
from typing import Any

import numpy as np

from ..errors import SensorModelError
from ..files import textfiles as fileio
from .model import Attitude, Ephemeris, LinearArray, PushbroomModel, parse_utc

FORMAT_NAME = "rpcortho-pushbroom"
FORMAT_VERSION = 1


def _get(d: Any, key: str, where: str, kind=None, required: bool = True, default=None):
    if not isinstance(d, dict):
        raise SensorModelError(f"{where} must be a JSON object")
    if key not in d:
        if required:
            raise SensorModelError(f"missing key '{where}.{key}'; see docs/pushbroom-format.md")
        return default
    v = d[key]
    if kind is float:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise SensorModelError(f"'{where}.{key}' must be a finite number, got {_short(v)}")
        return float(v)
    if kind is int:
        if (
            isinstance(v, bool)
            or not isinstance(v, (int, float))
            or (isinstance(v, float) and not math.isfinite(v))
            or v != int(v)
        ):
            raise SensorModelError(f"'{where}.{key}' must be an integer, got {_short(v)}")
        if abs(v) > MAX_INT:
            raise SensorModelError(f"'{where}.{key}' is too large ({_short(v)}; at most {MAX_INT})")
        return int(v)
    if kind is not None and not isinstance(v, kind):
        raise SensorModelError(f"'{where}.{key}' has the wrong type ({type(v).__name__})")
    return v


MAX_INT = 2**31 - 1
"""Largest integer field (line / sample / detector counts, interpolation points)."""


def _short(v) -> str:
    text = repr(v)
    return text if len(text) <= 40 else text[:30] + "…"


def _vec3(v, where: str) -> list:
    if (
        not isinstance(v, (list, tuple))
        or len(v) != 3
        or not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v)
    ):
        raise SensorModelError(f"'{where}' must be a list of 3 finite numbers [x, y, z], got {_short(v)}")
    return [float(x) for x in v]


def _timing_from(doc: dict):
    """(epoch, first line time s, line period s, line times s or None) of ``timing``."""
    timing = _get(doc, "timing", "$", dict)
    epoch = parse_utc(_get(timing, "epoch_utc", "timing", str))
    first = _get(timing, "first_line_time_s", "timing", float, required=False, default=0.0)
    line_times = None
    if "line_times_s" in timing:
        raw = _get(timing, "line_times_s", "timing", list)
        if not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in raw):
            raise SensorModelError("'timing.line_times_s' must be a list of numbers (s after the epoch)")
        line_times = np.array(raw, dtype=float)
        period = 1.0  # replaced by the table's mean period
    elif "line_period_s" in timing:
        period = _get(timing, "line_period_s", "timing", float)
    elif "line_rate_hz" in timing:
        rate = _get(timing, "line_rate_hz", "timing", float)
        if rate <= 0:
            raise SensorModelError("'timing.line_rate_hz' must be > 0")
        period = 1.0 / rate
    else:
        raise SensorModelError(
            "give 'timing.line_period_s' (or 'timing.line_rate_hz' or 'timing.line_times_s')"
        )
    if period <= 0:
        raise SensorModelError("'timing.line_period_s' must be > 0")
    return epoch, first, period, line_times


def _array_from(doc: dict) -> LinearArray:
    """The linear array of ``sensor`` (IFOV in µrad or focal length + detector pitch)."""
    sensor = _get(doc, "sensor", "$", dict)
    ifov_urad = _get(sensor, "ifov_urad", "sensor", float, required=False)
    return LinearArray(
        detectors=_get(sensor, "detectors", "sensor", int),
        ifov_rad=None if ifov_urad is None else ifov_urad * 1e-6,
        focal_length_mm=_get(sensor, "focal_length_mm", "sensor", float, required=False),
        detector_pitch_um=_get(sensor, "detector_pitch_um", "sensor", float, required=False),
        centre_detector=_get(sensor, "centre_detector", "sensor", float, required=False),
        along_track_angle_rad=math.radians(
            _get(sensor, "along_track_angle_deg", "sensor", float, required=False, default=0.0)
        ),
    )


def _ephemeris_from(doc: dict) -> Ephemeris:
    """The ``ephemeris`` samples (ECEF position m, velocity m/s at t s)."""
    eph = _get(doc, "ephemeris", "$", dict)
    _check_method(eph, "ephemeris")
    eph_samples = _get(eph, "samples", "ephemeris", list)
    if not eph_samples:
        raise SensorModelError("'ephemeris.samples' is empty")
    t_e, pos, vel = [], [], []
    for i, s in enumerate(eph_samples):
        w = f"ephemeris.samples[{i}]"
        t_e.append(_get(s, "t_s", w, float))
        pos.append(_vec3(_get(s, "position_m", w), w + ".position_m"))
        vel.append(_vec3(_get(s, "velocity_m_s", w), w + ".velocity_m_s"))
    return Ephemeris(
        np.array(t_e), np.array(pos), np.array(vel), points=_get(eph, "points", "ephemeris", int, False, 8)
    )


def _attitude_from(doc: dict) -> Attitude:
    """The ``attitude`` samples (roll, pitch, yaw in degrees at t s) as radians."""
    att = _get(doc, "attitude", "$", dict)
    _check_method(att, "attitude")
    att_samples = _get(att, "samples", "attitude", list)
    if not att_samples:
        raise SensorModelError("'attitude.samples' is empty")
    t_a, ang = [], []
    for i, s in enumerate(att_samples):
        w = f"attitude.samples[{i}]"
        t_a.append(_get(s, "t_s", w, float))
        ang.append([_get(s, k, w, float) for k in ("roll_deg", "pitch_deg", "yaw_deg")])
    ang = np.radians(np.array(ang))
    return Attitude(
        np.array(t_a), ang[:, 0], ang[:, 1], ang[:, 2], points=_get(att, "points", "attitude", int, False, 4)
    )


def pushbroom_from_dict(doc: dict) -> PushbroomModel:
    """Validate a metadata document (already parsed JSON) and build the LOS model."""
    if not isinstance(doc, dict):
        raise SensorModelError("push-broom metadata must be a JSON object")
    fmt = doc.get("format")
    if fmt != FORMAT_NAME:
        raise SensorModelError(
            f"'format' must be '{FORMAT_NAME}', got {fmt!r}; is this a push-broom metadata file?"
        )
    version = _get(doc, "version", "$", int)
    if version > FORMAT_VERSION:
        raise SensorModelError(
            f"metadata version {version} is newer than this plugin reads ({FORMAT_VERSION}); "
            "update the plugin"
        )
    image = _get(doc, "image", "$", dict)
    lines = _get(image, "lines", "image", int)
    samples = _get(image, "samples", "image", int)

    epoch, first, period, line_times = _timing_from(doc)
    array = _array_from(doc)
    align = _get(doc, "alignment_deg", "$", dict, required=False, default={})
    alignment = tuple(
        math.radians(_get(align, k, "alignment_deg", float, required=False, default=0.0))
        for k in ("roll", "pitch", "yaw")
    )

    ephemeris = _ephemeris_from(doc)
    attitude = _attitude_from(doc)
    mission = doc.get("mission", {}) if isinstance(doc.get("mission", {}), dict) else {}
    name = " ".join(str(mission[k]) for k in ("satellite", "sensor", "scene_id") if k in mission)
    return PushbroomModel(
        lines=lines,
        samples=samples,
        epoch=epoch,
        first_line_time_s=first,
        line_period_s=period,
        sensor=array,
        ephemeris=ephemeris,
        attitude=attitude,
        alignment_rad=alignment,
        name=name,
        line_times_s=line_times,
    )


def _check_method(d: dict, where: str) -> None:
    method = d.get("interpolation", "lagrange")
    if method != "lagrange":
        raise SensorModelError(f"'{where}.interpolation' must be 'lagrange' (got {method!r})")


def read_pushbroom(path: str) -> PushbroomModel:
    """Read and validate a push-broom metadata JSON file."""
    if not os.path.isfile(path):
        raise SensorModelError(f"push-broom metadata file not found: {path}")
    doc = fileio.load_json(path, "push-broom metadata file", SensorModelError)
    try:
        return pushbroom_from_dict(doc)
    except SensorModelError as exc:
        raise SensorModelError(f"{path}: {exc}") from None


def write_pushbroom(doc: dict, path: str, overwrite: bool = False) -> None:
    """Write a metadata document as JSON (validated first). Refuses to overwrite unless asked."""
    pushbroom_from_dict(doc)
    if os.path.exists(path) and not overwrite:
        raise SensorModelError(f"{path} exists; choose another name or allow overwriting")
    from ..files.tempfiles import write_atomically  # atomic, fsynced; no partial file at `path`

    try:
        write_atomically(os.path.abspath(path), json.dumps(doc, indent=1).encode("utf-8"))
    except OSError as exc:
        raise SensorModelError(
            f"Cannot write {path}: {exc.strerror or exc}; nothing was written there."
        ) from None
