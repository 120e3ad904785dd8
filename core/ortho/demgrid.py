"""The DEM grid: exact nodes on the DEM's cell lines, bilinear in between (the default method).

Used when the DEM is a north-up grid in the target CRS (:func:`choose_dem_grid`).  GDAL
interpolates the DEM bilinearly, so the output → source mapping is smooth inside each DEM cell
and has kinks on the lines through the DEM cell centres.  The exact transform (GDAL's own RPC
transformer, as the plain command uses it) is evaluated at nodes on those lines, each cell split
into equal parts of ≤ 20 output px (:class:`DemGrid`), and handed to gdalwarp as the *output's*
geolocation arrays (``-to SRC_METHOD=NO_GEOTRANSFORM -to DST_METHOD=GEOLOC_ARRAY``), which it
interpolates bilinearly: the kinks fall on node lines, so the deviation is a few thousandths of
a pixel (bench: 0.0024 px) for ~1 exact transform per 360 pixels.
"""

from __future__ import annotations

import math
import tempfile
import uuid

import numpy as np
from osgeo import gdal, osr

from ..errors import RpcError
from .inputs import _dem_srs, _srs, _transform, open_raster
from .plan import MAX_DEVIATION_PX, DemGrid, GridLayout, OrthoPlan
from .progress import _planning_stage, _planning_tick
from .verify import (
    ET_TREND_MARGIN,
    _deviation_stats,
    _exact_rows,
    _output_transformer,
    _sample_ys,
    deviation_acceptable,
    sample_rows,
)

GRID_STEP_LADDER_PX = (20.0, 10.0, 5.0)
"""Largest node spacing (output px) tried first; the DEM cell is split into equal parts."""
GRID_MAX_NODES = 20_000_000
NODE_BATCH_POINTS = 20_000
"""Exact node transforms per GDAL call in :func:`compute_dem_grid`: about 1 s on a loaded
2-core machine (≈ 50 µs per RPC + DEM transform), so progress moves and a cancel is seen
within that (200 000 per call took 1.6 s for a 3000 px output, ~13 s at full size)."""


def _same_horizontal_crs(a: osr.SpatialReference, b: osr.SpatialReference) -> bool:
    a2, b2 = a.Clone(), b.Clone()
    for x in (a2, b2):
        if x.IsCompound():
            x.StripVertical()
    return bool(a2.IsSame(b2))


def dem_grid_layout(plan: OrthoPlan, dem_ds: gdal.Dataset, step_px: float) -> GridLayout | None:
    """Node lines on the DEM cell-centre lines of a north-up DEM in the target CRS, each
    DEM cell split into equal parts of at most ``step_px`` output pixels; None when the DEM
    lines are not straight lines of the output grid (another CRS, a rotated DEM) or the
    nodes would be too many (a DEM much finer than the output): :func:`dem_grid_candidates`
    says why."""
    return _dem_grid_layout(plan, dem_ds, step_px)[0]


