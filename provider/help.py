"""Each algorithm's own icon and its bundled help page (the Processing dialog's Help button).

`install(cls)` (called by `provider.algorithm_classes`) gives an algorithm class `icon()` (an SVG
of resources/, ICONS) and `helpUrl()`: a file:// URL of help/<language>/<name>.html in the plugin
folder — Hungarian under a Hungarian QGIS when that page exists, else English — so the Help button
opens a page that exists, offline, instead of a docs.qgis.org address that does not.

The pages are made from the algorithms themselves (`help_page_html`: name, description, every
parameter with its help and default, the outputs) by `python -m scripts.help_pages`
(`make help`), in English and, with the plugin's translation loaded, in Hungarian.
"""

from __future__ import annotations

import html
import os

from qgis.PyQt.QtCore import QCoreApplication, QLocale, QSettings, QUrl
from qgis.PyQt.QtGui import QIcon

PLUGIN_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HELP_DIR = os.path.join(PLUGIN_DIR, "help")
ICONS = {
    "generaterpcvrt": "generate_rpc.svg",
    "solveorientation": "solve_orientation.svg",
    "pushbroomrpc": "pushbroom_rpc.svg",
    "orthorectify": "orthorectify.svg",
    "refinerpc": "refine_rpc.svg",
    "batchrpc": "batch_rpc.svg",
    "detectfiducials": "detect_fiducials.svg",
    "mosaicorthophotos": "mosaic_orthophotos.svg",
}
LANGUAGES = ("en", "hu")


def tr(text: str) -> str:
    return QCoreApplication.translate("ProcessingHelp", text)


def language() -> str:
    """'hu' under a Hungarian QGIS (the plugin's own rule, plugin._install_translator), else 'en'."""
    locale = (QSettings().value("locale/userLocale", "") or QLocale().name())[:2]
    return locale if locale in LANGUAGES else "en"


def help_path(name: str, lang: str | None = None) -> str:
    """The bundled page of algorithm `name` in `lang` (default: the user's), English if missing."""
    path = os.path.join(HELP_DIR, lang or language(), name + ".html")
    return path if os.path.exists(path) else os.path.join(HELP_DIR, "en", name + ".html")


def icon_path(name: str) -> str:
    return os.path.join(PLUGIN_DIR, "resources", ICONS.get(name, "icon.svg"))


def install(cls) -> None:
    """Give algorithm class `cls` its icon and bundled help URL (unless it defines its own)."""
    if "icon" not in cls.__dict__:
        cls.icon = lambda self: QIcon(icon_path(self.name()))
    if "helpUrl" not in cls.__dict__:
        cls.helpUrl = lambda self: QUrl.fromLocalFile(help_path(self.name())).toString()


def _default_text(param) -> str:
    value = param.defaultValue()
    if value is None or value == "":
        return ""
    options = getattr(param, "options", None)
    if callable(options) and isinstance(value, int) and 0 <= value < len(options()):
        return options()[value]
    if isinstance(value, bool):
        return tr("yes") if value else tr("no")
    return str(value)


def help_page_html(alg) -> str:
    """The help page of `alg` in the language of the translation installed now."""
    esc = html.escape
    rows = []
    for p in alg.parameterDefinitions():
        if p.flags() & p.FlagHidden:
            continue
        kind = tr("optional") if p.flags() & p.FlagOptional else tr("required")
        if p.flags() & p.FlagAdvanced:
            kind += ", " + tr("advanced")
        default = _default_text(p)
        options = getattr(p, "options", None)
        choices = ""
        if callable(options) and options():
            choices = "<ul>" + "".join(f"<li>{esc(o)}</li>" for o in options()) + "</ul>"
        rows.append(
            f"<dt><b>{esc(p.description())}</b> <code>{esc(p.name())}</code> ({esc(kind)})</dt>"
            f"<dd>{esc(p.help() or '')}{choices}"
            + (f"<br/>{esc(tr('Default'))}: {esc(default)}" if default else "")
            + "</dd>"
        )
    outs = [
        f"<dt><b>{esc(o.description())}</b> <code>{esc(o.name())}</code></dt>"
        for o in alg.outputDefinitions()
    ]
    return (
        '<!DOCTYPE html>\n<html><head><meta charset="utf-8"/>'
        f"<title>{esc(alg.displayName())}</title>"
        "<style>body{font-family:sans-serif;max-width:50em;margin:1em auto;line-height:1.4}"
        "dt{margin-top:.8em}code{color:#555}</style></head><body>\n"
        f"<h1>{esc(alg.displayName())}</h1>\n<p><i>{esc(tr('RPC Ortho'))} · {esc(alg.group())}</i></p>\n"
        f"<p>{esc(alg.shortHelpString())}</p>\n"
        f"<h2>{esc(tr('Parameters'))}</h2>\n<dl>\n" + "\n".join(rows) + "\n</dl>\n"
        f"<h2>{esc(tr('Outputs'))}</h2>\n<dl>\n" + "\n".join(outs) + "\n</dl>\n</body></html>\n"
    )
