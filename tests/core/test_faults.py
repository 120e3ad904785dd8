"""Fault tests of every writer: a full disk and kill -9 at random moments.

Each algorithm's real write path runs in a child process (tests/core/fault_child.py, plain
Python calling the same core functions the Processing algorithms call):

* disk full — the child runs under RLIMIT_FSIZE (SIGXFSZ ignored, so write() fails with
  EFBIG as on a full disk), with GDAL's Python exceptions off (as under QGIS) and on: it must
  exit with one of the project's errors naming the failed write (never a crash or a
  traceback), leave no file at the final path (no temporary file either) and an existing
  output byte-identical;
* kill -9 — the child rewrites the outputs in a loop and is SIGKILLed at a random (seeded)
  moment; after each kill the inputs are byte-identical, every existing output is either
  untouched or completely replaced and valid (GDAL opens it, its RPCs are there), and the
  next run succeeds and removes the killed run's temporary files.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import pickle
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np
import pytest
from osgeo import gdal

import core.ortho as ortho
from core.errors import InputError, RpcError
from core.files.gdal_errors import check_tiff_blocks
from core.rpc import io as rpc_io
from core.rpc.model import RpcModel
from tests.core.fault_child import make_job
from tests.core.test_ortho import make_scene
from tests.core.test_rpc_model import random_rpc

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
KILL_RUNS = 20
CHILD_CWD = tempfile.mkdtemp(prefix="rpcortho_fault_cwd_")
EXCEPTIONS = pytest.mark.parametrize(
    "exceptions", [False, True], ids=["gdal-exceptions-off", "gdal-exceptions-on"]
)


def sha(path: str) -> str:
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def snapshot(folder: str) -> dict:
    """name → sha256 of every file (and folder, as "dir") in ``folder``."""
    out = {}
    for name in sorted(os.listdir(folder)):
        p = os.path.join(folder, name)
        out[name] = "dir" if os.path.isdir(p) else sha(p)
    return out


def hidden(folder: str) -> list[str]:
    return sorted(n for n in os.listdir(folder) if n.startswith("."))


def child(
    args: dict, kill_after_s: float | None = None, timeout: float = 120
) -> tuple[int, dict | None, str]:
    """Run fault_child; with ``kill_after_s`` SIGKILL it that long after it printed READY.
    Returns (exit code, its JSON result or None, its stderr)."""
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
    env["PYTHONPATH"] = os.pathsep.join([ROOT] + [p for p in [os.environ.get("PYTHONPATH")] if p])
    proc = subprocess.Popen(
        [sys.executable, "-m", "tests.core.fault_child", json.dumps(args)],
        cwd=CHILD_CWD,  # an empty folder: nothing may be written into the current directory
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    if kill_after_s is not None:
        line = proc.stdout.readline()
        assert line.strip() == "READY", line + proc.stderr.read()
        time.sleep(kill_after_s)
        proc.send_signal(signal.SIGKILL)
    out, err = proc.communicate(timeout=timeout)
    result = None
    for line in out.splitlines():
        if line.startswith("{"):
            result = json.loads(line)
    return proc.returncode, result, err


def assert_clean_error(rc: int, result: dict | None, err: str, expect: str) -> None:
    """Exit code 3 (a project error) with ``expect`` in the message; never a crash (exit -11)
    or a traceback (exit 1)."""
    assert rc == 3, f"exit {rc}, {result}, stderr:\n{err[-3000:]}"
    assert result["error"] == "RpcError", result
    assert expect in result["message"], result["message"]
    assert "File too large" in result["message"] or "disk may be full" in result["message"], result


# --- Orthorectify ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def oscene(tmp_path_factory):
    """A 700 × 660 px frame scan with RPCs and a DEM, the plans (per pixel, DEM-grid and -et;
    GeoTIFF with overviews and COG) pickled for the child, and one valid orthophoto to serve as the output
    that exists already."""
    base = tmp_path_factory.mktemp("faults_ortho")
    scene = make_scene(str(base / "in"))
    out_dir = base / "out"
    out_dir.mkdir()
    final = str(out_dir / "ortho.tif")
    pixel = ortho.plan_orthorectify(scene["src"], scene["dem"], final, "EPSG:23700")
    assert pixel.method == "per-pixel"  # the default (nearest neighbour)
    grid = ortho.plan_orthorectify(scene["src"], scene["dem"], final, "EPSG:23700", resampling="bilinear")
    assert grid.method == "dem-grid"
    approx = ortho.plan_orthorectify(
        scene["src"], scene["dem"], final, "EPSG:23700", error_threshold_px=0.05, verify=False
    )
    assert approx.method != "dem-grid"
    plans = {
        "pixel": pixel,
        "grid": grid,
        "grid-cog": dataclasses.replace(grid, cog=True),
        "approx": approx,
    }
    files = {}
    for k, plan in plans.items():
        files[k] = str(base / f"{k}.plan")
        with open(files[k], "wb") as f:
            pickle.dump(plan, f)
    previous = str(base / "previous.tif")
    ortho.run_orthorectify(dataclasses.replace(grid, output_path=previous))
    return {"scene": scene, "plans": plans, "plan_files": files, "final": final, "previous": previous}


def valid_ortho(path: str, plan) -> None:
    check_tiff_blocks(path, plan.size)
    ds = gdal.Open(path)
    assert ds.GetGeoTransform() == pytest.approx(plan.geotransform)
    assert ds.GetRasterBand(1).GetOverviewCount() >= 1
    ds = None


@EXCEPTIONS
@pytest.mark.parametrize(
    "kind, fsize, existing",
    [
        ("pixel", 30_000, False),  # fails in the warp
        ("pixel", 190_000, True),  # the warp fits, the overviews do not
        ("grid", 30_000, False),  # fails in the warp
        ("grid", 190_000, True),  # the warp fits, the overviews do not (old code: a segfault)
        ("grid-cog", 30_000, True),
        ("grid-cog", 190_000, False),  # fails in the COG copy
        ("approx", 30_000, True),
        ("approx", 190_000, False),
    ],
)
def test_orthorectify_to_a_full_disk(oscene, exceptions, kind, fsize, existing):
    final = oscene["final"]
    out_dir = os.path.dirname(final)
    for n in os.listdir(out_dir):
        os.unlink(os.path.join(out_dir, n))
    if existing:
        shutil.copyfile(oscene["previous"], final)
    inputs = snapshot(oscene["scene"]["folder"])
    before = snapshot(out_dir)
    rc, result, err = child(
        {"job": "ortho", "plan": oscene["plan_files"][kind], "exceptions": exceptions, "fsize": fsize}
    )
    assert rc == 3, f"exit {rc} (139/-11: a segfault), {result}, stderr:\n{err[-3000:]}"
    assert snapshot(out_dir) == before  # the existing output byte-identical, or still nothing; no temp
    assert snapshot(oscene["scene"]["folder"]) == inputs
    assert_clean_error(rc, result, err, "Writing the orthophoto")
    assert final in result["message"]


@EXCEPTIONS
@pytest.mark.parametrize("kind", ["pixel", "grid", "approx"])
def test_orthorectify_a_vrt_whose_scan_is_missing(oscene, tmp_path, exceptions, kind):
    """A VRT whose source scan was moved: a clear error before any writing (the DEM-grid warp
    gave exit 0 and an all-nodata orthophoto)."""
    scan = str(tmp_path / "scan.tif")
    shutil.copyfile(oscene["scene"]["src"], scan)
    vrt = rpc_io.write_vrt(scan, RpcModel.from_gdal_metadata(gdal.Open(scan).GetMetadata("RPC")))
    out = str(tmp_path / "ortho.tif")
    plan = dataclasses.replace(oscene["plans"][kind], source_path=vrt, output_path=out)
    os.rename(scan, str(tmp_path / "moved.tif"))
    was = gdal.GetUseExceptions()
    gdal.UseExceptions() if exceptions else gdal.DontUseExceptions()
    try:
        with pytest.raises(InputError, match="scan.tif' that 'scan.vrt' refers to is missing"):
            ortho.run_orthorectify(plan)
    finally:
        gdal.UseExceptions() if was else gdal.DontUseExceptions()
    assert sorted(os.listdir(tmp_path)) == ["moved.tif", "scan.vrt"]


def test_gdal_work_files_go_to_the_temp_folder_not_the_current_directory(oscene, tmp_path):
    """The DEM-grid warp's geolocation backmap is built by GDALFillNodata with GTiff work files
    in CPL_TMPDIR, else in the current directory — the user's folder under QGIS, where a killed
    run left ``_<pid>_<n>fill_*_work.tif``.  With a current directory where nothing can be
    created (it was deleted), the warp must still work."""
    plan = dataclasses.replace(oscene["plans"]["grid"], output_path=str(tmp_path / "o.tif"))
    gone = tmp_path / "gone"
    gone.mkdir()
    here = os.getcwd()
    os.chdir(gone)
    try:
        os.rmdir(gone)
        ortho.run_orthorectify(plan)
    finally:
        os.chdir(here)
    valid_ortho(plan.output_path, plan)


def test_an_empty_result_is_an_error(oscene, tmp_path):
    """An extent that misses the image gives an all-nodata warp: an error, nothing written."""
    plan = dataclasses.replace(oscene["plans"]["approx"], output_path=str(tmp_path / "o.tif"), deviation=None)
    x0, y0, x1, y1 = plan.bounds
    plan.bounds = (x1 + 5000, y1 + 5000, x1 + 5000 + (x1 - x0), y1 + 5000 + (y1 - y0))
    with pytest.raises(RpcError, match="every pixel of the result is nodata"):
        ortho.run_orthorectify(plan)
    assert os.listdir(tmp_path) == []


@pytest.mark.slow
def test_orthorectify_killed_at_random_moments(oscene):
    rng = np.random.default_rng(20261215)
    plan = oscene["plans"]["grid"]
    final = oscene["final"]
    out_dir = os.path.dirname(final)
    for n in os.listdir(out_dir):
        os.unlink(os.path.join(out_dir, n))
    shutil.copyfile(oscene["previous"], final)
    inputs = snapshot(oscene["scene"]["folder"])
    args = {"job": "ortho", "plan": oscene["plan_files"]["grid"], "exceptions": False, "repeat": 2}
    rc, result, err = child(args)
    assert rc == 0, err
    window_s = result["seconds"]  # the kills fall anywhere in two complete runs
    stale_seen = 0
    for k in range(KILL_RUNS):
        previous = sha(final)
        rc, _, err = child(args, kill_after_s=float(rng.uniform(0.0, window_s)))
        assert rc in (-signal.SIGKILL, 0), err
        assert snapshot(oscene["scene"]["folder"]) == inputs, f"kill {k}: an input changed"
        if sha(final) != previous:  # replaced: completely
            valid_ortho(final, plan)
        assert sorted(n for n in os.listdir(out_dir) if not n.startswith(".")) == ["ortho.tif"]
        stale_seen += bool(hidden(out_dir))
        # the next run succeeds and removes the killed run's temporary files
        ortho.run_orthorectify(plan)
        valid_ortho(final, plan)
        assert hidden(out_dir) == [], f"kill {k}: temporary files left: {hidden(out_dir)}"
        # GDAL's work files (the DEM grid's backmap) never go to the current directory
        assert os.listdir(CHILD_CWD) == [], (
            f"kill {k}: left in the current directory: {os.listdir(CHILD_CWD)}"
        )
    # how many kills landed while a temporary file existed (a figure, not a pass criterion)
    print(f"orthorectify: {KILL_RUNS} kills in {window_s:.2f} s windows, {stale_seen} left temporary files")


# --- Generate RPC VRT (4 formats + reports), push-broom RPB, Solve orientation reports -----------


def rpc_json(path: str, rpc: RpcModel) -> str:
    with open(path, "w", encoding="utf-8") as f:
        json.dump(rpc.to_gdal_metadata(), f)
    return path


def sidecar_rpc(path: str, tmp: str) -> RpcModel:
    """The RPCs GDAL reads from an .RPB / _RPC.TXT file (beside a 1 × 1 stand-in raster)."""
    d = os.path.join(tmp, "reader")
    shutil.rmtree(d, ignore_errors=True)
    os.mkdir(d)
    gdal.GetDriverByName("GTiff").Create(
        os.path.join(d, "x.tif"), 1, 1, 1, gdal.GDT_Byte, ["PROFILE=BASELINE"]
    )
    shutil.copyfile(path, os.path.join(d, "x.RPB" if path.upper().endswith(".RPB") else "x_RPC.TXT"))
    return rpc_io.read_rpc(os.path.join(d, "x.tif"))


def same(a: RpcModel, b: RpcModel) -> bool:
    return all(
        np.allclose(getattr(a, k), getattr(b, k), rtol=1e-12) for k in ("line_num", "samp_num", "samp_off")
    )


@pytest.fixture
def rscene(tmp_path):
    """A 300 × 300 px scan of noise (its GeoTIFF copy does not compress), the RPCs A of the outputs
    that exist already and the RPCs B the child writes."""
    inp = tmp_path / "in"
    inp.mkdir()
    scan = str(inp / "photo.tif")
    ds = gdal.GetDriverByName("GTiff").Create(scan, 300, 300, 1, gdal.GDT_Byte)
    ds.GetRasterBand(1).WriteArray(np.random.default_rng(1).integers(1, 255, (300, 300)).astype(np.uint8))
    ds = None
    a, b = random_rpc(3), random_rpc(4)
    files = {"a": rpc_json(str(tmp_path / "a.json"), a), "b": rpc_json(str(tmp_path / "b.json"), b)}
    outs = {
        "vrt": str(inp / "photo.vrt"),
        "geotiff": str(inp / "photo_rpc.tif"),
        "rpb": str(inp / "photo.RPB"),
        "rpc_txt": str(inp / "photo_RPC.TXT"),
        "json": str(inp / "photo_report.json"),
        "html": str(inp / "photo_report.html"),
    }
    return {
        "tmp": str(tmp_path),
        "folder": str(inp),
        "scan": scan,
        "a": a,
        "b": b,
        "files": files,
        "outs": outs,
        "inputs": [scan, files["a"], files["b"]],
    }


def write_existing_rpc_outputs(r) -> None:
    """Outputs of an earlier run (RPCs A), by the parent."""
    scan, a, outs = r["scan"], r["a"], r["outs"]
    rpc_io.write_vrt(scan, a, out_path=outs["vrt"], overwrite=True)
    rpc_io.write_geotiff(scan, a, out_path=outs["geotiff"], overwrite=True)
    rpc_io.write_rpb(scan, a, overwrite=True)
    rpc_io.write_rpc_txt(scan, a, overwrite=True)
    for k in ("json", "html"):
        with open(outs[k], "w", encoding="utf-8") as f:
            f.write(f"earlier {k} report")


def check_rpc_outputs(r, before: dict) -> None:
    """Every output untouched (as in ``before``) or completely replaced: GDAL reads RPCs B."""
    outs, b, folder = r["outs"], r["b"], r["folder"]
    now = snapshot(folder)
    for k, path in outs.items():
        name = os.path.basename(path)
        if now.get(name) == before.get(name):
            continue
        assert name in now, f"{name} disappeared"
        if k in ("vrt", "geotiff"):
            if k == "geotiff":
                check_tiff_blocks(path, (300, 300))
            assert same(rpc_io.read_rpc(path), b), name
            assert (
                gdal.Open(path).GetRasterBand(1).Checksum()
                == gdal.Open(r["scan"]).GetRasterBand(1).Checksum()
            )
        elif k in ("rpb", "rpc_txt"):
            assert same(sidecar_rpc(path, r["tmp"]), b), name
        else:
            with open(path, encoding="utf-8") as f:
                text = f.read()
            if k == "json":
                json.loads(text)
            else:
                assert text.rstrip().endswith("</html>")


@EXCEPTIONS
@pytest.mark.parametrize("fmt, fsize", [("vrt", 1500), ("geotiff", 40_000), ("rpb", 600), ("rpc_txt", 600)])
@pytest.mark.parametrize("existing", [False, True], ids=["new", "existing"])
def test_generate_rpc_to_a_full_disk(rscene, exceptions, fmt, fsize, existing):
    r = rscene
    if existing:
        write_existing_rpc_outputs(r)
    before = snapshot(r["folder"])
    outs = {k: os.path.join(r["tmp"], "elsewhere", os.path.basename(v)) for k, v in r["outs"].items()}
    os.makedirs(os.path.join(r["tmp"], "elsewhere"))
    outs[fmt] = r["outs"][fmt]  # only this format is written into the scan's folder
    args = {
        "job": "rpc",
        "rpc": r["files"]["b"],
        "scan": r["scan"],
        "outputs": outs,
        "exceptions": exceptions,
    }
    args["fsize"] = fsize
    args["only"] = fmt
    rc, result, err = child(args)
    what = {"vrt": "VRT", "geotiff": "GeoTIFF", "rpb": "RPB", "rpc_txt": "_RPC.TXT"}[fmt]
    assert rc == 3, f"exit {rc}, {result}, stderr:\n{err[-3000:]}"
    assert snapshot(r["folder"]) == before  # the scan, any existing output byte-identical; no temp
    assert_clean_error(rc, result, err, f"Writing the {what} failed")


@pytest.mark.parametrize("existing", [False, True], ids=["new", "existing"])
@EXCEPTIONS
def test_pushbroom_rpb_to_a_full_disk(rscene, exceptions, existing):
    r = rscene
    target = os.path.join(r["folder"], "scene.RPB")
    if existing:
        rpc_io.write_rpb_file(r["a"], target)
    before = snapshot(r["folder"])
    outs = {"rpb": target, "json": os.path.join(r["tmp"], "p.json"), "html": os.path.join(r["tmp"], "p.html")}
    args = {
        "job": "pushbroom",
        "rpc": r["files"]["b"],
        "outputs": outs,
        "exceptions": exceptions,
        "fsize": 600,
    }
    rc, result, err = child(args)
    assert rc == 3, f"exit {rc}, {result}, stderr:\n{err[-3000:]}"
    assert snapshot(r["folder"]) == before
    assert_clean_error(rc, result, err, "Writing the RPB failed")


def test_pushbroom_rpb_is_read_back_by_gdal(rscene):
    path = rpc_io.write_rpb_file(rscene["b"], os.path.join(rscene["folder"], "later.RPB"))
    assert same(sidecar_rpc(path, rscene["tmp"]), rscene["b"])
    with pytest.raises(rpc_io.RpcError, match="already exists"):
        rpc_io.write_rpb_file(rscene["a"], path)
    assert same(sidecar_rpc(path, rscene["tmp"]), rscene["b"])


def kill_loop(r, args: dict, check, label: str) -> None:
    """KILL_RUNS kills of the child at random moments of ``args["repeat"]`` rewrites; after
    each: inputs intact, ``check(before)``, then a complete run that removes the stale files."""
    rng = np.random.default_rng(sum(map(ord, label)))
    rc, result, err = child(args)
    assert rc == 0, err
    window_s = result["seconds"]  # the kills fall anywhere in the loop of rewrites
    next_run = make_job(args)  # the next run, in this process
    inputs = {p: sha(p) for p in r["inputs"]}
    stale_seen = 0
    for k in range(KILL_RUNS):
        before = snapshot(r["folder"])
        rc, _, err = child(args, kill_after_s=float(rng.uniform(0.0, window_s)))
        assert rc in (-signal.SIGKILL, 0), err
        assert {p: sha(p) for p in r["inputs"]} == inputs, f"kill {k}: an input changed"
        check(before)
        stale_seen += bool(hidden(r["folder"]))
        next_run()
        assert hidden(r["folder"]) == [], f"kill {k}: temporary files left: {hidden(r['folder'])}"
    # how many kills landed while a temporary file existed (a figure, not a pass criterion)
    print(f"{label}: {KILL_RUNS} kills in {window_s:.2f} s windows, {stale_seen} left temporary files")


@pytest.mark.slow
def test_generate_rpc_killed_at_random_moments(rscene):
    r = rscene
    write_existing_rpc_outputs(r)
    args = {"job": "rpc", "rpc": r["files"]["b"], "scan": r["scan"], "outputs": r["outs"], "repeat": 10}
    kill_loop(r, args, lambda before: check_rpc_outputs(r, before), "generaterpcvrt")


@pytest.mark.slow
def test_pushbroom_rpc_killed_at_random_moments(rscene):
    r = rscene
    outs = {
        k: os.path.join(r["folder"], f"scene{ext}")
        for k, ext in (("rpb", ".RPB"), ("json", ".json"), ("html", ".html"))
    }
    rpc_io.write_rpb_file(r["a"], outs["rpb"])
    args = {"job": "pushbroom", "rpc": r["files"]["b"], "outputs": outs, "repeat": 15}

    def check(before):
        now = snapshot(r["folder"])
        name = os.path.basename(outs["rpb"])
        if now.get(name) != before.get(name):
            assert same(sidecar_rpc(outs["rpb"], r["tmp"]), r["b"])
        for k in ("json", "html"):
            if os.path.basename(outs[k]) in now:
                with open(outs[k], encoding="utf-8") as f:
                    text = f.read()
                json.loads(text) if k == "json" else text.endswith("</html>")

    kill_loop(r, args, check, "pushbroomrpc")


@pytest.mark.slow
def test_solve_orientation_reports_killed_at_random_moments(tmp_path):
    from tests.synthetic import frame_scene as sc

    scene = sc.build_scene(pixel_size_um=500.0)
    folder = str(tmp_path / "in")
    paths = sc.write_scene(scene, folder, truth_ortho=False)
    sc.write_project(scene, paths)
    outs = {k: os.path.join(folder, f"orientation.{k}") for k in ("json", "html", "svg")}
    r = {"folder": folder, "inputs": [p for p in paths.values() if os.path.isfile(p)]}
    args = {"job": "solve", "project": paths["project"], "outputs": outs, "repeat": 15}

    def check(before):
        now = snapshot(folder)
        for k, path in outs.items():
            if os.path.basename(path) in now and now[os.path.basename(path)] != before.get(
                os.path.basename(path)
            ):
                with open(path, encoding="utf-8") as f:
                    text = f.read()
                if k == "json":
                    assert json.loads(text)["outputs"]
                else:
                    assert text.rstrip().endswith("</html>" if k == "html" else "</svg>")

    kill_loop(r, args, check, "solveorientation")


def test_stale_temporary_files_of_dead_processes_only_are_removed(tmp_path):
    from core.files.tempfiles import remove_stale, temp_path

    final = str(tmp_path / "photo.vrt")
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True
    )
    dead_pid = int(dead.stdout)  # that process has exited
    names = {
        f".photo.vrt.{dead_pid}-0a1b2c3d.vrt": "stale",  # rpc_io's VRT temp
        f".photo.vrt.{dead_pid}-abc_12xy.tmp": "stale",  # write_atomically's
        f".photo.vrt.{os.getppid()}-0a1b2c3d.vrt": "live",  # a live process (pytest's parent)
        ".photo.vrt.notapid-0a1b2c3d.vrt": "other",
        f".other.vrt.{dead_pid}-0a1b2c3d.vrt": "other",  # another output's
        "photo.vrt": "other",
    }
    for n in names:
        (tmp_path / n).write_text("x")
    os.mkdir(tmp_path / f".photo.vrt.{dead_pid}-00ff00ff.d")  # rpc_io's sidecar folder
    (tmp_path / f".photo.vrt.{dead_pid}-00ff00ff.d" / "rpc.tif").write_text("x")
    assert temp_path(final, ".vrt").startswith(str(tmp_path / f".photo.vrt.{os.getpid()}-"))
    removed = sorted(os.path.basename(p) for p in remove_stale(final))
    stale = sorted([n for n, k in names.items() if k == "stale"] + [f".photo.vrt.{dead_pid}-00ff00ff.d"])
    assert removed == stale
    assert sorted(os.listdir(tmp_path)) == sorted(n for n, k in names.items() if k != "stale")


# --- a real full disk: a small tmpfs (root only; CI runs as root) --------------------------------


@pytest.fixture
def full_tmpfs(tmp_path):
    """A 512 KiB tmpfs (skipped unless it can be mounted: root) for inputs and existing outputs;
    ``fill()`` then takes every free byte, so the next write fails with ENOSPC."""
    mnt = tmp_path / "tmpfs"
    mnt.mkdir()
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a tmpfs needs root")
    res = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=512k", "tmpfs", str(mnt)], capture_output=True)
    if res.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs: {res.stderr.decode(errors='replace').strip()}")

    def fill():
        with open(mnt / "filler", "wb", buffering=0) as f:
            try:
                while True:
                    f.write(b"\0" * 4096)
            except OSError:
                pass
            try:  # the last partial page
                while True:
                    f.write(b"\0")
            except OSError:
                pass

    try:
        yield str(mnt), fill
    finally:
        subprocess.run(["umount", str(mnt)], capture_output=True)


@EXCEPTIONS
def test_every_writer_on_a_full_tmpfs(full_tmpfs, oscene, exceptions):
    """ENOSPC ("No space left on device") in this process: each writer raises the project's
    error, nothing new appears on the disk and every existing output stays byte-identical."""
    from core.project.document import write_atomically

    mnt, fill = full_tmpfs
    scan = os.path.join(mnt, "photo.tif")
    ds = gdal.GetDriverByName("GTiff").Create(scan, 200, 200, 1, gdal.GDT_Byte)
    ds.GetRasterBand(1).WriteArray(np.random.default_rng(2).integers(1, 255, (200, 200)).astype(np.uint8))
    ds = None
    a, b = random_rpc(3), random_rpc(4)
    existing = {
        "vrt": rpc_io.write_vrt(scan, a),
        "rpb": rpc_io.write_rpb(scan, a),
        "rpc_txt": rpc_io.write_rpc_txt(scan, a),
        "rpb_file": rpc_io.write_rpb_file(a, os.path.join(mnt, "later.RPB")),
    }
    ortho_out = os.path.join(mnt, "ortho.tif")
    with open(ortho_out, "wb") as f:
        f.write(b"the earlier orthophoto")
    fill()
    before = snapshot(mnt)
    writers = {
        "VRT": lambda: rpc_io.write_vrt(scan, b, overwrite=True),
        "GeoTIFF": lambda: rpc_io.write_geotiff(scan, b),
        "RPB": lambda: rpc_io.write_rpb(scan, b, overwrite=True),
        "_RPC.TXT": lambda: rpc_io.write_rpc_txt(scan, b, overwrite=True),
        "RPB file": lambda: rpc_io.write_rpb_file(b, existing["rpb_file"], overwrite=True),
        "orthophoto": lambda: ortho.run_orthorectify(
            dataclasses.replace(oscene["plans"]["grid"], output_path=ortho_out)
        ),
    }
    was = gdal.GetUseExceptions()
    gdal.UseExceptions() if exceptions else gdal.DontUseExceptions()
    try:
        for what, write in writers.items():
            with pytest.raises(rpc_io.RpcError, match="Writing the") as info:
                write()
            assert "No space left on device" in str(info.value) or "disk may be full" in str(info.value), what
            assert snapshot(mnt) == before, what
        with pytest.raises(OSError, match="No space left"):  # the reports' writer (the providers' message)
            write_atomically(os.path.join(mnt, "report.json"), b"{}" * 10000)
        assert snapshot(mnt) == before
    finally:
        gdal.UseExceptions() if was else gdal.DontUseExceptions()
