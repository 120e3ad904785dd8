"""Processing algorithm `rpcortho:orthorectify`: a raster with RPCs + a DEM → an orthophoto.

Parameters (names are stable; models and `qgis_process` scripts use them):

=================== ======================================================================
INPUT               raster with RPCs (the VRT from Generate RPC VRT, or any raster with
                    .RPB / _RPC.TXT / GeoTIFF RPC tags)
DEM                 DEM raster, any CRS (heights in metres)
HEIGHT_MODE         enum: 0 = auto (the mode recorded in the RPC VRT, else consistent),
                    1 = consistent datum (DEM heights as they are), 2 = ellipsoidal (the
                    RPC heights are ellipsoidal; the DEM's heights are made ellipsoidal by
                    the plugin, core/ortho/dem_heights.py)
DEM_HEIGHTS         enum, ellipsoidal mode: 0 = auto (the DEM's compound CRS, else the
                    project's settings.dem_heights/dem_geoid, else the geoid grid the RPC
                    raster records, else unknown: a warning), 1 = ellipsoidal,
                    2 = orthometric on GEOID
GEOID               optional text: the DEM's geoid, a grid file name or path
                    (egm96_15.gtx, us_nga_egm08_25.tif) or a vertical CRS (EPSG:3855)
REPORT_JSON         optional: the accuracy report to update with the orthophoto row
                    (default: <raster>_report.json beside the RPC raster, if it exists)
DEM_MISSING_HEIGHT  optional, m: constant height where the DEM has no data; unset = the DEM
                    must cover the whole footprint
TARGET_CRS          CRS of the orthophoto (default EPSG:23700)
RESOLUTION          m (target CRS units); 0 = the GSD estimated from the RPCs at the centre
RESAMPLING          enum: 0 near (default), 1 bilinear, 2 cubic, 3 cubicspline, 4 lanczos,
                    5 average, 6 mode
EXTENT              optional; default = the footprint of the image on the DEM
NODATA              optional output nodata value (default 0 unless ALPHA)
ALPHA               bool: add an alpha band
COG                 bool: write a Cloud Optimized GeoTIFF
OVERVIEWS           bool (default true): internal overviews
ERROR_THRESHOLD     px of the source image; −1 (default) = choose and verify: with near
                    resampling the exact position at every output pixel (any DEM CRS), else
                    the DEM grid (exact nodes on the DEM cell lines) when the DEM is a north-up
                    grid in the target CRS, else the largest gdalwarp -et whose measured deviation
                    from the exact transform ≤ 0.05 px; ≥ 0 = that -et, verified: a measured
                    deviation above 0.05 px is an error (nothing written) unless ACCEPT_DEVIATION
ACCEPT_DEVIATION    bool (default false): write the orthophoto although the explicit
                    ERROR_THRESHOLD's measured deviation exceeds 0.05 px (reported as an error)
THREADS             0 = all CPUs
WARP_MEMORY         MB (16…4096, default 128)
OUTPUT              GeoTIFF path
=================== ======================================================================

Outputs: ORTHO_RMS_M (the orthophoto row's RMSE_r at the project's check points, or NaN),
ORTHO_CHECK_POINTS (how many), REPORT_JSON, REPORT_HTML (the report updated, or ""), OUTPUT,
GDALWARP_COMMAND (the equivalent command line), ERROR_THRESHOLD_PX (0 with
the per-pixel method or the DEM grid), MAX_DEVIATION_PX (measured maximum on the sampled rows,
source pixels; the default keeps it ≤ 0.05 px), GSD_M.
"""

from __future__ import annotations

import os

from qgis.core import (
    QgsProcessingAlgorithm,
    QgsProcessingException,
    QgsProcessingOutputNumber,
    QgsProcessingOutputString,
    QgsProcessingParameterBoolean,
    QgsProcessingParameterCrs,
    QgsProcessingParameterDefinition,
    QgsProcessingParameterEnum,
    QgsProcessingParameterExtent,
    QgsProcessingParameterFile,
    QgsProcessingParameterNumber,
    QgsProcessingParameterRasterDestination,
    QgsProcessingParameterRasterLayer,
    QgsProcessingParameterString,
)
from qgis.PyQt.QtCore import QCoreApplication

from ..core import OrientationError, ortho
from .rasters import MainThreadRasters

