"""Many photos at once: a table of photos with known exterior orientations + one camera →
an RPC VRT per photo, each checked through GDAL, and the status of every row.

Per photo (`process_row`): the raster's size from GDAL; the interior orientation (digital:
the pixel size, `batch_eo.digital_interior`; film: the row's fiducial CSV fitted to the
camera's calibrated fiducials, affine); the exterior orientation from the row
(`batch_eo.exterior_from_angles`, the table's projected CRS as the object frame); the
standard atmosphere's refraction (Bertram) at the row's flying height over the mean terrain
height (optional); the terrain-independent RPC fit (core.rpc.fit) over the terrain height
range; the VRT (core.rpc.io.write_vrt: temp file + rename) and GDAL's own RPC transformer
against the rigorous model (`verify_with_gdal`, 400 points on 10 heights).

A row fails alone (`RowFailure` with its stage and reason); `run_batch` goes on with the next.
Every VRT path is checked (core.files.paths.check_outputs) against every input — all photos
and the files GDAL reads for them, the fiducial CSVs, the table, the camera — and against
the other VRTs and the reports before anything is written (`plan_outputs`); a row whose VRT
would collide fails with that reason. Nothing is skipped silently: cancelled rows are listed
as such.

Simplifications (explicit): the object frame is the table's projected CRS (the frame of the
given ω-φ-κ; the flat frame's cost is not measured here); heights are taken as given (the
table's datum is the RPC's: "consistent", or ellipsoidal heights recorded as native).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from .. import OrientationError
from ..errors import InputError
from ..files import paths
from ..frame.camera import FrameCamera, FramePhoto
from ..frame.interior import InteriorOrientation
from ..frame.refraction import AtmosphericRefraction
from ..frame.sensor import FrameSensor
from ..geodesy import ProjectedFrame, crs_from_user
from .batch_eo import digital_interior, exterior_from_angles
from .batch_table import PhotoRow, RowFailure
from .orientation import build_camera, fit_distortion

HEIGHTS = ("consistent", "ellipsoidal")


@dataclass
class BatchSettings:
    """What every photo of the batch shares.

    crs: the table's projected CRS (x, y of the centres); heights: "consistent" (the table's
    heights and the DEM's are in one vertical datum, which the RPC heights carry) or
    "ellipsoidal"; height_range_m: the terrain's lowest and highest height (m) the RPCs are
    fitted over; pixel_size_um: the digital camera's pixel (None: every row needs fiducials);
    output_folder: where the VRTs go (None: beside each photo)."""

    crs: str
    height_range_m: tuple[float, float]
    heights: str = "consistent"
    order: int = 3
    use_distortion: bool = True
    refraction: bool = True
    pixel_size_um: float | None = None
    output_folder: str | None = None
    overwrite: bool = False

    def check(self) -> None:
        if self.heights not in HEIGHTS:
            raise InputError(f"Unknown heights' datum {self.heights!r}: use consistent or ellipsoidal.")
        lo, hi = (float(v) for v in self.height_range_m)
        if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
            raise InputError(
                f"The terrain height range must be two numbers, lowest < highest (m); got {lo:g}, {hi:g}."
            )
        if self.order not in (1, 2, 3):
            raise InputError(f"The RPC order must be 1, 2 or 3; got {self.order!r}.")
        if self.output_folder and not os.path.isdir(self.output_folder):
            raise InputError(f"The output folder does not exist: {self.output_folder}")
        crs = crs_from_user(self.crs)
        if not crs.is_projected:
            raise InputError(
                f"The photo table's CRS must be projected (metres), not {crs.name}: the ω-φ-κ of an "
                "aerotriangulation are given in a projected frame."
            )


@dataclass
class PhotoResult:
    """A photo whose VRT was written and checked."""

    row: PhotoRow
    output: str
    check_grid_rms_px: float
    check_grid_max_px: float
    gdal_max_px: float
    gdal_points: int
    omega_phi_kappa_deg: tuple[float, float, float]
    meridian_convergence_deg: float
    width_px: int
    height_px: int
    warnings: list[str] = field(default_factory=list)


@dataclass
class BatchResult:
    """Every row of the table: the photos written and the rows that failed (with why)."""

    results: list[PhotoResult]
    failures: list[RowFailure]
    cancelled: bool = False

    @property
    def succeeded(self) -> int:
        return len(self.results)

    @property
    def failed(self) -> int:
        return sum(1 for f in self.failures if f.stage != "cancelled")


def camera_from_calibration(calibration) -> FrameCamera:
    """The `FrameCamera` of a `CameraCalibration` (core.project.document), its distortion
    table fitted as `solve_project` does."""
    holder = SimpleNamespace(camera=calibration)
    return build_camera(holder, fit_distortion(holder))


def output_path(row: PhotoRow, folder: str | None) -> str:
    """The row's VRT: <photo stem>.vrt in `folder`, or beside the photo."""
    stem = os.path.splitext(os.path.basename(row.path))[0]
    return os.path.join(os.path.abspath(folder) if folder else os.path.dirname(row.path), stem + ".vrt")


