"""Orientation of a project: fiducials → interior orientation, calibration table → radial
distortion, GCPs → space resection, and the sensor model the RPC engine needs.

This is the glue the Processing provider and the docks call; the photogrammetry lives
in core/frame/interior.py, core/frame/camera.py, core/frame/resection.py and core/geodesy.py.

Steps of `solve_project` (method.md §2–4, §6):

1. interior orientation from the enabled fiducial measurements whose ids the camera
   calibrates (model from the project: affine, similarity or projective);
2. radial distortion fitted to the calibration table (sign and terms from the project);
   used in the resection and the sensor when `settings.use_distortion` is true;
3. ground control: enabled GCPs with a height, each converted from its own CRS (if it
   has one) to the project's object CRS (horizontal only); in ellipsoidal height mode
   with a geoid grid the heights are converted orthometric → ellipsoidal (h = H + N);
4. the object frame: `ProjectedFrame(object_crs)` (x, y projected, z the height) or, with
   `settings.frame = "enu"`, a `LocalEnuFrame` at the GCPs' centroid;
5. space resection (`core.frame.resection.resect_photo`); check points are excluded and
   reported separately.

Every failure raises a subclass of `core.OrientationError` whose message names the
problem and the fix. The exterior orientation is in the object frame; for the ENU
frame the projection centre is also given in the object CRS (`centre_crs`).
"""

from __future__ import annotations

import math
import os

import numpy as np

from .. import OrientationError
from ..errors import InputError
from ..frame.camera import FrameCamera, RadialDistortion
from ..frame.interior import InteriorOrientation
from ..frame.lens import BrownDistortion
from ..frame.resection import GroundControlPoint, orient_known, resect_photo
from ..geodesy import HeightConverter, LocalEnuFrame, ProjectedFrame, crs_from_user, transformer
from .document import Project
from .solution import OrientationSolution
from .solution_report import (  # noqa: F401  (named here as before)
    FRAME_LABELS,
    format_orientation_report,
    orientation_report,
    refraction_summary,
)

_MIN_FIDUCIALS = {"affine": 3, "similarity": 3, "projective": 4}
_MIN_GCPS = 3


# --------------------------------------------------------------------------- solve


def fit_interior(project: Project) -> tuple[InteriorOrientation, list[str]]:
    """Interior orientation from the project's enabled fiducials; returns it and the ids left out.
    A digital camera (pixel pitch or sensor size) has its exact one, no fiducials."""
    cam = project.camera
    if cam.pixel_size_um is not None or cam.sensor_size_mm is not None:
        from ..frame.digital import digital_interior

        photo = os.path.basename(project.image.path)
        w, h = project.image.width_px, project.image.height_px
        return digital_interior(w, h, cam.pixel_size_um, cam.sensor_size_mm, photo), []
    model = project.interior_model
    if model not in _MIN_FIDUCIALS:
        raise InputError(
            f"Unknown interior orientation model {model!r}; choose affine, similarity or projective."
        )
    calibrated = project.camera.fiducials_mm
    unknown = [f.id for f in project.fiducials if f.id not in calibrated]
    if unknown:
        raise InputError(
            f"Fiducial(s) {', '.join(unknown)} are measured but the camera calibration has no "
            f"coordinates for them (it has {', '.join(calibrated) or 'none'}). Enter their calibrated "
            "ξ, η (mm) or rename the measurements."
        )
    ids, pixel, image_mm = project.fiducial_pairs(enabled_only=True)
    disabled = [f.id for f in project.fiducials if not f.enabled]
    need = _MIN_FIDUCIALS[model]
    if len(ids) < need:
        enabled = f" ({', '.join(ids)})" if ids else ""
        raise InputError(
            f"{need} fiducials are needed for the {model} interior orientation, {len(ids)} "
            f"{'is' if len(ids) == 1 else 'are'} enabled{enabled}. Measure or enable more fiducial marks"
            + (f" (disabled: {', '.join(disabled)})." if disabled else ".")
        )
    interior = InteriorOrientation.fit(np.array(pixel), np.array(image_mm), model=model, ids=ids)
    return interior, disabled


