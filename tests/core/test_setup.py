"""The README's promise about `make`: it lists exactly the packages the Makefile installs."""

from __future__ import annotations

import os
import re

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def makefile_list(name: str) -> list[str]:
    """The words of a `NAME := …` variable of the Makefile (with `\\` continuation lines)."""
    with open(os.path.join(ROOT, "Makefile"), encoding="utf-8") as f:
        text = f.read().replace("\\\n", " ")
    m = re.search(rf"^{name}\s*:=(.*)$", text, re.M)
    assert m, f"{name} not in the Makefile"
    return m.group(1).split()


def readme_list(name: str) -> list[str]:
    """The comma-separated packages of the README's line `- … (`NAME`…): a, b, c`."""
    with open(os.path.join(ROOT, "README.md"), encoding="utf-8") as f:
        text = f.read()
    m = re.search(rf"^- [^\n]*\(`{name}`[^\n]*?\): (.*)$", text, re.M)
    assert m, f"the README lists no {name}"
    return [p.strip() for p in m.group(1).split(",")]


def test_readme_lists_exactly_the_debian_packages_of_the_makefile():
    deb = makefile_list("DEB_PKGS")
    assert "qgis" in deb and "proj-data" in deb
    assert sorted(readme_list("DEB_PKGS")) == sorted(deb)


def test_readme_lists_exactly_the_pypi_packages_of_the_makefile():
    pip = makefile_list("PIP_PKGS")
    assert "pytest-qgis" in pip
    assert sorted(readme_list("PIP_PKGS")) == sorted(pip)
