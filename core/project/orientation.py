"""Orientation of a project: fiducials → interior orientation, calibration table → radial
distortion, GCPs → space resection, and the sensor model the RPC engine needs.

This is the glue the Processing provider and the docks call; the photogrammetry lives
in core/interior.py, core/camera.py, core/resection.py and core/geodesy.py.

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
5. space resection (`core.resection.resect_photo`); check points are excluded and
   reported separately.

Every failure raises a subclass of `core.OrientationError` whose message names the
problem and the fix. The exterior orientation is in the object frame; for the ENU
frame the projection centre is also given in the object CRS (`centre_crs`).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import OrientationError
from ..errors import InputError
from ..frame.camera import FrameCamera, FramePhoto, RadialDistortion
from ..frame.exterior import ExteriorOrientation
from ..frame.interior import InteriorOrientation
from ..frame.lens import BrownDistortion
from ..frame.resection import GroundControlPoint, ResectionResult, orient_known, resect_photo
from ..geodesy import HeightConverter, LocalEnuFrame, ProjectedFrame, crs_from_user, transformer
from .document import Project

_MIN_FIDUCIALS = {"affine": 3, "similarity": 3, "projective": 4}
_MIN_GCPS = 3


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
        """The rigorous `FrameSensor` (core/framesensor.py) of the oriented photo for the RPC engine:
        ground (lon°, lat°, h m in this solution's height system) ↔ GDAL pixel."""
        from ..frame.sensor import FrameSensor

        return FrameSensor(self.photo, self.frame, **kwargs)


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
        digital.check_principal_point(pp, w, h, pitch, photo)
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


# --------------------------------------------------------------------------- report


def _f(v) -> float | None:
    """JSON-safe float: NaN/inf → None."""
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


_K_UNITS = {
    "k0": "k0_um",
    "k1": "k1_um_per_mm",
    "k2": "k2_um_per_mm3",
    "k3": "k3_um_per_mm5",
    "k4": "k4_um_per_mm7",
}


def _residual_dict(r) -> dict:
    return {
        "id": r.id,
        "dxi_um": _f(r.dxi_um),
        "deta_um": _f(r.deta_um),
        "dcol_px": _f(r.dcol_px),
        "drow_px": _f(r.drow_px),
        "dx_m": _f(r.dx_m),
        "dy_m": _f(r.dy_m),
        "length_um": _f(r.length_um),
        "length_px": _f(r.length_px),
        "length_m": _f(r.length_m),
        "standardized": _f(r.standardized),
        "blunder": bool(r.blunder),
    }


def _centre_keys(object_crs) -> tuple[str, str, str]:
    if object_crs.is_geographic:
        return "lon_deg", "lat_deg", "h_m"
    return "x_m", "y_m", "z_m"


def orientation_report(solution: OrientationSolution) -> dict:
    """The orientation as plain JSON types; every number's unit is in its key name.

    Residuals are computed − measured. Angles are ω-φ-κ (method.md §4, R = Rω·Rφ·Rκ, camera
    vector Rᵀ·(X − X0)) in the object frame; the rotation matrix is given too.
    """
    p = solution.project
    io = solution.interior
    res = solution.resection
    eo = res.exterior
    cam = solution.camera
    std = np.asarray(res.std, float)
    om, ph, ka = eo.angles_deg()

    params = io.parameters
    units = {"a0": "mm", "b0": "mm", "a1": "mm_per_px", "a2": "mm_per_px", "b1": "mm_per_px"}
    units.update(b2="mm_per_px", c1="per_px", c2="per_px")
    interior = {
        "model": "digital" if getattr(io, "digital", False) else io.model,
        "fiducial_count": len(io.ids or []),
        "disabled_fiducials": list(solution.unused_fiducials),
        "redundancy": int(io.redundancy),
        "rms_um": _f(io.rms_um),
        "rms_px": _f(io.rms_px),
        "sigma0_um": _f(io.sigma0_um),
        "pixel_size_um": _f(io.pixel_size_um),
        "pixel_size_x_um": _f(io.pixel_size_um_xy[0]),
        "pixel_size_y_um": _f(io.pixel_size_um_xy[1]),
        "determinant_mm2_per_px2": _f(io.determinant),
        "mirrored": bool(io.mirrored),
        "parameters": {f"{k}_{units[k]}": _f(v) for k, v in params.items()},
        "fiducials": [
            {
                "id": row["id"],
                "col_px": _f(row["col"]),
                "row_px": _f(row["row"]),
                "xi_mm": _f(row["xi_mm"]),
                "eta_mm": _f(row["eta_mm"]),
                "dxi_um": _f(row["dxi_um"]),
                "deta_um": _f(row["deta_um"]),
                "dcol_px": _f(row["dcol_px"]),
                "drow_px": _f(row["drow_px"]),
            }
            for row in io.residual_table()
        ],
    }

    distortion = None
    d = solution.distortion
    if isinstance(d, BrownDistortion):
        distortion = _lens_report(solution)
    elif d is not None:
        table = p.camera.distortion
        fitted = d.delta_r_um(np.asarray(table.r_mm, float))
        distortion = {
            "used": bool(solution.photo.use_distortion),
            "table_sign": int(table.sign),
            "coefficients": {_K_UNITS[k]: _f(v) for k, v in d.k.items()},
            "rms_um": _f(d.rms_um),
            "table": [
                {
                    "r_mm": _f(r),
                    "delta_r_um": _f(table.sign * dr),
                    "fitted_um": _f(fv),
                    "residual_um": _f(fv - table.sign * dr),
                }
                for r, dr, fv in zip(table.r_mm, table.delta_r_um, fitted)
            ],
        }

    camera = {
        "name": cam.name,
        "focal_mm": _f(cam.focal_mm),
        "ppa_xi_mm": _f(cam.principal_point_mm[0]),
        "ppa_eta_mm": _f(cam.principal_point_mm[1]),
        "pbs_xi_mm": _f(cam.symmetry_point_mm[0]),
        "pbs_eta_mm": _f(cam.symmetry_point_mm[1]),
        "distortion": distortion,
    }

    frame = {
        "kind": p.settings.frame,
        "label": FRAME_LABELS.get(p.settings.frame, p.settings.frame),
        "object_crs": solution.object_crs.name,
        "flat_frame_cost": None
        if solution.frame_cost is None
        else {k: (_f(v) if isinstance(v, float) else v) for k, v in solution.frame_cost.items()},
    }
    if isinstance(solution.frame, LocalEnuFrame):
        frame.update(
            origin_lon_deg=_f(solution.frame.lon0),
            origin_lat_deg=_f(solution.frame.lat0),
            origin_h_m=_f(solution.frame.h0),
        )
    kx, ky, kz = _centre_keys(solution.object_crs)
    c = solution.centre_crs
    glon, glat, gh = (float(np.ravel(v)[0]) for v in solution.frame.to_geodetic([eo.x0], [eo.y0], [eo.z0]))
    if isinstance(solution.frame, LocalEnuFrame):
        angles_frame = (
            "local ENU frame at the origin (x east, y north, z up; R = Rω·Rφ·Rκ, camera vector "
            "Rᵀ·(X − X0)); x0_m/y0_m/z0_m are ENU coordinates"
        )
    else:
        angles_frame = (
            f"projected frame of {solution.object_crs.name} (x east, y north along the grid, z the "
            "height; R = Rω·Rφ·Rκ, camera vector Rᵀ·(X − X0))"
        )
    exterior = {
        "frame": frame,
        "heights": solution.heights,
        "geoid_grid": solution.geoid.grid if solution.geoid is not None else None,
        "x0_m": _f(eo.x0),
        "y0_m": _f(eo.y0),
        "z0_m": _f(eo.z0),
        "omega_deg": _f(om),
        "phi_deg": _f(ph),
        "kappa_deg": _f(ka),
        "sigma_x0_m": _f(std[0]),
        "sigma_y0_m": _f(std[1]),
        "sigma_z0_m": _f(std[2]),
        "sigma_omega_deg": _f(math.degrees(std[3])),
        "sigma_phi_deg": _f(math.degrees(std[4])),
        "sigma_kappa_deg": _f(math.degrees(std[5])),
        "rotation_matrix": [[_f(v) for v in row] for row in eo.rotation],
        "centre_in_object_crs": {kx: _f(c[0]), ky: _f(c[1]), kz: _f(c[2])},
        # h: ellipsoidal in the ENU frame; in the projected frame the height as the GCPs give it
        "centre_geographic": {"lon_deg": _f(glon), "lat_deg": _f(glat), "h_m": _f(gh)},
        "angles_frame": angles_frame,
        "converged": bool(res.converged),
        "iterations": int(res.iterations),
        "initial_values": res.initial_method,
        "redundancy": int(res.redundancy),
        "sigma0_um": _f(res.sigma0_um),
        "image_scale_number": _f(res.scale),
        "rms_um": _f(res.rms_um),
        "rms_px": _f(res.rms_px),
        "rms_m": _f(res.rms_m),
        "check_rms_um": _f(res.check_rms_um),
        "check_rms_px": _f(res.check_rms_px),
        "check_rms_m": _f(res.check_rms_m),
        "gcp_count": len(res.residuals),
        "check_count": len(res.checks),
        "blunders": list(res.blunders),
        "skipped_gcps_without_height": list(solution.skipped_gcps),
        "known": _known_report(solution),
        "gcps": [_residual_dict(r) for r in res.residuals],
        "checks": [_residual_dict(r) for r in res.checks],
    }
    return {
        "format": "rpc_ortho.orientation_report",
        "version": 1,
        "image": {
            "path": p.image.path,
            "width_px": int(p.image.width_px),
            "height_px": int(p.image.height_px),
        },
        "interior": interior,
        "camera": camera,
        "exterior": exterior,
        "refraction": refraction_summary(solution),
        "warnings": list(solution.warnings),
    }


def _lens_report(solution: OrientationSolution) -> dict:
    """The Brown–Conrady lens in both conventions (units in the keys)."""
    d = solution.distortion
    c = solution.camera.focal_mm
    cv = d.to_convention("opencv", c)
    pg = d.to_convention("photogrammetric", c)
    units = {"k1": "per_mm2", "k2": "per_mm4", "k3": "per_mm6", "p1": "per_mm", "p2": "per_mm"}
    return {
        "used": bool(solution.photo.use_distortion),
        "model": "brown",
        "convention": d.convention,
        "sense": d.sense,
        "opencv": {k: _f(getattr(cv, k)) for k in ("k1", "k2", "k3", "p1", "p2")},
        "photogrammetric": {f"{k}_{u}": _f(getattr(pg, k)) for k, u in units.items()},
    }


def _known_report(solution: OrientationSolution) -> dict | None:
    """The project's known exterior orientation as given, in the frame, and resected − known."""
    known = solution.project.exterior
    if known is None:
        return None
    from ..frame.attitude import ANGLE_NAMES, angle_convention

    eo = solution.known_exterior
    om, ph, ka = eo.angles_deg()
    names = ANGLE_NAMES[angle_convention(known.convention)]
    return {
        "as_given": {
            "x": _f(known.x),
            "y": _f(known.y),
            "z_m": _f(known.z),
            "crs": known.crs or solution.object_crs.name,
            "convention": known.convention,
            **{n: _f(a) for n, a in zip(names, known.angles_deg)},
            "source": known.source,
        },
        "in_frame": {
            "x0_m": _f(eo.x0),
            "y0_m": _f(eo.y0),
            "z0_m": _f(eo.z0),
            "omega_deg": _f(om),
            "phi_deg": _f(ph),
            "kappa_deg": _f(ka),
        },
        "used_as": "orientation" if solution.resection.initial_method == "known" else "initial value",
        "resected_minus_known": None
        if solution.known_comparison is None
        else {k: _f(v) for k, v in solution.known_comparison.items()},
    }


FRAME_LABELS = {
    "enu": "rigorous: local east-north-up through ECEF",
    "projected": "published method: flat projected frame",
}


def refraction_summary(solution: OrientationSolution) -> dict | None:
    """The atmospheric refraction of this photo (applied or not): K, the heights it was computed
    from and its size at the image edge (the corner farthest from the principal point, as the
    radial displacement K·(r + r³/c²) of a vertical photo) in µm and scan pixels.
    None if the camera is not above the GCPs."""
    from ..frame.refraction import AtmosphericRefraction

    refr = solution.photo.refraction
    applied = refr is not None
    if refr is None:
        try:
            zs = [g.z for g in solution.gcps if not g.check]
            if zs:
                terrain = float(np.mean(zs))
            else:
                from .known_orientation import terrain_height_m

                terrain = terrain_height_m(solution.project, solution.gcps)[0]
            refr = AtmosphericRefraction.standard(float(solution.centre_crs[2]), terrain)
        except InputError:
            return None
    w, h = solution.photo.width, solution.photo.height
    xi, eta = solution.interior.pixel_to_image(np.array([0.0, w, 0.0, w]), np.array([0.0, 0.0, h, h]))
    pp = solution.camera.principal_point_mm
    r_mm = float(np.max(np.hypot(np.asarray(xi) - pp[0], np.asarray(eta) - pp[1])))
    edge_um = float(refr.radial_um(r_mm, solution.camera.focal_mm))
    return {
        "applied": applied,
        "model": "ICAO standard atmosphere (Bertram's K, ASPRS Manual of Photogrammetry)",
        "k_urad": _f(refr.k_urad),
        "flying_height_m": _f(refr.flying_height_m),
        "terrain_height_m": _f(refr.terrain_height_m),
        "edge_radius_mm": _f(r_mm),
        "edge_um": _f(edge_um),
        "edge_px": _f(edge_um / solution.interior.pixel_size_um),
    }


def _format_lens(d: dict) -> list[str]:
    cv, pg = d["opencv"], d["photogrammetric"]
    return [
        f"  Brown–Conrady lens ({'used' if d['used'] else 'NOT used'}; given as {d['convention']}, "
        f"{d['sense']} sense):",
        "    OpenCV (normalized, y down): " + ",  ".join(f"{k} {_n(v, '.6g')}" for k, v in cv.items()),
        "    photogrammetric (mm, y up): "
        + ",  ".join(f"{k.split('_')[0].upper()} {_n(v, '.6g')} mm^-{k[-1]}" for k, v in pg.items()),
    ]


def _format_known(k: dict) -> list[str]:
    g, f = k["as_given"], k["in_frame"]
    angles = ",  ".join(f"{n.split('_')[0]} {_n(v, '.5f')}°" for n, v in g.items() if n.endswith("_deg"))
    source = f", {g['source']}" if g["source"] else ""
    lines = [
        f"  known exterior orientation ({g['convention']}, {g['crs']}{source}; used as the {k['used_as']}):",
        f"    given: x {_n(g['x'], '.3f')}, y {_n(g['y'], '.3f')}, z {_n(g['z_m'], '.3f')} m,  {angles}",
        f"    in the frame: X0 {_n(f['x0_m'], '.3f')} m, Y0 {_n(f['y0_m'], '.3f')} m, "
        f"Z0 {_n(f['z0_m'], '.3f')} m, omega {_n(f['omega_deg'], '.5f')}°, phi {_n(f['phi_deg'], '.5f')}°, "
        f"kappa {_n(f['kappa_deg'], '.5f')}°",
    ]
    c = k["resected_minus_known"]
    if c:
        lines.append(
            f"    resected − known: dX0 {_n(c['dx0_m'], '.3f')} m, dY0 {_n(c['dy0_m'], '.3f')} m, "
            f"dZ0 {_n(c['dz0_m'], '.3f')} m (centre {_n(c['centre_distance_m'], '.3f')} m), "
            f"domega {_n(c['domega_deg'], '.5f')}°, dphi {_n(c['dphi_deg'], '.5f')}°, "
            f"dkappa {_n(c['dkappa_deg'], '.5f')}° (attitude {_n(c['rotation_angle_deg'], '.5f')}°)"
        )
    return lines


def _n(v, fmt: str) -> str:
    return "—" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, fmt)