def fit_distortion(project: Project) -> RadialDistortion | None:
    """The radial distortion polynomial fitted to the project's calibration table, or the camera's
    Brown–Conrady lens (None if neither)."""
    lens = project.camera.lens
    if lens is not None:
        return BrownDistortion(lens.k1, lens.k2, lens.k3, lens.p1, lens.p2, lens.convention, lens.sense)
    table = project.camera.distortion
    if table is None or not table.r_mm:
        return None
    return RadialDistortion.fit(
        table.r_mm, table.delta_r_um, sign=table.sign, with_k0=table.with_k0, with_r7=table.with_r7
    )


def build_camera(project: Project, distortion: RadialDistortion | BrownDistortion | None) -> FrameCamera:
    """The camera model; a digital camera's principal point in pixels converted to mm
    (core/frame/digital.py: origin at the array centre, η up), checked to lie inside the image."""
    cam = project.camera
    pp = tuple(cam.principal_point_mm)
    if cam.pixel_size_um is not None or cam.sensor_size_mm is not None:
        from ..frame import digital

        photo = os.path.basename(project.image.path)
        w, h = project.image.width_px, project.image.height_px
        pitch = digital.pixel_pitch_um(w, h, cam.pixel_size_um, cam.sensor_size_mm, photo)
        if cam.principal_point_px is not None:
            pp = digital.principal_point_mm_from_pixels(*cam.principal_point_px, w, h, pitch)
        digital.check_principal_point(pp, w, h, pitch, photo, cam.principal_point_px)
    return FrameCamera(
        focal_mm=cam.focal_mm,
        principal_point_mm=pp,
        symmetry_point_mm=None if cam.symmetry_point_mm is None else tuple(cam.symmetry_point_mm),
        fiducials_mm=dict(cam.fiducials_mm),
        distortion=distortion,
        name=cam.name,
    )


def control_points(
    project: Project, object_crs, minimum: int = _MIN_GCPS
) -> tuple[list[GroundControlPoint], list[str]]:
    """Enabled GCPs as resection inputs in the object CRS; also the ids skipped for a missing z.

    A GCP with its own `crs` is transformed horizontally into the object CRS (its z is
    kept). Raises InputError when the adjustment would have fewer than `minimum` points
    (0 with a known exterior orientation).
    """
    enabled = [g for g in project.gcps if g.enabled]
    no_z = [g.id for g in enabled if g.z is None]
    usable = [g for g in enabled if g.z is not None]
    out = []
    for g in usable:
        x, y = g.x, g.y
        if g.crs:
            src = crs_from_user(g.crs)
            if not src.equals(object_crs, ignore_axis_order=True):
                tx, ty = transformer(src, object_crs).transform(g.x, g.y, errcheck=False)
                if not (math.isfinite(tx) and math.isfinite(ty)):
                    raise InputError(
                        f"GCP {g.id} ({g.x}, {g.y}) cannot be transformed from {src.name} to "
                        f"{object_crs.name}; check its coordinates and CRS."
                    )
                x, y = float(tx), float(ty)
        out.append(GroundControlPoint(g.id, g.col, g.row, x, y, g.z, True, g.check, g.z_source))
    adjusted = [g.id for g in out if not g.check]
    if len(adjusted) < minimum:
        parts = [f"{len(adjusted)} {'is' if len(adjusted) == 1 else 'are'} enabled and not check points"]
        if adjusted:
            parts[0] += f" ({', '.join(adjusted)})"
        checks = [g.id for g in out if g.check]
        if checks:
            parts.append(f"check points: {', '.join(checks)}")
        if no_z:
            parts.append(f"without a height: {', '.join(no_z)}")
        disabled = [g.id for g in project.gcps if not g.enabled]
        if disabled:
            parts.append(f"disabled: {', '.join(disabled)}")
        raise InputError(
            f"{_MIN_GCPS} GCPs are needed for space resection, {'; '.join(parts)}. "
            "Measure more GCPs, enable them, or give the missing heights."
        )
    return out, no_z


def _to_ellipsoidal(gcps: list[GroundControlPoint], object_crs, grid: str) -> HeightConverter:
    geoid = HeightConverter(grid)
    x = np.array([g.x for g in gcps])
    y = np.array([g.y for g in gcps])
    lon, lat = transformer(object_crs, "EPSG:4326").transform(x, y, errcheck=False)
    n = geoid.geoid_undulation(lon, lat)
    bad = [g.id for g, v in zip(gcps, n) if not np.isfinite(v)]
    if bad:
        raise InputError(
            f"GCP(s) {', '.join(bad)} lie outside the geoid grid {grid!r}; choose a grid that covers "
            "the area or use consistent-datum height mode."
        )
    for g, v in zip(gcps, n):
        g.z = float(g.z + v)
    return geoid


