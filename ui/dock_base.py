"""What the Fiducials and Ground control docks share: the embedded scan canvas with its
pick tool, undo/redo buttons and shortcuts, messages, table cell numbers, and quiet
signal disconnection on cleanup. (Strings a dock shows in its own words stay in the
dock's module, under its translation context.)

Pixel convention as in `scan_canvas`: the canvas shows the scan with `x = col`, `y = -row`.
"""

from __future__ import annotations

import math
import os

from qgis.core import QgsApplication
from qgis.PyQt.QtCore import QCoreApplication, QEvent, QObject, Qt
from qgis.PyQt.QtGui import QKeySequence
from qgis.PyQt.QtWidgets import QFrame, QScrollArea, QShortcut, QSizePolicy

from .scan_canvas import PointPickTool, ScanCanvas
from .scan_window import ScanToolBar


def tr(text: str) -> str:
    return QCoreApplication.translate("RpcOrtho", text)


def fmt_number(v, digits: int = 3) -> str:
    """A table cell: `v` with `digits` decimals; '' for None or a non-finite number."""
    if v is None:
        return ""
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    return f"{f:.{digits}f}" if math.isfinite(f) else ""


def sigma0_text(sigma0_um: float, redundancy: int, needed: str) -> str:
    """ "σ0 1.2 µm", or — with no redundancy (as many observations as unknowns, σ0 undefined) —
    a sentence saying so and what to add (`needed`, e.g. "a 4th mark"), never "σ0 nan µm"."""
    if redundancy > 0 and sigma0_um is not None and math.isfinite(sigma0_um):
        return tr("σ0 {s0:.1f} µm").format(s0=sigma0_um)
    return tr("σ0 not estimable without redundancy (add {needed})").format(needed=needed)


def parse_number(text: str) -> float | None:
    """A typed or pasted number; a single decimal comma is accepted ("1,5" = 1.5). None if not one."""
    text = text.strip()
    try:
        return float(text.replace(",", ".")) if text.count(",") == 1 and "." not in text else float(text)
    except ValueError:
        return None


def natural_key(text: str) -> tuple:
    """Sort key that orders ids as people do: "2" before "10", "P9" before "P10"."""
    import re

    return tuple((0, int(t), "") if t.isdigit() else (1, 0, t.lower()) for t in re.split(r"(\d+)", text) if t)


def nearest_id(points, col: float, row: float, tolerance: float) -> str:
    """The id of the (id, col, row) point nearest to pixel (col, row) within `tolerance` px, else ''."""
    best, best_d = "", tolerance
    for key, c, r in points:
        d = math.hypot(c - col, r - row)
        if d <= best_d:
            best, best_d = key, d
    return best


class WrappedHeight(QObject):
    """Keeps a word-wrapped label's minimum height at the lines its text needs at its width (at
    least `lines`), so that a long text makes the dock scroll instead of squeezing the buttons
    (a layout gives a wrapping label its height-for-width and shrinks the others below their
    minimum). Call `fit()` after setText; resizes refit by themselves."""

    def __init__(self, label, lines: int = 2) -> None:
        super().__init__(label)
        self.label = label
        self.lines = lines
        label.installEventFilter(self)
        self.fit()

    def fit(self) -> None:
        base = self.lines * self.label.fontMetrics().lineSpacing() + 2
        need = self.label.heightForWidth(self.label.width()) if self.label.width() > 0 else base
        if self.label.minimumHeight() != max(base, need):
            self.label.setMinimumHeight(max(base, need))

    def eventFilter(self, obj, event) -> bool:  # noqa: N802
        if obj is self.label and event.type() == QEvent.Resize:
            self.fit()
        return False


def disconnect_quietly(*pairs) -> None:
    """Disconnect each (signal, slot); one never connected or already deleted is passed over."""
    for signal, slot in pairs:
        try:
            signal.disconnect(slot)
        except (TypeError, RuntimeError):
            pass


