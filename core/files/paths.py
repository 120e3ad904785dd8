"""Output paths checked against the inputs and against each other by real file identity.

Two paths name the same file when, for existing files, ``os.stat`` (which follows
symbolic links) gives the same ``(st_dev, st_ino)`` — so ``//data/x``, ``./a/../x``, a
path through a symlinked folder, a symlink to the file, a hard link and another letter
case on a case-insensitive filesystem are all recognised.  A path that does not exist
yet is identified by the real path of its folder (``(st_dev, st_ino)`` of the folder)
and its file name compared without regard to case (conservative: two new outputs that
differ only in case are refused, as they would be one file on a case-insensitive
filesystem).

`check_outputs` is called by every algorithm before it writes anything:

* an output that is the same file as an input is an error, whatever OVERWRITE says;
* two outputs that are the same file are an error;
* an output that is an existing folder, an existing orientation project
  (``*.rpcortho.json``, also one no input names) or an existing file without write
  permission (no ``w`` bit, also for root) is an error: it is never replaced silently.

The inputs of a raster are all the files GDAL reads for it (`raster_files`: the VRT and
its source files, sidecars such as ``.RPB`` / ``.aux.xml`` / world files).

Our own outputs carry `PROJECT_KEY` (the project they were made for, relative to the
output's folder) in their GDAL metadata; `is_own_output` tells a file made by this
plugin for a given project from any other file; `keep_backup` keeps the previous
version of an output as ``<path>.bak`` before a writer replaces it by renaming.
"""

from __future__ import annotations

import os
import shutil
import stat
import uuid
from collections.abc import Iterable, Sequence

from osgeo import gdal

from ..errors import InputError

__all__ = [
    "PROJECT_KEY",
    "PROJECT_SUFFIX",
    "check_outputs",
    "is_own_output",
    "keep_backup",
    "marked_project",
    "project_marker",
    "raster_files",
    "same_file",
]

PROJECT_SUFFIX = ".rpcortho.json"
"""The file name ending of an orientation project (core.project)."""

PROJECT_KEY = "RPCORTHO_PROJECT"
"""GDAL metadata key (default domain) of our outputs: the project file they were made for."""

Labelled = Sequence[tuple[str, "str | None"]]


def _identity(path: str) -> tuple:
    """("file", st_dev, st_ino) of an existing path; ("new", folder identity, casefolded name)
    of a path that does not exist yet."""
    p = os.fspath(path)
    try:
        st = os.stat(p)
        return ("file", st.st_dev, st.st_ino)
    except OSError:
        pass
    real = os.path.realpath(p)
    folder, name = os.path.split(real)
    try:
        st = os.stat(folder)
        where: tuple = (st.st_dev, st.st_ino)
    except OSError:
        where = (os.path.normcase(folder),)
    return ("new", where, name.casefold())


def same_file(a: str, b: str) -> bool:
    """True when the two paths name one file (existing: same device and inode; new: same
    real folder and the same name, ignoring case)."""
    return _identity(a) == _identity(b)


def raster_files(path: str) -> list[str]:
    """The files GDAL reads for the raster at ``path`` (``GetFileList()``: the file itself,
    a VRT's source files, sidecars); ``[path]`` when GDAL cannot open it or lists nothing.

    Works whether or not ``gdal.UseExceptions()`` is on; no error is raised."""
    files = [os.fspath(path)]
    ds = None
    gdal.PushErrorHandler("CPLQuietErrorHandler")
    try:
        ds = gdal.OpenEx(os.fspath(path), gdal.OF_RASTER | gdal.OF_READONLY)
        listed = ds.GetFileList() if ds is not None else None
    except RuntimeError:
        listed = None
    finally:
        ds = None
        gdal.PopErrorHandler()
    for f in listed or []:
        if f and f not in files and not f.startswith("/vsi"):
            files.append(f)
    return files


def _read_only(path: str) -> bool:
    """An existing file without any write permission bit, or not writable by this user."""
    try:
        st = os.stat(path)
    except OSError:
        return False
    return not (st.st_mode & (stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH)) or not os.access(path, os.W_OK)


def input_files(inputs: Labelled, rasters: Iterable[str] = ()) -> list[tuple[str, str]]:
    """The ``(label, path)`` inputs as `check_outputs` compares them: empty paths skipped, an
    input whose label is in ``rasters`` expanded to every file GDAL reads for it
    (`raster_files`; the extra files labelled "<label> (<file name>, read for it)")."""
    out = []
    raster_labels = set(rasters)
    for label, path in inputs:
        if not path:
            continue
        if label in raster_labels:
            for i, f in enumerate(raster_files(path)):
                out.append((label if i == 0 else f"{label} ({os.path.basename(f)}, read for it)", f))
        else:
            out.append((label, os.fspath(path)))
    return out