def _heights(project: Project, gcps, object_crs) -> tuple[str, HeightConverter | None]:
    """The solution's height system and the geoid applied to the GCPs (ellipsoidal mode with a grid)."""
    settings = project.settings
    if settings.height_mode == "ellipsoidal":
        if settings.geoid_grid:
            if gcps:
                return "ellipsoidal", _to_ellipsoidal(gcps, object_crs, settings.geoid_grid)
            return "ellipsoidal", HeightConverter(settings.geoid_grid)
        return "ellipsoidal", None
    if settings.height_mode != "consistent":
        raise InputError(f"Unknown height mode {settings.height_mode!r}; use 'consistent' or 'ellipsoidal'.")
    return "as given", None


def _object_frame(project: Project, gcps, object_crs, geoid):
    """The solution's frame: projected, or local ENU at the GCPs' centroid (at the known projection
    centre's nadir, on the terrain height, when there are no GCPs)."""
    settings = project.settings
    if settings.frame == "enu":
        if gcps:
            return LocalEnuFrame.centred_on(
                [g.x for g in gcps], [g.y for g in gcps], [g.z for g in gcps], object_crs
            )
        from .known_orientation import centre_in_object_crs, terrain_height_m

        x, y, _ = centre_in_object_crs(project, object_crs, geoid)
        return LocalEnuFrame.centred_on([x], [y], [terrain_height_m(project, gcps)[0]], object_crs)
    if settings.frame == "projected":
        return ProjectedFrame(object_crs)
    raise InputError(f"Unknown ground frame {settings.frame!r}; use 'projected' or 'enu'.")


def _orient(project: Project, camera, interior, gcps, frame, object_crs, known, use_distortion):
    """resect_photo (from the known orientation when there is one), or with fewer than 3 adjusted
    GCPs and a known orientation, that orientation itself (every GCP a check point)."""
    settings = project.settings
    kw = dict(
        frame=frame,
        crs=object_crs,
        width=project.image.width_px,
        height=project.image.height_px,
        use_distortion=use_distortion,
        refraction=bool(settings.refraction),
    )
    if known is not None and sum(1 for g in gcps if not g.check) < _MIN_GCPS:
        from .known_orientation import terrain_height_m

        checks = [GroundControlPoint(g.id, g.col, g.row, g.x, g.y, g.z, True, True, g.z_source) for g in gcps]
        terrain, _ = terrain_height_m(project, gcps)
        return orient_known(camera, interior, known, checks, terrain_height_m=terrain, **kw)
    return resect_photo(
        camera,
        interior,
        gcps,
        initial=known,
        blunder_threshold=settings.blunder_threshold,
        max_iterations=settings.max_iterations,
        **kw,
    )


def solve_project(project: Project) -> OrientationSolution:
    """Interior orientation, distortion and space resection of the project's photo.

    With a known exterior orientation (`project.exterior`) the resection starts from it and the
    solution compares the two (`known_comparison`); with fewer than 3 GCPs the known orientation
    is the solution (the GCPs are reported as check points)."""
    settings = project.settings
    interior, disabled_fiducials = fit_interior(project)
    distortion = fit_distortion(project)
    camera = build_camera(project, distortion)
    object_crs = crs_from_user(project.object_crs)

    has_known = project.exterior is not None
    gcps, no_z = control_points(project, object_crs, minimum=0 if has_known else _MIN_GCPS)
    warnings = []
    if no_z:
        warnings.append(f"GCP(s) {', '.join(no_z)} have no height and were left out; take it from a DEM.")
    heights, geoid = _heights(project, gcps, object_crs)
    frame = _object_frame(project, gcps, object_crs, geoid)
    known = None
    if has_known:
        from .known_orientation import exterior_in_frame

        known = exterior_in_frame(project, frame, object_crs, geoid)

    use_distortion = bool(settings.use_distortion and distortion is not None)
    resection = _orient(project, camera, interior, gcps, frame, object_crs, known, use_distortion)
    warnings += _solution_warnings(project, interior, resection)
    solution = OrientationSolution(
        project=project,
        interior=interior,
        camera=camera,
        distortion=distortion,
        resection=resection,
        photo=resection.photo,
        frame=frame,
        object_crs=object_crs,
        gcps=gcps,
        heights=heights,
        geoid=geoid,
        unused_fiducials=disabled_fiducials,
        skipped_gcps=no_z,
        warnings=warnings,
        known_exterior=known,
    )
    if known is not None and resection.initial_method != "known":
        from .known_orientation import comparison

        solution.known_comparison = comparison(known, resection.exterior)
    if isinstance(frame, ProjectedFrame) and resection.initial_method != "known":
        _flat_frame_check(solution)
    return solution