def plan_outputs(
    rows: Sequence[PhotoRow],
    settings: BatchSettings,
    inputs: Sequence[tuple[str, str | None]] = (),
    reports: Sequence[tuple[str, str | None]] = (),
) -> tuple[list[tuple[PhotoRow, str]], list[RowFailure]]:
    """(row, VRT path) of the rows whose VRT may be written, and the rows refused.

    Each VRT against every input (the rows' photos with the files GDAL reads for them, their
    fiducial CSVs, `inputs` such as the table and the camera), the reports and the VRTs
    already accepted, by file identity (core.files.paths). The reports are checked by the
    caller first."""
    ins = [(f"photo {r.photo}", r.path) for r in rows if os.path.exists(r.path)]
    raster_labels = [label for label, _ in ins]
    ins += [(f"fiducials of {r.photo}", r.fiducials) for r in rows if r.fiducials]
    ins += list(inputs)
    expanded = paths._expand(ins, raster_labels)  # every file of each photo, once
    accepted: list[tuple[PhotoRow, str]] = []
    refused: list[RowFailure] = []
    for r in rows:
        out = output_path(r, settings.output_folder)
        outs = list(reports) + [(f"VRT of {a.photo}", p) for a, p in accepted]
        try:
            paths.check_outputs(outs + [(f"VRT of {r.photo}", out)], expanded)
        except OrientationError as exc:
            refused.append(RowFailure(r.line, r.photo, "photo", str(exc), "paths"))
            continue
        accepted.append((r, out))
    return accepted, refused


def _interior(row: PhotoRow, camera: FrameCamera, width: int, height: int, settings) -> InteriorOrientation:
    if row.fiducials:
        from . import document as pj

        marks = [f for f in pj.read_fiducial_csv(row.fiducials) if f.enabled]
        known = [f for f in marks if f.id in camera.fiducials_mm]
        if len(known) < 3:
            raise InputError(
                f"the fiducial file {os.path.basename(row.fiducials)} has {len(known)} enabled marks "
                "the camera calibrates; 3 are needed for the affine interior orientation"
            )
        pixel = np.array([(f.col, f.row) for f in known])
        image_mm = np.array([camera.fiducials_mm[f.id] for f in known])
        return InteriorOrientation.fit(pixel, image_mm, model="affine", ids=[f.id for f in known])
    if settings.pixel_size_um is None:
        raise InputError(
            "no interior orientation: give the digital camera's pixel size, or a fiducials file for "
            "this film scan (column fiducials)"
        )
    return digital_interior(width, height, settings.pixel_size_um)


def photo_model(row: PhotoRow, camera: FrameCamera, settings: BatchSettings, width: int, height: int):
    """(FrameSensor, meridian convergence °) of the row: the rigorous model the RPC is fitted to."""
    interior = _interior(row, camera, width, height, settings)
    exterior, gamma = exterior_from_angles(row.x, row.y, row.z, row.angles_deg, row.convention, settings.crs)
    refraction = None
    if settings.refraction:
        terrain = 0.5 * (settings.height_range_m[0] + settings.height_range_m[1])
        refraction = AtmosphericRefraction.standard(row.z, terrain)
    photo = FramePhoto(
        camera,
        interior,
        exterior,
        width,
        height,
        use_distortion=settings.use_distortion,
        refraction=refraction,
    )
    return FrameSensor(photo, ProjectedFrame(crs_from_user(settings.crs))), gamma


