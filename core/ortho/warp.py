"""Running the plan: the warp through GDAL, the overviews or the COG, the checks of the result.

Output: a tiled, compressed GeoTIFF (or a COG), written to a temporary file in the target
folder and renamed at the end, so a cancel or a failure never leaves a half-written file at
the final path (and an existing file there is only replaced by a complete result).  The
DEM-grid method's warp (:func:`_grid_warp_into`) hands gdalwarp the plan's nodes as the
output's geolocation arrays (core/ortho/demgrid.py).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np
from osgeo import gdal, gdal_array

from ..errors import InputError, RpcError
from ..files.gdal_errors import GdalErrors, check_tiff_blocks
from ..files.tempfiles import fsync_path, remove_stale, temp_path
from .demgrid import _GridWarpSetup
from .inputs import open_raster
from .overviews import in_memory_overviews_unavailable
from .pixelwarp import pixel_warp_into
from .plan import OrthoPlan
from .plan import overview_levels as _overview_levels
from .progress import ProgressFn, WarpCancelledError

GDAL_CACHE_MAX_BYTES = 256 * 1024 * 1024
"""GDAL's block cache is capped at this during a run (restored after), to bound memory."""


@dataclass
class OrthoResult:
    output_path: str
    command: str
    seconds: float
    size: tuple[int, int]
    error_threshold_px: float
    deviation: dict | None


def _remove_quietly(path: str) -> None:
    for p in (path, path + ".aux.xml", path + ".ovr"):
        try:
            os.remove(p)
        except FileNotFoundError:
            pass


def check_source_readable(source_path: str) -> None:
    """InputError unless GDAL can read the raster to orthorectify and every file it refers to
    (a VRT's source scan) exists: a VRT whose scan was moved or deleted opens, and a warp of it
    gives an all-nodata orthophoto without a word."""
    for f in _vrt_sources(str(source_path)):
        if not f.startswith("/vsi") and not os.path.exists(f):
            raise InputError(
                f"the file {f!r} that {os.path.basename(source_path)!r} refers to is missing: move the scan "
                "back, or generate the RPC VRT again for its new place"
            )
    with GdalErrors("Reading the raster to orthorectify", source_path, InputError) as g:
        ds = g.check(gdal.Open(str(source_path)))
        for b in range(1, ds.RasterCount + 1):  # reads one pixel: opens every source
            band = ds.GetRasterBand(b)
            g.check(band.ReadRaster(0, 0, 1, 1, buf_type=gdal.GDT_Byte))
            g.check(band.ReadRaster(ds.RasterXSize - 1, ds.RasterYSize - 1, 1, 1, buf_type=gdal.GDT_Byte))
        ds = None
        g.raise_if_failed()


def _vrt_sources(path: str) -> list[str]:
    """The source files a VRT names (relative ones resolved against the VRT's folder); [] for
    anything that is not a readable VRT file."""
    import xml.etree.ElementTree as ET

    if not path.lower().endswith(".vrt") or not os.path.isfile(path):
        return []
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError):
        return []
    out = []
    for el in root.iter("SourceFilename"):
        name = (el.text or "").strip()
        if name and el.get("relativeToVRT") == "1":
            name = os.path.join(os.path.dirname(os.path.abspath(path)), name)
        if name:
            out.append(name)
    return out


def run_orthorectify(
    plan: OrthoPlan, progress: ProgressFn | None = None, log: Callable[[str], None] | None = None
) -> OrthoResult:
    """Run the warp in-process (gdal.Warp) as planned; WarpCancelledError when ``progress``
    returns False, InputError when the source (or a file it refers to) cannot be read, RpcError
    when GDAL fails (e.g. "Writing the orthophoto failed: … No space left on device").

    The result is written to ``.<name>.<pid>-<random>.part.tif`` in the output folder, checked
    (it opens, every block is in the file, it is not empty) and renamed onto
    ``plan.output_path`` only then: a failure, a cancel or a kill never leaves a partial file
    there, and an existing file there is only replaced by a complete result.  Temporary files
    of earlier killed runs for the same output are removed first (core.files.tempfiles).  Works the
    same whatever ``gdal.GetUseExceptions()`` (core.files.gdal_errors)."""
    log = log or (lambda _m: None)
    log("equivalent command: " + plan.gdalwarp_command())
    for p in remove_stale(plan.output_path):
        log("removed the temporary file of an interrupted run: " + p)
    err = None
    try:
        check_source_readable(plan.source_path)
    except InputError as e:  # raised afresh: no traceback holding the source dataset open
        err = InputError(str(e))
    if err is not None:
        raise err
    tmp = temp_path(plan.output_path, ".part.tif")
    tmp_cog = tmp[:-9] + ".cog.part.tif"
    cancelled = []
    warp_share = 0.85 if ((plan.overviews and not _overviews_in_warp(plan)) or plan.cog) else 1.0

    def callback(complete, _message, _data):
        if progress is not None and not progress(float(complete) * warp_share, "warping"):
            cancelled.append(True)
            return 0
        return 1

    t0 = time.perf_counter()
    cache_before = gdal.GetCacheMax()
    gdal.SetCacheMax(min(cache_before, GDAL_CACHE_MAX_BYTES))
    err = None
    try:
        try:
            _warp_to(tmp, tmp_cog, plan, callback, warp_share, cancelled)
        except RpcError as e:  # raised afresh below, without the frames holding datasets
            err = RpcError(f"{e} Command: {plan.gdalwarp_command()}")
        if cancelled:
            msg = "orthorectification cancelled: nothing was written to " + plan.output_path
            raise WarpCancelledError(msg)
        if err is not None:
            raise err
        fsync_path(tmp)
        try:
            os.replace(tmp, plan.output_path)
        except OSError as e:
            raise RpcError(
                f"Writing the orthophoto failed: {e.strerror or e} ({plan.output_path})."
            ) from None
    finally:
        gdal.SetCacheMax(cache_before)
        _remove_quietly(tmp)
        _remove_quietly(tmp_cog)
    seconds = time.perf_counter() - t0
    if progress is not None:
        progress(1.0, "done")
    return OrthoResult(
        plan.output_path, plan.gdalwarp_command(), seconds, plan.size, plan.error_threshold_px, plan.deviation
    )


