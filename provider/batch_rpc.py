"""Processing algorithm `rpcortho:batchrpc`: a table of photos with known exterior orientations
+ one camera → an RPC VRT per photo and one summary report (HTML + JSON).

The work is core.project.batch (`run_batch`): each photo's rigorous model from the camera, its
interior orientation (the digital camera's pixel size, or the row's fiducial CSV) and the row's
exterior orientation; the terrain-independent RPC fit; the VRT; GDAL's RPC transformer against
the rigorous model. A bad row fails alone with its reason (line, photo, field); the summary
lists every row. Parameters are named at the top of the class.
"""

from __future__ import annotations

import os

from qgis.core import (
    QgsProcessing,
    QgsProcessingAlgorithm,
    QgsProcessingException,
    QgsProcessingOutputMultipleLayers,
    QgsProcessingOutputNumber,
    QgsProcessingParameterBoolean,
    QgsProcessingParameterCrs,
    QgsProcessingParameterEnum,
    QgsProcessingParameterFile,
    QgsProcessingParameterFileDestination,
    QgsProcessingParameterFolderDestination,
    QgsProcessingParameterNumber,
    QgsProcessingParameterRasterLayer,
)
from qgis.PyQt.QtCore import QCoreApplication

from ..core import OrientationError
from .rasters import MainThreadRasters

CONVENTIONS = ("omega-phi-kappa", "yaw-pitch-roll", "phi-omega-kappa")
FRAMES = ("enu", "projected")
HEIGHTS = ("consistent", "ellipsoidal")


def tr(text: str) -> str:
    return QCoreApplication.translate("BatchRpc", text)


def _folder_value(parameters, name) -> bool:
    """True when a folder was given (not empty, not a temporary output)."""
    v = parameters.get(name)
    return v not in (None, "", QgsProcessing.TEMPORARY_OUTPUT)


