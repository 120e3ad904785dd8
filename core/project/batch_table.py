"""The batch orientation table: one row per photo with its known exterior orientation.

CSV (',', ';' or tab delimited, UTF-8, a header line; '#' lines are comments), columns by
name, case-insensitive, a ``_m`` / ``_deg`` suffix allowed (``x_m``, ``omega_deg``):

* ``photo`` — the image file, absolute or relative to the CSV's folder;
* ``x``, ``y``, ``z`` — the projection centre in the table's CRS (metres) and height datum;
* the attitude in degrees, by the angle convention (core/frame/attitude.py states them):
  ``omega, phi, kappa`` for omega-phi-kappa (R = Rω·Rφ·Rκ, method.md §4) and phi-omega-kappa,
  ``yaw, pitch, roll`` for yaw-pitch-roll (GNSS/IMU);
* optional ``convention`` — the row's own angle convention (``opk``, ``pok``, ``ypr`` or the
  full names), else the table's;
* optional ``fiducials`` — a fiducial-measurement CSV (id,col,row) of a film scan; the photo's
  interior orientation is then fitted to the camera's calibrated fiducials.

A problem with the file as a whole (unreadable, no header, a required column missing) raises
`ProjectFileError`; a problem with one row (an empty or non-numeric field, an unknown
convention, a photo listed twice) fails that row alone: `read_photo_table` returns it as a
`RowFailure` naming the line, the photo and the field, and the other rows go on.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

from ..errors import InputError, ProjectFileError
from ..files import textfiles
from ..frame.attitude import angle_convention

ANGLE_CONVENTIONS = {
    "omega-phi-kappa": ("omega", "phi", "kappa"),
    "phi-omega-kappa": ("omega", "phi", "kappa"),
    "yaw-pitch-roll": ("yaw", "pitch", "roll"),
}
"""Angle convention (core/frame/attitude.py) → its three CSV columns (degrees)."""
REQUIRED_COLUMNS = ("photo", "x", "y", "z")
OPTIONAL_COLUMNS = ("convention", "fiducials")


@dataclass
class PhotoRow:
    """One valid row: the photo and its exterior orientation as written (degrees, metres)."""

    line: int
    photo: str  # as written in the CSV
    path: str  # absolute
    x: float
    y: float
    z: float
    convention: str  # core/frame/attitude.py ANGLE_CONVENTIONS
    angles_deg: tuple[float, float, float]  # (ω, φ, κ) or (yaw, pitch, roll)
    fiducials: str | None = None  # absolute path of the fiducial CSV, or None


@dataclass
class RowFailure:
    """A row (or a photo) that failed, with its reason; `field` is the CSV column or None."""

    line: int
    photo: str
    field: str | None
    reason: str
    stage: str = "table"  # "table" | "paths" | "orientation" | "rpc" | "cancelled"

    def message(self) -> str:
        where = f"line {self.line}" + (f" (photo {self.photo!r})" if self.photo else "")
        return f"{where}: " + (f"{self.field}: " if self.field else "") + self.reason


def convention_key(text: str) -> str | None:
    """The canonical convention for a user's spelling (opk, pok, ypr, the full names), None if unknown."""
    try:
        return angle_convention(text)
    except InputError:
        return None


def _column_name(header: str) -> str:
    h = header.strip().casefold()
    for suffix in ("_deg", "_m"):
        if h.endswith(suffix):
            return h[: -len(suffix)]
    return h


def _number(text: str, column: str) -> tuple[float | None, str | None]:
    """(value, None) or (None, why not)."""
    t = text.strip()
    if not t:
        return None, "the field is empty (a value is needed)"
    try:
        v = float(t)
    except ValueError:
        shown = t if len(t) <= 40 else t[:40] + "…"
        return None, f"{shown!r} is not a number (use '.' as the decimal mark)"
    if not math.isfinite(v):
        return None, f"{t!r} is not a finite number"
    return v, None