def _solution_warnings(project: Project, interior, resection) -> list[str]:
    warnings = []
    if interior.mirrored:
        warnings.append(
            "The scan is mirrored (the interior orientation's determinant is negative): "
            "it was scanned through the film base or flipped. The orientation accounts for it."
        )
    if resection.blunders:
        warnings.append(
            f"GCP(s) {', '.join(resection.blunders)} look like blunders (standardized residual above "
            f"{project.settings.blunder_threshold:g}); check their ids and positions, or disable them."
        )
    if np.isfinite(interior.rms_px) and interior.rms_px > 1.0:
        warnings.append(
            f"The fiducial residuals are large (RMS {interior.rms_px:.2f} px): check that each mark "
            "has the right id (scan rotation) and is measured at its centre."
        )
    return warnings


def _flat_frame_check(solution: OrientationSolution) -> None:
    """solution.frame_cost, and frame_warning (also in warnings) above FLAT_FRAME_WARN_GSD."""
    warnings = solution.warnings
    try:
        cost = solution.frame_cost = flat_frame_cost(solution)
    except OrientationError as exc:  # the rigorous comparison failed; the flat solution stands
        cost = None
        warnings.append(f"The flat projected frame's cost for this photo could not be computed: {exc}")
    if cost is not None and cost["max_gsd"] > FLAT_FRAME_WARN_GSD:
        solution.frame_warning = (
            f"The flat projected frame (the published method) misplaces this photo by up to "
            f"{cost['max_m']:.2f} m = {cost['max_gsd']:.2f} GSD over its footprint (Earth curvature "
            "and the map projection's scale, against the rigorous ENU frame with the same GCPs). "
            'Choose the rigorous frame (settings.frame "enu") unless you need the published method.'
        )
        warnings.append(solution.frame_warning)


FLAT_FRAME_WARN_GSD = 0.2


def flat_frame_cost(solution: OrientationSolution, grid: int = 13) -> dict:
    """The geometric cost of the flat projected frame for this photo (method.md §4).

    The same GCPs are resected in the rigorous frame (local ENU at their centroid, same
    distortion and refraction settings). On a `grid` × `grid` lattice of pixels over the
    whole image (edges included) both models intersect each pixel's ray with a height;
    the horizontal distance between the two ground points (geodesic, m) is the
    displacement the flat frame causes in the orthophoto there. Heights: the terrain of
    the project's DEM (settings.dem) where it covers the footprint ("dem"), else the
    lowest, mean and highest terrain height ("height range": settings.height_range_m,
    else the GCP heights, ± settings.height_margin_m). Returns max_m, max_gsd (÷ the
    photo's GSD), rms_m, range_max_m (the height range's maximum, always computed), the
    heights used and the number of points.
    """
    import pyproj

    from ..frame.sensor import FrameSensor

    settings = solution.project.settings
    z = np.array([g.z for g in solution.gcps], float)
    lo, hi = (float(v) for v in (settings.height_range_m or (z.min(), z.max())))
    lo, hi = lo - settings.height_margin_m, hi + settings.height_margin_m
    enu = LocalEnuFrame.centred_on(
        [g.x for g in solution.gcps], [g.y for g in solution.gcps], z, solution.object_crs
    )
    rigorous = resect_photo(
        solution.camera,
        solution.interior,
        solution.gcps,
        frame=enu,
        crs=solution.object_crs,
        width=solution.photo.width,
        height=solution.photo.height,
        use_distortion=solution.photo.use_distortion,
        blunder_threshold=settings.blunder_threshold,
        max_iterations=settings.max_iterations,
        refraction=solution.photo.refraction is not None,
    )
    flat = FrameSensor(solution.photo, solution.frame)
    rig = FrameSensor(rigorous.photo, enu)
    geod = pyproj.Geod(ellps="WGS84")
    t = np.linspace(0.0, 1.0, grid)
    cols, rows = (a.ravel() for a in np.meshgrid(t * solution.photo.width, t * solution.photo.height))

    def displacement(h):
        lon_f, lat_f = flat.pixel_to_ground(cols, rows, h)
        lon_r, lat_r = rig.pixel_to_ground(cols, rows, h)
        return np.asarray(geod.inv(lon_f, lat_f, lon_r, lat_r)[2], float)

    by_range = np.concatenate([displacement(np.full(cols.shape, v)) for v in (lo, 0.5 * (lo + hi), hi)])
    if not np.any(np.isfinite(by_range)):
        raise InputError("The photo's footprint cannot be intersected at the GCP heights; check the GCPs.")
    dist, heights = by_range, "height range"
    terrain = _terrain_heights(settings.dem, flat, cols, rows, 0.5 * (lo + hi))
    if terrain is not None:
        dist, heights = displacement(terrain), "dem"
    ok = np.isfinite(dist)
    gsd = solution.gsd_m
    max_m = float(np.max(dist[ok]))
    return {
        "max_m": max_m,
        "max_gsd": max_m / gsd,
        "rms_m": float(np.sqrt(np.mean(dist[ok] ** 2))),
        "range_max_m": float(np.nanmax(by_range)),
        "gsd_m": gsd,
        "heights": heights,
        "height_min_m": lo,
        "height_max_m": hi,
        "points": int(np.sum(ok)),
        "warn_above_gsd": FLAT_FRAME_WARN_GSD,
    }


