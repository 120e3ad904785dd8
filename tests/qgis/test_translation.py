"""The Hungarian translation is complete, its .qm loads, and the docks speak Hungarian under `hu`."""

from __future__ import annotations

import ast
import glob
import os
import xml.etree.ElementTree as ET

import pytest
from qgis.PyQt.QtCore import QCoreApplication, QEvent, QSettings, QTranslator

from tests.conftest import ROOT

TS = os.path.join(ROOT, "i18n", "rpc_ortho_hu.ts")
QM = os.path.join(ROOT, "i18n", "rpc_ortho_hu.qm")


def _py_messages(path: str) -> list[tuple[str, str]]:
    """(context, text) of `tr("literal")` (context from the module's tr helper) and
    `QCoreApplication.translate("ctx", "literal")` calls."""
    tree = ast.parse(open(path, encoding="utf-8").read())
    ctx = None
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef) and node.name == "tr":
            for sub in ast.walk(node):
                if (
                    isinstance(sub, ast.Call)
                    and getattr(sub.func, "attr", "") == "translate"
                    and sub.args
                    and isinstance(sub.args[0], ast.Constant)
                ):
                    ctx = sub.args[0].value
    out = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        f, args = node.func, node.args
        if isinstance(f, ast.Name) and f.id == "tr" and args:
            # tr() must get a literal (never an f-string or a variable) to be translatable
            assert isinstance(args[0], ast.Constant) and isinstance(args[0].value, str), (
                f"{os.path.basename(path)}:{node.lineno}: tr() on a non-literal"
            )
            if ctx:
                out.append((ctx, args[0].value))
        elif (
            isinstance(f, ast.Attribute)
            and f.attr == "translate"
            and len(args) >= 2
            and all(isinstance(a, ast.Constant) for a in args[:2])
        ):
            out.append((args[0].value, args[1].value))
    return out


def _ui_messages(path: str) -> list[tuple[str, str]]:
    root = ET.parse(path).getroot()
    ctx = root.find("class").text
    return [(ctx, s.text) for s in root.iter("string") if s.text and s.get("notr") != "true"]


def source_messages() -> set[tuple[str, str]]:
    msgs = set()
    # the docks, the plugin and the Processing provider (names, groups, parameters, help, messages)
    py = glob.glob(os.path.join(ROOT, "ui", "*.py")) + glob.glob(os.path.join(ROOT, "provider", "*.py"))
    for p in py + [os.path.join(ROOT, "plugin.py")]:
        msgs.update(_py_messages(p))
    for p in glob.glob(os.path.join(ROOT, "ui", "*.ui")):
        msgs.update(_ui_messages(p))
    return msgs


def ts_messages() -> dict[tuple[str, str], str]:
    out = {}
    for ctx in ET.parse(TS).getroot().iter("context"):
        name = ctx.find("name").text
        for m in ctx.iter("message"):
            t = m.find("translation")
            if t.get("type") in ("unfinished", "obsolete", "vanished"):
                continue
            out[(name, m.find("source").text)] = t.text or ""
    return out


def test_every_user_visible_string_has_a_hungarian_translation():
    src = source_messages()
    assert len(src) > 150  # the docks' strings are found (the extractor works)
    ts = ts_messages()
    missing = sorted(m for m in src if not ts.get(m))
    assert not missing, f"untranslated: {missing[:10]}"


def test_the_qm_build_holds_the_ts_translations(qgis_app):
    assert os.path.exists(QM), "run `make translations` (lrelease i18n/*.ts)"
    tr = QTranslator()
    assert tr.load(QM)
    ts = ts_messages()
    for (ctx, src), hu in ts.items():
        # QTranslator takes the C strings as UTF-8 bytes (as QCoreApplication.translate passes them)
        assert tr.translate(ctx.encode(), src.encode("utf-8")) == hu, (
            "stale .qm: make translations",
            ctx,
            src,
        )


@pytest.fixture
def hungarian_locale():
    s = QSettings()
    old = s.value("locale/userLocale", None)
    s.setValue("locale/userLocale", "hu_HU")
    yield
    if old is None:
        s.remove("locale/userLocale")
    else:
        s.setValue("locale/userLocale", old)


