"""The orientation project's data model: the dataclasses a project file holds, and its constants.

Conventions (method.md §1): pixel coordinates are GDAL's — col to the right, row down, origin at
the top-left *corner* of the top-left pixel. Image-space coordinates are millimetres in the
calibration-report frame; distortion is µm as a function of mm; ground coordinates are metres
(or degrees for a geographic GCP CRS). The schema: docs/project-format.md.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any

from ..files.paths import PROJECT_SUFFIX
from .frame_records import KnownExterior, LensModel

FORMAT_NAME = "rpc_ortho.project"
FORMAT_VERSION = 2  # 2: digital cameras, lens models, known exterior orientation (frame_records)

INTERIOR_MODELS = ("affine", "similarity", "projective")
FRAMES = ("projected", "enu")
DEM_HEIGHTS = ("auto", "ellipsoidal", "orthometric")  # = core.ortho.dem_heights.DEM_HEIGHTS
HEIGHT_MODES = ("consistent", "ellipsoidal")
RPC_ORDERS = (1, 2, 3)
Z_SOURCES_FIXED = ("manual", "gcp file")
Z_SOURCE_DEM_PREFIX = "dem:"


# --------------------------------------------------------------------------- model


@dataclass
class ImageInfo:
    """The raw scan: absolute path in memory (relative to the project file on disk)."""

    path: str
    width_px: int
    height_px: int


@dataclass
class DistortionTable:
    """Radial distortion as tabulated in the calibration report.

    `delta_r_um[i]` is Δr (µm) at radial distance `r_mm[i]` (mm). `sign` = +1 when the
    table is "measured minus ideal, positive outward" (method.md §3), −1 for the
    opposite convention. `with_k0` / `with_r7` choose the polynomial terms fitted.
    """

    r_mm: list[float]
    delta_r_um: list[float]
    sign: int = 1
    with_k0: bool = True
    with_r7: bool = False


@dataclass
class CameraCalibration:
    """The camera calibration report: everything in millimetres, image space."""

    focal_mm: float
    principal_point_mm: tuple[float, float] = (0.0, 0.0)
    symmetry_point_mm: tuple[float, float] | None = None  # None: equal to the PPA
    fiducials_mm: dict[str, tuple[float, float]] = field(default_factory=dict)
    distortion: DistortionTable | None = None
    name: str = ""
    # digital frame cameras (version 2, core/project/frame_records.py): one of the two below,
    # the principal point then optionally in GDAL pixels instead of principal_point_mm
    pixel_size_um: float | None = None
    sensor_size_mm: tuple[float, float] | None = None
    principal_point_px: tuple[float, float] | None = None
    lens: LensModel | None = None  # Brown–Conrady, instead of the radial `distortion` table


@dataclass
class FiducialMeasurement:
    """A fiducial mark measured on the scan, GDAL pixel coordinates."""

    id: str
    col: float
    row: float
    enabled: bool = True


@dataclass
class ControlPoint:
    """A ground control point: pixel position and ground coordinates.

    `crs` None means the project's `object_crs`. `z` None means not yet known (e.g.
    imported from a `.points` file, to be taken from a DEM). A check point (`check`)
    is measured but left out of the adjustment and reported separately; a disabled
    point (`enabled` False) is ignored altogether. `z_source` is "manual",
    "gcp file" or "dem:<layer name or path>".
    """

    id: str
    col: float
    row: float
    x: float
    y: float
    z: float | None = None
    crs: str | None = None
    enabled: bool = True
    check: bool = False
    z_source: str = "manual"


@dataclass
class Settings:
    """Solution settings (see docs/project-format.md)."""

    frame: str = "enu"  # "enu" (rigorous: local ENU through ECEF) | "projected" (published flat frame)
    height_mode: str = "consistent"  # "consistent" | "ellipsoidal" (method.md §6)
    geoid_grid: str | None = None  # PROJ grid, e.g. "egm96_15.gtx"; ellipsoidal mode only
    use_distortion: bool = True
    blunder_threshold: float = 3.0  # standardized residual above which a GCP is flagged
    max_iterations: int = 50
    rpc_order: int = 3
    height_range_m: tuple[float, float] | None = None  # None: from the GCPs / DEM
    height_margin_m: float = 0.0
    dem: str | None = None  # absolute path in memory, relative to the project on disk
    refraction: bool = True  # atmospheric refraction (standard atmosphere) in the camera model
    # what the DEM's heights are for Orthorectify with ellipsoidal RPCs (core/ortho/dem_heights.py):
    dem_heights: str = "auto"  # "auto" (its compound CRS, else geoid_grid) | "ellipsoidal" | "orthometric"
    dem_geoid: str | None = None  # the DEM's geoid: a grid file name/path or a vertical CRS (EPSG:3855)


# What a *missing* settings key means in a file on disk: the behaviour of the plugin that
# wrote it. Files older than the rigorous defaults solved in the flat projected frame
# without refraction, so a file without these keys keeps doing so; new projects get the
# dataclass defaults above (ENU frame, refraction on). Saved files always carry both keys.
LEGACY_SETTINGS = {"frame": "projected", "refraction": False}


@dataclass
class Project:
    """The whole orientation project document."""

    image: ImageInfo
    camera: CameraCalibration
    object_crs: str
    interior_model: str = "affine"
    fiducials: list[FiducialMeasurement] = field(default_factory=list)
    gcps: list[ControlPoint] = field(default_factory=list)
    settings: Settings = field(default_factory=Settings)
    extensions: dict[str, Any] = field(default_factory=dict)  # free-form, kept verbatim
    exterior: KnownExterior | None = None  # a known exterior orientation (version 2)

    def fiducial_pairs(self, enabled_only: bool = True):
        """(ids, pixel (N,2) col,row, image_mm (N,2) ξ,η) of measured fiducials known to the camera."""
        ids, pix, mm = [], [], []
        for f in self.fiducials:
            if enabled_only and not f.enabled:
                continue
            if f.id in self.camera.fiducials_mm:
                ids.append(f.id)
                pix.append((f.col, f.row))
                mm.append(tuple(self.camera.fiducials_mm[f.id]))
        return ids, pix, mm


def default_project_path(image_path: str) -> str:
    """`<folder>/<scan base name>.rpcortho.json` beside the scan."""
    folder, name = os.path.split(os.path.abspath(image_path))
    stem = os.path.splitext(name)[0]
    return os.path.join(folder, stem + PROJECT_SUFFIX)
