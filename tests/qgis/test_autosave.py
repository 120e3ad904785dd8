"""Nothing lost: a QGIS process is killed (SIGKILL) between clicks; reopening the scan restores them.

The child process is a real QgsApplication with the docks; it places fiducials and
GCPs by simulated clicks and reports each placed point on stdout. The parent kills
it without warning as soon as it has seen 10 clicks (the child is busy with the next
ones), then opens the same scan in fresh docks: every reported point is back, and at
most the click in flight may be missing from the report.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from tests.conftest import PLUGINS_DIR, ROOT
from tests.qgis.test_docks_support import camera_state, write_scene_files

CHILD = textwrap.dedent(
    """
    import json, os, sys, time
    sys.path[:0] = [{root!r}, {plugins!r}]
    from qgis.core import QgsApplication
    app = QgsApplication([], True)
    app.initQgis()
    from rpc_ortho.ui import create_docks
    from tests.qgis.test_docks_support import click_map_point, prepare_canvas
    job = json.load(open(sys.argv[1]))
    session, stack, fid, gcp = create_docks(None)
    for d in (fid, gcp):
        d.canvas.setFixedSize(400, 400)
        d.show()
        prepare_canvas(d.canvas)
    assert fid.open_scan(job["scan"])
    fid._camera_edit("camera", lambda s: s.__setitem__("camera", job["camera"]))
    for k, (col, row) in job["fiducials"].items():
        fid.select_mark(k)
        click_map_point(fid.canvas, col, -row, map_units_per_px=0.01)
        print("F", k, repr(session.fiducials[k][0]), repr(session.fiducials[k][1]), flush=True)
    for col, row in job["gcps"]:
        gcp.gcpTable.clearSelection()
        click_map_point(gcp.canvas, col, -row, map_units_per_px=0.01)
        g = session.gcps[-1]
        print("G", g["id"], repr(g["col"]), repr(g["row"]), flush=True)
    print("DONE", flush=True)
    time.sleep(120)
    """
)


@pytest.fixture
def docks(make_docks):
    return make_docks(shown=False)


def test_killed_qgis_loses_at_most_the_last_click(tmp_path, docks):
    folder = str(tmp_path)
    scene, scan, _dem = write_scene_files(folder)
    job = {
        "scan": scan,
        "camera": camera_state(scene),
        "fiducials": {k: list(v) for k, v in scene.fiducials_px.items()},
        "gcps": [[p.col, p.row] for p in scene.gcps],
    }
    job_path = os.path.join(folder, "job.json")
    with open(job_path, "w") as f:
        json.dump(job, f)
    child_path = os.path.join(folder, "child.py")
    with open(child_path, "w") as f:
        f.write(CHILD.format(root=ROOT, plugins=PLUGINS_DIR))
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen", PYTHONDONTWRITEBYTECODE="1")
    proc = subprocess.Popen(
        [sys.executable, child_path, job_path],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
        env=env,
        cwd=ROOT,
    )
    reported = []
    deadline = time.time() + 120
    try:
        while time.time() < deadline:
            line = proc.stdout.readline()
            if not line:
                break
            if line[0] in "FG":
                kind, pid, a, b = line.split()
                reported.append((kind, pid, float(a), float(b)))
            if len(reported) == 10:
                os.kill(proc.pid, signal.SIGKILL)  # mid-session: the child is placing GCP 3
                break
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait(30)
    assert proc.returncode == -signal.SIGKILL
    assert len(reported) == 10, "the child reported fewer clicks than expected"

    session, _stack, fid, _gcp = docks
    assert fid.open_scan(scan)
    assert "Restored" in fid.overviewLabel.text()
    fids = {k: tuple(v) for k, v in session.fiducials.items()}
    gcps = {g["id"]: (g["col"], g["row"]) for g in session.gcps}
    for kind, pid, a, b in reported:
        if kind == "F":
            assert fids[pid] == (a, b)  # bit-identical through the JSON file
        else:
            assert gcps[pid] == (a, b)
    n_reported_gcps = sum(1 for r in reported if r[0] == "G")
    assert len(fids) == 8
    assert n_reported_gcps <= len(gcps) <= n_reported_gcps + 1  # at most the click in flight
    assert session.camera["fiducials_mm"] == job["camera"]["fiducials_mm"]
    assert session.interior is not None
