"""The per-pixel method: the plain command's exact transform at every output pixel, evaluated by us.

The exact map (output pixel → source pixel) that ``gdalwarp -rpc -to RPC_DEM=…`` evaluates at
every pixel is F(x, y, h(x, y)), where

* F — PROJ from the target CRS to WGS 84, then the RPCs at the height h — is smooth in x, y, h;
* h(x, y) is GDAL's bilinear DEM interpolation (``RPC_DEMINTERPOLATION=bilinear``) at the point's
  DEM position, itself a smooth function of (x, y) (PROJ from the target CRS to WGS 84 to the
  DEM's CRS, then the DEM's inverse geotransform).  h has kinks on the DEM's cell-centre lines,
  which in another CRS than the target's are oblique or curved in the output grid.

GDAL's ``-et`` and any regular node lattice interpolate across those kinks.  Here:
* at lattice nodes every ``step_px`` output pixels, the exact source position F(x, y, h) and
  its derivative ∂F/∂h, evaluated by RPC Ortho as GDAL's transformer does (core/ortho/nodes.py:
  PROJ on a coarse lattice, cubic between, checked; the RPC polynomials; ∂F/∂h analytic) and
  checked against GDAL's own transformers at ~2000 nodes to 1e-6 px — else GDAL's transformers
  evaluate them (the plain command's RPC + DEM transformer; ``RPC_HEIGHT`` at three Chebyshev
  heights for ∂F/∂h), the reason in the map's checks and the plan's notes; the node's DEM
  position is PROJ's and its height the DEM window's, exactly as GDAL computes it (cells
  ``⌊u − ½⌋, ⌊u − ½⌋ + 1``, weights ``u − ½ − ⌊u − ½⌋``; checked equal to GDAL's to 1e-10 px);
* a lattice cell whose four nodes lie in one DEM cell (no kink inside: the cell's image in the
  DEM is a parallelogram, the DEM cell convex) gets the exact node positions interpolated
  bilinearly — the map is smooth there;
* in the other cells (~20 % on the bench: 16 px nodes, 133 px DEM cells) every pixel gets h
  exactly (GDAL's bilinear DEM at its own DEM position) and F̂ + ∂F/∂h·(h − ĥ), F̂, ∂F/∂h and ĥ
  bilinear between the nodes: exact where h = ĥ, to second order in h − ĥ elsewhere, so the
  kink is followed wherever it falls.

Why this is exact enough: what remains is the bilinear interpolation of smooth functions, its
error ≈ S²/8 · |∂²| at a lattice cell's centre (S the spacing).  It is measured when the map is
built, at cell centres against GDAL's exact transformer, S lowered until it is ≤
``PIXEL_MAP_TARGET_PX`` (0.01 px, a fifth of the advertised bound), and then on whole sample rows
(:func:`pixel_map_deviation`).  Bench (1:6 000, 0.075 m, 60 m of relief; DEM in EOV, EPSG:4326
or UTM): 0.004–0.007 px at 16 px — ∂F/∂h (up to 1.5 px/m at the edge) changes across a cell
while the terrain climbs — against GDAL's -et 0.05 at 0.12–0.17 px.

The DEM is used as GDAL uses it: the window of it under the output, read into memory.  The
method applies only when GDAL's behaviour is replicated exactly: nearest-neighbour resampling,
no alpha band, a source without nodata or mask, no DEM cell without data in that window, no
constant height for a missing DEM part (:func:`pixel_map_unavailable` says which).  Pixel
convention: GDAL's (corners at integers, centres at ``i + 0.5``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from osgeo import gdal

from . import nodes
from .demedge import dem_heights_gdal
from .inputs import _transform, open_raster
from .pixelblock import block_positions, dem_cells, split_at_block_rows
from .plan import MAX_DEVIATION_PX, OrthoPlan
from .progress import _planning_stage, _planning_tick
from .verify import (
    _deviation_stats,
    _exact_rows,
    _output_transformer,
    _sample_ys,
    deviation_acceptable,
    shared_output_transformer,
)

PIXEL_MAP_STEP_PX = 16
"""First lattice node spacing (output px) of the smooth maps (F and the DEM position); halved
(to at least ``PIXEL_MAP_MIN_STEP_PX``) until the interpolation error measured at the lattice-cell
centres is ≤ ``PIXEL_MAP_TARGET_PX``."""
PIXEL_MAP_MIN_STEP_PX = 8
PIXEL_MAP_TARGET_PX = 0.01
"""The interpolation's own budget (source px), a fifth of MAX_DEVIATION_PX: nearest neighbour
picks the same source pixel as the exact transform except within this of a pixel edge."""
PIXEL_MAP_HEIGHTS = 3
"""Heights h_k at which F is evaluated at every node, for ∂F/∂h (the derivative of the
interpolating polynomial of degree one less)."""
PIXEL_MAP_SAMPLE_POINTS = 100_000
"""Exact transforms on whole rows verifying it (≥ 16 rows): its error is smooth, measured where it
is largest (cell centres), not the erratic error of GDAL's -et that needs SAMPLE_POINTS."""
PIXEL_MAP_MAX_DEM_CELLS = 64_000_000
"""Largest DEM window read into memory (cells; float64: 512 MB)."""
CELL_CHECK_POINTS = 4000
"""Lattice-cell centres at which the interpolation is checked against GDAL's exact transformer."""
CELL_CHECK_ROWS = 16
"""Rows of lattice cells they lie on (spread over the grid)."""
_OUTSIDE = -1e7