HEIGHT_MODE_CHOICES = ("auto", "consistent", "ellipsoidal")
DEM_HEIGHTS_CHOICES = ("auto", "ellipsoidal", "orthometric")
PLAN_SHARE = 0.15
"""Share of the progress bar given to the planning (checks, footprint, the exact nodes and the
verification on whole rows); the warp and the overviews fill the rest."""


def tr(text: str) -> str:
    return QCoreApplication.translate("Orthorectify", text)


def _check_paths(out: str, src_path: str, dem_path: str) -> None:
    """core.files.paths.check_outputs before anything is written: OUTPUT against every file GDAL reads
    for the input raster (the VRT and the scan it wraps) and the DEM, and against the project
    file the input was made for (its RPCORTHO_PROJECT metadata) and that project's .bak."""
    from ..core import files

    inputs = [("INPUT", src_path), ("DEM", dem_path)]
    project = _project_of(src_path)
    if project:
        inputs += [("project", project), ("project backup", project + ".bak")]
    try:
        files.check_outputs([("OUTPUT", out)], inputs, rasters=("INPUT", "DEM"))
    except OrientationError as e:
        raise QgsProcessingException(str(e)) from e


def _project_of(raster_path: str) -> str | None:
    """The project file named by the raster's core.files.paths.PROJECT_KEY metadata, or None."""
    from ..core import files

    return files.marked_project(raster_path)


def _load_project(path: str | None, feedback):
    """The project the RPC raster was made for (its RPCORTHO_PROJECT), or None (with a note)."""
    if not path or not os.path.isfile(path):
        return None
    from ..core import project as pj

    try:
        return pj.load(path)
    except OrientationError as e:
        feedback.pushWarning(tr("The project of the RPC raster cannot be read: ") + str(e))
        return None


def _report_beside(raster_path: str) -> str | None:
    """Generate RPC VRT's default report for this raster (<raster>_report.json), if it exists."""
    path = os.path.splitext(raster_path)[0] + "_report.json"
    return path if os.path.isfile(path) else None


def _html_of(json_path: str) -> str:
    base = (
        json_path[: -len("_report.json")]
        if json_path.endswith("_report.json")
        else os.path.splitext(json_path)[0]
    )
    return base + "_report.html"


def _check_report_paths(json_path, html_path, out, src_path, dem_path, project_path) -> None:
    """The report files are outputs too: never an input, never the orthophoto."""
    from ..core import files

    inputs = [("INPUT", src_path), ("DEM", dem_path)]
    if project_path:
        inputs.append(("project", project_path))
    try:
        files.check_outputs(
            [("OUTPUT", out), ("REPORT_JSON", json_path), ("REPORT_HTML", html_path)],
            inputs,
            rasters=("INPUT", "DEM"),
        )
    except OrientationError as e:
        raise QgsProcessingException(str(e)) from e


