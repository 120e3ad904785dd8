"""A raw scan's own georeference, and a view of the scan in pixel space without it.

Archives deliver scans with an approximate georeference: a world file (``.tfw``,
``.tifw``, ``.wld``), GeoTIFF geotransform tags, a PAM ``.aux.xml``, GCPs, or RPCs left by
an earlier run (an ``.RPB`` beside the scan). RPC Ortho works in pixel space only
(``col, row``: GDAL convention, origin at the top-left corner), so such a georeference
must change nothing:

* the written VRT carries the RPCs and no geotransform, SRS, GCPs or geolocation arrays
  (GDAL's transformer, ``gdalwarp`` without ``-rpc`` and QGIS prefer a geotransform or
  GCPs to the RPCs; ``strip_georeference`` removes them from the VRT's XML);
* the docks show the scan through a VRT without georeference (``pixel_space_vrt_xml``),
  which QGIS draws with ``x = col``, ``y = −row`` like any raster without georeference
  (QGIS would otherwise draw the scan in world-file units, or warp it on the fly by its
  GCPs/RPCs or a rotated geotransform, and change its width and height);
* sizes come from GDAL (``raster_size``), never from a QGIS layer that may be warped.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET

from osgeo import gdal

from ..errors import InputError

# children of <VRTDataset> that place the raster on the ground
_GEOREF_ELEMENTS = ("GeoTransform", "SRS", "GCPList")
_GEOREF_DOMAINS = ("RPC", "GEOLOCATION")


def _open(path_or_ds) -> gdal.Dataset:
    if isinstance(path_or_ds, gdal.Dataset):
        return path_or_ds
    path = os.fspath(path_or_ds)
    try:
        ds = gdal.Open(path)
    except RuntimeError as exc:
        raise InputError(f"GDAL cannot open the scan {path!r}: {exc}; choose a raster file.") from exc
    if ds is None:
        raise InputError(
            f"GDAL cannot open the scan {path!r}: {gdal.GetLastErrorMsg() or 'unknown error'}; "
            "choose a raster file."
        )
    return ds


def georeference(path_or_ds) -> list[str]:
    """What places the raster on the ground for GDAL, in words; [] when nothing does.

    Items: ``"a geotransform (from scan.tfw)"`` (the side files GDAL read are named),
    ``"12 GCPs"``, ``"RPCs"``, ``"geolocation arrays"``.
    """
    ds = _open(path_or_ds)
    found = []
    if ds.GetGeoTransform(can_return_null=True) is not None:
        files = [os.path.basename(f) for f in (ds.GetFileList() or [])[1:]]
        side = [f for f in files if not f.lower().endswith((".ovr", ".rpb", "_rpc.txt", ".msk"))]
        found.append("a geotransform" + (f" (from {', '.join(side)})" if side else ""))
    if ds.GetGCPCount():
        found.append(f"{ds.GetGCPCount()} GCPs")
    if ds.GetMetadata("RPC"):
        found.append("RPCs")
    if ds.GetMetadata("GEOLOCATION"):
        found.append("geolocation arrays")
    return found


def raster_size(path_or_ds) -> tuple[int, int]:
    """(width, height) in pixels as GDAL reads the file, whatever its georeference."""
    ds = _open(path_or_ds)
    return int(ds.RasterXSize), int(ds.RasterYSize)


def strip_georeference(xml: str, keep_rpc: bool = False) -> str:
    """A VRT's XML without GeoTransform, SRS, GCPList, GEOLOCATION (and RPC unless ``keep_rpc``)
    metadata and the AREA_OR_POINT item; everything else (bands, sources, other metadata) is
    kept as it is."""
    root = ET.fromstring(xml)
    if root.tag != "VRTDataset":
        raise InputError(f"not a GDAL VRT (root element {root.tag!r})")
    domains = tuple(d for d in _GEOREF_DOMAINS if not (keep_rpc and d == "RPC"))
    for child in list(root):
        if child.tag in _GEOREF_ELEMENTS or (child.tag == "Metadata" and child.get("domain") in domains):
            root.remove(child)
        elif child.tag == "Metadata" and not child.get("domain"):
            # AREA_OR_POINT says how to read the geotransform (GeoTIFF tags): none is left
            for item in child.findall("MDI"):
                if item.get("key") == "AREA_OR_POINT":
                    child.remove(item)
            if not len(child):
                root.remove(child)
    return ET.tostring(root, encoding="unicode")


def pixel_space_vrt_xml(path: str) -> str:
    """The XML of a VRT showing the raster at ``path`` (absolute source path) with no
    georeference: same size, bands, data type, nodata and colour interpretation; overviews
    of the source are used. Open it with ``gdal.Open(xml)`` or write it to a file."""
    path = os.path.abspath(os.fspath(path))
    src = _open(path)
    try:
        vrt = gdal.Translate("", src, format="VRT")
    except RuntimeError as exc:
        raise InputError(f"GDAL cannot read the scan {path!r}: {exc}.") from exc
    if vrt is None:
        raise InputError(f"GDAL cannot read the scan {path!r}: {gdal.GetLastErrorMsg()}.")
    xml = vrt.GetMetadata("xml:VRT")[0]
    vrt = None
    return strip_georeference(xml)
