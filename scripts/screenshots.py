"""Screenshots of the docks for docs/user-guide.md, made from the real widgets, offscreen, on a
1366 × 768 laptop screen: the plugin loaded into a QGIS-like main window of that size
(tests/qgis/laptop.py), the docks where the plugin puts them (tabified, right dock area).

Run: `QT_QPA_PLATFORM=offscreen .venv/bin/python scripts/screenshots.py [out_dir]`
(default out_dir: docs/img). The data are real: tests/synthetic/frame_scene.py's synthetic archive
photo (a rendered 2300 × 2300 px scan, rotated 90° in the scanner, with its camera
calibration, fiducial measurements, GCPs and check points and the DEM). The script
drives the docks the way a user does (camera loaded, fiducials placed, GCPs imported)
and grabs each dock after its canvas has finished rendering.
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)
os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

from qgis.core import QgsApplication, QgsProject, QgsRasterLayer  # noqa: E402

import tests.conftest  # noqa: E402,F401  (links the checkout as the `rpc_ortho` package)


def wait_render(app, canvas, timeout_s: float = 60.0) -> None:
    done = []
    canvas.mapCanvasRefreshed.connect(lambda: done.append(1))
    canvas.refresh()
    t0 = time.time()
    while not done and time.time() - t0 < timeout_s:
        app.processEvents()
        time.sleep(0.01)
    canvas.mapCanvasRefreshed.disconnect()
    for _ in range(5):
        app.processEvents()


def grab(app, dock, path: str, widget=None) -> None:
    """Save `widget` (default: the dock) after the dock's canvas has rendered."""
    dock.raise_()
    for _ in range(10):
        app.processEvents()
    if dock.canvas.isVisible():
        wait_render(app, dock.canvas)  # a render queued before the last layout change …
        wait_render(app, dock.canvas)  # … and one at the final size and extent
    (widget or dock).grab().save(path)
    print("wrote", os.path.relpath(path, ROOT), (widget or dock).width(), "×", (widget or dock).height())


def main() -> int:
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "docs", "img")
    os.makedirs(out, exist_ok=True)
    app = QgsApplication([], True)
    app.initQgis()

    import rpc_ortho

    from tests.qgis.laptop import LaptopIface, settle
    from tests.qgis.test_docks_support import camera_state
    from tests.synthetic.frame_scene import build_scene, write_scene

    work = tempfile.mkdtemp(prefix="rpc_ortho_shots_")
    scene = build_scene(pixel_size_um=100.0)
    paths = write_scene(scene, work, truth_ortho=False)

    iface = LaptopIface()  # 1366 × 768
    plugin = rpc_ortho.classFactory(iface)
    plugin.initGui()
    iface.show()
    fid, gcp = plugin.docks
    session = plugin.session
    gcp.open_reports = False
    for dock in (fid, gcp):
        dock.show()
    settle()
    fid.raise_()
    fid.open_scan(paths["scan"])
    fid._camera_edit("Load camera", lambda s: s.__setitem__("camera", camera_state(scene)))

    # two marks placed by the user: the others are predicted, the canvas zooms to the next one
    for k in ("1", "2"):
        fid.place_mark(k, *scene.fiducials_px[k])
    # the cursor near the predicted mark 3: the loupe shows it magnified
    from qgis.core import QgsPointXY
    from qgis.PyQt.QtCore import QPoint
    from qgis.PyQt.QtTest import QTest

    for _ in range(10):
        app.processEvents()
    col, row = session.predict_fiducials()["3"]
    p = fid.canvas.getCoordinateTransform().transform(QgsPointXY(col + 3, -row - 2))
    QTest.mouseMove(fid.canvas.viewport(), QPoint(int(p.x()), int(p.y())))
    wait_render(app, fid.canvas.loupe)
    grab(app, fid, os.path.join(out, "fiducials_predicted.png"))

    for k, (col, row) in scene.fiducials_px.items():
        if k not in session.fiducials:
            fid.place_mark(k, col, row)
    fid.canvas.zoomToFullExtent()
    fid.fiducialTable.selectRow(0)
    grab(app, fid, os.path.join(out, "fiducials_dock.png"))

    fid.tabs.setCurrentWidget(fid.cameraTab)
    grab(app, fid, os.path.join(out, "camera_panel.png"))
    fid.tabs.setCurrentWidget(fid.marksTab)

    dem = QgsRasterLayer(paths["dem"], "dem (EOV, 10 m)")
    QgsProject.instance().addMapLayer(dem)
    gcp.demCombo.setLayer(dem)
    from qgis.core import QgsCoordinateReferenceSystem

    gcp.crsWidget.setCrs(QgsCoordinateReferenceSystem(scene.crs))
    gcp.import_points(paths["gcps_csv"])
    gcp.raise_()
    settle()
    gcp.canvas.zoomToFullExtent()
    if session.gcps:
        gcp.gcpTable.selectRow(0)
    grab(app, gcp, os.path.join(out, "gcp_dock.png"))
    grab(app, gcp, os.path.join(out, "laptop_gcp.png"), widget=iface.window)
    fid.raise_()
    grab(app, fid, os.path.join(out, "laptop_fiducials.png"), widget=iface.window)
    print(f"fiducials RMS {session.interior.rms_px:.2f} px; GCP RMS {session.resection.rms_px:.2f} px")

    plugin.unload()
    app.processEvents()
    QgsProject.instance().removeAllMapLayers()
    shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    rc = main()
    # QGIS 3.22's teardown after the offscreen grabs (exitQgis, then the interpreter's) crashed
    # with a segmentation fault, failing `make screenshots` after every image was written and
    # closed: leave without the teardown, keeping the script's own exit status.
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(rc)
