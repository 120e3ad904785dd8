"""The orthorectification plan: everything the warp needs, explicit (method.md §6, §8).

The reference is the plain command ``gdalwarp -rpc -to RPC_DEM=dem.tif -t_srs <CRS> in out``.
With ``RPC_DEM`` gdalwarp silently uses the *exact* transformer (``-et 0``) for every output
pixel, which is slow.  :class:`OrthoPlan` holds the same warp with its speed choices explicit
and bounded: multithreading (``-multi -wo NUM_THREADS=n``), warp memory (``-wm``, MB) and how
the exact transform is approximated, always measured against it (``MAX_DEVIATION_PX`` = 0.05
source px, maximum over whole sampled output rows): the DEM grid (core/ortho/demgrid.py) or
GDAL's approximate transformer ``-et`` (core/ortho/approx.py).  core/ortho/planner.py builds
the plan, core/ortho/warp.py runs it.

Pixel convention: GDAL's (origin at the top-left corner, pixel centres at ``i + 0.5``).
"""

from __future__ import annotations

import shlex
from dataclasses import dataclass, field

import numpy as np

from . import dem_heights as dem_heights_mod
from .inputs import DemCoverage

MAX_DEVIATION_PX = 0.05
"""Bound on the geometric deviation from the exact transform (source pixels, Euclidean), as
applied by :func:`deviation_acceptable` to the maximum on the sampled pixels."""

DEFAULT_ERROR_THRESHOLD_PX = 0.05
"""First ``-et`` tried by :func:`choose_error_threshold` (ERROR_THRESHOLD_LADDER_PX); lowered
until verified."""

MAX_ERROR_THRESHOLD_PX = 0.5
HEIGHT_RANGE_M = (-12_000.0, 10_000.0)
"""Heights a terrain can have (m): a constant height for a DEM's missing part outside it is a
mistake (−1e9 m sends GDAL's RPC inverse into minutes of iterations)."""
RESOLUTION_GSD_RATIO = (0.01, 1000.0)
"""Resolutions a user can mean, as a fraction of the scan's GSD (both in the target CRS's unit):
finer than GSD/100 is 10 000 orthophoto pixels per scan pixel, coarser than GSD × 1000 turns a
10 000 px scan into 10 px.  A resolution in the wrong unit (degrees for metres or back: one
degree ≈ 111 km) is ≈ 1e5 times off whatever the GSD, so both bounds catch it with a margin."""
DEFAULT_WARP_MEMORY_MB = 128
WARP_MEMORY_RANGE_MB = (16, 4096)
OVERVIEW_MIN_SIZE_PX = 256
"""Overview levels 2, 4, 8, … are built while the level is at least this large (columns or rows)."""


def overview_levels(w: int, h: int, min_size: int = OVERVIEW_MIN_SIZE_PX) -> list[int]:
    """The overview factors 2, 4, 8, … of a w × h px output: while the level is ≥ ``min_size``."""
    levels, f = [], 2
    while max(w, h) / f >= min_size:
        levels.append(f)
        f *= 2
    return levels


RESAMPLING_METHODS = ("near", "bilinear", "cubic", "cubicspline", "lanczos", "average", "mode")


@dataclass
class GridLayout:
    """Where the nodes of a :class:`DemGrid` are: node (i, j), 0 ≤ i < nx, 0 ≤ j < ny, sits
    at the output pixel position (``x_offset_px + i·x_step_px``, ``y_offset_px + j·y_step_px``),
    GDAL's pixel-corner convention (pixel centres at ``k + 0.5``)."""

    x_offset_px: float
    y_offset_px: float
    x_step_px: float
    y_step_px: float
    nx: int
    ny: int


