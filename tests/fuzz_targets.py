"""The fuzz targets: each reader of the plugin, followed by what the plugin does with its result.

`targets()[kind] = (seed bytes, fn(path, use=True))`: the seed is a valid file; `fn` reads
the (mutated) file at `path` the way the plugin does and, with `use`, then uses the result
(orientation of the example project, the push-broom model's footprint), so that values the
reader lets through are exercised by the algorithms too. Built once per process.
"""

from __future__ import annotations

import copy
import functools
import json
import os

from core.project import document as pj

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXAMPLE = os.path.join(ROOT, "resources", "examples", "example.rpcortho.json")


def _solve(project, use: bool = True) -> None:
    from core.project.orientation import format_orientation_report, orientation_report, solve_project

    pj.check(project, os.path.dirname(EXAMPLE))
    if not use:
        return
    solution = solve_project(project)
    orientation_report(solution)
    format_orientation_report(solution)


def _camera_doc(cam: pj.CameraCalibration) -> dict:
    return {
        "name": cam.name,
        "focal_mm": cam.focal_mm,
        "principal_point_mm": list(cam.principal_point_mm),
        "symmetry_point_mm": list(cam.symmetry_point_mm),
        "fiducials_mm": {k: list(v) for k, v in cam.fiducials_mm.items()},
        "distortion_table": {
            "sign": "measured_minus_ideal_positive_outward",
            "r_mm": list(cam.distortion.r_mm),
            "delta_r_um": list(cam.distortion.delta_r_um),
        },
    }


@functools.lru_cache(maxsize=1)
def targets() -> dict:
    from core.pushbroom.metadata import read_pushbroom
    from tests.synthetic.pushbroom_scene import synthetic_liss3_document

    base = pj.load(EXAMPLE)
    with open(EXAMPLE, "rb") as f:
        project_bytes = f.read()

    def fresh():
        return copy.deepcopy(base)

    def project_target(path, use=True):
        p = pj.load(path)
        _solve(p, use)
        pj.dumps(p, os.path.dirname(path))

    def camera_target(path, use=True):
        p = fresh()
        p.camera = pj.read_camera_json(path)
        _solve(p, use)

    def fiducial_target(path, use=True):
        p = fresh()
        p.fiducials = pj.read_fiducial_csv(path)
        _solve(p, use)

    def gcp_target(path, use=True):
        p = fresh()
        p.gcps = pj.read_gcp_csv(path)
        _solve(p, use)

    def points_target(path, use=True):
        p = fresh()
        pts = pj.read_georeferencer_points(path)
        for g in pts.gcps:
            g.z = 200.0
        p.gcps = pts.gcps
        _solve(p, use)

    def distortion_target(path, use=True):
        p = fresh()
        r, d = pj.read_distortion_csv(path)
        p.camera.distortion = pj.DistortionTable(r, d)
        _solve(p, use)

    def calibration_target(path, use=True):
        p = fresh()
        p.camera.fiducials_mm = pj.read_fiducial_calibration_csv(path)
        _solve(p, use)

    def pushbroom_target(path, use=True):
        m = read_pushbroom(path)
        if not use:
            return
        m.footprint(0.0, n=3)
        m.ground_sample_distance_m(0.0)
        m.pixel_to_ground_checked(m.width / 2.0, m.height / 2.0, 0.0)

    fid_csv = "id,col,row,enabled\n" + "".join(
        f"{f.id},{f.col!r},{f.row!r},{int(f.enabled)}\n" for f in base.fiducials
    )
    cal_csv = "id,xi_mm,eta_mm\n" + "".join(
        f"{k},{v[0]!r},{v[1]!r}\n" for k, v in base.camera.fiducials_mm.items()
    )
    dist_csv = "r_mm,delta_r_um\n" + "".join(
        f"{r!r},{d!r}\n" for r, d in zip(base.camera.distortion.r_mm, base.camera.distortion.delta_r_um)
    )
    pb_doc = synthetic_liss3_document()
    return {
        "project": (project_bytes, project_target),
        "camera": (json.dumps(_camera_doc(base.camera), indent=1).encode(), camera_target),
        "fiducial_csv": (fid_csv.encode(), fiducial_target),
        "gcp_csv": (pj.gcp_csv_text(base.gcps).encode(), gcp_target),
        "points": (pj.georeferencer_points_text(base.gcps, base.object_crs).encode(), points_target),
        "distortion_csv": (dist_csv.encode(), distortion_target),
        "calibration_csv": (cal_csv.encode(), calibration_target),
        "pushbroom": (json.dumps(pb_doc, indent=1).encode(), pushbroom_target),
    }