def _warp_to(tmp: str, tmp_cog: str, plan: OrthoPlan, callback, warp_share: float, cancelled: list) -> None:
    """gdal.Warp into ``tmp``, then overviews or the COG copy (renamed to ``tmp``), then the
    checks of :func:`_check_written`; returns early when cancelled, raises RpcError when GDAL
    fails (every result and every CPLError failure of this thread is checked)."""
    with GdalErrors("Writing the orthophoto", plan.output_path) as g:
        in_warp = _overviews_in_warp(plan)
        if plan.method == "per-pixel":
            ds = _create_output(tmp, plan)
            if in_warp:  # the overview directories, empty: their pixels come with the blocks
                g.check_code(ds.BuildOverviews("NONE", in_warp))
            ds = pixel_warp_into(ds, plan, callback, in_warp)
        elif plan.method == "dem-grid":
            ds = _create_output(tmp, plan)
            ds = _grid_warp_into(ds, plan, callback)
        else:
            ds = gdal.Warp(
                tmp,
                plan.source_path,
                options=gdal.WarpOptions(**plan.warp_options_kwargs(), callback=callback),
            )
        if cancelled:
            return
        g.check(ds)  # never BuildOverviews on a failed dataset (a segfault in GDAL 3.6)
        if plan.overviews and not plan.cog and not in_warp:
            levels = _overview_levels(*plan.size)
            if levels:
                # on the file closed and opened again, as gdaladdo does: BuildOverviews on the
                # dataset still open with NUM_THREADS compression hung in GDAL 3.6 (its job queue
                # waiting on itself) once the output outgrew the block cache (full size, 340 Mpx)
                ds.FlushCache()
                ds = None
                g.raise_if_failed()
                ds = g.check(gdal.Open(tmp, gdal.GA_Update))

                def ov_cb(complete, message, data):
                    return callback(1.0 + float(complete) * (1 - warp_share) / warp_share, message, data)

                code = ds.BuildOverviews("AVERAGE", levels, callback=ov_cb)
                if cancelled:
                    return
                g.check_code(code)
        ds.FlushCache()
        ds = None  # closes the file: the last blocks and the TIFF directory are written here
        g.raise_if_failed()
    _check_written(
        tmp, plan, overviews=bool(plan.overviews and _overview_levels(*plan.size)) and not plan.cog
    )
    if plan.cog and not cancelled:
        with GdalErrors("Writing the orthophoto (COG)", plan.output_path) as g:
            src = g.check(gdal.Open(tmp))
            cog = gdal.Translate(
                tmp_cog,
                src,
                format="COG",
                creationOptions=[
                    f"COMPRESS={plan.compress}",
                    "OVERVIEWS=AUTO",
                    f"NUM_THREADS={plan.threads}",
                ],
                callback=lambda c, m, d: callback(1.0 + float(c) * (1 - warp_share) / warp_share, m, d),
            )
            if cancelled:
                return
            g.check(cog)
            cog = None
            src = None
            g.raise_if_failed()
        _check_written(tmp_cog, plan, overviews=False)
        _remove_quietly(tmp)
        os.replace(tmp_cog, tmp)


