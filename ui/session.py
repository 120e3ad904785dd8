"""The orientation session shared by the Fiducials and Ground control docks.

It holds the state of one scan (camera, fiducial measurements, GCPs, CRS), recomputes
the interior orientation and the space resection through `core/` after every change,
and autosaves the project beside the scan (`<scan base>.rpcortho.json`) atomically
after every change, so that a crash loses at most the last click.

Pixel convention: GDAL `col, row` (origin at the top-left corner of the scan). The
scan canvas draws the raster with `x = col`, `y = -row`.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import os

from qgis.PyQt.QtCore import QCoreApplication, QObject, pyqtSignal


def tr(text: str) -> str:
    return QCoreApplication.translate("RpcOrthoSession", text)


UI_EXTENSION = "rpc_ortho_ui"  # Project.extensions key for what the core format cannot hold yet
# the RPC refinement settings of a new session: correction model, GCP heights, geoid
RPC_REFINEMENT_DEFAULTS = ("shift", "orthometric", "egm96_15.gtx")


def project_path_for(scan_path: str) -> str:
    """`<scan base>.rpcortho.json` beside the scan (core/project/document.py's default name)."""
    from ..core.project import default_project_path

    return default_project_path(scan_path)


def default_camera() -> dict:
    return {
        "name": "",
        "focal_mm": 152.0,
        "principal_point_mm": [0.0, 0.0],
        "symmetry_point_mm": [0.0, 0.0],
        "fiducials_mm": {},
        "distortion_table": [],
        "distortion_sign": 1,
        # a digital frame (no fiducials): pixel pitch (µm), principal point in GDAL pixels (or None:
        # principal_point_mm), Brown–Conrady lens {"convention", "sense", "k1".."p2"} or None
        "pixel_size_um": None,
        "sensor_size_mm": None,  # instead of pixel_size_um: [width, height] mm
        "principal_point_px": None,
        "lens": None,
    }


def is_digital(camera: dict) -> bool:
    """A digital frame camera (pixel pitch or sensor size given): no fiducials."""
    return camera.get("pixel_size_um") is not None or camera.get("sensor_size_mm") is not None


class OrientationSession(QObject):
    """State of one scan plus live interior/exterior orientation.

    Signals: `changed` after every edit (and after the live solution was updated),
    `scan_changed` when another scan was opened.
    """

    changed = pyqtSignal()
    scan_changed = pyqtSignal()
    saved = pyqtSignal(str)
    save_failed = pyqtSignal(str)

    def __init__(self, parent=None) -> None:
        super().__init__(parent)
        self.scan_path: str | None = None
        self.width = 0
        self.height = 0
        self.camera = default_camera()
        self.io_model = "affine"
        self.fiducials: dict[str, list[float]] = {}
        # ids of measured marks the user switched off (FiducialMeasurement.enabled False): kept
        # and saved, left out of the interior orientation
        self.fiducials_off: set[str] = set()
        self.gcps: list[dict] = []
        # GCPs proposed by "Find more GCPs" (ui/gcp_proposals.py): reviewed by the user, never
        # part of the adjustment until accepted; autosaved in extensions["rpc_ortho_ui"]
        self.proposals: list[dict] = []
        self.crs = ""
        self.dem_layer = ""  # layer id or path of the DEM used for Z
        self.settings = None  # core.project.document.Settings of a loaded project (kept as they were)
        self.extensions: dict = {}  # other tools' Project.extensions, kept verbatim
        # a known exterior orientation {"x", "y", "z", "angles_deg", "convention", "crs", "source"} or None
        self.exterior: dict | None = None
        self.solution = None  # core.project.orientation.OrientationSolution of the live resection
        self.warnings: list[str] = []
        self.autosave_enabled = True
        self.interior = None
        self.interior_error = ""
        self.resection = None
        self.resection_error = ""
        # a raster that carries RPCs (a satellite scene, ui/rpc_scene.py): its RPC, height record,
        # the correction model and the GCP heights' kind and geoid; `rpc_live` the live refinement
        self.rpc = None
        self.rpc_mode = None
        self.refine_model, self.rpc_heights, self.rpc_geoid = RPC_REFINEMENT_DEFAULTS
        self.rpc_live = None
        self._suspend = 0

    # --- scan ------------------------------------------------------------------
    @property
    def project_path(self) -> str | None:
        return project_path_for(self.scan_path) if self.scan_path else None

    def open_scan(self, path: str, width: int, height: int, default_crs: str = "") -> bool:
        """Make `path` the current scan; restore its autosaved project if there is one.

        Returns True when a project was restored. A project file that cannot be read
        raises `core.errors.ProjectFileError` and is left untouched (autosave is then
        switched off for this scan, so the file is never overwritten unasked).
        """
        from ..core import project as core_project

        self.scan_path = os.path.abspath(path)
        self.width, self.height = int(width), int(height)
        restored = False
        ppath = self.project_path
        self.autosave_enabled = True
        self.fiducials, self.gcps = {}, []
        self.fiducials_off = set()
        self.proposals = []
        self.settings, self.extensions = None, {}
        self.exterior = None
        self.crs = default_crs or self.crs
        from .rpc_scene import scene_rpc

        found = scene_rpc(self.scan_path)
        self.rpc, self.rpc_mode = found if found is not None else (None, None)
        if os.path.exists(ppath):
            try:
                self.from_project(core_project.load(ppath))
            except Exception:
                self.autosave_enabled = False
                self.recompute()
                self.scan_changed.emit()
                self.changed.emit()
                raise
            restored = True
        self.recompute()
        self.scan_changed.emit()
        self.changed.emit()
        return restored

    # --- state (undo snapshots) -------------------------------------------------
    def state(self) -> dict:
        return copy.deepcopy(
            {
                "camera": self.camera,
                "io_model": self.io_model,
                "fiducials": self.fiducials,
                "fiducials_off": sorted(self.fiducials_off),
                "gcps": self.gcps,
                "crs": self.crs,
                "dem_layer": self.dem_layer,
                "proposals": self.proposals,
                "exterior": self.exterior,
            }
        )

    def set_state(self, state: dict, emit: bool = True) -> None:
        state = copy.deepcopy(state)
        self.camera = default_camera() | state.get("camera", {})
        self.io_model = state.get("io_model", "affine")
        self.fiducials = {str(k): [float(v[0]), float(v[1])] for k, v in state.get("fiducials", {}).items()}
        self.fiducials_off = {str(k) for k in state.get("fiducials_off", []) if str(k) in self.fiducials}
        self.gcps = [_gcp_defaults(g) for g in state.get("gcps", [])]
        self.crs = state.get("crs", self.crs)
        self.dem_layer = state.get("dem_layer", "")
        self.proposals = [dict(p) for p in state.get("proposals", [])]
        self.exterior = state.get("exterior")
        if emit:
            self.touch()

    # --- project file (core/project/document.py) ------------------------------------------
    def to_project(self):
        """The session as a `core.project.document.Project`.

        GCPs still missing their pixel or ground position, and measurements of marks the
        camera does not (yet) list, are kept in `extensions["rpc_ortho_ui"]`.
        """
        from ..core import project as cp

        cam = self.camera
        table = [r for r in cam.get("distortion_table", []) if len(r) >= 2]
        distortion = None
        if table:
            distortion = cp.DistortionTable(
                r_mm=[float(r[0]) for r in table],
                delta_r_um=[float(r[1]) for r in table],
                sign=int(cam.get("distortion_sign", 1)),
            )
        lens = cam.get("lens")
        digital = is_digital(cam)
        sensor = cam.get("sensor_size_mm") if cam.get("pixel_size_um") is None else None
        camera = cp.CameraCalibration(
            focal_mm=float(cam["focal_mm"]),
            principal_point_mm=tuple(cam["principal_point_mm"]),
            symmetry_point_mm=tuple(cam["symmetry_point_mm"]) if cam.get("symmetry_point_mm") else None,
            fiducials_mm={k: tuple(v) for k, v in cam.get("fiducials_mm", {}).items()},
            distortion=None if lens else distortion,
            name=cam.get("name", ""),
            pixel_size_um=float(cam["pixel_size_um"]) if digital and not sensor else None,
            sensor_size_mm=tuple(float(v) for v in sensor) if digital and sensor else None,
            principal_point_px=tuple(cam["principal_point_px"])
            if digital and cam.get("principal_point_px")
            else None,
            lens=cp.LensModel(**lens) if lens else None,
        )
        fiducials, orphans = [], []
        for k, v in self.fiducials.items():
            on = k not in self.fiducials_off
            if k in camera.fiducials_mm:
                fiducials.append(cp.FiducialMeasurement(id=k, col=v[0], row=v[1], enabled=on))
            else:
                orphans.append({"id": k, "col": v[0], "row": v[1], "enabled": on})
        gcps, pending = [], []
        for i, g in enumerate(self.gcps):
            if all(g.get(k) is not None for k in ("col", "row", "x", "y")):
                gcps.append(
                    cp.ControlPoint(
                        id=g["id"],
                        col=float(g["col"]),
                        row=float(g["row"]),
                        x=float(g["x"]),
                        y=float(g["y"]),
                        z=None if g.get("z") is None else float(g["z"]),
                        crs=g.get("crs") or None,
                        enabled=bool(g["enabled"]),
                        check=bool(g["check"]),
                        z_source=g.get("z_source") or "manual",
                    )
                )
            else:
                pending.append(dict(g, index=i))
        ui = {"pending_gcps": pending, "orphan_fiducials": orphans, "dem_layer": self.dem_layer}
        refinement = (self.refine_model, self.rpc_heights, self.rpc_geoid)
        # only for an RPC scene or settings the user changed: a frame scan that merely has RPCs
        # beside it (left by other software) saves the same project as without them
        if self.rpc is not None and (self.rpc_active or refinement != RPC_REFINEMENT_DEFAULTS):
            ui["rpc_refinement"] = {
                "model": self.refine_model,
                "heights": self.rpc_heights,
                "geoid": self.rpc_geoid,
            }
        if self.proposals:
            ui["proposed_gcps"] = copy.deepcopy(self.proposals)
        extensions = dict(self.extensions)
        extensions[UI_EXTENSION] = ui
        if cam.get("fiducial_mark"):  # the camera's mark kind (Fiducials dock: snap, detect)
            marks = dict(extensions.get(cp.FIDUCIAL_EXTENSION) or {})
            marks["mark"] = cam["fiducial_mark"]
            extensions[cp.FIDUCIAL_EXTENSION] = marks
        return cp.Project(
            image=cp.ImageInfo(
                path=self.scan_path, width_px=max(1, self.width), height_px=max(1, self.height)
            ),
            camera=camera,
            object_crs=self.crs or "EPSG:4326",
            interior_model=self.io_model,
            fiducials=fiducials,
            gcps=gcps,
            settings=copy.deepcopy(self.settings) if self.settings is not None else cp.Settings(),
            extensions=extensions,
            exterior=None if not self.exterior else cp.KnownExterior(**self.exterior),
        )

    def from_project(self, project) -> None:
        cam = project.camera
        dist = cam.distortion
        self.camera = {
            "name": cam.name,
            "focal_mm": float(cam.focal_mm),
            "principal_point_mm": [float(v) for v in cam.principal_point_mm],
            "symmetry_point_mm": [float(v) for v in (cam.symmetry_point_mm or cam.principal_point_mm)],
            "fiducials_mm": {k: [float(v[0]), float(v[1])] for k, v in cam.fiducials_mm.items()},
            "distortion_table": [] if dist is None else [[r, d] for r, d in zip(dist.r_mm, dist.delta_r_um)],
            "distortion_sign": 1 if dist is None else int(dist.sign),
            "pixel_size_um": cam.pixel_size_um,
            "sensor_size_mm": None if cam.sensor_size_mm is None else list(cam.sensor_size_mm),
            "principal_point_px": None if cam.principal_point_px is None else list(cam.principal_point_px),
            "lens": None if cam.lens is None else dataclasses.asdict(cam.lens),
        }
        self.exterior = None if project.exterior is None else dataclasses.asdict(project.exterior)
        self.io_model = project.interior_model
        ui = (project.extensions or {}).get(UI_EXTENSION, {})
        self.fiducials = {f.id: [float(f.col), float(f.row)] for f in project.fiducials}
        self.fiducials_off = {f.id for f in project.fiducials if not f.enabled}
        for f in ui.get("orphan_fiducials", []):
            self.fiducials[str(f["id"])] = [float(f["col"]), float(f["row"])]
            if not f.get("enabled", True):  # older files: no flag, enabled
                self.fiducials_off.add(str(f["id"]))
        self.gcps = [
            _gcp_defaults(
                {
                    "id": g.id,
                    "col": g.col,
                    "row": g.row,
                    "x": g.x,
                    "y": g.y,
                    "z": g.z,
                    "z_source": g.z_source,
                    "crs": g.crs,
                    "enabled": g.enabled,
                    "check": g.check,
                }
            )
            for g in project.gcps
        ]
        for g in sorted(ui.get("pending_gcps", []), key=lambda p: p.get("index", 1 << 30)):
            self.gcps.insert(min(int(g.get("index", len(self.gcps))), len(self.gcps)), _gcp_defaults(g))
        self.crs = project.object_crs
        self.dem_layer = ui.get("dem_layer", "")
        ref = ui.get("rpc_refinement") if isinstance(ui.get("rpc_refinement"), dict) else {}
        model, heights, geoid = RPC_REFINEMENT_DEFAULTS
        self.refine_model = (
            ref.get("model") if ref.get("model") in ("shift", "shift_drift", "affine") else model
        )
        self.rpc_heights = (
            ref.get("heights") if ref.get("heights") in ("orthometric", "ellipsoidal") else heights
        )
        self.rpc_geoid = str(ref.get("geoid", geoid) or "")
        self.proposals = [dict(p) for p in ui.get("proposed_gcps", []) if isinstance(p, dict)]
        self.settings = project.settings
        self.extensions = {k: v for k, v in (project.extensions or {}).items() if k != UI_EXTENSION}
        from ..core import project as cp

        mark = (self.extensions.get(cp.FIDUCIAL_EXTENSION) or {}).get("mark")
        if isinstance(mark, dict):
            self.camera["fiducial_mark"] = mark

    def autosave(self) -> None:
        """Save the project atomically beside the scan (the previous version kept as .bak)."""
        if not (self.autosave_enabled and self.scan_path):
            return
        from ..core import project as cp

        try:
            cp.save(self.to_project(), self.project_path)
        except Exception as e:  # ProjectFileError names the problem; never crash the click
            self.save_failed.emit(str(e))
        else:
            self.saved.emit(self.project_path)

    # --- edits (called by the undo commands) -----------------------------------
    def touch(self) -> None:
        """After an edit: recompute, autosave, notify."""
        if self._suspend:
            return
        self.recompute()
        self.autosave()
        self.changed.emit()

    def set_camera(self, camera: dict) -> None:
        self.camera = default_camera() | dict(camera)
        self.touch()

    def set_fiducial(self, fid: str, pos, enabled: bool | None = None) -> None:
        """Place or move mark `fid` at `pos` (col, row px), or remove it (None: its flag goes too).
        `enabled` None keeps the mark's flag (a new mark is enabled)."""
        if pos is None:
            self.fiducials.pop(fid, None)
            self.fiducials_off.discard(fid)
        else:
            self.fiducials[fid] = [float(pos[0]), float(pos[1])]
            if enabled is True:
                self.fiducials_off.discard(fid)
            elif enabled is False:
                self.fiducials_off.add(fid)
        self.touch()

    def gcp_index(self, gid: str) -> int:
        for i, g in enumerate(self.gcps):
            if g["id"] == gid:
                return i
        return -1

    def gcp(self, gid: str) -> dict | None:
        i = self.gcp_index(gid)
        return self.gcps[i] if i >= 0 else None

    def gcp_xy(self, g: dict, crs: str | None = None) -> tuple[float, float] | None:
        """Ground (x, y) of GCP `g` in `crs` (default: the object CRS `self.crs`), or None.

        A GCP with its own `crs` is transformed horizontally (pyproj, always x = easting /
        longitude), as `core.project.orientation.control_points` does for the resection; None when
        the GCP has no ground position yet or cannot be transformed.
        """
        if g.get("x") is None or g.get("y") is None:
            return None
        x, y = float(g["x"]), float(g["y"])
        src, dst = g.get("crs") or self.crs, crs or self.crs
        if not src or not dst or src == dst:
            return x, y
        try:
            from ..core.geodesy import transformer

            tx, ty = transformer(src, dst).transform(x, y, errcheck=False)
        except Exception:  # an unknown CRS text: no position to show, never a traceback
            return None
        if not (math.isfinite(tx) and math.isfinite(ty)):
            return None
        return float(tx), float(ty)

    def new_gcp_id(self) -> str:
        used = {g["id"] for g in self.gcps}
        n = len(self.gcps) + 1
        while str(n) in used:
            n += 1
        return str(n)

    def insert_gcp(self, gcp: dict, index: int | None = None) -> None:
        g = _gcp_defaults(gcp)
        if index is None or index < 0 or index > len(self.gcps):
            self.gcps.append(g)
        else:
            self.gcps.insert(index, g)
        self.touch()

    def remove_gcp(self, gid: str) -> tuple[int, dict | None]:
        i = self.gcp_index(gid)
        if i < 0:
            return -1, None
        g = self.gcps.pop(i)
        self.touch()
        return i, g

    def update_gcp(self, gid: str, **fields) -> None:
        g = self.gcp(gid)
        if g is None:
            return
        g.update(fields)
        self.touch()

    # --- live solution ---------------------------------------------------------
    def fiducial_arrays(self):
        """Ids, pixel (col, row) and calibrated (ξ, η mm) of the enabled measured marks the camera
        lists: what the interior orientation is fitted to (as core.project.orientation does)."""
        used = set(self.fiducials) - self.fiducials_off
        ids = [k for k in self.camera.get("fiducials_mm", {}) if k in used]
        pixel = [self.fiducials[k] for k in ids]
        image = [self.camera["fiducials_mm"][k] for k in ids]
        return ids, pixel, image

    @property
    def rpc_active(self) -> bool:
        """The scan carries RPCs and no frame-camera work (fiducials, camera marks, digital camera,
        known EO): the dock measures and refines its RPC instead of resecting a camera."""
        cam = self.camera
        return self.rpc is not None and not (
            self.fiducials or cam.get("fiducials_mm") or is_digital(cam) or self.exterior
        )

    def recompute(self) -> None:
        self.interior, self.interior_error = None, ""
        self.resection, self.resection_error = None, ""
        self.solution, self.warnings = None, []
        self.rpc_live = None
        if self.rpc_active:
            from .rpc_scene import live

            self.rpc_live = live(self)
            self.resection_error = self.rpc_live.error
            return
        ids, pixel, image = self.fiducial_arrays()
        need = 4 if self.io_model == "projective" else 3
        if is_digital(self.camera):  # a digital frame: no fiducials
            try:
                from ..core.frame import digital_interior

                pitch, sensor = self.camera.get("pixel_size_um"), self.camera.get("sensor_size_mm")
                self.interior = digital_interior(
                    self.width, self.height, pitch, None if pitch is not None else sensor
                )
            except Exception as e:  # InputError names the field
                self.interior_error = str(e)
        elif len(ids) < need:
            self.interior_error = tr("Place at least {n} fiducials.").format(n=need)
        else:
            try:
                from ..core.frame import InteriorOrientation

                self.interior = InteriorOrientation.fit(pixel, image, model=self.io_model, ids=ids)
            except ImportError:
                self.interior_error = tr("The interior orientation module (core/interior.py) is missing.")
            except Exception as e:  # core raises OrientationError subclasses; show, do not crash
                self.interior_error = str(e)
        if self.interior is None:
            if len(self.active_gcps()) >= 3 or self.exterior:
                self.resection_error = tr("Place the fiducials first: the resection needs them.")
            return
        if len(self.active_gcps()) < 3 and not self.exterior:
            self.resection_error = tr("Place at least 3 GCPs with pixel and ground coordinates.")
            return
        try:
            self.solution = run_resection(self)
            self.resection = self.solution.resection
            self.warnings = list(self.solution.warnings)
        except ImportError as e:
            self.resection_error = tr("The resection module is missing: {error}").format(error=e)
        except Exception as e:
            self.resection_error = str(e)

    def active_gcps(self) -> list[dict]:
        return [g for g in self.gcps if g.get("enabled", True) and not g.get("check", False) and _complete(g)]

    # --- guided picking --------------------------------------------------------
    def predict_fiducials(self) -> dict[str, tuple[float, float]]:
        """Pixel positions of the unplaced fiducials predicted from the placed ones.

        With two marks a similarity (scale, rotation, shift) fixes the others; with three
        or more the fitted interior orientation is used. The scan's row axis points down,
        η points up, so the similarity maps (ξ, η) to (col, −row).
        """
        cal = self.camera.get("fiducials_mm", {})
        missing = [k for k in cal if k not in self.fiducials]
        if not missing:
            return {}
        if self.interior is not None:
            out = {}
            for k in missing:
                c, r = self.interior.image_to_pixel(float(cal[k][0]), float(cal[k][1]))
                out[k] = (float(c), float(r))
            return out
        placed = [k for k in cal if k in self.fiducials]
        if len(placed) < 2:
            return {}
        a, b = placed[0], placed[1]
        za = complex(*cal[a])
        zb = complex(*cal[b])
        pa = complex(self.fiducials[a][0], -self.fiducials[a][1])
        pb = complex(self.fiducials[b][0], -self.fiducials[b][1])
        if abs(zb - za) < 1e-9:
            return {}
        s = (pb - pa) / (zb - za)
        out = {}
        for k in missing:
            p = pa + s * (complex(*cal[k]) - za)
            out[k] = (p.real, -p.imag)
        return out

    def predict_gcp_pixel(self, x: float, y: float, z: float):
        """Predicted (col, row) of a ground point from the live resection (an RPC scene: through
        the current RPC, refined when it can be), or None."""
        if self.rpc_active:
            from .rpc_scene import predict

            return predict(self, x, y, z)
        if self.solution is None:
            return None
        try:
            sol = self.solution
            fx, fy, fz = sol.frame.from_crs(x, y, z, sol.object_crs)
            c, r = sol.photo.ground_to_pixel(fx, fy, fz)
            c, r = float(c), float(r)
        except Exception:
            return None
        if not (math.isfinite(c) and math.isfinite(r)):
            return None
        return c, r


def _gcp_defaults(g: dict) -> dict:
    out = {
        "id": str(g.get("id", "")),
        "col": g.get("col"),
        "row": g.get("row"),
        "x": g.get("x"),
        "y": g.get("y"),
        "z": g.get("z"),
        "z_source": g.get("z_source", "manual"),
        "crs": g.get("crs") or None,  # the GCP's own CRS of x, y; None: the session's (object) CRS
        "enabled": bool(g.get("enabled", True)),
        "check": bool(g.get("check", False)),
    }
    return out


def _complete(g: dict) -> bool:
    return all(g.get(k) is not None for k in ("col", "row", "x", "y", "z"))


def run_resection(session: OrientationSession):
    """The live orientation: `core.project.orientation.solve_project` on the session's project —
    the same computation the Processing algorithms run on the autosaved file."""
    from ..core.project import solve_project

    return solve_project(session.to_project())
