"""The GCP dock's shared pieces: table columns, colours, algorithm ids, tr() (context "GcpDock"),
bilinear DEM sampling, the sortable table item and the residual scale (moved from gcp_dock.py)."""

from __future__ import annotations

import math

from qgis.core import (
    QgsRasterLayer,
    QgsRectangle,
)
from qgis.PyQt.QtCore import QCoreApplication, Qt
from qgis.PyQt.QtGui import QColor
from qgis.PyQt.QtWidgets import (
    QTableWidgetItem,
)

from .dock_base import natural_key
from .scan_canvas import RESIDUAL_COLOR as SCAN_RESIDUAL_COLOR

GCP_COLOR = QColor(0, 200, 255)
CHECK_COLOR = QColor(255, 140, 0)
RESIDUAL_COLOR = SCAN_RESIDUAL_COLOR  # magenta, readable next to the cyan/orange marks
PREDICTED = QColor(255, 230, 0)
VENDOR_COLOR = QColor(150, 150, 150)  # residuals of an RPC as given, before refinement
(C_ID, C_COL, C_ROW, C_X, C_Y, C_Z, C_ZSRC, C_USE, C_CHECK, C_VPX, C_VM, C_DX, C_DY) = range(13)
N_COLUMNS = 13
ID_ROLE = Qt.UserRole + 1  # the GCP id on every cell: rows stay tied to their GCP when sorted
SORT_ROLE = Qt.UserRole + 2  # the number a numeric column sorts by
ALG_RPC = "rpcortho:generaterpcvrt"
ALG_ORTHO = "rpcortho:orthorectify"
ALG_REFINE = "rpcortho:refinerpc"


def tr(text: str) -> str:
    return QCoreApplication.translate("GcpDock", text)


def sample_bilinear(layer: QgsRasterLayer, x: float, y: float, band: int = 1) -> float | None:
    """Bilinear value of `layer` at (x, y) in the layer's CRS; None outside or on no-data.

    Pixel centres are at (i + 0.5) pixel sizes from the raster's corner (GDAL).
    """
    provider = layer.dataProvider()
    ext = layer.extent()
    w, h = layer.width(), layer.height()
    if w < 1 or h < 1:
        return None
    sx = ext.width() / w
    sy = ext.height() / h
    u = (x - ext.xMinimum()) / sx - 0.5
    v = (ext.yMaximum() - y) / sy - 0.5
    if u < -0.5 or v < -0.5 or u > w - 0.5 or v > h - 0.5:
        return None
    i0 = min(max(int(math.floor(u)), 0), max(w - 2, 0))
    j0 = min(max(int(math.floor(v)), 0), max(h - 2, 0))
    nw, nh = min(2, w), min(2, h)
    rect = QgsRectangle(
        ext.xMinimum() + i0 * sx,
        ext.yMaximum() - (j0 + nh) * sy,
        ext.xMinimum() + (i0 + nw) * sx,
        ext.yMaximum() - j0 * sy,
    )
    block = provider.block(band, rect, nw, nh)
    vals = []
    for j in range(nh):
        for i in range(nw):
            if block.isNoData(j, i):
                return None
            vals.append(block.value(j, i))
    fu = min(max(u - i0, 0.0), 1.0) if nw == 2 else 0.0
    fv = min(max(v - j0, 0.0), 1.0) if nh == 2 else 0.0
    if nw == 1 and nh == 1:
        return float(vals[0])
    if nw == 1:
        return float(vals[0] * (1 - fv) + vals[1] * fv)
    if nh == 1:
        return float(vals[0] * (1 - fu) + vals[1] * fu)
    top = vals[0] * (1 - fu) + vals[1] * fu
    bottom = vals[2] * (1 - fu) + vals[3] * fu
    return float(top * (1 - fv) + bottom * fv)


class _GcpItem(QTableWidgetItem):
    """A cell that sorts numerically when it has a number (SORT_ROLE), else by its text;
    empty cells last."""

    def __lt__(self, other) -> bool:
        a, b = self.data(SORT_ROLE), other.data(SORT_ROLE)
        if a is not None or b is not None:
            if a is None or b is None:
                return b is None and a is not None
            return float(a) < float(b)
        return natural_key(self.text()) < natural_key(other.text())


def z_source_text(z_source: str) -> str:
    """The table's words for a GCP's `z_source` (project-format.md): typed, from the GCP file,
    or sampled from the DEM layer named."""
    if z_source.startswith("dem:"):
        return tr("DEM {name}").format(name=z_source[4:])
    return {"manual": tr("typed"), "gcp file": tr("GCP file")}.get(z_source, z_source)


def _rms_px(session) -> float:
    live = getattr(session, "rpc_live", None)
    if live is not None and live.vendor:  # an RPC scene: both sets of vectors on the RPC's scale
        v = math.sqrt(sum(r.length_px**2 for r in live.vendor.values()) / len(live.vendor))
        return v if math.isfinite(v) and v > 0 else 1.0
    r = session.resection
    if r is None:
        return 1.0
    v = r.rms_px
    return v if math.isfinite(v) and v > 0 else 1.0