def test_dock_titles_show_in_hungarian_under_hu_locale(qgis_iface, qgis_app, hungarian_locale):
    import rpc_ortho

    plugin = rpc_ortho.classFactory(qgis_iface)
    assert plugin.translator is not None, "the plugin did not load i18n/rpc_ortho_hu.qm"
    plugin.initGui()
    try:
        titles = [d.windowTitle() for d in plugin.docks]
        assert titles == ["Keretjelek", "Illesztőpontok"]
        texts = {a.text() for a in plugin.actions}
        assert {"Keretjelek panel", "Illesztőpontok panel"} <= texts
        fid, gcp = plugin.docks
        assert fid.fiducialTable.horizontalHeaderItem(3).text() == "oszlop (px)"
        assert gcp.pickScanButton.text() == "Kijelölés a képen"
        assert fid.rmsLabel.text() == "Helyezzen el legalább 3 keretjelet."
    finally:
        plugin.unload()
        QCoreApplication.sendPostedEvents(None, QEvent.DeferredDelete)
    # without the translator the same widgets are English again
    from rpc_ortho.ui import create_docks

    _s, _u, fid, gcp = create_docks(None)
    assert (fid.windowTitle(), gcp.windowTitle()) == ("Fiducials", "Ground control")
    fid.cleanup()
    gcp.cleanup()
    fid.deleteLater()
    gcp.deleteLater()


def test_the_processing_algorithms_speak_hungarian_under_hu(qgis_app):
    """Under the Hungarian translation every algorithm's name, group, description and every
    parameter's and output's description and help come from the .ts (none left in English)."""
    from rpc_ortho.provider.provider import RpcOrthoProvider, algorithm_classes

    tr = QTranslator()
    assert tr.load(QM)
    QCoreApplication.installTranslator(tr)
    try:
        hungarian = set(ts_messages().values())
        assert RpcOrthoProvider().name() == "RPC Ortho"
        for cls in algorithm_classes():
            alg = cls()
            alg.initAlgorithm()
            texts = [alg.displayName(), alg.group(), alg.shortHelpString()]
            for p in alg.parameterDefinitions():
                texts += [p.description(), p.help()]
                options = getattr(p, "options", None)
                if callable(options):  # GDAL's own names (near, cubic, 1, 2 …) are not words to translate
                    texts += [o for o in options() if not (o.isascii() and (o.isalnum() or o.isdigit()))]
            texts += [o.description() for o in alg.outputDefinitions()]
            english = [t for t in texts if t and t not in hungarian]
            assert not english, (alg.name(), english[:5])
    finally:
        QCoreApplication.removeTranslator(tr)


def update_ts(path: str = TS) -> tuple[int, int]:
    """lupdate for this plugin's contexts: add new source strings to the .ts as unfinished,
    mark strings no longer in the sources obsolete, keep every existing translation.

    (pylupdate5 would file the module-level `tr()` helpers under "@default"; this uses the
    same extraction as the completeness test.) Returns (added, obsoleted).
    """
    from xml.sax.saxutils import escape

    src = source_messages()
    old = {}
    if os.path.exists(path):
        for ctx in ET.parse(path).getroot().iter("context"):
            name = ctx.find("name").text
            for m in ctx.iter("message"):
                t = m.find("translation")
                old[(name, m.find("source").text)] = (t.text or "", t.get("type"))
    keys = sorted(src | set(old))
    added = obsoleted = 0
    lines = ['<?xml version="1.0" encoding="utf-8"?>', "<!DOCTYPE TS>", '<TS version="2.1" language="hu_HU">']
    current = None
    for ctx, text in keys:
        if ctx != current:
            if current is not None:
                lines.append("</context>")
            lines += ["<context>", f"    <name>{escape(ctx)}</name>"]
            current = ctx
        translation, kind = old.get((ctx, text), ("", "unfinished"))
        if (ctx, text) not in old:
            added += 1
        if (ctx, text) not in src:
            kind = "obsolete"
            obsoleted += 1
        elif kind == "obsolete":
            kind = None
        attr = f' type="{kind}"' if kind else ""
        lines += [
            "    <message>",
            f"        <source>{escape(text)}</source>",
            f"        <translation{attr}>{escape(translation)}</translation>",
            "    </message>",
        ]
    if current is not None:
        lines.append("</context>")
    lines.append("</TS>")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    return added, obsoleted


if __name__ == "__main__":  # python -m tests.qgis.test_translation  → update i18n/rpc_ortho_hu.ts
    a, o = update_ts()
    print(f"{TS}: {a} new string(s) to translate, {o} obsolete; then run `make translations`")