def _dem_grid_layout(plan: OrthoPlan, dem_ds: gdal.Dataset, step_px: float) -> tuple[GridLayout | None, str]:
    """:func:`dem_grid_layout` and, when it is None, the true reason (for the log)."""
    dgt = dem_ds.GetGeoTransform(can_return_null=True)
    if not dgt or dgt[2] != 0.0 or dgt[4] != 0.0:
        return None, (
            "the DEM's geotransform is rotated (not north-up), so its cell lines are not lines of "
            "the output grid"
        )
    target = _srs(plan.target_wkt)
    dem_srs = _dem_srs(dem_ds)
    if not _same_horizontal_crs(dem_srs, target):
        return None, (
            f"the DEM is in another CRS ({_crs_name(dem_srs)}) than the target ({_crs_name(target)}), "
            "so its cell lines are not lines of the output grid"
        )
    gt = plan.geotransform
    res = plan.resolution_m
    w, h = plan.size

    def axis(origin_dst: float, origin_dem: float, cell_dem: float, sign: float):
        cell_px = abs(cell_dem) / res
        step = cell_px / max(1, math.ceil(cell_px / step_px - 1e-9))  # the cell in equal parts
        centre = sign * (origin_dem + 0.5 * cell_dem - origin_dst) / res  # a DEM centre line, output px
        return centre - math.ceil(centre / step) * step, step  # first node line ≤ 0

    xoff, xstep = axis(gt[0], dgt[0], dgt[1], 1.0)
    yoff, ystep = axis(gt[3], dgt[3], dgt[5], -1.0)
    if min(xstep, ystep) < 2.0:
        return None, (
            f"the DEM's cells are {abs(dgt[1]) / res:.2f} × {abs(dgt[5]) / res:.2f} output px, under "
            "2 px: nodes on its cell lines would not save exact transforms"
        )
    nx = math.ceil((w - xoff) / xstep) + 1
    ny = math.ceil((h - yoff) / ystep) + 1
    if nx * ny > GRID_MAX_NODES:
        return None, f"nodes on the DEM's cell lines would be {nx * ny} (more than {GRID_MAX_NODES})"
    return GridLayout(xoff, yoff, xstep, ystep, nx, ny), ""


def _crs_name(srs: osr.SpatialReference) -> str:
    """EPSG:n when the CRS has a code, else its name."""
    auth, code = srs.GetAuthorityName(None), srs.GetAuthorityCode(None)
    if auth and code:
        return f"{auth}:{code}"
    return srs.GetName() or "unnamed CRS"


def dem_grid_candidates(plan: OrthoPlan, dem_ds: gdal.Dataset) -> tuple[list[GridLayout], str]:
    """The distinct layouts of GRID_STEP_LADDER_PX, coarsest first (spacings that split the
    DEM cell into the same parts give the same layout, computed once), and why there are
    none ("" when there are)."""
    layouts: list[GridLayout] = []
    for step in GRID_STEP_LADDER_PX:
        layout, why = _dem_grid_layout(plan, dem_ds, step)
        if layout is None:
            return layouts, ("" if layouts else why)
        if layout not in layouts:
            layouts.append(layout)
    return layouts, ""


