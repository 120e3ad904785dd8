"""Processing algorithm `rpcortho:generaterpcvrt`: orientation project → RPCs in a VRT + reports.

Steps: load the orientation project (or build one from the raw scan, a camera JSON,
fiducial and GCP files), solve interior and exterior orientation (core.project.orientation),
fit RPCs (core.rpc.fit: terrain-independent, closed form or GCPs only), write them
(VRT beside the scan by default; RPB, _RPC.TXT or GeoTIFF tags), reopen the written
file with GDAL's RPC transformer and compare it with the rigorous model, and write the
HTML and JSON accuracy reports (core.report).
"""

from __future__ import annotations

import math
import os
import warnings

import numpy as np
from qgis.core import (
    QgsProcessingAlgorithm,
    QgsProcessingException,
    QgsProcessingMultiStepFeedback,
    QgsProcessingOutputNumber,
    QgsProcessingOutputString,
    QgsProcessingParameterBoolean,
    QgsProcessingParameterCrs,
    QgsProcessingParameterEnum,
    QgsProcessingParameterFile,
    QgsProcessingParameterFileDestination,
    QgsProcessingParameterNumber,
    QgsProcessingParameterRasterLayer,
)
from qgis.PyQt.QtCore import QCoreApplication

from ..core import OrientationError
from .gcp_heights import heights_from_dem
from .geometry_params import apply_geometry_choices, geometry_parameters
from .rasters import MainThreadRasters
from .rpc_destination import RpcRasterDestination, default_destination, load_written, misnamed_vrt

METHODS = ("terrain", "closed", "gcp")
MAX_REGULARIZED_FIT_PX = 1.0
"""Largest check-grid error (px) accepted from a terrain-independent fit with a λ the user
gave: beyond it the regularization, not the camera, shapes the RPC (λ = 1e300 gives
≈ 13 000 px on the example project), and nothing is written."""
FORMATS = ("vrt", "rpb", "rpctxt", "gtiff")


def tr(text: str) -> str:
    return QCoreApplication.translate("GenerateRpcVrt", text)


def _check_scan_size(project, scan_path: str) -> None:
    """The project's image size must be the scan's as GDAL reads it, else the RPCs would be fitted
    to another image (a project saved on a view QGIS warped by the scan's own GCPs or RPCs)."""
    from ..core.files import raster_size

    if not os.path.isfile(scan_path):
        return  # the writers name the missing scan
    width, height = raster_size(scan_path)
    if (width, height) != (project.image.width_px, project.image.height_px):
        raise QgsProcessingException(
            tr("The project gives the scan's size as ")
            + f"{project.image.width_px} × {project.image.height_px} px"
            + tr(", but GDAL reads ")
            + f"{width} × {height} px"
            + tr(" from ")
            + scan_path
            + tr(
                ": the project belongs to another file, or was saved on a warped view of the scan (its marks "
                "may be off too). Open the scan in the Fiducials dock (it takes the size from the file) and "
                "check the marks."
            )
        )


