"""Strict, bounded reading of the text files a user hands the plugin (JSON and CSV).

One layer for every reader (project, camera JSON, push-broom metadata, fiducial / GCP /
distortion CSV, Georeferencer `.points`), so that all of them treat bad bytes alike and
every problem becomes the reader's own error class (core/errors.py) naming the file and
the place — never a Python exception of the standard library:

- bytes are UTF-8; a UTF-8 byte-order mark is accepted (and skipped) everywhere; a byte
  that is not UTF-8 is reported with its offset in the file (counted from 0, BOM included);
- JSON is parsed with NaN / Infinity refused and nesting deeper than ``MAX_JSON_DEPTH``
  refused; a number beyond a float's range (``1e400``, an integer of 400 digits) becomes
  ±inf, which every field check refuses naming the field (`find_non_finite` finds them in
  free-form parts); text holding a lone surrogate (not a character) is refused;
- a file larger than ``MAX_FILE_BYTES`` is refused before it is read;
- CSV cells may be as long as the file (no 128 KiB ``csv`` limit) and a CSV syntax error
  names its line.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import sys

MAX_FILE_BYTES = 256 * 1024 * 1024
"""Largest text file read (256 MiB): far beyond any project, camera, metadata or point file."""

MAX_JSON_DEPTH = 64
"""Deepest nesting of JSON arrays / objects accepted (the formats need 5 levels)."""

UTF8_BOM = b"\xef\xbb\xbf"

csv.field_size_limit(min(sys.maxsize, 2**31 - 1))  # one cell may be as long as the file


def read_bytes(path: str, what: str, error: type[Exception]) -> bytes:
    """The bytes of `path` (a `what`, e.g. "camera file"); `error` when missing, unreadable
    or larger than MAX_FILE_BYTES."""
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise error(f"{_cap(what)} {path} does not exist; choose an existing file") from None
    except IsADirectoryError:
        raise error(f"{_cap(what)} {path} is a folder, not a file; choose a file") from None
    except OSError as exc:
        raise error(f"Cannot read {what} {path}: {exc.strerror or exc}") from None
    if len(data) > MAX_FILE_BYTES:
        raise error(
            f"{_cap(what)} {path} is larger than {MAX_FILE_BYTES // (1024 * 1024)} MiB; "
            "it is not a file of this kind"
        )
    return data


def decode_text(data: bytes, path: str, what: str, error: type[Exception]) -> str:
    """UTF-8 text of `data` (a leading BOM skipped); `error` naming the first bad byte's offset."""
    skip = len(UTF8_BOM) if data.startswith(UTF8_BOM) else 0
    try:
        return data[skip:].decode("utf-8")
    except UnicodeDecodeError as exc:
        offset = exc.start + skip
        raise error(
            f"{_cap(what)} {path} is corrupt: byte {offset} (0x{data[offset]:02x}) is not UTF-8 "
            "text; save the file with UTF-8 encoding"
        ) from None


def read_text(path: str, what: str, error: type[Exception]) -> str:
    """`read_bytes` + `decode_text`."""
    return decode_text(read_bytes(path, what, error), path, what, error)


class _BadNumberError(ValueError):
    pass


def _parse_constant(name: str):
    raise _BadNumberError(f"{name} is not a number JSON allows; write a finite number")


def _parse_int(text: str) -> int | float:
    """An integer, or ±inf when it is beyond a float's range (every reader needs floats): the
    readers' field checks then name the field ("… must be a finite number")."""
    digits = len(text.lstrip("-"))
    if digits > 400:
        return -math.inf if text.startswith("-") else math.inf
    v = int(text)
    if digits > 300:
        try:
            float(v)
        except OverflowError:
            return -math.inf if v < 0 else math.inf
    return v


def _short(text: str) -> str:
    return text if len(text) <= 24 else f"{text[:10]}…{text[-6:]}"


def _bad_text(s: str) -> str | None:
    """Why the JSON string `s` cannot be used (a lone surrogate), or None."""
    try:
        s.encode("utf-8")
    except UnicodeEncodeError as exc:
        return f"holds a lone surrogate (\\u{ord(s[exc.start]):04x}), which is not a character"
    return None


def _check_tree(doc, limit: int) -> str | None:
    """What is wrong with the parsed `doc` (nesting deeper than `limit`, a lone surrogate), or
    None; iterative, so a deep document cannot overflow the stack."""
    stack = [(doc, 1)]
    while stack:
        v, d = stack.pop()
        if isinstance(v, str):
            bad = _bad_text(v)
            if bad:
                return f"the text {_short(ascii(v)[1:-1])} {bad}"
            continue
        if isinstance(v, dict):
            children = list(v.keys()) + list(v.values())
        elif isinstance(v, list):
            children = v
        else:
            continue
        if d > limit:
            return f"it is nested too deeply (more than {limit} levels of [ and {{)"
        stack.extend((c, d + 1) for c in children if isinstance(c, (dict, list, str)))
    return None


def parse_json(text: str, path: str, what: str, error: type[Exception]):
    """The JSON document in `text`; `error` for invalid JSON (line, column), NaN / Infinity,
    numbers beyond a float's range and nesting deeper than MAX_JSON_DEPTH."""
    try:
        doc = json.loads(text, parse_constant=_parse_constant, parse_int=_parse_int)
    except json.JSONDecodeError as exc:
        raise error(
            f"{_cap(what)} {path} is corrupt: invalid JSON at line {exc.lineno}, column {exc.colno} "
            f"({exc.msg})"
        ) from None
    except _BadNumberError as exc:
        raise error(f"{_cap(what)} {path} is corrupt: {exc}") from None
    except RecursionError:
        raise error(
            f"{_cap(what)} {path} is corrupt: it is nested too deeply "
            f"(more than {MAX_JSON_DEPTH} levels of [ and {{)"
        ) from None
    except ValueError as exc:
        raise error(f"{_cap(what)} {path} is corrupt: {exc}") from None
    problem = _check_tree(doc, MAX_JSON_DEPTH)
    if problem:
        raise error(f"{_cap(what)} {path} is corrupt: {problem}")
    return doc


def find_non_finite(doc, where: str = "") -> str | None:
    """The JSON path (``a.b[2]``) of the first number in `doc` that is not finite, or None."""
    stack = [(doc, where)]
    while stack:
        v, w = stack.pop()
        if isinstance(v, float) and not math.isfinite(v):
            return w or "the document"
        if isinstance(v, dict):
            stack.extend((x, f"{w}.{k}" if w else str(k)) for k, x in reversed(list(v.items())))
        elif isinstance(v, list):
            stack.extend((x, f"{w}[{i}]") for i, x in reversed(list(enumerate(v))))
    return None


def _cap(what: str) -> str:
    return what[:1].upper() + what[1:]


def load_json(path: str, what: str, error: type[Exception]):
    """`read_text` + `parse_json`."""
    return parse_json(read_text(path, what, error), path, what, error)


def csv_rows(text: str, delimiter: str, name: str, first_line: int, error: type[Exception]):
    """Yield (line number, cells) of the CSV `text` whose first line is line `first_line`
    of the file `name`; a CSV syntax error raises `error` naming the line."""
    reader = csv.reader(io.StringIO(text), delimiter=delimiter)
    while True:
        try:
            cells = next(reader)
        except StopIteration:
            return
        except csv.Error as exc:
            raise error(f"{name} line {first_line - 1 + reader.line_num}: not valid CSV ({exc})") from None
        yield first_line - 1 + reader.line_num, cells


def display_name(path: str) -> str:
    """The file name shown in messages about one line of a file."""
    return os.path.basename(path) or path
