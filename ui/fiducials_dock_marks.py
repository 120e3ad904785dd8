"""The Fiducials dock's mark search: snap a click to the mark's centre and "Detect marks"
(core.frame.fiducials), as a mixin of `FiducialsDock`.

The camera's mark (kind and size, mm) is part of the camera state (``fiducial_mark``), saved
with the camera library and, in the project, in the ``rpc_ortho_fiducials`` extension. With no
kind chosen the look of the first mark placed by hand is learned, and a click snaps to the
point of symmetry. Detection runs as a QgsTask (progress, cancel); its result is one undoable
command that places the marks found; flagged marks are not placed, the message says which
and why, and they are drawn as suggestions for a hand correction.
"""

from __future__ import annotations

import math

from qgis.core import QgsApplication
from qgis.PyQt.QtCore import QCoreApplication
from qgis.PyQt.QtGui import QColor

from .commands import SessionStateCommand
from .tasks import DetectMarksTask

MARK_KINDS = ("", "cross", "dot", "circle_dot", "ring_cross")
FLAGGED = QColor(160, 160, 160)
SNAP_SEARCH_PX = 20.0
FILM_SPAN_MM = 240.0  # the film's width: the scan's pixel size estimated before any IO


def tr(text: str) -> str:
    return QCoreApplication.translate("FiducialsDock", text)


