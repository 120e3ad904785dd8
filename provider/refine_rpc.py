"""Processing algorithm `rpcortho:refinerpc`: an RPC raster + GCPs → the refined RPC VRT + report.

Any raster whose RPCs GDAL reads (VRT, GeoTIFF RPC tag, .RPB, _RPC.TXT) and GCPs from a CSV
(id,col,row,x,y[,z,check,crs]), a QGIS Georeferencer .points file or a point layer (col and row
fields, optional id, height and check fields; the point geometry in the layer's CRS).  Missing
heights come from a DEM.  The image-space correction (shift, shift + drift, affine;
core.rpc.refine) is fitted, the composed model written as a plain RPC00B in ``<name>_refined.vrt``
beside the image (core.project.rpc_refinement, checked through GDAL's RPC transformer) and the
HTML/JSON report written (core.report.refinement).  The refined VRT feeds Orthorectify as is.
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
    QgsProcessingParameterEnum,
    QgsProcessingParameterFeatureSource,
    QgsProcessingParameterField,
    QgsProcessingParameterFile,
    QgsProcessingParameterFileDestination,
    QgsProcessingParameterNumber,
    QgsProcessingParameterRasterLayer,
    QgsProcessingParameterString,
)
from qgis.PyQt.QtCore import QCoreApplication

from ..core import OrientationError
from .gcp_heights import heights_from_dem
from .rasters import MainThreadRasters
from .rpc_destination import VrtDestination, default_destination, load_written, misnamed_vrt

MODELS = ("shift", "shift_drift", "affine")
HEIGHTS = ("orthometric", "ellipsoidal")


def tr(text: str) -> str:
    return QCoreApplication.translate("RefineRpc", text)


def _layer_gcps(alg, parameters, context) -> tuple[list, str | None]:
    """GCPs (ControlPoint) from the point layer parameter, read where the layer lives; and the
    layer's CRS (WKT)."""
    from ..core import project as pj

    source = alg.parameterAsSource(parameters, alg.GCP_LAYER, context)
    if source is None:
        return [], None
    names = source.fields().names()
    field = {
        key: alg.parameterAsString(parameters, key, context) or default
        for key, default in (
            (alg.COL_FIELD, "col"), (alg.ROW_FIELD, "row"), (alg.HEIGHT_FIELD, ""),
            (alg.ID_FIELD, ""), (alg.CHECK_FIELD, ""),
        )
    }  # fmt: skip
    for key in (alg.COL_FIELD, alg.ROW_FIELD):
        if field[key] not in names:
            raise QgsProcessingException(
                tr("The GCP layer has no field ")
                + field[key]
                + tr(": choose its pixel column and row fields.")
            )
    gcps = []
    for n, f in enumerate(source.getFeatures(), start=1):
        geom = f.geometry()
        if geom is None or geom.isEmpty():
            continue
        pt = geom.asPoint() if not geom.isMultipart() else geom.asMultiPoint()[0]
        z = f[field[alg.HEIGHT_FIELD]] if field[alg.HEIGHT_FIELD] else None
        gid = f[field[alg.ID_FIELD]] if field[alg.ID_FIELD] else n
        try:
            gcps.append(
                pj.ControlPoint(
                    id=str(gid),
                    col=float(f[field[alg.COL_FIELD]]),
                    row=float(f[field[alg.ROW_FIELD]]),
                    x=float(pt.x()),
                    y=float(pt.y()),
                    z=None if z in (None, "") else float(z),
                    check=bool(f[field[alg.CHECK_FIELD]]) if field[alg.CHECK_FIELD] else False,
                )  # fmt: skip
            )
        except (TypeError, ValueError):
            raise QgsProcessingException(
                tr("GCP feature ") + str(n) + tr(" has no number in its column, row or height field.")
            ) from None
    return gcps, source.sourceCrs().toWkt()


