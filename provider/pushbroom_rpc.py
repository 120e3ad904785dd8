"""Processing algorithm `rpcortho:pushbroomrpc`: push-broom metadata (LOS model) → RPCs + validation report.

Reads the scene metadata (docs/pushbroom-format.md) into the line-of-sight model (core.pushbroom.model),
fits the forward RPC (core.rpc.fit, terrain-independent, image-side grid × height layers) and the
reverse RPC (core.rpc.reverse), writes the forward RPC as a VRT beside the raw scene or as an RPB
sidecar (also without the raster, for a raster to be given later), reopens what was written with
GDAL's RPC transformer, and writes the published-style validation table as JSON and HTML.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile

import numpy as np
from qgis.core import (
    QgsProcessingAlgorithm,
    QgsProcessingException,
    QgsProcessingOutputNumber,
    QgsProcessingParameterBoolean,
    QgsProcessingParameterEnum,
    QgsProcessingParameterFile,
    QgsProcessingParameterFileDestination,
    QgsProcessingParameterNumber,
    QgsProcessingParameterRasterLayer,
)
from qgis.PyQt.QtCore import QCoreApplication

from ..core import OrientationError
from .rasters import MainThreadRasters

FORMATS = ("vrt", "rpb")


def tr(text: str) -> str:
    return QCoreApplication.translate("PushbroomRpc", text)


def _write_vrt(rpc, raster_path: str, vrt_path: str, overwrite: bool) -> str:
    """core.rpc.io's VRT writer; the LOS heights are WGS84 ellipsoidal, said in the VRT's metadata."""
    from ..core import rpc as core_rpc

    mode = core_rpc.HeightMode("ellipsoidal", vertical_datum="WGS84 ellipsoid (push-broom LOS)", native=True)
    return core_rpc.write_vrt(raster_path, rpc, out_path=vrt_path, height_mode=mode, overwrite=overwrite)


def _gdal_validation(raster_for_gdal: str, points) -> dict:
    """Line/sample differences of GDAL's RPC transformer on the written file against the LOS (px)."""
    from osgeo import gdal

    from ..core.rpc import difference_stats

    ds = gdal.Open(raster_for_gdal)
    if ds is None or not ds.GetMetadata("RPC"):
        raise QgsProcessingException(tr("GDAL finds no RPC in the written file: ") + raster_for_gdal)
    col, row, h, lon, lat = points
    dc, dr = [], []
    for hh in np.unique(h):
        sel = h == hh
        tr_ = gdal.Transformer(ds, None, ["METHOD=RPC", f"RPC_HEIGHT={float(hh)!r}"])
        out, ok = tr_.TransformPoints(1, np.c_[lon[sel], lat[sel], np.zeros(sel.sum())].tolist())
        out = np.array(out)
        good = np.array(ok, bool)
        dc.append(out[good, 0] - col[sel][good])
        dr.append(out[good, 1] - row[sel][good])
    dc, dr = np.concatenate(dc), np.concatenate(dr)
    return {"n": int(dc.size), "unit": "px", "line": difference_stats(dr), "sample": difference_stats(dc)}


def _check_paths(output: str, json_path: str, html_path: str, metadata: str, raster: str | None) -> None:
    """core.files.paths.check_outputs before anything is written: the RPC file and both reports against
    the metadata, the scene and every file GDAL reads for it (an RPB beside the scene that this
    run replaces, with OVERWRITE, excepted) and each other."""
    from ..core import files

    inputs = [("METADATA", metadata)]
    if raster:
        inputs += [
            ("RASTER", f)
            for f in files.raster_files(raster)
            if not (output.lower().endswith(".rpb") and files.same_file(f, output))
        ]
    outputs = [("OUTPUT", output), ("REPORT_JSON", json_path), ("REPORT_HTML", html_path)]
    try:
        files.check_outputs(outputs, inputs)
    except OrientationError as exc:
        raise QgsProcessingException(str(exc)) from exc


