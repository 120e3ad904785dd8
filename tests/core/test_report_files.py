"""core.report writes its files atomically with ordinary permissions (not mkstemp's 0600)."""

from __future__ import annotations

import json
import os

from core import report as rp


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_report_files_get_the_umask_permissions_and_keep_a_replaced_files(tmp_path):
    report = rp.new_report("scan.tif", 100, 80)
    paths = [str(tmp_path / n) for n in ("r.json", "r.html", "r.svg")]
    rp.write_report(report, *paths)
    for p in paths:
        assert os.stat(p).st_mode & 0o777 == 0o666 & ~_umask(), p
    with open(paths[0], encoding="utf-8") as f:
        assert json.load(f)["outputs"]["html_report"] == paths[1]
    os.chmod(paths[1], 0o640)
    rp.write_report(report, None, paths[1])
    assert os.stat(paths[1]).st_mode & 0o777 == 0o640
    assert sorted(os.listdir(tmp_path)) == ["r.html", "r.json", "r.svg"]  # no temporary files left
