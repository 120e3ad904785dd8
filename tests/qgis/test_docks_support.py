"""Shared set-up for the dock tests: a synthetic scene on disk and simulated canvas clicks.

(No tests here; the module name keeps it next to the dock tests it serves.)
"""

from __future__ import annotations

import os
import time

import numpy as np
from osgeo import gdal
from qgis.core import QgsPointXY, QgsRectangle
from qgis.PyQt.QtCore import QCoreApplication, QEvent, QPoint, Qt
from qgis.PyQt.QtTest import QTest

CANVAS_PX = 400  # canvas widget size used by the tests (square)


def write_scene_files(folder: str, pixel_size_um: float = 200.0, n_gcps: int = 8, n_checks: int = 4):
    """Scene truth from tests.synthetic.frame_scene, a raw scan GeoTIFF without georeference, and the DEM."""
    from tests.synthetic.frame_scene import build_scene, write_geotiff

    scene = build_scene(pixel_size_um=pixel_size_um, n_gcps=n_gcps, n_checks=n_checks)
    scan = os.path.join(folder, "scan.tif")
    drv = gdal.GetDriverByName("GTiff")
    ds = drv.Create(scan, scene.width, scene.height, 1, gdal.GDT_Byte)
    yy, xx = np.mgrid[0 : scene.height, 0 : scene.width]
    ds.GetRasterBand(1).WriteArray(((xx // 50 + yy // 50) % 2 * 120 + 60).astype(np.uint8))
    ds = None
    dem = os.path.join(folder, "dem.tif")
    write_geotiff(dem, scene.dem, scene.dem_geotransform, scene.crs)
    return scene, scan, dem


def write_gcp_csv(path: str, scene) -> str:
    """The scene's GCPs (none a check point) as the dock's id,col,row,x,y,z,check CSV; returns `path`."""
    with open(path, "w") as f:
        f.write("id,col,row,x,y,z,check\n")
        for p in scene.gcps:
            f.write(f"{p.id},{p.col},{p.row},{p.x},{p.y},{p.z},0\n")
    return path


def close_docks(*docks) -> None:
    """Clean up (disconnect, stop tasks) and delete docks made by `rpc_ortho.ui.create_docks`."""
    for d in docks:
        d.cleanup()
    for d in docks:
        d.deleteLater()
    QCoreApplication.sendPostedEvents(None, QEvent.DeferredDelete)


def process_events_for(app, seconds: float) -> None:
    """Let the event loop run for `seconds` (a task starts, signals arrive)."""
    t0 = time.time()
    while time.time() - t0 < seconds:
        app.processEvents()
        time.sleep(0.01)


def wait_for_no_tasks(app, timeout_s: float = 300.0) -> int:
    """Process events until QgsTaskManager has no active task (or `timeout_s`); the count left."""
    from qgis.core import QgsApplication

    t0 = time.time()
    while QgsApplication.taskManager().countActiveTasks() and time.time() - t0 < timeout_s:
        app.processEvents()
        time.sleep(0.01)
    return QgsApplication.taskManager().countActiveTasks()


def prepare_canvas(canvas, size: int = CANVAS_PX) -> None:
    canvas.resize(size, size)
    canvas.show()
    QTest.qWaitForWindowExposed(canvas, 1000)


def click_map_point(canvas, x: float, y: float, map_units_per_px: float = 0.01, button=Qt.LeftButton):
    """Zoom `canvas` so that (x, y) lies near the centre at `map_units_per_px`, click there.

    Returns the map point QGIS assigns to the clicked screen pixel (the expected value
    after the canvas transform); it lies within half a screen pixel of (x, y).
    """
    half = 0.5 * CANVAS_PX * map_units_per_px
    canvas.setExtent(QgsRectangle(x - half, y - half, x + half, y + half))
    canvas.refresh()
    screen = canvas.getCoordinateTransform().transform(QgsPointXY(x, y))
    pos = QPoint(int(round(screen.x())), int(round(screen.y())))
    expected = canvas.getCoordinateTransform().toMapCoordinates(pos.x(), pos.y())
    QTest.mouseClick(canvas.viewport(), button, Qt.NoModifier, pos)
    return expected


def drag_map_points(canvas, x0: float, y0: float, x1: float, y1: float) -> None:
    """Press at map (x0, y0), move and release at (x1, y1) (both visible on the canvas)."""
    t = canvas.getCoordinateTransform()
    a = t.transform(QgsPointXY(x0, y0))
    b = t.transform(QgsPointXY(x1, y1))
    pa = QPoint(int(round(a.x())), int(round(a.y())))
    pb = QPoint(int(round(b.x())), int(round(b.y())))
    QTest.mousePress(canvas.viewport(), Qt.LeftButton, Qt.NoModifier, pa)
    QTest.mouseMove(canvas.viewport(), pb)
    QTest.mouseRelease(canvas.viewport(), Qt.LeftButton, Qt.NoModifier, pb)
    return t.toMapCoordinates(pb.x(), pb.y())


def camera_state(scene) -> dict:
    c = scene.camera
    return {
        "name": c.name,
        "focal_mm": c.focal_mm,
        "principal_point_mm": list(c.principal_point_mm),
        "symmetry_point_mm": list(c.symmetry_point_mm),
        "fiducials_mm": {k: list(v) for k, v in c.fiducials_mm.items()},
        "distortion_table": [list(t) for t in c.distortion_table()],
        "distortion_sign": 1,
    }


def docks_on_scene(qgis_iface, folder: str, pixel_size_um: float = 200.0):
    """`(scene, scan, session, stack, fid, gcp)`: new docks (as create_docks gives them) on the
    synthetic scene written to `folder`, with its camera and fiducial marks set, the DEM added as
    a layer and chosen, and the scene's CRS; no GCPs yet (callers import or click them). Reports
    are not opened."""
    from qgis.core import QgsCoordinateReferenceSystem, QgsProject, QgsRasterLayer
    from rpc_ortho.ui import create_docks

    scene, scan, dem_path = write_scene_files(folder, pixel_size_um=pixel_size_um)
    session, stack, fid, gcp = create_docks(qgis_iface)
    gcp.open_reports = False
    fid.open_scan(scan)
    fid._camera_edit("camera", lambda s: s.__setitem__("camera", camera_state(scene)))
    fid._camera_edit(
        "marks", lambda s: s.__setitem__("fiducials", {k: list(v) for k, v in scene.fiducials_px.items()})
    )
    dem = QgsRasterLayer(dem_path, "dem")
    QgsProject.instance().addMapLayer(dem)
    gcp.demCombo.setLayer(dem)
    gcp.crsWidget.setCrs(QgsCoordinateReferenceSystem(scene.crs))
    return scene, scan, session, stack, fid, gcp
