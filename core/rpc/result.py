"""The result of every RPC fit: `RpcFit` (the `RpcModel` and its fidelity) and `RpcFitWarning`."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .model import RpcModel

__all__ = ["RpcFit", "RpcFitWarning"]


class RpcFitWarning(UserWarning):
    """An RPC fit is poorly determined (too few points, overfitting risk, near-zero D)."""


@dataclass
class RpcFit:
    """An RPC and how well it reproduces its source.

    ``rms_px``/``max_px``: error (Euclidean, pixels) on the independent check grid, or
    at the check points for a GCP fit (NaN when there are none).  ``fit_rms_px``: at the
    fit points.  ``min_denominator``: smallest |LINE_DEN|, |SAMP_DEN| on the check grid
    (normalized; near 0 means a pole of the rational function, i.e. artefacts).
    ``refined``: the nonlinear refinement of the true residuals was kept (terrain-independent
    fit); ``linear_rms_px``/``linear_max_px``: the linearized solution's check-grid error
    before it; ``refine_iterations``: Levenberg–Marquardt iterations (max of line, samp).
    ``regularization``: the Tikhonov λ of the (linearized) solution kept — the caller's, or
    the artefact guard's 1e-6 when its refit was kept (the refinement, if ``refined``,
    starts from that solution); ``guard_triggered``: the unregularized fit came within 0.2
    of a pole on the check grid, so the artefact guard refitted with λ = 1e-6 (kept if
    ``regularization`` is that λ; terrain-independent fit).
    ``warnings``: what puts the RPC at risk (too few points, a pole left near the grid);
    ``notes``: what the fit decided on its own and worked (the artefact guard's refit kept),
    for the log and the report — not a warning.
    """

    rpc: RpcModel
    method: str
    order: int
    rms_px: float
    max_px: float
    rms_col_px: float = math.nan
    rms_row_px: float = math.nan
    fit_rms_px: float = math.nan
    fit_max_px: float = math.nan
    n_fit: int = 0
    n_check: int = 0
    iterations: int = 0
    min_denominator: float = math.nan
    gsd_m: float = math.nan
    seconds: float = 0.0
    leave_one_out_rms_px: float = math.nan
    warnings: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    refined: bool = False
    refine_iterations: int = 0
    linear_rms_px: float = math.nan
    linear_max_px: float = math.nan
    regularization: float = 0.0
    guard_triggered: bool = False

    def summary(self) -> str:
        return (
            f"{self.method} RPC, order {self.order}: check RMS {self.rms_px:.6f} px, "
            f"max {self.max_px:.6f} px over {self.n_check} points; fit RMS {self.fit_rms_px:.6f} px "
            f"over {self.n_fit} points"
        )