def check_outputs(outputs: Labelled, inputs: Labelled = (), rasters: Iterable[str] = ()) -> None:
    """Raise InputError unless every output can be written without destroying anything.

    outputs, inputs: ``(label, path)`` pairs, e.g. ``[("OUTPUT", out), ("REPORT_HTML", html)]``
    and ``[("DEM", dem), ("PROJECT", project)]``; empty paths are skipped.  rasters: the
    labels of inputs that are rasters: every file GDAL reads for them (`raster_files`)
    counts as that input.  Refused: an output that is the same file as an input (OVERWRITE
    never covers an input), two outputs that are one file, an output that is an existing
    folder or an existing read-only file, an output whose folder does not exist (or is a
    file).  Call it before writing anything."""
    ins = input_files(inputs, rasters)
    in_ids = [(label, p, _identity(p)) for label, p in ins]
    seen: list[tuple[str, str, tuple]] = []
    for label, path in outputs:
        if not path:
            continue
        path = os.fspath(path)
        ident = _identity(path)
        for in_label, in_path, in_id in in_ids:
            if ident == in_id:
                same = "" if os.path.abspath(in_path) == os.path.abspath(path) else f" ({in_path})"
                raise InputError(
                    f"{label} {path} is the same file as the {in_label} input{same}: it would be "
                    "destroyed. Choose another output path; the input was left untouched."
                )
        for out_label, out_path, out_id in seen:
            if ident == out_id:
                raise InputError(
                    f"{label} and {out_label} are the same file ({path}"
                    + ("" if out_path == path else f" and {out_path}")
                    + "): give each output its own file name."
                )
        if os.path.isdir(path):
            raise InputError(f"{label} {path} is a folder: give a file name.")
        folder = os.path.dirname(os.path.abspath(path))
        if not os.path.isdir(folder):
            raise InputError(
                f"{label} {path}: the folder {folder} "
                + ("is a file, not a folder" if os.path.lexists(folder) else "does not exist")
                + "; create it or choose another output."
            )
        if os.path.lexists(path) and path.lower().endswith(PROJECT_SUFFIX):
            raise InputError(
                f"{label} {path} is an orientation project: it would be destroyed. Choose another "
                "output path; the project was left untouched."
            )
        if os.path.lexists(path) and _read_only(path):
            raise InputError(
                f"{label} {path} exists and is read-only: it was left untouched. Choose another "
                "output path, or make the file writable if it may be replaced."
            )
        seen.append((label, path, ident))


def make_output_folder(label: str, folder: str) -> None:
    """Create the output folder ``folder`` (and its parents) if missing; InputError naming
    ``label`` when it cannot be (e.g. a path under a file, no permission)."""
    try:
        os.makedirs(folder, exist_ok=True)
    except OSError as exc:
        raise InputError(
            f"{label} {folder}: the folder cannot be created ({exc.strerror or exc}); choose another folder."
        ) from exc


def project_marker(output_path: str, project_path: str) -> str:
    """The value of `PROJECT_KEY` for an output: the project's path relative to the
    output's folder (absolute when there is no relative path, e.g. another drive)."""
    folder = os.path.dirname(os.path.abspath(output_path))
    try:
        return os.path.relpath(os.path.abspath(project_path), folder)
    except ValueError:
        return os.path.abspath(project_path)


def is_own_output(path: str, project_path: str | None) -> bool:
    """True when the raster at ``path`` was written by this plugin for the project at
    ``project_path``: its metadata's `PROJECT_KEY` names that very file.  False for any
    other file, a file GDAL cannot open, or no project."""
    if not project_path or not os.path.isfile(path):
        return False
    marked = marked_project(path)
    return marked is not None and os.path.isfile(marked) and same_file(marked, project_path)


def marked_project(raster_path: str) -> str | None:
    """The project file named by the raster's `PROJECT_KEY` metadata (a relative value is
    relative to the raster's folder), or None: no such metadata, or GDAL cannot open it."""
    ds = None
    gdal.PushErrorHandler("CPLQuietErrorHandler")
    try:
        ds = gdal.OpenEx(os.fspath(raster_path), gdal.OF_RASTER | gdal.OF_READONLY)
        value = ds.GetMetadataItem(PROJECT_KEY) if ds is not None else None
    except RuntimeError:
        value = None
    finally:
        ds = None
        gdal.PopErrorHandler()
    if not value:
        return None
    return (
        value if os.path.isabs(value) else os.path.join(os.path.dirname(os.path.abspath(raster_path)), value)
    )


def keep_backup(path: str, inputs: Labelled = (), rasters: Iterable[str] = ()) -> str | None:
    """Keep the existing file at ``path`` as ``<path>.bak`` (replacing an older .bak); return
    the .bak path, or None when there is no file.  A hard link when the filesystem allows
    it (no copy of a large orthophoto), else a copy; ``path`` itself is untouched.  Only
    for outputs whose writer replaces the file by renaming a new one into place (a writer
    that wrote into the file would change the linked .bak too).  The .bak is an output
    too: checked against ``inputs`` / ``rasters`` as in `check_outputs`.  Raises InputError."""
    if not os.path.isfile(path):
        return None
    bak = path + ".bak"
    check_outputs([("backup", bak)], inputs, rasters)
    tmp = os.path.join(
        os.path.dirname(os.path.abspath(path)), f".{os.path.basename(bak)}.{uuid.uuid4().hex[:8]}"
    )
    try:
        try:
            os.link(path, tmp)
        except OSError:
            shutil.copy2(path, tmp)
        os.replace(tmp, bak)
        if os.path.lexists(tmp):
            # the .bak was already a hard link to this very file (nothing changed since the last
            # backup, e.g. a cancelled run): rename() then does nothing and leaves tmp behind
            os.unlink(tmp)
    except OSError as exc:
        if os.path.lexists(tmp):
            os.unlink(tmp)
        raise InputError(
            f"cannot keep the previous {os.path.basename(path)} as {os.path.basename(bak)}: "
            f"{exc.strerror or exc}; nothing was replaced."
        ) from None
    return bak
