"""Write and read RPCs the ways GDAL reads them (method.md §6–7), through the GDAL API.

Writers (every one writes to a temporary file in the target folder —
``.<name>.<pid>-<random>…``, core.files.tempfiles — checks it by reopening it with GDAL and renames
it only then, so a failure (a full disk) or a kill never leaves a partial file at the final
path and an existing file there is only ever replaced by a complete one; temporary files of an
earlier killed run are removed first; none overwrites an existing file unless
``overwrite=True``; GDAL failures raise RpcError whatever ``gdal.GetUseExceptions()``):

* `write_vrt` — a VRT beside the raw scan, same base name (``photo.tif`` →
  ``photo.vrt``), source path relative to the VRT, the RPCs in
  ``<Metadata domain="RPC">`` (``SetMetadata(dict, "RPC")``) and the height mode in the
  default domain (`HEIGHT_MODE_KEY`, `GEOID_GRID_KEY`, `VERTICAL_DATUM_KEY`,
  `HEIGHTS_NATIVE_KEY`);
* `write_rpb` — ``photo.RPB`` beside the scan (GDAL's own RPB writer);
* `write_rpc_txt` — ``photo_RPC.TXT`` beside the scan (GDAL's own writer);
* `write_rpb_file` — an ``.RPB`` at any path, without a scan (e.g. push-broom RPCs for a
  raster to be given later);
* `write_geotiff` — a GeoTIFF copy of the scan with the RPCs in its TIFF RPC tag
  (``photo_rpc.tif`` by default) and the height mode in its GDAL metadata.

The VRT and the GeoTIFF carry no geotransform, SRS, GCPs or geolocation arrays, whatever
the scan has (a world file, GeoTIFF tags, an ``.aux.xml``: core/files/raster.py): with both RPCs
and a geotransform, GDAL's transformer, ``gdalwarp`` without ``-rpc`` and QGIS would use the
geotransform.  The sidecars cannot change that: a scan with its own georeference keeps it
beside an .RPB or _RPC.TXT (``gdalwarp -rpc`` still uses the RPCs).

Sidecars (.RPB, _RPC.TXT) are read by GDAL's GTiff driver (and a few others); the VRT
works whatever the scan's format.  Readers: `read_rpc` (any GDAL dataset) and
`read_height_mode`; `verify_with_gdal` compares GDAL's RPC transformer with the
rigorous model.

Heights (method.md §6): GDAL treats RPC heights as ellipsoidal.  ``"consistent"``
mode: GCP heights and DEM in the same vertical datum, DEM CRS not compound (no vertical
shift by GDAL).  ``"ellipsoidal"`` mode: GCP heights converted to ellipsoidal with a
geoid grid (e.g. ``egm96_15.gtx``), or natively ellipsoidal (``native=True``, e.g. a
push-broom line-of-sight model); the DEM must then be declared with its vertical CRS.
"""

from __future__ import annotations

import os
import shutil
from typing import Union

import numpy as np
from osgeo import gdal

from ..errors import RpcError
from ..files.gdal_errors import GdalErrors, check_tiff_blocks, disk_hint
from ..files.raster import pixel_space_vrt_xml, strip_georeference
from ..files.tempfiles import fsync_path, remove_stale, temp_path
from .height_mode import (
    GEOID_GRID_KEY,
    HEIGHT_MODE_KEY,
    HEIGHT_MODES,
    HEIGHTS_NATIVE_KEY,
    VERTICAL_DATUM_KEY,
    HeightMode,
)
from .model import RpcModel

__all__ = [
    "GEOID_GRID_KEY",
    "HEIGHTS_NATIVE_KEY",
    "HEIGHT_MODES",
    "HEIGHT_MODE_KEY",
    "VERTICAL_DATUM_KEY",
    "HeightMode",
    "read_height_mode",
    "read_rpc",
    "rpb_path",
    "rpc_txt_path",
    "verify_with_gdal",
    "vrt_path",
    "writable_alternative",
    "write_geotiff",
    "write_rpb",
    "write_rpb_file",
    "write_rpc",
    "write_rpc_txt",
    "write_vrt",
]

# ----------------------------------------------------------------------------------------
# paths


def _base(scan_path: str) -> str:
    return os.path.splitext(os.path.abspath(scan_path))[0]


