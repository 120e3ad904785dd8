"""The object frame and refraction choices shared by Generate RPC VRT and Solve orientation.

FRAME       enum: 0 = as the project says (new projects: rigorous), 1 = rigorous (local ENU
            through ECEF: Earth curvature and the map projection exact), 2 = projected flat
            frame (the published method; the report states its cost for the photo)
REFRACTION  enum: 0 = as the project says (new projects: on), 1 = on, 2 = off

Both are optional, so models and scripts saved before they existed keep working.
"""

from __future__ import annotations

from qgis.core import QgsProcessingParameterEnum
from qgis.PyQt.QtCore import QCoreApplication

FRAME = "FRAME"
REFRACTION = "REFRACTION"
FRAME_CHOICES = (None, "enu", "projected")
REFRACTION_CHOICES = (None, True, False)


def tr(text: str) -> str:
    return QCoreApplication.translate("GeometryParameters", text)


def geometry_parameters() -> list[tuple[QgsProcessingParameterEnum, str]]:
    """The FRAME and REFRACTION parameters with their help texts (advanced)."""
    frame = QgsProcessingParameterEnum(
        FRAME,
        tr("Object frame"),
        options=[
            tr("As in the project"),
            tr("Rigorous (local ENU through ECEF)"),
            tr("Projected flat frame (published method)"),
        ],
        defaultValue=0,
        optional=True,
    )
    refraction = QgsProcessingParameterEnum(
        REFRACTION,
        tr("Atmospheric refraction"),
        options=[tr("As in the project"), tr("Correct (standard atmosphere)"), tr("Do not correct")],
        defaultValue=0,
        optional=True,
    )
    return [
        (
            frame,
            tr(
                "The frame the collinearity is solved in. Rigorous (the default of new projects): a "
                "local Cartesian frame at the footprint, so Earth curvature and the projection's scale "
                "are exact. Projected: the published method, flat in the map projection; the report "
                "states its displacement for this photo (m and GSD) and warns above 0.2 GSD."
            ),
        ),
        (
            refraction,
            tr(
                "Correct the image points for atmospheric refraction (Bertram's K for the standard "
                "atmosphere, from the flying and terrain heights). New projects: on. The report gives "
                "its size at the image corner in µm and px either way."
            ),
        ),
    ]


def apply_geometry_choices(alg, parameters, context, settings) -> None:
    """Override the project's `settings.frame` / `settings.refraction` where the user chose."""
    frame = FRAME_CHOICES[alg.parameterAsEnum(parameters, FRAME, context)]
    if frame is not None:
        settings.frame = frame
    refraction = REFRACTION_CHOICES[alg.parameterAsEnum(parameters, REFRACTION, context)]
    if refraction is not None:
        settings.refraction = refraction
