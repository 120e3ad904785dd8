"""The GCP dock's Processing actions (a mixin of GcpDock, moved from gcp_dock.py)."""

from __future__ import annotations

import os

from qgis.core import (
    QgsApplication,
    QgsCoordinateReferenceSystem,
    QgsProcessingAlgRunnerTask,
    QgsProcessingContext,
    QgsProcessingFeedback,
    QgsProject,
    QgsRasterLayer,
)
from qgis.PyQt.QtCore import QCoreApplication, Qt

from .gcp_common import (
    ALG_REFINE,
    ALG_RPC,
)


def tr(text: str) -> str:
    return QCoreApplication.translate("GcpDock", text)


class GcpTasksMixin:
    """GcpDock's Processing actions: RPC VRT, refinement and orthophoto tasks and their reports."""

    # --- processing actions ---------------------------------------------------------------
    def rpc_raster(self) -> str:
        """The raster with RPCs made by "Generate RPC VRT" for this scan ('' if none yet); on an
        RPC scene the refined VRT (Refine RPC), else the scene itself."""
        if self._rpc_raster and os.path.exists(self._rpc_raster):
            return self._rpc_raster
        if getattr(self.session, "rpc_active", False):
            refined = self.default_refined_vrt()
            return refined if os.path.exists(refined) else self.session.scan_path
        guess = self.default_rpc_vrt()
        if guess and os.path.exists(guess):
            return guess
        return ""

    def default_rpc_vrt(self) -> str:
        """Where Generate RPC VRT writes for this scan: the scan's base name beside the project
        file (the project is beside the scan, so: beside the scan); '' without a scan."""
        if not (self.session.scan_path and self.session.project_path):
            return ""
        folder = os.path.dirname(os.path.abspath(self.session.project_path))
        return os.path.join(folder, os.path.splitext(os.path.basename(self.session.scan_path))[0] + ".vrt")

    def default_refined_vrt(self) -> str:
        """Where Refine RPC writes for this scene: ``<scene>_refined.vrt`` beside it."""
        return os.path.splitext(self.session.scan_path)[0] + "_refined.vrt" if self.session.scan_path else ""

    def refine_parameters(self) -> dict:
        """Refine RPC's parameters from the session: the scene, its GCPs (a CSV of the enabled
        GCPs in the system temporary folder, each in its own CRS), the dock's CRS, DEM, heights,
        geoid and model, the dock's own output (marked with the project)."""
        import tempfile

        from ..core import project as pj

        s = self.session
        gcps = [g for g in s.to_project().gcps if g.enabled]
        fd, csv = tempfile.mkstemp(prefix="rpcortho_gcps_", suffix=".csv")
        os.close(fd)
        pj.write_gcp_csv(csv, gcps)
        self._temp_csv = csv
        params = {
            "INPUT": s.scan_path, "GCPS": csv, "GCP_CRS": QgsCoordinateReferenceSystem(s.crs),
            "HEIGHTS": 0 if s.rpc_heights == "orthometric" else 1, "GEOID": s.rpc_geoid or "",
            "MODEL": ("shift", "shift_drift", "affine").index(s.refine_model),
            "OUTPUT": self.default_refined_vrt(), "OWNER_PROJECT": s.project_path,
        }  # fmt: skip
        dem = self.dem_layer()
        if dem is not None:
            params["DEM"] = dem.source()
        return params

    def _drop_temp_csv(self) -> None:
        """Remove Refine RPC's temporary GCP file (`refine_parameters`), if any."""
        if getattr(self, "_temp_csv", None):
            try:
                os.remove(self._temp_csv)
            except OSError:
                pass
            self._temp_csv = None

    def default_ortho(self) -> str:
        """Where Orthorectify writes for this scan: ``<scan>_ortho.tif`` beside it."""
        return os.path.splitext(self.session.scan_path)[0] + "_ortho.tif" if self.session.scan_path else ""

    def algorithm_parameters(self, alg) -> dict:
        """The algorithm's parameters from the session: the autosaved project, the DEM,
        the RPC raster (Orthorectify's input), the GCP CRS as the ortho's CRS and the dock's
        own output paths (`default_rpc_vrt`, `default_ortho`); OVERWRITE is never set here
        (see `_replace_own_output`)."""
        names = {p.name() for p in alg.parameterDefinitions()}
        params = {}
        dem = self.dem_layer()
        if "PROJECT" in names:
            params["PROJECT"] = self.session.project_path
        if "DEM" in names and dem is not None:
            params["DEM"] = dem.source()
        if "INPUT" in names and "PROJECT" not in names:
            params["INPUT"] = self.rpc_raster()
        if "TARGET_CRS" in names and self.session.crs:
            params["TARGET_CRS"] = QgsCoordinateReferenceSystem(self.session.crs)
        if "OUTPUT" in names and "PROJECT" in names and self.default_rpc_vrt():
            params["OUTPUT"] = self.default_rpc_vrt()
        if "OUTPUT" in names and "INPUT" in params and self.session.scan_path:
            params["OUTPUT"] = self.default_ortho()
        if alg.name() == "orthorectify" and self.session.scan_path:
            params.update(self.ortho_options.parameters(self.default_ortho()))  # the options tab
        return params

    def _replace_own_output(self, alg, params: dict) -> bool:
        """An existing output of the dock is replaced only when the dock made it for this very
        project (core.files.paths.is_own_output: its RPCORTHO_PROJECT metadata names the project
        file); the previous version is kept as ``<output>.bak`` first.  Any other existing file
        is left untouched: a message, False."""
        from ..core import OrientationError
        from ..core import files as cfiles

        out = params.get("OUTPUT")
        if not out or not os.path.exists(out):
            return True
        if not cfiles.is_own_output(out, self.session.project_path):
            self._message(
                tr(
                    "{path} exists and was not written by RPC Ortho for this project: it was left "
                    "untouched. Rename or move it, then press again."
                ).format(path=out),
                error=True,
            )
            return False
        try:
            dem = self.dem_layer()
            inputs = [
                ("scan", self.session.scan_path),
                ("project", self.session.project_path),
                ("DEM", dem.source() if dem is not None else None),
                ("INPUT", params.get("INPUT")),
            ]
            cfiles.keep_backup(out, inputs, rasters=("scan", "DEM", "INPUT"))
        except OrientationError as e:
            self._message(str(e), error=True)
            return False
        if "OVERWRITE" in {p.name() for p in alg.parameterDefinitions()}:
            params["OVERWRITE"] = True
        return True

    def run_algorithm(self, algorithm_id: str) -> bool:
        """Run a Processing algorithm as a task (progress, cancel); add raster outputs."""
        if self.session.scan_path is None:
            self._message(tr("Open a scan first."), error=True)
            return False
        alg = QgsApplication.processingRegistry().createAlgorithmById(algorithm_id)
        if alg is None:
            self._message(
                tr("The Processing algorithm {id} is not available; enable the RPC Ortho provider.").format(
                    id=algorithm_id
                ),
                error=True,
            )
            return False
        if self._task is not None:
            self._message(tr("An RPC Ortho task is already running."), error=True)
            return False
        self.session.autosave()
        params = self.refine_parameters() if algorithm_id == ALG_REFINE else self.algorithm_parameters(alg)
        if "INPUT" in params and not params["INPUT"]:
            self._message(
                tr("Generate the RPC VRT first: Orthorectify needs the raster with RPCs."), error=True
            )
            return False
        if not self._replace_own_output(alg, params):
            self._drop_temp_csv()
            return False
        # The task runs the algorithm in a worker thread (prepareAlgorithm in this thread) and uses
        # the context and the feedback until the task manager deletes it; they are kept alive by the
        # task, not by the dock, so that closing the dock or unloading the plugin while a task runs
        # never frees them under the worker. Progress reaches the widgets through a queued
        # connection, i.e. in this (the main) thread.
        context = QgsProcessingContext()
        context.setProject(QgsProject.instance())
        feedback = QgsProcessingFeedback()
        feedback.progressChanged.connect(self._on_task_progress, type=Qt.QueuedConnection)
        task = QgsProcessingAlgRunnerTask(alg, params, context, feedback)
        task.rpcortho_keep_alive = (context, feedback)
        self._context, self._feedback = context, feedback
        self._running_id = algorithm_id
        # queued: the results reach the dock (layers added, messages) after QgsTaskManager has
        # finished with the task, never from inside the task's finished()
        task.executed.connect(self._on_task_executed, type=Qt.QueuedConnection)
        self._task = task
        self.taskProgress.setValue(0)
        self.taskProgress.show()
        self.cancelButton.setEnabled(True)
        QgsApplication.taskManager().addTask(task)
        return True

    def _on_task_progress(self, value: float) -> None:
        self.taskProgress.setValue(int(value))

    def _on_task_executed(self, ok: bool, results: dict) -> None:
        self._on_executed(self._running_id, ok, results)

    def cancel_task(self) -> None:
        if self._feedback is not None:
            self._feedback.cancel()

    def _on_executed(self, algorithm_id: str, ok: bool, results: dict) -> None:
        self._task = None
        self._drop_temp_csv()
        self.cancelButton.setEnabled(False)
        self.taskProgress.hide()
        if not ok:
            if self._feedback is not None and self._feedback.isCanceled():
                # the user pressed Cancel: not an error; the algorithm says what was (not) written
                self._message(
                    tr("{id} cancelled: {reason}").format(id=algorithm_id, reason=self._failure_reason())
                )
                return
            self._message(
                tr("{id} failed: {reason}").format(id=algorithm_id, reason=self._failure_reason()), error=True
            )
            return
        self.last_results = dict(results or {})
        report = ""
        for key, value in self.last_results.items():
            if not isinstance(value, str) or not os.path.exists(value):
                continue
            low = value.lower()
            if low.endswith((".tif", ".tiff", ".vrt")) and "REPORT" not in key.upper():
                if algorithm_id in (ALG_RPC, ALG_REFINE) and key == "OUTPUT":
                    self._rpc_raster = value
                loaded = [
                    lyr
                    for lyr in QgsProject.instance().mapLayers().values()
                    if isinstance(lyr, QgsRasterLayer) and lyr.source() == value
                ]
                for lyr in loaded:  # a replaced output: the layer reads the new file
                    lyr.reload()
                    lyr.triggerRepaint()
                layer = None if loaded else QgsRasterLayer(value, os.path.basename(value))
                if layer is not None and layer.isValid():
                    QgsProject.instance().addMapLayer(layer)
            elif key.upper().startswith("REPORT") and low.endswith((".html", ".htm")):
                report = value
        self._message(tr("{id} finished.").format(id=algorithm_id))
        if report:
            self.report_ready(report)

    def report_ready(self, path: str) -> None:
        """An HTML report was written: its path in the dock and in the message bar with a "Show
        report" button; shown at once inside QGIS (ui/report_view.py) when `open_reports`."""
        self.last_report = path
        self.saveLabel.setText(self.saveLabel.text() + " " + tr("Report: {path}").format(path=path))
        self.saveLabel.setToolTip(path)
        self._last_message = self.saveLabel.text()
        if self.iface is not None and hasattr(self.iface, "messageBar"):
            try:
                from qgis.core import Qgis
                from qgis.PyQt.QtWidgets import QPushButton

                bar = self.iface.messageBar()
                item = bar.createMessage(tr("RPC Ortho"), tr("Report written: {path}").format(path=path))
                button = QPushButton(tr("Show report"), item)
                button.clicked.connect(lambda: self.show_report(path))
                item.layout().addWidget(button)
                bar.pushWidget(item, Qgis.Info, 15)
                self.report_message = item
            except Exception:  # noqa: BLE001 - the message bar is a convenience; the dock shows the path
                pass
        if self.open_reports:
            self.show_report(path)

    def show_report(self, path: str):
        from .report_view import show_report

        self.report_viewer = show_report(path, self)
        return self.report_viewer

    def _failure_reason(self) -> str:
        """The error the algorithm reported (the last line of the feedback's log), e.g. the
        QgsProcessingException's message."""
        log = self._feedback.textLog() if self._feedback is not None else ""
        lines = [ln.strip() for ln in (log or "").splitlines() if ln.strip()]
        return lines[-1] if lines else tr("cancelled or stopped without a message (see the log)")
