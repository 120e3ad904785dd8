"""Raster-layer parameters read in the main thread, for algorithms that run in a worker thread.

The docks and the Processing dialog run our algorithms as a `QgsProcessingAlgRunnerTask`:
`prepareAlgorithm` runs in the thread that made the task (the main thread) and
`processAlgorithm` in a QThreadPool worker. A raster-layer parameter given as a path or a
layer id resolves, through the context's project, to the project's own `QgsRasterLayer`,
which lives in the main thread and is used there (rendering, reloads, removal) at the same
time; `QgsMapLayer` is not thread-safe. So the layers are resolved in `prepareAlgorithm`
and only plain values (path, size, validity) reach `processAlgorithm`.
"""

from __future__ import annotations


class RasterSnapshot:
    """Path, size and validity of a raster layer (or None), taken where the layer lives.

    The methods mirror the `QgsRasterLayer` ones the algorithms use."""

    __slots__ = ("_height", "_source", "_valid", "_width")

    def __init__(self, layer) -> None:
        self._source = layer.source()
        self._valid = bool(layer.isValid())
        self._width = int(layer.width()) if self._valid else 0
        self._height = int(layer.height()) if self._valid else 0

    def source(self) -> str:
        return self._source

    def isValid(self) -> bool:
        return self._valid

    def width(self) -> int:
        return self._width

    def height(self) -> int:
        return self._height


class MainThreadRasters:
    """Mixin for a `QgsProcessingAlgorithm`: `RASTER_PARAMETERS` are resolved in
    `prepareAlgorithm`; `processAlgorithm` reads them with `raster_parameter` (a
    `RasterSnapshot` or None), never a `QgsRasterLayer`."""

    RASTER_PARAMETERS: tuple[str, ...] = ()

    def _snapshot(self, parameters, name, context):
        layer = self.parameterAsRasterLayer(parameters, name, context)
        return None if layer is None else RasterSnapshot(layer)

    def prepareAlgorithm(self, parameters, context, feedback) -> bool:
        self._rasters = {name: self._snapshot(parameters, name, context) for name in self.RASTER_PARAMETERS}
        return True

    def raster_parameter(self, parameters, name, context):
        """The snapshot taken in `prepareAlgorithm` (taken now if the algorithm was not prepared)."""
        rasters = getattr(self, "_rasters", None)
        if rasters is not None and name in rasters:
            return rasters[name]
        return self._snapshot(parameters, name, context)
