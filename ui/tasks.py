"""Background work for the docks: building scan overviews in a `QgsTask`.

A raw archive scan (e.g. 17 698 × 16 880 px) without overviews repaints slowly at
full extent; building them with GDAL takes seconds to minutes, so it runs in a task
(progress in the QGIS task bar, cancellable) and the event loop keeps turning.
"""

from __future__ import annotations

from osgeo import gdal
from qgis.core import QgsTask
from qgis.PyQt.QtCore import QCoreApplication, pyqtSignal


def tr(text: str) -> str:
    return QCoreApplication.translate("RpcOrthoTasks", text)


def overview_levels(width: int, height: int, min_size: int = 256) -> list[int]:
    """Factors 2, 4, 8, … until the smallest overview fits in `min_size` pixels."""
    levels = []
    f = 2
    while max(width, height) / f >= min_size / 2 and f <= 4096:
        levels.append(f)
        if max(width, height) / f < min_size:
            break
        f *= 2
    return levels


def has_overviews(path: str) -> bool:
    ds = gdal.Open(path)
    if ds is None:
        return False
    band = ds.GetRasterBand(1)
    n = band.GetOverviewCount()
    ds = None
    return n > 0


class BuildOverviewsTask(QgsTask):
    """Build external (`.ovr`) overviews of a raster with GDAL, reporting progress.

    External overviews never modify the scan itself. Emits `finished_ok(path)` or
    `failed(message)` in the main thread.
    """

    finished_ok = pyqtSignal(str)
    failed = pyqtSignal(str)

    def __init__(self, path: str, resampling: str = "AVERAGE") -> None:
        super().__init__(tr("Building overviews of the scan"), QgsTask.CanCancel)
        self.path = path
        self.resampling = resampling
        self.error = ""

    def run(self) -> bool:
        ds = gdal.Open(self.path, gdal.GA_ReadOnly)  # read-only: GDAL writes a .ovr beside it
        if ds is None:
            self.error = tr("GDAL cannot open the scan: ") + gdal.GetLastErrorMsg()
            return False
        levels = overview_levels(ds.RasterXSize, ds.RasterYSize)

        def progress(fraction, _msg, _data):
            self.setProgress(100.0 * fraction)
            return 0 if self.isCanceled() else 1

        with_options = {"COMPRESS_OVERVIEW": "DEFLATE"}
        try:
            for k, v in with_options.items():
                gdal.SetThreadLocalConfigOption(k, v)
            err = ds.BuildOverviews(self.resampling, levels, callback=progress)
        except RuntimeError as e:  # raised when the bindings use exceptions
            self.error = str(e)
            err = 1
        finally:
            for k in with_options:
                gdal.SetThreadLocalConfigOption(k, None)
        ds = None
        if err != 0 and not self.isCanceled():
            self.error = self.error or gdal.GetLastErrorMsg()
            return False
        return not self.isCanceled()

    def finished(self, result: bool) -> None:
        if result:
            self.finished_ok.emit(self.path)
        else:
            self.failed.emit(self.error or tr("Building overviews was cancelled."))


class DetectMarksTask(QgsTask):
    """Find the camera's fiducial marks on a scan (core.frame.fiducials.detect_fiducials) in
    the background: an overview and windows around the marks are read, never the whole scan.
    Emits `finished_ok(detection)` or `failed(message)` in the main thread."""

    finished_ok = pyqtSignal(object)
    failed = pyqtSignal(str)

    def __init__(self, path: str, layout_mm: dict, marks, pixel_size_um=None, orientation_hint=None) -> None:
        super().__init__(tr("Detecting the fiducial marks"), QgsTask.CanCancel)
        self.path = path
        self.layout_mm = dict(layout_mm)
        self.marks = marks
        self.pixel_size_um = pixel_size_um
        self.orientation_hint = orientation_hint
        self.detection = None
        self.error = ""

    def _progress(self, fraction: float, _message: str) -> bool:
        self.setProgress(100.0 * fraction)
        return not self.isCanceled()

    def run(self) -> bool:
        from ..core import OrientationError
        from ..core.frame import DetectionCancelled, GdalScan, detect_fiducials

        src = None
        try:
            src = GdalScan(self.path)
            self.detection = detect_fiducials(
                src,
                self.layout_mm,
                self.marks,
                self.pixel_size_um,
                self.orientation_hint,
                progress=self._progress,
            )
        except DetectionCancelled:
            self.error = tr("The detection was cancelled.")
            return False
        except OrientationError as e:
            self.error = str(e)
            return False
        finally:
            if src is not None:
                src.close()
        return True

    def finished(self, result: bool) -> None:
        if result and self.detection is not None:
            self.finished_ok.emit(self.detection)
        else:
            self.failed.emit(self.error or tr("The detection was cancelled."))