def vrt_path(scan_path: str) -> str:
    """``photo.tif`` → ``photo.vrt`` beside it."""
    return _base(scan_path) + ".vrt"


def rpb_path(scan_path: str) -> str:
    """``photo.tif`` → ``photo.RPB`` beside it (the name GDAL looks for)."""
    return _base(scan_path) + ".RPB"


def rpc_txt_path(scan_path: str) -> str:
    """``photo.tif`` → ``photo_RPC.TXT`` beside it (the name GDAL looks for)."""
    return _base(scan_path) + "_RPC.TXT"


def writable_alternative(scan_path: str, project_path: str | None = None) -> str:
    """A folder where outputs for a read-only scan can go: the project file's folder if
    writable, else ``~/RPC Ortho``."""
    if project_path:
        d = os.path.dirname(os.path.abspath(project_path))
        if os.path.isdir(d) and _dir_writable(d):
            return d
    return os.path.join(os.path.expanduser("~"), "RPC Ortho")


def _dir_writable(directory: str) -> bool:
    return os.access(directory, os.W_OK | os.X_OK)


def _check_scan(scan_path: str) -> str:
    scan_path = os.fspath(scan_path)
    if not os.path.isfile(scan_path):
        raise RpcError(f"The scan {scan_path!r} does not exist; choose the raw scan file.")
    return os.path.abspath(scan_path)


def _prepare_target(target: str, overwrite: bool, scan_path: str, what: str, project_path=None) -> str:
    target = os.path.abspath(target)
    directory = os.path.dirname(target)
    if os.path.exists(target) and not overwrite:
        raise RpcError(
            f"{target} already exists; it was left untouched. Delete it, choose another name, "
            "or ask to overwrite it."
        )
    if not os.path.isdir(directory):
        raise RpcError(f"The folder {directory} does not exist; create it or choose another output.")
    if not _dir_writable(directory):
        alt = writable_alternative(scan_path, project_path)
        hint = (
            f"write a VRT into a writable folder instead, e.g. {alt}"
            if what in ("RPB", "_RPC.TXT")
            else f"choose a writable folder, e.g. {alt}"
        )
        raise RpcError(f"Cannot write the {what} into {directory}: the folder is read-only; {hint}.")
    return target


def _tempdir(target: str, scan_path: str, what: str, project_path=None) -> str:
    """A temporary folder beside ``target`` (core.files.tempfiles name), for GDAL writers that put
    side files next to what they write."""
    directory = os.path.dirname(target)
    path = temp_path(target, ".d")
    try:
        os.mkdir(path)
        return path
    except OSError as exc:
        alt = writable_alternative(scan_path, project_path)
        raise RpcError(
            f"Cannot write the {what} into {directory} ({exc.strerror}); "
            f"choose a writable folder, e.g. {alt}."
        ) from exc


def _gdal(fn, *args, what: str, **kw):
    """Call a GDAL function whether or not gdal.UseExceptions() is on; None/errors → RpcError."""
    try:
        out = fn(*args, **kw)
    except RuntimeError as exc:
        raise RpcError(f"{what}: {exc}{disk_hint(str(exc))}.") from exc
    if out is None:
        msg = gdal.GetLastErrorMsg() or "unknown GDAL error"
        raise RpcError(f"{what}: {msg}{disk_hint(msg)}.")
    return out


def _open(path_or_ds) -> gdal.Dataset:
    if isinstance(path_or_ds, gdal.Dataset):
        return path_or_ds
    return _gdal(gdal.Open, os.fspath(path_or_ds), what=f"GDAL cannot open {os.fspath(path_or_ds)!r}")


def _same_rpc(seen: RpcModel | None, rpc: RpcModel) -> bool:
    return seen is not None and all(
        np.allclose(getattr(seen, a), getattr(rpc, a), rtol=1e-12, atol=0.0)
        for a in (
            "line_off",
            "samp_off",
            "lat_off",
            "long_off",
            "line_num",
            "samp_num",
            "line_den",
            "samp_den",
        )
    )


