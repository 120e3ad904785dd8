"""The records of a space resection: ground control points, point residuals, the result.

Residuals are *computed minus measured* (core/frame/resection.py states the adjustment);
image residuals in µm and pixels, ground residuals in metres (east/north).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .exterior import ExteriorOrientation


@dataclass
class GroundControlPoint:
    """A GCP: measured GDAL pixel (col, row) and ground (x, y, z) in metres.

    `enabled=False` points are ignored; `check=True` points are left out of the
    adjustment and reported as check points. `z_source` says where z came from
    ("manual", "dem", ...).
    """

    id: str
    col: float
    row: float
    x: float
    y: float
    z: float
    enabled: bool = True
    check: bool = False
    z_source: str = "manual"


@dataclass
class PointResidual:
    """Residual of one GCP or check point (computed − measured)."""

    id: str
    dxi_um: float
    deta_um: float
    dcol_px: float
    drow_px: float
    dx_m: float
    dy_m: float
    standardized: float = float("nan")
    redundancy: float = float("nan")
    blunder: bool = False
    check: bool = False

    @property
    def length_um(self) -> float:
        return float(np.hypot(self.dxi_um, self.deta_um))

    @property
    def length_px(self) -> float:
        return float(np.hypot(self.dcol_px, self.drow_px))

    @property
    def length_m(self) -> float:
        return float(np.hypot(self.dx_m, self.dy_m))


def _rms(values: np.ndarray) -> float:
    """RMS of 2D residual vector lengths; NaN for an empty set."""
    values = np.asarray(values, float).reshape(-1, 2)
    if len(values) == 0:
        return float("nan")
    return float(np.sqrt(np.mean(np.sum(values**2, axis=1))))


@dataclass
class ResectionResult:
    """Exterior orientation and its accuracy.

    `std` and `covariance` are in metres and radians, order (X0, Y0, Z0, ω, φ, κ).
    `scale` is the image scale number S (1:S), metres of ground per metre of image.
    """

    exterior: ExteriorOrientation
    converged: bool
    iterations: int
    sigma0_um: float
    std: np.ndarray
    covariance: np.ndarray
    residuals: list[PointResidual]
    checks: list[PointResidual]
    scale: float
    redundancy: int
    focal_mm: float
    principal_point_mm: tuple[float, float]
    initial: ExteriorOrientation | None = None
    initial_method: str = "similarity"
    frame: Any = None
    photo: Any = None
    centre_crs: np.ndarray | None = None
    extra: dict = field(default_factory=dict)

    @property
    def rotation(self) -> np.ndarray:
        return self.exterior.rotation

    @property
    def std_deg(self) -> np.ndarray:
        """Standard deviations with the angles in degrees: (m, m, m, °, °, °)."""
        s = np.array(self.std, float).copy()
        s[3:] = np.degrees(s[3:])
        return s

    @property
    def rms_um(self) -> float:
        return _rms([(r.dxi_um, r.deta_um) for r in self.residuals])

    @property
    def rms_px(self) -> float:
        return _rms([(r.dcol_px, r.drow_px) for r in self.residuals])

    @property
    def rms_m(self) -> float:
        return _rms([(r.dx_m, r.dy_m) for r in self.residuals])

    @property
    def check_rms_um(self) -> float:
        return _rms([(r.dxi_um, r.deta_um) for r in self.checks])

    @property
    def check_rms_px(self) -> float:
        return _rms([(r.dcol_px, r.drow_px) for r in self.checks])

    @property
    def check_rms_m(self) -> float:
        return _rms([(r.dx_m, r.dy_m) for r in self.checks])

    @property
    def blunders(self) -> list[str]:
        return [r.id for r in self.residuals if r.blunder]

    def residual(self, point_id: str) -> PointResidual:
        for r in self.residuals + self.checks:
            if r.id == point_id:
                return r
        raise KeyError(point_id)

    def report(self) -> str:
        """A short plain-text orientation report with units."""
        eo = self.exterior
        om, ph, ka = eo.angles_deg()
        s = self.std_deg
        lines = [
            f"Space resection: converged={self.converged} after {self.iterations} iterations "
            f"(start: {self.initial_method})",
            f"  X0 = {eo.x0:.3f} m ± {s[0]:.3f} m",
            f"  Y0 = {eo.y0:.3f} m ± {s[1]:.3f} m",
            f"  Z0 = {eo.z0:.3f} m ± {s[2]:.3f} m",
            f"  omega = {om:.5f}° ± {s[3]:.5f}°",
            f"  phi   = {ph:.5f}° ± {s[4]:.5f}°",
            f"  kappa = {ka:.5f}° ± {s[5]:.5f}°",
            f"  sigma0 = {self.sigma0_um:.2f} µm, redundancy = {self.redundancy}, "
            f"image scale 1:{self.scale:.0f}",
            f"  RMS = {self.rms_um:.2f} µm = {self.rms_px:.3f} px = {self.rms_m:.3f} m",
        ]
        for r in self.residuals:
            flag = "  BLUNDER" if r.blunder else ""
            lines.append(
                f"  {r.id}: {r.dxi_um:8.2f} {r.deta_um:8.2f} µm  {r.dcol_px:7.3f} {r.drow_px:7.3f} px"
                f"  {r.dx_m:7.3f} {r.dy_m:7.3f} m  w = {r.standardized:.2f}{flag}"
            )
        if self.checks:
            lines.append(
                f"  check points: RMS = {self.check_rms_um:.2f} µm = {self.check_rms_px:.3f} px "
                f"= {self.check_rms_m:.3f} m"
            )
            for r in self.checks:
                lines.append(
                    f"  {r.id} (check): {r.dxi_um:8.2f} {r.deta_um:8.2f} µm  "
                    f"{r.dcol_px:7.3f} {r.drow_px:7.3f} px  {r.dx_m:7.3f} {r.dy_m:7.3f} m"
                )
        return "\n".join(lines)