class PushbroomRpcAlgorithm(MainThreadRasters, QgsProcessingAlgorithm):
    METADATA = "METADATA"
    RASTER = "RASTER"
    FORMAT = "FORMAT"
    OUTPUT = "OUTPUT"
    HEIGHT_MIN = "HEIGHT_MIN"
    HEIGHT_MAX = "HEIGHT_MAX"
    ORDER = "ORDER"
    OVERWRITE = "OVERWRITE"
    REPORT_JSON = "REPORT_JSON"
    REPORT_HTML = "REPORT_HTML"
    RASTER_PARAMETERS = (RASTER,)  # resolved in the main thread (provider/rasters.py)

    def name(self) -> str:
        return "pushbroomrpc"

    def displayName(self) -> str:
        return tr("Generate RPC from push-broom metadata")

    def group(self) -> str:
        return tr("Push-broom satellites")

    def groupId(self) -> str:
        return "pushbroom"

    def shortHelpString(self) -> str:
        return tr(
            "Builds the line-of-sight model of a push-broom scene (IRS-1C/1D LISS-III and PAN, "
            "SPOT 1–4 …) from its ephemeris, attitude and sensor geometry (JSON, see "
            "docs/pushbroom-format.md), fits forward RPCs (ground → image) and reverse RPCs "
            "(image → ground), writes the forward RPCs as a VRT beside the raw scene (or an RPB "
            "sidecar, also for a raster to be given later) and a validation report: mean, RMSE and "
            "max of the line and sample differences between the RPC and the LOS model at "
            "independent check points, the reverse RPC's error in metres, and the same check "
            "through GDAL's RPC transformer on the written file. The Orthorectify algorithm or "
            "gdalwarp -rpc then works on the VRT."
        )

    def createInstance(self):
        return PushbroomRpcAlgorithm()

    def initAlgorithm(self, config=None):
        def add(param, help_text):
            param.setHelp(help_text)
            self.addParameter(param)

        add(
            QgsProcessingParameterFile(self.METADATA, tr("Push-broom metadata (JSON)"), extension="json"),
            tr("Scene metadata: image size, timing (UTC epoch), sensor, ephemeris (ECI) and attitude."),
        )
        add(
            QgsProcessingParameterRasterLayer(self.RASTER, tr("Raw scene raster"), optional=True),
            tr(
                "The raw (level-0/1A) scene, lines in time order. Optional for an RPB: without it, "
                "give the RPB's file name (the future raster's base name + .RPB)."
            ),
        )
        add(
            QgsProcessingParameterEnum(
                self.FORMAT,
                tr("RPC output format"),
                options=[tr("VRT beside the raster (recommended)"), tr("RPB sidecar")],
                defaultValue=0,
            ),
            tr("A VRT needs the raster; an RPB can be written for a raster to be given later."),
        )
        add(
            QgsProcessingParameterFileDestination(
                self.OUTPUT, tr("RPC file"), fileFilter="VRT (*.vrt);;RPB (*.RPB)", optional=True
            ),
            tr("Default: beside the raster with its base name (.vrt or .RPB). Required without a raster."),
        )
        add(
            QgsProcessingParameterNumber(
                self.HEIGHT_MIN, tr("Lowest terrain height (m)"), QgsProcessingParameterNumber.Double, -100.0
            ),
            tr("Lowest ellipsoidal height of the terrain in the scene (m); the fit adds a margin."),
        )
        add(
            QgsProcessingParameterNumber(
                self.HEIGHT_MAX, tr("Highest terrain height (m)"), QgsProcessingParameterNumber.Double, 1500.0
            ),
            tr("Highest ellipsoidal height of the terrain in the scene (m)."),
        )
        add(
            QgsProcessingParameterEnum(self.ORDER, tr("RPC order"), options=["1", "2", "3"], defaultValue=2),
            tr("Polynomial order (3 = full RPC00B); the report shows what each order achieves."),
        )
        add(
            QgsProcessingParameterBoolean(self.OVERWRITE, tr("Overwrite an existing RPC file"), False),
            tr("If off, an existing VRT/RPB of the same name is an error and is left untouched."),
        )
        add(
            QgsProcessingParameterFileDestination(
                self.REPORT_JSON, tr("Validation report (JSON)"), fileFilter="JSON (*.json)", optional=True
            ),
            tr("Default: beside the RPC file, <name>_pushbroom_report.json."),
        )
        add(
            QgsProcessingParameterFileDestination(
                self.REPORT_HTML, tr("Validation report (HTML)"), fileFilter="HTML (*.html)", optional=True
            ),
            tr("Default: beside the RPC file, <name>_pushbroom_report.html."),
        )
        for key, label in (
            ("LINE_RMSE_PX", tr("Forward RPC − LOS, line RMSE (px)")),
            ("SAMPLE_RMSE_PX", tr("Forward RPC − LOS, sample RMSE (px)")),
            ("LINE_MAX_PX", tr("Forward RPC − LOS, line max (px)")),
            ("SAMPLE_MAX_PX", tr("Forward RPC − LOS, sample max (px)")),
            ("REVERSE_RMSE_M", tr("Reverse RPC − LOS, horizontal RMSE (m)")),
            ("GDAL_MAX_PX", tr("Written RPC via GDAL − LOS, max line/sample (px)")),
        ):
            self.addOutput(QgsProcessingOutputNumber(key, label))

    def processAlgorithm(self, parameters, context, feedback):
        from ..core.files import raster_size, write_atomically
        from ..core.pushbroom import read_pushbroom
        from ..core.rpc import check_points, fit_and_validate, rpb_path, validation_html

        fmt = FORMATS[self.parameterAsEnum(parameters, self.FORMAT, context)]
        order = self.parameterAsEnum(parameters, self.ORDER, context) + 1
        h_lo = self.parameterAsDouble(parameters, self.HEIGHT_MIN, context)
        h_hi = self.parameterAsDouble(parameters, self.HEIGHT_MAX, context)
        overwrite = self.parameterAsBool(parameters, self.OVERWRITE, context)
        layer = self.raster_parameter(parameters, self.RASTER, context)
        raster = layer.source() if layer is not None else None
        output = self.parameterAsFileOutput(parameters, self.OUTPUT, context)
        if not h_hi > h_lo:
            raise QgsProcessingException(tr("The highest terrain height must exceed the lowest."))
        if raster is None and fmt == "vrt":
            raise QgsProcessingException(
                tr("A VRT wraps the raster: give the raw scene raster, or choose the RPB format.")
            )
        ext = ".vrt" if fmt == "vrt" else ".RPB"
        if not output or output.startswith("memory:"):
            if raster is None:
                raise QgsProcessingException(tr("Without a raster, give the RPB file name (RPC file)."))
            output = os.path.splitext(raster)[0] + ext
        elif not output.lower().endswith(ext.lower()):
            output = os.path.splitext(output)[0] + ext
        if raster is not None and os.path.abspath(output) == os.path.abspath(raster):
            raise QgsProcessingException(tr("The RPC file would replace the raster; choose another name."))
        if os.path.exists(output) and not overwrite:
            raise QgsProcessingException(
                tr("The RPC file exists and overwriting is off: ") + output + tr(" — choose another name.")
            )
        if not os.path.isdir(os.path.dirname(os.path.abspath(output))):
            raise QgsProcessingException(tr("The output folder does not exist: ") + output)
        base = os.path.splitext(output)[0] + "_pushbroom_report"
        json_path = self.parameterAsFileOutput(parameters, self.REPORT_JSON, context) or base + ".json"
        html_path = self.parameterAsFileOutput(parameters, self.REPORT_HTML, context) or base + ".html"
        metadata_path = self.parameterAsFile(parameters, self.METADATA, context)
        _check_paths(output, json_path, html_path, metadata_path, raster)

        try:
            feedback.pushInfo(tr("Reading the push-broom metadata…"))
            model = read_pushbroom(metadata_path)
            # GDAL's size: QGIS warps a raster with GCPs, RPCs or a rotated geotransform on the fly
            size = raster_size(raster) if layer is not None else None
            if size is not None and size != (model.width, model.height):
                raise QgsProcessingException(
                    tr("The raster's size does not match the metadata's image size: ")
                    + f"{size[0]} × {size[1]} px vs {model.width} × {model.height} px"
                )
            feedback.setProgress(10)
            feedback.pushInfo(tr("Fitting forward and reverse RPCs to the line-of-sight model…"))
            result = fit_and_validate(model, (h_lo, h_hi), order=order)
            if feedback.isCanceled():
                return {}
            feedback.setProgress(60)
            rpc = result["rpc_fit"].rpc
            md = rpc.to_gdal_metadata()
            feedback.pushInfo(tr("Writing the RPC file…"))
            if fmt == "vrt":
                output = _write_vrt(rpc, raster, output, overwrite)
                gdal_target = output
            elif raster is not None and os.path.abspath(output) == rpb_path(raster):
                from ..core import rpc as core_rpc

                output = core_rpc.write_rpb(raster, rpc, overwrite=overwrite)
                gdal_target = raster
            else:  # an RPB for a raster to be given later (or under another name)
                from ..core import rpc as core_rpc

                output = core_rpc.write_rpb_file(rpc, output, overwrite=overwrite)
                gdal_target = None
            feedback.setProgress(75)
            feedback.pushInfo(tr("Checking the written RPC with GDAL's RPC transformer…"))
            pts = check_points(model, (h_lo, h_hi), grid=(20, 20, 4))
            if gdal_target is not None:
                gdal_table = _gdal_validation(gdal_target, pts)
            else:
                gdal_table = self._validate_rpb(output, model, pts)
        except OrientationError as exc:
            raise QgsProcessingException(str(exc)) from exc
        report = result["report"]
        report["gdal"] = gdal_table
        report["scene"] = {"name": model.name, "width_px": model.width, "height_px": model.height}
        report["outputs"] = {"rpc_file": output, "format": fmt, "raster": raster}
        report["reverse_rpc"] = result["reverse"].to_dict()
        report["forward_rpc"] = md
        try:  # atomically, with the writer of the orientation project and the frame reports
            write_atomically(json_path, json.dumps(report, indent=1).encode("utf-8"))
            write_atomically(html_path, validation_html(report).encode("utf-8"))
        except OSError as exc:
            raise QgsProcessingException(tr("Cannot write the report: ") + str(exc)) from exc
        fw, rv = report["forward"], report["reverse"]
        for name, table, unit in (("RPC − LOS", fw, "px"), ("GDAL − LOS", gdal_table, "px")):
            for axis in ("line", "sample"):
                s = table[axis]
                feedback.pushInfo(
                    f"{name} {axis}: mean {s['mean']:.6f} {unit}, RMSE {s['rmse']:.6f} {unit}, "
                    f"max {s['max']:.6f} {unit} ({table['n']} check points)"
                )
        feedback.pushInfo(
            f"Reverse RPC − LOS horizontal: RMSE {rv['horizontal']['rmse']:.4f} m, "
            f"max {rv['horizontal']['max']:.4f} m"
        )
        feedback.setProgress(100)
        return {
            self.OUTPUT: output,
            self.REPORT_JSON: json_path,
            self.REPORT_HTML: html_path,
            "LINE_RMSE_PX": fw["line"]["rmse"],
            "SAMPLE_RMSE_PX": fw["sample"]["rmse"],
            "LINE_MAX_PX": fw["line"]["max"],
            "SAMPLE_MAX_PX": fw["sample"]["max"],
            "REVERSE_RMSE_M": rv["horizontal"]["rmse"],
            "GDAL_MAX_PX": max(gdal_table["line"]["max"], gdal_table["sample"]["max"]),
        }

    @staticmethod
    def _validate_rpb(rpb_path, model, pts) -> dict:
        """GDAL reads an RPB beside a raster of the same base name: a sparse stand-in raster does."""
        from osgeo import gdal

        with tempfile.TemporaryDirectory() as tmp:
            tif = os.path.join(tmp, "scene.tif")
            ds = gdal.GetDriverByName("GTiff").Create(
                tif, model.width, model.height, 1, gdal.GDT_Byte, ["SPARSE_OK=TRUE"]
            )
            del ds  # closes the file
            shutil.copyfile(rpb_path, os.path.join(tmp, "scene.RPB"))
            return _gdal_validation(tif, pts)
