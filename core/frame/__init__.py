"""The frame photo: interior orientation, camera and lens, exterior orientation, space resection,
atmospheric refraction, and the oriented photo as a sensor model.

The public names below are the package's API (ui/ and provider/ import only these); the
modules are interior, exterior, camera, refraction, resection (records in resection_result, the
adjustment in collinearity) and sensor; digital (digital frames: pixel pitch, no fiducials), lens
(Brown–Conrady) and attitude (known exterior orientations and their angle conventions);
fiducials (mark kinds, snapping a click to a mark, automatic detection of a camera's marks).
"""

from .._lazy import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "attitude": (
            "ANGLE_CONVENTIONS",
            "angle_convention",
            "angles_from_rotation_deg",
            "known_exterior",
            "rotation_from_angles",
        ),
        "camera": (
            "FrameCamera",
            "FramePhoto",
            "RadialDistortion",
        ),
        "digital": (
            "check_principal_point",
            "digital_interior",
            "pixel_pitch_um",
            "principal_point_mm_from_pixels",
            "principal_point_pixels_from_mm",
        ),
        "exterior": (
            "ExteriorOrientation",
            "angles_from_rotation",
            "ground_to_image",
            "image_to_ground",
            "rotation_matrix",
        ),
        "fiducials": (
            "DetectedMark",
            "Detection",
            "DetectionCancelled",
            "GdalScan",
            "MarkSpec",
            "MarkTemplate",
            "detect_fiducials",
            "estimate_radius_px",
            "learned_template",
            "read_centred",
            "render_template",
            "snap_to_mark",
        ),
        "interior": ("InteriorOrientation",),
        "lens": ("BrownDistortion",),
        "refraction": (
            "AtmosphericRefraction",
            "bertram_k_urad",
        ),
        "resection": (
            "GroundControlPoint",
            "PointResidual",
            "ResectionResult",
            "orient_known",
            "resect",
            "resect_photo",
        ),
        "sensor": ("FrameSensor",),
    },
)
