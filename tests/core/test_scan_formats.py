"""Scans as archives ship them, through the core writers (core/rpc/io.py, core/files/raster.py).

A scan's own georeference — a world file, GeoTIFF geotransform tags, a PAM .aux.xml,
GCPs, RPCs of an earlier run — must not reach the written VRT/GeoTIFF: with RPCs and a
geotransform (or GCPs) GDAL's transformer, ``gdalwarp`` without ``-rpc`` and QGIS use the
geotransform. Truth: the RPCs given to the writer, and GDAL's own RPC transformer
(METHOD=RPC) on the written file, which the default transformer must equal. Also 16-bit,
RGB, LZW/JPEG-compressed and BigTIFF scans and paths with spaces and non-ASCII characters:
the VRT reads the scan's very pixels.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from osgeo import gdal, osr

from core.files import raster
from core.rpc import io as rpc_io
from tests.core.test_rpc_io import same_rpc
from tests.core.test_rpc_model import random_rpc

gdal.UseExceptions()

W, H = 640, 480
# an approximate georeference of a scan rotated by 90° (world file: A, D, B, E, C, F)
WORLD_FILE = "0.0\n-2.5\n-2.5\n0.0\n650123.0\n241456.0\n"
GEOTRANSFORM = (650123.0, 2.5, 0.0, 241456.0, 0.0, -2.5)


def _pixels(seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:H, 0:W]
    return ((xx // 16 + yy // 16) % 2 * 100 + rng.integers(0, 100, (H, W))).astype(np.uint8)


def _create(path, bands, dtype=gdal.GDT_Byte, options=(), scale=1):
    g = _pixels()
    arrs = [g, 255 - g, g // 2][:bands]
    np_type = np.uint16 if dtype == gdal.GDT_UInt16 else np.uint8
    ds = gdal.GetDriverByName("GTiff").Create(path, W, H, bands, dtype, list(options))
    for i, a in enumerate(arrs, 1):
        ds.GetRasterBand(i).WriteArray(a.astype(np_type) * np_type(scale))
    ds = None
    return path


def _eov_wkt() -> str:
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(23700)
    return srs.ExportToWkt()


def make_variant(folder, kind: str, name: str = "scan.tif") -> str:
    """The same 8-bit scan with georeference `kind`: none, tfw, geotiff, aux, gcps, old_rpb."""
    os.makedirs(folder, exist_ok=True)
    path = _create(os.path.join(folder, name), 1)
    base = os.path.splitext(path)[0]
    if kind == "tfw":
        with open(base + ".tfw", "w") as f:
            f.write(WORLD_FILE)
    elif kind == "geotiff":
        ds = gdal.Open(path, gdal.GA_Update)
        ds.SetGeoTransform(GEOTRANSFORM)
        ds.SetProjection(_eov_wkt())
        ds = None
        assert not os.path.exists(path + ".aux.xml")  # in the TIFF tags
    elif kind == "aux":
        with open(path + ".aux.xml", "w") as f:
            f.write(
                "<PAMDataset><SRS>EPSG:23700</SRS>"
                f"<GeoTransform>{', '.join(repr(v) for v in GEOTRANSFORM)}</GeoTransform></PAMDataset>"
            )
    elif kind == "gcps":
        ds = gdal.Open(path, gdal.GA_Update)
        gcps = [
            gdal.GCP(650000.0 + 2 * c, 241000.0 - 2 * r, 0.0, c, r)
            for c, r in ((0, 0), (W, 0), (0, H), (W, H))
        ]
        ds.SetGCPs(gcps, _eov_wkt())
        ds = None
    elif kind == "old_rpb":  # RPCs of an earlier run beside the scan
        rpc_io.write_rpb(path, random_rpc(11))
    else:
        assert kind == "none"
    return path


GEOREFERENCED = ("tfw", "geotiff", "aux", "gcps", "old_rpb")


@pytest.mark.parametrize("kind", GEOREFERENCED)
def test_the_georeference_gdal_reads_is_named(tmp_path, kind):
    plain = make_variant(str(tmp_path / "plain"), "none")
    scan = make_variant(str(tmp_path / kind), kind)
    assert raster.georeference(plain) == []
    found = raster.georeference(scan)
    expected = {"tfw": "a geotransform (from", "geotiff": "a geotransform", "aux": "a geotransform (from"}
    assert found and found[0].startswith(expected.get(kind, {"gcps": "4 GCPs", "old_rpb": "RPCs"}.get(kind)))
    if kind == "tfw":
        assert "scan.tfw" in found[0]
    assert raster.raster_size(scan) == (W, H)
    # the pixel-space view: same pixels, no georeference
    view = gdal.Open(raster.pixel_space_vrt_xml(scan))
    assert raster.georeference(view) == []
    assert view.GetProjection() == ""
    np.testing.assert_array_equal(view.ReadAsArray(), gdal.Open(plain).ReadAsArray())


def _default_vs_rpc_transformer(path) -> float:
    """Largest distance (deg) between GDAL's default transformer (what gdalwarp without -rpc
    and QGIS use) and its RPC transformer at 25 pixels of the file; inf if the default fails."""
    ds = gdal.Open(path)
    cols, rows = np.meshgrid(np.linspace(0.5, W - 0.5, 5), np.linspace(0.5, H - 0.5, 5))
    pts = np.c_[cols.ravel(), rows.ravel(), np.zeros(cols.size)]
    rpc_out, ok = gdal.Transformer(ds, None, ["METHOD=RPC"]).TransformPoints(0, pts.tolist())
    assert all(ok)
    try:
        default = gdal.Transformer(ds, None, [])
    except RuntimeError:
        return float("inf")
    out, ok = default.TransformPoints(0, pts.tolist())
    if not all(ok):
        return float("inf")
    return float(np.max(np.abs(np.array(out)[:, :2] - np.array(rpc_out)[:, :2])))


@pytest.mark.parametrize("kind", GEOREFERENCED)
def test_the_vrt_carries_the_rpcs_and_no_georeference_of_the_scan(tmp_path, kind):
    """Regression: the VRT copied the scan's geotransform/SRS (world file, tags, .aux.xml) or
    GCPs, so gdalwarp without -rpc and QGIS placed the scan by those, not by the RPCs."""
    rpc = random_rpc(5)
    plain = make_variant(str(tmp_path / "plain"), "none")
    scan = make_variant(str(tmp_path / kind), kind)
    ref = gdal.Open(rpc_io.write_vrt(plain, rpc))
    out = rpc_io.write_vrt(scan, rpc)
    with open(out, encoding="utf-8") as f:
        xml = f.read()
    for element in ("<GeoTransform", "<SRS", "<GCPList", 'domain="GEOLOCATION"'):
        assert element not in xml, element
    assert '<SourceFilename relativeToVRT="1">scan.tif</SourceFilename>' in xml
    ds = gdal.Open(out)
    assert ds.GetGeoTransform(can_return_null=True) is None
    assert ds.GetGCPCount() == 0 and ds.GetProjection() == ""
    same_rpc(rpc_io.read_rpc(ds), rpc)
    assert ds.GetMetadata("RPC") == ref.GetMetadata("RPC")
    assert ds.GetMetadata() == ref.GetMetadata()  # (no AREA_OR_POINT of GeoTIFF tags either)
    np.testing.assert_array_equal(ds.ReadAsArray(), ref.ReadAsArray())
    # GDAL's default transformer places the VRT by its RPCs, as the -rpc one does
    assert _default_vs_rpc_transformer(out) < 1e-9
    # gdalwarp without -rpc (gdal.Warp is the same code) puts it where gdalwarp -rpc does
    plain_warp = gdal.Warp("/vsimem/plain_warp.tif", out, dstSRS="EPSG:4326", width=64, height=48)
    rpc_warp = gdal.Warp("/vsimem/rpc_warp.tif", out, dstSRS="EPSG:4326", width=64, height=48, rpc=True)
    assert plain_warp.GetGeoTransform() == pytest.approx(rpc_warp.GetGeoTransform(), abs=1e-12)
    plain_warp = rpc_warp = None
    gdal.Unlink("/vsimem/plain_warp.tif")
    gdal.Unlink("/vsimem/rpc_warp.tif")


@pytest.mark.parametrize("kind", GEOREFERENCED)
def test_the_geotiff_carries_the_rpcs_and_no_georeference_of_the_scan(tmp_path, kind):
    """Regression: the GeoTIFF with RPC tags copied the scan's geotransform/SRS or GCPs."""
    rpc = random_rpc(5)
    scan = make_variant(str(tmp_path / kind), kind)
    out = rpc_io.write_geotiff(scan, rpc)
    assert sorted(f for f in os.listdir(tmp_path / kind) if f.startswith("scan_rpc")) == ["scan_rpc.tif"]
    ds = gdal.Open(out)
    assert ds.GetGeoTransform(can_return_null=True) is None
    assert ds.GetGCPCount() == 0 and ds.GetProjection() == ""
    same_rpc(rpc_io.read_rpc(ds), rpc)
    np.testing.assert_array_equal(ds.ReadAsArray(), gdal.Open(scan).ReadAsArray())
    assert _default_vs_rpc_transformer(out) < 1e-9