class RefineRpcAlgorithm(MainThreadRasters, QgsProcessingAlgorithm):
    INPUT = "INPUT"
    GCPS = "GCPS"
    GCP_LAYER = "GCP_LAYER"
    COL_FIELD = "COL_FIELD"
    ROW_FIELD = "ROW_FIELD"
    HEIGHT_FIELD = "HEIGHT_FIELD"
    ID_FIELD = "ID_FIELD"
    CHECK_FIELD = "CHECK_FIELD"
    GCP_CRS = "GCP_CRS"
    DEM = "DEM"
    HEIGHTS = "HEIGHTS"
    GEOID = "GEOID"
    MODEL = "MODEL"
    CHECK_IDS = "CHECK_IDS"
    BLUNDER_THRESHOLD = "BLUNDER_THRESHOLD"
    OVERWRITE = "OVERWRITE"
    OUTPUT = "OUTPUT"
    REPORT_HTML = "REPORT_HTML"
    REPORT_JSON = "REPORT_JSON"
    OWNER_PROJECT = "OWNER_PROJECT"
    RASTER_PARAMETERS = ("INPUT", "DEM")

    def name(self) -> str:
        return "refinerpc"

    def displayName(self) -> str:
        return tr("Refine RPC with GCPs")

    def group(self) -> str:
        return tr("Satellite images")

    def groupId(self) -> str:
        return "satellite"

    def shortHelpString(self) -> str:
        return tr(
            "Measures and removes the bias of an existing RPC (vendor RPCs of QuickBird, WorldView, "
            "Pleiades, SPOT, or any RPC raster) with GCPs: an image-space correction (shift, shift and "
            "drift along the rows, or affine) fitted by least squares, with σ0, parameter standard "
            "deviations, residuals before and after in pixels and metres, blunder flags, check points "
            "and leave-one-out residuals. The refined RPC is written as a plain RPC00B in a VRT beside "
            "the image (checked through GDAL's RPC transformer), which Orthorectify reads as it is."
        )

    def createInstance(self):
        return RefineRpcAlgorithm()

    def initAlgorithm(self, config=None):
        """Long because it declares the 20 parameters and 7 outputs one after the other."""

        def add(param, help_text, advanced=False):
            param.setHelp(help_text)
            if advanced:
                param.setFlags(param.flags() | param.FlagAdvanced)
            self.addParameter(param)

        add(
            QgsProcessingParameterRasterLayer(self.INPUT, tr("RPC raster")),
            tr(
                "A raster with RPCs GDAL reads: VRT, GeoTIFF with the RPC tag, an .RPB or _RPC.TXT beside it."
            ),
        )
        add(
            QgsProcessingParameterFile(
                self.GCPS,
                tr("GCP file (.csv or .points)"),
                optional=True,
                fileFilter="GCP files (*.csv *.points *.txt)",
            ),
            tr("CSV id,col,row,x,y[,z,check,crs] (GDAL pixels) or a QGIS Georeferencer .points file."),
        )
        add(
            QgsProcessingParameterFeatureSource(self.GCP_LAYER, tr("GCP point layer"), optional=True),
            tr("Points at the GCPs' ground positions, with their pixel column and row in fields."),
        )
        add(
            QgsProcessingParameterField(
                self.COL_FIELD, tr("Pixel column field"), "col", self.GCP_LAYER, optional=True
            ),
            tr("Field with the GCP's image column (px)."),
            True,
        )
        add(
            QgsProcessingParameterField(
                self.ROW_FIELD, tr("Pixel row field"), "row", self.GCP_LAYER, optional=True
            ),
            tr("Field with the GCP's image row (px)."),
            True,
        )
        add(
            QgsProcessingParameterField(
                self.HEIGHT_FIELD, tr("Height field"), None, self.GCP_LAYER, optional=True
            ),
            tr("Field with the GCP's height (m)."),
        )
        add(
            QgsProcessingParameterField(self.ID_FIELD, tr("Id field"), None, self.GCP_LAYER, optional=True),
            tr("Field with the GCP's id (default: its number)."),
            True,
        )
        add(
            QgsProcessingParameterField(
                self.CHECK_FIELD, tr("Check-point field"), None, self.GCP_LAYER, optional=True
            ),
            tr("True for check points (not fitted)."),
            True,
        )
        add(
            QgsProcessingParameterCrs(self.GCP_CRS, tr("GCP CRS"), optional=True),
            tr("CRS of the GCP coordinates when the file does not name one (a CSV crs column wins)."),
        )
        add(
            QgsProcessingParameterRasterLayer(self.DEM, tr("DEM for missing heights"), optional=True),
            tr("GCPs without a height take it from this DEM (bilinear); its heights are of the kind below."),
        )
        add(
            QgsProcessingParameterEnum(
                self.HEIGHTS,
                tr("GCP heights are"),
                [tr("orthometric (above the geoid)"), tr("ellipsoidal")],
                defaultValue=0,
            ),
            tr("RPC heights are ellipsoidal: orthometric heights are converted with the geoid below."),
        )
        add(
            QgsProcessingParameterString(
                self.GEOID, tr("Geoid (grid or vertical CRS)"), defaultValue="egm96_15.gtx", optional=True
            ),
            tr("For orthometric heights: a PROJ geoid grid (egm96_15.gtx) or a vertical CRS (EPSG:3855)."),
        )
        add(
            QgsProcessingParameterEnum(
                self.MODEL,
                tr("Correction model"),
                [tr("shift (≥ 1 GCP)"), tr("shift and drift (≥ 2 GCPs)"), tr("affine (≥ 3 GCPs)")],
                defaultValue=0,
            ),
            tr("Shift: 2 parameters; shift and drift: a shift drifting along the rows (time); affine: 6."),
        )
        add(
            QgsProcessingParameterString(self.CHECK_IDS, tr("Check-point ids"), optional=True),
            tr("Comma-separated ids of GCPs kept out of the fit and used as check points."),
        )
        add(
            QgsProcessingParameterNumber(
                self.BLUNDER_THRESHOLD,
                tr("Blunder threshold (standardized residual)"),
                QgsProcessingParameterNumber.Double,
                3.0,
                minValue=1.0,
            ),
            tr("GCPs whose standardized residual exceeds it are flagged."),
            True,
        )
        add(
            QgsProcessingParameterBoolean(self.OVERWRITE, tr("Overwrite an existing refined VRT"), False),
            tr("Replace <name>_refined.vrt if it exists (never the input)."),
        )
        add(
            VrtDestination(self.OUTPUT, tr("Refined RPC raster (VRT)"), optional=True),
            tr(
                "A .vrt file (another extension is refused before the run). "
                "Default: <name>_refined.vrt beside the image."
            ),
        )
        add(
            QgsProcessingParameterFileDestination(
                self.REPORT_HTML, tr("HTML report"), "HTML (*.html)", optional=True
            ),
            tr("Default: beside the refined VRT."),
        )
        add(
            QgsProcessingParameterFileDestination(
                self.REPORT_JSON, tr("JSON report"), "JSON (*.json)", optional=True
            ),
            tr("Default: beside the refined VRT."),
        )
        add(
            QgsProcessingParameterFile(
                self.OWNER_PROJECT,
                tr("Orientation project the VRT belongs to"),
                optional=True,
                extension="json",
            ),
            tr("Recorded in the refined VRT, so that the Ground control dock may replace its own output."),
            True,
        )
        for key, label in (
            ("SIGMA0_PX", tr("σ0 (px)")), ("RMS_BEFORE_PX", tr("RMS at GCPs before (px)")),
            ("RMS_AFTER_PX", tr("RMS at GCPs after (px)")), ("CHECK_RMS_PX", tr("RMS at check points (px)")),
            ("LOO_RMS_PX", tr("Leave-one-out RMS (px)")), ("LOO_RMS_M", tr("Leave-one-out RMS (m)")),
        ):  # fmt: skip
            self.addOutput(QgsProcessingOutputNumber(key, label))
        self.addOutput(QgsProcessingOutputString("BLUNDERS", tr("Suspected blunders")))

    def checkParameterValues(self, parameters, context):  # noqa: N802 (QGIS API name)
        """The dialog's (and processing.run's, qgis_process's) check before a run: an OUTPUT
        named with another extension than .vrt (x.tif) is refused, naming the .vrt path, so
        that the file the user named is not silently another one."""
        ok, message = super().checkParameterValues(parameters, context)
        wrong = self._wrong_extension(parameters, context) if ok else None
        return (False, wrong) if wrong else (ok, message)

    def _wrong_extension(self, parameters, context) -> str | None:
        misnamed = misnamed_vrt(self, parameters, context, self.OUTPUT)
        if misnamed is None:
            return None
        output, vrt = misnamed
        return tr(
            "The refined RPC raster is a VRT (a small XML file referring to the image): name the "
            "output {vrt} instead of {output}."
        ).format(vrt=vrt, output=output)

    # ------------------------------------------------------------------ GCPs
    def prepareAlgorithm(self, parameters, context, feedback) -> bool:
        super().prepareAlgorithm(parameters, context, feedback)
        self._layer = ([], None)
        self._layer_error = None
        try:
            self._layer = _layer_gcps(self, parameters, context)
        except QgsProcessingException as exc:
            self._layer_error = exc
        return True

    def _gcps(self, parameters, context):
        """(ControlPoints, default CRS, input files) from the file or the layer."""
        from ..core import project as pj

        if getattr(self, "_layer_error", None) is not None:
            raise self._layer_error
        layer_gcps, layer_crs = getattr(self, "_layer", None) or _layer_gcps(self, parameters, context)
        path = self.parameterAsFile(parameters, self.GCPS, context)
        crs = self.parameterAsCrs(parameters, self.GCP_CRS, context)
        default_crs = crs.toWkt() if crs.isValid() else None
        if path and layer_gcps:
            raise QgsProcessingException(tr("Give the GCPs either as a file or as a layer, not both."))
        if layer_gcps:
            return layer_gcps, layer_crs, []
        if not path:
            raise QgsProcessingException(
                tr("No GCPs: give a GCP file (.csv or .points) or a GCP point layer.")
            )
        if path.lower().endswith(".points"):
            pf = pj.read_georeferencer_points(path)
            return pf.gcps, pf.crs or default_crs, [("GCPS", path)]
        return pj.read_gcp_csv(path), default_crs, [("GCPS", path)]

    def _fill_heights(self, gcps, default_crs, dem, feedback) -> None:
        missing = [g for g in gcps if g.enabled and g.z is None]
        if not missing or dem is None:
            return
        for crs in {g.crs or default_crs for g in missing}:
            if not crs:
                raise QgsProcessingException(tr("The GCPs' CRS is not known: give the GCP CRS."))
            heights_from_dem([g for g in missing if (g.crs or default_crs) == crs], dem.source(), crs)
        feedback.pushInfo(tr("Heights from the DEM for ") + ", ".join(str(g.id) for g in missing))

    # ------------------------------------------------------------------ run
    def processAlgorithm(self, parameters, context, feedback):
        """Long because it reads the parameters, runs the refinement and reports, in that order."""
        from ..core import files
        from ..core import project as pj
        from ..core import report as rp

        raster = self.raster_parameter(parameters, self.INPUT, context)
        if raster is None or not raster.isValid():
            raise QgsProcessingException(tr("The RPC raster cannot be opened."))
        dem = self.raster_parameter(parameters, self.DEM, context)
        model = MODELS[self.parameterAsEnum(parameters, self.MODEL, context)]
        heights = HEIGHTS[self.parameterAsEnum(parameters, self.HEIGHTS, context)]
        geoid = (self.parameterAsString(parameters, self.GEOID, context) or "").strip() or None
        checks = {
            s.strip() for s in (self.parameterAsString(parameters, self.CHECK_IDS, context) or "").split(",")
        }
        beside, load_into = default_destination(parameters.get(self.OUTPUT))
        output = None if beside else self.parameterAsOutputLayer(parameters, self.OUTPUT, context)
        wrong = self._wrong_extension(parameters, context)
        if wrong:  # a caller that skipped checkParameterValues: still nothing written
            raise QgsProcessingException(wrong)
        if output and not output.lower().endswith(".vrt"):
            output = output + ".vrt"  # no extension: the default one, as QGIS adds it
        try:
            gcps, default_crs, gcp_inputs = self._gcps(parameters, context)
            unknown = sorted(checks - {str(g.id) for g in gcps} - {""})
            if unknown:
                msg = tr("Check-point ids that are not among the GCPs (check the spelling): ")
                raise QgsProcessingException(msg + ", ".join(unknown))
            for g in gcps:
                if str(g.id) in checks:
                    g.check = True
            self._fill_heights(gcps, default_crs, dem, feedback)
            vrt = output or pj.refined_vrt_path(raster.source())
            base = os.path.splitext(vrt)[0]
            html_path = (
                self.parameterAsFileOutput(parameters, self.REPORT_HTML, context) or base + "_report.html"
            )
            json_path = (
                self.parameterAsFileOutput(parameters, self.REPORT_JSON, context) or base + "_report.json"
            )
            reports = (("REPORT_HTML", html_path), ("REPORT_JSON", json_path))
            inputs = [("INPUT", raster.source()), ("DEM", dem.source() if dem else None), *gcp_inputs]
            files.check_outputs([("OUTPUT", vrt), *reports], inputs, rasters=("INPUT", "DEM"))
            feedback.setProgress(10)
            _, mode = pj.read_source_rpc(raster.source())
            ground = pj.gcp_ground(gcps, default_crs, heights, geoid, mode)
            feedback.pushInfo(tr("Fitting the correction and refitting the RPC…"))
            payload = pj.refine_raster(
                raster.source(), ground, model, output_path=vrt,
                overwrite=self.parameterAsBool(parameters, self.OVERWRITE, context),
                blunder_threshold=self.parameterAsDouble(parameters, self.BLUNDER_THRESHOLD, context),
                report_paths=reports,
                project_path=self.parameterAsFile(parameters, self.OWNER_PROJECT, context) or None,
            )  # fmt: skip
        except OrientationError as exc:
            raise QgsProcessingException(str(exc)) from exc
        feedback.setProgress(90)
        try:
            payload = rp.write_refinement_report(payload, json_path, html_path)
        except OSError as exc:
            raise QgsProcessingException(tr("Cannot write the report: ") + str(exc)) from exc
        for note in payload.get("notes") or []:
            feedback.pushWarning(note)
        r = payload["refinement"]
        feedback.pushInfo(
            tr(
                "{model}: σ0 {s0} px; GCP RMS {before} → {after} px; check RMS {check} px; leave-one-out "
                "{loo} px ({loo_m} m); the refined RPC through GDAL is {gdal} px from the refined model"
            ).format(
                model=model,
                s0=_f(r["sigma0_px"]),
                before=_f(r["fit_rms_before_px"]),
                after=_f(r["fit_rms_after_px"]),
                check=_f(r["check_rms_after_px"]),
                loo=_f(r["loo_rms_px"]),
                loo_m=_f(r["loo_rms_m"]),
                gdal=_f(payload["refined_rpc"]["gdal_max_px"], 6),
            )  # fmt: skip
        )
        written = payload["outputs"]["refined_vrt"]
        load_written(context, output, written, load_into)
        feedback.setProgress(100)
        return {
            self.OUTPUT: written, self.REPORT_HTML: html_path, self.REPORT_JSON: json_path,
            "SIGMA0_PX": r["sigma0_px"], "RMS_BEFORE_PX": r["fit_rms_before_px"],
            "RMS_AFTER_PX": r["fit_rms_after_px"], "CHECK_RMS_PX": r["check_rms_after_px"],
            "LOO_RMS_PX": r["loo_rms_px"], "LOO_RMS_M": r["loo_rms_m"],
            "BLUNDERS": ", ".join(str(p["id"]) for p in r["points"] if p["blunder"]),
        }  # fmt: skip


def _f(v, digits: int = 3) -> str:
    return "n/a" if v is None else f"{v:.{digits}f}"