def _check_written(path: str, rpc: RpcModel, target: str, what: str, size: tuple[int, int] | None) -> None:
    """Reopen a written temporary file with GDAL before it is renamed onto ``target``: it must
    open, have ``size`` (pixels; a read of its last pixel must work) and carry exactly these
    RPCs; RpcError otherwise."""
    incomplete = _INCOMPLETE
    with GdalErrors(f"Writing the {what}", target, hint=incomplete) as g:
        ds = g.check(gdal.Open(path))
        md = ds.GetMetadata("RPC") or {}
        if size is not None:
            if (ds.RasterXSize, ds.RasterYSize) != tuple(size):
                raise RpcError(
                    f"Writing the {what} failed: GDAL reads {ds.RasterXSize} × {ds.RasterYSize} px "
                    f"instead of {size[0]} × {size[1]} px ({target})."
                )
            band = ds.GetRasterBand(1)
            g.check(band.ReadRaster(ds.RasterXSize - 1, ds.RasterYSize - 1, 1, 1, buf_type=gdal.GDT_Byte))
        ds = None
        g.raise_if_failed()
    try:
        seen = RpcModel.from_gdal_metadata(md) if md else None
    except RpcError:
        seen = None
    if not _same_rpc(seen, rpc):
        raise RpcError(
            f"Writing the {what} failed: GDAL does not read the RPCs back from it; {incomplete} ({target})."
        )


_INCOMPLETE = (
    "the written file is incomplete or unreadable; the disk may be full: free some space or "
    "choose another folder"
)


def _scan_size(scan_path: str) -> tuple[int, int]:
    ds = _open(scan_path)
    size = (ds.RasterXSize, ds.RasterYSize)
    ds = None
    return size


def _replace(tmp: str, target: str, what: str) -> None:
    """fsync the complete temporary file and rename it onto ``target``."""
    fsync_path(tmp)
    try:
        os.replace(tmp, target)
    except OSError as exc:
        raise RpcError(f"Writing the {what} failed: {exc.strerror or exc} ({target}).") from None


# ----------------------------------------------------------------------------------------
# writers


def _set_rpc_metadata(ds, rpc: RpcModel, height_mode: HeightMode | None, extra_metadata: dict | None = None):
    """The RPC domain, plus the height mode (and any extra keys) in the default domain."""
    ds.SetMetadata(rpc.to_gdal_metadata(), "RPC")
    md = ds.GetMetadata() or {}
    md.update((height_mode or HeightMode()).to_metadata())
    if extra_metadata:
        md.update({str(k): str(v) for k, v in extra_metadata.items()})
    ds.SetMetadata(md)


def _translate_to_vrt(scan_path, tmp, rpc, height_mode, extra_metadata) -> None:
    src = _open(scan_path)
    ds = None
    try:
        ds = _gdal(gdal.Translate, tmp, src, format="VRT", what=f"Writing the VRT failed ({scan_path})")
        _set_rpc_metadata(ds, rpc, height_mode, extra_metadata)
        ds.FlushCache()
    finally:
        ds = None  # close the VRT (writes it) before its source
        src = None  # noqa: F841


def write_vrt(
    scan_path: str,
    rpc: RpcModel,
    out_path: str | None = None,
    height_mode: HeightMode | None = None,
    overwrite: bool = False,
    project_path: str | None = None,
    extra_metadata: dict | None = None,
) -> str:
    """Wrap the raw scan in a VRT carrying the RPCs; return the VRT's path.

    Default path: beside the scan, same base name, the source referenced relative to the
    VRT.  ``height_mode`` (default consistent) and ``extra_metadata`` go into the
    default metadata domain.
    """
    scan_path = _check_scan(scan_path)
    target = _prepare_target(out_path or vrt_path(scan_path), overwrite, scan_path, "VRT", project_path)
    if os.path.normcase(target) == os.path.normcase(scan_path):
        raise RpcError(f"The VRT would replace the scan itself ({target}); choose another name.")
    remove_stale(target)
    # a unique hidden name in the same folder (GDAL creates it with the user's umask); it
    # differs from the final one only in the file name, so the relative source path stays
    # valid after the rename
    tmp = temp_path(target, ".vrt")
    try:
        with GdalErrors("Writing the VRT", target) as g:
            _translate_to_vrt(scan_path, tmp, rpc, height_mode, extra_metadata)
            g.raise_if_failed()  # the XML is written when the VRT is closed
        # the scan's own georeference (world file, GeoTIFF tags, .aux.xml, GCPs) must not
        # reach the VRT: GDAL, gdalwarp without -rpc and QGIS would place it by that
        try:
            with open(tmp, encoding="utf-8") as fh:
                xml = strip_georeference(fh.read(), keep_rpc=True)
            with open(tmp, "w", encoding="utf-8") as fh:
                fh.write(xml)
        except OSError as exc:
            msg = exc.strerror or str(exc)
            raise RpcError(f"Writing the VRT failed: {msg} ({target}){disk_hint(msg)}.") from None
        if 'domain="RPC"' not in xml:
            raise RpcError(f"GDAL did not store the RPC metadata in {target}.")
        _check_written(tmp, rpc, target, "VRT", _scan_size(scan_path))
        _replace(tmp, target, "VRT")
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return target