def compute_dem_grid(plan: OrthoPlan, src_ds: gdal.Dataset, layout: GridLayout) -> DemGrid:
    """The exact transform (GDAL's RPC transformer with the plan's options, as the plain
    command uses it) at every node of ``layout``."""
    tr = _output_transformer(plan, src_ds)
    xs = layout.x_offset_px + np.arange(layout.nx) * layout.x_step_px
    cols = np.empty((layout.ny, layout.nx))
    rows = np.empty((layout.ny, layout.nx))
    batch = max(1, NODE_BATCH_POINTS // layout.nx)  # one batch ≈ 1 s at most: cancel and progress between
    for j0 in range(0, layout.ny, batch):
        _planning_tick(j0 / layout.ny, "computing the exact nodes")
        js = np.arange(j0, min(j0 + batch, layout.ny))
        gx, gy = np.meshgrid(xs, layout.y_offset_px + js * layout.y_step_px)
        out, ok = _transform(tr, 1, np.column_stack([gx.ravel(), gy.ravel()]))
        out[~ok] = -1e7
        cols[js] = out[:, 0].reshape(len(js), layout.nx)
        rows[js] = out[:, 1].reshape(len(js), layout.nx)
    return DemGrid(layout, cols, rows)


class _GridWarpSetup:
    """The in-memory pieces of a DEM-grid warp: the node arrays as a 2-band Float64 raster,
    a copy of the source without georeferencing (VRT) and, for :meth:`transformer`, a
    pixel-less destination carrying the GEOLOCATION metadata.  Use as a context manager: the
    /vsimem files are removed on exit."""

    TRANSFORMER_OPTIONS = ("SRC_METHOD=NO_GEOTRANSFORM", "DST_METHOD=GEOLOC_ARRAY")

    def __init__(self, plan: OrthoPlan):
        if plan.grid is None:
            raise RpcError("the plan has no DEM grid")
        self.plan = plan
        tag = uuid.uuid4().hex[:12]
        self.geoloc_path = f"/vsimem/rpcortho_{tag}_geoloc.tif"
        self.source_path = f"/vsimem/rpcortho_{tag}_source.vrt"

    def __enter__(self) -> _GridWarpSetup:
        # GDAL builds the geolocation backmap with GDALFillNodata, whose GTiff work files
        # (_<pid>_<n>fill_*_work.tif) go to CPL_TMPDIR, else the current directory (the user's
        # folder under QGIS, the checkout under the tests), where a killed run left them.  The
        # warper's worker threads build their own backmaps, so a thread-local option is not
        # enough: unless the user set CPL_TMPDIR, it is set (process-wide, and left so) to the
        # system's temporary folder.
        if not gdal.GetConfigOption("CPL_TMPDIR"):
            gdal.SetConfigOption("CPL_TMPDIR", tempfile.gettempdir())
        try:
            return self._enter()
        except BaseException:
            self.__exit__()
            raise

    def _enter(self) -> _GridWarpSetup:
        g = self.plan.grid
        ny, nx = g.cols.shape
        geo = gdal.GetDriverByName("GTiff").Create(self.geoloc_path, nx, ny, 2, gdal.GDT_Float64)
        if geo is None:
            raise RpcError(f"GDAL cannot hold the DEM-grid nodes in memory: {gdal.GetLastErrorMsg()}")
        if geo.GetRasterBand(1).WriteArray(g.cols) != 0 or geo.GetRasterBand(2).WriteArray(g.rows) != 0:
            raise RpcError(f"GDAL cannot hold the DEM-grid nodes in memory: {gdal.GetLastErrorMsg()}")
        geo = None
        src = gdal.Translate(self.source_path, self.plan.source_path, format="VRT")
        if src is None:
            raise RpcError(f"GDAL cannot read {self.plan.source_path!r}: {gdal.GetLastErrorMsg()}")
        src.SetMetadata({}, "RPC")
        src.SetProjection("")
        src = None
        return self

    def __exit__(self, *exc) -> None:
        for p in (self.geoloc_path, self.source_path):
            gdal.Unlink(p)

    @property
    def metadata(self) -> dict:
        return self.plan.grid.geolocation_metadata(self.geoloc_path)

    def transformer(self) -> gdal.Transformer:
        """The transformer the warp uses (destination → source through the node arrays)."""
        w, h = self.plan.size
        dst = gdal.GetDriverByName("VRT").Create("", w, h, 1, gdal.GDT_Byte)  # no pixel buffer
        dst.SetGeoTransform(self.plan.geotransform)
        dst.SetProjection(self.plan.target_wkt)
        dst.SetMetadata(self.metadata, "GEOLOCATION")
        self._dst = dst
        tr = gdal.Transformer(gdal.Open(self.source_path), dst, list(self.TRANSFORMER_OPTIONS))
        if tr is None:
            raise RpcError(f"GDAL cannot build the DEM-grid transformer: {gdal.GetLastErrorMsg()}")
        return tr


def grid_deviation(plan: OrthoPlan, src_ds: gdal.Dataset | None = None, rows: int | None = None) -> dict:
    """Measured deviation (source px) of the DEM-grid transformer the warp uses from the exact
    transformer, at every pixel centre of ``rows`` output rows; pixels outside the source do
    not count."""
    src_ds = src_ds or open_raster(plan.source_path)
    return _grid_deviation(plan, _exact_rows(plan, src_ds, rows or sample_rows(plan)))


def _grid_deviation(plan: OrthoPlan, rows_data) -> dict:
    """:func:`grid_deviation` on the rows of :func:`_exact_rows` already computed."""
    w, h = plan.size
    xs = np.arange(w) + 0.5
    parts = []
    with _GridWarpSetup(plan) as setup:
        tr = setup.transformer()
        for i, (y, (exact, _ok, inside)) in enumerate(zip(_sample_ys(h, len(rows_data)), rows_data)):
            _planning_tick(i / max(len(rows_data), 1), "verifying the geometry")
            ours, ok2 = _transform(tr, 1, np.column_stack([xs, np.full(w, y)]))
            m = inside & ok2
            parts.append(np.hypot(*(ours[m] - exact[m]).T))
    g = plan.grid
    return {
        "method": "dem-grid",
        "grid_step_px": [g.layout.x_step_px, g.layout.y_step_px],
        "nodes": g.nodes,
        **_deviation_stats(parts, len(rows_data), 0.0),
    }


def choose_dem_grid(
    plan: OrthoPlan,
    src_ds: gdal.Dataset,
    dem_ds: gdal.Dataset,
    max_deviation_px: float = MAX_DEVIATION_PX,
    rows: int | None = None,
    cache: dict | None = None,
) -> bool:
    """Try the DEM-grid method with the distinct layouts of ``GRID_STEP_LADDER_PX``
    (:func:`dem_grid_candidates`); the first whose measured deviation passes
    :func:`deviation_acceptable` (maximum ≤ ``max_deviation_px`` on the sampled rows, the one
    threshold) is kept in the plan with its deviation and True is returned.  Either way
    ``plan.method_reason`` says why.  The exact sample rows go to ``cache["rows"]`` so the
    fallback (:func:`choose_error_threshold`) does not compute them again."""
    cache = {} if cache is None else cache
    layouts, why = dem_grid_candidates(plan, dem_ds)
    if not layouts:
        plan.grid = None
        plan.method_reason = why
        return False
    tried = []
    for k, layout in enumerate(layouts):
        lo, hi = k / len(layouts), (k + 1) / len(layouts)
        with _planning_stage(lo, lo + 0.3 * (hi - lo)):
            plan.grid = compute_dem_grid(plan, src_ds, layout)
        plan.error_threshold_px = 0.0
        with _planning_stage(lo + 0.3 * (hi - lo), lo + 0.8 * (hi - lo)):
            if cache.get("rows") is None:
                cache["rows"] = _exact_rows(plan, src_ds, rows or sample_rows(plan))
        with _planning_stage(lo + 0.8 * (hi - lo), hi):
            dev = _grid_deviation(plan, cache["rows"])
        if deviation_acceptable(dev, max_deviation_px):
            plan.deviation = dev
            plan.method_reason = (
                f"the DEM is a north-up grid in the target CRS and the nodes on its cell lines "
                f"(every {layout.x_step_px:.2f} × {layout.y_step_px:.2f} output px) verified at max "
                f"{dev['max_px']:.4f} px ≤ {max_deviation_px:g} px"
            )
            return True
        tried.append(f"{dev['max_px']:.4f} px every {layout.x_step_px:.2f} px")
        if k + 1 < len(layouts):
            # bilinear interpolation's error goes with the node spacing squared
            nxt = layouts[k + 1]
            shrink = (max(nxt.x_step_px, nxt.y_step_px) / max(layout.x_step_px, layout.y_step_px)) ** 2
            if dev["max_px"] * shrink > max_deviation_px * ET_TREND_MARGIN:
                tried.append(
                    f"finer nodes not tried: the deviation shrinks with the spacing squared, to about "
                    f"{dev['max_px'] * shrink:.4f} px every {nxt.x_step_px:.2f} px"
                )
                break
    plan.grid = None
    plan.method_reason = (
        "the DEM is a north-up grid in the target CRS but the nodes on its cell lines verified above "
        f"{max_deviation_px:g} px ({'; '.join(tried)})"
    )
    return False