class OrthorectifyAlgorithm(MainThreadRasters, QgsProcessingAlgorithm):
    INPUT = "INPUT"
    DEM = "DEM"
    HEIGHT_MODE = "HEIGHT_MODE"
    DEM_HEIGHTS = "DEM_HEIGHTS"
    GEOID = "GEOID"
    REPORT_JSON = "REPORT_JSON"
    REPORT_HTML = "REPORT_HTML"
    ORTHO_RMS_M = "ORTHO_RMS_M"
    ORTHO_CHECK_POINTS = "ORTHO_CHECK_POINTS"
    DEM_MISSING_HEIGHT = "DEM_MISSING_HEIGHT"
    TARGET_CRS = "TARGET_CRS"
    RESOLUTION = "RESOLUTION"
    RESAMPLING = "RESAMPLING"
    EXTENT = "EXTENT"
    NODATA = "NODATA"
    ALPHA = "ALPHA"
    COG = "COG"
    OVERVIEWS = "OVERVIEWS"
    ERROR_THRESHOLD = "ERROR_THRESHOLD"
    ACCEPT_DEVIATION = "ACCEPT_DEVIATION"
    THREADS = "THREADS"
    WARP_MEMORY = "WARP_MEMORY"
    OUTPUT = "OUTPUT"
    GDALWARP_COMMAND = "GDALWARP_COMMAND"
    ERROR_THRESHOLD_PX = "ERROR_THRESHOLD_PX"
    MAX_DEVIATION_PX = "MAX_DEVIATION_PX"
    GSD_M = "GSD_M"
    RASTER_PARAMETERS = (INPUT, DEM)  # resolved in the main thread (provider/rasters.py)

    def name(self) -> str:
        return "orthorectify"

    def displayName(self) -> str:
        return tr("Orthorectify")

    def group(self) -> str:
        return tr("Orthorectification")

    def groupId(self) -> str:
        return "orthorectification"

    def shortHelpString(self) -> str:
        return tr(
            "Orthorectifies a raster with RPCs over a DEM with GDAL's warper, in-process (the "
            "equivalent gdalwarp command line is logged). Unlike the plain command "
            "'gdalwarp -rpc -to RPC_DEM=dem.tif', which silently uses the exact (slow) transformer, "
            "the speed choices are explicit: threads, warp memory and how the exact transform is "
            "approximated. By default, with nearest-neighbour resampling, the exact RPC + DEM "
            "transform is evaluated by the plugin at every output pixel, for a DEM in any CRS (GDAL's "
            "exact transform at nodes, GDAL's bilinear DEM at every pixel where a DEM cell line "
            "passes); with another resampling, when the DEM is a north-up grid in the target CRS, the "
            "exact transform is computed at nodes on the DEM's cell lines (where its bilinear surface "
            "has its kinks) and gdalwarp interpolates between them; otherwise GDAL's approximation "
            "threshold is chosen. Either way the deviation from the exact transform "
            "is measured and kept within 0.05 source pixels. The DEM may be in any CRS; heights are used "
            "as they are (consistent datum) or, for ellipsoidal RPCs, made ellipsoidal by the plugin "
            "from the DEM's geoid (its compound CRS, or the declared grid or vertical CRS). "
            "No occlusion handling: a DSM gives 'ghosts' beside buildings."
        )

    def createInstance(self):
        return OrthorectifyAlgorithm()

    def _add(self, param, help_text: str, advanced: bool = False) -> None:
        param.setHelp(help_text)
        if advanced:
            param.setFlags(param.flags() | QgsProcessingParameterDefinition.FlagAdvanced)
        self.addParameter(param)

    def initAlgorithm(self, config=None):
        self._add(
            QgsProcessingParameterRasterLayer(self.INPUT, tr("Raster with RPCs")),
            tr("The RPC VRT written by Generate RPC VRT, or any raster with RPC metadata."),
        )
        self._add(
            QgsProcessingParameterRasterLayer(self.DEM, tr("DEM")),
            tr("Terrain heights in metres, any CRS; bilinear interpolation."),
        )
        self._add(
            QgsProcessingParameterEnum(
                self.HEIGHT_MODE,
                tr("Height handling"),
                options=[
                    tr("Auto (as recorded in the RPC VRT)"),
                    tr("Consistent datum"),
                    tr("Ellipsoidal with geoid"),
                ],
                defaultValue=0,
            ),
            tr(
                "Consistent datum: DEM heights are used as they are (GCP heights and DEM in the same "
                "vertical datum). Ellipsoidal: the RPC heights are ellipsoidal; an orthometric DEM is "
                "made ellipsoidal by the plugin (h = H + N on the DEM's own grid, N by PROJ)."
            ),
        )
        self._add(
            QgsProcessingParameterEnum(
                self.DEM_HEIGHTS,
                tr("DEM heights (ellipsoidal mode)"),
                options=[
                    tr("Auto (the DEM's CRS, else the project)"),
                    tr("Ellipsoidal"),
                    tr("Orthometric on the geoid"),
                ],
                defaultValue=0,
                optional=True,  # models saved before this parameter existed keep working (auto)
            ),
            tr(
                "What the DEM's heights are when the RPC heights are ellipsoidal. Auto: the vertical "
                "CRS of a compound DEM CRS, else the project's setting, else the geoid grid the RPC "
                "raster records; if none, the heights are used as they are and a warning gives the "
                "error this could cause."
            ),
        )
        self._add(
            QgsProcessingParameterString(self.GEOID, tr("Geoid of the DEM"), optional=True),
            tr(
                "A geoid grid file name or path (egm96_15.gtx, us_nga_egm08_25.tif, a national geoid) "
                "or a vertical CRS (EPSG:3855). Empty: EGM96 or the grid the RPC raster records."
            ),
            advanced=True,
        )
        self._add(
            QgsProcessingParameterFile(
                self.REPORT_JSON,
                tr("Accuracy report to update (JSON)"),
                extension="json",
                optional=True,
            ),
            tr(
                "The report of Generate RPC VRT; its orthophoto row is filled from the project's check "
                "points. Empty: the report beside the RPC raster, if any."
            ),
            advanced=True,
        )
        self._add(
            QgsProcessingParameterNumber(
                self.DEM_MISSING_HEIGHT,
                tr("Constant height where the DEM has no data (m)"),
                type=QgsProcessingParameterNumber.Double,
                optional=True,
            ),
            tr("Leave empty to require a DEM that covers the whole footprint."),
            advanced=True,
        )
        self._add(
            QgsProcessingParameterCrs(self.TARGET_CRS, tr("Target CRS"), defaultValue="EPSG:23700"),
            tr("A projected (or geographic) CRS of the orthophoto."),
        )
        self._add(
            QgsProcessingParameterNumber(
                self.RESOLUTION,
                tr("Resolution (target CRS units, 0 = GSD)"),
                type=QgsProcessingParameterNumber.Double,
                defaultValue=0.0,
                minValue=0.0,
            ),
            tr("Pixel size of the orthophoto; 0 uses the ground sample distance of the RPCs at the centre."),
        )
        self._add(
            QgsProcessingParameterEnum(
                self.RESAMPLING, tr("Resampling"), options=list(ortho.RESAMPLING_METHODS), defaultValue=0
            ),
            tr("near keeps the scan's grey values (gdalwarp's default); bilinear/cubic are smoother."),
        )
        self._add(
            QgsProcessingParameterExtent(self.EXTENT, tr("Extent"), optional=True),
            tr("Default: the image footprint on the DEM."),
        )
        self._add(
            QgsProcessingParameterNumber(
                self.NODATA,
                tr("Output nodata value"),
                type=QgsProcessingParameterNumber.Double,
                optional=True,
            ),
            tr("Default 0 (no alpha band)."),
            advanced=True,
        )
        self._add(
            QgsProcessingParameterBoolean(self.ALPHA, tr("Alpha band"), defaultValue=False),
            tr("Adds an alpha band."),
        )
        self._add(
            QgsProcessingParameterBoolean(self.COG, tr("Cloud Optimized GeoTIFF"), defaultValue=False),
            tr("Writes a COG (with overviews)."),
        )
        self._add(
            QgsProcessingParameterBoolean(self.OVERVIEWS, tr("Build overviews"), defaultValue=True),
            tr("Internal overviews (average) for fast display."),
        )
        self._add(
            QgsProcessingParameterNumber(
                self.ERROR_THRESHOLD,
                tr("Approximation error threshold (source px, −1 = choose and verify)"),
                type=QgsProcessingParameterNumber.Double,
                defaultValue=-1.0,
                minValue=-1.0,
                maxValue=ortho.MAX_ERROR_THRESHOLD_PX,
            ),
            tr(
                "−1 (default): with near resampling, the exact transform at every output pixel, for a "
                "DEM in any CRS; else the DEM grid (exact transform at nodes on the DEM cell lines, bilinear "
                "between them) when the DEM is a north-up grid in the target CRS, else the largest "
                "gdalwarp -et of 0.05, 0.035, 0.025, … whose measured deviation from the exact transform "
                "is within 0.05 px on the sampled rows. ≥ 0: gdalwarp -et in pixels of the input image "
                "(0 = exact, slow)."
            ),
            advanced=True,
        )
        self._add(
            QgsProcessingParameterBoolean(
                self.ACCEPT_DEVIATION,
                tr("Accept a measured deviation above 0.05 px"),
                defaultValue=False,
                optional=True,  # models saved before this parameter existed keep working (false)
            ),
            tr(
                "With an explicit approximation error threshold the deviation from the exact transform is "
                "measured; above 0.05 px the run fails and nothing is written, unless this is checked."
            ),
            advanced=True,
        )
        self._add(
            QgsProcessingParameterNumber(
                self.THREADS, tr("Threads (0 = all CPUs)"), defaultValue=0, minValue=0
            ),
            tr("Warp threads (gdalwarp -multi -wo NUM_THREADS)."),
            advanced=True,
        )
        self._add(
            QgsProcessingParameterNumber(
                self.WARP_MEMORY,
                tr("Warp memory (MB)"),
                defaultValue=ortho.DEFAULT_WARP_MEMORY_MB,
                minValue=ortho.WARP_MEMORY_RANGE_MB[0],
                maxValue=ortho.WARP_MEMORY_RANGE_MB[1],
            ),
            tr("gdalwarp -wm."),
            advanced=True,
        )
        self._add(
            QgsProcessingParameterRasterDestination(self.OUTPUT, tr("Orthophoto")),
            tr("Tiled, DEFLATE-compressed GeoTIFF; written to a temporary file and renamed when complete."),
        )
        self.addOutput(QgsProcessingOutputString(self.GDALWARP_COMMAND, tr("Equivalent gdalwarp command")))
        self.addOutput(
            QgsProcessingOutputNumber(self.ERROR_THRESHOLD_PX, tr("Approximation error threshold (px)"))
        )
        self.addOutput(QgsProcessingOutputNumber(self.MAX_DEVIATION_PX, tr("Measured max deviation (px)")))
        self.addOutput(QgsProcessingOutputNumber(self.GSD_M, tr("GSD estimate (m)")))
        self.addOutput(
            QgsProcessingOutputNumber(self.ORTHO_RMS_M, tr("Orthophoto RMSE at the check points (m)"))
        )
        self.addOutput(
            QgsProcessingOutputNumber(self.ORTHO_CHECK_POINTS, tr("Check points on the orthophoto"))
        )
        self.addOutput(QgsProcessingOutputString(self.REPORT_JSON, tr("Updated accuracy report")))
        self.addOutput(QgsProcessingOutputString(self.REPORT_HTML, tr("Updated accuracy report (HTML)")))
        from .dialog_defaults import apply_orthorectify_defaults

        apply_orthorectify_defaults(self)  # the RPC raster, a DEM, the GCPs' CRS: not the active layer

    def _ortho_row(self, plan, project, report_json, report_html, feedback):
        """The accuracy table's orthophoto row from the project's check points (their scan
        pixel through the RPC and the DEM as the orthophoto places them, minus the surveyed
        position), logged and written into the report when there is one.
        Returns (RMSE_r m or NaN, number of check points, the updated report or "")."""
        import json

        from ..core import report as rp
        from ..core.ortho import ortho_check_points, ortho_row_source

        if project is None:
            feedback.pushInfo(
                tr(
                    "No project recorded in the RPC raster: the orthophoto row of the accuracy table "
                    "is not computed."
                )
            )
            return float("nan"), 0, ""
        try:
            meas = ortho_check_points(plan, project)
        except OrientationError as e:
            feedback.pushWarning(tr("The orthophoto row cannot be computed: ") + str(e))
            return float("nan"), 0, ""
        if not meas or not meas["count"]:
            feedback.pushInfo(tr("The project has no check points: the orthophoto row is not computed."))
            return float("nan"), 0, ""
        source = ortho_row_source(meas, plan.output_path)
        row = rp.accuracy_row(
            [], [], [p["dx_m"] for p in meas["points"]], [p["dy_m"] for p in meas["points"]], None
        )
        feedback.pushInfo(
            tr("Orthophoto at {n} check points: RMSE_x {x:.3f} m, RMSE_y {y:.3f} m, RMSE_r {r:.3f} m").format(
                n=meas["count"], x=row["rmse_x_m"], y=row["rmse_y_m"], r=row["rmse_r_m"]
            )
        )
        if not report_json:
            return row["rmse_r_m"], meas["count"], ""
        try:
            with open(report_json, encoding="utf-8") as f:
                report = json.load(f)
            if not isinstance(report, dict) or report.get("format") != rp.REPORT_FORMAT:
                raise ValueError("not an RPC Ortho accuracy report")
            report.setdefault("accuracy", {})
            report.setdefault("check_points", [])
            rp.set_ortho_accuracy(report, meas, source)
            report.setdefault("outputs", {})["orthophoto"] = plan.output_path
            h = plan.dem_heights
            report["orthophoto"] = {
                "path": plan.output_path,
                "height_mode": plan.height_mode,
                "dem_heights": h.kind if h is not None else "as they are (consistent datum)",
                "dem_geoid": None if h is None else h.geoid,
                "dem_heights_source": None if h is None else h.source,
                "geoid_error": plan.geoid_error,
                "warnings": list(plan.warnings),
            }
            notes = report.setdefault("notes", [])
            notes.extend("Orthorectify: " + w for w in plan.warnings if "Orthorectify: " + w not in notes)
            rp.write_report(report, report_json, report_html)
        except (OSError, ValueError, KeyError, TypeError) as e:
            feedback.pushWarning(tr("The accuracy report was not updated: ") + str(e))
            return row["rmse_r_m"], meas["count"], ""
        feedback.pushInfo(tr("Accuracy report updated with the orthophoto row: ") + report_json)
        return row["rmse_r_m"], meas["count"], report_json

    def processAlgorithm(self, parameters, context, feedback):
        src = self.raster_parameter(parameters, self.INPUT, context)
        dem = self.raster_parameter(parameters, self.DEM, context)
        if src is None or not src.isValid():
            raise QgsProcessingException(tr("The input raster cannot be opened."))
        if dem is None or not dem.isValid():
            raise QgsProcessingException(tr("The DEM cannot be opened."))
        crs = self.parameterAsCrs(parameters, self.TARGET_CRS, context)
        if not crs.isValid():
            raise QgsProcessingException(tr("The target CRS is not valid: choose a CRS."))
        target = crs.authid() if crs.authid() else crs.toWkt()
        out = self.parameterAsOutputLayer(parameters, self.OUTPUT, context)
        if not out:
            raise QgsProcessingException(tr("Give the orthophoto's output path (OUTPUT)."))
        _check_paths(out, src.source(), dem.source())
        missing = parameters.get(self.DEM_MISSING_HEIGHT)
        missing_h = (
            None
            if missing in (None, "")
            else self.parameterAsDouble(parameters, self.DEM_MISSING_HEIGHT, context)
        )
        nodata_v = parameters.get(self.NODATA)
        nodata = None if nodata_v in (None, "") else self.parameterAsDouble(parameters, self.NODATA, context)
        bounds = None
        if parameters.get(self.EXTENT) not in (None, ""):
            rect = self.parameterAsExtent(parameters, self.EXTENT, context, crs)
            if not rect.isNull() and not rect.isEmpty():
                bounds = (rect.xMinimum(), rect.yMinimum(), rect.xMaximum(), rect.yMaximum())
        et = self.parameterAsDouble(parameters, self.ERROR_THRESHOLD, context)
        resolution = self.parameterAsDouble(parameters, self.RESOLUTION, context)
        project_path = _project_of(src.source())
        project = _load_project(project_path, feedback)
        dem_heights = (
            "auto"
            if parameters.get(self.DEM_HEIGHTS) in (None, "")
            else DEM_HEIGHTS_CHOICES[self.parameterAsEnum(parameters, self.DEM_HEIGHTS, context)]
        )
        geoid = (self.parameterAsString(parameters, self.GEOID, context) or "").strip() or None
        if project is not None and dem_heights == "auto" and geoid is None:
            dem_heights, geoid = project.settings.dem_heights, project.settings.dem_geoid
        report_json = self.parameterAsFile(parameters, self.REPORT_JSON, context) or _report_beside(
            src.source()
        )
        report_html = _html_of(report_json) if report_json else None
        if report_json:
            _check_report_paths(report_json, report_html, out, src.source(), dem.source(), project_path)

        feedback.pushInfo(tr("Checking the inputs and verifying the geometry against the exact transform…"))

        def plan_progress(fraction: float, _message: str) -> bool:
            # the planning (checks, footprint, nodes, verification) fills the first PLAN_SHARE of the bar
            feedback.setProgress(100.0 * PLAN_SHARE * fraction)
            return not feedback.isCanceled()

        try:
            plan = ortho.plan_orthorectify(
                src.source(),
                dem.source(),
                out,
                target,
                resolution_m=resolution if resolution > 0 else None,
                bounds=bounds,
                resampling=ortho.RESAMPLING_METHODS[
                    self.parameterAsEnum(parameters, self.RESAMPLING, context)
                ],
                height_mode=HEIGHT_MODE_CHOICES[self.parameterAsEnum(parameters, self.HEIGHT_MODE, context)],
                dem_missing_height_m=missing_h,
                nodata=nodata,
                alpha=self.parameterAsBool(parameters, self.ALPHA, context),
                cog=self.parameterAsBool(parameters, self.COG, context),
                overviews=self.parameterAsBool(parameters, self.OVERVIEWS, context),
                error_threshold_px=None if et < 0 else et,
                threads=self.parameterAsInt(parameters, self.THREADS, context) or None,
                warp_memory_mb=self.parameterAsInt(parameters, self.WARP_MEMORY, context),
                progress=plan_progress,
                dem_heights=dem_heights,
                geoid=geoid,
            )
        except ortho.WarpCancelledError as e:
            raise QgsProcessingException(
                tr("Cancelled: no orthophoto was written (the output path is untouched).")
            ) from e
        except OrientationError as e:
            raise QgsProcessingException(str(e)) from e
        for note in plan.notes:
            if not note.startswith("WARNING: "):
                feedback.pushInfo(note)
        for warning in plan.warnings:
            feedback.pushWarning(warning)
        dev = plan.deviation or {}
        w, h = plan.size
        feedback.pushInfo(
            tr(
                "Output: {w} × {h} px at {res} m; {how}; measured deviation "
                "from the exact transform: max {mx:.4f} px, 99.9 % {p:.4f} px, RMS {rms:.4f} px "
                "({n} sample pixels)"
            ).format(
                w=w,
                h=h,
                res=f"{plan.resolution_m:g}",
                how=(
                    tr("exact position at every pixel (nodes every {s} px, the DEM at every pixel)").format(
                        s=plan.pixel_map.step_px
                    )
                    if plan.method == "per-pixel"
                    else tr("DEM grid of {n} exact nodes every {s:.2f} px").format(
                        n=plan.grid.nodes, s=plan.grid.layout.x_step_px
                    )
                    if plan.method == "dem-grid"
                    else tr("approximation error threshold {et} px").format(et=f"{plan.error_threshold_px:g}")
                ),
                mx=dev.get("max_px", float("nan")),
                p=dev.get("p999_px", float("nan")),
                rms=dev.get("rms_px", float("nan")),
                n=dev.get("points", 0),
            )
        )
        if dev and not ortho.deviation_acceptable(dev):
            message = tr(
                "With this threshold the geometry deviates from the exact transform by more than 0.05 px "
                "(max {mx:.3f} px on the sampled rows): lower ERROR_THRESHOLD or use −1."
            ).format(mx=dev["max_px"])
            if not self.parameterAsBool(parameters, self.ACCEPT_DEVIATION, context):
                raise QgsProcessingException(
                    message
                    + " "
                    + tr("Nothing was written (check ACCEPT_DEVIATION to write it all the same).")
                )
            feedback.reportError(message + " " + tr("Written all the same (ACCEPT_DEVIATION)."))
        feedback.pushCommandInfo(plan.gdalwarp_command())

        def progress(fraction: float, _message: str) -> bool:
            feedback.setProgress(100.0 * (PLAN_SHARE + (1.0 - PLAN_SHARE) * fraction))
            return not feedback.isCanceled()

        try:
            result = ortho.run_orthorectify(plan, progress=progress)
        except ortho.WarpCancelledError as e:
            raise QgsProcessingException(
                tr("Cancelled: no orthophoto was written (the output path is untouched).")
            ) from e
        except OrientationError as e:
            raise QgsProcessingException(str(e)) from e
        feedback.pushInfo(
            tr("Orthophoto written in {s:.1f} s: {p}").format(s=result.seconds, p=result.output_path)
        )
        ortho_rms, n_checks, updated = self._ortho_row(plan, project, report_json, report_html, feedback)
        return {
            self.ORTHO_RMS_M: ortho_rms,
            self.ORTHO_CHECK_POINTS: n_checks,
            self.REPORT_JSON: updated,
            # the dock opens an updated HTML report (as after Generate RPC VRT)
            self.REPORT_HTML: report_html if updated else "",
            self.OUTPUT: result.output_path,
            self.GDALWARP_COMMAND: result.command,
            self.ERROR_THRESHOLD_PX: plan.error_threshold_px,
            self.MAX_DEVIATION_PX: dev.get("max_px", float("nan")),
            self.GSD_M: plan.gsd_m,
        }
