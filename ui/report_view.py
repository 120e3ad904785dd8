"""The HTML accuracy reports inside QGIS: a window with a QTextBrowser, the report's path, and buttons
to open it in the system's browser or its folder — no external browser needed (QGIS on a machine
without one only printed "Unable to detect a launcher" on stderr before)."""

from __future__ import annotations

import os

from qgis.PyQt.QtCore import QCoreApplication, Qt, QUrl
from qgis.PyQt.QtGui import QDesktopServices
from qgis.PyQt.QtWidgets import (
    QDialog,
    QDialogButtonBox,
    QHBoxLayout,
    QLabel,
    QPushButton,
    QTextBrowser,
    QVBoxLayout,
)


def tr(text: str) -> str:
    return QCoreApplication.translate("ReportView", text)


class ReportViewer(QDialog):
    """A non-modal window showing one HTML report (images beside it included, by relative path)."""

    def __init__(self, path: str, parent=None) -> None:
        super().__init__(parent)
        self.setObjectName("rpcOrthoReportViewer")
        self.path = os.path.abspath(path)
        self.setWindowTitle(tr("RPC Ortho report — {file}").format(file=os.path.basename(path)))
        self.setAttribute(Qt.WA_DeleteOnClose, True)
        lay = QVBoxLayout(self)
        self.pathLabel = QLabel(self.path, self)
        self.pathLabel.setTextInteractionFlags(Qt.TextSelectableByMouse)
        self.pathLabel.setWordWrap(True)
        lay.addWidget(self.pathLabel)
        self.browser = QTextBrowser(self)
        self.browser.setOpenExternalLinks(True)
        self.browser.setSearchPaths([os.path.dirname(self.path)])
        self.browser.setSource(QUrl.fromLocalFile(self.path))
        lay.addWidget(self.browser, 1)
        row = QHBoxLayout()
        self.browserButton = QPushButton(tr("Open in the web browser"), self)
        self.browserButton.clicked.connect(lambda: QDesktopServices.openUrl(QUrl.fromLocalFile(self.path)))
        self.folderButton = QPushButton(tr("Open the folder"), self)
        self.folderButton.clicked.connect(
            lambda: QDesktopServices.openUrl(QUrl.fromLocalFile(os.path.dirname(self.path)))
        )
        buttons = QDialogButtonBox(QDialogButtonBox.Close, self)
        buttons.rejected.connect(self.close)
        for w in (self.browserButton, self.folderButton):
            row.addWidget(w)
        row.addStretch(1)
        row.addWidget(buttons)
        lay.addLayout(row)
        self.resize(900, 700)

    def text(self) -> str:
        return self.browser.toPlainText()


def show_report(path: str, parent=None) -> ReportViewer:
    viewer = ReportViewer(path, parent)
    viewer.show()
    viewer.raise_()
    return viewer
