"""The per-pixel method's lattice nodes: the exact transform F(x, y, h) and ∂F/∂h, evaluated by us.

At the nodes of :class:`~core.ortho.pixelmap.PixelMap` the output → source map the plain command
(``gdalwarp -rpc -to RPC_DEM=…``) evaluates needs no iteration.  GDAL's GenImgProj transformer
does, per point: output pixel → target CRS (the output's geotransform) → WGS 84 (a PROJ
transformation from the target CRS, traditional GIS axis order) → the DEM height at that
longitude/latitude (PROJ from WGS 84 to the DEM's horizontal CRS unless it is WGS 84, the DEM's
inverse geotransform, bilinear interpolation between the four cell centres around it) → the RPC
polynomials (RPC00B terms, GDAL's order) at (lon, lat, h) → (sample, line) + ½ (GDAL's corner
convention, method.md §5).  Ours reproduces exactly that:

* PROJ through osr.CoordinateTransformation with the same CRSs and axis order, evaluated exactly
  on a coarse lattice (every ``PROJ_LATTICE_PX`` output px) and interpolated to the nodes by
  tensor cubic Lagrange interpolation (a map projection and a datum shift by formulas are
  analytic: over 256 px of 0.075 m the interpolation error is ~1e-15 m).  Checked at the centre
  of every coarse lattice cell against PROJ itself; a difference over ``PROJ_TOLERANCE_PX`` of a
  source pixel (a grid-based datum shift has kinks at its grid's nodes) and PROJ is evaluated at
  every node instead;
* GDAL's DEM height, its edge rules included (core/ortho/demedge.py via pixelmap._node_heights,
  the DEM window read as float64);
* the RPC polynomials (core/rpc/model.py's terms), GDAL's longitude wrap (|lon − LONG_OFF| >
  270° moved by 360°) and ½ px; ∂F/∂h analytically (the quotient rule on the terms' derivative).

Only the transformer options GDAL's planner writes are replicated (``RPC_DEM``,
``RPC_DEMINTERPOLATION=bilinear``, ``RPC_DEM_APPLY_VDATUM_SHIFT=FALSE``; a compound DEM CRS
without the last would make GDAL shift heights): anything else and GDAL's transformer evaluates
the nodes (:func:`own_evaluation_unavailable`).  The independent check
(:func:`check_against_gdal`): ours against GDAL's exact transformer with the plan's options at
``NODE_CHECK_POINTS`` nodes spread over the lattice and at the nodes beside an edge of the DEM
(the validity must be the same, the positions within ``NODE_AGREEMENT_PX``; the nodes just
beyond the DEM where ours gives no height get GDAL's exact values, :func:`take_dem_edge_from_gdal`:
the same NaN but for a point on the edge rules' limits, where GDAL's rounding decides), and
against GDAL's RPC transformer at a
constant height (``RPC_HEIGHT``, the top of the DEM's range: F off the DEM surface, where ∂F/∂h
comes from).  Any difference — another PROJ pipeline than GDAL's, a vertical shift, an RPC
option, a DEM edge rule — fails it and GDAL's transformers evaluate the nodes
(:func:`gdal_nodes`: exact at every node, F at ``heights`` Chebyshev heights for ∂F/∂h), the
reason kept in the map's checks and logged in the plan's notes.
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from typing import Callable

import numpy as np
from osgeo import gdal

from .._blas import blas_single_threaded
from ..errors import RpcError
from ..rpc.model import PIXEL_CENTRE_OFFSET, RpcModel
from .demgrid import NODE_BATCH_POINTS
from .inputs import _coordinate_transformation, _dem_srs, _srs, _transform
from .lattice import _batched, _every_second, _upsample
from .plan import OrthoPlan
from .progress import _planning_tick
from .verify import _output_transformer

PROJ_LATTICE_PX = 256
"""Spacing (output px) of the coarse lattice where PROJ is evaluated exactly."""
PROJ_TOLERANCE_GROUND_PX = 1e-6
"""Largest difference (in source px: ground metres over the GSD) between the interpolated
longitude/latitude and PROJ's own at the coarse cells' centres (PROJ's own noise, measured on
the bench: 1e-7 px, 7 nm, whatever the lattice's spacing)."""
PROJ_TOLERANCE_DEM_CELLS = 1e-8
"""Largest difference (DEM cells) between the interpolated DEM position and PROJ's (noise on
the bench: 8e-10): a height error ≤ 1e-8 × the height step between two DEM cells (100 m on a
73° slope of 30 m cells) × ∂F/∂h (≤ 1.5 px/m on the bench) ≈ 1e-6 px."""
NODE_CHECK_POINTS = 2000
"""Nodes on a regular sub-lattice at which ours is compared with GDAL's exact transformer."""
NODE_EDGE_CHECK_POINTS = 1000
"""Nodes beside a change of validity (an edge of the DEM) compared as well, at most."""
NODE_AGREEMENT_PX = 1e-6
"""Largest difference (source px) from GDAL's transformers at the checked nodes."""
_BATCH = NODE_BATCH_POINTS
_REPLICATED = ("RPC_DEM=", "RPC_DEMINTERPOLATION=BILINEAR", "RPC_DEM_APPLY_VDATUM_SHIFT=FALSE")


def own_evaluation_unavailable(plan: OrthoPlan, dem_ds: gdal.Dataset) -> str:
    """Why GDAL's transformer, not ours, must evaluate the nodes ("" when ours replicates it)."""
    opts = [o for o in plan.transformer_options if not o.upper().startswith(_REPLICATED)]
    if opts:
        return f"the transformer option {opts[0]} is not replicated by RPC Ortho's evaluation"
    srs = dem_ds.GetSpatialRef()
    shift_off = "RPC_DEM_APPLY_VDATUM_SHIFT=FALSE" in (o.upper() for o in plan.transformer_options)
    if srs is not None and srs.IsCompound() and not shift_off:
        return "GDAL shifts the compound DEM's heights vertically, which RPC Ortho's evaluation does not"
    return ""


def rpc_model(src_ds: gdal.Dataset) -> RpcModel | str:
    """The source's RPCs for our evaluation, or why they cannot be read (GDAL may still)."""
    try:
        return RpcModel.from_gdal_metadata(src_ds.GetMetadata("RPC"))
    except RpcError as e:
        return f"RPC Ortho cannot read the RPCs ({e})"


def _lagrange(n: int, given: np.ndarray) -> np.ndarray:
    """(n, len(given)) weights of 4-point Lagrange interpolation at 0 … n − 1 from the values at
    the increasing indices ``given`` (exact at them; the identity when all are given)."""
    if len(given) == n:
        return np.eye(n)
    x = np.arange(n, dtype=float)
    k = np.clip(np.searchsorted(given, x, side="right") - 2, 0, len(given) - 4)
    xs = given[k[:, None] + np.arange(4)].astype(float)  # (n, 4) the stencil
    w = np.zeros((n, len(given)))
    for a in range(4):
        wa = np.ones(n)
        for b in range(4):
            if b != a:
                wa *= (x - xs[:, b]) / (xs[:, a] - xs[:, b])
        w[np.arange(n), k + a] = wa
    return w


def _coarse(n: int, every: int) -> np.ndarray:
    idx = np.arange(0, n, every)
    idx = idx if idx[-1] == n - 1 else np.append(idx, n - 1)
    return idx if len(idx) >= 4 else np.arange(n)


def _projector(plan: OrthoPlan, dem_ds: gdal.Dataset) -> Callable[[np.ndarray], np.ndarray]:
    """pts (N, 2) output pixel positions → (N, 4) lon°, lat°, DEM column, DEM row (corner
    convention) by PROJ as GDAL's transformers do (NaN where PROJ fails); the PROJ
    transformations built once per thread (7 ms each for EOV ↔ WGS 84)."""
    gt = plan.geotransform
    wgs84 = _srs("EPSG:4326")
    dem_srs = _dem_srs(dem_ds)
    if dem_srs.IsCompound():
        dem_srs.StripVertical()
    to_ll = _coordinate_transformation(_srs(plan.target_wkt), wgs84)
    to_dem = None if dem_srs.IsSame(wgs84) else _coordinate_transformation(wgs84, dem_srs)
    inv = gdal.InvGeoTransform(dem_ds.GetGeoTransform())

    def proj(pts: np.ndarray) -> np.ndarray:
        xy = np.column_stack([gt[0] + pts[:, 0] * gt[1], gt[3] + pts[:, 1] * gt[5]])
        ll = np.asarray(to_ll.TransformPoints(xy), float)
        dxy = ll[:, :2] if to_dem is None else np.asarray(to_dem.TransformPoints(ll[:, :2]), float)
        u = inv[0] + inv[1] * dxy[:, 0] + inv[2] * dxy[:, 1]
        v = inv[3] + inv[4] * dxy[:, 0] + inv[5] * dxy[:, 1]
        out = np.column_stack([ll[:, 0], ll[:, 1], u, v])
        out[~np.isfinite(out).all(axis=1)] = np.nan
        return out

    return proj


@blas_single_threaded
def node_geodesy(
    plan: OrthoPlan, dem_ds: gdal.Dataset, nx: int, ny: int, step: int
) -> tuple[np.ndarray, dict]:
    """(nx·ny, 4) lon, lat, DEM column, DEM row at the nodes (``step`` output px apart, at the
    pixel centres ``i·step + ½``) and what was measured: PROJ exactly on a coarse lattice, cubic
    Lagrange between, checked at the coarse cells' centres (PROJ at every node if that fails)."""
    proj = _projector(plan, dem_ds)
    every = max(1, PROJ_LATTICE_PX // step)
    cj, ci = _coarse(ny, every), _coarse(nx, every)
    info: dict = {}
    if len(cj) < ny or len(ci) < nx:
        gx, gy = np.meshgrid(ci * step + 0.5, cj * step + 0.5)
        coarse = proj(np.column_stack([gx.ravel(), gy.ravel()]))
        if np.isfinite(coarse).all():
            ref = coarse.mean(axis=0)
            wy, wx = _lagrange(ny, cj), _lagrange(nx, ci)
            c = (coarse - ref).reshape(len(cj), len(ci), 4)
            full = np.stack([wy @ c[:, :, k] @ wx.T for k in range(4)], axis=-1) + ref  # (ny, nx, 4)
            mj, mi = (cj[:-1] + cj[1:]) // 2, (ci[:-1] + ci[1:]) // 2
            gx, gy = np.meshgrid(mi * step + 0.5, mj * step + 0.5)
            exact = proj(np.column_stack([gx.ravel(), gy.ravel()]))
            ground_px, cells = _geodesy_error(plan, full[np.ix_(mj, mi)].reshape(-1, 4), exact)
            info = {"proj_lattice_px": every * step, "proj_points": len(coarse) + len(exact)}
            info.update(proj_ground_px=ground_px, proj_dem_cells=cells)
            if ground_px <= PROJ_TOLERANCE_GROUND_PX and cells <= PROJ_TOLERANCE_DEM_CELLS:
                return full.reshape(-1, 4), info
    gx, gy = np.meshgrid(np.arange(nx) * step + 0.5, np.arange(ny) * step + 0.5)
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    out = np.empty((len(pts), 4))
    for i in range(0, len(pts), 5 * _BATCH):
        _planning_tick(0.05 + 0.1 * i / len(pts), "the per-pixel map")
        out[i : i + 5 * _BATCH] = proj(pts[i : i + 5 * _BATCH])
    return out, {**info, "proj_lattice_px": step, "proj_points": len(pts)}


def _geodesy_error(plan: OrthoPlan, ours: np.ndarray, exact: np.ndarray) -> tuple[float, float]:
    """The interpolation's largest error: on the ground in source px (metres over the GSD, which
    is in the target CRS's units: metres of a degree at the scene's latitude for a geographic
    one, the linear unit otherwise), and in DEM cells."""
    if not np.isfinite(exact).all():
        return math.inf, math.inf
    d = ours - exact
    m_per_deg = 111_320.0
    ground_m = np.hypot(d[:, 0] * m_per_deg * np.cos(np.radians(exact[:, 1])), d[:, 1] * m_per_deg)
    target = _srs(plan.target_wkt)
    if target.IsGeographic():
        lat = float(np.abs(exact[:, 1]).max())
        unit_m = m_per_deg * math.cos(math.radians(min(lat, 89.0))) * math.degrees(target.GetAngularUnits())
    else:
        unit_m = target.GetLinearUnits()
    return float(ground_m.max() / (plan.gsd_m * unit_m)), float(np.hypot(d[:, 2], d[:, 3]).max())


_DH_TERMS = np.array([3, 5, 6, 9, 10, 13, 16, 17, 18, 19])
"""The RPC00B terms (GDAL's order: 1, L, P, H, LP, LH, PH, L², P², H², PLH, L³, LP², LH², L²P,
P³, PH², L²H, P²H, H³) that depend on H; their ∂/∂H: 1, L, P, 2H, PL, 2LH, 2PH, L², P², 3H²."""


def rpc_pixel(rpc: RpcModel, lon: np.ndarray, lat: np.ndarray, h: np.ndarray) -> np.ndarray:
    """(n, 4) source column, row (GDAL's corner convention) and ∂column/∂h, ∂row/∂h (px per m)
    at (lon°, lat°, h m), as GDAL's RPC transformer evaluates the polynomials (the terms of
    core/rpc/model.py, GDAL's longitude wrap, ½ px)."""
    dlon = lon - rpc.long_off
    dlon = np.where(dlon < -270, dlon + 360, np.where(dlon > 270, dlon - 360, dlon))
    L, P = dlon / rpc.long_scale, (lat - rpc.lat_off) / rpc.lat_scale
    H = (h - rpc.height_off) / rpc.height_scale
    t = np.empty((20, len(L)))  # the terms, one row each (rpc_terms' order)
    t[0], t[1], t[2], t[3] = 1.0, L, P, H
    np.multiply(L, P, out=t[4])
    np.multiply(L, H, out=t[5])
    np.multiply(P, H, out=t[6])
    np.multiply(L, L, out=t[7])
    np.multiply(P, P, out=t[8])
    np.multiply(H, H, out=t[9])
    np.multiply(t[4], H, out=t[10])
    np.multiply(t[7], L, out=t[11])
    np.multiply(L, t[8], out=t[12])
    np.multiply(L, t[9], out=t[13])
    np.multiply(t[7], P, out=t[14])
    np.multiply(t[8], P, out=t[15])
    np.multiply(P, t[9], out=t[16])
    np.multiply(t[7], H, out=t[17])
    np.multiply(t[8], H, out=t[18])
    np.multiply(t[9], H, out=t[19])
    d = np.empty((10, len(L)))  # ∂/∂H of the terms _DH_TERMS
    d[0], d[1], d[2] = 1.0, L, P
    np.multiply(H, 2.0, out=d[3])
    d[4] = t[4]
    np.multiply(t[5], 2.0, out=d[5])
    np.multiply(t[6], 2.0, out=d[6])
    d[7], d[8] = t[7], t[8]
    np.multiply(t[9], 3.0, out=d[9])
    coef = np.stack([rpc.samp_num, rpc.samp_den, rpc.line_num, rpc.line_den])  # (4, 20)
    val = coef @ t
    der = coef[:, _DH_TERMS] @ d
    out = np.empty((len(L), 4))
    with np.errstate(divide="ignore", invalid="ignore"):
        for k, (off, scale) in enumerate(((rpc.samp_off, rpc.samp_scale), (rpc.line_off, rpc.line_scale))):
            num, den, dnum, dden = val[2 * k], val[2 * k + 1], der[2 * k], der[2 * k + 1]
            out[:, k] = num / den * scale + off + PIXEL_CENTRE_OFFSET
            out[:, 2 + k] = (dnum * den - num * dden) / (den * den) * scale / rpc.height_scale
    return out


@blas_single_threaded  # (4, 20) @ (20, n): a second BLAS thread costs CPU, saves nothing
def own_nodes(
    rpc: RpcModel, geo: np.ndarray, node_h: np.ndarray, fill_h: float, threads: int = 1
) -> np.ndarray:
    """(n, 4) col, row, ∂col/∂h, ∂row/∂h at the nodes (:func:`rpc_pixel` in batches on
    ``threads`` threads — NumPy releases the GIL — progress and cancel between them in the
    calling thread); off the DEM (NaN height) the derivative at ``fill_h`` and NaN positions
    (GDAL's transformer fails there)."""
    h = np.where(np.isfinite(node_h), node_h, fill_h)
    out = np.empty((len(h), 4))
    batches = [slice(i, i + _BATCH) for i in range(0, len(h), _BATCH)]

    def one(s: slice) -> None:
        out[s] = rpc_pixel(rpc, geo[s, 0], geo[s, 1], h[s])

    pool = ThreadPoolExecutor(max_workers=max(1, int(threads)))
    try:
        for k, _ in enumerate(pool.map(one, batches)):
            _planning_tick(0.15 + 0.5 * k / len(batches), "the per-pixel map")
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    out[~np.isfinite(node_h), :2] = np.nan
    return out


def take_dem_edge_from_gdal(
    plan: OrthoPlan,
    src_ds: gdal.Dataset,
    pts: np.ndarray,
    geo: np.ndarray,
    node_h: np.ndarray,
    dem_size: tuple[int, int],
    values: np.ndarray,
) -> int:
    """GDAL's exact transform into ``values`` (NaN where it fails) at the nodes within 1.5 DEM
    cells of the DEM's edge where ours (demedge.py, GDAL 3.6's edge rules replicated) gives no
    height: GDAL fails there too, but for a node exactly on the rules' limits (u = −1, W …),
    where GDAL's own rounding of the position decides — its value is then taken.  Returns how
    many nodes."""
    u, v = geo[:, 2], geo[:, 3]
    w, h = dem_size
    with np.errstate(invalid="ignore"):
        band = ~np.isfinite(node_h) & (u >= -1.5) & (u <= w + 0.5) & (v >= -1.5) & (v <= h + 0.5)
    idx = np.flatnonzero(band)
    if len(idx):
        exact, ok = _transform(_output_transformer(plan, src_ds), 1, pts[idx])
        exact[~ok] = np.nan
        values[idx, :2] = exact
    return int(len(idx))


def _check_indices(nx: int, ny: int, ok: np.ndarray) -> np.ndarray:
    """Flat node indices to check: a regular sub-lattice (off the coarse PROJ lattice) and the
    nodes beside a change of validity (the DEM's edge)."""
    every = max(1, int(math.sqrt(nx * ny / NODE_CHECK_POINTS)))
    jj, ii = np.meshgrid(
        np.arange(every // 2, ny, every), np.arange(every // 2 + 1, nx, every), indexing="ij"
    )
    idx = (jj * nx + np.minimum(ii, nx - 1)).ravel()
    g = ok.reshape(ny, nx)
    edge = np.zeros_like(g)
    edge[:, :-1] |= g[:, :-1] != g[:, 1:]
    edge[:, 1:] |= g[:, :-1] != g[:, 1:]
    edge[:-1] |= g[:-1] != g[1:]
    edge[1:] |= g[:-1] != g[1:]
    near = np.flatnonzero(edge)
    if len(near) > NODE_EDGE_CHECK_POINTS:
        near = near[np.linspace(0, len(near) - 1, NODE_EDGE_CHECK_POINTS).astype(int)]
    return np.unique(np.concatenate([idx, near]))


def check_against_gdal(
    plan: OrthoPlan,
    src_ds: gdal.Dataset,
    rpc: RpcModel,
    pts: np.ndarray,
    geo: np.ndarray,
    ours: np.ndarray,
    heights: tuple[float, float],
    shape: tuple[int, int],
) -> tuple[str, dict]:
    """Ours (``ours`` (n, 4) from :func:`own_nodes`) against GDAL's exact transformer at the
    check nodes and GDAL's RPC transformer at the constant ``heights`` (m): why they disagree
    ("" when they agree) and what was measured."""
    ny, nx = shape
    ok = np.isfinite(ours[:, :2]).all(axis=1)
    idx = _check_indices(nx, ny, ok)
    exact, gok = _transform(_output_transformer(plan, src_ds), 1, pts[idx])
    info = {"node_check_points": int(len(idx))}
    differ = int((gok != ok[idx]).sum())
    if differ:
        return (
            f"{differ} of {len(idx)} checked nodes transformed by GDAL and not by ours or the reverse",
            info,
        )
    both = ok[idx]
    worst = float(np.hypot(*(ours[idx][both, :2] - exact[both]).T).max()) if both.any() else 0.0
    dst = gdal.GetDriverByName("MEM").Create("", 1, 1, 1, gdal.GDT_Byte)
    dst.SetGeoTransform(plan.geotransform)
    dst.SetProjection(plan.target_wkt)
    sub = idx[::2][np.isfinite(geo[idx[::2]]).all(axis=1)]
    for hk in heights:
        tr = gdal.Transformer(src_ds, dst, ["METHOD=RPC", f"RPC_HEIGHT={hk!r}"])
        g, gk = _transform(tr, 1, pts[sub])
        mine = rpc_pixel(rpc, geo[sub, 0], geo[sub, 1], np.full(len(sub), hk))[:, :2]
        if not gk.all():
            return f"GDAL's RPC transformer failed at {int((~gk).sum())} checked nodes at {hk:.1f} m", info
        worst = max(worst, float(np.hypot(*(mine - g).T).max()))
    info["node_check_max_px"] = worst
    if not worst <= NODE_AGREEMENT_PX:
        return (
            f"RPC Ortho's evaluation differed from GDAL's transformer by {worst:.2g} px "
            f"(> {NODE_AGREEMENT_PX:g} px) at {len(idx)} checked nodes"
        ), info
    return "", info


def gdal_nodes(
    plan: OrthoPlan,
    src_ds: gdal.Dataset,
    pts: np.ndarray,
    node_h: np.ndarray,
    shape: tuple[int, int],
    centre: float,
    scale: float,
    tk: np.ndarray,
) -> np.ndarray:
    """(n, 4) col, row (NaN where GDAL's transform fails), ∂col/∂h, ∂row/∂h at the nodes by
    GDAL's transformers: the exact one at every node, the RPC one at the Chebyshev heights
    ``centre + scale·tk`` on every second node (F's coefficients in h are smooth in x, y: linear
    in between), ∂F/∂h the interpolating polynomial's derivative at the node's height."""
    ny, nx = shape
    heights = len(tk)
    exact, ok = _batched(_output_transformer(plan, src_ds), pts, 0.15, 0.35)
    dst = gdal.GetDriverByName("MEM").Create("", 1, 1, 1, gdal.GDT_Byte)
    dst.SetGeoTransform(plan.geotransform)
    dst.SetProjection(plan.target_wkt)
    cj, ci = _every_second(ny), _every_second(nx)
    coarse = pts.reshape(ny, nx, 2)[np.ix_(cj, ci)].reshape(-1, 2)
    at_h = np.empty((heights, len(coarse), 2))
    for k, t in enumerate(tk):
        lo, hi = 0.35 + 0.4 * k / heights, 0.35 + 0.4 * (k + 1) / heights
        _planning_tick(lo, "the per-pixel map")
        tr = gdal.Transformer(src_ds, dst, ["METHOD=RPC", f"RPC_HEIGHT={centre + scale * t!r}"])
        at_h[k], _ = _batched(tr, coarse, lo, hi)
    coef = np.tensordot(np.linalg.inv(np.vander(tk, heights, increasing=True)), at_h, axes=1)
    coef = _upsample(coef.reshape(heights, len(cj), len(ci), 2), cj, ci, ny, nx).reshape(heights, -1, 2)
    t_node = (np.where(np.isfinite(node_h), node_h, centre) - centre) / scale
    deriv = sum(k * coef[k] * t_node[:, None] ** (k - 1) for k in range(1, heights)) / scale
    deriv[~np.isfinite(deriv)] = 0.0
    exact[~ok] = np.nan
    return np.column_stack([exact, deriv])
