"""The shape of core/ (docs/architecture.md, "Layers and rules"), checked on the source with ast.

(a) Every import inside core/ goes down the layer order `LAYERS` (or stays inside its own
    unit); units of one layer never import each other; core.rpc, core.ortho and core.matching
    never import the sensors (core.frame, core.pushbroom) nor core.project — only the
    core.sensor protocol; the imports between core modules form no cycle.
(b) ui/, provider/ and plugin.py reach core only through public names: a name in a subpackage's
    ``__all__`` (``from ..core.rpc import RpcModel``), the subpackage itself
    (``from ..core import rpc as core_rpc`` — then every ``core_rpc.<name>`` must be in its
    ``__all__``), or a public name of the top-level modules core.errors, core.geodesy and
    core.sensor.
(c) No QGIS or Qt in core: tests/core/test_no_qgis.py.
(d) No core module over `MAX_MODULE_LINES` lines and no core function over `MAX_FUNCTION_LINES`
    lines unless its docstring says why in a sentence starting "Long because"; no ui/ or
    provider/ module over `MAX_MODULE_LINES` lines either (their functions are not measured).

Each checker is also fed a forbidden source (a string, not the tree) to show that it reports it.
"""

from __future__ import annotations

import ast
import fnmatch
import importlib
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

LAYERS: tuple[tuple[str, ...], ...] = (
    ("core",),  # the package itself: OrientationError, the base of every error
    ("core.errors", "core._blas", "core._lazy"),
    ("core.files",),  # text files, temporary files and atomic writes, GDAL errors, output paths
    ("core.geodesy",),  # CRSs, ground frames, ECEF, geoid heights
    ("core.sensor",),  # the SensorModel protocol
    ("core.report",),  # the accuracy reports (JSON, HTML, SVG) of any pipeline
    ("core.frame", "core.pushbroom", "core.rpc"),  # the sensors and the RPCs: peers, never each other
    ("core.ortho",),  # the orthophoto of any RPC raster
    ("core.matching",),  # GCPs found by image matching
    ("core.project",),  # the orientation project: document, exchange formats, orientation, batch
)
"""Low to high: a unit may import only units of a lower layer (and itself)."""

NEVER = {
    "core.rpc": ("core.frame", "core.pushbroom", "core.project"),
    "core.ortho": ("core.frame", "core.pushbroom", "core.project"),
    "core.matching": ("core.frame", "core.pushbroom", "core.project"),
}
"""Units that must stay sensor-independent, and what they must never import (rule a)."""

SUBPACKAGES = (
    "core.files",
    "core.frame",
    "core.matching",
    "core.ortho",
    "core.project",
    "core.pushbroom",
    "core.report",
    "core.rpc",
)
TOP_MODULES = ("core.errors", "core.geodesy", "core.sensor")
CONSUMERS = ("ui", "provider", "plugin.py", "__init__.py")

MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 80
REASON = "Long because"

ALLOWED_LONG: dict[str, str] = {
    "provider/generate_rpc_vrt.py": "763 lines: one algorithm; its helpers not moved out yet (issue 17)",
    "provider/orthorectify.py": "643 lines: one algorithm per file; its helpers not moved out yet (issue 17)",
}
"""Modules still being split by their owner (file pattern → owner): their size is not checked
yet. Shrinking: a pattern that no longer matches an offender fails
`test_the_allowlist_names_only_current_offenders`."""


# --------------------------------------------------------------------------- the tree


def _python_files(top: str) -> list[str]:
    out = []
    base = os.path.join(ROOT, top)
    if os.path.isfile(base):
        return [top]
    for folder, dirs, files in os.walk(base):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        out += [os.path.relpath(os.path.join(folder, f), ROOT) for f in sorted(files) if f.endswith(".py")]
    return out


def _module_name(relpath: str) -> str:
    parts = relpath[: -len(".py")].split(os.sep)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _is_package(relpath: str) -> bool:
    return os.path.basename(relpath) == "__init__.py"


