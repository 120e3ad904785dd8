"""RPC writers/readers: file names GDAL looks for, relative VRT source, no overwriting, atomic
writes, height mode recorded and read back, read-only folders, reading any GDAL dataset."""

from __future__ import annotations

import os
import shutil
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from osgeo import gdal

from core.errors import RpcError
from core.rpc import io as rpc_io
from core.rpc.io import HeightMode
from tests.core.test_rpc_model import random_rpc

W = H = 2000


@pytest.fixture
def scan(tmp_path):
    path = str(tmp_path / "photo_017.tif")
    ds = gdal.GetDriverByName("GTiff").Create(path, W, H, 1, gdal.GDT_Byte)
    ds.GetRasterBand(1).Fill(7)
    ds = None
    return path


@pytest.fixture
def rpc():
    return random_rpc(5)


def checksum(path) -> int:
    ds = gdal.Open(str(path))  # keep the dataset alive while its band is used
    value = ds.GetRasterBand(1).Checksum()
    ds = None
    return value


def same_rpc(a, b):
    for attr in ("line_num", "line_den", "samp_num", "samp_den"):
        np.testing.assert_allclose(getattr(a, attr), getattr(b, attr), rtol=1e-14, atol=1e-300)
    for attr in ("line_off", "samp_off", "lat_off", "long_off", "height_off", "lat_scale", "long_scale"):
        assert getattr(a, attr) == pytest.approx(getattr(b, attr), rel=1e-14)


def test_scan_alone_has_no_rpc(scan):
    with pytest.raises(RpcError, match="no RPCs"):
        rpc_io.read_rpc(scan)


def test_vrt_beside_scan_relative_source_and_metadata(scan, rpc, tmp_path):
    out = rpc_io.write_vrt(scan, rpc)
    assert out == str(tmp_path / "photo_017.vrt")
    assert sorted(os.listdir(tmp_path)) == ["photo_017.tif", "photo_017.vrt"]  # no temp left
    umask = os.umask(0)
    os.umask(umask)
    assert os.stat(out).st_mode & 0o777 == 0o666 & ~umask  # permissions as for any new file
    root = ET.parse(out).getroot()
    src = root.find(".//SourceFilename")
    assert src.text == "photo_017.tif" and src.get("relativeToVRT") == "1"
    domains = [m.get("domain") for m in root.findall("Metadata")]
    assert "RPC" in domains
    back = rpc_io.read_rpc(out)
    same_rpc(back, rpc)
    assert (back.width, back.height) == (W, H)
    assert back.err_bias_m == 0.5 and back.min_long == pytest.approx(18.95)
    # the pixels come through
    assert checksum(out) == checksum(scan)
    # move the folder: the relative path still resolves
    moved = tmp_path / "moved"
    moved.mkdir()
    for f in ("photo_017.tif", "photo_017.vrt"):
        shutil.move(str(tmp_path / f), str(moved / f))
    assert checksum(str(moved / "photo_017.vrt")) > 0


@pytest.mark.parametrize(
    "fmt, name",
    [("rpb", "photo_017.RPB"), ("rpc_txt", "photo_017_RPC.TXT"), ("geotiff", "photo_017_rpc.tif")],
)
def test_other_formats_named_as_gdal_expects_and_read_back(scan, rpc, tmp_path, fmt, name):
    out = rpc_io.write_rpc(scan, rpc, fmt)
    assert out == str(tmp_path / name)
    assert sorted(os.listdir(tmp_path)) == sorted(["photo_017.tif", name])
    back = rpc_io.read_rpc(out if fmt == "geotiff" else scan)
    same_rpc(back, rpc)
    if fmt == "geotiff":
        # in the TIFF RPC tag, not a sidecar; the pixels are copied
        assert not os.path.exists(out + ".aux.xml")
        assert checksum(out) == checksum(scan)
        assert rpc_io.read_height_mode(out) == HeightMode("consistent")