def test_sidecars_beside_a_scan_with_a_world_file_keep_the_rpcs_readable(tmp_path):
    """An .RPB cannot remove the scan's world file (the user's file): GDAL reads both, and
    its -rpc transformer (what Orthorectify and the logged gdalwarp command use) takes the
    RPCs. Documents the limitation the provider warns about."""
    rpc = random_rpc(5)
    scan = make_variant(str(tmp_path / "tfw"), "tfw")
    rpc_io.write_rpb(scan, rpc)
    ds = gdal.Open(scan)
    same_rpc(rpc_io.read_rpc(ds), rpc)
    assert ds.GetGeoTransform(can_return_null=True) is not None
    assert raster.georeference(ds)[:2] == [raster.georeference(ds)[0], "RPCs"]


FORMATS = {
    "uint16": dict(dtype=gdal.GDT_UInt16, scale=257),
    "rgb": dict(bands=3, options=("PHOTOMETRIC=RGB",)),
    "lzw": dict(options=("COMPRESS=LZW", "TILED=YES")),
    "jpeg": dict(bands=3, options=("COMPRESS=JPEG", "PHOTOMETRIC=YCBCR", "JPEG_QUALITY=90")),
    "bigtiff": dict(options=("BIGTIFF=YES",)),
    "space and non-ASCII path": dict(folder="régi légifotók 1953", name="szkennelt kép ő.tif"),
}