def _height_mode(settings: BatchSettings):
    from ..rpc.io import HeightMode

    if settings.heights == "ellipsoidal":
        return HeightMode("ellipsoidal", vertical_datum="ellipsoidal (photo table heights)", native=True)
    return HeightMode("consistent")


def process_row(row: PhotoRow, out: str, camera: FrameCamera, settings: BatchSettings) -> PhotoResult:
    """Fit, write and check one photo's RPC VRT; OrientationError (with the stage in
    `exc.stage`) when it cannot be done. A VRT this call created is removed on failure."""
    from ..files.raster import raster_size
    from ..rpc import io as rpc_io
    from ..rpc.fit import fit_rpc_terrain_independent

    stage = "orientation"
    written = None
    try:
        if not os.path.isfile(row.path):
            raise InputError(f"the photo file does not exist: {row.path}")
        width, height = raster_size(row.path)
        sensor, gamma = photo_model(row, camera, settings, width, height)
        stage = "rpc"
        fit = fit_rpc_terrain_independent(sensor, tuple(settings.height_range_m), order=settings.order)
        new = not os.path.lexists(out)
        path = rpc_io.write_vrt(
            row.path, fit.rpc, out_path=out, height_mode=_height_mode(settings), overwrite=settings.overwrite
        )
        written = path if new else None
        check = rpc_io.verify_with_gdal(
            path, sensor, tuple(settings.height_range_m), n_points=400, inverse=False
        )
    except OrientationError as exc:
        if written:
            try:
                os.remove(written)
            except OSError:
                pass
        exc.stage = stage
        raise
    eo = sensor.photo.exterior
    return PhotoResult(
        row=row,
        output=path,
        check_grid_rms_px=float(fit.rms_px),
        check_grid_max_px=float(fit.max_px),
        gdal_max_px=float(check["max_px"]),
        gdal_points=int(check["n"]),
        omega_phi_kappa_deg=eo.angles_deg(),
        meridian_convergence_deg=float(gamma),
        width_px=width,
        height_px=height,
        warnings=[str(w) for w in fit.warnings],
    )


def _field_of(exc: Exception, stage: str) -> str | None:
    """The CSV column a per-photo error is about, when the message says so."""
    text = str(exc)
    if "photo file" in text or "GDAL cannot open" in text:
        return "photo"
    if "fiducial" in text:
        return "fiducials"
    if "camera is not above the terrain" in text or "flying height" in text.lower():
        return "z"
    return None


def run_batch(
    rows: Sequence[PhotoRow],
    camera: FrameCamera,
    settings: BatchSettings,
    failures: Sequence[RowFailure] = (),
    inputs: Sequence[tuple[str, str | None]] = (),
    reports: Sequence[tuple[str, str | None]] = (),
    progress: Callable[[int, int, str], bool] | None = None,
) -> BatchResult:
    """Every row: its VRT, or its failure. progress(done, total, photo) → False cancels: the
    rows not yet run are listed as cancelled. `failures`: rows the table reader refused."""
    settings.check()
    accepted, refused = plan_outputs(rows, settings, inputs, reports)
    failed = list(failures) + refused
    results: list[PhotoResult] = []
    cancelled = False
    for i, (row, out) in enumerate(accepted):
        if cancelled or (progress is not None and progress(i, len(accepted), row.photo) is False):
            cancelled = True
            failed.append(
                RowFailure(row.line, row.photo, None, "not run: the batch was cancelled", "cancelled")
            )
            continue
        try:
            results.append(process_row(row, out, camera, settings))
        except OrientationError as exc:
            stage = getattr(exc, "stage", "orientation")
            failed.append(RowFailure(row.line, row.photo, _field_of(exc, stage), str(exc), stage))
    if progress is not None and not cancelled:
        progress(len(accepted), len(accepted), "")
    failed.sort(key=lambda f: f.line)
    return BatchResult(results, failed, cancelled)