@pytest.mark.parametrize("fmt", ["vrt", "rpb", "rpc_txt", "geotiff"])
def test_never_overwrites_unless_asked(scan, rpc, fmt):
    out = rpc_io.write_rpc(scan, rpc, fmt)
    before = open(out, "rb").read()
    other = rpc.copy_with(line_off=rpc.line_off + 10.0)
    with pytest.raises(RpcError, match="already exists"):
        rpc_io.write_rpc(scan, other, fmt)
    assert open(out, "rb").read() == before
    rpc_io.write_rpc(scan, other, fmt, overwrite=True)
    back = rpc_io.read_rpc(out if fmt in ("vrt", "geotiff") else scan)
    assert back.line_off == pytest.approx(rpc.line_off + 10.0)


def test_failed_write_leaves_nothing_behind(scan, rpc, tmp_path, monkeypatch):
    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(rpc_io.os, "replace", boom)
    with pytest.raises(RpcError, match="Writing the VRT failed: disk full"):
        rpc_io.write_vrt(scan, rpc)
    with pytest.raises(RpcError, match="Writing the RPB failed: disk full"):
        rpc_io.write_rpb(scan, rpc)
    assert sorted(os.listdir(tmp_path)) == ["photo_017.tif"]


def test_height_mode_recorded_and_read_back(scan, rpc):
    out = rpc_io.write_vrt(
        scan, rpc, height_mode=HeightMode("ellipsoidal", "egm96_15.gtx", "EGM96"), overwrite=True
    )
    mode = rpc_io.read_height_mode(out)
    assert mode == HeightMode("ellipsoidal", "egm96_15.gtx", "EGM96")
    md = gdal.Open(out).GetMetadata()
    assert md[rpc_io.HEIGHT_MODE_KEY] == "ellipsoidal" and md[rpc_io.GEOID_GRID_KEY] == "egm96_15.gtx"
    # default: consistent-datum mode
    out2 = rpc_io.write_vrt(scan, rpc, out_path=scan[:-4] + "_b.vrt")
    assert rpc_io.read_height_mode(out2).mode == "consistent"
    # no record at all on a plain raster
    assert rpc_io.read_height_mode(scan) is None


def test_height_mode_validation():
    with pytest.raises(RpcError, match="geoid grid"):
        HeightMode("ellipsoidal")
    with pytest.raises(RpcError, match="unknown"):
        HeightMode("orthometric")
    with pytest.raises(RpcError, match="native"):
        HeightMode("consistent", native=True)


def test_native_ellipsoidal_heights_recorded_and_seen_by_orthorectify(scan, rpc):
    """Push-broom LOS heights are ellipsoidal by construction (no geoid grid): recorded as
    such, read back, and the Orthorectify step (core.ortho.warp) treats them as ellipsoidal: GDAL
    reads the DEM heights (made ellipsoidal by core/ortho/dem_heights.py) with no vertical shift, and
    no geoid grid is assumed for a DEM of unknown datum (native heights record none)."""
    from osgeo import osr

    import core.ortho as ortho
    from core.ortho import planner

    mode = HeightMode("ellipsoidal", vertical_datum="WGS84 ellipsoid", native=True)
    out = rpc_io.write_vrt(scan, rpc, height_mode=mode, overwrite=True)
    assert rpc_io.read_height_mode(out) == mode
    md = gdal.Open(out).GetMetadata()
    assert md[rpc_io.HEIGHT_MODE_KEY] == "ellipsoidal" and md[rpc_io.HEIGHTS_NATIVE_KEY] == "YES"
    assert rpc_io.GEOID_GRID_KEY not in md
    assert ortho.height_mode_from_metadata(gdal.Open(out)) == "ellipsoidal"
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(32634)
    opts = ortho.transformer_options("dem.tif", srs, ortho.height_mode_from_metadata(gdal.Open(out)))
    assert "RPC_DEM_APPLY_VDATUM_SHIFT=FALSE" in opts and not any("RPC_DEM_SRS" in o for o in opts)
    assert planner._recorded_geoid_grid(gdal.Open(out)) is None
    # a converted (non-native) ellipsoidal record is not native
    out2 = rpc_io.write_vrt(
        scan, rpc, out_path=scan[:-4] + "_c.vrt", height_mode=HeightMode("ellipsoidal", "egm96_15.gtx")
    )
    assert rpc_io.read_height_mode(out2).native is False
    assert rpc_io.HEIGHTS_NATIVE_KEY not in gdal.Open(out2).GetMetadata()