def _read(relpath: str) -> str:
    with open(os.path.join(ROOT, relpath), encoding="utf-8") as f:
        return f.read()


def _exists_as_module(name: str) -> bool:
    path = os.path.join(ROOT, *name.split("."))
    return os.path.isfile(path + ".py") or os.path.isfile(os.path.join(path, "__init__.py"))


def _imports(module: str, is_package: bool, source: str):
    """(line, target module) of every import in `source` (module level and inside functions),
    relative imports resolved; ``from P import N`` names module P.N where that is a module."""
    package = module if is_package else module.rpartition(".")[0]
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield node.lineno, a.name, None
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                keep = len(parts) - (node.level - 1)
                base = ".".join(parts[:keep]) if keep > 0 else ""
                target = f"{base}.{node.module}" if node.module else base
                target = target.strip(".")
            else:
                target = node.module or ""
            for a in node.names:
                sub = f"{target}.{a.name}"
                if _exists_as_module(sub):
                    yield node.lineno, sub, (a.asname or a.name, None)
                else:
                    yield node.lineno, target, (a.asname or a.name, a.name)


def _unit(module: str) -> str | None:
    """The layer unit of a core module: core, core.errors, core.rpc, …; None outside core."""
    parts = module.split(".")
    if parts[0] != "core":
        return None
    return ".".join(parts[:2])


def _layer(unit: str) -> int | None:
    for i, units in enumerate(LAYERS):
        if unit in units:
            return i
    return None


# --------------------------------------------------------------------------- (a) inside core


def core_import_problems(module: str, source: str, is_package: bool = False) -> list[str]:
    """What is wrong with the imports of core module `module` (its source given)."""
    problems = []
    unit = _unit(module)
    layer = _layer(unit)
    if layer is None:
        return [f"{module}: its unit {unit} is not in LAYERS; add it where it belongs"]
    for line, target, _ in _imports(module, is_package, source):
        t_unit = _unit(target)
        if t_unit is None or t_unit == unit:
            continue
        for forbidden in NEVER.get(unit, ()):
            if t_unit == forbidden:
                problems.append(f"{module}:{line} imports {target}: {unit} must never import {forbidden}")
        t_layer = _layer(t_unit)
        if t_layer is None:
            problems.append(f"{module}:{line} imports {target}, whose unit {t_unit} is not in LAYERS")
        elif t_layer > layer:
            problems.append(f"{module}:{line} imports {target}: upward ({t_unit} is above {unit})")
        elif t_layer == layer:
            problems.append(f"{module}:{line} imports {target}: {t_unit} and {unit} are peers")
    return problems


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The cycles of a module graph (one list of modules per strongly connected component)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in graph.get(v, ()):
                cycles.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return cycles


def _core_graph() -> dict[str, set[str]]:
    graph = {}
    for rel in _python_files("core"):
        mod = _module_name(rel)
        graph[mod] = {t for _, t, _ in _imports(mod, _is_package(rel), _read(rel)) if t.startswith("core")}
    return graph


def test_every_core_import_goes_down_the_layers():
    problems = []
    for rel in _python_files("core"):
        problems += core_import_problems(_module_name(rel), _read(rel), _is_package(rel))
    assert problems == []


def test_every_core_unit_is_in_the_layer_order():
    units = {_unit(_module_name(rel)) for rel in _python_files("core")}
    assert {u for u in units if _layer(u) is None} == set()


def test_core_imports_have_no_cycle():
    assert import_cycles(_core_graph()) == []


