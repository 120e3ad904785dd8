"""Mutation fuzzing of the plugin's readers and parameters (used by tests/*/test_fuzz_*.py).

Every case starts from a valid document (the example project, a camera file, a CSV, a
`.points` file, push-broom metadata) and applies a few random mutations — on the parsed
tree (delete a key, change a type, put in huge / tiny / non-finite numbers, nest deeply,
add unknown keys) and on the bytes (truncate, BOMs, non-UTF-8 bytes, number tokens JSON
refuses, random bytes, huge cells). The random choices come from a `random.Random` that
hypothesis draws (derandomized: the same cases on every run), so a failure shrinks to a
short mutation list and replays.

`run_case(kind, fn)` calls `fn()` and lets only the project's own errors
(`core.OrientationError`) through as an expected outcome; any other exception fails the
case. `COUNTS` tallies cases per kind and outcome ("ok" / "error") for the summary.
"""

from __future__ import annotations

import collections
import copy
import json
import random
import re

from core import OrientationError

COUNTS: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)

# values put in place of any JSON value
NASTY_VALUES = [
    None,
    True,
    False,
    0,
    -1,
    1,
    2,
    0.5,
    -0.0,
    1e-320,
    1e308,
    -1e308,
    1e200,
    2**63,
    -(2**63),
    10**30,
    "",
    " ",
    "x",
    "1",
    "NaN",
    "1e999",
    "\u00e9\u0151",
    "\x00",
    "a" * 5000,
    [],
    {},
    [1],
    [1, 2],
    [1, 2, 3],
    [[1, 2]],
    {"a": 1},
    {"r_mm": [1], "delta_r_um": [1]},
]
NASTY_REPR = repr(NASTY_VALUES)  # the fuzz checks it is unchanged after the cases

# tokens that replace a number in the JSON text (what json.dumps cannot write)
NUMBER_TOKENS = [
    "NaN",
    "Infinity",
    "-Infinity",
    "1e999",
    "-1e999",
    "1" + "0" * 400,
    "-" + "9" * 320,
    "9" * 5000,
    "1e-400",
    "0.0000000001",
    "123456789012345678901234567890",
    "true",
    "null",
    '"12"',
    "[]",
]

BYTE_INSERTS = [
    b"\xff",
    b"\xfe\xff",
    b"\xc3",
    b"\xed\xa0\x80",
    b"\x00",
    b"\xef\xbb\xbf",
    b"\r",
    b"\x1a",
    b"\\",
]

# CSV cell values
NASTY_CELLS = [
    "",
    " ",
    "nan",
    "NaN",
    "inf",
    "-inf",
    "Infinity",
    "1e999",
    "-1e400",
    "1" + "0" * 400,
    "1,5",
    "0x10",
    "1_000",
    "\u0661\u0662",  # Arabic-Indic digits (float() reads them)
    "1e-320",
    "1e300",
    "-1e300",
    "0",
    "-0",
    "yes",
    "maybe",
    "2",
    "\x00",
    '"',
    '"a""b"',
    "x" * 200_000,  # above the csv module's default 128 KiB cell limit
    "é",
    "#",
]

