"""The Fiducials dock's camera panel and camera library (a mixin of FiducialsDock)."""

from __future__ import annotations

import json
import os
import shutil

from qgis.PyQt.QtCore import QCoreApplication, Qt
from qgis.PyQt.QtWidgets import (
    QApplication,
    QInputDialog,
    QMessageBox,
    QTableWidgetItem,
)

from .dock_base import parse_number as _number
from .fiducials_common import (
    DIGITAL_KEYS,
    camera_library_dir,
    camera_state_from_json,
    parse_table_text,
)


def tr(text: str) -> str:
    return QCoreApplication.translate("FiducialsDock", text)


class FiducialsCameraMixin:
    """FiducialsDock's camera panel (fields, distortion table) and the camera library."""

    # --- camera panel -----------------------------------------------------------
    def _on_camera_field(self, *_args) -> None:
        if self._updating:
            return
        values = {
            "name": self.cameraNameEdit.text().strip(),
            "focal_mm": self.focalSpin.value(),
            "principal_point_mm": [self.ppXSpin.value(), self.ppYSpin.value()],
            "symmetry_point_mm": [self.psXSpin.value(), self.psYSpin.value()],
            "distortion_sign": 1 if self.signCombo.currentIndex() == 0 else -1,
        }

        def mutate(s):
            s["camera"].update(values)

        self._camera_edit(tr("Edit camera"), mutate)

    def _distortion_rows(self) -> list[list[float]]:
        return [list(r) for r in self.session.camera.get("distortion_table", [])]

    def _set_distortion(self, rows, text) -> None:
        def mutate(s):
            s["camera"]["distortion_table"] = rows

        self._camera_edit(text, mutate)

    def _on_distortion_item(self, item: QTableWidgetItem) -> None:
        if self._updating or item.column() > 1:
            return
        rows = self._distortion_rows()
        value = _number(item.text().strip())
        if item.row() >= len(rows) or value is None:
            self.refresh()
            return
        rows[item.row()][item.column()] = value
        self._set_distortion(rows, tr("Edit distortion table"))

    def add_distortion_row(self) -> None:
        rows = self._distortion_rows()
        r = rows[-1][0] + 10.0 if rows else 0.0
        self._set_distortion(rows + [[r, 0.0]], tr("Add distortion row"))

    def remove_distortion_row(self) -> None:
        rows = self._distortion_rows()
        i = self.distortionTable.currentRow()
        if 0 <= i < len(rows):
            del rows[i]
            self._set_distortion(rows, tr("Remove distortion row"))

    def paste_distortion(self, text: str | None = None) -> int:
        text = QApplication.clipboard().text() if text is None or not isinstance(text, str) else text
        rows = []
        for cells in parse_table_text(text):
            nums = [_number(c) for c in cells[:2]]
            if len(nums) == 2 and None not in nums:
                rows.append(nums)
        if rows:
            self._set_distortion(rows, tr("Paste distortion table"))
        else:
            self._message(tr("The clipboard holds no rows of r (mm), Δr (µm)."), error=True)
        return len(rows)

    # --- camera library -----------------------------------------------------------
    def refresh_library(self, *_args) -> None:
        """The library's cameras (the folder's *.json), the chosen one kept; the folder is watched,
        so a camera file copied into it appears without reopening the dock."""
        current = self.libraryCombo.currentData()
        self.libraryCombo.blockSignals(True)
        self.libraryCombo.clear()
        folder = camera_library_dir()
        if os.path.isdir(folder):
            for name in sorted(os.listdir(folder), key=str.lower):
                if name.endswith(".json") and not name.startswith("."):
                    path = os.path.join(folder, name)
                    self.libraryCombo.addItem(name[:-5], path)
                    self.libraryCombo.setItemData(self.libraryCombo.count() - 1, path, Qt.ToolTipRole)
            if folder not in self._library_watcher.directories():
                self._library_watcher.addPath(folder)
        i = self.libraryCombo.findData(current) if current else -1
        if i >= 0:
            self.libraryCombo.setCurrentIndex(i)
        self.libraryCombo.blockSignals(False)
        self._library_tooltip()

    def _library_tooltip(self, *_args) -> None:
        """The library combo's tooltip: the chosen camera file's full path (else the folder)."""
        self.libraryCombo.setToolTip(self.libraryCombo.currentData() or camera_library_dir())

    def save_camera(self) -> str:
        cam = self.session.camera
        name = cam.get("name") or ""
        if not name:
            name, ok = QInputDialog.getText(self, tr("Save camera"), tr("Camera name:"))
            if not ok or not name.strip():
                return ""
            name = name.strip()
        os.makedirs(camera_library_dir(), exist_ok=True)
        safe = "".join(c if c.isalnum() or c in "-_. " else "_" for c in name).strip()
        path = os.path.join(camera_library_dir(), safe + ".json")
        data = {k: v for k, v in dict(cam, name=name).items() if v is not None or k not in DIGITAL_KEYS}
        if data.get("principal_point_px") is not None:  # a digital camera's principal point in pixels
            data.pop("principal_point_mm", None)
        text = json.dumps(data, indent=1, ensure_ascii=False)
        if os.path.exists(path) and not self._same_text(path, text):
            question = tr(
                "The library already has a camera {name}. Replace it? (The old file is kept as .bak.)"
            )
            if not self.confirm(question.format(name=safe)):
                self._message(
                    tr("The camera was not saved: {name} is in the library already.").format(name=safe)
                )
                return ""
        tmp = os.path.join(camera_library_dir(), f".{safe}.json.{os.getpid()}.tmp")
        try:
            with open(tmp, "w", encoding="utf-8") as f:
                f.write(text)
                f.flush()
                os.fsync(f.fileno())
            if os.path.exists(path):
                with open(path, encoding="utf-8", errors="replace") as f:
                    if f.read() != text:  # another camera of that name: kept as .bak, never lost
                        shutil.copy2(path, path + ".bak")
            os.replace(tmp, path)  # atomic: a full disk leaves the previous file whole
        except OSError as e:
            if os.path.exists(tmp):
                os.remove(tmp)
            self._message(tr("The camera was not saved: {error}").format(error=e), error=True)
            return ""
        self.refresh_library()
        self.libraryCombo.setCurrentIndex(self.libraryCombo.findText(safe))
        self._message(tr("Camera saved: {path}").format(path=path))
        return path

    @staticmethod
    def _same_text(path: str, text: str) -> bool:
        try:
            with open(path, encoding="utf-8", errors="replace") as f:
                return f.read() == text
        except OSError:
            return False

    def confirm(self, question: str) -> bool:
        """Ask the user a yes/no question (a dialog; tests replace this method)."""
        return QMessageBox.question(self, tr("RPC Ortho"), question) == QMessageBox.Yes

    def load_camera(self, path: str | None = None) -> bool:
        """Put the camera of `path` (default: the library entry chosen) into the project:
        any format of :func:`camera_state_from_json`; a file the dock cannot use is refused
        with a message, the camera left as it was. False then."""
        path = path if isinstance(path, str) and path else self.libraryCombo.currentData()
        if not path:
            return False
        try:
            with open(path, encoding="utf-8-sig") as f:
                cam = camera_state_from_json(json.load(f))
        except (
            OSError,
            ValueError,
            RecursionError,
        ) as e:  # JSONDecodeError and CameraFileError are ValueErrors
            self._message(
                tr("The camera file {file} was not loaded: {error}").format(
                    file=os.path.basename(path), error=e
                ),
                error=True,
            )
            return False

        def mutate(s):
            s["camera"] = cam

        self._camera_edit(tr("Load camera"), mutate)
        self._message(tr("Camera loaded: {file}").format(file=os.path.basename(path)))
        return True

    def delete_camera(self) -> None:
        path = self.libraryCombo.currentData()
        if path and os.path.exists(path):
            os.remove(path)
        self.refresh_library()
