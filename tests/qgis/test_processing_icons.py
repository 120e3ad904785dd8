"""The provider's and every algorithm's icon is an SVG of resources/ that parses and draws.

(Beyond `QIcon.isNull()`, which catches a missing or malformed file: each SVG is parsed with
QSvgRenderer, lies in resources/, is the algorithm's own, and the icon renders to a 32 px pixmap
with drawn pixels — a blank SVG would pass isNull.)
"""

from __future__ import annotations

import os

from qgis.PyQt.QtGui import QColor, QImage
from qgis.PyQt.QtSvg import QSvgRenderer

from tests.conftest import ROOT


def _drawn_pixels(icon) -> int:
    image = icon.pixmap(32, 32).toImage().convertToFormat(QImage.Format_ARGB32)
    pixels = [(x, y) for y in range(image.height()) for x in range(image.width())]
    return sum(1 for x, y in pixels if QColor(image.pixel(x, y)).alpha() > 0)


def test_every_icon_is_an_svg_of_resources_that_draws(qgis_app):
    from rpc_ortho.provider.help import icon_path
    from rpc_ortho.provider.provider import RpcOrthoProvider, algorithm_classes

    resources = os.path.realpath(os.path.join(ROOT, "resources"))
    provider = RpcOrthoProvider()
    icons = [("provider", os.path.join(ROOT, "resources", "icon.svg"), provider.icon())]
    for cls in algorithm_classes():
        alg = cls()
        icons.append((alg.name(), icon_path(alg.name()), alg.icon()))
    assert len(icons) >= 9
    for name, path, icon in icons:
        assert os.path.isfile(path) and path.endswith(".svg"), (name, path)
        assert os.path.dirname(os.path.realpath(path)) == resources, (name, path)
        assert QSvgRenderer(path).isValid(), f"{name}: {path} is not a valid SVG"
        assert not icon.isNull() and _drawn_pixels(icon) > 100, f"{name}: the icon draws nothing"
    algorithm_paths = [p for n, p, _ in icons[1:]]
    assert len(set(algorithm_paths)) == len(algorithm_paths)  # one icon per algorithm
    assert os.path.join(ROOT, "resources", "icon.svg") not in algorithm_paths  # not the provider's


def test_a_broken_icon_would_be_caught(qgis_app, tmp_path):
    """The checks above can fail: a missing file gives an icon that is null or draws nothing, a
    broken SVG does not parse."""
    from qgis.PyQt.QtGui import QIcon

    missing = str(tmp_path / "missing.svg")
    assert QIcon(missing).isNull() or _drawn_pixels(QIcon(missing)) == 0
    broken = tmp_path / "broken.svg"
    broken.write_text("<svg xmlns='http://www.w3.org/2000/svg'><rect", encoding="utf-8")
    assert not QSvgRenderer(str(broken)).isValid()
