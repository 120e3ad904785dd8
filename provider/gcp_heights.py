"""GCP heights from a DEM, for Generate RPC VRT and Refine RPC with GCPs (not an algorithm).

Its messages keep the translation context of Generate RPC VRT ("GenerateRpcVrt"), where they
were written first, so the Hungarian translation serves both algorithms unchanged.
"""

from __future__ import annotations

import os

import numpy as np
from qgis.core import QgsProcessingException
from qgis.PyQt.QtCore import QCoreApplication


def tr(text: str) -> str:
    return QCoreApplication.translate("GenerateRpcVrt", text)


def heights_from_dem(gcps, dem_path: str, gcp_crs: str) -> None:
    """Fill missing GCP heights (in place) by bilinear interpolation in the DEM (any CRS)."""
    from osgeo import gdal, osr

    ds = gdal.Open(dem_path)
    if ds is None:
        raise QgsProcessingException(tr("Cannot open the DEM ") + dem_path)
    src = osr.SpatialReference()
    if src.SetFromUserInput(gcp_crs) != 0:
        raise QgsProcessingException(tr("The GCP CRS is not a CRS GDAL knows: ") + str(gcp_crs)[:200])
    src.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    dst = ds.GetSpatialRef()
    if dst is None:
        raise QgsProcessingException(
            tr("The DEM has no CRS, so the GCP heights cannot be taken from it: ")
            + dem_path
            + tr(" (assign its CRS, e.g. with gdal_edit.py -a_srs, or give the GCP heights)")
        )
    dst.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    try:
        ct = osr.CoordinateTransformation(src, dst)
    except Exception:  # noqa: BLE001 - GDAL raises its own error type, or RuntimeError
        ct = None
    if ct is None:
        raise QgsProcessingException(tr("No coordinate transformation from the GCP CRS to the DEM's CRS."))
    gt = ds.GetGeoTransform()
    band = ds.GetRasterBand(1)
    nodata = band.GetNoDataValue()
    for g in gcps:
        if g.z is not None:
            continue
        try:
            x, y, _ = ct.TransformPoint(g.x, g.y)
        except Exception:  # noqa: BLE001 - GDAL raises its own error type, or RuntimeError
            x = y = float("nan")
        u = (x - gt[0]) / gt[1] - 0.5
        v = (y - gt[3]) / gt[5] - 0.5
        if not (np.isfinite(u) and np.isfinite(v)):
            raise QgsProcessingException(
                tr("GCP ")
                + str(g.id)
                + tr(" cannot be placed on the DEM: check the GCP CRS and coordinates.")
            )
        i, j = int(np.floor(u)), int(np.floor(v))
        if i < 0 or j < 0 or i + 1 >= ds.RasterXSize or j + 1 >= ds.RasterYSize:
            raise QgsProcessingException(
                tr("GCP ") + str(g.id) + tr(" lies outside the DEM: give its height or a DEM that covers it.")
            )
        w = band.ReadAsArray(i, j, 2, 2).astype(float)
        if nodata is not None and np.any(w == nodata):
            raise QgsProcessingException(tr("The DEM has no data at GCP ") + str(g.id))
        fu, fv = u - i, v - j
        g.z = float((w[0, 0] * (1 - fu) + w[0, 1] * fu) * (1 - fv) + (w[1, 0] * (1 - fu) + w[1, 1] * fu) * fv)
        g.z_source = "dem:" + os.path.basename(dem_path)