@dataclass
class DemGrid:
    """The exact transform (output pixel → source pixel, through the RPCs and the DEM) at
    nodes placed on the DEM's cell lines, for gdalwarp's geolocation-array transformer.

    GDAL interpolates the DEM bilinearly, so the output → source mapping has kinks along
    the lines through the DEM cell centres and is smooth in between.  When the DEM is in the
    target CRS and north-up those lines are straight lines of the output grid; nodes on them
    (and on equally spaced lines between two of them) let bilinear interpolation
    follow the mapping to a few thousandths of a pixel, where GDAL's approximate transformer
    (linear along rows, tested only at middle points) cannot.

    ``cols``/``rows`` (ny, nx) hold the exact source column/row at the nodes of ``layout``,
    in GDAL's pixel-corner convention.  Nodes whose transform fails hold −1e7 (outside any
    source)."""

    layout: GridLayout
    cols: np.ndarray
    rows: np.ndarray

    @property
    def nodes(self) -> int:
        return int(self.cols.size)

    def geolocation_metadata(self, path: str) -> dict:
        """GDAL GEOLOCATION metadata (TOP_LEFT_CORNER convention) for arrays stored at ``path``
        (band 1: source column, band 2: source row)."""
        g = self.layout
        return {
            "X_DATASET": path,
            "X_BAND": "1",
            "Y_DATASET": path,
            "Y_BAND": "2",
            "PIXEL_OFFSET": repr(float(g.x_offset_px)),
            "LINE_OFFSET": repr(float(g.y_offset_px)),
            "PIXEL_STEP": repr(float(g.x_step_px)),
            "LINE_STEP": repr(float(g.y_step_px)),
            "GEOREFERENCING_CONVENTION": "TOP_LEFT_CORNER",
        }