def _write_sidecar(scan_path: str, rpc: RpcModel, kind: str, overwrite: bool, project_path) -> str:
    scan_path = _check_scan(scan_path)
    what = "RPB" if kind == "rpb" else "_RPC.TXT"
    target = rpb_path(scan_path) if kind == "rpb" else rpc_txt_path(scan_path)
    target = _prepare_target(target, overwrite, scan_path, what, project_path)
    _write_sidecar_file(rpc, target, kind, scan_path, project_path)
    _check_sidecar_seen(scan_path, rpc, target, what)
    return target


def _write_sidecar_file(
    rpc: RpcModel, target: str, kind: str, scan_path: str | None, project_path=None
) -> None:
    """GDAL's own RPB / _RPC.TXT writer into a temporary folder beside ``target`` (a 1 × 1
    baseline GeoTIFF with RPB=YES / RPCTXT=YES); the sidecar is read back there through that
    GeoTIFF, then renamed onto ``target``."""
    what = "RPB" if kind == "rpb" else "_RPC.TXT"
    remove_stale(target)
    tmpdir = _tempdir(target, scan_path or target, what, project_path)
    try:
        stem = os.path.join(tmpdir, "rpc")
        opts = ["PROFILE=BASELINE", "RPB=YES"] if kind == "rpb" else ["PROFILE=BASELINE", "RPCTXT=YES"]
        with GdalErrors(f"Writing the {what}", target, hint=_INCOMPLETE) as g:
            drv = gdal.GetDriverByName("GTiff")
            ds = g.check(drv.Create(stem + ".tif", 1, 1, 1, gdal.GDT_Byte, opts))
            g.check_code(ds.SetMetadata(rpc.to_gdal_metadata(), "RPC"))
            ds = None  # the sidecar is written when the GeoTIFF is closed
            g.raise_if_failed()
        produced = [
            os.path.join(tmpdir, f)
            for f in os.listdir(tmpdir)
            if (f.upper().endswith(".RPB") if kind == "rpb" else f.upper().endswith("_RPC.TXT"))
        ]
        if len(produced) != 1:
            raise RpcError(f"GDAL did not produce the {what} file ({gdal.GetLastErrorMsg()}).")
        _check_written(stem + ".tif", rpc, target, what, None)
        _replace(produced[0], target, what)
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)


def write_rpb_file(rpc: RpcModel, path: str, overwrite: bool = False) -> str:
    """Write the RPCs as an ``.RPB`` file at ``path`` (GDAL's RPB writer), without a scan: for a
    raster to be given later.  GDAL reads it beside a raster of the same base name.  Atomic,
    checked, never overwrites unless ``overwrite``; returns the absolute path."""
    target = os.path.abspath(os.fspath(path))
    if os.path.exists(target) and not overwrite:
        raise RpcError(
            f"{target} already exists; it was left untouched. Delete it, choose another name, "
            "or ask to overwrite it."
        )
    if not os.path.isdir(os.path.dirname(target)):
        raise RpcError(
            f"The folder {os.path.dirname(target)} does not exist; create it or choose another output."
        )
    _write_sidecar_file(rpc, target, "rpb", None)
    return target


def _check_sidecar_seen(scan_path: str, rpc: RpcModel, target: str, what: str) -> None:
    """Reopen the scan: GDAL must now report exactly these RPCs, else remove the sidecar."""
    ds = _open(scan_path)
    driver = ds.GetDriver().ShortName
    md = ds.GetMetadata("RPC") or {}
    ds = None
    seen = None
    if md:
        try:
            seen = RpcModel.from_gdal_metadata(md)
        except RpcError:
            seen = None
    if not _same_rpc(seen, rpc):
        os.unlink(target)
        reason = (
            f"GDAL's {driver} driver does not read {what} sidecars"
            if not md
            else f"{os.path.basename(scan_path)} already carries other RPCs that GDAL prefers"
        )
        raise RpcError(
            f"{reason}, so the RPCs would be invisible beside {scan_path}; the {what} file was not kept. "
            "Write the VRT (the default) or a GeoTIFF with RPC tags instead."
        )