class ScanDockMixin:
    """For a dock form with canvasLayout, loupeCheck, splitter, undoButton and redoButton,
    `self.session`, `self.undo_stack` and `self.iface`."""

    def _setup_scan_canvas(self, hit_test, on_pick, on_moved) -> None:
        """The embedded scan canvas (`self.canvas`) with its pick/drag tool (`self.tool`); the
        dock's contents go into a scroll area first (`_wrap_in_scroll_area`)."""
        self._wrap_in_scroll_area()
        self.canvas = ScanCanvas(self)
        self.canvasLayout.addWidget(self.canvas)
        self.canvas.setMinimumHeight(90)
        # its height comes from the splitter, not from a preferred size (which would make the
        # dock's scroll area scroll instead of sharing the height)
        self.canvas.setSizePolicy(QSizePolicy.Expanding, QSizePolicy.Ignored)
        self.loupeCheck.toggled.connect(self.canvas.set_loupe_enabled)
        self.splitter.setStretchFactor(0, 3)
        self.splitter.setStretchFactor(1, 2)
        self.tool = PointPickTool(self.canvas, hit_test=hit_test)
        self.tool.picked.connect(on_pick)
        self.tool.moved.connect(on_moved)
        self.canvas.setMapTool(self.tool)
        self.scanBar = ScanToolBar(self.canvas, self.tool, self.zoom_to_selection, self.canvas.parentWidget())
        self.canvasLayout.insertWidget(0, self.scanBar)
        self.scanBar.addSeparator()
        self.scanBar.addWidget(self.loupeCheck)  # the loupe is part of the canvas's navigation
        self.scanBar.addSeparator()
        for button, icon in ((self.undoButton, "/mActionUndo.svg"), (self.redoButton, "/mActionRedo.svg")):
            button.setAutoRaise(True)  # in the bar: one row less in the dock
            button.setIcon(QgsApplication.getThemeIcon(icon))
            button.setToolButtonStyle(Qt.ToolButtonIconOnly)
            self.scanBar.addWidget(button)

    def selected_pixel(self):
        """(col, row) of the point selected in the dock's table (measured, else predicted), or None."""
        return None

    def zoom_to_selection(self) -> None:
        """Zoom the scan canvas to the selected point (200 px of the scan around it)."""
        pixel = self.selected_pixel()
        if pixel is not None:
            self.canvas.zoom_to_pixel(*pixel, half_width_px=100.0)

    def _wrap_in_scroll_area(self) -> None:
        """The form's contents inside a borderless scroll area, so that the dock's minimum height
        is a few lines, not the sum of its widgets': two docks stacked on a 768 px screen then
        share its height (each scrolls) instead of growing the main window past the screen and
        pushing its status bar and buttons out of sight."""
        content = self.widget()
        scroll = QScrollArea(self)
        scroll.setObjectName("dockScroll")
        scroll.setWidgetResizable(True)
        scroll.setFrameShape(QFrame.NoFrame)
        self.setWidget(scroll)
        scroll.setWidget(content)

    def _setup_undo(self, shortcuts) -> None:
        """Undo/redo buttons and Ctrl+Z/Ctrl+Y, plus the dock's own (keys, slot) `shortcuts`,
        active while the focus is inside the dock."""
        self.undoButton.clicked.connect(self.undo_stack.undo)
        self.redoButton.clicked.connect(self.undo_stack.redo)
        self.undo_stack.canUndoChanged.connect(self.undoButton.setEnabled)
        self.undo_stack.canRedoChanged.connect(self.redoButton.setEnabled)
        self.undoButton.setEnabled(self.undo_stack.canUndo())
        self.redoButton.setEnabled(self.undo_stack.canRedo())
        self._shortcuts = []
        for keys, slot in (
            (QKeySequence.Undo, self.undo_stack.undo),
            (QKeySequence.Redo, self.undo_stack.redo),
            *shortcuts,
        ):
            sc = QShortcut(QKeySequence(keys), self)
            sc.setContext(Qt.WidgetWithChildrenShortcut)
            sc.activated.connect(slot)
            self._shortcuts.append(sc)

    def _inside_scan(self, col: float, row: float) -> bool:
        """True when pixel (col, row) — clicked, dragged or typed — lies on the open scan
        (0 ≤ col ≤ width, 0 ≤ row ≤ height, GDAL corner convention); else False, with a message
        in the dock: nothing is placed."""
        w, h = self.session.width, self.session.height
        if 0.0 <= col <= w and 0.0 <= row <= h:
            return True
        self._message(
            tr(
                "The position col {col:.1f}, row {row:.1f} px is outside the scan "
                "(0…{w} × 0…{h} px): nothing was placed."
            ).format(col=col, row=row, w=w, h=h),
            error=True,
        )
        return False

    def _message_label(self):
        """The label in the dock that shows the last message."""
        raise NotImplementedError

    def _setup_status(self) -> None:
        """Status lines that never go stale: the last message is cleared by the next edit of the
        session (a message reports the step before it), and when another scan is opened the save
        line names that scan's project file instead of the previous scan's."""
        # the RMS line wraps to two lines on a 460 px dock: its room is kept in the layout's
        # minimum, so that a full dock squeezes the canvas, never the buttons
        self._rms_fit = WrappedHeight(self.rmsLabel, lines=2)
        self.session.changed.connect(self._clear_stale_message)
        self.session.scan_changed.connect(self._show_project_file)
        self._show_project_file()

    def _cleanup_status(self) -> None:
        disconnect_quietly(
            (self.session.changed, self._clear_stale_message),
            (self.session.scan_changed, self._show_project_file),
        )

    def _clear_stale_message(self) -> None:
        label = self._message_label()
        if getattr(self, "_last_message", None) and label.text() == self._last_message:
            label.setText("")
        self._last_message = ""

    def _show_project_file(self) -> None:
        path = self.session.project_path
        if path:
            self.saveLabel.setText(tr("Project file: {file}").format(file=os.path.basename(path)))
            self.saveLabel.setToolTip(path)
        else:
            self.saveLabel.setText("")
            self.saveLabel.setToolTip("")

    def _message(self, text: str, error: bool = False) -> None:
        """Show `text` in the dock and in the QGIS message bar (critical if `error`)."""
        self._message_label().setText(text)
        self._last_message = text
        if self.iface is not None and hasattr(self.iface, "messageBar"):
            try:
                from qgis.core import Qgis

                level = Qgis.Critical if error else Qgis.Info
                self.iface.messageBar().pushMessage(tr("RPC Ortho"), text, level=level, duration=6)
            except Exception:
                pass