@pytest.mark.parametrize(
    ("module", "source", "expected"),
    [
        ("core.rpc.fit", "from ..frame.camera import FrameCamera\n", "core.rpc must never import core.frame"),
        ("core.rpc.reverse", "def f():\n    from ..pushbroom import model\n", "never import core.pushbroom"),
        ("core.ortho.warp", "from ..project.document import Project\n", "never import core.project"),
        ("core.files.paths", "from ..project.document import PROJECT_SUFFIX\n", "upward"),
        ("core.geodesy", "from .ortho import dem_heights\n", "upward"),
        ("core.frame.camera", "from ..rpc.model import RpcModel\n", "peers"),
        ("core.pushbroom.model", "import core.frame.exterior\n", "peers"),
        ("core.newthing.x", "import numpy\n", "not in LAYERS"),
    ],
)
def test_the_layer_check_reports_a_forbidden_import(module, source, expected):
    problems = core_import_problems(module, source)
    assert any(expected in p for p in problems), problems


def test_the_layer_check_lets_the_sensor_protocol_and_lower_layers_through():
    source = (
        "from ..sensor import SensorModel\nfrom ..geodesy import transformer\n"
        "from ..files.tempfiles import temp_path\nfrom .._blas import blas_single_threaded\n"
        "from ..errors import RpcError\nfrom .. import OrientationError\nfrom .model import RpcModel\n"
    )
    assert core_import_problems("core.rpc.refine", source) == []


def test_the_cycle_check_reports_a_cycle():
    graph = {"core.a": {"core.b"}, "core.b": {"core.c"}, "core.c": {"core.a"}, "core.d": {"core.a"}}
    assert import_cycles(graph) == [["core.a", "core.b", "core.c"]]
    assert import_cycles({"core.a": {"core.b"}, "core.b": set()}) == []


# --------------------------------------------------------------------------- (b) ui/, provider/


def _public(unit: str) -> set[str]:
    mod = importlib.import_module(unit)
    if unit in SUBPACKAGES or unit == "core":
        return set(mod.__all__)
    return {n for n in vars(mod) if not n.startswith("_")}


def consumer_import_problems(module: str, source: str, is_package: bool = False) -> list[str]:
    """What is wrong with how ui/provider module `module` imports core."""
    problems = []
    aliases: dict[str, str] = {}
    for line, target, bound in _imports(module, is_package, source):
        if _unit(target) is None:
            continue
        name = bound[1] if bound else None
        if target in SUBPACKAGES + TOP_MODULES and name is None and bound is not None:
            aliases[bound[0]] = target  # the subpackage or top-level module itself
        elif target in SUBPACKAGES + TOP_MODULES + ("core",) and name is not None:
            if name not in _public(target):
                problems.append(f"{module}:{line} imports {name} from {target}: not one of its public names")
        else:
            problems.append(
                f"{module}:{line} imports {target}: import core through its subpackages' public names "
                "or core.errors/geodesy/sensor (docs/architecture.md, Layers and rules)"
            )
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in aliases:
            unit = aliases[node.value.id]
            if node.attr not in _public(unit):
                problems.append(
                    f"{module}:{node.lineno} uses {unit}.{node.attr}: not one of its public names"
                )
    return problems


def test_ui_and_provider_import_core_only_through_public_names():
    problems = []
    for top in CONSUMERS:
        for rel in _python_files(top):
            problems += consumer_import_problems(_module_name(rel), _read(rel), _is_package(rel))
    assert problems == []


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("from ..core.rpc.io import write_vrt\n", "imports core.rpc.io"),
        ("def f():\n    from ..core.rpc import io as rpc_io\n", "imports core.rpc.io"),
        ("from ..core.rpc import _solve_rational\n", "not one of its public names"),
        ("from ..core.project import orientation\n", "imports core.project.orientation"),
        ("from ..core import rpc as r\nx = r.fit.RpcFit\n", "uses core.rpc.fit: not one of its public names"),
        ("from ..core import geodesy\ngeodesy._PROJ_SYNTAX\n", "uses core.geodesy._PROJ_SYNTAX"),
    ],
)
def test_the_public_name_check_reports_a_private_import(source, expected):
    problems = consumer_import_problems("provider.some_algorithm", source)
    assert any(expected in p for p in problems), problems