class GenerateRpcVrtAlgorithm(MainThreadRasters, QgsProcessingAlgorithm):
    PROJECT = "PROJECT"
    RAW = "RAW"
    CAMERA = "CAMERA"
    FIDUCIALS = "FIDUCIALS"
    GCPS = "GCPS"
    GCP_CRS = "GCP_CRS"
    METHOD = "METHOD"
    ORDER = "ORDER"
    USE_DISTORTION = "USE_DISTORTION"
    REGULARIZATION = "REGULARIZATION"
    DEM = "DEM"
    HEIGHT_MIN = "HEIGHT_MIN"
    HEIGHT_MAX = "HEIGHT_MAX"
    FORMAT = "FORMAT"
    OVERWRITE = "OVERWRITE"
    OUTPUT = "OUTPUT"
    REPORT_HTML = "REPORT_HTML"
    REPORT_JSON = "REPORT_JSON"
    RASTER_PARAMETERS = (RAW, DEM)  # resolved in the main thread (provider/rasters.py)

    def name(self) -> str:
        return "generaterpcvrt"

    def displayName(self) -> str:
        return tr("Generate RPC VRT")

    def group(self) -> str:
        return tr("Frame photos")

    def groupId(self) -> str:
        return "framephotos"

    def shortHelpString(self) -> str:
        return tr(
            "Solves the orientation of a scanned frame photo (fiducials → interior orientation, "
            "GCPs → space resection) and writes Rational Polynomial Coefficients that reproduce "
            "the rigorous camera model — by default in a VRT beside the raw scan, ready for "
            "Orthorectify or gdalwarp -rpc. Writes an HTML and a JSON accuracy report: interior "
            "RMS, exterior orientation with standard deviations, residuals at each GCP through "
            "the rigorous model and through the RPC, check points, RPC check-grid fidelity, "
            "image scale and GSD."
        )

    def createInstance(self):
        return GenerateRpcVrtAlgorithm()

    def checkParameterValues(self, parameters, context):  # noqa: N802 (QGIS API name)
        """The dialog's (and processing.run's) check before a run: the DEM is optional except
        when the files route's GCPs lack heights (a Georeferencer .points file, or CSV rows with
        an empty z) — then it is named before anything runs. With a project, or GCPs with
        heights, no DEM is asked for. An OUTPUT named x.tif for the VRT format is refused,
        naming x.vrt (the file the user named would never appear)."""
        ok, message = super().checkParameterValues(parameters, context)
        wrong = self._wrong_extension(parameters, context) if ok else None
        if wrong:
            return False, wrong
        if not ok or self.parameterAsFile(parameters, self.PROJECT, context):
            return ok, message
        gcp_path = self.parameterAsFile(parameters, self.GCPS, context)
        if not gcp_path or not os.path.isfile(gcp_path):
            return ok, message  # the run names what is missing
        if self.parameterAsRasterLayer(parameters, self.DEM, context) is not None:
            return ok, message
        from ..core import project as pj

        try:
            if gcp_path.lower().endswith(".points"):
                gcps = pj.read_georeferencer_points(gcp_path).gcps
            else:
                gcps = pj.read_gcp_csv(gcp_path)
        except (OrientationError, OSError):
            return ok, message  # the run names the file's error, with its line
        if any(g.z is None for g in gcps):
            return False, tr("The GCP file has no heights (a .points file): give a DEM to take them from.")
        return ok, message

    def _wrong_extension(self, parameters, context) -> str | None:
        """The message refusing an OUTPUT for the VRT format that ends in another extension.

        Only for the VRT format: a GeoTIFF output named .vrt is written as .tif and said so in
        the log (a model's generated destination ends in .vrt, the parameter's default)."""
        if FORMATS[self.parameterAsEnum(parameters, self.FORMAT, context)] != "vrt":
            return None
        misnamed = misnamed_vrt(self, parameters, context, self.OUTPUT)
        if misnamed is None:
            return None
        output, vrt = misnamed
        return tr(
            "The format is VRT, so the output is a VRT: name it {vrt} instead of {output}, or choose "
            'the format "GeoTIFF copy with RPC tags" for a GeoTIFF.'
        ).format(vrt=vrt, output=output)

    def initAlgorithm(self, config=None):
        def add(param, help_text, advanced=False):
            param.setHelp(help_text)
            if advanced:
                param.setFlags(param.flags() | param.FlagAdvanced)
            self.addParameter(param)

        add(
            QgsProcessingParameterFile(
                self.PROJECT, tr("Project (.rpcortho.json)"), extension="json", optional=True
            ),
            tr(
                "The orientation project saved by the plugin (camera, fiducials, GCPs, settings). "
                "Leave empty to give the raw scan, camera, fiducial and GCP files instead."
            ),
        )
        add(
            QgsProcessingParameterRasterLayer(self.RAW, tr("Raw scan (without project)"), optional=True),
            tr("The scanned photo (no georeference). Only used when no project is given."),
        )
        add(
            QgsProcessingParameterFile(
                self.CAMERA, tr("Camera calibration JSON"), extension="json", optional=True
            ),
            tr(
                "Camera calibration as JSON: focal_mm, principal_point_mm, symmetry_point_mm, "
                "fiducials_mm {id: [ξ, η]} and distortion_table {r_mm, delta_r_um}; millimetres and µm."
            ),
        )
        add(
            QgsProcessingParameterFile(self.FIDUCIALS, tr("Fiducial measurements (CSV)"), optional=True),
            tr(
                "CSV with id,col,row: measured fiducial marks in GDAL pixel coordinates (row down). "
                "Not needed for a digital camera (pixel_size_um or sensor_size_mm in the camera JSON)."
            ),
        )
        add(
            QgsProcessingParameterFile(self.GCPS, tr("GCPs (.points or CSV)"), optional=True),
            tr(
                "QGIS Georeferencer .points file (sourceY = −row) or CSV id,col,row,x,y,z[,check]; "
                "points flagged check are reported but not adjusted."
            ),
        )
        add(
            QgsProcessingParameterCrs(self.GCP_CRS, tr("CRS of the GCPs"), optional=True),
            tr("Projected CRS of the GCP coordinates when building a project from files (metres)."),
        )
        add(
            QgsProcessingParameterEnum(
                self.METHOD,
                tr("RPC method"),
                options=[
                    tr("Terrain-independent fit (recommended)"),
                    tr("Closed form (published, first order)"),
                    tr("GCPs only (no camera model)"),
                ],
                defaultValue=0,
            ),
            tr(
                "Terrain-independent: fit to a 3D grid projected through the rigorous camera. "
                "Closed form: the published linearization (reproducibility; errors of pixels). "
                "GCPs only: fit directly to the GCPs (needs ≥ 7 for order 1)."
            ),
        )
        add(
            QgsProcessingParameterEnum(self.ORDER, tr("RPC order"), options=["1", "2", "3"], defaultValue=2),
            tr("Polynomial order of the RPC (3 = full RPC00B, 39 unknowns per coordinate)."),
        )
        add(
            QgsProcessingParameterBoolean(
                self.USE_DISTORTION, tr("Include lens distortion"), defaultValue=True
            ),
            tr("Model the calibrated radial distortion in the rigorous model the RPC is fitted to."),
        )
        for param, help_text in geometry_parameters():
            add(param, help_text, advanced=True)
        add(
            QgsProcessingParameterNumber(
                self.REGULARIZATION,
                tr("Tikhonov regularization λ (empty = automatic)"),
                type=QgsProcessingParameterNumber.Double,
                minValue=0.0,
                optional=True,
            ),
            tr(
                "Weight of the Tikhonov term on the normalized RPC coefficients (terrain-independent "
                "fit). Empty: fit without, and if a denominator comes within 0.2 of zero (a pole) on "
                "the check grid, refit with λ = 1e-6 and keep that if its maximum check-grid error is "
                "within 25 % (0 does the same). A value > 0 is used as given. The λ used is in the reports."
            ),
            advanced=True,
        )
        add(
            QgsProcessingParameterRasterLayer(self.DEM, tr("DEM (GCP heights, height range)"), optional=True),
            tr(
                "Terrain model (m) whose minimum/maximum over the footprint set the RPC height range. "
                "Needed only when the GCPs have no heights (a Georeferencer .points file without a "
                "project): their Z is then sampled from it. Without it the height range is the GCP "
                "heights ± 50 m."
            ),
        )
        add(
            QgsProcessingParameterNumber(
                self.HEIGHT_MIN,
                tr("Lowest terrain height (m)"),
                type=QgsProcessingParameterNumber.Double,
                optional=True,
            ),
            tr("Overrides the height range's minimum (m). Default: DEM, else the GCP heights − 50 m."),
        )
        add(
            QgsProcessingParameterNumber(
                self.HEIGHT_MAX,
                tr("Highest terrain height (m)"),
                type=QgsProcessingParameterNumber.Double,
                optional=True,
            ),
            tr("Overrides the height range's maximum (m). Default: DEM, else the GCP heights + 50 m."),
        )
        add(
            QgsProcessingParameterEnum(
                self.FORMAT,
                tr("RPC output format"),
                options=[
                    tr("VRT beside the scan (recommended)"),
                    tr("RPB sidecar"),
                    tr("_RPC.TXT sidecar"),
                    tr("GeoTIFF copy with RPC tags"),
                ],
                defaultValue=0,
            ),
            tr("How the RPCs are attached to the scan; every format is read by GDAL and gdalwarp -rpc."),
        )
        add(
            QgsProcessingParameterBoolean(
                self.OVERWRITE, tr("Overwrite existing RPC files"), defaultValue=False
            ),
            tr(
                "Replace an existing VRT/sidecar of the same name; if off, an existing file is an error. "
                "An input (the scan and the files GDAL reads for it, a DEM, the project) or a read-only "
                "file is never replaced."
            ),
        )
        add(
            RpcRasterDestination(self.OUTPUT, tr("Raster with RPCs"), optional=True, createByDefault=True),
            tr(
                "The VRT (or GeoTIFF) carrying the RPCs; empty or a temporary output means the scan's "
                "base name beside the project file (beside the raw scan without a project). For the "
                "VRT format the name ends in .vrt (another extension is refused before the run); for "
                "GeoTIFF it becomes .tif (the log says so); the path written is returned. For "
                "RPB/_RPC.TXT the sidecar goes beside the raw scan and this output is the scan itself."
            ),
        )
        add(
            QgsProcessingParameterFileDestination(
                self.REPORT_HTML, tr("HTML report"), fileFilter="HTML (*.html)", optional=True
            ),
            tr(
                "Accuracy report for people: the table, residual vectors, EO table. "
                "Default: beside the output."
            ),
        )
        add(
            QgsProcessingParameterFileDestination(
                self.REPORT_JSON, tr("JSON report"), fileFilter="JSON (*.json)", optional=True
            ),
            tr("The same numbers for programs (units in the key names). Default: beside the output."),
        )
        for key, label in (
            ("RIGOROUS_RMS_M", tr("Rigorous RMS at GCPs (m)")),
            ("RPC_RMS_M", tr("RPC RMS at GCPs (m)")),
            ("CHECK_GRID_RMS_PX", tr("RPC vs rigorous check-grid RMS (px)")),
            ("CHECK_GRID_MAX_PX", tr("RPC vs rigorous check-grid max (px)")),
            ("GDAL_MAX_PX", tr("Written RPC via GDAL vs rigorous, max (px)")),
            ("GSD_M", tr("Approximate GSD (m)")),
        ):
            self.addOutput(QgsProcessingOutputNumber(key, label))
        self.addOutput(QgsProcessingOutputString("HEIGHT_MODE", tr("Height mode")))
        from .dialog_defaults import apply_generate_rpc_vrt_defaults

        apply_generate_rpc_vrt_defaults(self)  # the GCP CRS and DEM of the selected scan's project

    # ------------------------------------------------------------------ helpers
    def _load_project(self, parameters, context, feedback):
        from ..core import project as pj

        path = self.parameterAsFile(parameters, self.PROJECT, context)
        if path:
            if not os.path.exists(path):
                raise QgsProcessingException(tr("The orientation project file does not exist: ") + path)
            return pj.load(path), path
        raw = self.raster_parameter(parameters, self.RAW, context)
        cam_path = self.parameterAsFile(parameters, self.CAMERA, context)
        fid_path = self.parameterAsFile(parameters, self.FIDUCIALS, context)
        gcp_path = self.parameterAsFile(parameters, self.GCPS, context)
        missing = QgsProcessingException(
            tr(
                "Give either an orientation project, or the raw scan together with the camera "
                "JSON, the fiducial CSV and the GCP file."
            )
        )
        if raw is None or not (cam_path and gcp_path):
            raise missing
        camera = pj.read_camera_json(cam_path)
        digital = camera.pixel_size_um is not None or camera.sensor_size_mm is not None
        if not fid_path and not digital:  # a digital camera (pixel pitch) has no fiducials
            raise missing
        crs = self.parameterAsCrs(parameters, self.GCP_CRS, context)
        object_crs = crs.authid() or crs.toWkt() if crs.isValid() else None
        if gcp_path.lower().endswith(".points"):
            pts = pj.read_georeferencer_points(gcp_path)
            gcps = pts.gcps
            object_crs = object_crs or pts.crs
        else:
            gcps = pj.read_gcp_csv(gcp_path)
        if not object_crs:
            raise QgsProcessingException(tr("Say which CRS the GCP coordinates are in (GCP CRS)."))
        if any(g.z is None for g in gcps):
            dem = self.raster_parameter(parameters, self.DEM, context)
            if dem is None:
                raise QgsProcessingException(
                    tr("The GCP file has no heights (a .points file): give a DEM to take them from.")
                )
            heights_from_dem(gcps, dem.source(), object_crs)
            feedback.pushInfo(tr("GCP heights taken from the DEM ") + dem.source())
        raw_path = raw.source()
        # GDAL's size: QGIS warps a scan with GCPs, RPCs or a rotated world file on the fly
        from ..core.files import raster_size

        project = pj.Project(
            image=pj.ImageInfo(raw_path, *raster_size(raw_path)),
            camera=camera,
            object_crs=object_crs,
            fiducials=pj.read_fiducial_csv(fid_path) if fid_path else [],
            gcps=gcps,
        )
        feedback.pushInfo(tr("Project built from files; save it from the dock to keep it."))
        return project, None

    def _height_range(self, parameters, context, solution, feedback):
        lo = parameters.get(self.HEIGHT_MIN)
        hi = parameters.get(self.HEIGHT_MAX)
        lo = None if lo in (None, "") else self.parameterAsDouble(parameters, self.HEIGHT_MIN, context)
        hi = None if hi in (None, "") else self.parameterAsDouble(parameters, self.HEIGHT_MAX, context)
        dem = self.raster_parameter(parameters, self.DEM, context)
        source = "GCP heights ± 50 m"
        dem_path = dem.source() if dem is not None else solution.project.settings.dem
        if (lo is None or hi is None) and dem_path and os.path.exists(dem_path):
            from osgeo import gdal

            ds = gdal.Open(dem_path)
            if ds is not None:
                rng = _dem_range_over_footprint(ds, solution)
                if rng is None:
                    feedback.pushWarning(
                        tr("The DEM does not cover the photo's footprint; using the GCP heights ± 50 m.")
                    )
                else:
                    lo = rng[0] if lo is None else lo
                    hi = rng[1] if hi is None else hi
                    source = "DEM " + os.path.basename(dem_path) + " over the footprint + 10 %"
        zs = [g.z for g in solution.gcps if g.z is not None]
        known_range = solution.project.settings.height_range_m
        if not zs and (lo is None or hi is None):  # a known orientation without GCPs
            if not known_range:
                raise QgsProcessingException(
                    tr(
                        "The project has no GCP heights to take the height range from: give a DEM, the "
                        "minimum and maximum terrain heights, or the project's height range."
                    )
                )
            lo = known_range[0] if lo is None else lo
            hi = known_range[1] if hi is None else hi
            source = "the project's height range"
        if lo is None:
            lo = min(zs) - 50.0
        if hi is None:
            hi = max(zs) + 50.0
        if not hi > lo:
            raise QgsProcessingException(
                tr("The height range is empty: the highest terrain height must exceed the lowest.")
            )
        feedback.pushInfo(f"Height range {lo:.1f} m – {hi:.1f} m ({source})")
        return float(lo), float(hi)

    def _fit(self, method, order, solution, height_range, feedback, regularization=None):
        from ..core import rpc as core_rpc

        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            if method == "terrain":
                # λ empty or 0: fit without regularization; core.rpc.fit's artefact guard refits
                # with a little λ near a pole. λ > 0: used as given (no guard).
                # RpcFit.regularization records the λ actually used.
                fit = core_rpc.fit_rpc_terrain_independent(
                    solution.sensor(),
                    height_range,
                    order=order,
                    regularization=0.0 if regularization is None else regularization,
                    orientation=solution.resection,
                    adjustment_rms_m=solution.resection.rms_m,
                )
                if regularization:  # the user's λ (the artefact guard's refit is in fit.notes)
                    feedback.pushInfo(
                        f"RPC fitted with Tikhonov λ = {fit.regularization:g} "
                        f"(check-grid max {fit.max_px:.5f} px)"
                    )
            elif method == "closed":
                fit = core_rpc.fit_rpc_closed_form(
                    solution.photo,
                    solution.frame,
                    height_range,
                    sensor=solution.sensor(),
                    orientation=solution.resection,
                )
            else:
                pts = solution.gcps
                x = np.array([g.x for g in pts])
                y = np.array([g.y for g in pts])
                z = np.array([g.z for g in pts])
                lon, lat, h = solution.frame.to_geodetic(x, y, z)
                fit = core_rpc.fit_rpc_from_gcps(
                    lon,
                    lat,
                    h,
                    np.array([g.col for g in pts]),
                    np.array([g.row for g in pts]),
                    order=order,
                    check_mask=np.array([bool(g.check) for g in pts]),
                    width=solution.photo.width,
                    height=solution.photo.height,
                )
        messages = [str(w) for w in fit.warnings] or [str(w.message) for w in caught if method != "terrain"]
        for m in dict.fromkeys(messages):
            feedback.pushWarning(m)
        for m in getattr(fit, "notes", []):  # a fix the fit made and kept (the artefact guard): info
            feedback.pushInfo(m)
        return fit

    def _warn_own_georeference(self, fmt, scan_path, feedback):
        """A sidecar cannot hide the scan's own georeference (a world file, GeoTIFF tags): say so.
        (The VRT and the GeoTIFF drop it, core/files/raster.py.)"""
        from ..core.files import georeference

        own = [g for g in georeference(scan_path) if g != "RPCs"] if fmt in ("rpb", "rpctxt") else []
        if own:
            feedback.pushWarning(
                tr("The scan carries its own georeference: ")
                + ", ".join(own)
                + tr(
                    ". QGIS and gdalwarp without -rpc place the scan by it, not by the RPCs beside it "
                    "(Orthorectify uses the RPCs): write the VRT (the default) or the GeoTIFF instead."
                )
            )

    def _write(self, fmt, rpc, scan_path, output, overwrite, solution, project_path=None):
        """Write the RPC (core.rpc.io); returns the raster path GDAL should open to see it.
        A VRT made for a project file carries core.files.paths.PROJECT_KEY (whose VRT it is)."""
        from ..core import files
        from ..core import rpc as core_rpc

        settings = solution.project.settings
        if solution.heights == "ellipsoidal" and settings.geoid_grid:
            mode = core_rpc.HeightMode("ellipsoidal", settings.geoid_grid)
        elif solution.heights == "ellipsoidal":
            # no geoid grid: the GCP heights were ellipsoidal as given (project-format.md)
            mode = core_rpc.HeightMode("ellipsoidal", vertical_datum="ellipsoidal (GCP heights)", native=True)
        else:
            mode = core_rpc.HeightMode("consistent")
        if fmt == "vrt":
            extra = {files.PROJECT_KEY: files.project_marker(output, project_path)} if project_path else None
            return core_rpc.write_vrt(
                scan_path, rpc, out_path=output, height_mode=mode, overwrite=overwrite, extra_metadata=extra
            )
        if fmt == "gtiff":
            return core_rpc.write_geotiff(
                scan_path, rpc, out_path=output, height_mode=mode, overwrite=overwrite
            )
        if fmt == "rpb":
            core_rpc.write_rpb(scan_path, rpc, overwrite=overwrite)
        else:
            core_rpc.write_rpc_txt(scan_path, rpc, overwrite=overwrite)
        return scan_path

    def _gdal_check(self, raster_path, solution, height_range):
        """Reopen the written raster with GDAL's RPC transformer (core.rpc.io.verify_with_gdal):
        max px deviation from the rigorous model at 400 pixels on 10 heights, and how many."""
        from ..core import rpc as core_rpc

        v = core_rpc.verify_with_gdal(
            raster_path, solution.sensor(), height_range, n_points=400, inverse=False
        )
        return v["max_px"], v["n"]

    def _check_paths(self, parameters, context, project, project_path, fmt, target, html, json_, svg):
        """core.files.paths.check_outputs before anything is written: the RPC file, the reports and the
        residual SVG against every input (project and its .bak, the scan and every file GDAL reads
        for it, the DEMs, the camera, fiducial and GCP files) and each other."""
        from ..core import files

        dem = self.raster_parameter(parameters, self.DEM, context)
        inputs = [("PROJECT", project_path), ("PROJECT backup", project_path and project_path + ".bak")]
        scan = project.image.path
        sidecar = fmt in ("rpb", "rpctxt")
        # a sidecar being replaced (with OVERWRITE) is a file GDAL reads for the scan: not an input
        inputs += [
            ("scan", f) for f in files.raster_files(scan) if not (sidecar and files.same_file(f, target))
        ]
        inputs += [
            ("DEM", dem.source() if dem is not None else None),
            ("project DEM", project.settings.dem),
        ]
        for key in (self.CAMERA, self.FIDUCIALS, self.GCPS):
            if not project_path:
                inputs.append((key, self.parameterAsFile(parameters, key, context)))
        outputs = [("OUTPUT", target), ("REPORT_HTML", html), ("REPORT_JSON", json_), ("residual SVG", svg)]
        try:
            files.check_outputs(outputs, inputs, rasters=("DEM", "project DEM"))
        except OrientationError as exc:
            raise QgsProcessingException(str(exc)) from exc

    # ------------------------------------------------------------------ run
    def processAlgorithm(self, parameters, context, feedback):
        from ..core import report as rp
        from ..core.project import format_orientation_report, orientation_report, solve_project

        steps = QgsProcessingMultiStepFeedback(5, feedback)
        method = METHODS[self.parameterAsEnum(parameters, self.METHOD, context)]
        order = self.parameterAsEnum(parameters, self.ORDER, context) + 1
        fmt = FORMATS[self.parameterAsEnum(parameters, self.FORMAT, context)]
        use_distortion = self.parameterAsBool(parameters, self.USE_DISTORTION, context)
        overwrite = self.parameterAsBool(parameters, self.OVERWRITE, context)
        beside, load_into = default_destination(parameters.get(self.OUTPUT))
        output = None if beside else self.parameterAsOutputLayer(parameters, self.OUTPUT, context)
        registered = output
        written = None
        try:
            steps.setCurrentStep(0)
            steps.pushInfo(tr("Solving interior and exterior orientation…"))
            project, project_path = self._load_project(parameters, context, feedback)
            project.settings.use_distortion = use_distortion
            apply_geometry_choices(self, parameters, context, project.settings)
            scan_path = project.image.path
            _check_scan_size(project, scan_path)
            wrong = self._wrong_extension(parameters, context)
            if wrong:  # a caller that skipped checkParameterValues: still nothing written
                raise QgsProcessingException(wrong)
            if output and fmt == "vrt" and not output.lower().endswith(".vrt"):
                output = output + ".vrt"  # no extension: the default one, as QGIS adds it
            if output and fmt == "gtiff" and not output.lower().endswith((".tif", ".tiff")):
                named, output = output, os.path.splitext(output)[0] + ".tif"
                if os.path.splitext(named)[1]:  # no extension: the default one, no surprise
                    steps.pushWarning(
                        tr("The format is GeoTIFF: the output is written as {written}, not {named}.").format(
                            written=output, named=named
                        )
                    )
            if output and not os.path.isdir(os.path.dirname(os.path.abspath(output))):
                raise QgsProcessingException(
                    tr("The output folder does not exist: ") + os.path.dirname(os.path.abspath(output))
                )
            output, target, base = _output_paths(fmt, output, scan_path, project_path)
            html_path = (
                self.parameterAsFileOutput(parameters, self.REPORT_HTML, context) or base + "_report.html"
            )
            json_path = (
                self.parameterAsFileOutput(parameters, self.REPORT_JSON, context) or base + "_report.json"
            )
            svg_path = os.path.splitext(html_path)[0] + "_residuals.svg"
            self._check_paths(
                parameters, context, project, project_path, fmt, target, html_path, json_path, svg_path
            )
            solution = solve_project(project)
            steps.pushInfo(format_orientation_report(solution))
            if solution.frame_warning:
                steps.pushWarning(solution.frame_warning)
            _stop_if_cancelled(feedback)
            steps.setCurrentStep(1)
            height_range = self._height_range(parameters, context, solution, feedback)
            _stop_if_cancelled(feedback)
            steps.pushInfo(tr("Fitting the RPC…"))
            lam = parameters.get(self.REGULARIZATION)
            lam = (
                None
                if lam in (None, "")
                else self.parameterAsDouble(parameters, self.REGULARIZATION, context)
            )
            if lam is not None and not (math.isfinite(lam) and lam >= 0.0):
                raise QgsProcessingException(tr("The regularization λ must be a finite number ≥ 0."))
            fit = self._fit(method, order, solution, height_range, feedback, lam)
            steps.pushInfo(fit.summary())
            if method == "terrain" and not fit.max_px <= (MAX_REGULARIZED_FIT_PX if lam else math.inf):
                raise QgsProcessingException(
                    tr(
                        "With the regularization λ = {lam} the RPC misses the rigorous model by {mx} px on "
                        "the check grid (more than {limit} px), so nothing was written: lower λ, or leave "
                        "REGULARIZATION empty for the automatic choice."
                    ).format(lam=f"{lam:g}", mx=f"{fit.max_px:.3g}", limit=f"{MAX_REGULARIZED_FIT_PX:g}")
                )
            _stop_if_cancelled(feedback)
            steps.setCurrentStep(2)
            steps.pushInfo(tr("Writing the RPC…"))
            self._warn_own_georeference(fmt, scan_path, feedback)
            new_output = fmt in ("vrt", "gtiff") and not os.path.lexists(target)
            raster = self._write(fmt, fit.rpc, scan_path, output, overwrite, solution, project_path)
            written = raster if new_output else None
            steps.setCurrentStep(3)
            gdal_max, gdal_n = self._gdal_check(raster, solution, height_range)
            steps.pushInfo(
                f"Written RPC through GDAL vs rigorous model: max {gdal_max:.5f} px at {gdal_n} points"
            )
            steps.setCurrentStep(4)
            report = rp.report_from_orientation(orientation_report(solution), project)
            report["image"]["path"] = scan_path
            rp.add_rpc_fit(report, fit, height_range, use_distortion)
            report["rpc"]["gdal_check"] = {"max_px": gdal_max, "points": gdal_n}
            report["rpc"]["height_mode"] = solution.heights
            rp.add_rpc_residuals(report, fit.rpc, solution.frame, solution.gcps, crs=solution.object_crs)
            report["outputs"]["raster"] = raster
        except (OrientationError, QgsProcessingException) as exc:
            if written is not None:  # a new output of this run that failed its check: no half result
                _remove_quietly(written)
            if isinstance(exc, QgsProcessingException):
                raise
            raise QgsProcessingException(str(exc)) from exc
        try:
            rp.write_report(report, json_path, html_path, svg_path)
        except OSError as exc:
            raise QgsProcessingException(tr("Cannot write the report: ") + str(exc)) from exc
        load_written(context, registered, raster, load_into)
        steps.pushInfo(rp.format_accuracy_table(report))
        steps.setProgress(100)
        acc = report["accuracy"]
        return {
            self.OUTPUT: raster,
            self.REPORT_HTML: html_path,
            self.REPORT_JSON: json_path,
            "RIGOROUS_RMS_M": (acc.get("rigorous") or {}).get("rms_m"),
            "RPC_RMS_M": (acc.get("rpc") or {}).get("rms_m"),
            "CHECK_GRID_RMS_PX": fit.rms_px,
            "CHECK_GRID_MAX_PX": fit.max_px,
            "GDAL_MAX_PX": gdal_max,
            "GSD_M": (report.get("scale") or {}).get("gsd_m"),
            "HEIGHT_MODE": solution.heights,
        }