def write_rpb(scan_path: str, rpc: RpcModel, overwrite: bool = False, project_path: str | None = None) -> str:
    """Write ``<scan base>.RPB`` beside the scan with GDAL's RPB writer; return its path."""
    return _write_sidecar(scan_path, rpc, "rpb", overwrite, project_path)


def write_rpc_txt(
    scan_path: str, rpc: RpcModel, overwrite: bool = False, project_path: str | None = None
) -> str:
    """Write ``<scan base>_RPC.TXT`` beside the scan with GDAL's writer; return its path."""
    return _write_sidecar(scan_path, rpc, "rpc_txt", overwrite, project_path)


def _copy_with_rpc(scan_path, tmp, rpc, height_mode, creation_options, target) -> None:
    """GeoTIFF copy of the scan with RPC tags.  The source stays open until the in-memory VRT
    that reads it is closed (GDAL's Python bindings delete a non-shared dataset when its
    wrapper dies, whatever still refers to it), on success and on error."""
    src = _open(scan_path)
    vrt = out = None
    try:
        # the scan in pixel space: its own georeference never reaches the GeoTIFF
        vrt = _gdal(gdal.Open, pixel_space_vrt_xml(scan_path), what=f"GDAL cannot read {scan_path}")
        _set_rpc_metadata(vrt, rpc, height_mode)
        opts = ["PROFILE=GDALGeoTIFF"] + list(creation_options or ["TILED=YES", "COMPRESS=DEFLATE"])
        drv = gdal.GetDriverByName("GTiff")
        out = _gdal(drv.CreateCopy, tmp, vrt, 0, opts, what=f"Writing the GeoTIFF failed ({target})")
        out.FlushCache()
    finally:
        out = None
        vrt = None
        src = None  # noqa: F841


def write_geotiff(
    scan_path: str,
    rpc: RpcModel,
    out_path: str | None = None,
    height_mode: HeightMode | None = None,
    overwrite: bool = False,
    project_path: str | None = None,
    creation_options: list | None = None,
) -> str:
    """Copy the scan to a GeoTIFF with the RPCs in its TIFF RPC tag; return its path.

    Default path ``<scan base>_rpc.tif`` beside the scan.  The height mode goes into the
    GeoTIFF's GDAL metadata.
    """
    scan_path = _check_scan(scan_path)
    target = _prepare_target(
        out_path or _base(scan_path) + "_rpc.tif", overwrite, scan_path, "GeoTIFF", project_path
    )
    if os.path.normcase(target) == os.path.normcase(scan_path):
        raise RpcError(f"The GeoTIFF would replace the scan itself ({target}); choose another name.")
    remove_stale(target)
    tmpdir = _tempdir(target, scan_path, "GeoTIFF", project_path)
    try:
        tmp = os.path.join(tmpdir, os.path.basename(target))
        with GdalErrors("Writing the GeoTIFF", target) as g:
            _copy_with_rpc(scan_path, tmp, rpc, height_mode, creation_options, target)
            g.raise_if_failed()  # the last blocks and the TIFF directory are written at closing
        leftovers = [f for f in os.listdir(tmpdir) if f != os.path.basename(target)]
        if leftovers:
            raise RpcError(f"GDAL wrote side files {leftovers} instead of TIFF RPC tags.")
        size = _scan_size(scan_path)
        sparse = any(str(o).upper().replace(" ", "") == "SPARSE_OK=TRUE" for o in creation_options or [])
        check_tiff_blocks(tmp, size, target, sparse_ok=sparse, what="Writing the GeoTIFF")
        _check_written(tmp, rpc, target, "GeoTIFF", size)
        _replace(tmp, target, "GeoTIFF")
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)
    return target


_WRITERS = {"vrt": write_vrt, "rpb": write_rpb, "rpc_txt": write_rpc_txt, "geotiff": write_geotiff}


