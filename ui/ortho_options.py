"""The Ground control dock's Orthorectify options (a tab): resampling, resolution, output file.

`OrthoOptions.parameters(default_output)` gives Orthorectify's RESAMPLING (index into
core.ortho.RESAMPLING_METHODS), RESOLUTION (m; 0 = the GSD of the RPCs) and OUTPUT (the chosen
file, else `default_output`, `<scan>_ortho.tif` beside the scan). An existing file is still
replaced only when the dock made it for this project (GcpDock._replace_own_output).
"""

from __future__ import annotations

from qgis.gui import QgsFileWidget
from qgis.PyQt.QtCore import QCoreApplication
from qgis.PyQt.QtWidgets import QComboBox, QDoubleSpinBox, QFormLayout, QWidget


def tr(text: str) -> str:
    return QCoreApplication.translate("OrthoOptions", text)


class OrthoOptions(QWidget):
    def __init__(self, parent=None) -> None:
        super().__init__(parent)
        from ..core import ortho

        self.setObjectName("orthoOptions")
        form = QFormLayout(self)
        form.setRowWrapPolicy(QFormLayout.WrapLongRows)
        self.resamplingCombo = QComboBox(self)
        self.resamplingCombo.setObjectName("resamplingCombo")
        for name in ortho.RESAMPLING_METHODS:
            self.resamplingCombo.addItem(name, name)
        self.resamplingCombo.setToolTip(
            tr("near keeps the scan's grey values (gdalwarp's default); bilinear/cubic are smoother.")
        )
        form.addRow(tr("Resampling"), self.resamplingCombo)
        self.resolutionSpin = QDoubleSpinBox(self)
        self.resolutionSpin.setObjectName("resolutionSpin")
        self.resolutionSpin.setDecimals(3)
        self.resolutionSpin.setRange(0.0, 10000.0)
        self.resolutionSpin.setSuffix(" m")
        self.resolutionSpin.setSpecialValueText(tr("GSD of the RPCs"))
        self.resolutionSpin.setToolTip(
            tr("Pixel size of the orthophoto (target CRS units); 0: the GSD of the RPCs")
        )
        form.addRow(tr("Resolution"), self.resolutionSpin)
        self.outputWidget = QgsFileWidget(self)
        self.outputWidget.setObjectName("orthoOutputWidget")
        self.outputWidget.setStorageMode(QgsFileWidget.SaveFile)
        self.outputWidget.setFilter(tr("GeoTIFF (*.tif *.tiff)"))
        self.outputWidget.setToolTip(tr("Empty: <scan>_ortho.tif beside the scan"))
        form.addRow(tr("Orthophoto"), self.outputWidget)

    def set_default_output(self, path: str) -> None:
        self.outputWidget.lineEdit().setPlaceholderText(path)

    def parameters(self, default_output: str) -> dict:
        out = self.outputWidget.filePath().strip()
        if out and not out.lower().endswith((".tif", ".tiff")):
            out += ".tif"
        return {
            "RESAMPLING": self.resamplingCombo.currentIndex(),
            "RESOLUTION": float(self.resolutionSpin.value()),
            "OUTPUT": out or default_output,
        }