def _output_paths(fmt: str, output: str | None, scan_path: str, project_path: str | None):
    """(raster output or None, the file written, the reports' base path without extension).

    Defaults: the scan's base name in the project file's folder (the raw scan's folder
    without a project) — never another folder because the project's image.path points
    there; a sidecar must lie beside the scan (GDAL looks for it there)."""
    from ..core import rpc as core_rpc

    folder = os.path.dirname(os.path.abspath(project_path or scan_path))
    stem = os.path.join(folder, os.path.splitext(os.path.basename(scan_path))[0])
    if fmt in ("vrt", "gtiff"):
        output = output or stem + (".vrt" if fmt == "vrt" else "_rpc.tif")
        return output, output, os.path.splitext(output)[0]
    target = core_rpc.rpb_path(scan_path) if fmt == "rpb" else core_rpc.rpc_txt_path(scan_path)
    return None, target, stem


def _stop_if_cancelled(feedback) -> None:
    """A cancel before the RPC is written stops the run with nothing written (a message, not an
    empty success: the dock and the Toolbox then say that it was cancelled)."""
    if feedback.isCanceled():
        raise QgsProcessingException(
            tr("Cancelled: no RPC raster was written (the output path is untouched).")
        )


def _remove_quietly(path: str) -> None:
    try:
        os.remove(path)
    except OSError:
        pass


