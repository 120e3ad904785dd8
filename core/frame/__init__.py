"""The frame photo: interior orientation, camera and lens, exterior orientation, space resection,
atmospheric refraction, and the oriented photo as a sensor model.

The public names below are the package's API (ui/ and provider/ import only these); the
modules are interior, exterior, camera, refraction, resection and sensor.
"""

from .camera import FrameCamera, FramePhoto, RadialDistortion
from .exterior import (
    ExteriorOrientation,
    angles_from_rotation,
    ground_to_image,
    image_to_ground,
    rotation_matrix,
)
from .interior import InteriorOrientation
from .refraction import AtmosphericRefraction, bertram_k_urad
from .resection import GroundControlPoint, PointResidual, ResectionResult, resect, resect_photo
from .sensor import FrameSensor

__all__ = [
    "AtmosphericRefraction",
    "ExteriorOrientation",
    "FrameCamera",
    "FramePhoto",
    "FrameSensor",
    "GroundControlPoint",
    "InteriorOrientation",
    "PointResidual",
    "RadialDistortion",
    "ResectionResult",
    "angles_from_rotation",
    "bertram_k_urad",
    "ground_to_image",
    "image_to_ground",
    "resect",
    "resect_photo",
    "rotation_matrix",
]