@pytest.mark.parametrize("fmt", list(FORMATS))
def test_scan_formats_and_paths_through_every_writer(tmp_path, fmt):
    """The VRT and the GeoTIFF read the scan's own pixels (values, bands, type); the VRT's
    relative source resolves; the sidecars are read back. Formats that already worked."""
    spec = dict(FORMATS[fmt])
    folder = str(tmp_path / spec.pop("folder", "scans"))
    os.makedirs(folder)
    name = spec.pop("name", "scan.tif")
    scan = _create(os.path.join(folder, name), spec.pop("bands", 1), **spec)
    src = gdal.Open(scan)
    expected = src.ReadAsArray()
    if fmt == "bigtiff":
        with open(scan, "rb") as f:
            assert f.read(4) == b"II+\x00"  # BigTIFF magic
    rpc = random_rpc(5)
    for writer in (rpc_io.write_vrt, rpc_io.write_geotiff):
        out = writer(scan, rpc)
        ds = gdal.Open(out)
        assert (ds.RasterXSize, ds.RasterYSize, ds.RasterCount) == (W, H, src.RasterCount)
        assert ds.GetRasterBand(1).DataType == src.GetRasterBand(1).DataType
        np.testing.assert_array_equal(ds.ReadAsArray(), expected)
        same_rpc(rpc_io.read_rpc(ds), rpc)
        ds = None
    assert rpc_io.vrt_path(scan).endswith(os.path.splitext(name)[0] + ".vrt")
    for kind, writer in (("rpb", rpc_io.write_rpb), ("rpc_txt", rpc_io.write_rpc_txt)):
        out = writer(scan, rpc)
        same_rpc(rpc_io.read_rpc(scan), rpc)
        os.unlink(out)


def test_a_jpeg_file_with_its_world_file(tmp_path):
    """A scan delivered as .jpg + .jgw: the VRT (the format for rasters whose driver reads no
    RPC sidecar) and the GeoTIFF drop the world file's geotransform."""
    src = gdal.GetDriverByName("MEM").Create("", W, H, 1, gdal.GDT_Byte)
    src.GetRasterBand(1).WriteArray(_pixels())
    scan = str(tmp_path / "scan.jpg")
    gdal.GetDriverByName("JPEG").CreateCopy(scan, src)
    with open(tmp_path / "scan.jgw", "w") as f:
        f.write(WORLD_FILE)
    assert raster.georeference(scan) == ["a geotransform (from scan.jgw)"]
    rpc = random_rpc(5)
    for writer in (rpc_io.write_vrt, rpc_io.write_geotiff):
        ds = gdal.Open(writer(scan, rpc))
        assert ds.GetGeoTransform(can_return_null=True) is None and ds.GetProjection() == ""
        same_rpc(rpc_io.read_rpc(ds), rpc)
        np.testing.assert_array_equal(ds.ReadAsArray(), gdal.Open(scan).ReadAsArray())


def test_the_pixel_space_view_uses_the_scans_overviews(tmp_path):
    """The docks draw a large georeferenced scan through the view: it must use the scan's
    external .ovr (built by the dock's overview task), not read full resolution."""
    scan = make_variant(str(tmp_path / "tfw"), "tfw")
    ds = gdal.Open(scan)  # read-only: an external .ovr, as ui/tasks.py builds them
    ds.BuildOverviews("AVERAGE", [2, 4])
    ds = None
    view = gdal.Open(raster.pixel_space_vrt_xml(scan))
    band = view.GetRasterBand(1)
    assert band.GetOverviewCount() >= 1  # (GDAL's VRT leaves out the smallest levels)
    assert (band.GetOverview(0).XSize, band.GetOverview(0).YSize) == (W // 2, H // 2)
    ovr_ds = gdal.Open(scan + ".ovr")  # kept alive while its band is read
    ovr = ovr_ds.GetRasterBand(1).ReadAsArray()
    np.testing.assert_array_equal(band.GetOverview(0).ReadAsArray(), ovr)
