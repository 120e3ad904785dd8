"""The orientation of a solved project as a report: plain JSON types with the unit of every number
in its key name (`orientation_report`), and the same as text for users (`format_orientation_report`).
Residuals are computed − measured."""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..frame.lens import BrownDistortion
from ..geodesy import LocalEnuFrame
from .solution import OrientationSolution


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
    interior = _interior_report(solution)
    camera = _camera_report(solution)
    exterior = _exterior_report(solution)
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


def _interior_report(solution: OrientationSolution) -> dict:
    """The interior orientation: model, RMS, pixel size, parameters, residuals at the marks."""
    io = solution.interior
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
    return interior


def _camera_report(solution: OrientationSolution) -> dict:
    """The camera and its distortion (radial table fit or Brown–Conrady lens)."""
    p = solution.project
    cam = solution.camera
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
    return camera


def _frame_report(solution: OrientationSolution) -> dict:
    """The object frame: kind, label, object CRS, the flat frame's cost, the ENU origin."""
    p = solution.project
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
    return frame


def _exterior_report(solution: OrientationSolution) -> dict:
    """The exterior orientation in the frame, its precision, the centre, residuals per point."""
    res = solution.resection
    eo = res.exterior
    std = np.asarray(res.std, float)
    om, ph, ka = eo.angles_deg()
    frame = _frame_report(solution)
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
    return exterior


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
    eo = rep["exterior"]
    out = []
    w = out.append
    w(f"Orientation report — {rep['image']['path']}")
    w(f"Image: {rep['image']['width_px']} × {rep['image']['height_px']} px")
    w("")
    out.extend(_format_interior(rep["interior"]))
    w("")
    out.extend(_format_camera(rep["camera"]))
    w("")
    out.extend(_format_exterior(eo))
    out.extend(_format_points(eo))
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


def _format_interior(io: dict) -> list[str]:
    """The interior orientation: RMS, pixel size, residuals at the marks."""
    out = []
    w = out.append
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
    return out


def _format_camera(cam: dict) -> list[str]:
    """The camera: focal length, PPA, PBS and its distortion."""
    out = []
    w = out.append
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
    return out


def _format_exterior(eo: dict) -> list[str]:
    """The exterior orientation: frame, values ± σ, centre, rotation matrix, σ0."""
    out = []
    w = out.append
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
    return out


def _format_points(eo: dict) -> list[str]:
    """Residuals per GCP and check point, the known EO and the flat frame's cost."""
    out = []
    w = out.append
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
    return out
