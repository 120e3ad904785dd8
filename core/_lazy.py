"""Cheap package imports: a subpackage's public names, each imported from its module on first use.

Every core subpackage's ``__init__.py`` says which module holds which public name and calls
`lazy_exports`; importing the package then imports none of its modules (so
``import core.project.document`` does not pull in the orientation, the frame photo or the RPC
fitter), and ``from core.rpc import RpcModel`` imports core/rpc/model.py only (PEP 562 module
``__getattr__``). The name is looked up in its module on every access, so a test that
monkeypatches the module is seen through the package too.
"""

from __future__ import annotations

import importlib


def lazy_exports(package: str, public: dict[str, tuple[str, ...]]):
    """``(__all__, __getattr__, __dir__)`` for `package` whose names live in its modules:
    `public` maps a module (relative to the package) to the names it exports. Names starting
    with ``_`` are reachable but not in ``__all__``."""
    where = {name: module for module, names in public.items() for name in names}
    all_names = sorted(n for n in where if not n.startswith("_"))

    def getattr_(name: str):
        module = where.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(f"{package}.{module}"), name)

    def dir_() -> list[str]:
        return sorted(set(all_names) | set(public))

    return all_names, getattr_, dir_
