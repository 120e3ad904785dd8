"""The child process of tests/core/test_faults.py: runs one algorithm's real write path (the core
functions the Processing algorithms call) in a process of its own, so the test can fill the
disk under it (RLIMIT_FSIZE) or SIGKILL it.

``python -m tests.core.fault_child '<json>'`` with keys:

* ``job``: ``ortho`` (run_orthorectify of a pickled plan), ``rpc`` (Generate RPC VRT's writers:
  VRT, GeoTIFF with RPC tags, .RPB, _RPC.TXT, then its JSON/HTML reports), ``pushbroom`` (the
  push-broom algorithm's stand-alone .RPB and its JSON/HTML reports), ``solve`` (Solve
  orientation: the solution's JSON/HTML/SVG reports, solved once before the loop);
* ``exceptions``: the caller's ``gdal.UseExceptions()`` state (QGIS: off);
* ``fsize``: a file-size limit in bytes (RLIMIT_FSIZE, SIGXFSZ ignored so that write() fails
  with EFBIG instead of killing the process), applied once everything is loaded;
* ``only``: (job ``rpc``) write only this format;
* ``repeat``: how many times the write path runs (the kill tests kill it at a random moment).

Prints ``READY`` when the write path starts, then one JSON line: ``{"ok": true, "seconds":
<the write loop's duration>}`` or
``{"error": "<class>", "message": ...}``; exit code 0, 3 for one of the project's errors,
1 for any other exception (a traceback).
"""

from __future__ import annotations

import json
import os
import pickle
import resource
import signal
import sys
import time


def _limit(fsize: int | None) -> None:
    if fsize:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (int(fsize), resource.RLIM_INFINITY))


def _load_rpc(path: str):
    from core.rpc.model import RpcModel

    with open(path, encoding="utf-8") as f:
        return RpcModel.from_gdal_metadata(json.load(f))


def make_job(args: dict):
    """The write path of ``args["job"]`` as a function of no arguments (everything it needs
    loaded first)."""
    job = args["job"]
    if job == "ortho":
        import core.ortho as ortho

        with open(args["plan"], "rb") as f:
            plan = pickle.load(f)

        def run():
            ortho.run_orthorectify(plan)

    elif job == "rpc":
        from core.project.document import write_atomically
        from core.rpc import io as rpc_io

        rpc = _load_rpc(args["rpc"])
        scan = args["scan"]
        outs = args["outputs"]
        writers = {
            "vrt": lambda: rpc_io.write_vrt(scan, rpc, out_path=outs["vrt"], overwrite=True),
            "geotiff": lambda: rpc_io.write_geotiff(scan, rpc, out_path=outs["geotiff"], overwrite=True),
            "rpb": lambda: rpc_io.write_rpb(scan, rpc, overwrite=True),
            "rpc_txt": lambda: rpc_io.write_rpc_txt(scan, rpc, overwrite=True),
        }
        only = args.get("only")

        def run():
            for fmt, write in writers.items():
                if only in (None, fmt):
                    write()
            if only is None:  # the reports, with core.report's writer
                text = json.dumps({"rpc": rpc.to_gdal_metadata()}, indent=1)
                write_atomically(outs["json"], text.encode("utf-8"))
                write_atomically(outs["html"], ("<html>" + text + "</html>").encode("utf-8"))

    elif job == "pushbroom":
        from core.project.document import write_atomically
        from core.rpc import io as rpc_io

        rpc = _load_rpc(args["rpc"])
        outs = args["outputs"]

        def run():
            rpc_io.write_rpb_file(rpc, outs["rpb"], overwrite=True)
            text = json.dumps({"forward_rpc": rpc.to_gdal_metadata()}, indent=1)
            write_atomically(outs["json"], text.encode("utf-8"))
            write_atomically(outs["html"], ("<html>" + text + "</html>").encode("utf-8"))

    elif job == "solve":
        from core import report as rp
        from core.project import document as pj
        from core.project.orientation import orientation_report, solve_project

        project = pj.load(args["project"])
        report = rp.report_from_orientation(orientation_report(solve_project(project)), project)
        outs = args["outputs"]

        def run():
            rp.write_report(dict(report), outs["json"], outs["html"], outs["svg"])

    else:
        raise SystemExit(f"unknown job {job!r}")
    return run


def main(argv: list[str]) -> int:
    args = json.loads(argv[1])
    from osgeo import gdal

    gdal.UseExceptions() if args.get("exceptions") else gdal.DontUseExceptions()
    from core import OrientationError

    try:
        run = make_job(args)
        _limit(args.get("fsize"))
        print("READY", flush=True)
        t0 = time.perf_counter()
        for _ in range(int(args.get("repeat", 1))):
            run()
    except OrientationError as exc:
        print(json.dumps({"error": type(exc).__name__, "message": str(exc)}), flush=True)
        return 3
    print(json.dumps({"ok": True, "seconds": time.perf_counter() - t0}), flush=True)
    return 0


if __name__ == "__main__":
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    sys.exit(main(sys.argv))
