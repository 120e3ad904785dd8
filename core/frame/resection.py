"""Space resection of a frame photo from ground control points (method.md §4).

Collinearity exactly as core/frame/exterior.py: R = Rω·Rφ·Rκ, camera vector u = Rᵀ·(X − X0),
ξ = ξ0 − c·u_x/u_z, η = η0 − c·u_y/u_z (ξ, η ideal image coordinates in mm; ground in
metres in a Cartesian-like object frame: a projected CRS with heights, or local ENU).

The solver is Levenberg–Marquardt on the analytic Jacobian, each step solved by a
least-squares factorization (never an explicit inverse of normal equations). Initial
values need nothing from the user: a 2D similarity image ↔ ground XY gives κ, the scale
and X0, Y0; Z0 ≈ mean Z + c/scale; ω = φ = 0. If that start fails and there are ≥ 6
non-coplanar points, a DLT start is tried.

Residuals are *computed minus measured* (projection of the ground point with the
adjusted orientation minus the measured image point), in µm, pixels and metres
(image residual × S, S = (Z0 − mean Z)/c, turned into east/north by R).
`standardized` is the externally studentized residual of the point: the largest
|v| / (σ0,(i)·√r) of its two coordinates, r the redundancy number (diagonal of the
residual cofactor matrix Qvv = I − A(AᵀA)⁻¹Aᵀ) and σ0,(i) the a-posteriori σ0 of the
adjustment without the point. A point with standardized > `blunder_threshold` (and a
residual above `blunder_floor_um`) is flagged as a blunder — only the largest one, because a
blunder inflates its neighbours' residuals: remove it and re-run to test for another. Check points do not take
part in the adjustment; their residuals come from projecting them with the result.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConvergenceError, GeometryError, InputError
from .collinearity import (  # noqa: F401  (_initial_dlt, _initial_similarity: tests and bench)
    _data_snooping,
    _initial_dlt,
    _initial_similarity,
    _levenberg_marquardt,
    _project,
    _statistics,
)
from .exterior import ExteriorOrientation, rotation_matrix
from .resection_result import GroundControlPoint, PointResidual, ResectionResult

__all__ = ["GroundControlPoint", "PointResidual", "ResectionResult", "orient_known", "resect", "resect_photo"]

# --------------------------------------------------------------------------- checks


def _validate(img: np.ndarray, ground: np.ndarray, ids: list[str], focal_mm: float, pp) -> None:
    if not np.isfinite(focal_mm) or focal_mm <= 0:
        raise InputError(f"The focal length must be a positive number of millimetres, got {focal_mm!r}.")
    if not np.all(np.isfinite(pp)):
        raise InputError(
            "The principal point contains NaN or infinity; enter it from the calibration report."
        )
    finite = np.all(np.isfinite(img), axis=1) & np.all(np.isfinite(ground), axis=1)
    bad = [ids[i] for i in np.flatnonzero(~finite)]
    if bad:
        raise InputError(
            f"GCP(s) {', '.join(bad)} have NaN or infinite image or ground coordinates; fix or disable them."
        )
    if len(set(ids)) != len(ids):
        dup = sorted({i for i in ids if ids.count(i) > 1})
        raise InputError(f"GCP ids must be unique; repeated: {', '.join(dup)}. Rename the points.")


def _check_geometry(img: np.ndarray, ground: np.ndarray, ids: list[str]) -> None:
    n = len(ground)
    if n < 3:
        raise InputError(
            f"Space resection needs at least 3 GCPs (4 or more for any redundancy); got {n} "
            "adjustment point(s). Add GCPs or un-mark check points."
        )
    gspan = float(np.max(np.ptp(ground, axis=0))) or 1.0
    ispan = float(np.max(np.ptp(img, axis=0))) or 1.0
    for pts, span, what, fix in (
        (ground, gspan, "the same ground coordinates", "correct one of them"),
        (img, ispan, "the same image position", "re-measure one of them"),
    ):
        close = np.max(np.abs(pts[:, None, :] - pts[None, :, :]), axis=2) <= 1e-9 * span
        close[np.tril_indices(n)] = False
        if np.any(close):
            i, j = np.argwhere(close)[0]
            raise GeometryError(f"GCPs {ids[i]} and {ids[j]} have {what}; remove the duplicate or {fix}.")
    for pts, what in ((ground[:, :2], "ground (X, Y)"), (img, "image")):
        c = pts - pts.mean(axis=0)
        s = np.linalg.svd(c, compute_uv=False)
        if s[-1] <= 1e-6 * s[0]:
            raise GeometryError(
                f"The GCPs are collinear in {what}: they cannot determine the orientation. "
                "Add GCPs away from the line, spread over the whole photo."
            )


def _inputs(image_mm, ground, ids, check, principal_point_mm, focal_mm):
    """The arrays of `resect`, validated: (img_all, gnd_all, ids, chk, pp, focal_mm)."""
    img_all = np.asarray(image_mm, float).reshape(-1, 2) if np.size(image_mm) else np.zeros((0, 2))
    gnd_all = np.asarray(ground, float).reshape(-1, 3) if np.size(ground) else np.zeros((0, 3))
    if len(img_all) != len(gnd_all):
        raise InputError(
            f"{len(img_all)} image points but {len(gnd_all)} ground points; give one of each per GCP."
        )
    n_all = len(img_all)
    ids = [str(i) for i in (ids if ids is not None else range(1, n_all + 1))]
    if len(ids) != n_all:
        raise InputError(f"{len(ids)} ids for {n_all} points; give one id per GCP.")
    chk = np.zeros(n_all, bool) if check is None else np.asarray(check, bool).reshape(-1)
    if len(chk) != n_all:
        raise InputError(f"The check-point mask has {len(chk)} entries for {n_all} points.")
    pp = (float(principal_point_mm[0]), float(principal_point_mm[1]))
    focal_mm = float(focal_mm)
    _validate(img_all, gnd_all, ids, focal_mm, pp)
    return img_all, gnd_all, ids, chk, pp, focal_mm


def _solve(img, g, focal_mm, pp, initial, origin, max_iterations):
    """Levenberg–Marquardt from the user's start, the similarity, then the DLT.

    Returns (p, iterations, method, first_start) in the centred frame; ConvergenceError
    when no start converges.
    """
    starts: list[tuple[str, np.ndarray]] = []
    if initial is not None:
        p_init = initial.as_array() - np.r_[origin, 0, 0, 0]
        starts.append(("user", p_init))
    starts.append(("similarity", _initial_similarity(img, g, focal_mm, pp)))
    height = float(starts[-1][1][2] - g[:, 2].mean())

    p = None
    converged = False
    iterations = 0
    method = ""
    first_start = None
    for name, p0 in starts + [("dlt", None)]:
        if name == "dlt":
            p0 = _initial_dlt(img, g, focal_mm, pp)
            if p0 is None:
                continue
        if first_start is None:
            first_start = p0
        p, it, ok = _levenberg_marquardt(p0, img, g, focal_mm, pp, max_iterations, height)
        iterations += it
        if ok:
            converged, method = True, name
            break
    if not converged:
        raise ConvergenceError(
            f"Space resection did not converge in {max_iterations} iterations from automatic initial "
            "values. Check the GCPs for gross errors (wrong id, wrong image position), the focal "
            "length and the interior orientation, or give approximate initial values."
        )
    return p, iterations, method, first_start


def _residual_rows(vmm, idlist, wvals, rvals, is_check, flags, r_mat, scale, pixel_size_um):
    """PointResidual rows from image residuals `vmm` (N,2) mm; `scale` in metres per mm."""
    k_n = len(idlist)
    um = vmm * 1000.0
    # image residual × S, turned into east/north by R (length exactly |v|·S)
    gv = (np.column_stack([vmm, np.zeros(k_n)]) @ r_mat.T)[:, :2]
    gl = np.hypot(gv[:, 0], gv[:, 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        gv = np.where(gl[:, None] > 0, gv * (scale * np.hypot(vmm[:, 0], vmm[:, 1]) / gl)[:, None], 0.0)
    px = um / pixel_size_um if pixel_size_um else np.full_like(um, np.nan)
    wv = np.full(k_n, np.nan) if wvals is None else wvals
    rv = np.full(k_n, np.nan) if rvals is None else rvals
    return [
        PointResidual(
            id=pid,
            dxi_um=float(um[k, 0]),
            deta_um=float(um[k, 1]),
            dcol_px=float(px[k, 0]),
            drow_px=float(px[k, 1]),
            dx_m=float(gv[k, 0]),
            dy_m=float(gv[k, 1]),
            standardized=float(wv[k]),
            redundancy=float(rv[k]),
            blunder=bool(flags[k]),
            check=is_check,
        )
        for k, pid in enumerate(idlist)
    ]


def resect(
    image_mm,
    ground,
    focal_mm: float,
    principal_point_mm=(0.0, 0.0),
    ids=None,
    check=None,
    pixel_size_um: float | None = None,
    initial: ExteriorOrientation | None = None,
    blunder_threshold: float = 3.0,
    max_iterations: int = 50,
    blunder_floor_um: float = 0.1,
) -> ResectionResult:
    """Space resection from ideal image coordinates (N,2) mm and ground (N,3) m.

    `check` is a boolean mask of check points (excluded from the adjustment).
    `pixel_size_um` converts image residuals to pixels (along the image axes); without
    it the pixel residuals are NaN (resect_photo fills them through the interior
    orientation). Raises InputError, GeometryError or ConvergenceError.
    """
    img_all, gnd_all, ids, chk, pp, focal_mm = _inputs(
        image_mm, ground, ids, check, principal_point_mm, focal_mm
    )
    adj = ~chk
    img = img_all[adj]
    gnd = gnd_all[adj]
    adj_ids = [ids[i] for i in np.flatnonzero(adj)]
    _check_geometry(img, gnd, adj_ids)

    # Work in ground coordinates centred on the GCPs (conditioning).
    origin = gnd.mean(axis=0)
    g = gnd - origin
    n = len(g)
    p, iterations, method, first_start = _solve(img, g, focal_mm, pp, initial, origin, max_iterations)

    # Statistics.
    st = _statistics(p, img, g, focal_mm, pp)
    if st is None:
        raise GeometryError(
            "The GCP configuration does not determine all six orientation parameters "
            "(singular adjustment). Add GCPs spread over the photo."
        )
    v, sigma0, cov, w, rnum = st
    redundancy = 2 * n - 6
    std = np.sqrt(np.diag(cov))
    flagged = _data_snooping(w, v, blunder_threshold, blunder_floor_um)
    r_mat = rotation_matrix(p[3], p[4], p[5])
    scale = float((p[2] - g[:, 2].mean()) / focal_mm)  # metres per mm
    exterior = ExteriorOrientation.from_array(p + np.r_[origin, 0, 0, 0])

    rmin = np.minimum(rnum[:n], rnum[n:])
    residuals = _residual_rows(v, adj_ids, w, rmin, False, flagged, r_mat, scale, pixel_size_um)
    checks: list[PointResidual] = []
    if np.any(chk):
        cimg, cu = _project(p, gnd_all[chk] - origin, focal_mm, pp)
        if not np.all(cu[:, 2] < 0):
            raise GeometryError("A check point lies behind the camera; check its coordinates.")
        cids = [ids[i] for i in np.flatnonzero(chk)]
        no_flags = np.zeros(len(cids), bool)
        checks = _residual_rows(
            cimg - img_all[chk], cids, None, None, True, no_flags, r_mat, scale, pixel_size_um
        )

    init_arr = first_start + np.r_[origin, 0, 0, 0] if first_start is not None else None
    return ResectionResult(
        exterior=exterior,
        converged=True,
        iterations=iterations,
        sigma0_um=sigma0 * 1000.0,
        std=std,
        covariance=cov,
        residuals=residuals,
        checks=checks,
        scale=scale * 1000.0,
        redundancy=redundancy,
        focal_mm=focal_mm,
        principal_point_mm=pp,
        initial=ExteriorOrientation.from_array(init_arr) if init_arr is not None else None,
        initial_method=method,
    )


def _gcp_arrays(gcps: list[GroundControlPoint]):
    """(ids, pix (N,2), xyz (N,3), chk (N,)) of the enabled GCPs; InputError on bad values."""
    pts = [g for g in gcps if g.enabled]
    if len(pts) == 0:
        raise InputError("No enabled GCPs: space resection needs at least 3. Enable or add GCPs.")
    try:
        ids = [str(g.id) for g in pts]
        pix = np.array([[g.col, g.row] for g in pts], float)
        xyz = np.array([[g.x, g.y, g.z] for g in pts], float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"GCP coordinates must be numbers: {exc}") from exc
    chk = np.array([bool(g.check) for g in pts])
    finite = np.all(np.isfinite(pix), axis=1) & np.all(np.isfinite(xyz), axis=1)
    bad = [ids[i] for i in np.flatnonzero(~finite)]
    if bad:
        raise InputError(
            f"GCP(s) {', '.join(bad)} have NaN or infinite pixel or ground coordinates; fix or disable them."
        )
    return ids, pix, xyz, chk


def _ground_in_frame(xyz: np.ndarray, frame, crs):
    """(frame, ground (N,3)): `frame="enu"` built at the GCPs' centroid; ground in the frame."""
    if isinstance(frame, str):
        if frame.lower() != "enu":
            raise InputError(f"Unknown ground frame {frame!r}; use None, 'enu' or a GroundFrame object.")
        if crs is None:
            raise InputError("The local ENU frame needs the CRS of the GCP coordinates; give crs=…")
        from ..geodesy import LocalEnuFrame

        frame = LocalEnuFrame.centred_on(xyz[:, 0], xyz[:, 1], xyz[:, 2], crs)
    if frame is not None:
        if crs is None:
            raise InputError("A ground frame needs the CRS of the GCP coordinates; give crs=…")
        gx, gy, gz = frame.from_crs(xyz[:, 0], xyz[:, 1], xyz[:, 2], crs)
        ground = np.column_stack([gx, gy, gz])
        if not np.all(np.isfinite(ground)):
            raise InputError("Some GCPs cannot be transformed into the ground frame; check the CRS.")
    else:
        ground = xyz
    return frame, ground


