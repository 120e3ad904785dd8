"""Shared test set-up: the repository root is the plugin package `rpc_ortho`.

The checkout's folder may be named anything, so tests import the plugin through a
`rpc_ortho` symlink in a temporary plugins folder, and `core` directly from the root.
"""

from __future__ import annotations

import hashlib
import os
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# One plugins folder per checkout, so that two clones can run their tests at once.
_ROOT_TAG = hashlib.sha1(ROOT.encode()).hexdigest()[:10]
PLUGINS_DIR = os.path.join(tempfile.gettempdir(), f"rpc_ortho_test_plugins_{os.getuid()}_{_ROOT_TAG}")

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
if not os.environ.get("XDG_RUNTIME_DIR"):
    runtime = os.path.join(tempfile.gettempdir(), f"rpc_ortho_runtime_{os.getuid()}")
    os.makedirs(runtime, mode=0o700, exist_ok=True)
    os.environ["XDG_RUNTIME_DIR"] = runtime


def _link_plugin() -> str:
    os.makedirs(PLUGINS_DIR, exist_ok=True)
    link = os.path.join(PLUGINS_DIR, "rpc_ortho")
    if os.path.islink(link) and os.readlink(link) != ROOT:
        os.unlink(link)
    if not os.path.lexists(link):
        os.symlink(ROOT, link)
    return PLUGINS_DIR


_link_plugin()
for p in (ROOT, PLUGINS_DIR):
    if p not in sys.path:
        sys.path.insert(0, p)


def pytest_terminal_summary(terminalreporter):
    """The fuzz suite's case counts (tests/fuzz.py), when it ran."""
    fuzz = sys.modules.get("tests.fuzz")
    if fuzz is not None and fuzz.total_cases():
        terminalreporter.write_line(fuzz.summary())
