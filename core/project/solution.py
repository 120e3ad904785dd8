"""`OrientationSolution`: everything `solve_project` (orientation.py) found for a frame photo."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..frame.camera import FrameCamera, FramePhoto, RadialDistortion
from ..frame.exterior import ExteriorOrientation
from ..frame.interior import InteriorOrientation
from ..frame.lens import BrownDistortion
from ..frame.resection import GroundControlPoint, ResectionResult
from ..geodesy import HeightConverter
from .document import Project


@dataclass
class OrientationSolution:
    """Everything `solve_project` found, in the object frame `frame`.

    `gcps` are the resection's inputs (object CRS, heights as used); `heights` says which
    height system the frame's z (and the RPC's h) is in: "as given" (consistent-datum
    mode) or "ellipsoidal".
    """

    project: Project
    interior: InteriorOrientation
    camera: FrameCamera
    distortion: RadialDistortion | BrownDistortion | None
    resection: ResectionResult
    photo: FramePhoto
    frame: Any
    object_crs: Any  # pyproj.CRS
    gcps: list[GroundControlPoint]
    heights: str
    geoid: HeightConverter | None = None
    unused_fiducials: list[str] = field(default_factory=list)
    skipped_gcps: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    frame_cost: dict | None = None  # projected frame only: `flat_frame_cost`
    frame_warning: str | None = None  # the flat frame's cost above FLAT_FRAME_WARN_GSD (also in warnings)
    known_exterior: ExteriorOrientation | None = None  # the project's known EO in `frame`
    known_comparison: dict | None = None  # resected − known (known_orientation.comparison)

    @property
    def gsd_m(self) -> float:
        """Approximate ground sampling distance (m): scan pixel size × image scale number."""
        return float(self.interior.pixel_size_um * 1e-6 * self.resection.scale)

    @property
    def exterior(self) -> ExteriorOrientation:
        return self.resection.exterior

    @property
    def centre_crs(self) -> np.ndarray:
        """Projection centre (X0, Y0, Z0) in the object CRS (metres, or degrees if geographic)."""
        return np.asarray(self.resection.centre_crs, float)

    def sensor(self, **kwargs):
        """The rigorous `FrameSensor` (core/frame/sensor.py) of the oriented photo for the RPC engine:
        ground (lon°, lat°, h m in this solution's height system) ↔ GDAL pixel."""
        from ..frame.sensor import FrameSensor

        return FrameSensor(self.photo, self.frame, **kwargs)
