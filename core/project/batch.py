"""Many photos at once: a table of photos with known exterior orientations + one camera →
an RPC VRT per photo, each checked through GDAL, and the status of every row.

Each row becomes an orientation project of its own (`row_project`: the photo, the camera, the
row's fiducials if it gives a CSV, no GCPs, the row's `KnownExterior`) solved by
`solve_project` — the path of a single photo with a known orientation (core/frame/attitude.py
for the angle conventions, core/frame/digital.py for a digital camera's interior orientation,
the project's frame and refraction). Then the terrain-independent RPC fit (core.rpc.fit) over
the terrain height range, the VRT (core.rpc.io.write_vrt: temp file + rename) and GDAL's own
RPC transformer against the rigorous model (`verify_with_gdal`, 400 points on 10 heights).

A row fails alone (`RowFailure` with its stage and reason); `run_batch` goes on with the next.
Every VRT path is checked (core.files.paths.check_outputs) against every input — all photos
and the files GDAL reads for them, the fiducial CSVs, the table, the camera — and against
the other VRTs and the reports before anything is written (`plan_outputs`); a row whose VRT
would collide fails with that reason. Nothing is skipped silently: cancelled rows are listed
as such.

Heights are taken as given: the table's datum is the RPC's ("consistent", or ellipsoidal
heights recorded as native, nothing converted).
"""

from __future__ import annotations

import copy
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from .. import OrientationError
from ..errors import InputError
from ..files import paths
from ..geodesy import crs_from_user
from .batch_table import PhotoRow, RowFailure

HEIGHTS = ("consistent", "ellipsoidal")


@dataclass
class BatchSettings:
    """What every photo of the batch shares.

    crs: the table's projected CRS (x, y of the centres); heights: "consistent" (the table's
    heights and the DEM's are in one vertical datum, which the RPC heights carry) or
    "ellipsoidal"; height_range_m: the terrain's lowest and highest height (m) the RPCs are
    fitted over, or None with a `dem`: each photo's range is the DEM's over its footprint
    (core/project/batch_dem.py); pixel_size_um: the digital camera's pixel (None: every row needs fiducials);
    output_folder: where the VRTs go (None: beside each photo); frame: the solution's ground
    frame, "enu" (rigorous, local ENU at the photo's nadir) or "projected" (the table's grid as a
    flat frame, the published method)."""

    crs: str
    height_range_m: tuple[float, float] | None = None
    heights: str = "consistent"
    order: int = 3
    use_distortion: bool = True
    refraction: bool = True
    pixel_size_um: float | None = None
    output_folder: str | None = None
    overwrite: bool = False
    frame: str = "enu"
    dem: str | None = None

    def check(self) -> None:
        if self.heights not in HEIGHTS:
            raise InputError(f"Unknown heights' datum {self.heights!r}: use consistent or ellipsoidal.")
        if self.dem and not os.path.exists(self.dem):
            raise InputError(f"The DEM does not exist: {self.dem}")
        if self.height_range_m is None:
            if not self.dem:
                raise InputError(
                    "Give the terrain's lowest and highest height (m), or a DEM to take them from."
                )
            return self._check_rest()
        lo, hi = (float(v) for v in self.height_range_m)
        if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
            raise InputError(
                f"The terrain height range must be two numbers, lowest < highest (m); got {lo:g}, {hi:g}."
            )
        self._check_rest()

    def _check_rest(self) -> None:
        if self.frame not in ("enu", "projected"):
            raise InputError(f"Unknown ground frame {self.frame!r}: use enu or projected.")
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
    frame: str  # the solution's frame label
    height_range_m: tuple[float, float]  # the terrain range the RPC was fitted over
    height_source: str  # "given" | "DEM over the footprint"
    seconds: float  # wall time of the photo (orientation, fit, VRT, GDAL check)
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
    if settings.dem:
        ins.append(("DEM", settings.dem))
        raster_labels.append("DEM")
    expanded = paths.input_files(ins, raster_labels)  # every file of each photo (and the DEM), once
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


def row_project(row: PhotoRow, camera, settings: BatchSettings, width: int, height: int):
    """The orientation project of one row: the photo, a copy of the camera (`CameraCalibration`;
    the pixel size of `settings` for a digital camera, the row's fiducial CSV for a film scan),
    no GCPs, the row's known exterior orientation in the table's CRS."""
    from . import document as pj
    from .frame_records import KnownExterior

    cam = copy.deepcopy(camera)
    fiducials = []
    if row.fiducials:
        fiducials = pj.read_fiducial_csv(row.fiducials)
        cam.pixel_size_um = cam.sensor_size_mm = cam.principal_point_px = None  # a film scan
    elif settings.pixel_size_um is not None:
        cam.pixel_size_um, cam.sensor_size_mm = float(settings.pixel_size_um), None
    elif cam.pixel_size_um is None and cam.sensor_size_mm is None:
        raise InputError(
            "no interior orientation: give the digital camera's pixel size (or pixel_size_um / "
            "sensor_size_mm in the camera file), or a fiducials file for this film scan (column fiducials)"
        )
    return pj.Project(
        image=pj.ImageInfo(row.path, width, height),
        camera=cam,
        object_crs=settings.crs,
        fiducials=fiducials,
        settings=pj.Settings(
            frame=settings.frame,
            height_mode=settings.heights,
            use_distortion=settings.use_distortion,
            rpc_order=settings.order,
            height_range_m=tuple(float(v) for v in settings.height_range_m),
            refraction=settings.refraction,
        ),
        exterior=KnownExterior(
            row.x, row.y, row.z, tuple(row.angles_deg), row.convention, source=f"photo table line {row.line}"
        ),
    )


