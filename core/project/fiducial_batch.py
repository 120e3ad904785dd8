"""Batch interior orientation: detect the fiducials of every scan of a folder and write each
scan's project file (``<scan>.rpcortho.json``) with its marks and IO residuals.

The user's data is never lost: a new project is created for a scan without one; an existing
project has only its fiducials replaced (camera, GCPs, settings kept; the previous file kept
as ``.bak`` by ``document.save``), and only when its marks came from an earlier detection —
marks placed by hand are left alone unless ``replace_manual`` is set. Flagged marks are not
written as fiducials: they go, with their suggested positions and reasons, into the
project's ``rpc_ortho_fiducials`` extension (``detection``), for the user to check.
"""

from __future__ import annotations

import csv
import fnmatch
import io
import math
import os
import time

from ..errors import InputError
from ..frame.fiducials import GdalScan, MarkSpec, detect_fiducials
from ..frame.interior import InteriorOrientation
from . import document as cp

SUMMARY_COLUMNS = (
    "scan",
    "status",
    "marks_found",
    "marks_total",
    "flagged",
    "rms_px",
    "rms_um",
    "pixel_size_um",
    "orientation",
    "ambiguous",
    "seconds",
    "project",
    "message",
)


def scans_in(folder: str, patterns: str = "*.tif;*.tiff") -> list[str]:
    """The scan files of `folder` matching `patterns` (";"-separated, case-insensitive), sorted."""
    if not os.path.isdir(folder):
        raise InputError(f"The folder of scans {folder} does not exist.")
    pats = [p.strip().lower() for p in patterns.split(";") if p.strip()]
    return sorted(
        os.path.join(folder, n)
        for n in os.listdir(folder)
        if any(fnmatch.fnmatch(n.lower(), p) for p in pats) and os.path.isfile(os.path.join(folder, n))
    )


def _detected_before(project: cp.Project) -> bool:
    """True when the project's fiducials are exactly those of its last automatic detection."""
    det = (project.extensions or {}).get(cp.FIDUCIAL_EXTENSION, {}).get("detection") or {}
    written = {m["id"]: (m["col"], m["row"]) for m in det.get("marks", []) if not m.get("flag")}
    have = {f.id: (f.col, f.row) for f in project.fiducials}
    return bool(have) and have == written


def _interior(detection, camera: cp.CameraCalibration, model: str):
    good = [m for m in detection.good if m.id in camera.fiducials_mm]
    minimum = 4 if model == "projective" else 3
    if len(good) < minimum:
        return None
    return InteriorOrientation.fit(
        [(m.col, m.row) for m in good],
        [camera.fiducials_mm[m.id] for m in good],
        model,
        ids=[m.id for m in good],
    )


def _extension(detection, io_, seconds: float) -> dict:
    out = {
        "marks": [m.to_dict() for m in detection.marks],
        "rotation_deg": detection.rotation_deg,
        "mirrored": detection.mirrored,
        "ambiguous": [list(o) for o in detection.ambiguous],
        "seconds": round(seconds, 3),
    }
    if io_ is not None:
        out["interior"] = {
            "model": io_.model,
            "rms_px": round(float(io_.rms_px), 4),
            "rms_um": round(float(io_.rms_um), 3),
            "pixel_size_um": round(float(io_.pixel_size_um), 4),
            "residuals": io_.residual_table(),
        }
    # JSON has no NaN: marks not found carry null
    for m in out["marks"]:
        for k in ("col", "row", "score", "std_px", "residual_px"):
            if isinstance(m[k], float) and not math.isfinite(m[k]):
                m[k] = None
    return out


def _project_for(scan_path: str, camera: cp.CameraCalibration, width: int, height: int, replace_manual: bool):
    """(project, project_path, action) — action "created" | "updated" | "replaced manual marks";
    (None, path, reason) when the project must be left alone."""
    path = cp.default_project_path(scan_path)
    if not os.path.exists(path):
        image = cp.ImageInfo(os.path.abspath(scan_path), width, height)
        return cp.Project(image=image, camera=camera, object_crs="EPSG:4326"), path, "created"
    project = cp.load(path)  # ProjectFileError for a damaged file: reported, never overwritten
    if set(project.camera.fiducials_mm) != set(camera.fiducials_mm):
        return None, path, "skipped: the project's camera has other fiducials than the batch camera"
    if project.fiducials and not _detected_before(project):
        if not replace_manual:
            return (
                None,
                path,
                (
                    f"skipped: the project holds {len(project.fiducials)} marks placed by hand "
                    "(set 'Replace manual marks' to overwrite them; a .bak copy is kept)"
                ),
            )
        return project, path, "replaced manual marks (previous file kept as .bak)"
    return project, path, "updated"


