"""Validation helpers of the project readers (core/project/document.py, frame_records.py): each
raises ProjectFileError naming the field ("gcps[3].x is not a number")."""

from __future__ import annotations

import math
import os

from ..errors import InputError, ProjectFileError


def _fail(where: str, problem: str) -> ProjectFileError:
    return ProjectFileError(f"{where} {problem}")


def _obj(value, where: str) -> dict:
    if not isinstance(value, dict):
        raise _fail(where, f"must be a JSON object, found {_kind(value)}")
    return value


def _kind(value) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true/false"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return f"the text {value!r}"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "an object"
    return type(value).__name__


def _keys(d: dict, where: str, required: tuple, optional: tuple) -> None:
    for k in required:
        if k not in d:
            raise _fail(f"{where}.{k}" if where else k, "is missing")
    unknown = [k for k in d if k not in required and k not in optional]
    if unknown:
        known = ", ".join(required + optional)
        raise _fail(
            f"{where}.{unknown[0]}" if where else unknown[0],
            f"is not a field of this format (known fields here: {known}); check its spelling",
        )


def _num(value, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _fail(where, f"is not a number (found {_kind(value)})")
    v = float(value)
    if not math.isfinite(v):
        raise _fail(where, "must be a finite number")
    return v


def _positive(value, where: str) -> float:
    v = _num(value, where)
    if v <= 0:
        raise _fail(where, f"must be greater than 0 (found {v!r})")
    return v


def _int(value, where: str, minimum: int | None = None, maximum: int | None = None) -> int:
    if isinstance(value, float) and not math.isfinite(value):
        raise _fail(where, "must be a finite number")
    if isinstance(value, bool) or not (
        isinstance(value, int) or (isinstance(value, float) and value == int(value))
    ):
        raise _fail(where, f"is not a whole number (found {_kind(value)})")
    v = int(value)
    if minimum is not None and v < minimum:
        raise _fail(where, f"must be at least {minimum} (found {v})")
    if maximum is not None and v > maximum:
        raise _fail(where, f"must be at most {maximum} (found {v})")
    return v


MAX_IMAGE_PX = 2**31 - 1
"""Largest scan width / height (GDAL's raster size limit)."""
MAX_ITERATIONS = 10_000


def _bool(value, where: str) -> bool:
    if not isinstance(value, bool):
        raise _fail(where, f"must be true or false (found {_kind(value)})")
    return value


def _text(value, where: str, allow_empty: bool = False) -> str:
    if not isinstance(value, str):
        raise _fail(where, f"must be text (found {_kind(value)})")
    if not allow_empty and not value.strip():
        raise _fail(where, "must not be empty")
    return value


def _grid_name(value, where: str) -> str:
    """A geoid grid file name or path (core.geodesy.check_grid_name: no PROJ syntax)."""
    from ..geodesy import check_grid_name

    try:
        return check_grid_name(_text(value, where))
    except InputError as exc:
        raise _fail(where, "must be a grid file name or path: " + str(exc)) from None


def _choice(value, where: str, choices: tuple):
    if value not in choices:
        raise _fail(where, f"must be one of {', '.join(repr(c) for c in choices)} (found {value!r})")
    return value


def _pair(value, where: str) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise _fail(where, f"must be a list of two numbers (found {_kind(value)})")
    return (_num(value[0], f"{where}[0]"), _num(value[1], f"{where}[1]"))


def _num_list(value, where: str) -> list[float]:
    if not isinstance(value, (list, tuple)):
        raise _fail(where, f"must be a list of numbers (found {_kind(value)})")
    return [_num(v, f"{where}[{i}]") for i, v in enumerate(value)]


def _to_disk_path(path: str | None, base_dir: str) -> str | None:
    """Absolute in-memory path → path relative to the project folder, '/' separators."""
    if path is None:
        return None
    absolute = os.path.abspath(os.path.join(base_dir, path))
    try:
        rel = os.path.relpath(absolute, base_dir)
    except ValueError:  # other drive on Windows: keep absolute
        rel = absolute
    return rel.replace(os.sep, "/")


def _path_text(value, where: str) -> str:
    value = _text(value, where)
    if "\x00" in value:
        raise _fail(where, "is not a valid path: it holds a NUL character")
    return value


def _from_disk_path(path: str | None, base_dir: str) -> str | None:
    if path is None:
        return None
    return os.path.normpath(os.path.join(base_dir, path.replace("/", os.sep)))
