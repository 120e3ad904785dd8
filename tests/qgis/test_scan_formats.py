"""Scans as archives ship them: with a world file, GeoTIFF geotransform tags or an old RPB,
through the docks and every Processing algorithm — results identical to the same scan
without any georeference. Also 16-bit, RGB, LZW/JPEG-compressed and BigTIFF scans and a
path with spaces and non-ASCII characters.

Truth: the same scan without georeference (the docks' clicks, the project file, the RPCs,
the orthophoto must be identical to it, bit for bit) and the scan pixels GDAL reads.
"""

from __future__ import annotations

import json
import os
import shutil

import numpy as np
import pytest
from osgeo import gdal, osr

from tests.qgis.test_docks_support import camera_state, click_map_point, write_scene_files

gdal.UseExceptions()

EOV = "EPSG:23700"
# an approximate georeference of a scan rotated by 90° (world file lines A, D, B, E, C, F)
WORLD_FILE = "0.0\n-4.6\n-4.6\n0.0\n652345.0\n240123.0\n"
GEOTRANSFORM = (650000.0, 4.6, 0.0, 242000.0, 0.0, -4.6)


def add_georeference(scan: str, kind: str) -> None:
    """Give `scan` its own georeference: "tfw" (a rotated world file), "geotiff" (tags + EOV
    SRS), "aux" (a PAM .aux.xml), "gcps" (GeoTIFF tie points, rotated), "rpb" (RPCs of an
    earlier run in an .RPB), or nothing ("none")."""
    if kind == "tfw":
        with open(os.path.splitext(scan)[0] + ".tfw", "w") as f:
            f.write(WORLD_FILE)
    elif kind == "geotiff":
        ds = gdal.Open(scan, gdal.GA_Update)
        ds.SetGeoTransform(GEOTRANSFORM)
        srs = osr.SpatialReference()
        srs.ImportFromEPSG(23700)
        ds.SetProjection(srs.ExportToWkt())
        ds = None
    elif kind == "aux":
        gt = ", ".join(repr(v) for v in GEOTRANSFORM)
        with open(scan + ".aux.xml", "w") as f:
            f.write(f"<PAMDataset><SRS>EPSG:23700</SRS><GeoTransform>{gt}</GeoTransform></PAMDataset>")
    elif kind == "gcps":
        ds = gdal.Open(scan, gdal.GA_Update)
        w, h = ds.RasterXSize, ds.RasterYSize
        corners = ((0, 0), (w, 0), (0, h), (w, h))
        srs = osr.SpatialReference()
        srs.ImportFromEPSG(23700)
        gcps = [gdal.GCP(650000.0 + 4.6 * r, 242000.0 - 4.6 * c, 0.0, c, r) for c, r in corners]
        ds.SetGCPs(gcps, srs.ExportToWkt())
        ds = None
    elif kind == "rpb":
        from core.rpc import io as rpc_io
        from tests.core.test_rpc_model import random_rpc

        rpc_io.write_rpb(scan, random_rpc(11))
    else:
        assert kind == "none"


# --------------------------------------------------------------------------------- docks
def _dock_session(make_docks, folder, kind):
    """Open the scan of `kind` in new docks, click the 8 fiducials and 3 GCPs as a user would;
    returns (session, fid, clicked pixels, project file text)."""
    os.makedirs(folder)
    scene, scan, _dem = write_scene_files(folder)
    add_georeference(scan, kind)
    session, _stack, fid, gcp = make_docks()
    assert fid.open_scan(scan)
    fid._camera_edit("camera", lambda s: s.__setitem__("camera", camera_state(scene)))
    clicks = []
    for k in scene.camera.fiducials_mm:
        fid.select_mark(k)
        col, row = scene.fiducials_px[k]
        click_map_point(fid.canvas, col, -row, map_units_per_px=0.01)
        clicks.append(tuple(session.fiducials[k]))
    for p in scene.gcps[:3]:
        gcp.pickScanButton.setChecked(True)
        click_map_point(gcp.canvas, p.col, -p.row, map_units_per_px=0.01)
        g = session.gcps[-1]
        clicks.append((g["col"], g["row"]))
        gcp.pickMapButton.setChecked(False)
    with open(session.project_path, encoding="utf-8") as f:
        text = f.read()
    return scene, session, fid, gcp, clicks, text


