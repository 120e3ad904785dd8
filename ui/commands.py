"""Undoable edits of the orientation session (`QUndoCommand`s for one `QUndoStack`).

Every command changes the session through its edit methods, so that each redo/undo
recomputes the live orientation and autosaves the project.
"""

from __future__ import annotations

import copy

from qgis.PyQt.QtCore import QCoreApplication
from qgis.PyQt.QtWidgets import QUndoCommand


def tr(text: str) -> str:
    return QCoreApplication.translate("RpcOrthoCommands", text)


class PlaceFiducialCommand(QUndoCommand):
    """Place, move or remove (pos=None) one fiducial measurement (col, row in px)."""

    def __init__(self, session, fid: str, pos) -> None:
        super().__init__(tr("Place fiducial") if pos is not None else tr("Remove fiducial"))
        self.session = session
        self.fid = fid
        old = session.fiducials.get(fid)
        self.old = list(old) if old is not None else None
        self.old_enabled = fid not in session.fiducials_off  # restored by undo of a removal
        self.new = [float(pos[0]), float(pos[1])] if pos is not None else None

    def redo(self) -> None:
        self.session.set_fiducial(self.fid, self.new)

    def undo(self) -> None:
        self.session.set_fiducial(self.fid, self.old, enabled=self.old_enabled)


class AddGcpCommand(QUndoCommand):
    def __init__(self, session, gcp: dict) -> None:
        super().__init__(tr("Add GCP"))
        self.session = session
        self.gcp = copy.deepcopy(gcp)

    def redo(self) -> None:
        self.session.insert_gcp(copy.deepcopy(self.gcp))

    def undo(self) -> None:
        self.session.remove_gcp(self.gcp["id"])


class DeleteGcpCommand(QUndoCommand):
    def __init__(self, session, gid: str) -> None:
        super().__init__(tr("Delete GCP"))
        self.session = session
        self.gid = gid
        self.index = session.gcp_index(gid)
        self.gcp = copy.deepcopy(session.gcp(gid))

    def redo(self) -> None:
        self.session.remove_gcp(self.gid)

    def undo(self) -> None:
        if self.gcp is not None:
            self.session.insert_gcp(copy.deepcopy(self.gcp), self.index)


class EditGcpCommand(QUndoCommand):
    """Change fields of one GCP (e.g. col/row after a drag, x/y/z after a ground click)."""

    def __init__(self, session, gid: str, text: str | None = None, **fields) -> None:
        super().__init__(text or tr("Edit GCP"))
        self.session = session
        self.gid = gid
        g = session.gcp(gid) or {}
        self.old = {k: copy.deepcopy(g.get(k)) for k in fields}
        self.new = copy.deepcopy(fields)

    def redo(self) -> None:
        self.session.update_gcp(self.gid, **copy.deepcopy(self.new))

    def undo(self) -> None:
        self.session.update_gcp(self.gid, **copy.deepcopy(self.old))


class SessionStateCommand(QUndoCommand):
    """Replace the whole state (camera edits, imports): stores before/after snapshots."""

    def __init__(self, session, text: str, before: dict, after: dict) -> None:
        super().__init__(text)
        self.session = session
        self.before = copy.deepcopy(before)
        self.after = copy.deepcopy(after)

    def redo(self) -> None:
        self.session.set_state(self.after)

    def undo(self) -> None:
        self.session.set_state(self.before)
