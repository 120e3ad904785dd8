"""The frame photo: interior orientation, camera and lens, exterior orientation, space resection,
atmospheric refraction, and the oriented photo as a sensor model."""
