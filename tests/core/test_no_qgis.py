"""core/ must import and work with QGIS and Qt unavailable."""

import os
import subprocess
import sys
import textwrap

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

BLOCKER = textwrap.dedent(
    """
    import importlib.abc, sys
    BLOCKED = ("qgis", "PyQt5", "PyQt6", "sip", "PySide2", "PySide6")
    class Block(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] in BLOCKED:
                raise ImportError("blocked for this test: " + name)
            return None
    sys.meta_path.insert(0, Block())
    sys.path.insert(0, {root!r})
    import pkgutil, importlib
    import core
    names = sorted(m.name for m in pkgutil.walk_packages(core.__path__, "core."))
    for n in names:
        importlib.import_module(n)
    leaked = [m for m in sys.modules if m.split(".")[0] in BLOCKED]
    assert not leaked, leaked
    print("MODULES", " ".join(names))
    """
)

WORK = textwrap.dedent(
    """
    import numpy as np
    from core.frame.exterior import ExteriorOrientation, ground_to_image, image_to_ground
    eo = ExteriorOrientation(0.0, 0.0, 1500.0, 0.01, -0.02, 1.0)
    xi, eta = ground_to_image(eo, 152.0, (0.0, 0.0), 100.0, 200.0, 120.0)
    x, y = image_to_ground(eo, 152.0, (0.0, 0.0), xi, eta, 120.0)
    assert abs(x - 100.0) < 1e-6 and abs(y - 200.0) < 1e-6, (x, y)
    print("WORKS")
    """
)


def test_core_imports_and_works_without_qgis_or_qt():
    code = BLOCKER.format(root=ROOT) + WORK
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "WORKS" in out.stdout
    assert "core.frame.exterior" in out.stdout
