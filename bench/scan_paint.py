"""Benchmark: first paint of a 17 698 × 16 880 scan in the Fiducials dock, and UI responsiveness
while its overviews are built in a QgsTask.

Run: `QT_QPA_PLATFORM=offscreen .venv/bin/python bench/scan_paint.py [--keep] [--size WxH]`

Steps, all in one run (one QgsApplication):
  0. write the scan (uint8, tiled GeoTIFF, no georeference) — not timed against anything;
  1. baseline: first paint of the full scan in the dock's canvas WITHOUT overviews;
  2. the dock opens the scan: it starts BuildOverviewsTask in the task manager; a 10 ms
     QTimer measures how the event loop keeps turning (gaps between ticks) until done;
  3. target: first paint in a fresh dock WITH overviews (3 repeats; target ≤ 2 s);
  4. baseline: the same overview build run in the main thread (what the task avoids):
     the timer's largest gap is then the whole build.
Prints timings and ratios against the baselines. The file goes to bench/output/ and is
deleted at the end unless --keep.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)
os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

import numpy as np  # noqa: E402
from osgeo import gdal  # noqa: E402
from qgis.core import QgsApplication, QgsRasterLayer  # noqa: E402
from qgis.PyQt.QtCore import QElapsedTimer, QTimer  # noqa: E402

import tests.conftest  # noqa: E402,F401  (links the checkout as the `rpc_ortho` package)

CANVAS_PX = (900, 700)


def write_scan(path: str, width: int, height: int) -> float:
    """A film-scan-like uint8 raster: grain texture, frame border, marks; tiled, uncompressed."""
    t0 = time.perf_counter()
    drv = gdal.GetDriverByName("GTiff")
    ds = drv.Create(path, width, height, 1, gdal.GDT_Byte, ["TILED=YES", "BLOCKXSIZE=256", "BLOCKYSIZE=256"])
    band = ds.GetRasterBand(1)
    rng = np.random.default_rng(1)
    rows = 1024
    cols = np.arange(width)
    for r0 in range(0, height, rows):
        n = min(rows, height - r0)
        rr = np.arange(r0, r0 + n)[:, None]
        img = (110 + 60 * np.sin(cols[None, :] / 900.0) * np.cos(rr / 700.0)).astype(np.int16)
        img += rng.integers(-20, 20, size=(n, width), dtype=np.int16)
        border = (cols[None, :] < 400) | (cols[None, :] > width - 400) | (rr < 400) | (rr > height - 400)
        img[np.broadcast_to(border, img.shape)] = 15
        band.WriteArray(np.clip(img, 0, 255).astype(np.uint8), 0, r0)
    ds.FlushCache()
    ds = None
    return time.perf_counter() - t0


def wait_for_paint(app, canvas, timeout_s: float = 120.0) -> float:
    """Seconds from now until the canvas has finished its next render."""
    done = []
    canvas.mapCanvasRefreshed.connect(lambda: done.append(time.perf_counter()))
    t0 = time.perf_counter()
    while not done and time.perf_counter() - t0 < timeout_s:
        app.processEvents()
        time.sleep(0.001)
    canvas.mapCanvasRefreshed.disconnect()
    if not done:
        raise RuntimeError("the canvas never finished rendering")
    return done[0] - t0


class LoopMonitor:
    """A 10 ms QTimer; records the gaps between its ticks (how freely the event loop turns)."""

    def __init__(self, interval_ms: int = 10) -> None:
        self.interval_ms = interval_ms
        self.timer = QTimer()
        self.timer.setInterval(interval_ms)
        self.clock = QElapsedTimer()
        self.last = None
        self.gaps: list[float] = []
        self.timer.timeout.connect(self._tick)

    def _tick(self) -> None:
        now = self.clock.elapsed()
        if self.last is not None:
            self.gaps.append(float(now - self.last))
        self.last = now

    def start(self) -> None:
        self.clock.start()
        self.last = 0.0
        self.timer.start()

    def stop(self) -> None:
        self._tick()
        self.timer.stop()

    def summary(self) -> str:
        g = np.array(self.gaps) if self.gaps else np.array([0.0])
        return (
            f"{len(self.gaps)} ticks, gap median {np.median(g):.0f} ms, p99 {np.percentile(g, 99):.0f} ms, "
            f"max {g.max():.0f} ms"
        )


def make_dock():
    from rpc_ortho.ui import create_docks

    session, stack, fid, gcp = create_docks(None)
    fid.resize(*CANVAS_PX)
    fid.canvas.setFixedSize(*CANVAS_PX)
    fid.show()
    return session, stack, fid, gcp


def drop_dock(app, docks) -> None:
    session, stack, fid, gcp = docks
    fid.cleanup()
    gcp.cleanup()
    fid.deleteLater()
    gcp.deleteLater()
    app.processEvents()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="17698x16880", help="scan size WxH in pixels")
    ap.add_argument("--keep", action="store_true", help="keep the scan in bench/output/")
    args = ap.parse_args()
    width, height = (int(v) for v in args.size.lower().split("x"))

    app = QgsApplication([], True)
    app.initQgis()
    from rpc_ortho.ui.scan_canvas import ScanCanvas
    from rpc_ortho.ui.tasks import BuildOverviewsTask, has_overviews

    out = os.path.join(HERE, "output")
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, f"scan_{width}x{height}.tif")
    for f in (path, path + ".ovr", path + ".aux.xml"):
        if os.path.exists(f):
            os.remove(f)
    t_write = write_scan(path, width, height)
    mb = os.path.getsize(path) / 1e6
    print(f"scan {width} × {height} px, {mb:.0f} MB uint8 tiled GeoTIFF written in {t_write:.1f} s")

    # 1. baseline: first paint without overviews
    canvas = ScanCanvas()
    canvas.setFixedSize(*CANVAS_PX)
    canvas.show()
    layer = QgsRasterLayer(path, "scan", "gdal")
    assert layer.isValid() and not has_overviews(path)
    t0 = time.perf_counter()
    canvas.set_scan(layer)
    t_no_ovr = (time.perf_counter() - t0) + wait_for_paint(app, canvas)
    canvas.cleanup()
    canvas.deleteLater()
    del layer
    print(f"[baseline] first paint WITHOUT overviews: {t_no_ovr:.2f} s")

    # 2. the dock builds overviews in a QgsTask; the event loop keeps turning
    docks = make_dock()
    fid = docks[2]
    mon = LoopMonitor()
    mon.start()
    t0 = time.perf_counter()
    fid.open_scan(path)
    task = fid._task
    assert task is not None, "the dock did not start an overview task"
    while fid._task is not None and time.perf_counter() - t0 < 900:
        app.processEvents()
        time.sleep(0.002)
    t_task = time.perf_counter() - t0
    mon.stop()
    assert has_overviews(path), "overviews were not built"
    print(f"[task] overviews built in a QgsTask in {t_task:.1f} s; event loop meanwhile: {mon.summary()}")
    task_max_gap = max(mon.gaps)
    drop_dock(app, docks)

    # 3. target: first paint WITH overviews, fresh dock and layer each time
    paints = []
    for _ in range(3):
        docks = make_dock()
        fid = docks[2]
        t0 = time.perf_counter()
        fid.open_scan(path)
        paints.append((time.perf_counter() - t0) + wait_for_paint(app, fid.canvas))
        assert fid._task is None, "overviews exist: no task expected"
        drop_dock(app, docks)
    t_paint = statistics.median(paints)
    verdict = "met" if max(paints) <= 2 else "NOT met"
    runs = ", ".join(f"{p:.2f}" for p in paints)
    print(
        f"[target] first paint WITH overviews in the dock: median {t_paint:.2f} s "
        f"(runs {runs}; target ≤ 2 s: {verdict}); "
        f"{t_no_ovr / t_paint:.1f}× faster than without overviews"
    )

    # 4. baseline: the same build in the main thread
    os.remove(path + ".ovr")
    mon = LoopMonitor()
    mon.start()
    QTimer.singleShot(50, lambda: None)
    app.processEvents()
    t0 = time.perf_counter()
    blocking = BuildOverviewsTask(path)
    ok = blocking.run()  # in the main thread: nothing else runs meanwhile
    t_block = time.perf_counter() - t0
    app.processEvents()
    mon.stop()
    print(
        f"[baseline] the same build in the main thread: {t_block:.1f} s (ok={ok}); "
        f"event loop: {mon.summary()}"
    )
    print(
        f"largest event-loop gap: task {task_max_gap:.0f} ms vs main thread {max(mon.gaps):.0f} ms "
        f"({max(mon.gaps) / max(task_max_gap, 1.0):.0f}× shorter with the task)"
    )

    if not args.keep:
        for f in (path, path + ".ovr", path + ".aux.xml"):
            if os.path.exists(f):
                os.remove(f)
    app.exitQgis()
    return 0 if max(paints) <= 2.0 else 1


if __name__ == "__main__":
    sys.exit(main())