@dataclass
class PixelMap:
    """The exact transform and its height derivative at the lattice nodes, and the DEM window:
    everything :meth:`coords` needs.  Node (i, j) sits at the output pixel centre
    (``i·step_px + 0.5``, ``j·step_px + 0.5``).  Fields (ny, nx): ``col``/``row`` the exact source
    position F(x, y, h(x, y)) of the node (GDAL's transformer), ``dcol``/``drow`` ∂F/∂h there
    (px per m), ``h`` the DEM height at the node, ``u``/``v`` its DEM position (corner
    convention, window-relative)."""

    step_px: int
    nx: int
    ny: int
    fields: dict  # name → (ny, nx) float64
    dem: np.ndarray  # (rows, cols) the DEM window, float64
    source_size: tuple[int, int]
    heights: int = PIXEL_MAP_HEIGHTS
    kinked: np.ndarray | None = None  # (ny − 1, nx − 1) bool: a DEM kink (or no DEM) in the cell
    off_dem: np.ndarray | None = None  # (ny − 1, nx − 1) bool: a node of the cell is off the DEM
    # (or in its outer band)
    dem_edges: tuple | None = None  # the DEM raster's (left, top, right, bottom) in window
    # coordinates (None: the window is the whole raster)
    checks: dict = field(default_factory=dict)  # what was measured when built

    @property
    def nodes(self) -> int:
        return int(self.nx * self.ny)

    def coords(self, x0: int, y0: int, w: int, h: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Source (column, row) at the pixel centres of the output block [x0, x0 + w) ×
        [y0, y0 + h), and where the transform succeeds (the DEM has the point), GDAL's
        corner convention, as GDAL's exact transformer gives them: the positions the warp uses
        (:func:`~core.ortho.pixelblock.block_positions`, the same arithmetic), made absolute.

        In a lattice cell inside one DEM cell the map is smooth: the exact node values are
        interpolated bilinearly.  In a cell that a DEM cell-centre line crosses (``kinked``),
        every pixel gets GDAL's bilinear DEM height and the correction ∂F/∂h·(h − ĥ)."""
        col = np.empty((h, w))
        row = np.empty((h, w))
        ok = np.ones((h, w), dtype=bool)
        for by, bh in split_at_block_rows(y0, h):
            c, r, cref, rref, valid = block_positions(self, x0, by, w, bh)
            at = slice(by - y0, by - y0 + bh)
            col[at] = c
            col[at] += cref
            row[at] = r
            row[at] += rref
            if valid is not None:
                ok[at] = valid
        return col, row, ok

    def coords_at(self, xs: np.ndarray, y: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`coords` at the pixels ``xs`` (indices) of output row ``y``: the same arithmetic."""
        x0 = int(xs.min())
        col, row, ok = self.coords(x0, int(y), int(xs.max()) - x0 + 1, 1)
        return col[0, xs - x0], row[0, xs - x0], ok[0, xs - x0]

    @property
    def _dem_cells(self) -> tuple[np.ndarray, ...]:
        """GDAL's bilinear DEM per cell of the window (pixelblock.dem_cells)."""
        cached = getattr(self, "_dem_cells_cache", None)
        if cached is None:
            cached = self._dem_cells_cache = dem_cells(self.dem)
        return cached


def _chebyshev_heights(lo: float, hi: float, k: int) -> tuple[float, float, np.ndarray]:
    centre, scale = 0.5 * (lo + hi), max(0.5 * (hi - lo), 1.0) * 1.02
    return centre, scale, np.cos((2 * np.arange(k) + 1) * math.pi / (2 * k))


def _dem_path(plan: OrthoPlan) -> str:
    for o in plan.transformer_options:
        if o.startswith("RPC_DEM="):
            return o[len("RPC_DEM=") :]
    raise ValueError("the plan has no RPC_DEM")


def pixel_map_unavailable(plan: OrthoPlan, src_ds: gdal.Dataset) -> str:
    """Why the per-pixel method cannot be used for this plan ("" when it can): it resamples by
    nearest neighbour and replicates only what it can replicate exactly."""
    if plan.resampling != "near":
        return (
            f"the resampling is {plan.resampling}: the per-pixel method resamples by nearest neighbour only"
        )
    if plan.alpha:
        return "an alpha band was asked: the per-pixel method writes nodata values only"
    if any(o.startswith("RPC_DEM_MISSING_VALUE=") for o in plan.transformer_options):
        return "a constant height fills a missing DEM part: the per-pixel method needs the DEM everywhere"
    for b in range(1, src_ds.RasterCount + 1):
        band = src_ds.GetRasterBand(b)
        if band.GetColorInterpretation() == gdal.GCI_AlphaBand:
            return "the source has an alpha band: the per-pixel method copies data bands only"
        if band.GetNoDataValue() is not None or band.GetMaskFlags() != gdal.GMF_ALL_VALID:
            return "the source has nodata values or a mask: the per-pixel method copies every pixel"
    return ""


def _node_positions(plan: OrthoPlan, step: int) -> tuple[int, int, np.ndarray]:
    w, h = plan.size
    nx = max(2, math.ceil((w - 1) / step) + 1)
    ny = max(2, math.ceil((h - 1) / step) + 1)
    gx, gy = np.meshgrid(np.arange(nx) * step + 0.5, np.arange(ny) * step + 0.5)
    return nx, ny, np.column_stack([gx.ravel(), gy.ravel()])


def _dem_window(dem_ds: gdal.Dataset, uv: np.ndarray) -> tuple[int, int, np.ndarray] | str:
    """(c0, r0, heights) of the DEM window the nodes' positions need (one cell of margin),
    or why it cannot be used."""
    good = np.isfinite(uv).all(axis=1)
    if not good.any():
        return "the output grid does not fall on the DEM"
    u, v = uv[good, 0], uv[good, 1]
    xs, ys = dem_ds.RasterXSize, dem_ds.RasterYSize
    c0 = int(max(0, math.floor(u.min() - 0.5) - 1))
    c1 = int(min(xs, math.floor(u.max() - 0.5) + 3))
    r0 = int(max(0, math.floor(v.min() - 0.5) - 1))
    r1 = int(min(ys, math.floor(v.max() - 0.5) + 3))
    if c1 - c0 < 2 or r1 - r0 < 2:
        return "the output grid does not fall on the DEM"
    if (c1 - c0) * (r1 - r0) > PIXEL_MAP_MAX_DEM_CELLS:
        return f"the DEM window under the output is {c1 - c0} × {r1 - r0} cells (too many to hold)"
    band = dem_ds.GetRasterBand(1)
    z = band.ReadAsArray(c0, r0, c1 - c0, r1 - r0)
    if z is None:
        return f"the DEM cannot be read: {gdal.GetLastErrorMsg()}"
    z = z.astype(float)
    nodata = band.GetNoDataValue()
    bad = ~np.isfinite(z)
    if nodata is not None:
        bad |= z == nodata
    if bad.any():
        return (
            f"the DEM has {int(bad.sum())} cells without data under the output (GDAL's handling of "
            "them is not replicated by the per-pixel method)"
        )
    return c0, r0, z


def build_pixel_map(
    plan: OrthoPlan, src_ds: gdal.Dataset, step_px: int = PIXEL_MAP_STEP_PX, heights: int = PIXEL_MAP_HEIGHTS
) -> PixelMap | str:
    """The :class:`PixelMap` of the plan, or why it cannot be built: at the lattice nodes, the
    DEM position (PROJ), the height (GDAL's bilinear DEM, replicated), the exact source position
    F(x, y, h) and its derivative in h: by RPC Ortho's evaluation (core/ortho/nodes.py) when it
    replicates GDAL's and agrees with GDAL's transformers at the check nodes, else by GDAL's
    transformers (the plain command's RPC + DEM one; the RPC one at ``heights`` Chebyshev heights
    over the DEM's range for ∂F/∂h).  ``checks`` holds which, why, and the error measured at
    lattice-cell centres against GDAL's exact transformer."""
    dem_ds = open_raster(_dem_path(plan), "DEM")
    nx, ny, pts = _node_positions(plan, step_px)
    _planning_tick(0.05, "the per-pixel map")
    geo, proj_info = nodes.node_geodesy(plan, dem_ds, nx, ny, step_px)
    uv = geo[:, 2:]
    win = _dem_window(dem_ds, uv)
    if isinstance(win, str):
        return win
    c0, r0, z = win
    uv = uv - np.array([c0, r0], dtype=float)
    uv[~np.isfinite(uv).all(axis=1)] = _OUTSIDE
    fields = {"u": uv[:, 0].reshape(ny, nx), "v": uv[:, 1].reshape(ny, nx)}
    pm = PixelMap(int(step_px), nx, ny, fields, z, (src_ds.RasterXSize, src_ds.RasterYSize), heights)
    pm.dem_edges = (-c0, -r0, dem_ds.RasterXSize - c0, dem_ds.RasterYSize - r0)
    node_h, node_inside = _node_heights(pm)
    centre, scale, tk = _chebyshev_heights(float(z.min()), float(z.max()), heights)
    why = nodes.own_evaluation_unavailable(plan, dem_ds)
    rpc = None if why else nodes.rpc_model(src_ds)
    if isinstance(rpc, str):
        why = rpc
    if not why:
        values = nodes.own_nodes(rpc, geo, node_h, centre, plan.threads)
        size = (dem_ds.RasterXSize, dem_ds.RasterYSize)
        proj_info["dem_edge_nodes"] = nodes.take_dem_edge_from_gdal(
            plan, src_ds, pts, geo, node_h, size, values
        )
        why, check = nodes.check_against_gdal(
            plan, src_ds, rpc, pts, geo, values, (centre + scale,), (ny, nx)
        )
        proj_info.update(check)
    if why:
        values = nodes.gdal_nodes(plan, src_ds, pts, node_h, (ny, nx), centre, scale, tk)
    else:
        node_h = _virtual_heights(pm, rpc, geo, node_h, values)
    ok = np.isfinite(values[:, :2]).all(axis=1)
    values[~ok, :2] = _OUTSIDE
    fields.update(
        col=values[:, 0].reshape(ny, nx),
        row=values[:, 1].reshape(ny, nx),
        dcol=values[:, 2].reshape(ny, nx),
        drow=values[:, 3].reshape(ny, nx),
        h=np.where(np.isfinite(node_h), node_h, centre).reshape(ny, nx),
    )
    pm.kinked = _kinked_cells(pm, node_inside, ok)
    off = ~node_inside.reshape(ny, nx)
    pm.off_dem = off[:-1, :-1] | off[:-1, 1:] | off[1:, :-1] | off[1:, 1:]
    _planning_tick(0.75, "the per-pixel map")
    pm.checks = {
        **proj_info,
        "node_evaluation": "GDAL's transformers" if why else "RPC Ortho",
        "node_reason": why,
        "heights": heights,
        **_cell_centre_check(plan, src_ds, pm),
    }
    return pm


def _virtual_heights(
    pm: PixelMap, rpc, geo: np.ndarray, node_h: np.ndarray, values: np.ndarray
) -> np.ndarray:
    """At the nodes where GDAL has no DEM height (off the DEM, its edge rules included) but PROJ
    placed the node: a height for interpolation only, the DEM cell nearest to the node (its
    index clamped to the window), and F there (RPC Ortho's evaluation) in ``values``.  F is
    smooth in x, y and h whatever the DEM, so a lattice cell across the DEM's edge interpolates F
    from these and corrects every pixel with a DEM height to it (∂F/∂h·(h − ĥ), ĥ close to h:
    the nearest cell's height); the pixels without one stay invalid (their own DEM rule).
    Returns the node heights with those filled in."""
    off = ~np.isfinite(node_h) & np.isfinite(geo[:, :4]).all(axis=1)
    if not off.any():
        return node_h
    rows_d, cols_d = pm.dem.shape
    iu = np.clip(np.floor(pm.fields["u"].ravel()[off]), 0, cols_d - 1)  # window coordinates
    iv = np.clip(np.floor(pm.fields["v"].ravel()[off]), 0, rows_d - 1)
    hv = pm.dem[iv.astype(np.int64), iu.astype(np.int64)]
    values[off] = nodes.rpc_pixel(rpc, geo[off, 0], geo[off, 1], hv)
    filled = node_h.copy()
    filled[off] = hv
    return filled


def _kinked_cells(pm: PixelMap, node_inside: np.ndarray, exact_ok: np.ndarray) -> np.ndarray:
    """Lattice cells whose four nodes do not all lie in one DEM cell (between the same DEM
    cell-centre lines), or where a node is outside the window's cell centres (off the DEM or
    in its outer band, where GDAL's edge rules apply) or its exact transform fails.  The
    others lie wholly in one DEM cell (the cell's image in the DEM is a parallelogram, the
    DEM cell convex), where GDAL's bilinear DEM — and so the map — is smooth."""
    iu = np.floor(pm.fields["u"] - 0.5)
    iv = np.floor(pm.fields["v"] - 0.5)
    bad = ~(node_inside & exact_ok).reshape(pm.ny, pm.nx)
    kinked = np.zeros((pm.ny - 1, pm.nx - 1), dtype=bool)
    for q in (iu, iv, bad):
        kinked |= q[:-1, :-1] != q[:-1, 1:]
        kinked |= q[:-1, :-1] != q[1:, :-1]
        kinked |= q[:-1, :-1] != q[1:, 1:]
    return kinked | bad[:-1, :-1]


def _node_heights(pm: PixelMap) -> tuple[np.ndarray, np.ndarray]:
    """GDAL's DEM height at every node (NaN where GDAL has none), its edge rules included
    (core/ortho/demedge.py), and where the node lies between the window's cell centres (where
    :meth:`PixelMap.coords` may interpolate; elsewhere every pixel of the node's cells gets
    GDAL's rule)."""
    return dem_heights_gdal(pm.dem, pm.fields["u"].ravel(), pm.fields["v"].ravel(), pm.dem_edges)


def _cell_centre_check(plan: OrthoPlan, src_ds: gdal.Dataset, pm: PixelMap) -> dict:
    """Ours against GDAL's exact transformer at (at least CELL_CHECK_POINTS) lattice-cell centres,
    where bilinear interpolation errs most: max and RMS (source px) over those inside the source.
    The cells: on CELL_CHECK_ROWS rows of cells spread over the grid, equally spaced along each
    (a request costs per row: 63 rows of 63 cells took 0.18 s at 6000 × 5700, 16 rows of all 374 0.05 s)."""
    n_rows = min(pm.ny - 1, CELL_CHECK_ROWS)
    every = max(1, (pm.nx - 1) * n_rows // CELL_CHECK_POINTS)
    w, h = plan.size
    xs = np.minimum(np.arange(0, pm.nx - 1, every) * pm.step_px + pm.step_px // 2, w - 1)
    cells_y = np.unique(np.round(np.linspace(0, pm.ny - 2, n_rows)).astype(int))
    ys = np.minimum(cells_y * pm.step_px + pm.step_px // 2, h - 1)
    gx, gy = np.meshgrid(xs, ys)
    pts = np.column_stack([gx.ravel(), gy.ravel()]) + 0.5
    exact, ok = _transform(_output_transformer(plan, src_ds), 1, pts)
    ours = np.concatenate([np.column_stack(pm.coords_at(xs, y)) for y in ys])
    inside = _inside(exact, ok, pm.source_size)
    valid = ours[:, 2] > 0
    both = inside & valid
    d = np.hypot(ours[both, 0] - exact[both, 0], ours[both, 1] - exact[both, 1])
    return {
        "cell_centres": int(both.sum()),
        "cell_centre_max_px": float(d.max()) if d.size else 0.0,
        "cell_centre_rms_px": float(np.sqrt((d**2).mean())) if d.size else 0.0,
        "validity_mismatches": int((inside & ~valid).sum()),
    }


def _inside(exact: np.ndarray, ok: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    inside = ok & (exact[:, 0] >= 0) & (exact[:, 1] >= 0)
    return inside & (exact[:, 0] <= size[0]) & (exact[:, 1] <= size[1])


def pixel_map_deviation(plan: OrthoPlan, rows_data) -> dict:
    """Ours against GDAL's exact transformer at every pixel centre of the sample rows
    (:func:`_exact_rows`): the statistics of :func:`_deviation_stats` plus ``mismatches``,
    pixels inside the source for one and not transformed by the other, either way (must be 0)."""
    pm = plan.pixel_map
    w, h = plan.size
    parts, mismatches = [], 0
    for i, (y, (exact, _ok, inside)) in enumerate(zip(_sample_ys(h, len(rows_data)), rows_data)):
        _planning_tick(i / max(len(rows_data), 1), "verifying the geometry")
        col, row, ok = pm.coords(0, int(y), w, 1)
        col, row, ok = col[0], row[0], ok[0]
        sw, sh = pm.source_size
        ours_inside = ok & (col >= 0) & (row >= 0) & (col < sw) & (row < sh)
        mismatches += int((inside & ~ok).sum()) + int((ours_inside & ~_ok).sum())
        m = inside & ok
        parts.append(np.hypot(col[m] - exact[m, 0], row[m] - exact[m, 1]))
    dev = {
        "method": "per-pixel",
        "step_px": pm.step_px,
        "nodes": pm.nodes,
        **pm.checks,
        **_deviation_stats(parts, len(rows_data), 0.0),
    }
    dev["mismatches"] = mismatches
    if mismatches:
        dev["max_px"] = math.inf
    return dev


def pixel_map_bound_text(dev: dict) -> str:
    """The measured bound in words, for the plan's reason and notes."""
    return (
        f"max {dev['max_px']:.5f} px on {dev['rows']} whole rows and {dev['cell_centre_max_px']:.5f} px "
        f"at {dev['cell_centres']} lattice-cell centres ≤ {MAX_DEVIATION_PX:g} px (nodes every "
        f"{dev['step_px']} px, {node_evaluation_text(dev)})"
    )


def node_evaluation_text(checks: dict) -> str:
    """Who evaluated the nodes, in words: RPC Ortho (and its agreement with GDAL's transformer),
    or GDAL's transformers and why."""
    if checks.get("node_evaluation") == "RPC Ortho":
        return (
            f"evaluated by RPC Ortho, equal to GDAL's transformer to {checks['node_check_max_px']:.1g} px "
            f"at {checks['node_check_points']} check nodes"
        )
    heights = checks.get("heights", PIXEL_MAP_HEIGHTS)
    return f"GDAL's transformer at {heights} heights because {checks['node_reason']}"


def _adaptive_pixel_map(plan: OrthoPlan, src_ds: gdal.Dataset) -> PixelMap | str:
    """:func:`build_pixel_map` from PIXEL_MAP_STEP_PX, the spacing lowered (the error goes with
    its square) until the cell-centre error is ≤ PIXEL_MAP_TARGET_PX or the spacing is
    PIXEL_MAP_MIN_STEP_PX."""
    step = PIXEL_MAP_STEP_PX
    while True:
        pm = build_pixel_map(plan, src_ds, step)
        if isinstance(pm, str):
            return pm
        err = pm.checks["cell_centre_max_px"]
        if err <= PIXEL_MAP_TARGET_PX or step <= PIXEL_MAP_MIN_STEP_PX:
            return pm
        want = step * math.sqrt(PIXEL_MAP_TARGET_PX / err)
        step = max(PIXEL_MAP_MIN_STEP_PX, min(step // 2, 2 ** int(math.floor(math.log2(max(want, 1.0))))))


def choose_pixel_map(
    plan: OrthoPlan,
    src_ds: gdal.Dataset,
    max_deviation_px: float = MAX_DEVIATION_PX,
    rows: int | None = None,
) -> bool:
    """Try the per-pixel method: build the map, measure it (lattice-cell centres and whole sample
    rows against GDAL's exact transformer) and keep it in the plan when the maximum passes
    :func:`deviation_acceptable` with no pixel transformed by one and not the other.  Either way
    ``plan.method_reason`` says why."""
    with shared_output_transformer():  # one exact transformer for the nodes' check, cells and rows
        return _choose_pixel_map(plan, src_ds, max_deviation_px, rows)


def _choose_pixel_map(
    plan: OrthoPlan, src_ds: gdal.Dataset, max_deviation_px: float, rows: int | None
) -> bool:
    why = pixel_map_unavailable(plan, src_ds)
    if why:
        plan.method_reason = why
        return False
    with _planning_stage(0.0, 0.4):
        pm = _adaptive_pixel_map(plan, src_ds)
    if isinstance(pm, str):
        plan.method_reason = pm
        return False
    plan.pixel_map = pm
    plan.verifications += 1
    with _planning_stage(0.4, 0.9):
        w, h = plan.size
        n = rows or int(min(h, max(16, PIXEL_MAP_SAMPLE_POINTS // w)))
        rows_data = _exact_rows(plan, src_ds, n)  # not shared: the -et needs SAMPLE_POINTS
    with _planning_stage(0.9, 1.0):
        dev = pixel_map_deviation(plan, rows_data)
    worst = max(dev["max_px"], dev["cell_centre_max_px"])
    if deviation_acceptable({"max_px": worst}, max_deviation_px) and not dev["validity_mismatches"]:
        plan.deviation = dev
        plan.error_threshold_px = 0.0
        plan.method_reason = "the per-pixel exact positions verified at " + pixel_map_bound_text(dev)
        return True
    plan.pixel_map = None
    problems = []
    if dev["mismatches"] or dev["validity_mismatches"]:
        problems.append(
            f"{dev['mismatches'] + dev['validity_mismatches']} pixels transformed by GDAL and not by it "
            "or the reverse"
        )
    if not deviation_acceptable({"max_px": worst}, max_deviation_px):
        problems.append(f"max {worst:.4f} px > {max_deviation_px:g} px")
    plan.method_reason = "the per-pixel exact positions did not verify (" + "; ".join(problems) + ")"
    return False
