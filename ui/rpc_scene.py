"""The Ground control dock on a raster that carries RPCs (a satellite scene: no fiducials, no
camera): the live residuals of the vendor RPC and of its refinement (core.rpc.refine through
core.project's GCP conversion), and guided picking through the current model.

`scene_rpc(path)` reads the RPC (None for a raster without one); `live(session)` returns an
`RpcLive`: one `RpcResidual` per complete GCP — the refined model's residuals when the
correction can be fitted, else the RPC's as given — and the status line.  Residuals are computed
minus measured in px; on the ground (m, east and north) the surveyed point minus where the
model places the measured pixel, as the frame resection's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from qgis.PyQt.QtCore import QCoreApplication

REFINE_MODELS = ("shift", "shift_drift", "affine")
HEIGHT_KINDS = ("orthometric", "ellipsoidal")
DEFAULT_GEOID = "egm96_15.gtx"


def tr(text: str) -> str:
    return QCoreApplication.translate("GcpDock", text)


@dataclass
class RpcResidual:
    """The residual record the dock's table and drawings read (as the resection's)."""

    id: str
    dcol_px: float
    drow_px: float
    dx_m: float
    dy_m: float
    blunder: bool = False

    @property
    def length_px(self) -> float:
        return math.hypot(self.dcol_px, self.drow_px)

    @property
    def length_m(self) -> float:
        return math.hypot(self.dx_m, self.dy_m)


@dataclass
class RpcLive:
    """``residuals``: id → RpcResidual (refined when ``result``, else the RPC as given);
    ``vendor``: id → the RPC's own residuals; ``result``: core.rpc RefineResult or None."""

    residuals: dict = field(default_factory=dict)
    vendor: dict = field(default_factory=dict)
    result: object = None
    text: str = ""
    error: str = ""


def scene_rpc(path: str):
    """(RpcModel, HeightMode or None) of a raster whose RPCs GDAL reads, else None."""
    from ..core import project as pj

    try:
        return pj.read_source_rpc(path)
    except Exception:  # no RPCs (RpcError) or not a raster: a frame scan
        return None


def _control_points(session) -> list:
    from ..core import project as pj

    out = []
    for g in session.gcps:
        if not g.get("enabled", True) or any(g.get(k) is None for k in ("col", "row", "x", "y", "z")):
            continue
        out.append(
            pj.ControlPoint(
                id=g["id"],
                col=float(g["col"]),
                row=float(g["row"]),
                x=float(g["x"]),
                y=float(g["y"]),
                z=float(g["z"]),
                crs=g.get("crs") or None,
                check=bool(g.get("check", False)),
            )  # fmt: skip
        )
    return out


def _ground(session, gcps):
    from ..core import project as pj

    return pj.gcp_ground(
        gcps, session.crs or None, session.rpc_heights, session.rpc_geoid or None, session.rpc_mode
    )


def _vendor_residuals(rpc, ground) -> dict:
    """The RPC's own residuals: px through ground → pixel, m as surveyed − intersected."""
    c, r = rpc.ground_to_pixel(ground.lon, ground.lat, ground.h)
    lon_i, lat_i = rpc.pixel_to_ground(ground.col, ground.row, ground.h)
    m_lat = 111_132.95
    m_lon = m_lat * np.cos(np.radians(ground.lat))
    out = {}
    for i, gid in enumerate(ground.ids):
        out[gid] = RpcResidual(
            gid, float(c[i] - ground.col[i]), float(r[i] - ground.row[i]),
            float((ground.lon[i] - lon_i[i]) * m_lon[i]), float((ground.lat[i] - lat_i[i]) * m_lat),
        )  # fmt: skip
    return out


def live(session) -> RpcLive:
    """The vendor RPC's residuals and, with enough GCPs, the live refinement."""
    from ..core import OrientationError
    from ..core import rpc as core_rpc

    out = RpcLive()
    gcps = _control_points(session)
    if not gcps:
        out.error = tr("Place GCPs (pixel, ground and height): the RPC's residuals show from the first one.")
        return out
    try:
        ground = _ground(session, gcps)
        out.vendor = _vendor_residuals(session.rpc, ground)
    except OrientationError as e:
        out.error = str(e)
        return out
    out.residuals = dict(out.vendor)
    fit = [v for gid, v in out.vendor.items() if not ground.check[ground.ids.index(gid)]]
    rms0 = math.sqrt(sum(v.length_px**2 for v in fit) / len(fit)) if fit else math.nan
    rms0_m = math.sqrt(sum(v.length_m**2 for v in fit) / len(fit)) if fit else math.nan
    text = tr("RPC as given: RMS {px:.2f} px ({m:.2f} m) on {n} GCPs").format(px=rms0, m=rms0_m, n=len(fit))
    try:
        res = core_rpc.refine_rpc(
            session.rpc, ground.lon, ground.lat, ground.h, ground.col, ground.row, session.refine_model,
            check_mask=ground.check, ids=ground.ids, width=session.width, height=session.height,
        )  # fmt: skip
    except OrientationError as e:
        out.text = text + " · " + tr("not refined: {error}").format(error=e)
        return out
    out.result = res
    for p in res.points:
        if p["role"] == "excluded":
            continue
        a = p["after"]
        out.residuals[p["id"]] = RpcResidual(
            p["id"], a["dcol_px"], a["drow_px"], a["de_m"], a["dn_m"], p["blunder"]
        )
    text += " · " + tr("refined ({model}): RMS {px:.2f} px").format(
        model=_model_label(res.model), px=res.fit_rms_after_px
    )
    if res.n_check:
        text += " · " + tr("check points RMS {px:.2f} px ({m:.2f} m)").format(
            px=res.check_rms_after_px, m=res.check_rms_after_m
        )
    if math.isfinite(res.loo_rms_px):
        text += " · " + tr("leave-one-out RMS {px:.2f} px ({m:.2f} m)").format(
            px=res.loo_rms_px, m=res.loo_rms_m
        )
    if math.isfinite(res.sigma0_px):
        text += " · " + tr("σ0 {s0:.2f} px").format(s0=res.sigma0_px)
    unused = [p["id"] for p in res.points if p["role"] == "excluded"]
    if unused:
        text += " · " + tr("not used (outside the image or the RPC's validity box): {ids}").format(
            ids=", ".join(unused)
        )
    blunders = [p["id"] for p in res.points if p["blunder"]]
    if blunders:
        text += " · " + tr("suspect: {ids}").format(ids=", ".join(blunders))
    out.text = text
    return out


def _model_label(model: str) -> str:
    return {"shift": tr("shift"), "shift_drift": tr("shift and drift"), "affine": tr("affine")}.get(
        model, model
    )


def predict(session, x: float, y: float, z: float):
    """Predicted (col, row) of a ground point (x, y in the session's CRS, height z) through the
    refined model when there is one, else the RPC as given; None when it cannot be computed."""
    from ..core import OrientationError
    from ..core import project as pj

    try:
        ground = _ground(session, [pj.ControlPoint(id="?", col=0.0, row=0.0, x=x, y=y, z=z)])
        c, r = session.rpc.ground_to_pixel(ground.lon, ground.lat, ground.h)
        live_ = getattr(session, "rpc_live", None)
        if live_ is not None and live_.result is not None:
            c, r = live_.result.correction.apply(c, r)
        c, r = float(np.asarray(c).ravel()[0]), float(np.asarray(r).ravel()[0])
    except (OrientationError, ValueError, IndexError):
        return None
    return (c, r) if math.isfinite(c) and math.isfinite(r) else None
