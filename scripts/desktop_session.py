"""The real QGIS desktop (under Xvfb) driven as a user would: the add-GCPs-and-regenerate loop.

    python3 scripts/desktop_session.py OUT_DIR      (needs xvfb-run; Debian package xvfb)

Starts `xvfb-run qgis --code scripts/desktop_session.py` with the plugin linked into a
temporary plugins folder and a fresh profile under OUT_DIR (HOME too: the user's profile and
the checkout are never touched). Inside QGIS the same file then: starts the plugin, shows its
docks, writes tests.synthetic.frame_scene's synthetic photo to OUT_DIR/photo, loads the Processing camera.json
from the camera library, clicks the 8 fiducials on the Fiducials dock's canvas and 6 GCPs on
the scan and on the main map (Web Mercator; GCPs in EOV), presses Generate RPC VRT and
Orthorectify, clicks a 7th GCP, presses Generate again, presses Orthorectify and Cancel at once,
then Orthorectify again; modal dialogs (e.g. QGIS's own datum transformation chooser) are
recorded and accepted. Every step, Python exception and dialog goes to OUT_DIR/session.json
with screenshots of the main window; the exit status is 0 when every check passed.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
import traceback

OUT_ENV = "RPC_ORTHO_SESSION_OUT"
ROOT_ENV = "RPC_ORTHO_SESSION_ROOT"
# QGIS runs --code by exec() of the file's text: no __file__ there, the launcher passes the root
ROOT = os.environ.get(ROOT_ENV) or os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def launch(out_dir: str, timeout_s: float = 1500.0) -> int:
    """Run this file inside `xvfb-run qgis --code`; print the session log; 0 when all checks passed."""
    out_dir = os.path.abspath(out_dir)
    plugins, profile, runtime = (os.path.join(out_dir, d) for d in ("plugins", "profile", "runtime"))
    for d in (plugins, profile, runtime):
        os.makedirs(d, exist_ok=True)
    os.chmod(runtime, 0o700)
    link = os.path.join(plugins, "rpc_ortho")
    if not os.path.lexists(link):
        os.symlink(ROOT, link)
    env = dict(os.environ, HOME=profile, QGIS_PLUGINPATH=plugins, XDG_RUNTIME_DIR=runtime)
    env.update({OUT_ENV: out_dir, ROOT_ENV: ROOT, "PYTHONDONTWRITEBYTECODE": "1"})
    env.pop("QT_QPA_PLATFORM", None)  # the real xcb platform, on the Xvfb display
    for k in ("PYTHONHOME", "PYTHONPATH"):
        env.pop(k, None)
    # QGIS's embedded Python finds its prefix through the python3 on PATH: the system's first
    # (a pyenv or venv python3 first on PATH gives "Couldn't load SIP module")
    env["PATH"] = "/usr/bin:/bin:" + env.get("PATH", "")
    cmd = ["xvfb-run", "-a", "-s", "-screen 0 1600x1000x24", "qgis", "--profiles-path", profile]
    cmd += ["--nologo", "--noversioncheck", "--code", os.path.join(ROOT, "scripts", "desktop_session.py")]
    with open(os.path.join(out_dir, "qgis_stderr.log"), "w") as err:
        subprocess.run(cmd, env=env, stdout=err, stderr=err, timeout=timeout_s, check=False)
    path = os.path.join(out_dir, "session.json")
    if not os.path.exists(path):
        print("QGIS wrote no session log; see", os.path.join(out_dir, "qgis_stderr.log"))
        return 2
    with open(path, encoding="utf-8") as f:
        log = json.load(f)
    for line in log["steps"]:
        print(line)
    for key in ("dialogs", "exceptions", "failed"):
        for item in log.get(key, []):
            print(f"{key}: {item}")
    return 0 if log.get("done") and not log.get("exceptions") and not log.get("failed") else 1


# --------------------------------------------------------------------------- inside QGIS
def drive(out_dir: str) -> None:
    """Run by QGIS (--code): schedule the session on the event loop."""
    import qgis.utils
    from qgis.PyQt.QtCore import QTimer
    from qgis.PyQt.QtWidgets import QApplication, QDialog, QMessageBox

    if ROOT not in sys.path:
        sys.path.insert(0, ROOT)
    log = {"steps": [], "exceptions": [], "dialogs": [], "failed": [], "done": False}
    path = os.path.join(out_dir, "session.json")

    def save() -> None:
        with open(path, "w", encoding="utf-8") as f:
            json.dump(log, f, indent=1, ensure_ascii=False)

    shown = qgis.utils.showException

    def show_exception(type_, value, tb, msg, *args, **kwargs):  # what a user sees as a Python error
        log["exceptions"].append("".join(traceback.format_exception(type_, value, tb)))
        save()
        return shown(type_, value, tb, msg, *args, **kwargs)

    qgis.utils.showException = show_exception
    seen = set()

    def watchdog() -> None:
        w = QApplication.activeModalWidget()
        if w is None or id(w) in seen:
            return
        seen.add(id(w))
        text = f"{w.windowTitle()} ({type(w).__name__})"
        if isinstance(w, QMessageBox):
            text += ": " + w.text()
        log["dialogs"].append(text)
        w.grab().save(os.path.join(out_dir, f"dialog_{len(seen)}.png"))
        save()
        QTimer.singleShot(300, w.accept if isinstance(w, QDialog) else w.close)

    def run() -> None:
        try:
            _session(out_dir, log, save)
        except Exception:
            log["exceptions"].append(traceback.format_exc())
        finally:
            log["done"] = True
            save()
            from qgis.core import QgsProject

            QgsProject.instance().setDirty(False)
            QTimer.singleShot(500, lambda: os._exit(0))  # no "save the project?" question

    drive.watchdog = QTimer()  # kept alive on the function object
    drive.watchdog.timeout.connect(watchdog)
    drive.watchdog.start(500)
    QTimer.singleShot(2000, run)


def _session(out_dir: str, log: dict, save) -> None:
    import qgis.utils
    from osgeo import gdal
    from pyproj import Transformer
    from qgis.core import (
        QgsApplication,
        QgsCoordinateReferenceSystem,
        QgsPointXY,
        QgsProject,
        QgsRasterLayer,
        QgsRectangle,
    )
    from qgis.PyQt.QtCore import QPoint, Qt
    from qgis.PyQt.QtTest import QTest
    from qgis.utils import iface

    from tests.qgis.test_docks_support import write_scene_files

    def note(*parts) -> None:
        log["steps"].append(" ".join(str(p) for p in parts))
        save()

    def check(ok, what: str) -> None:
        if not ok:
            log["failed"].append(what)
        note("ok  " if ok else "FAIL", what)

    def pump(seconds: float) -> None:
        t0 = time.time()
        while time.time() - t0 < seconds:
            QgsApplication.processEvents()
            time.sleep(0.01)

    def click(canvas, x: float, y: float, units_per_px: float) -> None:
        hw, hh = 0.5 * canvas.width() * units_per_px, 0.5 * canvas.height() * units_per_px
        canvas.setExtent(QgsRectangle(x - hw, y - hh, x + hw, y + hh))
        canvas.refresh()
        pump(0.05)
        s = canvas.getCoordinateTransform().transform(QgsPointXY(x, y))
        QTest.mouseClick(canvas.viewport(), Qt.LeftButton, Qt.NoModifier, QPoint(round(s.x()), round(s.y())))
        pump(0.05)

    def grab(name: str) -> None:
        iface.mainWindow().grab().save(os.path.join(out_dir, name))

    check(qgis.utils.loadPlugin("rpc_ortho") and qgis.utils.startPlugin("rpc_ortho"), "plugin started")
    note("QGIS", qgis.utils.Qgis.QGIS_VERSION)
    plugin = qgis.utils.plugins["rpc_ortho"]
    fid, gcp = plugin.docks
    gcp.open_reports = False
    for action in plugin.actions:
        if action.isCheckable():
            action.trigger()  # the two dock toggles
    iface.mainWindow().resize(1600, 1000)
    pump(0.5)
    check(fid.isVisible() and gcp.isVisible(), "both docks shown")

    photo = os.path.join(out_dir, "photo")
    os.makedirs(photo, exist_ok=True)
    scene, scan, dem_path = write_scene_files(photo, n_gcps=7, n_checks=6)
    lib = os.path.join(out_dir, "cameras")
    os.makedirs(lib, exist_ok=True)
    os.environ["RPC_ORTHO_CAMERA_LIBRARY"] = lib
    with open(os.path.join(lib, "RC-10 synthetic.json"), "w", encoding="utf-8") as f:
        json.dump(scene.camera.to_dict(), f)  # the camera.json of Generate RPC VRT

    check(fid.open_scan(scan), "scan opened")
    fid.refresh_library()
    fid.libraryCombo.setCurrentIndex(fid.libraryCombo.findText("RC-10 synthetic"))
    fid.loadCameraButton.click()
    session = fid.session
    check(
        session.camera["focal_mm"] == scene.camera.focal_mm, "camera.json loaded: " + fid.overviewLabel.text()
    )
    for k in scene.camera.fiducials_mm:
        fid.select_mark(k)
        col, row = scene.fiducials_px[k]
        click(fid.canvas, col, -row, 0.01)
    check(len(session.fiducials) == 8 and session.interior is not None, "8 fiducials: " + fid.rmsLabel.text())
    grab("1_fiducials.png")

    dem = QgsRasterLayer(dem_path, "dem")
    QgsProject.instance().addMapLayer(dem)
    pump(1.0)
    gcp.demCombo.setLayer(dem)
    gcp.crsWidget.setCrs(QgsCoordinateReferenceSystem("EPSG:23700"))
    canvas = iface.mapCanvas()
    canvas.setDestinationCrs(QgsCoordinateReferenceSystem("EPSG:3857"))
    iface.actionPan().trigger()
    pan = canvas.mapTool()
    to_web = Transformer.from_crs("EPSG:23700", "EPSG:3857", always_xy=True)

    def click_gcp(p) -> None:
        gcp.pickScanButton.setChecked(True)
        click(gcp.canvas, p.col, -p.row, 0.01)
        armed = canvas.mapTool() is gcp.map_tool
        click(canvas, *to_web.transform(p.x, p.y), 0.01)
        g = session.gcps[-1]
        d_px = max(abs(g["col"] - p.col), abs(g["row"] - p.row))
        d_m = max(abs(g["x"] - p.x), abs(g["y"] - p.y))
        check(
            armed and canvas.mapTool() is pan and d_px <= 0.01 and d_m < 0.02 and g["z_source"] == "dem:dem",
            f"GCP {g['id']}: map tool armed by the scan click, pan tool back after the ground click; "
            f"{d_px:.3f} px, {d_m:.3f} m from the truth",
        )

    for p in scene.gcps[:-1]:
        click_gcp(p)
    note("resection:", gcp.rmsLabel.text())
    grab("2_gcps.png")

    def press(button, what: str) -> str:
        t0 = time.time()
        button.click()
        while gcp._task is not None and time.time() - t0 < 900:
            pump(0.05)
        text = gcp.saveLabel.text()
        check("finished" in text, f"{what} ({time.time() - t0:.1f} s): {text}")
        return gcp.last_results.get("OUTPUT", "")

    vrt = press(gcp.rpcButton, "Generate RPC VRT")
    rpc1 = gdal.Open(vrt).GetMetadata("RPC")
    ortho = press(gcp.orthoButton, "Orthorectify")
    with open(ortho, "rb") as f:
        ortho1 = f.read()
    grab("3_first_ortho.png")
    click_gcp(scene.gcps[-1])
    check(press(gcp.rpcButton, "Generate RPC VRT again") == vrt, "the same VRT path")
    check(
        gdal.Open(vrt).GetMetadata("RPC") != rpc1 and os.path.exists(vrt + ".bak"), "new RPCs, previous .bak"
    )
    gcp.orthoButton.click()
    gcp.cancelButton.click()  # at once: while it checks its inputs
    while gcp._task is not None:
        pump(0.05)
    with open(ortho, "rb") as f:
        unchanged = f.read() == ortho1
    text = gcp.saveLabel.text()
    check("cancelled: Cancelled" in text and "failed" not in text and unchanged, "cancelled at once: " + text)
    check(press(gcp.orthoButton, "Orthorectify again") == ortho, "the same orthophoto path")
    with open(ortho, "rb") as f:
        check(f.read() != ortho1 and os.path.exists(ortho + ".bak"), "orthophoto replaced, previous .bak")
    note("files:", ", ".join(sorted(os.listdir(photo))))
    note("layers:", ", ".join(sorted(lyr.name() for lyr in QgsProject.instance().mapLayers().values())))
    grab("4_final.png")


if os.environ.get(OUT_ENV):  # executed by QGIS through --code (its __name__ is "__main__" too)
    drive(os.environ[OUT_ENV])
elif __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    sys.exit(launch(sys.argv[1]))
