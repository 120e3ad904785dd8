"""Project-file records of digital frame cameras (format version 2, docs/project-format.md):
the pixel pitch or sensor size, the principal point in pixels, a Brown–Conrady lens and a
known exterior orientation. Pure data and its validation; core/project/document.py reads and
writes them, core/project/orientation.py uses them.

A file that uses none of them is written as version 1, so older plugins still read it.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import InputError
from ..frame.attitude import ANGLE_NAMES, angle_convention
from ..frame.lens import COEFFICIENTS, CONVENTIONS, SENSES
from . import fields as d

CAMERA_FIELDS = ("pixel_size_um", "sensor_size_mm", "principal_point_px", "lens")


@dataclass
class LensModel:
    """A Brown–Conrady lens (core/frame/lens.py): k1, k2, k3, p1, p2 in `convention`, `sense`."""

    k1: float = 0.0
    k2: float = 0.0
    k3: float = 0.0
    p1: float = 0.0
    p2: float = 0.0
    convention: str = "opencv"  # "opencv" (normalized, y down) | "photogrammetric" (mm, y up)
    sense: str = "distortion"  # "distortion" (ideal → observed) | "correction" (observed → ideal)
    model: str = "brown"


@dataclass
class KnownExterior:
    """A known exterior orientation: the projection centre in `crs` (None: the project's object
    CRS; heights as the GCPs') and three angles in degrees in `convention`
    (core/frame/attitude.py: ω, φ, κ for omega-phi-kappa and phi-omega-kappa; yaw, pitch, roll)."""

    x: float
    y: float
    z: float
    angles_deg: tuple[float, float, float]
    convention: str = "omega-phi-kappa"
    crs: str | None = None
    source: str = ""  # free text: where it came from ("AT 2015", "GNSS/IMU", a CSV row)


def uses_version_2(project) -> bool:
    """True when the project holds a field that version 1 does not know."""
    cam = project.camera
    return bool(
        getattr(project, "exterior", None) is not None
        or any(getattr(cam, k, None) is not None for k in CAMERA_FIELDS)
    )


def camera_fields_to_dict(cam) -> dict:
    out = {}
    if cam.pixel_size_um is not None:
        out["pixel_size_um"] = cam.pixel_size_um
    if cam.sensor_size_mm is not None:
        out["sensor_size_mm"] = list(cam.sensor_size_mm)
    if cam.principal_point_px is not None:
        out["principal_point_px"] = list(cam.principal_point_px)
    if cam.lens is not None:
        lens = cam.lens
        out["lens"] = {"model": lens.model, "convention": lens.convention, "sense": lens.sense}
        out["lens"].update({k: getattr(lens, k) for k in COEFFICIENTS})
    return out


def camera_fields_from_dict(c: dict) -> dict:
    """The version-2 camera fields of `c` validated (ProjectFileError naming camera.<field>)."""
    out = {}
    if c.get("pixel_size_um") is not None:
        out["pixel_size_um"] = d._positive(c["pixel_size_um"], "camera.pixel_size_um")
    if c.get("sensor_size_mm") is not None:
        w, h = d._pair(c["sensor_size_mm"], "camera.sensor_size_mm")
        for i, v in enumerate((w, h)):
            if v <= 0:
                raise d._fail(f"camera.sensor_size_mm[{i}]", f"must be greater than 0 (found {v!r})")
        out["sensor_size_mm"] = (w, h)
    if "pixel_size_um" in out and "sensor_size_mm" in out:
        raise d._fail("camera.sensor_size_mm", "and camera.pixel_size_um are both given; keep one")
    if c.get("principal_point_px") is not None:
        if "pixel_size_um" not in out and "sensor_size_mm" not in out:
            raise d._fail("camera.principal_point_px", "needs camera.pixel_size_um or camera.sensor_size_mm")
        if c.get("principal_point_mm") is not None:
            raise d._fail(
                "camera.principal_point_px", "and camera.principal_point_mm are both given; keep one"
            )
        out["principal_point_px"] = d._pair(c["principal_point_px"], "camera.principal_point_px")
    if c.get("lens") is not None:
        if c.get("distortion") is not None:
            raise d._fail("camera.lens", "and camera.distortion (a radial table) are both given; keep one")
        lens = d._obj(c["lens"], "camera.lens")
        d._keys(lens, "camera.lens", (), ("model", "convention", "sense") + COEFFICIENTS)
        d._choice(lens.get("model", "brown"), "camera.lens.model", ("brown",))
        out["lens"] = LensModel(
            **{k: d._num(lens.get(k, 0.0), f"camera.lens.{k}") for k in COEFFICIENTS},
            convention=d._choice(lens.get("convention", "opencv"), "camera.lens.convention", CONVENTIONS),
            sense=d._choice(lens.get("sense", "distortion"), "camera.lens.sense", SENSES),
        )
    return out


def exterior_to_dict(eo: KnownExterior) -> dict:
    names = ANGLE_NAMES[angle_convention(eo.convention)]
    out = {"x": eo.x, "y": eo.y, "z": eo.z, "convention": eo.convention}
    out.update({n: float(a) for n, a in zip(names, eo.angles_deg)})
    out["crs"] = eo.crs
    out["source"] = eo.source
    return out


def exterior_from_dict(e) -> KnownExterior:
    """`exterior` validated (ProjectFileError naming exterior.<field>)."""
    e = d._obj(e, "exterior")
    raw = e.get("convention", "omega-phi-kappa")
    try:
        convention = angle_convention(d._text(raw, "exterior.convention"))
    except InputError:
        raise d._fail(
            "exterior.convention", f"must be one of {', '.join(ANGLE_NAMES)} (found {raw!r})"
        ) from None
    names = ANGLE_NAMES[convention]
    d._keys(e, "exterior", ("x", "y", "z") + names, ("convention", "crs", "source"))
    crs = e.get("crs")
    return KnownExterior(
        x=d._num(e["x"], "exterior.x"),
        y=d._num(e["y"], "exterior.y"),
        z=d._num(e["z"], "exterior.z"),
        angles_deg=tuple(d._num(e[n], f"exterior.{n}") for n in names),
        convention=convention,
        crs=None if crs is None else d._text(crs, "exterior.crs"),
        source=d._text(e.get("source", ""), "exterior.source", allow_empty=True),
    )


def check_principal_point(project) -> None:
    """ProjectFileError when a digital camera's principal point lies outside the image."""
    from ..frame.digital import check_principal_point as check_pp
    from ..frame.digital import pixel_pitch_um

    cam = project.camera
    if cam.pixel_size_um is None and cam.sensor_size_mm is None:
        return
    w, h = project.image.width_px, project.image.height_px
    try:
        pitch = pixel_pitch_um(w, h, cam.pixel_size_um, cam.sensor_size_mm)
        if cam.principal_point_px is not None:
            col, row = cam.principal_point_px
            if not (0.0 <= col <= w and 0.0 <= row <= h):
                raise d._fail(
                    "camera.principal_point_px",
                    f"({col:g}, {row:g}) lies outside the {w} × {h} px image (GDAL pixels: origin at the "
                    "top-left corner, row down)",
                )
        else:
            check_pp(cam.principal_point_mm, w, h, pitch)
    except InputError as exc:
        raise d._fail("camera.principal_point_mm", f"is not valid: {exc}") from None