@pytest.mark.parametrize("kind", ["tfw", "geotiff", "aux", "gcps", "rpb"])
def test_docks_show_a_georeferenced_scan_in_pixel_space(make_docks, tmp_path, kind):
    """Regression: QGIS drew a scan with a world file in world units (a click at col 100 came
    out as col ≈ 652 000) and warped a rotated one or one with RPCs (other width/height)."""
    scene, s0, fid0, _g0, clicks0, text0 = _dock_session(make_docks, str(tmp_path / "none"), "none")
    scene, s1, fid1, gcp1, clicks1, text1 = _dock_session(make_docks, str(tmp_path / kind), kind)
    assert (s1.width, s1.height) == (s0.width, s0.height) == (scene.width, scene.height)
    for canvas in (fid1.canvas, gcp1.canvas):
        e = canvas.layer.extent()
        assert (e.xMinimum(), e.yMinimum(), e.xMaximum(), e.yMaximum()) == (0, -scene.height, scene.width, 0)
        assert not canvas.layer.crs().isValid()
    assert fid1.canvas.layer.customProperty("rpc_ortho/scan") == s1.scan_path
    # every click → the same col/row, to the bit; the known pixels to 0.01 px
    assert clicks1 == clicks0
    truth = [scene.fiducials_px[k] for k in scene.camera.fiducials_mm] + [
        (p.col, p.row) for p in scene.gcps[:3]
    ]
    assert np.max(np.abs(np.array(clicks1) - np.array(truth))) <= 0.01
    # the autosaved project files are the same, byte for byte (scan path relative: "scan.tif")
    assert text1 == text0
    doc = json.loads(text1)
    assert (doc["image"]["width_px"], doc["image"]["height_px"]) == (scene.width, scene.height)
    # the docks' view of the scan has its pixels
    view = gdal.Open(fid1.canvas.layer.source())
    np.testing.assert_array_equal(view.ReadAsArray(), gdal.Open(s1.scan_path).ReadAsArray())


# ---------------------------------------------------------------------------- algorithms
KINDS = ("none", "tfw", "geotiff", "rpb")


@pytest.fixture(scope="module")
def runs(provider_loaded, write_scene_project, tmp_path_factory):
    """The synthetic scene's project, copied beside the same scan with each kind of
    georeference, through solveorientation, generaterpcvrt (project and raw-files routes)
    and orthorectify."""
    import processing

    root = tmp_path_factory.mktemp("scan_georef")
    scene, paths = write_scene_project(str(root / "none"), pixel_size_um=200.0)
    for kind in KINDS[1:]:  # copies before anything is written beside the scan
        shutil.copytree(root / "none", root / kind)
        add_georeference(str(root / kind / "scan.tif"), kind)
    out = {}
    for kind in KINDS:
        folder = root / kind
        r = {"folder": str(folder)}
        r["solve"] = processing.run(
            "rpcortho:solveorientation",
            {"PROJECT": str(folder / "scan.rpcortho.json"), "REPORT_JSON": str(folder / "solve.json")},
        )
        r["gen"] = processing.run(
            "rpcortho:generaterpcvrt",
            {"PROJECT": str(folder / "scan.rpcortho.json"), "REPORT_JSON": str(folder / "gen.json")},
        )
        r["raw"] = processing.run(
            "rpcortho:generaterpcvrt",
            {
                "RAW": str(folder / "scan.tif"),
                "CAMERA": str(folder / "camera.json"),
                "FIDUCIALS": str(folder / "fiducials.csv"),
                "GCPS": str(folder / "gcps.csv"),
                "GCP_CRS": EOV,
                "OUTPUT": str(folder / "raw_route.vrt"),
                "REPORT_JSON": str(folder / "raw.json"),
            },
        )
        r["ortho"] = processing.run(
            "rpcortho:orthorectify",
            {
                "INPUT": r["gen"]["OUTPUT"],
                "DEM": str(folder / "dem.tif"),
                "TARGET_CRS": EOV,
                "OUTPUT": str(folder / "ortho.tif"),
            },
        )
        out[kind] = r
    return scene, out


