"""The Fiducials dock's "Digital / known EO" tab (its widgets are in fiducials_dock.ui): a digital
frame camera (pixel pitch, principal point in pixels, no fiducials), a Brown–Conrady lens in
the OpenCV or photogrammetric convention, and a known exterior orientation.

Every edit goes through the dock's undoable camera edit (`FiducialsDock._camera_edit`) on the
session state: `camera["pixel_size_um"]` or `camera["sensor_size_mm"]`, `camera["principal_point_px"]`,
`camera["lens"]`
and `exterior` (ui/session.py), which the session turns into the project file's version-2
fields (core/project/frame_records.py).
"""

from __future__ import annotations

import math

from qgis.PyQt.QtCore import QCoreApplication

from .dock_base import parse_number
from .session import is_digital


def tr(text: str) -> str:
    return QCoreApplication.translate("FiducialsDock", text)


CONVENTIONS = ("omega-phi-kappa", "phi-omega-kappa", "yaw-pitch-roll")
LENS_CONVENTIONS = (None, "opencv", "photogrammetric")  # the lens combo's entries
SENSES = ("distortion", "correction")
COEFFICIENTS = ("k1", "k2", "k3", "p1", "p2")


def _g(v) -> str:
    return "" if v is None else f"{float(v):.10g}"