def _with_refraction(result, photo_args, xi, eta, terrain_h, frame, crs, resect_args):
    """Re-resect with refraction-corrected ideal coordinates until they change < 1e-9 mm.

    `photo_args` = (camera, interior, width, height, use_distortion); `resect_args` the
    keyword arguments of `resect` but `initial`. Returns (result, refraction).
    """
    from .camera import FramePhoto
    from .refraction import AtmosphericRefraction

    camera, interior, width, height, use_distortion = photo_args
    first = result
    previous = np.column_stack([xi, eta])
    for _ in range(10):
        refr = AtmosphericRefraction.standard(_centre_height(result, frame, crs), terrain_h)
        trial = FramePhoto(camera, interior, result.exterior, width, height, use_distortion, refr)
        corrected = np.column_stack(trial.refraction_corrected_ideal(xi, eta))
        result = resect(corrected, initial=result.exterior, **resect_args)
        change = float(np.max(np.abs(corrected - previous)))
        previous = corrected
        if change < 1e-9:
            break
    refr = AtmosphericRefraction.standard(_centre_height(result, frame, crs), terrain_h)
    result.initial, result.initial_method = first.initial, first.initial_method
    return result, refr


def resect_photo(
    camera,
    interior,
    gcps: list[GroundControlPoint],
    frame=None,
    crs=None,
    width: int = 0,
    height: int = 0,
    use_distortion: bool = True,
    initial: ExteriorOrientation | None = None,
    blunder_threshold: float = 3.0,
    max_iterations: int = 50,
    refraction: bool = False,
) -> ResectionResult:
    """Space resection of a scanned photo from GCPs measured in pixels.

    Measured (col, row) → image mm (interior.pixel_to_image) → ideal (camera.undistort,
    if `use_distortion` and the camera has distortion). Ground coordinates are used as
    they are when `frame` is None; otherwise they are in `crs` and are converted with
    `frame.from_crs` (a core.geodesy GroundFrame). `frame="enu"` builds a
    `LocalEnuFrame` at the GCPs' centroid (the rigorous option for large footprints).
    Disabled GCPs are ignored; check points are reported in `result.checks`.
    Pixel residuals are rigorous: projected pixel (distortion and IO applied) − measured.
    `result.photo` is the oriented `FramePhoto` (exterior in the frame),
    `result.frame` the frame and `result.centre_crs` the projection centre in `crs`.

    `refraction=True` models atmospheric refraction (core/frame/refraction.py, standard
    atmosphere, K from the camera's height and the mean GCP height, both as given in
    `crs`): the ideal image coordinates are corrected for refraction before the
    collinearity, with the rotation of the current solution, and the resection is repeated
    until the corrections no longer change (< 1e-9 mm); `result.photo.refraction` holds it.
    """
    from .camera import FramePhoto

    ids, pix, xyz, chk = _gcp_arrays(gcps)
    frame, ground = _ground_in_frame(xyz, frame, crs)

    probe = FramePhoto(camera, interior, ExteriorOrientation(0, 0, 0, 0, 0, 0), width, height, use_distortion)
    xi, eta = probe.pixel_to_ideal(pix[:, 0], pix[:, 1])
    resect_args = dict(
        ground=ground,
        focal_mm=camera.focal_mm,
        principal_point_mm=camera.principal_point_mm,
        ids=ids,
        check=chk,
        pixel_size_um=getattr(interior, "pixel_size_um", None),
        blunder_threshold=blunder_threshold,
        max_iterations=max_iterations,
    )
    result = resect(np.column_stack([xi, eta]), initial=initial, **resect_args)
    refr = None
    if refraction:
        photo_args = (camera, interior, width, height, use_distortion)
        terrain_h = float(np.mean(xyz[~chk, 2]))
        result, refr = _with_refraction(result, photo_args, xi, eta, terrain_h, frame, crs, resect_args)
    photo = FramePhoto(camera, interior, result.exterior, width, height, use_distortion, refr)
    col, row = photo.ground_to_pixel(ground[:, 0], ground[:, 1], ground[:, 2])
    by_id = {pid: k for k, pid in enumerate(ids)}
    for r in result.residuals + result.checks:
        k = by_id[r.id]
        r.dcol_px = float(col[k] - pix[k, 0])
        r.drow_px = float(row[k] - pix[k, 1])
    result.photo = photo
    result.frame = frame
    result.centre_crs = _centre_in_crs(result.exterior.centre, frame, crs)
    return result