def format_orientation_report(solution: OrientationSolution) -> str:
    """A plain-text report for users: tables with a unit on every number."""
    rep = orientation_report(solution)
    io, cam, eo = rep["interior"], rep["camera"], rep["exterior"]
    out = []
    w = out.append
    w(f"Orientation report — {rep['image']['path']}")
    w(f"Image: {rep['image']['width_px']} × {rep['image']['height_px']} px")
    w("")
    w(
        f"Interior orientation ({io['model']}, {io['fiducial_count']} fiducials, "
        f"redundancy {io['redundancy']})"
    )
    w(
        f"  RMS {_n(io['rms_um'], '.2f')} µm = {_n(io['rms_px'], '.3f')} px,  "
        f"σ0 {_n(io['sigma0_um'], '.2f')} µm"
    )
    w(
        f"  scan pixel size {_n(io['pixel_size_um'], '.4f')} µm "
        f"(x {_n(io['pixel_size_x_um'], '.4f')} µm, y {_n(io['pixel_size_y_um'], '.4f')} µm)"
        f"{',  MIRRORED scan' if io['mirrored'] else ''}"
    )
    if io["disabled_fiducials"]:
        w(f"  disabled fiducials: {', '.join(io['disabled_fiducials'])}")
    w(
        f"  {'mark':>6} {'col px':>11} {'row px':>11} {'ξ mm':>10} {'η mm':>10} {'vξ µm':>8} {'vη µm':>8} "
        f"{'vcol px':>8} {'vrow px':>8}"
    )
    for f in io["fiducials"]:
        w(
            f"  {f['id']:>6} {_n(f['col_px'], '11.2f')} {_n(f['row_px'], '11.2f')} {_n(f['xi_mm'], '10.3f')} "
            f"{_n(f['eta_mm'], '10.3f')} {_n(f['dxi_um'], '8.2f')} {_n(f['deta_um'], '8.2f')} "
            f"{_n(f['dcol_px'], '8.3f')} {_n(f['drow_px'], '8.3f')}"
        )
    w("")
    w(f"Camera {cam['name'] or '(unnamed)'}: focal length {_n(cam['focal_mm'], '.3f')} mm")
    w(
        f"  principal point (PPA) ξ {_n(cam['ppa_xi_mm'], '.4f')} mm, η {_n(cam['ppa_eta_mm'], '.4f')} mm;"
        f"  symmetry point (PBS) ξ {_n(cam['pbs_xi_mm'], '.4f')} mm, η {_n(cam['pbs_eta_mm'], '.4f')} mm"
    )
    d = cam["distortion"]
    if d is None:
        w("  radial distortion: none")
    elif d.get("model") == "brown":
        out.extend(_format_lens(d))
    else:
        unit = {"k0_um": "µm", "k1_um_per_mm": "µm/mm", "k2_um_per_mm3": "µm/mm³", "k3_um_per_mm5": "µm/mm⁵"}
        unit["k4_um_per_mm7"] = "µm/mm⁷"
        ks = ",  ".join(f"{k.split('_')[0]} {_n(v, '.6g')} {unit[k]}" for k, v in d["coefficients"].items())
        w(f"  radial distortion ({'used' if d['used'] else 'NOT used'}): {ks}")
        w(f"  fit to the table: RMS {_n(d['rms_um'], '.3f')} µm over {len(d['table'])} rows")
    w("")
    fr = eo["frame"]
    frame_txt = f"{fr['kind']} frame, {fr['object_crs']}"
    if "origin_lat_deg" in fr:
        frame_txt += (
            f", ENU origin lat {_n(fr['origin_lat_deg'], '.6f')}°, lon {_n(fr['origin_lon_deg'], '.6f')}°, "
            f"h {_n(fr['origin_h_m'], '.1f')} m"
        )
    w(f"Exterior orientation ({frame_txt}; heights {eo['heights']})")
    w(
        f"  converged: {'yes' if eo['converged'] else 'no'} after {eo['iterations']} iterations "
        f"(initial values: {eo['initial_values']}), {eo['gcp_count']} GCPs, redundancy {eo['redundancy']}"
    )
    w(f"  X0    = {_n(eo['x0_m'], '14.3f')} m   ± {_n(eo['sigma_x0_m'], '.3f')} m")
    w(f"  Y0    = {_n(eo['y0_m'], '14.3f')} m   ± {_n(eo['sigma_y0_m'], '.3f')} m")
    w(f"  Z0    = {_n(eo['z0_m'], '14.3f')} m   ± {_n(eo['sigma_z0_m'], '.3f')} m")
    w(f"  omega = {_n(eo['omega_deg'], '14.5f')} °   ± {_n(eo['sigma_omega_deg'], '.5f')} °")
    w(f"  phi   = {_n(eo['phi_deg'], '14.5f')} °   ± {_n(eo['sigma_phi_deg'], '.5f')} °")
    w(f"  kappa = {_n(eo['kappa_deg'], '14.5f')} °   ± {_n(eo['sigma_kappa_deg'], '.5f')} °")
    if fr["kind"] == "enu":
        cc = eo["centre_in_object_crs"]
        u = "°" if "lon_deg" in cc else "m"
        parts = []
        for k, v in cc.items():
            metres = u == "m" or k[0] in "hz"
            parts.append(f"{k.split('_')[0]} {_n(v, '.3f' if metres else '.8f')} {'m' if metres else '°'}")
        vals = ",  ".join(parts)
        w(f"  projection centre in {fr['object_crs']}: {vals}")
    cg = eo.get("centre_geographic") or {}
    if cg:
        w(
            f"  projection centre geographic: lon {_n(cg.get('lon_deg'), '.8f')}°, "
            f"lat {_n(cg.get('lat_deg'), '.8f')}°, h {_n(cg.get('h_m'), '.3f')} m"
            + (" (ellipsoidal)" if fr["kind"] == "enu" else "")
        )
    if eo.get("angles_frame"):
        w(f"  X0, Y0, Z0 and ω, φ, κ in the {eo['angles_frame']}")
    w("  rotation matrix R = Rω·Rφ·Rκ (unitless):")
    for row in eo["rotation_matrix"]:
        w("    " + "  ".join(_n(v, "+.9f") for v in row))
    w(
        f"  σ0 {_n(eo['sigma0_um'], '.2f')} µm,  image scale 1:{_n(eo['image_scale_number'], '.0f')},  "
        f"RMS {_n(eo['rms_um'], '.2f')} µm = {_n(eo['rms_px'], '.3f')} px = {_n(eo['rms_m'], '.3f')} m"
    )
    header = (
        f"  {'GCP':>8} {'vξ µm':>8} {'vη µm':>8} {'vcol px':>8} {'vrow px':>8} {'vE m':>8} {'vN m':>8} "
        f"{'w':>6}"
    )
    w(header)
    for r in eo["gcps"]:
        w(
            f"  {r['id']:>8} {_n(r['dxi_um'], '8.2f')} {_n(r['deta_um'], '8.2f')} {_n(r['dcol_px'], '8.3f')} "
            f"{_n(r['drow_px'], '8.3f')} {_n(r['dx_m'], '8.3f')} {_n(r['dy_m'], '8.3f')} "
            f"{_n(r['standardized'], '6.2f')}{'  BLUNDER' if r['blunder'] else ''}"
        )
    if eo["checks"]:
        w(
            f"  check points ({eo['check_count']}): RMS {_n(eo['check_rms_um'], '.2f')} µm = "
            f"{_n(eo['check_rms_px'], '.3f')} px = {_n(eo['check_rms_m'], '.3f')} m"
        )
        for r in eo["checks"]:
            w(
                f"  {r['id']:>8} {_n(r['dxi_um'], '8.2f')} {_n(r['deta_um'], '8.2f')} "
                f"{_n(r['dcol_px'], '8.3f')} {_n(r['drow_px'], '8.3f')} {_n(r['dx_m'], '8.3f')} "
                f"{_n(r['dy_m'], '8.3f')}   (check)"
            )
    if eo["skipped_gcps_without_height"]:
        w(f"  left out (no height): {', '.join(eo['skipped_gcps_without_height'])}")
    if eo.get("known"):
        out.extend(_format_known(eo["known"]))
    w("  (w = standardized residual; residuals are computed − measured)")
    fc = eo["frame"].get("flat_frame_cost")
    if fc:
        where = "on the DEM" if fc["heights"] == "dem" else "over the height range"
        w(
            f"  flat projected frame's cost for this photo (against the rigorous ENU frame, {where}): "
            f"up to {_n(fc['max_m'], '.3f')} m = {_n(fc['max_gsd'], '.2f')} GSD, "
            f"RMS {_n(fc['rms_m'], '.3f')} m"
        )
    rf = rep["refraction"]
    if rf:
        w("")
        w(
            f"Atmospheric refraction ({rf['model']}): K {_n(rf['k_urad'], '.1f')} µrad (camera "
            f"{_n(rf['flying_height_m'], '.0f')} m, terrain {_n(rf['terrain_height_m'], '.0f')} m); at the "
            f"image edge ({_n(rf['edge_radius_mm'], '.1f')} mm) {_n(rf['edge_um'], '.1f')} µm = "
            f"{_n(rf['edge_px'], '.2f')} px — {'corrected' if rf['applied'] else 'NOT corrected'}"
        )
    if rep["warnings"]:
        w("")
        w("Warnings:")
        for m in rep["warnings"]:
            w(f"  - {m}")
    return "\n".join(out) + "\n"
