"""A full disk under `qgis_process` (Debian 12: /usr/bin/qgis_process.bin), where GDAL's Python
exceptions are off as in QGIS desktop: Orthorectify and the push-broom RPB fail with exit code 1
and the message, never a segfault (exit 139 / -11, which in QGIS desktop takes the session
down), and leave no file at the output path; an existing output stays byte-identical.

The disk is filled with RLIMIT_FSIZE in the child (SIGXFSZ ignored, so write() fails with EFBIG
as on a full disk); the limit is set after QGIS's profile exists, so only the algorithm's own
writes reach it.
"""

from __future__ import annotations

import hashlib
import os
import resource
import signal
import subprocess

import pytest

from core.pushbroom.metadata import write_pushbroom
from scripts.demo import QGIS_PROCESS, qgis_process_env
from tests.core.test_ortho import make_scene
from tests.synthetic.pushbroom_scene import synthetic_liss3_document

pytestmark = pytest.mark.skipif(not os.path.exists(QGIS_PROCESS), reason="qgis_process.bin is not installed")


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    return qgis_process_env(str(tmp_path_factory.mktemp("qgis_process_faults")))


def run_limited(env: dict, algorithm: str, params: dict, fsize: int) -> subprocess.CompletedProcess:
    def limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (fsize, resource.RLIM_INFINITY))

    args = [QGIS_PROCESS, "run", algorithm, "--"] + [f"{k}={v}" for k, v in params.items()]
    return subprocess.run(args, env=env, capture_output=True, text=True, timeout=600, preexec_fn=limit)


def folder_state(folder: str) -> dict:
    out = {}
    for name in sorted(os.listdir(folder)):
        with open(os.path.join(folder, name), "rb") as f:
            out[name] = hashlib.sha256(f.read()).hexdigest()
    return out


@pytest.mark.parametrize("fsize, existing", [(30_000, False), (190_000, True)])
def test_orthorectify_to_a_full_disk_exits_1_not_139(env, tmp_path, fsize, existing):
    scene = make_scene(str(tmp_path / "in"))
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    out = str(out_dir / "ortho.tif")
    if existing:
        with open(out, "wb") as f:
            f.write(b"the user's earlier orthophoto")
    before = folder_state(str(out_dir))
    inputs = folder_state(scene["folder"])
    params = {"INPUT": scene["src"], "DEM": scene["dem"], "TARGET_CRS": "EPSG:23700", "OUTPUT": out}
    res = run_limited(env, "rpcortho:orthorectify", params, fsize)
    text = res.stdout + res.stderr
    assert res.returncode == 1, f"exit {res.returncode} (139/-11: a segfault)\n{text[-3000:]}"
    assert folder_state(str(out_dir)) == before  # nothing new, no temporary file, existing untouched
    # the inputs byte-identical (QGIS itself may add a .aux.xml of statistics beside the DEM)
    assert {k: v for k, v in folder_state(scene["folder"]).items() if k in inputs} == inputs
    assert "Writing the orthophoto failed" in text and "disk may be full" in text, text[-3000:]


@pytest.mark.parametrize("existing", [False, True], ids=["new", "existing"])
def test_pushbroom_rpb_to_a_full_disk(env, tmp_path, existing):
    meta = str(tmp_path / "liss3.json")
    write_pushbroom(synthetic_liss3_document(), meta)
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    rpb = str(out_dir / "later.RPB")
    if existing:
        with open(rpb, "w", encoding="utf-8") as f:
            f.write("the user's earlier RPB\n")
    before = folder_state(str(out_dir))
    params = {"METADATA": meta, "FORMAT": 1, "OUTPUT": rpb, "OVERWRITE": "true", "ORDER": 2}
    params.update(HEIGHT_MIN=-100.0, HEIGHT_MAX=1500.0)
    params.update(REPORT_JSON=str(tmp_path / "r.json"), REPORT_HTML=str(tmp_path / "r.html"))
    res = run_limited(env, "rpcortho:pushbroomrpc", params, 600)
    text = res.stdout + res.stderr
    assert res.returncode == 1, f"exit {res.returncode}\n{text[-3000:]}"
    assert folder_state(str(out_dir)) == before  # no partial RPB, an existing one byte-identical
    assert "Writing the RPB failed" in text and "disk may be full" in text, text[-3000:]


@pytest.fixture(scope="module")
def project_scene(write_scene_project, tmp_path_factory):
    return write_scene_project(str(tmp_path_factory.mktemp("qpf_scene")), pixel_size_um=250.0)


@pytest.mark.parametrize(
    "fmt, index, name, fsize",
    [
        ("VRT", 0, "scan.vrt", 1500),
        ("RPB", 1, None, 600),
        ("_RPC.TXT", 2, None, 600),
        ("GeoTIFF", 3, "scan.tif", 40_000),
    ],
)
def test_generate_rpc_to_a_full_disk(env, project_scene, tmp_path, fmt, index, name, fsize):
    _scene, paths = project_scene
    scan_dir = os.path.dirname(paths["scan"])
    out = str(tmp_path / (name or "unused.vrt"))
    before = {"scan": folder_state(scan_dir), "out": folder_state(str(tmp_path))}
    params = {"PROJECT": paths["project"], "FORMAT": index, "OUTPUT": out}
    params.update(REPORT_HTML=str(tmp_path / "r.html"), REPORT_JSON=str(tmp_path / "r.json"))
    res = run_limited(env, "rpcortho:generaterpcvrt", params, fsize)
    text = res.stdout + res.stderr
    assert res.returncode == 1, f"exit {res.returncode}\n{text[-3000:]}"
    after = {"scan": folder_state(scan_dir), "out": folder_state(str(tmp_path))}
    assert after == before  # no partial output, no temporary file, the scan and project untouched
    assert f"Writing the {fmt} failed" in text and "disk may be full" in text, text[-3000:]
