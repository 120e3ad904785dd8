"""Write the Processing algorithms' bundled help pages: help/en/<name>.html, help/hu/<name>.html.

Run: `QT_QPA_PLATFORM=offscreen .venv/bin/python -m scripts.help_pages` (or `make help`). The pages
come from the algorithms themselves (provider/help.py: help_page_html), the Hungarian ones with the
plugin's translation (i18n/rpc_ortho_hu.qm) installed.
"""

from __future__ import annotations

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)
os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

from qgis.core import QgsApplication  # noqa: E402
from qgis.PyQt.QtCore import QCoreApplication, QTranslator  # noqa: E402

import tests.conftest  # noqa: E402,F401  (links the checkout as the `rpc_ortho` package)


def main() -> int:
    app = QgsApplication([], False)
    app.initQgis()
    from rpc_ortho.provider.help import HELP_DIR, help_page_html
    from rpc_ortho.provider.provider import algorithm_classes

    for lang in ("en", "hu"):
        translator = None
        if lang != "en":
            translator = QTranslator()
            assert translator.load(os.path.join(ROOT, "i18n", f"rpc_ortho_{lang}.qm"))
            QCoreApplication.installTranslator(translator)
        folder = os.path.join(HELP_DIR, lang)
        os.makedirs(folder, exist_ok=True)
        for cls in algorithm_classes():
            alg = cls()
            alg.initAlgorithm()
            path = os.path.join(folder, alg.name() + ".html")
            with open(path, "w", encoding="utf-8") as f:
                f.write(help_page_html(alg))
            print("wrote", os.path.relpath(path, ROOT))
        if translator is not None:
            QCoreApplication.removeTranslator(translator)
    app.exitQgis()
    return 0


if __name__ == "__main__":
    sys.exit(main())
