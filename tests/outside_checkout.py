"""pytest plugin (loaded with `-p tests.outside_checkout`, see pyproject.toml): the tests write
nothing into the checkout.

1. The QGIS profile of the test session and Hypothesis's storage (else ./.hypothesis) live in
a temporary folder of the session.

pytest-qgis points QGIS_CUSTOM_CONFIG_PATH and QSettings at `<rootdir>/.qgis-settings` before
any conftest is read, and QGIS then writes its profile there (QGIS3.ini, qgis-auth.db, qgis.db,
bookmarks.xml, symbology-style.db). This plugin runs first (a hookwrapper around
`pytest_load_initial_conftests`) and gives pytest-qgis's settings loader a folder under the
system's temporary directory instead; the folder is removed at the end of the session.

2. A guard: `git status --porcelain --ignored` at the start and at the end of the session; a
path that appeared inside the checkout, other than the build folders `make` documents
(.venv, .deps-apt, .runtime) and Python's __pycache__, fails the session with its name.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
import warnings
from pathlib import Path

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ALLOWED_NEW = (".venv", ".venv/", ".deps-apt", ".runtime/")
_SESSION_TMP = tempfile.mkdtemp(prefix="rpc_ortho_tests_")
_SETTINGS_DIR: str | None = None
_STATUS_AT_START: set[str] | None = None
# Hypothesis keeps its example database and constants cache in ./.hypothesis (the checkout)
# unless told otherwise; set before any test imports hypothesis (this module is loaded first).
os.environ.setdefault("HYPOTHESIS_STORAGE_DIRECTORY", os.path.join(_SESSION_TMP, "hypothesis"))


class _RootElsewhere:
    """The pytest config as pytest-qgis's settings loader sees it: `rootpath` is the temporary folder."""

    def __init__(self, config, root: Path) -> None:
        self._config = config
        self.rootpath = root

    def __getattr__(self, name):
        return getattr(self._config, name)


def _redirect_pytest_qgis_settings() -> None:
    global _SETTINGS_DIR
    try:
        import pytest_qgis.plugin as pq
    except ImportError:  # pytest-qgis not installed: nothing writes a profile
        return
    load = getattr(pq, "_load_qgis_settings", None)
    if load is None or getattr(load, "_rpc_ortho_redirected", False):
        if load is None:
            warnings.warn(
                "pytest-qgis has no _load_qgis_settings: the QGIS profile may land in the checkout "
                "(tests/qgis/test_checkout_clean.py checks it)",
                stacklevel=1,
            )
        return
    _SETTINGS_DIR = os.path.join(_SESSION_TMP, "qgis-settings")

    def load_elsewhere(config) -> None:
        load(_RootElsewhere(config, Path(_SETTINGS_DIR)))

    load_elsewhere._rpc_ortho_redirected = True
    pq._load_qgis_settings = load_elsewhere


@pytest.hookimpl(hookwrapper=True)
def pytest_load_initial_conftests(early_config, parser, args):
    _redirect_pytest_qgis_settings()
    yield


def checkout_status(root: str = ROOT) -> set[str] | None:
    """`git status --porcelain --ignored` entries of `root` (status + path), or None without git."""
    if not os.path.isdir(os.path.join(root, ".git")):
        return None
    try:
        out = subprocess.run(
            ["git", "status", "--porcelain", "--ignored", "--untracked-files=all"],
            cwd=root,
            capture_output=True,
            text=True,
            timeout=120,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode != 0:
        return None
    return {line for line in out.stdout.splitlines() if line.strip()}


def new_in_checkout(before: set[str], after: set[str]) -> list[str]:
    """Entries of `after` not in `before`, except the documented build folders and __pycache__."""
    new = []
    for entry in sorted(after - before):
        path = entry[3:]
        if path.startswith(ALLOWED_NEW) or "__pycache__/" in path or path.endswith(".pyc"):
            continue
        new.append(entry)
    return new


def pytest_sessionstart(session) -> None:
    global _STATUS_AT_START
    _STATUS_AT_START = checkout_status()


def pytest_sessionfinish(session, exitstatus) -> None:
    if _STATUS_AT_START is None:
        return
    after = checkout_status()
    new = new_in_checkout(_STATUS_AT_START, after or set())
    if new:
        tr = session.config.pluginmanager.get_plugin("terminalreporter")
        msg = "the tests wrote into the checkout (git status --porcelain --ignored):\n  " + "\n  ".join(new)
        if tr is not None:
            tr.write_line("ERROR: " + msg, red=True)
        else:
            print("ERROR: " + msg)
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


def pytest_unconfigure(config) -> None:
    shutil.rmtree(_SESSION_TMP, ignore_errors=True)