def _overviews_in_warp(plan: OrthoPlan) -> list[int]:
    """The overview levels the per-pixel warp computes from its blocks in memory
    (core/ortho/overviews.py, the same pixels as BuildOverviews("AVERAGE")); [] when
    BuildOverviews computes them after the warp (another method, a COG, no overviews, or data
    that overviews.py does not replicate: see in_memory_overviews_unavailable)."""
    if plan.method != "per-pixel" or not plan.overviews or plan.cog:
        return []
    src = open_raster(plan.source_path)
    dtype = gdal_array.GDALTypeCodeToNumericTypeCode(src.GetRasterBand(1).DataType)
    src = None
    if dtype is None or in_memory_overviews_unavailable(np.dtype(dtype), plan.nodata):
        return []
    return _overview_levels(*plan.size)


def _check_written(path: str, plan: OrthoPlan, overviews: bool) -> None:
    """RpcError unless ``path`` is a complete GeoTIFF of the plan's size (every block in the file,
    the overviews when asked) with at least one valid pixel."""
    check_tiff_blocks(path, plan.size, plan.output_path, what="Writing the orthophoto")
    with GdalErrors("Checking the orthophoto", plan.output_path) as g:
        ds = g.check(gdal.Open(path))
        band = ds.GetRasterBand(1)
        n_ov = band.GetOverviewCount()
        if overviews and n_ov == 0:
            raise RpcError(f"Writing the orthophoto failed: the overviews are missing ({plan.output_path}).")
        level = band.GetOverview(n_ov - 1) if n_ov else band
        mask = level.GetMaskBand()
        bw, bh = min(level.XSize, 512), min(level.YSize, 512)
        valid = g.check(mask.ReadAsArray(0, 0, level.XSize, level.YSize, bw, bh))
        ds = None
        g.raise_if_failed()
    if not valid.any():
        raise RpcError(
            "Writing the orthophoto failed: every pixel of the result is nodata — GDAL could not read the "
            f"source raster ({plan.source_path}) or the extent misses the image."
        )


def _output_bands(plan: OrthoPlan, src: gdal.Dataset) -> tuple[int, bool, bool]:
    """(data bands, source has an alpha band, output gets an alpha band) as gdalwarp decides."""
    n = src.RasterCount
    src_alpha = n > 1 and src.GetRasterBand(n).GetColorInterpretation() == gdal.GCI_AlphaBand
    return n - int(src_alpha), src_alpha, bool(plan.alpha or src_alpha)


def _create_output(path: str, plan: OrthoPlan) -> gdal.Dataset:
    """The empty output GeoTIFF of a DEM-grid warp, as gdalwarp would create it: the source's
    data type, data bands and colour interpretation, an alpha band when asked (or when the
    source has one), nodata, the plan's grid, CRS and creation options."""
    src = open_raster(plan.source_path)
    n, _, out_alpha = _output_bands(plan, src)
    w, h = plan.size
    dtype = src.GetRasterBand(1).DataType
    ds = gdal.GetDriverByName("GTiff").Create(path, w, h, n + int(out_alpha), dtype, plan.creation_options())
    if ds is None:
        raise RpcError(f"GDAL cannot create {path!r}: {gdal.GetLastErrorMsg()}")
    ds.SetGeoTransform(plan.geotransform)
    ds.SetProjection(plan.target_wkt)
    md = src.GetMetadata() or {}
    if md:
        ds.SetMetadata(md)
    for b in range(1, n + 1):
        band = ds.GetRasterBand(b)
        band.SetColorInterpretation(src.GetRasterBand(b).GetColorInterpretation())
        if plan.nodata is not None:
            band.SetNoDataValue(plan.nodata)
    if out_alpha:
        ds.GetRasterBand(n + 1).SetColorInterpretation(gdal.GCI_AlphaBand)
    return ds


def _grid_warp_into(ds: gdal.Dataset, plan: OrthoPlan, callback=None, resampling: str | None = None):
    """gdalwarp into the existing ``ds`` through the DEM grid (geolocation arrays on the
    destination, the source without georeferencing): what :func:`run_orthorectify` runs for
    ``method == "dem-grid"``.  Returns ``ds`` (None when GDAL fails); the GEOLOCATION metadata
    is removed again before returning, so the output does not keep it."""
    src = open_raster(plan.source_path)
    _, src_alpha, out_alpha = _output_bands(plan, src)
    src = None
    with _GridWarpSetup(plan) as setup:
        ds.SetMetadata(setup.metadata, "GEOLOCATION")
        try:
            kw = plan.kernel_kwargs()
            kw.update(
                resampleAlg=resampling or plan.resampling,
                errorThreshold=0.0,
                transformerOptions=list(setup.TRANSFORMER_OPTIONS),
                srcAlpha=src_alpha,
                dstAlpha=out_alpha,
                callback=callback,
            )
            if plan.nodata is not None:
                kw["dstNodata"] = plan.nodata
            res = gdal.Warp(ds, setup.source_path, options=gdal.WarpOptions(**kw))
        finally:
            ds.SetMetadata(None, "GEOLOCATION")
    # with a destination dataset gdal.Warp returns 1 on success, 0 (or None) on failure
    return ds if res not in (None, 0) else None