def write_rpc(scan_path: str, rpc: RpcModel, fmt: str = "vrt", **kw) -> str:
    """Dispatch to a writer: fmt "vrt" (default), "rpb", "rpc_txt" or "geotiff"."""
    try:
        writer = _WRITERS[fmt]
    except KeyError:
        raise RpcError(f"Unknown RPC output format {fmt!r}: use one of {', '.join(_WRITERS)}.") from None
    return writer(scan_path, rpc, **kw)


# ----------------------------------------------------------------------------------------
# readers


def read_rpc(path_or_ds: Union[str, gdal.Dataset]) -> RpcModel:
    """RPCs of any GDAL dataset (VRT, GeoTIFF tags, .RPB / _RPC.TXT sidecars, …)."""
    ds = _open(path_or_ds)
    md = ds.GetMetadata("RPC")
    if not md:
        raise RpcError(
            f"{ds.GetDescription()} has no RPCs (no RPC metadata, tags or .RPB/_RPC.TXT sidecar); "
            "generate them first."
        )
    return RpcModel.from_gdal_metadata(md, width=ds.RasterXSize, height=ds.RasterYSize)


def read_height_mode(path_or_ds: Union[str, gdal.Dataset]) -> HeightMode | None:
    """The height mode recorded by `write_vrt` / `write_geotiff`, or None if absent."""
    return HeightMode.from_metadata(_open(path_or_ds).GetMetadata() or {})


def verify_with_gdal(
    path_or_ds: Union[str, gdal.Dataset],
    sensor,
    height_range: tuple[float, float],
    n_points: int = 1000,
    n_layers: int = 10,
    seed: int = 0,
    inverse: bool = True,
) -> dict:
    """Reopen written RPCs with GDAL's RPC transformer and compare with the rigorous model
    (method.md §7).

    ``n_points`` random pixels inside the image on ``n_layers`` heights spanning
    ``height_range`` (RPC_HEIGHT = each layer) are taken to the ground by the rigorous
    ``sensor``; GDAL's ground → pixel (TransformPoints(1, …), what gdalwarp uses) is compared
    with the rigorous pixel.  With ``inverse``, GDAL's pixel → ground (iterated to 1e-8 px)
    is compared through the rigorous forward model.  Returns max_px, rms_px, n,
    inverse_max_px (NaN if not run).
    """
    ds = _open(path_or_ds)
    if not ds.GetMetadata("RPC"):
        raise RpcError(f"{ds.GetDescription()} has no RPCs for GDAL to check.")
    rng = np.random.default_rng(seed)
    per = max(1, int(np.ceil(n_points / n_layers)))
    fwd, inv = [], []
    for hgt in np.linspace(float(height_range[0]), float(height_range[1]), n_layers):
        col = rng.uniform(0, sensor.width, per)
        row = rng.uniform(0, sensor.height, per)
        hh = np.full(per, hgt)
        lon, lat = sensor.pixel_to_ground(col, row, hh)
        c, r = sensor.ground_to_pixel(lon, lat, hh)
        ok = np.isfinite(c) & np.isfinite(r)
        opts = [
            "METHOD=RPC",
            f"RPC_HEIGHT={hgt!r}",
            "RPC_PIXEL_ERROR_THRESHOLD=1e-8",
            "RPC_MAX_ITERATIONS=50",
        ]
        tr = _gdal(gdal.Transformer, ds, None, opts, what="GDAL cannot build an RPC transformer")
        pts, _ = tr.TransformPoints(1, list(zip(lon[ok], lat[ok])))
        pts = np.array(pts, float).reshape(-1, 3)
        fwd.append(np.hypot(pts[:, 0] - c[ok], pts[:, 1] - r[ok]))
        if inverse:
            back, _ = tr.TransformPoints(0, list(zip(col, row)))
            back = np.array(back, float).reshape(-1, 3)
            c2, r2 = sensor.ground_to_pixel(back[:, 0], back[:, 1], hh)
            inv.append(np.hypot(c2 - col, r2 - row))
        tr = None
    e = np.concatenate(fwd)
    ei = np.concatenate(inv) if inv else np.array([np.nan])
    return {
        "max_px": float(np.max(e)),
        "rms_px": float(np.sqrt(np.mean(e * e))),
        "n": int(e.size),
        "inverse_max_px": float(np.max(ei)),
    }
