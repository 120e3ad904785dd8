"""Temporary files of our writers: recognisable names beside the final path, and the clean-up of
those left behind by a killed run.

Every writer of the project writes its result to a temporary file (or folder) in the target's
own folder and renames it onto the final path only when it is complete and checked, so a
failure or a kill never leaves a partial file at the final path.  Temporary names are::

    .<final name>.<pid>-<random>[.<suffix>]

(hidden, the final name first, then the writing process's id).  A process killed (SIGKILL,
power cut, QGIS crash) leaves such files behind; :func:`remove_stale` — called by each writer
before it writes — removes those for the same final path whose process is no longer running.
Files of a live process (a run in progress) and files of any other name are never touched.
"""

from __future__ import annotations

import os
import re
import secrets
import shutil
import tempfile

__all__ = [
    "BackupNotUpdatedError",
    "fsync_path",
    "remove_stale",
    "temp_path",
    "temp_prefix",
    "write_atomically",
]


def temp_prefix(final_path: str) -> str:
    """``/dir/.<name>.<pid>-`` : the start of this process's temporary names for ``final_path``."""
    final_path = os.path.abspath(final_path)
    return os.path.join(os.path.dirname(final_path), f".{os.path.basename(final_path)}.{os.getpid()}-")


def temp_path(final_path: str, suffix: str = "") -> str:
    """A fresh temporary path for ``final_path`` in the same folder (``suffix`` e.g. ``.part.tif``)."""
    return f"{temp_prefix(final_path)}{secrets.token_hex(4)}{suffix}"


def _pid_alive(pid: int) -> bool:
    if pid <= 0:
        return False
    if pid == os.getpid():
        return True  # another writer in this process may be using it
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # someone else's live process
    except OSError:
        return True
    return True


def remove_stale(final_path: str) -> list[str]:
    """Remove the temporary files and folders of :func:`temp_path` (and
    :func:`write_atomically`'s) for ``final_path`` whose writing process is gone; return their paths.
    Errors are ignored (the clean-up is best effort; it never touches other names)."""
    final_path = os.path.abspath(final_path)
    folder, name = os.path.split(final_path)
    pattern = re.compile(r"^\." + re.escape(name) + r"\.(\d+)-[0-9A-Za-z_]+(\..*)?$")
    removed = []
    try:
        entries = os.listdir(folder)
    except OSError:
        return removed
    for entry in entries:
        m = pattern.match(entry)
        if not m or _pid_alive(int(m.group(1))):
            continue
        p = os.path.join(folder, entry)
        try:
            if os.path.isdir(p) and not os.path.islink(p):
                shutil.rmtree(p)
            else:
                os.unlink(p)
            removed.append(p)
        except OSError:
            pass
    return removed


def fsync_path(path: str) -> None:
    """Flush a written file to the disk before it is renamed into place (best effort)."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


class BackupNotUpdatedError(OSError):
    """The new file is in place but the previous version could not be kept as `.bak`."""


def write_atomically(path: str, data: bytes, keep_backup: bool = False) -> None:
    """Write `data` to `path` atomically; with `keep_backup`, the previous file becomes `path.bak`.

    Order: new temp file (fsync) → copy of the old file to a second temp file (fsync) →
    rename the new file into place → rename the copy to `.bak`. A failure before the
    first rename leaves both `path` and the old `.bak` untouched. A symlink is followed:
    its target is replaced (the link stays a link) and `.bak` goes beside the target. A new file gets the
    umask's permissions, a replaced one keeps its own. Raises OSError.
    """
    path = os.path.realpath(path)  # through a symlink: update its target, keep .bak beside it
    folder = os.path.dirname(path)
    name = os.path.basename(path)
    tmp_paths = []
    tmp_b = None
    remove_stale(path)  # temporary files of an earlier run that was killed
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{name}.{os.getpid()}-", suffix=".tmp", dir=folder)
        tmp_paths.append(tmp)
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        if os.path.exists(path):
            shutil.copymode(path, tmp)
            if keep_backup:
                fd_b, tmp_b = tempfile.mkstemp(
                    prefix=f".{name}.{os.getpid()}-", suffix=".bak.tmp", dir=folder
                )
                tmp_paths.append(tmp_b)
                with os.fdopen(fd_b, "wb") as fb, open(path, "rb") as fo:
                    shutil.copyfileobj(fo, fb)
                    fb.flush()
                    os.fsync(fb.fileno())
                shutil.copymode(path, tmp_b)
        else:
            os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
        tmp_paths.remove(tmp)
        if tmp_b is not None:
            try:
                os.replace(tmp_b, path + ".bak")
            except OSError as exc:
                raise BackupNotUpdatedError(exc.errno, exc.strerror or str(exc)) from None
            tmp_paths.remove(tmp_b)
        fsync_path(folder)  # the rename itself
    finally:
        for t in tmp_paths:
            try:
                os.unlink(t)
            except OSError:
                pass


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
