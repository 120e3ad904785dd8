"""Defaults of the Processing dialogs taken from the open QGIS project, instead of the active layer.

Without a default, QGIS pre-selects the active layer for every raster parameter: Orthorectify then
offered the last orthophoto as both its input and its DEM. `apply_orthorectify_defaults(alg)`
(called at the end of Orthorectify's initAlgorithm, in the QGIS desktop only — never under
qgis_process, so a script or model never gets a guessed layer) sets
- INPUT: the topmost raster layer (Layers panel; a new layer goes on top) with RPC metadata;
- DEM: the topmost single-band, georeferenced, non-Byte raster without RPCs (a DEM:
  Float32/Int16…; an 8-bit orthophoto or scan is never taken for one); with none loaded, the DEM
  file of the RPC raster's project (the dock's DEM) — DEM is required, so without any default
  QGIS would pre-select the active layer (an orthophoto) again;
- TARGET_CRS: the object CRS of the project the chosen RPC raster was made for (its
  RPCORTHO_PROJECT metadata) — the GCPs' CRS —, else the QGIS project's CRS when projected.

`apply_generate_rpc_vrt_defaults(alg)` (Generate RPC VRT's initAlgorithm, desktop only too) takes
the orientation project of the selected scan (the active layer), else of the topmost
raster layer that has one (`<scan>.rpcortho.json` beside it, or an RPC raster's RPCORTHO_PROJECT),
and sets
- GCP_CRS: that project's object CRS (the GCPs' CRS);
- DEM: that project's DEM file (settings.dem) when it reads as a DEM (one band, georeferenced,
  not Byte) — never a guessed loaded layer: the DEM changes the RPC's height range.
"""

from __future__ import annotations

import os

from osgeo import gdal
from qgis.core import QgsProject, QgsRasterLayer


def in_desktop() -> bool:
    """True inside the QGIS desktop (an iface), False under qgis_process or a bare QgsApplication."""
    try:
        from qgis.utils import iface
    except ImportError:
        return False
    return iface is not None and hasattr(iface, "mainWindow")


def _open(path: str):
    gdal.PushErrorHandler("CPLQuietErrorHandler")
    try:
        return gdal.OpenEx(path, gdal.OF_RASTER | gdal.OF_READONLY)
    except RuntimeError:
        return None
    finally:
        gdal.PopErrorHandler()


def _raster_layers() -> list[QgsRasterLayer]:
    """The project's GDAL raster layers on files in the Layers panel's order, top first (QGIS
    puts a newly added layer on top), then any not in the layer tree. Not mapLayers()'s order:
    that is sorted by layer id (the name first), not by when a layer was added."""
    project = QgsProject.instance()
    tree = [node.layer() for node in project.layerTreeRoot().findLayers()]
    rest = [lyr for lyr in project.mapLayers().values() if lyr not in tree]
    return [
        lyr
        for lyr in tree + rest
        if isinstance(lyr, QgsRasterLayer) and lyr.providerType() == "gdal" and os.path.exists(lyr.source())
    ]


def rpc_raster_layer() -> QgsRasterLayer | None:
    for lyr in _raster_layers():
        ds = _open(lyr.source())
        if ds is not None and ds.GetMetadata("RPC"):
            return lyr
    return None


def dem_layer() -> QgsRasterLayer | None:
    for lyr in _raster_layers():
        ds = _open(lyr.source())
        if ds is None or ds.RasterCount != 1 or ds.GetMetadata("RPC"):
            continue
        gt = ds.GetGeoTransform(can_return_null=True)
        if gt is None or ds.GetRasterBand(1).DataType == gdal.GDT_Byte:
            continue
        return lyr
    return None


def _project_of(rpc_layer: QgsRasterLayer | None):
    """The orientation project `rpc_layer` was made for (its RPCORTHO_PROJECT), or None."""
    if rpc_layer is None:
        return None
    from ..core.files import marked_project

    project_path = marked_project(rpc_layer.source())
    if not project_path or not os.path.isfile(project_path):
        return None
    try:
        from ..core.project import load

        return load(project_path)
    except Exception:  # noqa: BLE001 - a project that cannot be read gives no default, no error
        return None


def gcp_crs_of(rpc_layer: QgsRasterLayer | None) -> str:
    """The object CRS (the GCPs' CRS) of the project `rpc_layer` was made for, or ''."""
    project = _project_of(rpc_layer)
    return (project.object_crs or "") if project is not None else ""


def project_dem_of(rpc_layer: QgsRasterLayer | None) -> str:
    """The DEM file of the project `rpc_layer` was made for (the dock's DEM, settings.dem) when it
    exists and reads as a DEM (one band, georeferenced, not Byte), or ''."""
    return _project_dem(_project_of(rpc_layer))


def _project_dem(project) -> str:
    """`project`'s DEM file (settings.dem) when it exists and reads as a DEM, or ''."""
    path = project.settings.dem if project is not None else None
    if not path or not os.path.isfile(path):
        return ""
    ds = _open(path)
    if ds is None or ds.RasterCount != 1 or ds.GetGeoTransform(can_return_null=True) is None:
        return ""
    return path if ds.GetRasterBand(1).DataType != gdal.GDT_Byte else ""


def apply_orthorectify_defaults(alg) -> None:
    if not in_desktop():
        return
    rpc = rpc_raster_layer()
    if rpc is not None:
        alg.parameterDefinition("INPUT").setDefaultValue(rpc.id())
    dem = dem_layer()
    if dem is not None:
        alg.parameterDefinition("DEM").setDefaultValue(dem.id())
    elif project_dem_of(rpc):  # no DEM loaded: the project's (else QGIS would take the active layer)
        alg.parameterDefinition("DEM").setDefaultValue(project_dem_of(rpc))
    crs = gcp_crs_of(rpc)
    if not crs:
        project_crs = QgsProject.instance().crs()
        crs = project_crs.authid() if project_crs.isValid() and not project_crs.isGeographic() else ""
    if crs:
        alg.parameterDefinition("TARGET_CRS").setDefaultValue(crs)


def _active_layer():
    try:
        from qgis.utils import iface
    except ImportError:
        return None
    return iface.activeLayer() if iface is not None and hasattr(iface, "activeLayer") else None


def scan_project():
    """The orientation project of the selected scan (the active raster layer), else of the most
    recently added raster layer that has one: `<scan>.rpcortho.json` beside a scan, or the
    RPCORTHO_PROJECT of an RPC raster made from it; None when no layer has a readable one."""
    from ..core.files import marked_project
    from ..core.project import default_project_path, load

    active = _active_layer()
    layers = _raster_layers()
    if isinstance(active, QgsRasterLayer) and active in layers:
        layers.remove(active)
        layers.insert(0, active)
    for lyr in layers:
        source = lyr.source()
        for path in (marked_project(source), default_project_path(source)):
            if path and os.path.isfile(path):
                try:
                    return load(path)
                except Exception:  # noqa: BLE001 - an unreadable project gives no default, no error
                    continue
    return None


def apply_generate_rpc_vrt_defaults(alg) -> None:
    if not in_desktop():
        return
    project = scan_project()
    if project is None:
        return
    if project.object_crs:
        alg.parameterDefinition("GCP_CRS").setDefaultValue(project.object_crs)
    dem = _project_dem(project)
    if dem:
        alg.parameterDefinition("DEM").setDefaultValue(dem)
