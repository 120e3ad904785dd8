"""The frame photo: interior orientation, camera and lens, exterior orientation, space resection,
atmospheric refraction, and the oriented photo as a sensor model.

The public names below are the package's API (ui/ and provider/ import only these); the
modules are interior, exterior, camera, refraction, resection (records in resection_result, the
adjustment in collinearity) and sensor; digital (digital frames: pixel pitch, no fiducials), lens
(Brown–Conrady) and attitude (known exterior orientations and their angle conventions).
"""

from .attitude import (
    ANGLE_CONVENTIONS,
    angle_convention,
    angles_from_rotation_deg,
    known_exterior,
    rotation_from_angles,
)
from .camera import FrameCamera, FramePhoto, RadialDistortion
from .digital import (
    check_principal_point,
    digital_interior,
    pixel_pitch_um,
    principal_point_mm_from_pixels,
    principal_point_pixels_from_mm,
)
from .exterior import (
    ExteriorOrientation,
    angles_from_rotation,
    ground_to_image,
    image_to_ground,
    rotation_matrix,
)
from .interior import InteriorOrientation
from .lens import BrownDistortion
from .refraction import AtmosphericRefraction, bertram_k_urad
from .resection import GroundControlPoint, PointResidual, ResectionResult, orient_known, resect, resect_photo
from .sensor import FrameSensor

__all__ = [
    "ANGLE_CONVENTIONS",
    "AtmosphericRefraction",
    "BrownDistortion",
    "ExteriorOrientation",
    "FrameCamera",
    "FramePhoto",
    "FrameSensor",
    "GroundControlPoint",
    "InteriorOrientation",
    "PointResidual",
    "RadialDistortion",
    "ResectionResult",
    "angle_convention",
    "angles_from_rotation",
    "angles_from_rotation_deg",
    "bertram_k_urad",
    "check_principal_point",
    "digital_interior",
    "ground_to_image",
    "image_to_ground",
    "known_exterior",
    "orient_known",
    "pixel_pitch_um",
    "principal_point_mm_from_pixels",
    "principal_point_pixels_from_mm",
    "resect",
    "resect_photo",
    "rotation_from_angles",
    "rotation_matrix",
]