@dataclass
class OrthoPlan:
    """Everything the warp needs, explicit: what :func:`run_orthorectify` executes and logs."""

    source_path: str
    dem_path: str
    output_path: str
    target_wkt: str
    target_label: str  # what the user gave (EPSG:23700), for the command line
    resolution_m: float
    bounds: tuple[float, float, float, float]  # xmin, ymin, xmax, ymax, target CRS
    transformer_options: list[str]
    height_mode: str
    resampling: str = "near"
    error_threshold_px: float = DEFAULT_ERROR_THRESHOLD_PX
    threads: int = 2
    warp_memory_mb: int = DEFAULT_WARP_MEMORY_MB
    nodata: float | None = None
    alpha: bool = False
    cog: bool = False
    overviews: bool = True
    compress: str = "DEFLATE"
    gsd_m: float = float("nan")
    coverage: DemCoverage | None = None
    deviation: dict | None = None
    notes: list[str] = field(default_factory=list)
    grid: DemGrid | None = None  # the DEM-grid method's nodes; None: GDAL's -et
    pixel_map: object | None = field(default=None, repr=False)  # pixelmap.PixelMap: the per-pixel method
    method_reason: str = ""  # why this method was chosen (the true cause, logged in the notes)
    verifications: int = 0  # candidate methods measured on the sample rows while planning
    dem_heights: dem_heights_mod.DemHeights | None = None  # what the DEM's heights are (ellipsoidal mode)
    height_dem: dem_heights_mod.TempDem | None = field(default=None, repr=False)  # our H + N raster
    warnings: list[str] = field(default_factory=list)
    geoid_error: dict | None = None  # unknown vertical datum: what it could cost (dem_heights)

    @property
    def method(self) -> str:
        """The method: "per-pixel" (our exact source position at every pixel), "dem-grid" (exact
        nodes on the DEM cell lines) or "approx" (gdalwarp -et)."""
        if self.pixel_map is not None and self.resampling == "near" and not self.alpha:
            return "per-pixel"  # (a plan changed to another resampling: the exact -et 0 below)
        return "approx" if self.grid is None else "dem-grid"

    @property
    def size(self) -> tuple[int, int]:
        xmin, ymin, xmax, ymax = self.bounds
        return (round((xmax - xmin) / self.resolution_m), round((ymax - ymin) / self.resolution_m))

    @property
    def geotransform(self) -> tuple[float, ...]:
        xmin, _, _, ymax = self.bounds
        return (xmin, self.resolution_m, 0.0, ymax, 0.0, -self.resolution_m)

    def creation_options(self) -> list[str]:
        opts = [
            "TILED=YES",
            "BLOCKXSIZE=512",
            "BLOCKYSIZE=512",
            f"COMPRESS={self.compress}",
            "BIGTIFF=IF_SAFER",
        ]
        if self.compress in ("DEFLATE", "LZW", "ZSTD"):
            opts.append("PREDICTOR=2")
        opts.append(f"NUM_THREADS={self.threads}")
        return opts

    def kernel_kwargs(self) -> dict:
        """gdal.WarpOptions of the warp itself, whichever transformer: resampling, threads,
        warp memory (the speed choices the command line logs)."""
        return dict(
            resampleAlg=self.resampling,
            multithread=self.threads > 1,
            warpOptions=[f"NUM_THREADS={self.threads}", "INIT_DEST=NO_DATA"],
            warpMemoryLimit=self.warp_memory_mb,
        )

    def warp_options_kwargs(self) -> dict:
        """gdal.WarpOptions of the -et method: gdalwarp creates the output."""
        kw = dict(
            format="GTiff",
            dstSRS=self.target_wkt,
            outputBounds=self.bounds,
            xRes=self.resolution_m,
            yRes=self.resolution_m,
            rpc=True,
            transformerOptions=list(self.transformer_options),
            errorThreshold=self.error_threshold_px,
            creationOptions=self.creation_options(),
            dstAlpha=self.alpha,
            **self.kernel_kwargs(),
        )
        if self.nodata is not None:
            kw["dstNodata"] = self.nodata
        return kw

    def gdalwarp_command(self) -> str:
        """The equivalent gdalwarp command line (plus the overview/COG step, if any)."""
        xmin, ymin, xmax, ymax = self.bounds
        args = ["gdalwarp", "-rpc"]
        for o in self.transformer_options:
            args += ["-to", o]
        args += ["-t_srs", self.target_label or self.target_wkt]
        args += ["-te", *(f"{v:.4f}" for v in (xmin, ymin, xmax, ymax))]
        args += ["-tr", f"{self.resolution_m:.6g}", f"{self.resolution_m:.6g}"]
        args += [
            "-r",
            self.resampling,
            "-et",
            f"{self.error_threshold_px:g}",
            "-wm",
            str(self.warp_memory_mb),
        ]
        if self.threads > 1:
            args += ["-multi"]
        args += ["-wo", f"NUM_THREADS={self.threads}", "-wo", "INIT_DEST=NO_DATA"]
        if self.nodata is not None:
            args += ["-dstnodata", f"{self.nodata:g}"]
        if self.alpha:
            args += ["-dstalpha"]
        for o in self.creation_options():
            args += ["-co", o]
        args += [self.source_path, self.output_path]
        cmd = shlex.join(str(a) for a in args)
        if self.grid is not None:
            g = self.grid.layout
            cmd += (
                f"  # this exact transform is evaluated at {g.nx} × {g.ny} nodes on "
                f"the DEM cell lines ({g.x_step_px:.3f} × {g.y_step_px:.3f} output px apart) and "
                "interpolated bilinearly between them: gdalwarp -to SRC_METHOD=NO_GEOTRANSFORM "
                "-to DST_METHOD=GEOLOC_ARRAY with the nodes as the output's GEOLOCATION arrays"
            )
        if self.method == "per-pixel":
            pm = self.pixel_map
            by = (
                "the RPCs evaluated by RPC Ortho (checked against GDAL's transformer)"
                if pm.checks.get("node_evaluation") == "RPC Ortho"
                else f"GDAL's RPC transformer at {pm.heights} heights"
            )
            cmd += (
                f"  # this exact transform is evaluated by RPC Ortho at every output pixel: {by} on nodes "
                f"every {pm.step_px} output px (smooth in x, y and h: bilinear between nodes, with ∂/∂h), "
                "GDAL's bilinear DEM interpolation at every pixel, then the nearest source pixel"
            )
        if self.cog:
            cmd += "  # then: gdal_translate -of COG -co COMPRESS=" + self.compress + " (internal overviews)"
        elif self.overviews:
            cmd += "  # then: gdaladdo -r average " + shlex.quote(self.output_path)
        return cmd