def _dem_range_over_footprint(ds, solution):
    """(min, max) DEM height (m) over the photo's footprint at the mean GCP height, +10 % each side.

    None when the DEM has no valid cell there.
    """
    from osgeo import osr

    photo = solution.photo
    w, h = float(photo.width), float(photo.height)
    t = np.linspace(0.0, 1.0, 9)
    cols = np.concatenate([t * w, t * w, np.zeros(9), np.full(9, w)])
    rows = np.concatenate([np.zeros(9), np.full(9, h), t * h, t * h])
    z = float(np.mean([g.z for g in solution.gcps if g.z is not None]))
    x, y = photo.pixel_to_ground(cols, rows, z)
    lon, lat, _ = solution.frame.to_geodetic(x, y, np.full(x.shape, z))
    wgs = osr.SpatialReference()
    wgs.ImportFromEPSG(4326)
    wgs.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    dst = ds.GetSpatialRef()
    if dst is None:
        return None
    dst.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    ct = osr.CoordinateTransformation(wgs, dst)
    pts = np.array([ct.TransformPoint(float(a), float(b))[:2] for a, b in zip(lon, lat) if np.isfinite(a)])
    if pts.size == 0:
        return None
    gt = ds.GetGeoTransform()
    inv = np.linalg.inv(np.array([[gt[1], gt[2]], [gt[4], gt[5]]]))
    pix = (pts - [gt[0], gt[3]]) @ inv.T
    lo_c, hi_c = pix[:, 0].min(), pix[:, 0].max()
    lo_r, hi_r = pix[:, 1].min(), pix[:, 1].max()
    mc, mr = 0.1 * (hi_c - lo_c), 0.1 * (hi_r - lo_r)
    c0 = int(max(0, np.floor(lo_c - mc)))
    r0 = int(max(0, np.floor(lo_r - mr)))
    c1 = int(min(ds.RasterXSize, np.ceil(hi_c + mc)))
    r1 = int(min(ds.RasterYSize, np.ceil(hi_r + mr)))
    if c1 <= c0 or r1 <= r0:
        return None
    band = ds.GetRasterBand(1)
    a = band.ReadAsArray(c0, r0, c1 - c0, r1 - r0).astype(float)
    nodata = band.GetNoDataValue()
    ok = np.isfinite(a) if nodata is None else (np.isfinite(a) & (a != nodata))
    if not ok.any():
        return None
    return float(a[ok].min()), float(a[ok].max())