def process_scan(
    scan_path: str,
    camera: cp.CameraCalibration,
    mark,
    pixel_size_um: float | None = None,
    replace_manual: bool = False,
    orientation_hint=None,
    io_model: str = "affine",
) -> tuple[dict, object]:
    """Detect, fit the IO and write the project of one scan: (summary row, detection).
    `mark`: a MarkSpec for all marks, or a dict id → MarkSpec (``fiducial_marks_from_json``)."""
    t0 = time.perf_counter()
    row = {"scan": os.path.basename(scan_path), "marks_total": len(camera.fiducials_mm)}
    src = GdalScan(scan_path)
    try:
        width, height = src.width, src.height
        det = detect_fiducials(src, camera.fiducials_mm, mark, pixel_size_um, orientation_hint)
    finally:
        src.close()
    project, path, action = _project_for(scan_path, camera, width, height, replace_manual)
    model = project.interior_model if project is not None else io_model
    io_ = _interior(det, camera, model)
    seconds = time.perf_counter() - t0
    row.update(
        marks_found=len(det.good),
        flagged="; ".join(f"{m.id}: {m.flag}" for m in det.flagged),
        rms_px=round(float(io_.rms_px), 3) if io_ is not None else "",
        rms_um=round(float(io_.rms_um), 2) if io_ is not None else "",
        pixel_size_um=round(float(io_.pixel_size_um), 3) if io_ is not None else "",
        orientation=f"{det.rotation_deg}°{' mirrored' if det.mirrored else ''}",
        ambiguous="yes" if det.ambiguous else "no",
        project=os.path.basename(path),
        message=" ".join(det.notes),
    )
    if project is None:
        row.update(status=action, seconds=round(seconds, 2))
        return row, det
    project.fiducials = [cp.FiducialMeasurement(m.id, float(m.col), float(m.row)) for m in det.good]
    project.extensions = dict(project.extensions or {})
    ext = dict(project.extensions.get(cp.FIDUCIAL_EXTENSION, {}))
    if isinstance(mark, MarkSpec):
        ext["mark"] = mark.to_dict()
    else:  # several kinds: the most common one as the camera's mark, the others per id
        kinds = [m.to_dict() for m in mark.values()]
        ext["mark"] = max(kinds, key=kinds.count)
        ext["marks"] = {k: m.to_dict() for k, m in mark.items() if m.to_dict() != ext["mark"]}
    ext["detection"] = _extension(det, io_, seconds)
    project.extensions[cp.FIDUCIAL_EXTENSION] = ext
    cp.save(project, path)
    row.update(status=action, seconds=round(time.perf_counter() - t0, 2))
    return row, det


def summary_csv(rows: list[dict]) -> str:
    """The summary table as CSV text (``SUMMARY_COLUMNS``)."""
    out = io.StringIO()
    w = csv.DictWriter(out, SUMMARY_COLUMNS, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow(r)
    return out.getvalue()


def batch_interior_orientation(
    scans: list[str],
    camera: cp.CameraCalibration,
    mark,
    pixel_size_um: float | None = None,
    replace_manual: bool = False,
    progress=None,
) -> list[dict]:
    """`process_scan` for every scan; a scan that fails gets a row saying why (status
    "failed: …") and the others go on. The orientation of the last scan whose marks told it
    apart decides between equal orientations of a symmetric layout (a flight is scanned the
    same way). `progress(fraction, message)` returning False stops after the current scan."""
    from .. import OrientationError

    rows: list[dict] = []
    hint = None
    for i, path in enumerate(scans):
        if progress is not None and progress(i / max(len(scans), 1), os.path.basename(path)) is False:
            break
        t0 = time.perf_counter()
        try:
            row, det = process_scan(path, camera, mark, pixel_size_um, replace_manual, hint)
        except OrientationError as exc:
            rows.append(
                {
                    "scan": os.path.basename(path),
                    "status": f"failed: {exc}",
                    "marks_total": len(camera.fiducials_mm),
                    "marks_found": 0,
                    "seconds": round(time.perf_counter() - t0, 2),
                }
            )
            continue
        if not det.ambiguous:
            hint = (det.rotation_deg, det.mirrored)
        rows.append(row)
    return rows
