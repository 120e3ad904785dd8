"""Processing algorithm `rpcortho:detectfiducials`: batch interior orientation of a folder of
scans of one camera.

For every scan (core.project.fiducial_batch): the camera's fiducial marks found automatically
(core.frame.fiducials: an overview, then windows at full resolution), the interior
orientation fitted, and the scan's project file written beside it — created, or only its
fiducials updated (manual marks are kept unless REPLACE_MANUAL; the previous file is kept as
.bak). A summary table (CSV) lists every scan with its marks found, flagged marks and why,
the IO RMS, the orientation and the time taken.
"""

from __future__ import annotations

import json
import os

from qgis.core import (
    QgsProcessingAlgorithm,
    QgsProcessingException,
    QgsProcessingOutputNumber,
    QgsProcessingParameterBoolean,
    QgsProcessingParameterFile,
    QgsProcessingParameterFileDestination,
    QgsProcessingParameterNumber,
    QgsProcessingParameterString,
)
from qgis.PyQt.QtCore import QCoreApplication

from ..core import OrientationError


def tr(text: str) -> str:
    return QCoreApplication.translate("DetectFiducials", text)


class DetectFiducialsAlgorithm(QgsProcessingAlgorithm):
    FOLDER = "FOLDER"
    CAMERA = "CAMERA"
    PATTERN = "PATTERN"
    PIXEL_SIZE_UM = "PIXEL_SIZE_UM"
    REPLACE_MANUAL = "REPLACE_MANUAL"
    SUMMARY = "SUMMARY"

    def name(self) -> str:
        return "detectfiducials"

    def displayName(self) -> str:
        return tr("Detect fiducials (batch interior orientation)")

    def group(self) -> str:
        return tr("Frame photos")

    def groupId(self) -> str:
        return "framephotos"

    def shortHelpString(self) -> str:
        return tr(
            "Finds the fiducial marks of every scan in a folder, all taken with one camera, fits each "
            "scan's interior orientation and writes its project file (<scan>.rpcortho.json) with the "
            "marks and their residuals. Marks that cannot be trusted (scratched, dark, cut off, "
            "inconsistent with the others) are flagged and left out, never guessed. A project whose "
            "marks were placed by hand is left unchanged unless 'Replace manual marks' is set. The "
            "summary table lists every scan: marks found, flagged marks and why, RMS, orientation, "
            "seconds."
        )

    def createInstance(self):
        return DetectFiducialsAlgorithm()

    def initAlgorithm(self, config=None):
        def add(param, help_text):
            param.setHelp(help_text)
            self.addParameter(param)

        add(
            QgsProcessingParameterFile(
                self.FOLDER, tr("Folder of scans"), behavior=QgsProcessingParameterFile.Folder
            ),
            tr("The folder holding the raw scans of one camera."),
        )
        add(
            QgsProcessingParameterFile(self.CAMERA, tr("Camera calibration JSON"), extension="json"),
            tr(
                "The camera: fiducials_mm (the calibrated layout) and fiducial_mark (kind: cross, dot, "
                "circle_dot or ring_cross; size_mm, line_mm, dot_mm; polarity bright or dark), as the "
                "Fiducials dock saves it."
            ),
        )
        add(
            QgsProcessingParameterString(self.PATTERN, tr("File name patterns"), defaultValue="*.tif;*.tiff"),
            tr("Which files of the folder are scans, separated by ';' (case-insensitive)."),
        )
        add(
            QgsProcessingParameterNumber(
                self.PIXEL_SIZE_UM,
                tr("Scan pixel size (µm)"),
                type=QgsProcessingParameterNumber.Double,
                minValue=0.0,
                optional=True,
            ),
            tr("The scanner's pixel size; empty: estimated from the scan's size (240 mm of film)."),
        )
        add(
            QgsProcessingParameterBoolean(
                self.REPLACE_MANUAL, tr("Replace manual marks"), defaultValue=False
            ),
            tr("Also replace marks placed by hand in existing projects (the previous file is kept as .bak)."),
        )
        add(
            QgsProcessingParameterFileDestination(
                self.SUMMARY, tr("Summary table"), fileFilter="CSV (*.csv)", optional=True
            ),
            tr("One row per scan. Default: fiducials_summary.csv in the folder of scans."),
        )
        self.addOutput(QgsProcessingOutputNumber("SCANS", tr("Scans")))
        self.addOutput(QgsProcessingOutputNumber("PROJECTS_WRITTEN", tr("Projects written")))
        self.addOutput(QgsProcessingOutputNumber("MARKS_FLAGGED", tr("Flagged marks")))
        self.addOutput(QgsProcessingOutputNumber("SECONDS_PER_SCAN", tr("Seconds per scan")))

    def _camera(self, path: str):
        from ..core import project as cp

        try:
            with open(path, encoding="utf-8-sig") as f:
                doc = json.load(f)
        except (OSError, ValueError) as exc:
            raise QgsProcessingException(tr("The camera file cannot be read: ") + str(exc)) from exc
        try:
            camera = cp.camera_from_json_dict(doc)
            mark = cp.fiducial_marks_from_json(doc)
        except OrientationError as exc:
            raise QgsProcessingException(str(exc)) from exc
        if mark is None:
            raise QgsProcessingException(
                tr(
                    "The camera file names no fiducial_mark: choose the mark kind in the Fiducials dock "
                    "and save the camera, or add fiducial_mark to the file."
                )
            )
        if len(camera.fiducials_mm) < 3:
            raise QgsProcessingException(
                tr("The camera file needs at least 3 calibrated fiducials (fiducials_mm).")
            )
        return camera, mark

    def processAlgorithm(self, parameters, context, feedback):
        from ..core import project as cp
        from ..core.files import check_outputs, write_atomically

        folder = self.parameterAsFile(parameters, self.FOLDER, context)
        camera, mark = self._camera(self.parameterAsFile(parameters, self.CAMERA, context))
        pixel = (
            self.parameterAsDouble(parameters, self.PIXEL_SIZE_UM, context)
            if parameters.get(self.PIXEL_SIZE_UM) not in (None, "")
            else 0.0
        )
        try:
            scans = cp.scans_in(folder, self.parameterAsString(parameters, self.PATTERN, context))
        except OrientationError as exc:
            raise QgsProcessingException(str(exc)) from exc
        if not scans:
            raise QgsProcessingException(tr("No scan in the folder matches the file name patterns."))
        summary = self.parameterAsFileOutput(parameters, self.SUMMARY, context)
        if not summary or summary.endswith(".file"):
            summary = os.path.join(folder, "fiducials_summary.csv")
        inputs = [(f"scan {os.path.basename(s)}", s) for s in scans]
        inputs += [(f"project of {os.path.basename(s)}", cp.default_project_path(s)) for s in scans]
        try:
            check_outputs(
                [("SUMMARY", summary)], inputs, rasters=[label for label, _ in inputs[: len(scans)]]
            )
        except OrientationError as exc:
            raise QgsProcessingException(str(exc)) from exc

        def progress(fraction, name):
            feedback.setProgress(100.0 * fraction)
            return not feedback.isCanceled()

        rows = cp.batch_interior_orientation(
            scans,
            camera,
            mark,
            pixel or None,
            self.parameterAsBool(parameters, self.REPLACE_MANUAL, context),
            progress,
        )
        for r in rows:
            feedback.pushInfo(
                f"{r['scan']}: {r['status']} — {r.get('marks_found', 0)}/{r['marks_total']} marks, "
                f"RMS {r.get('rms_px', '')} px, {r.get('seconds', '')} s"
            )
            if r.get("flagged"):
                feedback.pushWarning(f"{r['scan']}: {r['flagged']}")
        try:
            write_atomically(summary, cp.summary_csv(rows).encode("utf-8"))
        except OSError as exc:
            raise QgsProcessingException(tr("Cannot write the summary table: ") + str(exc)) from exc
        written = sum(
            1 for r in rows if r["status"] in ("created", "updated") or r["status"].startswith("replaced")
        )
        flagged = sum(len(r["flagged"].split("; ")) for r in rows if r.get("flagged"))
        seconds = [float(r["seconds"]) for r in rows if r.get("seconds") != ""]
        per_scan = sum(seconds) / len(seconds) if seconds else 0.0
        feedback.pushInfo(tr("Seconds per scan: {s:.2f}").format(s=per_scan))
        return {
            self.SUMMARY: summary,
            "SCANS": len(rows),
            "PROJECTS_WRITTEN": written,
            "MARKS_FLAGGED": flagged,
            "SECONDS_PER_SCAN": per_scan,
        }
