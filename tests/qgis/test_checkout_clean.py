"""The tests write nothing into the checkout: the QGIS profile pytest-qgis sets up lives in a
temporary folder (tests/outside_checkout.py), and a child test session that starts QGIS, loads
the plugin and runs both dock actions leaves `git status --porcelain --ignored` as it was."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from tests.outside_checkout import ROOT, checkout_status, new_in_checkout


def _inside(path: str, folder: str) -> bool:
    path, folder = os.path.realpath(path), os.path.realpath(folder)
    return os.path.commonpath([path, folder]) == folder


def test_qgis_profile_is_outside_the_checkout(qgis_app):
    from qgis.core import QgsApplication, QgsSettings

    paths = {
        "QGIS_CUSTOM_CONFIG_PATH": os.environ.get("QGIS_CUSTOM_CONFIG_PATH", ""),
        "qgisSettingsDirPath": QgsApplication.qgisSettingsDirPath(),
        "QgsSettings file": QgsSettings().fileName(),
        "qgisAuthDatabaseFilePath": QgsApplication.qgisAuthDatabaseFilePath(),
    }
    for name, path in paths.items():
        assert path, name
        assert not _inside(path, ROOT), f"{name} = {path} is inside the checkout"
    assert not os.path.exists(os.path.join(ROOT, ".qgis-settings"))


def test_hypothesis_storage_is_outside_the_checkout():
    """Hypothesis writes its database and constants cache to ./.hypothesis (the checkout under
    `make test`) unless HYPOTHESIS_STORAGE_DIRECTORY says otherwise."""
    from hypothesis.configuration import storage_directory

    home = storage_directory().home_directory
    assert not _inside(str(home), ROOT), home


def test_a_qgis_test_session_leaves_the_checkout_clean():
    before = checkout_status()
    if before is None:
        pytest.skip("not a git checkout (or no git)")
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            "-q",
            "tests/qgis/test_plugin_load.py",
            "tests/qgis/test_docks_actions.py",
        ],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    assert new_in_checkout(before, checkout_status() or set()) == []