def _centre_height(result: ResectionResult, frame, crs) -> float:
    """The projection centre's height (m) in the heights of the GCPs (the frame's z when no frame)."""
    return float(_centre_in_crs(result.exterior.centre, frame, crs)[2])


def orient_known(
    camera,
    interior,
    exterior: ExteriorOrientation,
    checks: list[GroundControlPoint] = (),
    frame=None,
    crs=None,
    width: int = 0,
    height: int = 0,
    use_distortion: bool = True,
    refraction: bool = False,
    terrain_height_m: float = 0.0,
) -> ResectionResult:
    """The oriented photo from a known exterior orientation (in `frame`), no adjustment.

    The result has the shape of `resect_photo`'s: `initial_method` "known", no adjusted points
    (σ0, std and covariance NaN, redundancy 0); the enabled `checks` (any GCPs, all treated as
    check points) are projected with the known orientation, residuals computed − measured.
    `refraction`: the standard atmosphere with K from the camera's height and
    `terrain_height_m` (both in `crs`'s heights); `scale` uses `terrain_height_m` too.
    """
    from .camera import FramePhoto
    from .refraction import AtmosphericRefraction

    nan6 = np.full(6, np.nan)
    result = ResectionResult(
        exterior=exterior,
        converged=True,
        iterations=0,
        sigma0_um=float("nan"),
        std=nan6,
        covariance=np.full((6, 6), np.nan),
        residuals=[],
        checks=[],
        scale=float("nan"),
        redundancy=0,
        focal_mm=float(camera.focal_mm),
        principal_point_mm=tuple(camera.principal_point_mm),
        initial=exterior,
        initial_method="known",
    )
    centre_h = _centre_height(result, frame, crs)
    refr = AtmosphericRefraction.standard(centre_h, float(terrain_height_m)) if refraction else None
    photo = FramePhoto(camera, interior, exterior, width, height, use_distortion, refr)
    c = exterior.centre
    # the image scale number S (1:S): height above the terrain / c, both in the frame
    result.scale = float((centre_h - terrain_height_m) / camera.focal_mm * 1000.0)
    pts = [g for g in checks if g.enabled]
    if pts:
        ids, pix, xyz, _ = _gcp_arrays(pts)
        frame, ground = _ground_in_frame(xyz, frame, crs)
        col, row = photo.ground_to_pixel(ground[:, 0], ground[:, 1], ground[:, 2])
        if not np.all(np.isfinite(col) & np.isfinite(row)):
            raise GeometryError(
                "A GCP lies behind the camera of the known orientation; check its coordinates."
            )
        xi_c, eta_c = photo.ground_to_image(ground[:, 0], ground[:, 1], ground[:, 2])
        xi_m, eta_m = photo.pixel_to_ideal(pix[:, 0], pix[:, 1])
        vmm = np.column_stack([xi_c - xi_m, eta_c - eta_m])
        no_flags = np.zeros(len(ids), bool)
        pitch = getattr(interior, "pixel_size_um", None)
        rows = _residual_rows(
            vmm, ids, None, None, True, no_flags, exterior.rotation, result.scale / 1000.0, pitch
        )
        for k, r in enumerate(rows):
            r.dcol_px = float(col[k] - pix[k, 0])
            r.drow_px = float(row[k] - pix[k, 1])
        result.checks = rows
    result.photo = photo
    result.frame = frame
    result.centre_crs = _centre_in_crs(c, frame, crs)
    return result


def _centre_in_crs(c: np.ndarray, frame, crs) -> np.ndarray:
    """The projection centre (frame coordinates, m) in the object CRS; itself with no frame."""
    if frame is None:
        return c
    return np.array([float(np.ravel(v)[0]) for v in frame.to_crs([c[0]], [c[1]], [c[2]], crs)])
