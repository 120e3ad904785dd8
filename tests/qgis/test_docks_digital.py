"""The Fiducials dock's "Digital / known EO" tab (issue 14): a digital frame camera with a Brown lens
and a known exterior orientation entered in the dock gives the live orientation without fiducials
or GCPs, autosaves the version-2 fields, undoes as one step, and names bad input."""

from __future__ import annotations

import json

import pytest
from osgeo import gdal

from tests.core import test_digital_frame as df

W, H = 768, 1382  # the synthetic DMC-like frame at 1/10 of its pixels: 120 µm


@pytest.fixture
def scan(tmp_path):
    path = str(tmp_path / "dmc.tif")
    gdal.GetDriverByName("GTiff").Create(path, W, H, 1, gdal.GDT_Byte).FlushCache()  # closed when freed
    return path


def _enter(fid):
    fid.digitalCheck.setChecked(True)
    fid.pitchSpin.setValue(120.0)
    fid.pitchSpin.editingFinished.emit()
    fid.lensCombo.setCurrentIndex(1)  # Brown, OpenCV
    for w, v in zip(fid.frame_tab.coefficient_edits, (df.K1, df.K2, df.K3, df.P1, df.P2)):
        w.setText(repr(v))
    fid.k1Edit.editingFinished.emit()
    fid.knownCheck.setChecked(True)
    eo = df.EO
    values = (eo["x"], eo["y"], eo["z"], eo["omega_deg"], eo["phi_deg"], eo["kappa_deg"])
    for w, v in zip(fid.frame_tab.eo_edits, values):
        w.setText(str(v))
    fid.eoXEdit.editingFinished.emit()


def test_digital_camera_and_known_orientation_from_the_dock(make_docks, scan):
    session, stack, fid, gcp = make_docks(shown=False)
    assert fid.open_scan(scan) is not None
    session.crs = df.CRS
    _enter(fid)
    assert session.camera["pixel_size_um"] == 120.0
    assert session.camera["lens"]["k1"] == df.K1 and session.camera["lens"]["convention"] == "opencv"
    assert session.interior is not None and session.interior_error == ""
    assert session.resection_error == "", session.resection_error
    assert session.solution.resection.initial_method == "known"
    # the rigorous ENU frame (the default): κ about true north, the grid's ω-φ-κ turned by the
    # meridian convergence at 19.9° E in UTM 34N (central meridian 21° E)
    assert session.solution.exterior == session.solution.known_exterior
    assert session.solution.exterior.angles_deg()[2] == pytest.approx(df.EO["kappa_deg"] + 0.78, abs=0.05)
    assert "no fiducials" in fid.rmsLabel.text()
    doc = json.loads(open(session.project_path, encoding="utf-8").read())
    assert doc["version"] == 2 and doc["camera"]["pixel_size_um"] == 120.0
    assert doc["camera"]["lens"]["p2"] == df.P2 and doc["exterior"]["kappa_deg"] == df.EO["kappa_deg"]
    # the whole entry undoes step by step back to the film camera
    while session.camera.get("pixel_size_um") is not None or session.exterior:
        assert fid.undo_stack.canUndo()
        fid.undo_stack.undo()
    assert not fid.digitalCheck.isChecked() and not fid.knownCheck.isChecked()


def test_bad_principal_point_and_numbers_are_named(make_docks, scan):
    session, stack, fid, gcp = make_docks(shown=False)
    fid.open_scan(scan)
    session.crs = df.CRS
    _enter(fid)
    fid.ppPixelCheck.setChecked(True)
    fid.ppColSpin.setValue(5000.0)
    fid.ppColSpin.editingFinished.emit()
    assert session.solution is None
    assert "principal point of photo dmc.tif (principal_point_px col 5000" in session.resection_error
    assert "outside" in session.resection_error
    fid.ppColSpin.setValue(W / 2)
    fid.ppColSpin.editingFinished.emit()
    assert session.solution is not None
    fid.k2Edit.setText("1e-4x")
    fid.k2Edit.editingFinished.emit()
    assert "k2 is not a number: 1e-4x" in fid.overviewLabel.text()


def test_digital_camera_in_the_camera_library(make_docks, scan, tmp_path, monkeypatch):
    monkeypatch.setenv("RPC_ORTHO_CAMERA_LIBRARY", str(tmp_path / "cameras"))
    session, stack, fid, gcp = make_docks(shown=False)
    fid.open_scan(scan)
    session.crs = df.CRS
    _enter(fid)
    fid.ppPixelCheck.setChecked(True)
    fid.ppColSpin.setValue(390.5)
    fid.ppRowSpin.setValue(690.25)
    fid.ppColSpin.editingFinished.emit()
    fid.cameraNameEdit.setText("DMC-like")
    fid._on_camera_field()
    saved = dict(session.camera)
    path = fid.save_camera()
    doc = json.loads(open(path, encoding="utf-8").read())
    assert doc["pixel_size_um"] == 120.0 and doc["principal_point_px"] == [390.5, 690.25]
    assert "principal_point_mm" not in doc and doc["lens"]["k1"] == df.K1
    fid._camera_edit("reset", lambda s: s.__setitem__("camera", {"focal_mm": 152.0, "fiducials_mm": {}}))
    assert fid.load_camera(path)
    for k in ("pixel_size_um", "principal_point_px", "lens", "focal_mm"):
        assert session.camera[k] == saved[k], k
    # a film camera's library file has none of the digital keys (older plugins read it)
    fid._camera_edit(
        "film", lambda s: s["camera"].update(pixel_size_um=None, principal_point_px=None, lens=None)
    )
    fid.cameraNameEdit.setText("film")
    fid._on_camera_field()
    film = json.loads(open(fid.save_camera(), encoding="utf-8").read())
    assert not {"pixel_size_um", "principal_point_px", "lens"} & set(film)


def test_sensor_size_instead_of_the_pixel_pitch(make_docks, scan):
    session, stack, fid, gcp = make_docks(shown=False)
    fid.open_scan(scan)
    session.crs = df.CRS
    _enter(fid)
    fid.sizeModeCombo.setCurrentIndex(1)
    fid.sensorWSpin.setValue(92.16)
    fid.sensorHSpin.setValue(165.888)
    fid.sensorHSpin.editingFinished.emit()
    assert session.camera["pixel_size_um"] is None and session.camera["sensor_size_mm"] == [92.16, 165.888]
    px, py = session.interior.pixel_size_um_xy
    assert px == pytest.approx(120.0, abs=1e-9) and py == pytest.approx(165888.0 / H, abs=1e-9)
    assert session.solution is not None
    doc = json.loads(open(session.project_path, encoding="utf-8").read())
    assert doc["camera"]["sensor_size_mm"] == [92.16, 165.888] and "pixel_size_um" not in doc["camera"]
    assert not fid.sensorWSpin.isHidden() and fid.pitchSpin.isHidden()
