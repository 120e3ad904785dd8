"""The Fiducials dock's marks table and their placing on the scan (a mixin of FiducialsDock)."""

from __future__ import annotations

import math

from qgis.PyQt.QtCore import QCoreApplication
from qgis.PyQt.QtWidgets import (
    QApplication,
    QInputDialog,
    QTableWidgetItem,
)

from .commands import PlaceFiducialCommand, SessionStateCommand
from .dock_base import natural_key, nearest_id
from .dock_base import parse_number as _number
from .fiducials_common import (
    COL_COL,
    COL_ETA,
    COL_ID,
    COL_ROW,
    COL_XI,
    MODELS,
    CameraFileError,
    check_film_mm,
    fields_named,
    parse_marks_table,
    parse_table_text,
)
from .scan_canvas import map_to_pixel, xy_to_pixel


def tr(text: str) -> str:
    return QCoreApplication.translate("FiducialsDock", text)


class FiducialsMarksMixin:
    """FiducialsDock's marks: selecting, placing, adding, removing, pasting and editing fiducials."""

    # --- marks --------------------------------------------------------------------
    def mark_ids(self) -> list[str]:
        """Every mark id (calibrated or measured), in natural order ("2" before "10"), whatever
        order the camera file, a paste or Turn ids left them in."""
        ids = set(self.session.camera.get("fiducials_mm", {})) | set(self.session.fiducials)
        return sorted(ids, key=natural_key)

    def selected_mark(self) -> str:
        rows = (
            self.fiducialTable.selectionModel().selectedRows() if self.fiducialTable.selectionModel() else []
        )
        if not rows:
            return ""
        item = self.fiducialTable.item(rows[0].row(), COL_ID)
        return item.text() if item else ""

    def selected_pixel(self):
        fid = self.selected_mark()
        if not fid:
            return None
        if fid in self.session.fiducials:
            return tuple(self.session.fiducials[fid])
        return self.session.predict_fiducials().get(fid)

    def select_mark(self, fid: str) -> None:
        ids = self.mark_ids()
        if fid in ids:
            self.fiducialTable.selectRow(ids.index(fid))

    def place_mark(self, fid: str, col: float, row: float) -> None:
        """Undoable: put mark `fid` at pixel (col, row); then select the next unplaced mark."""
        self.undo_stack.push(PlaceFiducialCommand(self.session, fid, (col, row)))
        nxt = self.next_unplaced()
        if nxt:
            self.select_mark(nxt)
            predicted = self.session.predict_fiducials()
            if nxt in predicted:
                self.canvas.zoom_to_pixel(*predicted[nxt], half_width_px=self._zoom_half_width())
        self._draw()

    def _zoom_half_width(self) -> float:
        return max(100.0, 0.04 * max(self.session.width, self.session.height))

    def next_unplaced(self) -> str:
        ids = self.mark_ids()
        cur = self.selected_mark()
        start = ids.index(cur) + 1 if cur in ids else 0
        for k in ids[start:] + ids[:start]:
            if k not in self.session.fiducials:
                return k
        return ""

    def go_to_next(self) -> None:
        nxt = self.next_unplaced()
        if not nxt:
            return
        self.select_mark(nxt)
        predicted = self.session.predict_fiducials()
        if nxt in predicted:
            self.canvas.zoom_to_pixel(*predicted[nxt], half_width_px=self._zoom_half_width())

    def _on_pick(self, x: float, y: float) -> None:
        if not self.placeCheck.isChecked() or self.session.scan_path is None:
            return
        fid = self.selected_mark() or self.next_unplaced()
        if not fid:
            self._message(tr("Add a mark to the table first (its calibrated ξ, η in mm)."))
            return
        col, row = xy_to_pixel(x, y)
        if self._inside_scan(col, row):
            self.place_mark(fid, *self.snap_position(col, row))
            self.show_snap_message()

    def _on_moved(self, fid: str, x: float, y: float) -> None:
        col, row = xy_to_pixel(x, y)
        if not self._inside_scan(col, row):
            self._draw()
            return
        self.undo_stack.push(PlaceFiducialCommand(self.session, fid, (col, row)))

    def _hit_mark(self, point, tolerance: float) -> str:
        col, row = map_to_pixel(point)
        return nearest_id(((k, c, r) for k, (c, r) in self.session.fiducials.items()), col, row, tolerance)

    def relabel_marks(self, turn: bool = True) -> bool:
        """Re-identify the measured marks (positions unchanged): each gets the id of the
        calibrated mark nearest to its own calibrated position turned 90° clockwise
        ((ξ, η) → (η, −ξ)) or mirrored ((ξ, η) → (−ξ, η)). False if the layout has no
        such symmetry (a mark with no counterpart within 5 mm)."""
        cal = self.session.camera.get("fiducials_mm", {})
        mapping = {}
        for k in self.session.fiducials:
            if k not in cal:
                return False
            xi, eta = cal[k]
            tx, ty = (eta, -xi) if turn else (-xi, eta)
            best = min(cal, key=lambda j: math.hypot(cal[j][0] - tx, cal[j][1] - ty))
            if math.hypot(cal[best][0] - tx, cal[best][1] - ty) > 5.0:
                self._message(tr("The fiducial layout is not symmetric: set the ids by hand."), error=True)
                return False
            mapping[k] = best
        if len(set(mapping.values())) != len(mapping):
            return False

        def mutate(s):
            s["fiducials"] = {mapping[k]: v for k, v in s["fiducials"].items()}
            s["fiducials_off"] = sorted(mapping[k] for k in s.get("fiducials_off", []) if k in mapping)

        self._camera_edit(tr("Turn mark ids") if turn else tr("Mirror mark ids"), mutate)
        return True

    def unplace_mark(self) -> None:
        fid = self.selected_mark()
        if fid and fid in self.session.fiducials:
            self.undo_stack.push(PlaceFiducialCommand(self.session, fid, None))

    def _camera_edit(self, text: str, mutate) -> None:
        before = self.session.state()
        after = self.session.state()
        mutate(after)
        if after != before:
            self.undo_stack.push(SessionStateCommand(self.session, text, before, after))

    def add_mark(self) -> None:
        fids = self.session.camera.get("fiducials_mm", {})
        n = len(fids) + 1
        while str(n) in fids:
            n += 1
        fid, ok = QInputDialog.getText(self, tr("Add mark"), tr("Mark id:"), text=str(n))
        if ok and fid.strip():
            self.add_mark_with(fid.strip(), 0.0, 0.0)

    def add_mark_with(self, fid: str, xi_mm: float, eta_mm: float) -> None:
        def mutate(s):
            s["camera"].setdefault("fiducials_mm", {})[fid] = [float(xi_mm), float(eta_mm)]

        self._camera_edit(tr("Add mark"), mutate)

    def remove_mark(self) -> None:
        fid = self.selected_mark()
        if not fid:
            return

        def mutate(s):
            s["camera"].get("fiducials_mm", {}).pop(fid, None)
            s["fiducials"].pop(fid, None)

        self._camera_edit(tr("Remove mark"), mutate)

    def paste_marks(self, text: str | None = None) -> int:
        """Paste marks from a spreadsheet or CSV; returns the number of marks pasted (0: refused).

        With a header row the columns are taken by name (:data:`MARK_COLUMNS`: id, ξ/xi/x_mm,
        η/eta/y_mm for the calibrated coordinates, col/row for measured pixel positions, other
        columns ignored), so a fiducial CSV ``id,col,row`` fills the measured positions. Without
        one the rows are "mark, ξ (mm), η (mm)" (or "ξ, η" numbered 1…). Calibrated coordinates
        beyond ±FILM_LIMIT_MM and positions off the scan refuse the whole paste with a message."""
        text = QApplication.clipboard().text() if text is None or not isinstance(text, str) else text
        try:
            marks, fields = parse_marks_table(parse_table_text(text))
            for fid, values in marks:
                if "col" in values:
                    self._check_on_scan(fid, values["col"], values["row"])
        except CameraFileError as e:
            self._message(str(e), error=True)
            return 0
        for fid, values in marks:
            try:
                if "xi" in values:
                    check_film_mm(values["xi"], values["eta"], tr("Mark {id}").format(id=fid))
            except CameraFileError as e:
                hint = (
                    ""
                    if fields_named(text)
                    else " "
                    + tr("To paste measured positions, start the text with a header row such as id,col,row.")
                )
                self._message(str(e) + hint, error=True)
                return 0
        if not marks:
            self._message(tr("The clipboard holds no rows of mark, ξ (mm), η (mm)."), error=True)
            return 0

        def mutate(s):
            for fid, values in marks:
                if "xi" in values:
                    s["camera"].setdefault("fiducials_mm", {})[fid] = [values["xi"], values["eta"]]
                if "col" in values:
                    s["fiducials"][fid] = [values["col"], values["row"]]

        self._camera_edit(tr("Paste marks"), mutate)
        if fields == {"xi", "col"}:
            self._message(
                tr("Pasted {n} marks: calibrated ξ, η (mm) and measured col, row (px).").format(n=len(marks))
            )
        elif fields == {"col"}:
            self._message(tr("Pasted {n} marks: measured col, row (px).").format(n=len(marks)))
        else:
            self._message(tr("Pasted {n} marks: calibrated ξ, η (mm).").format(n=len(marks)))
        return len(marks)

    def _check_on_scan(self, fid: str, col: float, row: float) -> None:
        w, h = self.session.width, self.session.height
        if self.session.scan_path is None:
            raise CameraFileError(tr("Open the scan first: the pasted col, row are positions on it."))
        if not (0.0 <= col <= w and 0.0 <= row <= h):
            raise CameraFileError(
                tr("Mark {id}: col {col:g}, row {row:g} px lies outside the scan (0…{w} × 0…{h} px).").format(
                    id=fid, col=col, row=row, w=w, h=h
                )
            )

    def _paste_focused(self) -> None:
        if self.distortionTable.hasFocus():
            self.paste_distortion()
        else:
            self.paste_marks()

    def _on_mark_item(self, item: QTableWidgetItem) -> None:
        if self._updating:
            return
        ids = self.mark_ids()
        if item.row() >= len(ids):
            return
        fid = ids[item.row()]
        text = item.text().strip()
        col = item.column()
        if col == COL_ID:
            new = text
            if not new or new == fid or new in ids:
                self.refresh()
                return

            def rename(s):
                cal = s["camera"].get("fiducials_mm", {})
                s["camera"]["fiducials_mm"] = {(new if k == fid else k): v for k, v in cal.items()}
                if fid in s["fiducials"]:
                    s["fiducials"][new] = s["fiducials"].pop(fid)
                s["fiducials_off"] = [new if k == fid else k for k in s.get("fiducials_off", [])]

            self._camera_edit(tr("Rename mark"), rename)
            return
        value = _number(text)
        if col in (COL_XI, COL_ETA):
            if value is None:
                self.refresh()
                return
            try:
                check_film_mm(value if col == COL_XI else 0.0, value if col == COL_ETA else 0.0, fid)
            except CameraFileError as e:
                self._message(str(e), error=True)
                self.refresh()
                return

            def set_cal(s):
                cal = s["camera"].setdefault("fiducials_mm", {})
                xy = list(cal.get(fid, [0.0, 0.0]))
                xy[col - COL_XI] = value
                cal[fid] = xy

            self._camera_edit(tr("Edit calibrated coordinates"), set_cal)
        elif col in (COL_COL, COL_ROW):
            if value is None and text:
                self.refresh()
                return
            if value is None:
                self.undo_stack.push(PlaceFiducialCommand(self.session, fid, None))
                return
            pos = list(self.session.fiducials.get(fid, [0.0, 0.0]))
            pos[col - COL_COL] = value
            if not self._inside_scan(*pos):
                self.refresh()
                return
            self.undo_stack.push(PlaceFiducialCommand(self.session, fid, pos))
        else:
            self.refresh()

    def _on_model(self, index: int) -> None:
        if self._updating:
            return
        model = MODELS[index]

        def mutate(s):
            s["io_model"] = model

        self._camera_edit(tr("Change transform"), mutate)