class MarkSearchMixin:
    """Snap and Detect marks for the Fiducials dock (needs `session`, `undo_stack`, `canvas`,
    the form's snapCheck, markKindCombo, markSizeSpin, detectButton, detectProgress)."""

    def _setup_mark_search(self) -> None:
        self._detect_task = None
        self._flagged = {}
        self.detectProgress.hide()
        self.detectButton.clicked.connect(self.detect_marks)
        self.markKindCombo.currentIndexChanged.connect(self._on_mark_kind)
        self.markSizeSpin.editingFinished.connect(self._on_mark_kind)

    # --- the camera's mark -----------------------------------------------------------
    def mark_spec(self):
        """The camera's MarkSpec, or None (kind unknown)."""
        from ..core.frame import MarkSpec

        d = self.session.camera.get("fiducial_mark")
        try:
            return MarkSpec.from_dict(d) if d else None
        except Exception:
            return None

    def _on_mark_kind(self, *_args) -> None:
        if self._updating:
            return
        from ..core import OrientationError
        from ..core.frame import MarkSpec

        kind = MARK_KINDS[max(self.markKindCombo.currentIndex(), 0)]
        value = None
        if kind:
            base = MarkSpec.default(kind)
            k = self.markSizeSpin.value() / base.size_mm
            try:
                value = MarkSpec(kind, base.size_mm * k, base.line_mm * k, base.dot_mm * k).to_dict()
            except OrientationError as e:
                self._message(str(e), error=True)
                self.refresh()
                return

        def mutate(s):
            s["camera"]["fiducial_mark"] = value

        self._camera_edit(tr("Change mark kind"), mutate)

    def _fill_mark_kind(self) -> None:
        spec = self.mark_spec()
        self.markKindCombo.setCurrentIndex(MARK_KINDS.index(spec.kind) if spec else 0)
        if spec:
            self.markSizeSpin.setValue(spec.size_mm)

    # --- scale and templates -----------------------------------------------------------
    def _pixel_size_um(self) -> tuple[float, bool]:
        """(pixel size in µm, known): from the live interior orientation, else estimated."""
        io = self.session.interior
        if io is not None and math.isfinite(io.pixel_size_um):
            return float(io.pixel_size_um), True
        return 1000.0 * FILM_SPAN_MM / max(min(self.session.width, self.session.height), 1), False

    def _learned(self, source):
        """A template learned from the first mark placed by hand (None without one)."""
        from ..core.frame import estimate_radius_px, learned_template, read_centred

        if not self.session.fiducials:
            return None
        fid = next(iter(self.session.fiducials))
        col, row = self.session.fiducials[fid]
        pix, _ = self._pixel_size_um()
        half = int(1.5 * 1000.0 / pix) + 8  # a window up to 1.5 mm around the mark
        win, (c0, r0) = read_centred(source, col, row, half)
        radius = estimate_radius_px(win, col - c0, row - r0, half - 2)
        return learned_template(win, col - c0, row - r0, radius)

    def _template(self, source):
        from ..core.frame import render_template

        spec = self.mark_spec()
        if spec is not None:
            return render_template(spec, 1000.0 / self._pixel_size_um()[0])
        return self._learned(source)

    # --- snap --------------------------------------------------------------------------
    def snap_position(self, col: float, row: float) -> tuple[float, float]:
        """The mark's centre near a click (col, row), or the click itself when snapping is off
        or finds no trustworthy centre (`show_snap_message` says why)."""
        if not self.snapCheck.isChecked() or not self.session.scan_path:
            return col, row
        from ..core import OrientationError
        from ..core.frame import GdalScan, snap_to_mark

        try:
            src = GdalScan(self.session.scan_path)
            try:
                tpl = self._template(src)
                radius = None if tpl is not None else 0.5 * 1000.0 / self._pixel_size_um()[0]
                res = snap_to_mark(src, col, row, tpl, radius_px=radius, search_px=SNAP_SEARCH_PX)
            finally:
                src.close()
        except OrientationError as e:
            self._snap_message = (tr("Not snapped: {error}").format(error=e), True)
            return col, row
        if not res.ok:
            text = tr("Not snapped ({reason}): placed where clicked.").format(reason=res.reason)
            self._snap_message = (text, False)
            return col, row
        text = tr("Snapped to the mark's centre ({moved:.1f} px from the click).").format(moved=res.moved_px)
        self._snap_message = (text, False)
        return res.col, res.row

    def show_snap_message(self) -> None:
        """The last snap's message, shown after the mark is placed (an edit clears older ones)."""
        if getattr(self, "_snap_message", None):
            self._message(*self._snap_message)
            self._snap_message = None

    # --- detect --------------------------------------------------------------------------
    def _orientation_hint(self):
        io = self.session.interior
        if io is None:
            return None
        c0, r0 = io.image_to_pixel(0.0, 0.0)
        c1, r1 = io.image_to_pixel(10.0, 0.0)
        angle = math.degrees(math.atan2(-(float(r1) - float(r0)), float(c1) - float(c0))) % 360.0
        return int(round(angle / 90.0)) % 4 * 90, bool(io.mirrored)

    def detect_marks(self) -> bool:
        """Start the detection task; False (with a message) when it cannot start."""
        if self._detect_task is not None:
            return False
        if not self.session.scan_path:
            self._message(tr("Open a scan first."), error=True)
            return False
        layout = {k: tuple(v) for k, v in self.session.camera.get("fiducials_mm", {}).items()}
        if len(layout) < 3:
            self._message(
                tr("The camera needs at least 3 calibrated fiducials (ξ, η) to detect marks."), error=True
            )
            return False
        from ..core import OrientationError
        from ..core.frame import GdalScan

        marks = self.mark_spec()
        if marks is None:
            try:
                src = GdalScan(self.session.scan_path)
                try:
                    marks = self._learned(src)
                finally:
                    src.close()
            except OrientationError as e:
                self._message(str(e), error=True)
                return False
        if marks is None:
            self._message(tr("Choose the camera's mark kind, or place one mark by hand first."), error=True)
            return False
        pixel, known = self._pixel_size_um()
        task = DetectMarksTask(
            self.session.scan_path, layout, marks, pixel if known else None, self._orientation_hint()
        )
        self._detect_task = task
        self.detectButton.setEnabled(False)
        self.detectProgress.setValue(0)
        self.detectProgress.show()
        task.progressChanged.connect(self._on_detect_progress)
        task.finished_ok.connect(self._on_detected)
        task.failed.connect(self._on_detect_failed)
        QgsApplication.taskManager().addTask(task)
        return True

    def _on_detect_progress(self, value: float) -> None:
        self.detectProgress.setValue(int(value))

    def _detect_done(self) -> None:
        self._detect_task = None
        self.detectButton.setEnabled(True)
        self.detectProgress.hide()

    def _on_detect_failed(self, message: str) -> None:
        self._detect_done()
        self._message(tr("Detect marks: {error}").format(error=message), error=True)

    def _on_detected(self, detection) -> None:
        """One undoable command: the good marks placed (a flagged mark keeps a position placed
        by hand); flagged marks listed and drawn as suggestions."""
        self._detect_done()
        before = self.session.state()
        after = self.session.state()
        for m in detection.good:
            after["fiducials"][m.id] = [float(m.col), float(m.row)]
        self._flagged = {m.id: (m.col, m.row, m.flag) for m in detection.flagged}
        self.undo_stack.push(SessionStateCommand(self.session, tr("Detect marks"), before, after))
        text = tr("Detected {n} of {total} marks.").format(n=len(detection.good), total=len(detection.marks))
        if detection.flagged:
            text += " " + tr("Flagged, not placed — place them by hand: {marks}").format(
                marks="; ".join(f"{m.id}: {m.flag}" for m in detection.flagged)
            )
        if detection.ambiguous:
            text += " " + tr(
                "The layout looks the same turned or mirrored: check the ids (Turn / Mirror ids)."
            )
        self._message(text, error=bool(detection.flagged))
        self._draw()

    def _draw_flagged(self) -> None:
        self.canvas.clear_marks("flagged")
        for k, (col, row, _flag) in self._flagged.items():
            if k not in self.session.fiducials and math.isfinite(col):
                self.canvas.add_mark("flagged", col, row, k + "!", FLAGGED, icon=2)

    def _cleanup_mark_search(self) -> None:
        task, self._detect_task = self._detect_task, None
        if task is not None:
            for sig, slot in (
                (task.progressChanged, self._on_detect_progress),
                (task.finished_ok, self._on_detected),
                (task.failed, self._on_detect_failed),
            ):
                try:
                    sig.disconnect(slot)
                except (TypeError, RuntimeError):
                    pass
            try:
                task.cancel()
            except RuntimeError:
                pass
