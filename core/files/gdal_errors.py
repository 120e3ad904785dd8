"""GDAL failures as the project's errors, whatever the caller's ``gdal.UseExceptions()`` state.

Under QGIS ``gdal.GetUseExceptions()`` is 0: a failing GDAL call returns None (or an error
code, or a dataset whose later writes fail) and only reports the failure through CPLError;
with exceptions on, the same call raises RuntimeError, except when the failure happens while
a dataset is closed (``ds = None``), which Python can only print.  :class:`GdalErrors`
handles both the same way:

* it pushes an error handler of its own for its block, which records every CPLError message
  of this thread (failures and warnings) and prints nothing;
* :meth:`GdalErrors.check` / :meth:`GdalErrors.check_code` turn a None result, a non-zero
  CPLErr code or a recorded failure into ``error_class("<what> failed: <GDAL's message>")``;
* a RuntimeError raised by a GDAL call inside the block (exceptions on) becomes the same
  error on exit.

It does not switch ``gdal.UseExceptions()`` on and off: in GDAL 3.6 that flag is process-wide
(not per thread), so toggling it in a Processing worker thread would change the GDAL calls
of QGIS and other plugins running at the same time.  The error handler stack, in contrast,
is per thread.  Failures inside GDAL's own worker threads (multi-threaded warping or
compression) do not reach a thread's handler, so writers also verify what they wrote
(:func:`check_tiff_blocks`).
"""

from __future__ import annotations

import os

from osgeo import gdal

from .. import OrientationError
from ..errors import RpcError

__all__ = ["GdalErrors", "check_tiff_blocks", "disk_hint"]

_DISK_FULL_WORDS = (
    "no space left",
    "file too large",
    "disk full",
    "write error",
    "failed to write",
    "io error",
    "i/o error",
    "short write",
    "quota",
)


def disk_hint(message: str) -> str:
    """``"; the disk may be full: …"`` when ``message`` reads like a failed write, else ""."""
    low = message.lower()
    if any(w in low for w in _DISK_FULL_WORDS):
        return "; the disk may be full or the file too large for it: free some space or choose another folder"
    return ""


class GdalErrors:
    """Context manager: this thread's GDAL errors become ``error_class`` exceptions.

    ``what`` names the step for the message, e.g. ``"Writing the orthophoto"``; ``path`` the
    file concerned and ``hint`` what to do (both added to every message).  Usage::

        with GdalErrors("Writing the VRT", path) as g:
            ds = g.check(gdal.Translate(tmp, src, format="VRT"))
            ...
            ds = None
            g.raise_if_failed()
    """

    def __init__(
        self, what: str, path: str | None = None, error_class: type[Exception] = RpcError, hint: str = ""
    ):
        self.what = what
        self.path = path
        self.hint = hint
        self.error_class = error_class
        self.failures: list[str] = []
        self.warnings: list[str] = []

    def _handler(self, err_class, _err_no, message) -> None:
        text = str(message).strip()
        if err_class >= gdal.CE_Failure:
            self.failures.append(text)
        elif err_class == gdal.CE_Warning:
            self.warnings.append(text)

    def __enter__(self) -> GdalErrors:
        gdal.ErrorReset()
        gdal.PushErrorHandler(self._handler)
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        gdal.PopErrorHandler()
        if exc_type is None or issubclass(exc_type, OrientationError):
            return False  # the project's own errors pass unchanged
        if issubclass(exc_type, RuntimeError):  # a GDAL call raised (exceptions on)
            raise self.error(str(exc)) from None
        if issubclass(exc_type, (ValueError, TypeError, AttributeError)) and self.failures:
            # the bindings fed a failed (None) result into the next call
            raise self.error() from None
        return False

    def message(self, extra: str | None = None) -> str:
        """GDAL's failure messages of this block (de-duplicated, in order)."""
        seen = []
        for m in [self.hint, extra or "", *self.failures]:
            if m and m not in seen:
                seen.append(m)
        return "; ".join(seen[:3]) or gdal.GetLastErrorMsg() or "unknown GDAL error"

    def error(self, extra: str | None = None) -> Exception:
        msg = self.message(extra)
        where = f" ({self.path})" if self.path else ""
        hint = "" if "disk may be full" in msg else disk_hint(msg)
        return self.error_class(f"{self.what} failed: {msg}{where}{hint}.")

    def raise_if_failed(self) -> None:
        """Raise when GDAL reported a failure in this block so far."""
        if self.failures:
            raise self.error()

    def check(self, result, extra: str | None = None):
        """``result`` unless it is None or GDAL reported a failure; else raise."""
        if result is None or self.failures:
            raise self.error(extra)
        return result

    def check_code(self, code, extra: str | None = None) -> None:
        """Raise unless ``code`` is CE_None (0) and GDAL reported no failure."""
        if (code not in (None, 0, gdal.CE_None)) or self.failures:
            raise self.error(extra or f"GDAL error code {code}")


def check_tiff_blocks(
    path: str,
    expect_size: tuple[int, int] | None = None,
    label: str | None = None,
    sparse_ok: bool = False,
    what: str = "Checking the written file",
) -> None:
    """Verify a GeoTIFF written by GDAL: it opens, has the expected size, and every block of
    band 1 (full resolution and each overview) lies inside the file with a non-zero length.

    A write that failed in one of GDAL's worker threads, or while the file was closed, leaves
    blocks at offset 0 (read back as nodata without a word) or beyond the end of a truncated
    file.  With ``sparse_ok`` (the SPARSE_OK=TRUE creation option) blocks never written are
    allowed.  Raises RpcError "<what> failed: …" naming the problem and ``label`` (the final
    path) if given."""
    where = label or path
    with GdalErrors(what, where) as g:
        ds = g.check(gdal.Open(path))
        size = os.path.getsize(path)
        if expect_size is not None and (ds.RasterXSize, ds.RasterYSize) != tuple(expect_size):
            raise RpcError(
                f"{what} failed: {ds.RasterXSize} × {ds.RasterYSize} px instead of "
                f"{expect_size[0]} × {expect_size[1]} px ({where})."
            )
        band = ds.GetRasterBand(1)
        bands = [band] + [band.GetOverview(i) for i in range(band.GetOverviewCount())]
        for b in bands:
            bx, by = b.GetBlockSize()
            nx = (b.XSize + bx - 1) // bx
            ny = (b.YSize + by - 1) // by
            for j in range(ny):
                for i in range(nx):
                    off = b.GetMetadataItem(f"BLOCK_OFFSET_{i}_{j}", "TIFF")
                    n = b.GetMetadataItem(f"BLOCK_SIZE_{i}_{j}", "TIFF")
                    if sparse_ok and (off is None or int(off) == 0):
                        continue
                    if off is None or n is None or int(off) <= 0 or int(n) <= 0 or int(off) + int(n) > size:
                        raise RpcError(
                            f"{what} failed: block {i},{j} of a {b.XSize} × {b.YSize} px "
                            f"level is missing or truncated ({where}){disk_hint('write error')}."
                        )
        ds = None
        g.raise_if_failed()