def test_every_public_name_resolves_and_the_packages_import_lazily():
    """Each name of a subpackage's ``__all__`` is there; importing a package imports none of its
    modules (a fresh interpreter: `import core.project` pulls in no core.frame, core.rpc, pyproj)."""
    for unit in SUBPACKAGES:
        mod = importlib.import_module(unit)
        assert [n for n in mod.__all__ if getattr(mod, n, None) is None] == [], unit
    code = (
        "import sys, core.project, core.rpc, core.ortho, core.frame, core.files, core.report; "
        "print(sorted(m for m in sys.modules if m.startswith('core.') and m.count('.') > 1 "
        "or m in ('pyproj', 'scipy')))"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout


def test_the_public_name_check_lets_public_names_through():
    source = (
        "from ..core import OrientationError\nfrom ..core.rpc import RpcModel, write_vrt\n"
        "from ..core import project as pj\nfrom ..core.errors import InputError\n"
        "from ..core.geodesy import transformer\np = pj.load\n"
    )
    assert consumer_import_problems("provider.some_algorithm", source) == []


# --------------------------------------------------------------------------- (d) sizes


SIZED = ("core", "ui", "provider")
"""The trees whose module sizes are checked; function lengths only in core."""


def size_problems(relpath: str, source: str, functions: bool = True) -> list[str]:
    """Modules over MAX_MODULE_LINES, functions over MAX_FUNCTION_LINES without a reason
    (functions only if `functions`)."""
    problems = []
    n = len(source.splitlines())
    if n > MAX_MODULE_LINES:
        problems.append(f"{relpath}: {n} lines (> {MAX_MODULE_LINES}): split it")
    if not functions:
        return problems
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            length = node.end_lineno - node.lineno + 1
            doc = ast.get_docstring(node) or ""
            if length > MAX_FUNCTION_LINES and REASON not in doc:
                problems.append(
                    f"{relpath}:{node.lineno} {node.name} is {length} lines (> {MAX_FUNCTION_LINES}): "
                    f'split it, or say why in its docstring ("{REASON} …")'
                )
    return problems


def _allowed(relpath: str) -> bool:
    return any(fnmatch.fnmatch(relpath.replace(os.sep, "/"), pat) for pat in ALLOWED_LONG)


def test_no_core_module_or_function_is_too_long():
    problems = []
    for rel in _python_files("core"):
        if not _allowed(rel):
            problems += size_problems(rel, _read(rel))
    assert problems == []


def test_no_ui_or_provider_module_is_too_long():
    problems = []
    for top in ("ui", "provider"):
        for rel in _python_files(top):
            if not _allowed(rel):
                problems += size_problems(rel, _read(rel), functions=False)
    assert problems == []


def test_the_allowlist_names_only_current_offenders():
    stale = [
        pat
        for pat in ALLOWED_LONG
        if not any(
            size_problems(rel, _read(rel), functions=rel.startswith("core"))
            for top in SIZED
            for rel in _python_files(top)
            if fnmatch.fnmatch(rel.replace(os.sep, "/"), pat)
        )
    ]
    assert stale == [], "no longer too long: remove from ALLOWED_LONG"


def test_the_size_check_reports_a_long_module_and_function():
    body = "".join(f"    x{i} = {i}\n" for i in range(80))
    assert size_problems("core/x.py", "def f():\n" + body) != []  # 81 lines
    assert size_problems("core/x.py", "def f():\n" + body[: -len("    x79 = 79\n")]) == []  # 80 lines
    reasoned = 'def f():\n    """Long because one table of cases reads best in one place."""\n' + body
    assert size_problems("core/x.py", reasoned) == []
    assert size_problems("core/x.py", "x = 1\n" * 601) != []
    assert size_problems("core/x.py", "x = 1\n" * 600) == []
    assert size_problems("ui/x.py", "def f():\n" + body, functions=False) == []  # ui: modules only
    assert size_problems("ui/x.py", "x = 1\n" * 601, functions=False) != []
