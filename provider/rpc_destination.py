"""The RPC raster output of Generate RPC VRT and Refine RPC with GCPs (not an algorithm).

`RpcRasterDestination` is the parameter (a generated name ends in .vrt; `VrtDestination`: VRT
only), `default_destination` reads what the OUTPUT value asks for, `other_extension` the path
to name instead of one whose extension the output cannot have (`misnamed_vrt`: both for a VRT
OUTPUT, as both algorithms refuse it), `load_written` makes the layer
QGIS loads on completion the file actually written.
"""

from __future__ import annotations

import os

from qgis.core import (
    QgsProcessing,
    QgsProcessingContext,
    QgsProcessingOutputLayerDefinition,
    QgsProcessingParameterRasterDestination,
)


class RpcRasterDestination(QgsProcessingParameterRasterDestination):
    """The raster destination of Generate RPC VRT: a temporary or generated file name ends in
    .vrt (the default format) instead of the provider's .tif; .tif is accepted for GeoTIFF."""

    def clone(self):
        copy = type(self)(
            self.name(),
            self.description(),
            self.defaultValue(),
            self.flags() & self.FlagOptional,
            self.createByDefault(),
        )
        copy.setFlags(self.flags())
        copy.setHelp(self.help())
        return copy

    def defaultFileExtension(self):
        return "vrt"

    def createFileFilter(self):
        return "VRT (*.vrt *.VRT);;GeoTIFF (*.tif *.tiff *.TIF *.TIFF)"

    def supportedOutputRasterLayerExtensions(self):
        return ["vrt", "tif", "tiff"]


class VrtDestination(RpcRasterDestination):
    """The raster destination of Refine RPC with GCPs: a VRT, nothing else (the file dialog
    offers only .vrt)."""

    def createFileFilter(self):
        return "VRT (*.vrt *.VRT)"

    def supportedOutputRasterLayerExtensions(self):
        return ["vrt"]


def other_extension(path: str | None, extensions: tuple[str, ...]) -> str | None:
    """``path`` with ``extensions[0]`` (".vrt") when it ends in an extension not among
    ``extensions`` (compared in lower case), else None (fine; also for no path, or a path
    without an extension: the writer adds the default one, as QGIS does)."""
    if not path:
        return None
    stem, ext = os.path.splitext(path)
    if not ext or ext.lower() in extensions:
        return None
    return stem + extensions[0]


def default_destination(value) -> tuple[bool, object]:
    """(the OUTPUT value asks for the default path, the project to load the result into):
    empty, None and a temporary output (string or QgsProcessingOutputLayerDefinition, as the
    Toolbox dialog passes it) mean the default path."""
    if isinstance(value, QgsProcessingOutputLayerDefinition):
        sink = value.sink.staticValue()
        return sink in (None, "", QgsProcessing.TEMPORARY_OUTPUT), value.destinationProject
    return value in (None, "", QgsProcessing.TEMPORARY_OUTPUT), None


def misnamed_vrt(alg, parameters, context, key: str = "OUTPUT") -> tuple[str, str] | None:
    """(the output path given, the .vrt path to use instead) when the VRT output ``key`` of
    ``alg`` was named with another extension (x.tif), else None (a default path, a .vrt name or
    no extension)."""
    if default_destination(parameters.get(key))[0]:
        return None
    output = alg.parameterAsOutputLayer(parameters, key, context)
    vrt = other_extension(output, (".vrt",))
    return None if vrt is None else (output, vrt)


def load_written(context, registered: str | None, written: str, project) -> None:
    """Make the layer loaded on completion the raster actually written: the registration of
    ``registered`` (the destination path, when the writer changed it) moves to ``written``;
    a default-path output the caller wants loaded (``project``) is registered."""
    layers = context.layersToLoadOnCompletion()
    if registered and registered in layers:
        if registered == written:
            return
        details = layers.pop(registered)
        layers[written] = details
        context.setLayersToLoadOnCompletion(layers)
    elif project is not None:
        context.addLayerToLoadOnCompletion(
            written, QgsProcessingContext.LayerDetails(os.path.basename(written), project, "OUTPUT")
        )