class BatchRpcAlgorithm(MainThreadRasters, QgsProcessingAlgorithm):
    TABLE = "TABLE"
    CAMERA = "CAMERA"
    CRS = "CRS"
    ANGLES = "ANGLES"
    HEIGHTS = "HEIGHTS"
    PIXEL_SIZE_UM = "PIXEL_SIZE_UM"
    HEIGHT_MIN = "HEIGHT_MIN"
    HEIGHT_MAX = "HEIGHT_MAX"
    DEM = "DEM"
    RASTER_PARAMETERS = (DEM,)  # resolved in the main thread (provider/rasters.py)
    ORDER = "ORDER"
    USE_DISTORTION = "USE_DISTORTION"
    REFRACTION = "REFRACTION"
    FRAME = "FRAME"
    OVERWRITE = "OVERWRITE"
    OUTPUT_FOLDER = "OUTPUT_FOLDER"
    REPORT_HTML = "REPORT_HTML"
    REPORT_JSON = "REPORT_JSON"

    def name(self) -> str:
        return "batchrpc"

    def displayName(self) -> str:
        return tr("Batch RPC VRTs from known orientations")

    def group(self) -> str:
        return tr("Frame photos")

    def groupId(self) -> str:
        return "framephotos"

    def shortHelpString(self) -> str:
        return tr(
            "Writes an RPC VRT for every photo of a CSV table of known exterior orientations (one row "
            "per photo: photo, x, y, z and omega, phi, kappa or yaw, pitch, roll in degrees), all "
            "taken with one camera, and one summary report (HTML and JSON) with the status of every "
            "row. A row that cannot be done (a missing or non-numeric field, an unknown angle "
            "convention, a missing photo, an output that would replace an input) is listed as failed "
            "with its reason; the other photos go on. Each RPC is checked through GDAL's RPC "
            "transformer against the rigorous camera model."
        )

    def createInstance(self):
        return BatchRpcAlgorithm()

    def initAlgorithm(self, config=None):
        def add(param, help_text, advanced=False):
            param.setHelp(help_text)
            if advanced:
                param.setFlags(param.flags() | param.FlagAdvanced)
            self.addParameter(param)

        add(
            QgsProcessingParameterFile(self.TABLE, tr("Photo table (CSV)"), extension="csv"),
            tr(
                "One row per photo. Columns: photo (the image file, relative to the CSV's folder or "
                "absolute), x, y, z (projection centre, metres), omega, phi, kappa or yaw, pitch, roll "
                "(degrees); optional: convention (opk or ypr, for this row), fiducials (a fiducial CSV "
                "id,col,row of a film scan)."
            ),
        )
        add(
            QgsProcessingParameterFile(self.CAMERA, tr("Camera calibration JSON"), extension="json"),
            tr(
                "The one camera of all photos: focal_mm, principal_point_mm (from the image centre for a "
                "digital camera, ξ right, η up) or principal_point_px, pixel_size_um or sensor_size_mm, "
                "the distortion (table or Brown lens); fiducials_mm for film scans."
            ),
        )
        add(
            QgsProcessingParameterCrs(self.CRS, tr("CRS of the table (projected)")),
            tr("The projected CRS of x, y; omega, phi, kappa are angles in this grid's frame."),
        )
        add(
            QgsProcessingParameterEnum(
                self.ANGLES,
                tr("Angle convention"),
                options=[
                    tr("ω, φ, κ (Rω·Rφ·Rκ, camera to ground)"),
                    tr("yaw, pitch, roll (GNSS/IMU)"),
                    tr("phi, omega, kappa (R = Rφ·Rω·Rκ)"),
                ],
                defaultValue=0,
            ),
            tr(
                "omega, phi, kappa: the photogrammetric angles in the projected grid. yaw, pitch, roll: "
                "aerospace angles of the aircraft (yaw clockwise from true north, pitch nose up, roll "
                "right wing down), camera looking down with its image top forward; the meridian "
                "convergence is applied. A row's convention column overrides this."
            ),
        )
        add(
            QgsProcessingParameterEnum(
                self.HEIGHTS,
                tr("Heights' datum"),
                options=[tr("As given, the DEM's datum (consistent)"), tr("Ellipsoidal")],
                defaultValue=0,
            ),
            tr(
                "Consistent: z and the terrain heights are in the DEM's vertical datum (e.g. orthometric), "
                "which the RPC heights carry. Ellipsoidal: they are ellipsoidal heights; Orthorectify "
                "then gives GDAL ellipsoidal DEM heights."
            ),
        )
        add(
            QgsProcessingParameterNumber(
                self.PIXEL_SIZE_UM,
                tr("Digital camera pixel size (µm)"),
                type=QgsProcessingParameterNumber.Double,
                minValue=0.0,
                optional=True,
            ),
            tr(
                "The sensor's pixel pitch, if the camera file does not give it; leave empty for film scans "
                "(every row gives a fiducial CSV)."
            ),
        )
        for key, label in (
            (self.HEIGHT_MIN, tr("Lowest terrain height (m)")),
            (self.HEIGHT_MAX, tr("Highest terrain height (m)")),
        ):
            add(
                QgsProcessingParameterNumber(
                    key, label, type=QgsProcessingParameterNumber.Double, optional=True
                ),
                tr(
                    "The RPCs are fitted over the terrain's height range (in the heights' datum); leave both "
                    "empty to take each photo's from the DEM."
                ),
            )
        add(
            QgsProcessingParameterRasterLayer(self.DEM, tr("DEM for the terrain heights"), optional=True),
            tr(
                "Without a height range: each photo's lowest and highest terrain height from this DEM over "
                "its footprint (+10 %). Its heights must be in the heights' datum."
            ),
        )
        add(
            QgsProcessingParameterEnum(self.ORDER, tr("RPC order"), options=["1", "2", "3"], defaultValue=2),
            tr("Polynomial order of the RPC (3 = full RPC00B)."),
        )
        add(
            QgsProcessingParameterBoolean(
                self.USE_DISTORTION, tr("Include lens distortion"), defaultValue=True
            ),
            tr("Model the camera's calibrated radial distortion."),
            advanced=True,
        )
        add(
            QgsProcessingParameterEnum(
                self.FRAME,
                tr("Ground frame"),
                options=[
                    tr("Rigorous local ENU (recommended)"),
                    tr("Projected flat frame (published method)"),
                ],
                defaultValue=0,
            ),
            tr(
                "Rigorous: each photo in a local east-north-up frame at its nadir (Earth curvature and the "
                "map projection's scale accounted for; the angles carried from the grid into it). "
                "Projected: the table's grid taken as a flat frame."
            ),
            advanced=True,
        )
        add(
            QgsProcessingParameterBoolean(self.REFRACTION, tr("Atmospheric refraction"), defaultValue=True),
            tr("The standard atmosphere's refraction (Bertram) at each photo's flying height."),
            advanced=True,
        )
        add(
            QgsProcessingParameterBoolean(self.OVERWRITE, tr("Overwrite existing VRTs"), defaultValue=False),
            tr(
                "Replace a VRT of the same name; if off, an existing VRT fails its row. Inputs are never "
                "replaced."
            ),
        )
        add(
            QgsProcessingParameterFolderDestination(
                self.OUTPUT_FOLDER, tr("Folder of the VRTs"), optional=True, createByDefault=False
            ),
            tr("Where the VRTs (<photo name>.vrt) go; empty: beside each photo."),
        )
        add(
            QgsProcessingParameterFileDestination(
                self.REPORT_HTML, tr("Summary report (HTML)"), fileFilter="HTML (*.html)", optional=True
            ),
            tr(
                "Default: <table name>_batch_report.html beside the table. A report of an earlier run "
                "is kept as .bak; a file of this name that RPC Ortho did not write is never replaced."
            ),
        )
        add(
            QgsProcessingParameterFileDestination(
                self.REPORT_JSON, tr("Summary report (JSON)"), fileFilter="JSON (*.json)", optional=True
            ),
            tr(
                "Default: <table name>_batch_report.json beside the table. A report of an earlier run "
                "is kept as .bak; a file of this name that RPC Ortho did not write is never replaced."
            ),
        )
        self.addOutput(QgsProcessingOutputNumber("SUCCEEDED", tr("Photos written")))
        self.addOutput(QgsProcessingOutputNumber("FAILED", tr("Photos failed")))
        self.addOutput(QgsProcessingOutputMultipleLayers("VRTS", tr("VRTs written")))

    # ------------------------------------------------------------------ helpers
    def _settings(self, parameters, context):
        from ..core import files
        from ..core import project as pj

        crs = self.parameterAsCrs(parameters, self.CRS, context)
        if not crs.isValid():
            raise QgsProcessingException(tr("Give the CRS of the photo table."))
        pixel = parameters.get(self.PIXEL_SIZE_UM)
        pixel = (
            None if pixel in (None, "") else self.parameterAsDouble(parameters, self.PIXEL_SIZE_UM, context)
        )
        folder = None
        if _folder_value(parameters, self.OUTPUT_FOLDER):
            folder = self.parameterAsFileOutput(parameters, self.OUTPUT_FOLDER, context)
            files.make_output_folder("OUTPUT_FOLDER", folder)
        given = [parameters.get(k) not in (None, "") for k in (self.HEIGHT_MIN, self.HEIGHT_MAX)]
        if given[0] != given[1]:
            raise QgsProcessingException(
                tr(
                    "Give both the lowest and the highest terrain height, or neither (to take them from the "
                    "DEM)."
                )
            )
        dem = self.raster_parameter(parameters, self.DEM, context)
        return pj.BatchSettings(
            crs=crs.authid() or crs.toWkt(),
            height_range_m=(
                (
                    self.parameterAsDouble(parameters, self.HEIGHT_MIN, context),
                    self.parameterAsDouble(parameters, self.HEIGHT_MAX, context),
                )
                if all(given)
                else None
            ),
            dem=dem.source() if dem is not None else None,
            heights=HEIGHTS[self.parameterAsEnum(parameters, self.HEIGHTS, context)],
            order=self.parameterAsEnum(parameters, self.ORDER, context) + 1,
            use_distortion=self.parameterAsBool(parameters, self.USE_DISTORTION, context),
            refraction=self.parameterAsBool(parameters, self.REFRACTION, context),
            pixel_size_um=pixel if pixel else None,
            output_folder=folder,
            overwrite=self.parameterAsBool(parameters, self.OVERWRITE, context),
            frame=FRAMES[self.parameterAsEnum(parameters, self.FRAME, context)],
        )

    def _reports(self, parameters, context, table):
        stem = os.path.splitext(table)[0] + "_batch_report"
        html = self.parameterAsFileOutput(parameters, self.REPORT_HTML, context) or stem + ".html"
        json_ = self.parameterAsFileOutput(parameters, self.REPORT_JSON, context) or stem + ".json"
        return [("REPORT_HTML", html), ("REPORT_JSON", json_)]

    def _check_reports(self, reports, rows, inputs):
        """The reports against every input (the table, the camera, each photo and the files GDAL
        reads for it, the fiducial CSVs) and each other, before anything is written; an existing
        report must be one of ours (its previous version is kept as .bak, checked too)."""
        from ..core import files
        from ..core import project as pj

        photos = [(f"photo {r.photo}", r.path) for r in rows if os.path.exists(r.path)]
        fids = [(f"fiducials of {r.photo}", r.fiducials) for r in rows if r.fiducials]
        try:
            rasters = ["DEM"] + [label for label, _ in photos]
            files.check_outputs(reports, inputs + photos + fids, rasters=rasters)
            backups = pj.check_report_paths(dict(reports)["REPORT_JSON"], dict(reports)["REPORT_HTML"])
            files.check_outputs(reports + backups, inputs + photos + fids, rasters=rasters)
        except OrientationError as exc:
            raise QgsProcessingException(str(exc)) from exc

    # ------------------------------------------------------------------ run
    def processAlgorithm(self, parameters, context, feedback):
        from ..core import project as pj

        table = self.parameterAsFile(parameters, self.TABLE, context)
        camera_path = self.parameterAsFile(parameters, self.CAMERA, context)
        convention = CONVENTIONS[self.parameterAsEnum(parameters, self.ANGLES, context)]
        try:
            settings = self._settings(parameters, context)
            settings.check()
            rows, failures = pj.read_photo_table(table, convention)
            camera = pj.read_camera_json(camera_path)
        except OrientationError as exc:
            raise QgsProcessingException(str(exc)) from exc
        inputs = [("TABLE", table), ("CAMERA", camera_path)]
        reports = self._reports(parameters, context, table)
        self._check_reports(reports, rows, inputs + [("DEM", settings.dem)])
        total = len(rows) + len(failures)
        feedback.pushInfo(
            tr("Photo table: ")
            + f"{total} "
            + tr("rows, ")
            + f"{len(failures)} "
            + tr("refused by the reader")
        )

        def progress(done, n, photo):
            feedback.setProgress(100.0 * done / max(n, 1))
            if photo:
                feedback.pushInfo(f"[{done + 1}/{n}] {photo}")
            return not feedback.isCanceled()

        try:
            result = pj.run_batch(rows, camera, settings, failures, inputs, reports, progress)
        except OrientationError as exc:
            raise QgsProcessingException(str(exc)) from exc
        for r in result.results:
            feedback.pushInfo(f"{r.row.photo}: {r.output} (GDAL vs rigorous max {r.gdal_max_px:.5f} px)")
        for f in result.failures:
            feedback.pushWarning(f.message())
        report = pj.summary_report(result, settings, table, camera_path, convention)
        html, json_ = reports[0][1], reports[1][1]
        try:
            pj.write_batch_report(report, json_, html)
        except OrientationError as exc:  # a file of a report's name appeared during the run
            raise QgsProcessingException(str(exc)) from exc
        except OSError as exc:
            raise QgsProcessingException(tr("Cannot write the summary report: ") + str(exc)) from exc
        counts = report["counts"]
        feedback.pushInfo(
            f"{counts['succeeded']} "
            + tr("succeeded, ")
            + f"{counts['failed']} "
            + tr("failed; report: ")
            + html
        )
        if result.cancelled:
            raise QgsProcessingException(
                tr(
                    "Cancelled: the VRTs written so far are complete; the summary report lists the rows "
                    "not run: "
                )
                + html
            )
        if counts["succeeded"] == 0:
            raise QgsProcessingException(tr("No photo succeeded; the summary report lists why: ") + html)
        return {
            self.OUTPUT_FOLDER: settings.output_folder,
            self.REPORT_HTML: html,
            self.REPORT_JSON: json_,
            "SUCCEEDED": counts["succeeded"],
            "FAILED": counts["failed"],
            "VRTS": [r.output for r in result.results],
        }