def _header(path: str, default_convention: str):
    """(rows iterator, column index, first line) of the table; ProjectFileError for the file."""
    name = textfiles.display_name(path)
    text = textfiles.read_text(path, "photo table", ProjectFileError)
    lines = text.splitlines()
    first = next((i for i, ln in enumerate(lines) if ln.strip() and not ln.lstrip().startswith("#")), None)
    if first is None:
        raise ProjectFileError(f"{name} is empty; expected a header line photo,x,y,z,omega,phi,kappa")
    delimiter = max((",", ";", "\t"), key=lines[first].count)
    rows = textfiles.csv_rows("\n".join(lines[first:]), delimiter, name, first + 1, ProjectFileError)
    header = [_column_name(h) for h in next(rows)[1]]
    dupes = sorted({h for h in header if h and header.count(h) > 1})
    if dupes:
        raise ProjectFileError(f"{name} line {first + 1}: column(s) {', '.join(dupes)} appear twice")
    needed = REQUIRED_COLUMNS + ANGLE_CONVENTIONS[default_convention]
    missing = [c for c in needed if c not in header]
    if missing:
        raise ProjectFileError(
            f"{name} line {first + 1}: the header lacks column(s) {', '.join(missing)}; expected "
            f"{','.join(needed)} (angles in degrees) and optionally {','.join(OPTIONAL_COLUMNS)}"
        )
    return rows, {h: i for i, h in enumerate(header) if h}, len(header)


def read_photo_table(
    path: str, convention: str = "omega-phi-kappa"
) -> tuple[list[PhotoRow], list[RowFailure]]:
    """Read the table: (valid rows, failed rows), both in file order.

    convention: the table's angle convention (omega-phi-kappa, phi-omega-kappa, yaw-pitch-roll, or
    opk, pok, ypr) for rows without their own. Raises ProjectFileError for the file
    (unreadable, empty, a required column missing, no data row) or an unknown `convention`.
    """
    default = convention_key(convention)
    if default is None:
        raise ProjectFileError(
            f"Unknown angle convention {convention!r}: use opk (omega, phi, kappa), pok (phi-omega-kappa) "
            "or ypr (yaw, pitch, roll)."
        )
    path = os.path.abspath(path)
    folder = os.path.dirname(path)
    rows, index, width = _header(path, default)
    good: list[PhotoRow] = []
    failed: list[RowFailure] = []
    seen: dict[str, int] = {}
    count = 0
    for lineno, cells in rows:
        if not any(c.strip() for c in cells) or cells[0].lstrip().startswith("#"):
            continue
        count += 1
        row = _row(lineno, cells, index, width, default, folder, seen)
        (good if isinstance(row, PhotoRow) else failed).append(row)
    if count == 0:
        raise ProjectFileError(f"{textfiles.display_name(path)} has a header but no photo rows")
    return good, failed


def _row(lineno, cells, index, width, default, folder, seen) -> PhotoRow | RowFailure:
    """One data row → PhotoRow, or the RowFailure of its first bad field."""

    def cell(column: str) -> str | None:
        i = index.get(column)
        return None if i is None or i >= len(cells) else cells[i]

    photo = (cell("photo") or "").strip()

    def fail(field, reason):
        return RowFailure(lineno, photo, field, reason)

    if len(cells) > width:
        return fail(None, f"has {len(cells)} values but the header has {width} columns (a decimal comma?)")
    if not photo:
        return fail("photo", "the field is empty (the image file is needed)")
    path = os.path.normpath(os.path.join(folder, photo))
    key = os.path.normcase(path)
    if key in seen:
        return fail("photo", f"the photo is listed twice (also on line {seen[key]})")
    seen[key] = lineno
    conv_text = cell("convention")
    conv = default
    if conv_text is not None and conv_text.strip():
        conv = convention_key(conv_text)
        if conv is None:
            return fail(
                "convention",
                f"unknown angle convention {conv_text.strip()!r}: use opk (omega, phi, kappa), pok "
                "(phi-omega-kappa) or ypr (yaw, pitch, roll)",
            )
    values = []
    for column in ("x", "y", "z") + ANGLE_CONVENTIONS[conv]:
        text = cell(column)
        if text is None:
            why = "no such column in the header" if column not in index else "the field is missing"
            return fail(column, why + f" (the {conv} convention needs it)")
        v, why = _number(text, column)
        if why:
            return fail(column, why)
        values.append(v)
    fid = (cell("fiducials") or "").strip()
    return PhotoRow(
        line=lineno,
        photo=photo,
        path=path,
        x=values[0],
        y=values[1],
        z=values[2],
        convention=conv,
        angles_deg=tuple(values[3:]),
        fiducials=os.path.normpath(os.path.join(folder, fid)) if fid else None,
    )