def _terrain_heights(dem_path, sensor, cols, rows, start_m: float) -> np.ndarray | None:
    """Heights (m) where the pixels' rays meet the DEM (bilinear between cell centres, 8 fixed-point
    steps from `start_m`); None without a readable DEM covering every pixel's ground point."""
    if not dem_path:
        return None
    from osgeo import gdal

    try:
        ds = gdal.OpenEx(str(dem_path), gdal.OF_RASTER)
    except RuntimeError:  # a missing or unreadable DEM (with GDAL exceptions on): no terrain
        ds = None
    if ds is None or ds.GetSpatialRef() is None:
        return None
    gt = ds.GetGeoTransform()
    if gt[2] != 0.0 or gt[4] != 0.0:
        return None
    band = ds.GetRasterBand(1)
    nodata = band.GetNoDataValue()
    to_dem = transformer("EPSG:4326", ds.GetSpatialRef().ExportToWkt())
    h = np.full(cols.shape, float(start_m))
    window = None
    for _ in range(8):
        lon, lat = sensor.pixel_to_ground(cols, rows, h)
        x, y = to_dem.transform(lon, lat, errcheck=False)
        u = (np.asarray(x) - gt[0]) / gt[1] - 0.5
        v = (np.asarray(y) - gt[3]) / gt[5] - 0.5
        if not (np.all(np.isfinite(u)) and np.all(np.isfinite(v))):
            return None
        i0, j0 = int(np.floor(u.min())) - 2, int(np.floor(v.min())) - 2
        i1, j1 = int(np.ceil(u.max())) + 3, int(np.ceil(v.max())) + 3
        if i0 < 0 or j0 < 0 or i1 > ds.RasterXSize or j1 > ds.RasterYSize:
            return None
        if window is None or not (
            window[0] <= i0 and window[1] <= j0 and i1 <= window[2] and j1 <= window[3]
        ):
            pad = 16
            wi0, wj0 = max(0, i0 - pad), max(0, j0 - pad)
            wi1, wj1 = min(ds.RasterXSize, i1 + pad), min(ds.RasterYSize, j1 + pad)
            data = band.ReadAsArray(wi0, wj0, wi1 - wi0, wj1 - wj0)
            if data is None:
                return None
            data = data.astype(float)
            if nodata is not None:
                data[data == nodata] = np.nan
            window = (wi0, wj0, wi1, wj1)
        iu, jv = np.floor(u).astype(int), np.floor(v).astype(int)
        fu, fv = u - iu, v - jv
        a, b = iu - window[0], jv - window[1]
        new = (data[b, a] * (1 - fu) + data[b, a + 1] * fu) * (1 - fv) + (
            data[b + 1, a] * (1 - fu) + data[b + 1, a + 1] * fu
        ) * fv
        if not np.all(np.isfinite(new)):
            return None
        done = np.max(np.abs(new - h)) < 0.01
        h = new
        if done:
            break
    return h
