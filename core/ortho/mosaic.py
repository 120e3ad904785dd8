"""A VRT mosaic of orthophotos (what ``gdalbuildvrt`` makes), through the GDAL API and checked.

:func:`build_mosaic` checks the orthophotos first — each opens, is north-up with a CRS, and all
share the CRS, the band count and the data types (gdalbuildvrt would otherwise silently drop
the sources that differ, or mix CRSs) — then writes the VRT with ``gdal.BuildVRT`` to a
temporary file beside the target, reopens it (size, bands, CRS, every source listed) and renames
it into place; a failure leaves nothing at the final path.

Choices (explicit): the finest pixel size of the sources (``resolution="highest"``, so no
orthophoto is made coarser; gdalbuildvrt's default is the average); where orthophotos overlap
the *later* one in the list wins, except where it has no data (its nodata value, or its alpha
band / mask, are honoured: a photo's empty corners never cover its neighbour); source paths
relative to the VRT when they can be.
"""

from __future__ import annotations

import os

from osgeo import gdal, osr

from ..errors import InputError, RpcError
from ..files import GdalErrors, check_outputs, fsync_path, remove_stale, temp_path

__all__ = ["build_mosaic"]


def _describe(path: str) -> dict:
    """The facts of one orthophoto the mosaic needs; InputError naming it when unusable."""
    with GdalErrors("Opening the orthophoto", path, error_class=InputError) as g:
        ds = g.check(gdal.Open(path))
    gt = ds.GetGeoTransform(can_return_null=True)
    if gt is None:
        raise InputError(f"{path} has no georeference: a mosaic needs orthophotos (north-up, with a CRS).")
    if gt[2] != 0.0 or gt[4] != 0.0:
        raise InputError(f"{path} is not north-up (a rotated geotransform): gdalbuildvrt cannot mosaic it.")
    srs = ds.GetSpatialRef()
    if srs is None:
        raise InputError(f"{path} has no CRS: assign it (gdal_edit.py -a_srs) or orthorectify again.")
    bands = [ds.GetRasterBand(i + 1) for i in range(ds.RasterCount)]
    return {
        "path": path,
        "srs": srs,
        "pixel_m": (abs(gt[1]), abs(gt[5])),
        "bands": len(bands),
        "types": tuple(gdal.GetDataTypeName(b.DataType) for b in bands),
        "nodata": bands[0].GetNoDataValue() if bands else None,
        "alpha": any(b.GetColorInterpretation() == gdal.GCI_AlphaBand for b in bands),
    }


def _check_alike(infos: list[dict]) -> None:
    first = infos[0]
    for info in infos[1:]:
        if not info["srs"].IsSame(first["srs"]):
            raise InputError(
                f"{info['path']} is in another CRS ({info['srs'].GetName()}) than {first['path']} "
                f"({first['srs'].GetName()}): orthorectify every photo to one CRS before the mosaic."
            )
        if info["bands"] != first["bands"] or info["types"] != first["types"]:
            raise InputError(
                f"{info['path']} has {info['bands']} band(s) of {', '.join(info['types'])}, {first['path']} "
                f"{first['bands']} of {', '.join(first['types'])}: a mosaic needs the same bands in every "
                "orthophoto (Orthorectify them with the same alpha/nodata options)."
            )


def build_mosaic(sources, output: str, overwrite: bool = False) -> dict:
    """Write the VRT mosaic of the orthophotos `sources` (paths, in drawing order: later on top)
    to `output`; returns {output, sources, width_px, height_px, pixel_size, bands, crs}.

    InputError: no source, a source unusable or unlike the others, `output` an input or an
    existing file without `overwrite`; RpcError: GDAL failed to write or reopen the VRT."""
    sources = [os.path.abspath(os.fspath(s)) for s in sources]
    if not sources:
        raise InputError("Give at least one orthophoto for the mosaic.")
    output = os.path.abspath(os.fspath(output))
    check_outputs([("OUTPUT", output)], [(f"orthophoto {os.path.basename(s)}", s) for s in sources],
                  rasters=[f"orthophoto {os.path.basename(s)}" for s in sources])  # fmt: skip
    if os.path.lexists(output) and not overwrite:
        raise InputError(f"{output} exists: choose another name, or allow overwriting.")
    if not os.path.isdir(os.path.dirname(output)):
        raise InputError(f"The output folder does not exist: {os.path.dirname(output)}")
    infos = [_describe(s) for s in sources]
    _check_alike(infos)
    nodata = {i["nodata"] for i in infos}
    options = {"resolution": "highest"}
    if len(nodata) == 1 and None not in nodata:
        options["srcNodata"] = options["VRTNodata"] = nodata.pop()
    remove_stale(output)
    tmp = temp_path(output, ".vrt")
    try:
        with GdalErrors("Writing the mosaic VRT", output) as g:
            ds = g.check(gdal.BuildVRT(tmp, sources, options=gdal.BuildVRTOptions(**options)))
            ds = None  # noqa: F841 - the XML is written on close
            g.raise_if_failed()
        summary = _verify(tmp, sources, infos[0]["srs"])
        fsync_path(tmp)
        os.replace(tmp, output)
    except BaseException:
        if os.path.lexists(tmp):
            os.remove(tmp)
        raise
    summary["output"] = output
    return summary


def _verify(path: str, sources: list[str], srs: osr.SpatialReference) -> dict:
    """Reopen the written VRT: its CRS, bands and that it lists every source."""
    with GdalErrors("Reopening the mosaic VRT", path) as g:
        ds = g.check(gdal.Open(path))
    listed = {os.path.realpath(f) for f in (ds.GetFileList() or [])}
    missing = [s for s in sources if os.path.realpath(s) not in listed]
    if missing:
        raise RpcError(f"The mosaic VRT does not list {', '.join(missing)}; nothing was written.")
    out_srs = ds.GetSpatialRef()
    if out_srs is None or not out_srs.IsSame(srs):
        raise RpcError("The mosaic VRT lost the orthophotos' CRS; nothing was written.")
    gt = ds.GetGeoTransform()
    return {
        "sources": sources,
        "width_px": ds.RasterXSize,
        "height_px": ds.RasterYSize,
        "pixel_size": (gt[1], -gt[5]),
        "bands": ds.RasterCount,
        "crs": out_srs.GetName(),
    }
