"""Processing algorithm `rpcortho:solveorientation`: an orientation project → its accuracy report.

A building block: it solves interior and exterior orientation (core.project.orientation) and
writes the HTML and JSON reports (core.report) without fitting or writing RPCs — for
checking GCPs before generating RPCs, or in a model.
"""

from __future__ import annotations

import os

from qgis.core import (
    QgsProcessingAlgorithm,
    QgsProcessingException,
    QgsProcessingOutputNumber,
    QgsProcessingOutputString,
    QgsProcessingParameterBoolean,
    QgsProcessingParameterFile,
    QgsProcessingParameterFileDestination,
)
from qgis.PyQt.QtCore import QCoreApplication

from ..core import OrientationError
from .geometry_params import apply_geometry_choices, geometry_parameters


def tr(text: str) -> str:
    return QCoreApplication.translate("SolveOrientation", text)


def _check_paths(project, path: str, html_path: str, json_path: str, svg_path: str) -> None:
    """core.files.paths.check_outputs before anything is written: the reports and the residual SVG
    against the project file (and its .bak), the scan (every file GDAL reads for it), the
    project's DEM and each other."""
    from ..core import files

    inputs = [
        ("PROJECT", path),
        ("PROJECT backup", path + ".bak"),
        ("scan", project.image.path),
        ("project DEM", project.settings.dem),
    ]
    outputs = [("REPORT_HTML", html_path), ("REPORT_JSON", json_path), ("residual SVG", svg_path)]
    try:
        files.check_outputs(outputs, inputs, rasters=("scan", "project DEM"))
    except OrientationError as exc:
        raise QgsProcessingException(str(exc)) from exc


class SolveOrientationAlgorithm(QgsProcessingAlgorithm):
    PROJECT = "PROJECT"
    USE_DISTORTION = "USE_DISTORTION"
    REPORT_HTML = "REPORT_HTML"
    REPORT_JSON = "REPORT_JSON"

    def name(self) -> str:
        return "solveorientation"

    def displayName(self) -> str:
        return tr("Solve orientation (report only)")

    def group(self) -> str:
        return tr("Frame photos")

    def groupId(self) -> str:
        return "framephotos"

    def shortHelpString(self) -> str:
        return tr(
            "Solves the interior orientation (fiducials) and the exterior orientation (space "
            "resection from GCPs) of an orientation project and writes the accuracy report: "
            "interior RMS, exterior orientation with standard deviations, residuals per GCP and "
            "at check points, image scale and GSD. No RPC is written."
        )

    def createInstance(self):
        return SolveOrientationAlgorithm()

    def initAlgorithm(self, config=None):
        p = QgsProcessingParameterFile(
            self.PROJECT, tr("Orientation project (.rpcortho.json)"), extension="json"
        )
        p.setHelp(tr("The orientation project saved by the plugin (camera, fiducials, GCPs, settings)."))
        self.addParameter(p)
        p = QgsProcessingParameterBoolean(
            self.USE_DISTORTION, tr("Include lens distortion"), defaultValue=True
        )
        p.setHelp(tr("Correct the measured image points for the calibrated radial distortion."))
        self.addParameter(p)
        for p, help_text in geometry_parameters():
            p.setHelp(help_text)
            p.setFlags(p.flags() | p.FlagAdvanced)
            self.addParameter(p)
        p = QgsProcessingParameterFileDestination(
            self.REPORT_HTML, tr("HTML report"), fileFilter="HTML (*.html)", optional=True
        )
        p.setHelp(tr("Accuracy report for people. Default: beside the project file."))
        self.addParameter(p)
        p = QgsProcessingParameterFileDestination(
            self.REPORT_JSON, tr("JSON report"), fileFilter="JSON (*.json)", optional=True
        )
        p.setHelp(tr("The same numbers for programs (units in the key names). Default: beside the project."))
        self.addParameter(p)
        self.addOutput(QgsProcessingOutputNumber("RIGOROUS_RMS_PX", tr("RMS at GCPs (px)")))
        self.addOutput(QgsProcessingOutputNumber("RIGOROUS_RMS_M", tr("RMS at GCPs (m)")))
        self.addOutput(QgsProcessingOutputNumber("CHECK_RMS_M", tr("RMS at check points (m)")))
        self.addOutput(QgsProcessingOutputNumber("GSD_M", tr("Approximate GSD (m)")))
        self.addOutput(QgsProcessingOutputString("BLUNDERS", tr("Suspected blunders")))

    def processAlgorithm(self, parameters, context, feedback):
        from ..core import project as pj
        from ..core import report as rp
        from ..core.project import format_orientation_report, orientation_report, solve_project

        path = self.parameterAsFile(parameters, self.PROJECT, context)
        if not path or not os.path.exists(path):
            raise QgsProcessingException(tr("The orientation project file does not exist: ") + str(path))
        try:
            project = pj.load(path)
            project.settings.use_distortion = self.parameterAsBool(parameters, self.USE_DISTORTION, context)
            apply_geometry_choices(self, parameters, context, project.settings)
            feedback.setProgress(10)
            solution = solve_project(project)
            feedback.pushInfo(format_orientation_report(solution))
            if solution.frame_warning:
                feedback.pushWarning(solution.frame_warning)
            report = rp.report_from_orientation(orientation_report(solution), project)
        except OrientationError as exc:
            raise QgsProcessingException(str(exc)) from exc
        feedback.setProgress(80)
        base = (
            path[: -len(pj.PROJECT_SUFFIX)] if path.endswith(pj.PROJECT_SUFFIX) else os.path.splitext(path)[0]
        )
        html_path = (
            self.parameterAsFileOutput(parameters, self.REPORT_HTML, context) or base + "_orientation.html"
        )
        json_path = (
            self.parameterAsFileOutput(parameters, self.REPORT_JSON, context) or base + "_orientation.json"
        )
        svg_path = os.path.splitext(html_path)[0] + "_residuals.svg"
        _check_paths(project, path, html_path, json_path, svg_path)
        try:
            rp.write_report(report, json_path, html_path, svg_path)
        except OSError as exc:
            raise QgsProcessingException(tr("Cannot write the report: ") + str(exc)) from exc
        feedback.pushInfo(rp.format_accuracy_table(report))
        feedback.setProgress(100)
        res = solution.resection
        return {
            self.REPORT_HTML: html_path,
            self.REPORT_JSON: json_path,
            "RIGOROUS_RMS_PX": res.rms_px,
            "RIGOROUS_RMS_M": res.rms_m,
            "CHECK_RMS_M": res.check_rms_m if res.checks else None,
            "GSD_M": (report.get("scale") or {}).get("gsd_m"),
            "BLUNDERS": ", ".join(res.blunders),
        }