@pytest.mark.parametrize("fmt", ["vrt", "rpb", "rpc_txt", "geotiff"])
def test_read_only_folder_names_a_writable_alternative(scan, rpc, tmp_path, fmt, monkeypatch):
    os.chmod(tmp_path, 0o555)
    try:
        if os.geteuid() == 0:  # root ignores permission bits: make the probe see a read-only folder
            monkeypatch.setattr(rpc_io, "_dir_writable", lambda d: os.path.abspath(d) != str(tmp_path))
        project = tmp_path.parent / "proj_dir" / "photo.rpcortho.json"
        with pytest.raises(RpcError, match="read-only") as exc:
            rpc_io.write_rpc(scan, rpc, fmt)
        msg = str(exc.value)
        assert os.path.join(os.path.expanduser("~"), "RPC Ortho") in msg
        if fmt in ("rpb", "rpc_txt"):
            assert "VRT" in msg
        # with a writable project folder, that is the suggestion
        project.parent.mkdir(exist_ok=True)
        with pytest.raises(RpcError, match=str(project.parent)):
            rpc_io.write_rpc(scan, rpc, fmt, project_path=str(project))
    finally:
        os.chmod(tmp_path, 0o755)
    assert sorted(os.listdir(tmp_path)) == ["photo_017.tif"]


def test_vrt_in_another_folder_references_the_scan(scan, rpc, tmp_path):
    other = tmp_path / "out"
    other.mkdir()
    out = rpc_io.write_vrt(scan, rpc, out_path=str(other / "photo_017.vrt"))
    assert checksum(out) == checksum(scan)


@pytest.fixture(params=[False, True], ids=["gdal-no-exceptions", "gdal-exceptions"])
def gdal_exceptions(request):
    """Run with GDAL's Python exceptions off and on: other code may switch them globally."""
    was = gdal.GetUseExceptions()
    gdal.UseExceptions() if request.param else gdal.DontUseExceptions()
    yield request.param
    gdal.UseExceptions() if was else gdal.DontUseExceptions()


def test_bad_inputs(rpc, tmp_path, scan, gdal_exceptions):
    with pytest.raises(RpcError, match="does not exist"):
        rpc_io.write_vrt(str(tmp_path / "missing.tif"), rpc)
    with pytest.raises(RpcError, match="Unknown RPC output format"):
        rpc_io.write_rpc(scan, rpc, "nitf")
    with pytest.raises(RpcError, match="cannot open"):
        rpc_io.read_rpc(str(tmp_path / "nothing.vrt"))
    with pytest.raises(RpcError, match="replace the scan"):
        rpc_io.write_geotiff(scan, rpc, out_path=scan, overwrite=True)
    junk = tmp_path / "junk.tif"
    junk.write_bytes(b"not a raster")
    with pytest.raises(RpcError, match="cannot open"):
        rpc_io.write_vrt(str(junk), rpc)
    with pytest.raises(RpcError, match="no RPCs"):
        rpc_io.read_rpc(scan)
    with pytest.raises(RpcError, match="no RPCs"):
        rpc_io.verify_with_gdal(scan, None, (100.0, 400.0))
    # and the writers work in both modes
    assert rpc_io.read_rpc(rpc_io.write_vrt(scan, rpc)).line_off == rpc.line_off


@pytest.mark.parametrize("fmt", ["rpb", "rpc_txt"])
def test_sidecar_beside_a_format_gdal_reads_without_sidecars_is_refused(rpc, tmp_path, fmt):
    """GDAL's JPEG driver ignores .RPB/_RPC.TXT: refuse, keep nothing, point to the VRT."""
    src = gdal.GetDriverByName("MEM").Create("", 64, 64, 1)
    jpg = str(tmp_path / "scan.jpg")
    gdal.GetDriverByName("JPEG").CreateCopy(jpg, src)
    src = None
    before = sorted(os.listdir(tmp_path))
    with pytest.raises(RpcError, match="JPEG driver does not read .*VRT"):
        rpc_io.write_rpc(jpg, rpc, fmt)
    assert sorted(os.listdir(tmp_path)) == before
    rpc_io.write_vrt(jpg, rpc)  # the VRT works for any format
    same_rpc(rpc_io.read_rpc(str(tmp_path / "scan.vrt")), rpc)
