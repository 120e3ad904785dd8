"""Processing algorithm `rpcortho:mosaicorthophotos`: the orthophotos of a batch (e.g. Orthorectify
run in batch mode) → one VRT mosaic (gdalbuildvrt through the GDAL API, core.ortho.build_mosaic).

The layers are resolved to file paths in `prepareAlgorithm` (the main thread, where QGIS's
layers live); `processAlgorithm` only passes paths to the core.
"""

from __future__ import annotations

from qgis.core import (
    QgsProcessing,
    QgsProcessingAlgorithm,
    QgsProcessingException,
    QgsProcessingOutputNumber,
    QgsProcessingParameterBoolean,
    QgsProcessingParameterFileDestination,
    QgsProcessingParameterMultipleLayers,
)
from qgis.PyQt.QtCore import QCoreApplication

from ..core import OrientationError


def tr(text: str) -> str:
    return QCoreApplication.translate("MosaicOrthophotos", text)


class MosaicOrthophotosAlgorithm(QgsProcessingAlgorithm):
    INPUTS = "INPUTS"
    OVERWRITE = "OVERWRITE"
    OUTPUT = "OUTPUT"

    def name(self) -> str:
        return "mosaicorthophotos"

    def displayName(self) -> str:
        return tr("Mosaic orthophotos (VRT)")

    def group(self) -> str:
        return tr("Orthorectification")

    def groupId(self) -> str:
        return "orthorectification"

    def shortHelpString(self) -> str:
        return tr(
            "Joins orthophotos into one VRT mosaic (what gdalbuildvrt makes), e.g. the results of "
            "Orthorectify in batch mode. All orthophotos must share the CRS and the bands; the mosaic "
            "takes the finest pixel size; where they overlap the later one in the list is on top, "
            "except where it has no data (nodata or alpha). Nothing is copied: the VRT refers to the "
            "orthophotos."
        )

    def createInstance(self):
        return MosaicOrthophotosAlgorithm()

    def initAlgorithm(self, config=None):
        p = QgsProcessingParameterMultipleLayers(self.INPUTS, tr("Orthophotos"), QgsProcessing.TypeRaster)
        p.setHelp(tr("The orthophotos, in drawing order (the last one on top)."))
        self.addParameter(p)
        p = QgsProcessingParameterBoolean(
            self.OVERWRITE, tr("Overwrite an existing mosaic"), defaultValue=False
        )
        p.setHelp(tr("Replace an existing file of that name; an orthophoto is never replaced."))
        self.addParameter(p)
        p = QgsProcessingParameterFileDestination(self.OUTPUT, tr("Mosaic VRT"), fileFilter="VRT (*.vrt)")
        p.setHelp(tr("The VRT written (its paths to the orthophotos relative to it where possible)."))
        self.addParameter(p)
        self.addOutput(QgsProcessingOutputNumber("COUNT", tr("Orthophotos in the mosaic")))

    def prepareAlgorithm(self, parameters, context, feedback) -> bool:
        layers = self.parameterAsLayerList(parameters, self.INPUTS, context)
        self._sources = [layer.source() for layer in layers]
        return True

    def processAlgorithm(self, parameters, context, feedback):
        from ..core import ortho

        sources = getattr(self, "_sources", None)
        if sources is None:  # not prepared (a direct call): resolve here
            sources = [
                layer.source() for layer in self.parameterAsLayerList(parameters, self.INPUTS, context)
            ]
        output = self.parameterAsFileOutput(parameters, self.OUTPUT, context)
        if not output.lower().endswith(".vrt"):
            raise QgsProcessingException(
                tr("The mosaic is a VRT: give a file name ending in .vrt, not ") + output
            )
        try:
            info = ortho.build_mosaic(
                sources, output, overwrite=self.parameterAsBool(parameters, self.OVERWRITE, context)
            )
        except OrientationError as exc:
            raise QgsProcessingException(str(exc)) from exc
        feedback.pushInfo(
            f"{len(sources)} " + tr("orthophotos → ") + f"{info['output']}: {info['width_px']} × "
            f"{info['height_px']} px, {info['pixel_size'][0]:g} × {info['pixel_size'][1]:g} "
            + tr("(CRS units) per pixel, ")
            + str(info["crs"])
        )
        return {self.OUTPUT: info["output"], "COUNT": len(sources)}
