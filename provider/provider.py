"""The `rpcortho` Processing provider."""

from __future__ import annotations

import os

from qgis.core import QgsProcessingProvider
from qgis.PyQt.QtCore import QCoreApplication
from qgis.PyQt.QtGui import QIcon

PLUGIN_DIR = os.path.dirname(os.path.dirname(__file__))


class RpcOrthoProvider(QgsProcessingProvider):
    """Provider id `rpcortho`; algorithms are listed in `algorithm_classes()`."""

    def id(self) -> str:
        return "rpcortho"

    def name(self) -> str:
        return QCoreApplication.translate("RpcOrtho", "RPC Ortho")

    def longName(self) -> str:  # noqa: N802
        return self.name()

    def icon(self) -> QIcon:
        return QIcon(os.path.join(PLUGIN_DIR, "resources", "icon.svg"))

    def helpId(self) -> str:  # noqa: N802
        return "rpcortho"

    def loadAlgorithms(self) -> None:  # noqa: N802
        for cls in algorithm_classes():
            self.addAlgorithm(cls())


def algorithm_classes() -> list:
    """Every algorithm class of the provider (each lives in its own module)."""
    classes = []
    from .generate_rpc_vrt import GenerateRpcVrtAlgorithm

    classes.append(GenerateRpcVrtAlgorithm)
    from .solve_orientation import SolveOrientationAlgorithm

    classes.append(SolveOrientationAlgorithm)
    from .pushbroom_rpc import PushbroomRpcAlgorithm

    classes.append(PushbroomRpcAlgorithm)
    from .orthorectify import OrthorectifyAlgorithm

    classes.append(OrthorectifyAlgorithm)
    from .refine_rpc import RefineRpcAlgorithm

    classes.append(RefineRpcAlgorithm)
    from .batch_rpc import BatchRpcAlgorithm

    classes.append(BatchRpcAlgorithm)
    from .detect_fiducials import DetectFiducialsAlgorithm

    classes.append(DetectFiducialsAlgorithm)
    from .mosaic_orthophotos import MosaicOrthophotosAlgorithm

    classes.append(MosaicOrthophotosAlgorithm)
    # Algorithms register here as they land (see provider/*.py).
    from .help import install

    for cls in classes:
        install(cls)  # its own icon and its bundled help page (provider/help.py)
    return classes