def _vrt(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def _vrt_elements(path) -> list[bytes]:
    """The VRT's top-level elements, in a fixed order (an old RPB's domain is replaced in place)."""
    import xml.etree.ElementTree as ET

    return sorted(ET.tostring(child) for child in ET.fromstring(_vrt(path)))


@pytest.mark.parametrize("kind", KINDS[1:])
def test_generate_rpc_vrt_writes_the_same_rpcs_and_no_georeference(runs, kind):
    """Regression: the VRT copied the scan's world file / GeoTIFF geotransform and SRS, so QGIS
    and gdalwarp without -rpc placed the scan by them instead of by the RPCs."""
    scene, out = runs
    ref, got = out["none"], out[kind]
    for route in ("gen", "raw"):
        a, b = gdal.Open(ref[route]["OUTPUT"]), gdal.Open(got[route]["OUTPUT"])
        assert b.GetMetadata("RPC") == a.GetMetadata("RPC")  # identical strings: identical RPCs
        assert (b.RasterXSize, b.RasterYSize) == (scene.width, scene.height)
        assert b.GetGeoTransform(can_return_null=True) is None and b.GetProjection() == ""
        xml = _vrt(got[route]["OUTPUT"])
        assert "<GeoTransform" not in xml and "<SRS" not in xml
        # the whole VRT is the plain scan's VRT (the source is "scan.tif" beside it in both)
        assert _vrt_elements(got[route]["OUTPUT"]) == _vrt_elements(ref[route]["OUTPUT"])
        # GDAL's default transformer (gdalwarp without -rpc, QGIS) uses the RPCs
        # QGIS places the written VRT by its RPCs too (it warps it to WGS 84 on the fly)
        from qgis.core import QgsPointXY, QgsRasterLayer

        layer = QgsRasterLayer(got[route]["OUTPUT"], "rpc", "gdal")
        assert layer.isValid() and layer.crs().authid() == "EPSG:4326"
        lon, lat = float(b.GetMetadata("RPC")["LONG_OFF"]), float(b.GetMetadata("RPC")["LAT_OFF"])
        assert layer.extent().contains(QgsPointXY(lon, lat))
        t_default = gdal.Transformer(b, None, [])
        t_rpc = gdal.Transformer(b, None, ["METHOD=RPC"])
        pts = [[10.5, 20.5, 0.0], [scene.width - 3.5, scene.height / 2, 0.0]]
        assert np.allclose(t_default.TransformPoints(0, pts)[0], t_rpc.TransformPoints(0, pts)[0], atol=1e-12)
    # every figure the algorithms return is the same (solveorientation too)
    for alg in ("gen", "raw", "solve"):
        numbers = {k: v for k, v in ref[alg].items() if isinstance(v, (int, float))}
        assert numbers and {k: got[alg][k] for k in numbers} == numbers, alg


@pytest.mark.parametrize("kind", KINDS[1:])
def test_orthorectify_gives_the_same_orthophoto(runs, kind):
    scene, out = runs
    a, b = gdal.Open(out["none"]["ortho"]["OUTPUT"]), gdal.Open(out[kind]["ortho"]["OUTPUT"])
    assert b.GetGeoTransform() == a.GetGeoTransform()
    assert b.GetSpatialRef().IsSame(a.GetSpatialRef())
    arr = b.ReadAsArray()
    np.testing.assert_array_equal(arr, a.ReadAsArray())  # pixel-identical
    assert 0.3 < (arr > 0).mean() < 1.0  # and it is an orthophoto of the scan, not empty


def test_a_sidecar_beside_a_scan_with_a_world_file_is_written_with_a_warning(runs, tmp_path):
    """The .RPB cannot hide the scan's own .tfw (the user's file): the algorithm says so."""
    import processing
    from qgis.core import QgsProcessingFeedback

    _scene, out = runs
    folder = tmp_path / "rpb"
    shutil.copytree(out["tfw"]["folder"], folder)

    class Recorder(QgsProcessingFeedback):
        def __init__(self):
            super().__init__()
            self.warnings = []

        def pushWarning(self, warning):
            self.warnings.append(warning)

    fb = Recorder()
    processing.run(
        "rpcortho:generaterpcvrt",
        {"PROJECT": str(folder / "scan.rpcortho.json"), "FORMAT": 1, "REPORT_JSON": str(folder / "r.json")},
        feedback=fb,
    )
    assert os.path.exists(folder / "scan.RPB")
    assert any("scan.tfw" in w and "gdalwarp without -rpc" in w for w in fb.warnings), fb.warnings


def test_orthorectify_from_an_rpb_beside_a_scan_with_a_world_file(runs, tmp_path):
    """The RPB route: the scan (with its .tfw) is Orthorectify's input; the RPCs win there
    (gdalwarp -rpc), so the orthophoto is the one of the scan without a world file."""
    import processing

    _scene, out = runs
    orthos = {}
    for kind in ("none", "tfw"):
        folder = tmp_path / kind
        shutil.copytree(out[kind]["folder"], folder)
        processing.run(
            "rpcortho:generaterpcvrt",
            {
                "PROJECT": str(folder / "scan.rpcortho.json"),
                "FORMAT": 1,
                "REPORT_JSON": str(folder / "r.json"),
            },
        )
        res = processing.run(
            "rpcortho:orthorectify",
            {
                "INPUT": str(folder / "scan.tif"),
                "DEM": str(folder / "dem.tif"),
                "TARGET_CRS": EOV,
                "OUTPUT": str(folder / "ortho_rpb.tif"),
            },
        )
        orthos[kind] = gdal.Open(res["OUTPUT"])
    assert orthos["tfw"].GetGeoTransform() == orthos["none"].GetGeoTransform()
    np.testing.assert_array_equal(orthos["tfw"].ReadAsArray(), orthos["none"].ReadAsArray())
    # and it is the VRT route's orthophoto
    np.testing.assert_array_equal(
        orthos["tfw"].ReadAsArray(), gdal.Open(out["none"]["ortho"]["OUTPUT"]).ReadAsArray()
    )


def test_pushbroom_rpc_on_a_scene_with_a_world_file_and_its_own_earlier_rpb(provider_loaded, tmp_path):
    """Regression: after an RPB run, QGIS warped the raster by those RPCs, so the next run
    refused it ("size does not match": the warped layer's size); the VRT copied the .tfw."""
    import processing

    from core.pushbroom.metadata import write_pushbroom
    from tests.synthetic.pushbroom_scene import synthetic_liss3_document

    doc = synthetic_liss3_document(lines=1200, samples=2000)
    vrts = {}
    for kind in ("none", "tfw"):
        folder = tmp_path / kind
        folder.mkdir()
        meta, raster = str(folder / "scene.json"), str(folder / "scene.tif")
        write_pushbroom(doc, meta)
        ds = gdal.GetDriverByName("GTiff").Create(raster, 2000, 1200, 1, gdal.GDT_Byte, ["SPARSE_OK=TRUE"])
        del ds
        add_georeference(raster, kind)
        rpb = processing.run("rpcortho:pushbroomrpc", {"METADATA": meta, "RASTER": raster, "FORMAT": 1})
        assert rpb["OUTPUT"] == str(folder / "scene.RPB")
        res = processing.run("rpcortho:pushbroomrpc", {"METADATA": meta, "RASTER": raster, "FORMAT": 0})
        vrts[kind] = gdal.Open(res["OUTPUT"])
        assert vrts[kind].GetGeoTransform(can_return_null=True) is None
        assert (vrts[kind].RasterXSize, vrts[kind].RasterYSize) == (2000, 1200)
        assert res["GDAL_MAX_PX"] <= 0.05
    # the same RPCs: two fits of the same model are not bit-identical (coefficients differ by
    # ~1e-8), so compare what they do: the pixel of a grid of ground points
    from core.rpc import io as rpc_io

    a, b = rpc_io.read_rpc(vrts["none"]), rpc_io.read_rpc(vrts["tfw"])
    lon, lat, h = np.meshgrid(
        a.long_off + a.long_scale * np.linspace(-0.9, 0.9, 9),
        a.lat_off + a.lat_scale * np.linspace(-0.9, 0.9, 9),
        a.height_off + a.height_scale * np.linspace(-0.9, 0.9, 3),
    )
    ca, ra = a.ground_to_pixel(lon, lat, h)
    cb, rb = b.ground_to_pixel(lon, lat, h)
    assert max(np.nanmax(np.abs(cb - ca)), np.nanmax(np.abs(rb - ra))) < 1e-4  # px
    assert np.isfinite(ca).mean() > 0.9


def test_a_project_with_another_size_than_the_scan_is_refused(runs, tmp_path):
    """Regression: a project saved on a warped view (2030606's docks gave 1402 × 930 px for the
    1150 × 1150 px scan with an old RPB) was fitted over the wrong image without a word."""
    import processing
    from qgis.core import QgsProcessingException

    from core.project import document as pj

    _scene, out = runs
    folder = tmp_path / "warped"
    shutil.copytree(out["none"]["folder"], folder)
    ppath = str(folder / "scan.rpcortho.json")
    project = pj.load(ppath)
    project.image.width_px, project.image.height_px = 1402, 930
    pj.save(project, ppath)
    before = sorted(os.listdir(folder))
    with pytest.raises(QgsProcessingException, match="1402 × 930 px, but GDAL reads 1150 × 1150 px"):
        processing.run(
            "rpcortho:generaterpcvrt",
            {"PROJECT": ppath, "OUTPUT": str(folder / "new.vrt"), "REPORT_JSON": str(folder / "new.json")},
        )
    assert sorted(os.listdir(folder)) == before  # nothing written


# ------------------------------------------------------------------ formats and paths
FORMATS = {
    "uint16": dict(dtype=gdal.GDT_UInt16, scale=257),
    "rgb": dict(bands=3, options=["PHOTOMETRIC=RGB"]),
    "lzw": dict(options=["COMPRESS=LZW", "TILED=YES"]),
    "jpeg": dict(bands=3, options=["COMPRESS=JPEG", "PHOTOMETRIC=YCBCR", "JPEG_QUALITY=92"]),
    "bigtiff": dict(options=["BIGTIFF=YES"]),
    "space and non-ASCII path": dict(folder="régi légifotók 1953", name="szkennelt kép ő.tif"),
}


def _rewrite_scan(src: str, dst: str, dtype=gdal.GDT_Byte, bands=1, options=(), scale=1) -> None:
    """The scene's 8-bit scan as another format: band k of an RGB scan is (g, 255 − g, g // 2)."""
    g = gdal.Open(src).ReadAsArray().astype(np.uint16)
    arrs = [g, 255 - g, g // 2][:bands]
    ds = gdal.GetDriverByName("GTiff").Create(dst, g.shape[1], g.shape[0], bands, dtype, list(options))
    for i, a in enumerate(arrs, 1):
        ds.GetRasterBand(i).WriteArray(a * scale)
    ds = None


@pytest.mark.parametrize("fmt", list(FORMATS))
def test_scan_formats_and_paths_through_the_docks_and_both_algorithms(runs, make_docks, tmp_path, fmt):
    """Formats that already worked (documented): the dock opens the scan at its size in pixel
    space, Generate RPC VRT gives the plain scan's RPCs, Orthorectify the plain orthophoto
    (band by band; JPEG: the same geometry on lossy pixels)."""
    import processing

    from core.project import document as pj

    scene, out = runs
    ref = out["none"]
    spec = dict(FORMATS[fmt])
    folder = tmp_path / spec.pop("folder", "scans")
    folder.mkdir()
    scan = str(folder / spec.pop("name", "scan.tif"))
    _rewrite_scan(os.path.join(ref["folder"], "scan.tif"), scan, **spec)
    project = pj.load(os.path.join(ref["folder"], "scan.rpcortho.json"))
    project.image.path = scan
    project.settings.dem = os.path.join(ref["folder"], "dem.tif")
    ppath = pj.default_project_path(scan)
    pj.save(project, ppath)
    # the docks: the scan's size, the pixel-space canvas
    session, _stack, fid, _gcp = make_docks()
    assert fid.open_scan(scan)
    assert (session.width, session.height) == (scene.width, scene.height)
    e = fid.canvas.layer.extent()
    assert (e.xMinimum(), e.yMaximum(), e.xMaximum(), e.yMinimum()) == (0, 0, scene.width, -scene.height)
    assert len(session.fiducials) == len(scene.fiducials_px)  # the project beside it restored
    # Generate RPC VRT → the same RPCs; the VRT reads the scan's pixels through its relative source
    gen = processing.run("rpcortho:generaterpcvrt", {"PROJECT": ppath, "REPORT_JSON": str(folder / "g.json")})
    vrt = gdal.Open(gen["OUTPUT"])
    assert gen["OUTPUT"] == os.path.splitext(scan)[0] + ".vrt"
    assert vrt.GetMetadata("RPC") == gdal.Open(ref["gen"]["OUTPUT"]).GetMetadata("RPC")
    np.testing.assert_array_equal(vrt.ReadAsArray(), gdal.Open(scan).ReadAsArray())
    # Orthorectify → the plain orthophoto, band by band
    res = processing.run(
        "rpcortho:orthorectify",
        {
            "INPUT": gen["OUTPUT"],
            "DEM": project.settings.dem,
            "TARGET_CRS": EOV,
            "OUTPUT": str(folder / "o.tif"),
        },
    )
    a, b = gdal.Open(ref["ortho"]["OUTPUT"]), gdal.Open(res["OUTPUT"])
    assert b.GetGeoTransform() == a.GetGeoTransform()
    scan_ds = gdal.Open(scan)  # kept alive while its band is used
    assert b.RasterCount == scan_ds.RasterCount
    assert b.GetRasterBand(1).DataType == scan_ds.GetRasterBand(1).DataType
    plain = a.ReadAsArray().astype(np.int64)
    got = b.ReadAsArray().astype(np.int64).reshape(b.RasterCount, *plain.shape)
    valid = b.GetRasterBand(1).GetMaskBand().ReadAsArray() > 0
    if fmt != "jpeg":
        np.testing.assert_array_equal(valid, a.GetRasterBand(1).GetMaskBand().ReadAsArray() > 0)
    if fmt == "jpeg":  # lossy: the truth is the ortho of the decoded pixels in a plain GeoTIFF
        decoded = str(folder / "decoded.tif")
        gdal.Translate(decoded, scan, creationOptions=["PHOTOMETRIC=RGB"])
        from core.rpc import io as rpc_io

        rpc_io.write_vrt(decoded, rpc_io.read_rpc(gen["OUTPUT"]))
        truth = processing.run(
            "rpcortho:orthorectify",
            {
                "INPUT": str(folder / "decoded.vrt"),
                "DEM": project.settings.dem,
                "TARGET_CRS": EOV,
                "OUTPUT": str(folder / "truth.tif"),
            },
        )
        c = gdal.Open(truth["OUTPUT"])
        expected = c.ReadAsArray().astype(np.int64)
        valid = c.GetRasterBand(1).GetMaskBand().ReadAsArray() > 0
        np.testing.assert_array_equal(b.GetRasterBand(1).GetMaskBand().ReadAsArray() > 0, valid)
        # the lossy pixels change nothing of the geometry: a plain ortho of the scene's scan
        assert np.mean(valid != (a.GetRasterBand(1).GetMaskBand().ReadAsArray() > 0)) < 1e-4
    else:
        expected = [plain * spec.get("scale", 1), 255 - plain, plain // 2][: b.RasterCount]
    for band, want in zip(got, expected):
        np.testing.assert_array_equal(band[valid], want[valid])
