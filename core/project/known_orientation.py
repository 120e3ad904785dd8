"""A project's known exterior orientation (`Project.exterior`, core/project/frame_records.py):
into the solution's frame, as the resection's initial value, or as the orientation itself when
there are too few GCPs; and its comparison with the resection (orientation report).

Heights: the known projection centre's z is in the same height system as the GCPs' (orthometric
when the project converts heights with a geoid grid in ellipsoidal mode, which is applied to it
too). Angles: core/frame/attitude.py.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..frame.attitude import angle_convention, known_exterior
from ..frame.exterior import ExteriorOrientation
from ..geodesy import HeightConverter, crs_from_user, transformer


def _photo_name(project) -> str:
    import os

    return os.path.basename(project.image.path)


def centre_in_object_crs(project, object_crs, geoid: HeightConverter | None) -> tuple[float, float, float]:
    """The known projection centre (x, y, z) in the object CRS, z in the solution's heights."""
    known = project.exterior
    x, y, z = known.x, known.y, known.z
    src = crs_from_user(known.crs) if known.crs else object_crs
    if not src.equals(object_crs, ignore_axis_order=True):
        tx, ty = transformer(src, object_crs).transform(x, y, errcheck=False)
        if not (math.isfinite(tx) and math.isfinite(ty)):
            raise InputError(
                f"The known projection centre of photo {_photo_name(project)} ({x}, {y}) cannot be "
                f"transformed from {src.name} to {object_crs.name}; check exterior.x, exterior.y and "
                "exterior.crs."
            )
        x, y = float(tx), float(ty)
    if geoid is not None:
        lon, lat = transformer(object_crs, "EPSG:4326").transform(x, y, errcheck=False)
        n = float(np.ravel(geoid.geoid_undulation(lon, lat))[0])
        if not math.isfinite(n):
            raise InputError(
                f"The known projection centre of photo {_photo_name(project)} lies outside the geoid grid "
                f"{geoid.grid!r}; choose a grid that covers the area or use consistent-datum height mode."
            )
        z = z + n
    return x, y, z


def exterior_in_frame(project, frame, object_crs, geoid: HeightConverter | None) -> ExteriorOrientation:
    """The known exterior orientation in the solution's `frame` (InputError naming the field and photo)."""
    known = project.exterior
    photo = _photo_name(project)
    convention = angle_convention(known.convention, photo)
    _, _, z = centre_in_object_crs(project, object_crs, geoid)
    crs = crs_from_user(known.crs) if known.crs else object_crs  # the angles refer to its grid
    return known_exterior(known.x, known.y, z, known.angles_deg, convention, frame, crs, photo)


def terrain_height_m(project, gcps) -> tuple[float, str]:
    """The terrain height (m) for the image scale and refraction of a photo oriented without an
    adjustment, and where it came from: the GCPs' mean, the project's height range, else 0 m."""
    zs = [g.z for g in gcps if g.z is not None]
    if zs:
        return float(np.mean(zs)), "GCP heights"
    hr = project.settings.height_range_m
    if hr is not None:
        return 0.5 * (float(hr[0]) + float(hr[1])), "the project's height range"
    return 0.0, "none given: 0 m"


def comparison(known: ExteriorOrientation, resected: ExteriorOrientation) -> dict:
    """Resected − known: the centre in the frame (m) and the ω, φ, κ differences (°), plus the
    3D centre distance and the rotation angle between the two attitudes (°)."""
    d = resected.as_array() - known.as_array()
    dr = resected.rotation @ known.rotation.T
    angle = math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(dr) - 1.0) / 2.0))))
    dk = (math.degrees(d[5]) + 180.0) % 360.0 - 180.0
    return {
        "dx0_m": float(d[0]),
        "dy0_m": float(d[1]),
        "dz0_m": float(d[2]),
        "centre_distance_m": float(np.linalg.norm(d[:3])),
        "domega_deg": math.degrees(d[3]),
        "dphi_deg": math.degrees(d[4]),
        "dkappa_deg": dk,
        "rotation_angle_deg": angle,
    }