def photo_model(row: PhotoRow, camera, settings: BatchSettings, width: int, height: int):
    """(FrameSensor, OrientationSolution) of the row: the rigorous model the RPC is fitted to."""
    from .orientation import solve_project

    solution = solve_project(row_project(row, camera, settings, width, height))
    return solution.sensor(), solution


def _height_mode(settings: BatchSettings):
    from ..rpc.io import HeightMode

    if settings.heights == "ellipsoidal":
        return HeightMode("ellipsoidal", vertical_datum="ellipsoidal (photo table heights)", native=True)
    return HeightMode("consistent")


def _row_heights(row: PhotoRow, camera, settings: BatchSettings, width: int, height: int):
    """(settings with this photo's terrain range, where it came from, notes): the range given, or
    the DEM's over the photo's footprint at the DEM's mean height (InputError if none there)."""
    if settings.height_range_m is not None:
        return settings, "given", []
    from .batch_dem import dem_mean_height, footprint_height_range

    mean = dem_mean_height(settings.dem)
    first = replace(settings, height_range_m=(mean - 1.0, mean + 1.0))
    sensor, _ = photo_model(row, camera, first, width, height)
    got = footprint_height_range(settings.dem, sensor, mean)
    if got is None:
        raise InputError(
            f"the DEM {os.path.basename(settings.dem)} has no height over this photo's footprint: give a "
            "DEM that covers it, or the terrain heights"
        )
    lo, hi, whole = got
    if hi - lo < 1.0:  # flat terrain: a range of at least 1 m for the fit
        lo, hi = 0.5 * (lo + hi) - 0.5, 0.5 * (lo + hi) + 0.5
    notes = (
        []
        if whole
        else [f"The DEM covers only part of this photo's footprint; its heights there: {lo:.1f}–{hi:.1f} m."]
    )
    return replace(settings, height_range_m=(lo, hi)), "DEM over the footprint", notes


def process_row(row: PhotoRow, out: str, camera, settings: BatchSettings) -> PhotoResult:
    """Fit, write and check one photo's RPC VRT; OrientationError (with the stage in
    `exc.stage`) when it cannot be done. A VRT this call created is removed on failure."""
    from ..files.raster import raster_size
    from ..rpc import io as rpc_io
    from ..rpc.fit import fit_rpc_terrain_independent

    stage = "orientation"
    written = None
    start = time.perf_counter()
    try:
        if not os.path.isfile(row.path):
            raise InputError(f"the photo file does not exist: {row.path}")
        width, height = raster_size(row.path)
        settings, source, notes = _row_heights(row, camera, settings, width, height)
        sensor, solution = photo_model(row, camera, settings, width, height)
        stage = "rpc"
        hr = tuple(settings.height_range_m)
        fit = fit_rpc_terrain_independent(sensor, hr, order=settings.order, orientation=solution.resection)
        new = not os.path.lexists(out)
        path = rpc_io.write_vrt(
            row.path, fit.rpc, out_path=out, height_mode=_height_mode(settings), overwrite=settings.overwrite
        )
        written = path if new else None
        check = rpc_io.verify_with_gdal(path, sensor, hr, n_points=400, inverse=False)
    except OrientationError as exc:
        if written:
            try:
                os.remove(written)
            except OSError:
                pass
        exc.stage = stage
        raise
    return PhotoResult(
        row=row,
        output=path,
        check_grid_rms_px=float(fit.rms_px),
        check_grid_max_px=float(fit.max_px),
        gdal_max_px=float(check["max_px"]),
        gdal_points=int(check["n"]),
        frame=type(solution.frame).__name__,
        height_range_m=hr,
        height_source=source,
        seconds=time.perf_counter() - start,
        width_px=width,
        height_px=height,
        warnings=list(dict.fromkeys(notes + [str(w) for w in fit.warnings] + list(solution.warnings))),
    )


def _field_of(exc: Exception, stage: str) -> str | None:
    """The CSV column a per-photo error is about, when the message says so."""
    text = str(exc)
    if "photo file" in text or "GDAL cannot open" in text:
        return "photo"
    if "fiducial" in text:
        return "fiducials"
    if "camera above the terrain" in text or "flying height" in text.lower():
        return "z"
    return None


def run_batch(
    rows: Sequence[PhotoRow],
    camera,
    settings: BatchSettings,
    failures: Sequence[RowFailure] = (),
    inputs: Sequence[tuple[str, str | None]] = (),
    reports: Sequence[tuple[str, str | None]] = (),
    progress: Callable[[int, int, str], bool] | None = None,
) -> BatchResult:
    """Every row: its VRT, or its failure. camera: the `CameraCalibration` of every photo.
    progress(done, total, photo) → False cancels: the rows not yet run are listed as cancelled.
    `failures`: rows the table reader refused."""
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
        except OSError as exc:  # the photo's files (read, write): this row, not the batch
            reason = f"{exc.strerror or exc}" + (f": {exc.filename}" if exc.filename else "")
            failed.append(RowFailure(row.line, row.photo, None, reason, "rpc"))
    if progress is not None and not cancelled:
        progress(len(accepted), len(accepted), "")
    failed.sort(key=lambda f: f.line)
    return BatchResult(results, failed, cancelled)