class FrameTab:
    """Binds the tab's widgets of `dock` to the session."""

    def __init__(self, dock) -> None:
        self.dock = dock
        d = dock
        self.coefficient_edits = (d.k1Edit, d.k2Edit, d.k3Edit, d.p1Edit, d.p2Edit)
        self.eo_edits = (d.eoXEdit, d.eoYEdit, d.eoZEdit, d.angle1Edit, d.angle2Edit, d.angle3Edit)
        for w in (d.digitalCheck, d.ppPixelCheck, d.knownCheck):
            w.toggled.connect(self.on_edit)
        for w in (d.sizeModeCombo, d.lensCombo, d.senseCombo, d.conventionCombo):
            w.currentIndexChanged.connect(self.on_edit)
        spins = (d.pitchSpin, d.sensorWSpin, d.sensorHSpin, d.ppColSpin, d.ppRowSpin)
        for w in (*spins, *self.coefficient_edits, *self.eo_edits):
            w.editingFinished.connect(self.on_edit)

    # --- session → widgets -------------------------------------------------------
    def fill(self) -> None:
        """Show the session's values (the dock's `_updating` guard is set by the caller)."""
        d, s = self.dock, self.dock.session
        cam = s.camera
        pitch, sensor = cam.get("pixel_size_um"), cam.get("sensor_size_mm")
        d.digitalCheck.setChecked(is_digital(cam))
        d.sizeModeCombo.setCurrentIndex(1 if pitch is None and sensor is not None else 0)
        if pitch is not None:
            d.pitchSpin.setValue(float(pitch))
        if sensor is not None:
            d.sensorWSpin.setValue(float(sensor[0]))
            d.sensorHSpin.setValue(float(sensor[1]))
        pp = cam.get("principal_point_px")
        d.ppPixelCheck.setChecked(pp is not None)
        if pp is not None:
            d.ppColSpin.setValue(float(pp[0]))
            d.ppRowSpin.setValue(float(pp[1]))
        elif s.width and s.height:
            d.ppColSpin.setValue(s.width / 2.0)
            d.ppRowSpin.setValue(s.height / 2.0)
        lens = cam.get("lens")
        d.lensCombo.setCurrentIndex(LENS_CONVENTIONS.index(lens["convention"]) if lens else 0)
        d.senseCombo.setCurrentIndex(SENSES.index(lens["sense"]) if lens else 0)
        for name, w in zip(COEFFICIENTS, self.coefficient_edits):
            w.setText(_g(lens.get(name, 0.0)) if lens else "")
        eo = s.exterior
        d.knownCheck.setChecked(bool(eo))
        if eo:
            d.conventionCombo.setCurrentIndex(CONVENTIONS.index(eo["convention"]))
            for v, w in zip((eo["x"], eo["y"], eo["z"], *eo["angles_deg"]), self.eo_edits):
                w.setText(f"{float(v):.6f}".rstrip("0").rstrip("."))
        self._enable()
        d.frameStatusLabel.setText(self._status())

    def _enable(self) -> None:
        d = self.dock
        digital = d.digitalCheck.isChecked()
        by_size = d.sizeModeCombo.currentIndex() == 1
        for w in (d.sizeModeCombo, d.ppPixelCheck):
            w.setEnabled(digital)
        d.pitchSpin.setVisible(not by_size)
        d.pitchSpin.setEnabled(digital)
        for w in (d.sensorWSpin, d.sensorHSpin):
            w.setVisible(by_size)
            w.setEnabled(digital)
        for w in (d.ppColSpin, d.ppRowSpin):
            w.setEnabled(digital and d.ppPixelCheck.isChecked())
        brown = d.lensCombo.currentIndex() > 0
        for w in (d.senseCombo, *self.coefficient_edits):
            w.setEnabled(brown)
        known = d.knownCheck.isChecked()
        for w in (d.conventionCombo, *self.eo_edits):
            w.setEnabled(known)
        ypr = d.conventionCombo.currentIndex() == 2
        d.angle1Edit.setPlaceholderText(tr("yaw") if ypr else tr("ω"))
        d.angle2Edit.setPlaceholderText(tr("pitch") if ypr else tr("φ"))
        d.angle3Edit.setPlaceholderText(tr("roll") if ypr else tr("κ"))

    def _status(self) -> str:
        s = self.dock.session
        if not is_digital(s.camera):
            return ""
        if s.interior is None:
            return s.interior_error
        return tr("Digital camera: {w} × {h} px of {p:g} µm, no fiducials needed.").format(
            w=s.width, h=s.height, p=float(s.interior.pixel_size_um)
        )

    # --- widgets → session -------------------------------------------------------
    def _numbers(self, edits, names) -> list[float] | None:
        out = []
        for w, name in zip(edits, names):
            v = parse_number(w.text()) if w.text().strip() else 0.0
            if v is None or not math.isfinite(v):
                self.dock._message(
                    tr("{field} is not a number: {text}").format(field=name, text=w.text()), error=True
                )
                return None
            out.append(v)
        return out

    def on_edit(self, *_args) -> None:
        d = self.dock
        if d._updating:
            return
        self._enable()
        camera = {"pixel_size_um": None, "sensor_size_mm": None, "principal_point_px": None, "lens": None}
        if d.digitalCheck.isChecked():
            if d.sizeModeCombo.currentIndex() == 1:
                camera["sensor_size_mm"] = [d.sensorWSpin.value(), d.sensorHSpin.value()]
            else:
                camera["pixel_size_um"] = d.pitchSpin.value()
            if d.ppPixelCheck.isChecked():
                camera["principal_point_px"] = [d.ppColSpin.value(), d.ppRowSpin.value()]
        convention = LENS_CONVENTIONS[d.lensCombo.currentIndex()]
        if convention is not None:
            values = self._numbers(self.coefficient_edits, COEFFICIENTS)
            if values is None:
                return
            camera["lens"] = dict(zip(COEFFICIENTS, values))
            camera["lens"].update(
                convention=convention, sense=SENSES[d.senseCombo.currentIndex()], model="brown"
            )
        exterior = None
        if d.knownCheck.isChecked():
            names = ("X", "Y", "Z", tr("angle 1"), tr("angle 2"), tr("angle 3"))
            values = self._numbers(self.eo_edits, names)
            if values is None:
                return
            old = d.session.exterior or {}
            exterior = {
                "x": values[0],
                "y": values[1],
                "z": values[2],
                "angles_deg": tuple(values[3:]),
                "convention": CONVENTIONS[d.conventionCombo.currentIndex()],
                "crs": old.get("crs"),
                "source": old.get("source", ""),
            }

        def mutate(state):
            state["camera"].update(camera)
            state["exterior"] = exterior

        d._camera_edit(tr("Edit digital camera / known orientation"), mutate)