_NUMBER = re.compile(rb"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def _paths(doc, prefix=()):
    """Every (container, key) pair of the tree, parents before children."""
    out = []
    stack = [doc]
    while stack:
        v = stack.pop()
        if isinstance(v, dict):
            for k in list(v):
                out.append((v, k))
                stack.append(v[k])
        elif isinstance(v, list):
            for i in range(len(v)):
                out.append((v, i))
                stack.append(v[i])
    return out


def _deep(value, depth: int):
    for _ in range(depth):
        value = [value]
    return value


def mutate_tree(doc, rnd: random.Random, n: int):
    """`doc` (deep-copied) with `n` random structural / value mutations."""
    doc = copy.deepcopy(doc)
    for _ in range(n):
        places = _paths(doc)
        if not places:
            return copy.deepcopy(rnd.choice(NASTY_VALUES))
        parent, key = rnd.choice(places)
        value = parent[key]
        op = rnd.randrange(12)
        if op == 0:  # delete
            del parent[key]
        elif op <= 3:  # a nasty value
            parent[key] = copy.deepcopy(rnd.choice(NASTY_VALUES))
        elif op == 4 and isinstance(value, (int, float)) and not isinstance(value, bool):
            parent[key] = rnd.choice(
                [value * 1e300, -value, value * 1e-300, value + 0.5, 0, float(value) * 7]
            )
        elif op == 5:  # change the type
            parent[key] = rnd.choice([str(value), [value], {"v": value}, bool(value)])
        elif op == 6 and isinstance(value, list) and value:  # drop / duplicate elements
            if rnd.random() < 0.5:
                del value[rnd.randrange(len(value))]
            else:
                value.append(copy.deepcopy(rnd.choice(value)))
        elif op == 7 and isinstance(value, dict):  # an unknown or a duplicated key
            value[rnd.choice(["extra", "x", "", "focal_mm", "id"])] = rnd.choice([1, "a", None])
        elif op == 8:  # nest (beyond MAX_JSON_DEPTH or not; deeper nesting: mutate_bytes)
            parent[key] = _deep(value, rnd.choice([8, 70]))
        elif op == 9 and isinstance(value, list):
            rnd.shuffle(value)
        elif op == 10 and isinstance(value, list):
            parent[key] = value * rnd.choice([0, 2, 50])
        else:  # a copy: later mutations must not change NASTY_VALUES (flaky generation)
            parent[key] = copy.deepcopy(rnd.choice(NASTY_VALUES))
    return doc


def dump_json(doc, rnd: random.Random) -> bytes:
    """JSON bytes of `doc` (NaN/inf as JSON's non-standard tokens, surrogates passed through)."""
    try:
        text = json.dumps(doc, allow_nan=True, ensure_ascii=rnd.random() < 0.5, indent=rnd.choice([None, 1]))
    except (RecursionError, ValueError):
        text = "[" * 5000 + "]" * 5000
    return text.encode("utf-8", "surrogatepass")


def mutate_bytes(data: bytes, rnd: random.Random, n: int) -> bytes:
    """`data` with `n` random byte-level mutations."""
    for _ in range(n):
        op = rnd.randrange(10)
        if op == 0 and data:  # truncate
            data = data[: rnd.randrange(len(data))]
        elif op == 1:  # BOM(s) at the start
            data = rnd.choice([b"\xef\xbb\xbf", b"\xff\xfe", b"\xfe\xff", b"\xef\xbb\xbf\xef\xbb\xbf"]) + data
        elif op == 2:  # insert a bad byte
            i = rnd.randrange(len(data) + 1)
            data = data[:i] + rnd.choice(BYTE_INSERTS) + data[i:]
        elif op <= 4:  # replace a number token
            nums = list(_NUMBER.finditer(data))
            if nums:
                m = rnd.choice(nums)
                data = data[: m.start()] + rnd.choice(NUMBER_TOKENS).encode() + data[m.end() :]
        elif op == 5 and data:  # flip a byte
            i = rnd.randrange(len(data))
            data = data[:i] + bytes([rnd.randrange(256)]) + data[i + 1 :]
        elif op == 6:  # random bytes
            i = rnd.randrange(len(data) + 1)
            data = data[:i] + rnd.randbytes(rnd.randrange(1, 16)) + data[i:]
        elif op == 7 and data:  # duplicate a chunk
            i = rnd.randrange(len(data))
            j = min(len(data), i + rnd.randrange(1, 200))
            data = data[:j] + data[i:j] + data[j:]
        elif op == 8:  # line endings
            data = rnd.choice(
                [data.replace(b"\n", b"\r\n"), data.replace(b"\n", b"\r"), data.replace(b"\n", b"")]
            )
        else:  # deep nesting in the middle
            i = rnd.randrange(len(data) + 1)
            d = rnd.choice([100, 5000, 100_000])
            data = data[:i] + b"[" * d + b"]" * d + data[i:]
    return data


EXTREME = [0, 0.0, -1.0, 1e-300, 1e-9, 1e6, 1e15, 1e300, -1e300, 1.7976931348623157e308, 5e-324]


def _extreme(value, rnd: random.Random):
    return rnd.choice([rnd.choice(EXTREME), -value, value * rnd.choice([1e-9, 1e9, 1e300]), value + 1e-9])


def mutate_numbers(doc, rnd: random.Random, n: int):
    """`doc` (deep-copied) with `n` of its numbers (or pairs of numbers) made extreme but
    still of the right type: what reaches the algorithms behind the field checks."""
    doc = copy.deepcopy(doc)
    places = [(p, k) for p, k in _paths(doc) if isinstance(p[k], (int, float)) and not isinstance(p[k], bool)]
    for _ in range(n if places else 0):
        parent, key = rnd.choice(places)
        if rnd.random() < 0.2:  # equal to another number (duplicate points, zero spans)
            other, okey = rnd.choice(places)
            parent[key] = other[okey]
        else:
            parent[key] = _extreme(parent[key], rnd)
    return doc


def mutate_json(doc, rnd: random.Random) -> bytes:
    """A mutated JSON file: number or tree mutations, then (sometimes) byte mutations."""
    if rnd.random() < 0.35:
        return dump_json(mutate_numbers(doc, rnd, rnd.randint(1, 3)), rnd)
    tree = mutate_tree(doc, rnd, rnd.randint(0, 4))
    data = dump_json(tree, rnd)
    if rnd.random() < 0.5:
        data = mutate_bytes(data, rnd, rnd.randint(1, 3))
    return data


def _number_cells(lines: list[str]) -> list[tuple[int, int]]:
    out = []
    for i, line in enumerate(lines):
        for j, cell in enumerate(line.split(",")):
            try:
                float(cell)
            except ValueError:
                continue
            out.append((i, j))
    return out


def mutate_csv(text: str, rnd: random.Random) -> bytes:
    """A mutated CSV / .points file: extreme numbers only (35 %), or cell, row and header
    mutations followed (sometimes) by byte mutations."""
    lines = text.splitlines()
    if rnd.random() < 0.35:
        cells = _number_cells(lines)
        for _ in range(rnd.randint(1, 3) if cells else 0):
            i, j = rnd.choice(cells)
            row = lines[i].split(",")
            if rnd.random() < 0.2:
                oi, oj = rnd.choice(cells)
                row[j] = lines[oi].split(",")[oj]
            else:
                row[j] = repr(float(_extreme(float(row[j]), rnd)))
            lines[i] = ",".join(row)
        return "\n".join(lines).encode()
    for _ in range(rnd.randint(1, 4)):
        if not lines:
            lines = [""]
        i = rnd.randrange(len(lines))
        sep = "," if "," in lines[i] else ";" if ";" in lines[i] else "\t"
        cells = lines[i].split(sep)
        op = rnd.randrange(9)
        if op <= 3 and cells:  # a nasty cell
            cells[rnd.randrange(len(cells))] = rnd.choice(NASTY_CELLS)
        elif op == 4 and cells:  # drop a cell
            del cells[rnd.randrange(len(cells))]
        elif op == 5:  # add a cell
            cells.insert(rnd.randrange(len(cells) + 1), rnd.choice(NASTY_CELLS))
        elif op == 6:  # drop / duplicate a line
            if rnd.random() < 0.5:
                del lines[i]
                continue
            lines.insert(i, lines[i])
        elif op == 7:  # another delimiter
            sep = rnd.choice([",", ";", "\t", " ", "|"])
        else:  # a comment / empty / quoted line
            lines.insert(i, rnd.choice(["", "#", "# comment", '"', "a,b,c", "\x00"]))
            continue
        lines[i] = sep.join(cells)
    data = "\n".join(lines).encode("utf-8", "surrogatepass")
    if rnd.random() < 0.4:
        data = mutate_bytes(data, rnd, rnd.randint(1, 2))
    return data


class ProcessingError(OrientationError):
    """A QgsProcessingException re-raised by a provider-level case (its message is clear)."""


def run_case(kind: str, fn) -> object:
    """Run one case: the project's own errors are an expected outcome; anything else fails."""
    try:
        out = fn()
    except OrientationError:
        COUNTS[kind]["error"] += 1
        return None
    COUNTS[kind]["ok"] += 1
    return out


def total_cases() -> int:
    return sum(sum(c.values()) for c in COUNTS.values())


def summary() -> str:
    rows = [
        f"{k}: {sum(c.values())} cases ({c['ok']} accepted, {c['error']} clear errors)"
        for k, c in COUNTS.items()
    ]
    return f"fuzz: {total_cases()} cases, 0 foreign exceptions\n  " + "\n  ".join(rows)
