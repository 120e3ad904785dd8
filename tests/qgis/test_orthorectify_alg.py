"""`rpcortho:orthorectify` through processing.run: the result, and each bad input as a clear
QgsProcessingException (no traceback, nothing half-written)."""

from __future__ import annotations

import os

import numpy as np
import pytest
from osgeo import gdal

from tests.core.test_ortho import make_scene


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    return make_scene(str(tmp_path_factory.mktemp("alg_ortho")))


def _run(params, feedback=None):
    import processing
    from qgis.core import QgsProcessingContext

    return processing.run("rpcortho:orthorectify", params, context=QgsProcessingContext(), feedback=feedback)


def _params(scene, out, **kw):
    p = {"INPUT": scene["src"], "DEM": scene["dem"], "TARGET_CRS": "EPSG:23700", "OUTPUT": out}
    p.update(kw)
    return p


def test_registered_with_help_on_every_parameter(provider_loaded):
    from qgis.core import QgsApplication

    alg = QgsApplication.processingRegistry().algorithmById("rpcortho:orthorectify")
    assert alg is not None and alg.name() == "orthorectify"
    names = {p.name() for p in alg.parameterDefinitions()}
    assert {
        "INPUT",
        "DEM",
        "HEIGHT_MODE",
        "TARGET_CRS",
        "RESOLUTION",
        "RESAMPLING",
        "EXTENT",
        "NODATA",
        "ALPHA",
        "COG",
        "OVERVIEWS",
        "ERROR_THRESHOLD",
        "THREADS",
        "WARP_MEMORY",
        "DEM_MISSING_HEIGHT",
        "OUTPUT",
    } <= names
    for p in alg.parameterDefinitions():
        assert p.help(), p.name()
    assert alg.shortHelpString()


def test_orthorectify_in_process(provider_loaded, scene):
    from qgis.core import QgsProcessingFeedback

    out = os.path.join(scene["folder"], "ortho_alg.tif")

    class Recorder(QgsProcessingFeedback):
        def __init__(self):
            super().__init__()
            self.commands, self.infos, self.steps = [], [], []
            self.progressChanged.connect(self.steps.append)

        def pushCommandInfo(self, info):
            self.commands.append(info)

        def pushInfo(self, info):
            self.infos.append(info)

    fb = Recorder()
    res = _run(_params(scene, out), fb)
    fb.progressChanged.disconnect()
    assert res["OUTPUT"] == out
    ds = gdal.Open(out)
    assert ds.GetSpatialRef().GetAuthorityCode(None) == "23700"
    assert ds.GetGeoTransform()[1] == pytest.approx(1.0)  # the GSD estimate, rounded
    assert ds.GetRasterBand(1).GetOverviewCount() >= 1
    assert res["GSD_M"] == pytest.approx(1.0, rel=0.01)
    # nearest neighbour: the exact position at every pixel (no -et approximation), verified
    assert res["ERROR_THRESHOLD_PX"] == 0.0 and 0 < res["MAX_DEVIATION_PX"] <= 0.05
    assert any("exact position at every pixel" in i for i in fb.infos)  # the per-pixel method
    assert "evaluated by RPC Ortho at every output pixel" in res["GDALWARP_COMMAND"]
    assert not ds.GetMetadata("GEOLOCATION")
    assert fb.commands and fb.commands[0].startswith("gdalwarp -rpc -to RPC_DEM=")
    assert res["GDALWARP_COMMAND"] == fb.commands[0]
    assert any("height mode: consistent" in i for i in fb.infos)
    assert fb.steps and max(fb.steps) == pytest.approx(100.0)
    # the orthophoto has the texture where the footprint is
    arr = ds.ReadAsArray()
    assert 0.5 < (arr > 0).mean() < 1.0


def test_explicit_resolution_extent_and_alpha(provider_loaded, scene):
    out = os.path.join(scene["folder"], "ortho_small.tif")
    x, y = scene["centre"]
    ext = f"{x - 100:.3f},{x + 100:.3f},{y - 50:.3f},{y + 50:.3f} [EPSG:23700]"
    _run(_params(scene, out, RESOLUTION=2.0, EXTENT=ext, ALPHA=True, RESAMPLING=1, ERROR_THRESHOLD=0.02))
    ds = gdal.Open(out)
    assert (ds.RasterXSize, ds.RasterYSize) == (100, 50)
    assert ds.RasterCount == 2
    assert ds.GetRasterBand(2).GetColorInterpretation() == gdal.GCI_AlphaBand
    assert np.all(ds.GetRasterBand(2).ReadAsArray() == 255)  # the centre is all inside the footprint


@pytest.mark.parametrize("threshold", [-1.0, 0.02])
def test_alpha_band_with_either_method(provider_loaded, scene, threshold):
    """The alpha band is made the same way through the DEM grid (default) and through -et;
    the two orthophotos agree where both have data."""
    out = os.path.join(scene["folder"], f"ortho_alpha_{threshold:g}.tif")
    res = _run(_params(scene, out, ALPHA=True, RESAMPLING=1, ERROR_THRESHOLD=threshold))
    ds = gdal.Open(out)
    assert ds.RasterCount == 2 and ds.GetRasterBand(2).GetColorInterpretation() == gdal.GCI_AlphaBand
    assert ds.GetRasterBand(1).GetNoDataValue() is None
    alpha = ds.GetRasterBand(2).ReadAsArray()
    assert 0.5 < (alpha == 255).mean() < 1.0 and set(np.unique(alpha)) <= {0, 255}
    assert (res["ERROR_THRESHOLD_PX"] == 0.0) == (threshold < 0)


def _expect_error(params, pattern, feedback=None):
    from qgis.core import QgsProcessingException

    with pytest.raises(QgsProcessingException) as e:
        _run(params, feedback)
    assert pattern in str(e.value), str(e.value)
    assert "Traceback" not in str(e.value)
    return str(e.value)


def test_raster_without_rpcs(provider_loaded, scene, tmp_path):
    plain = str(tmp_path / "plain.tif")
    gdal.GetDriverByName("GTiff").Create(plain, 20, 20, 1).FlushCache()
    _expect_error(_params(scene, str(tmp_path / "o.tif"), INPUT=plain), "raster has no RPC metadata")


def test_dem_not_covering_the_footprint(provider_loaded, tmp_path):
    sc = make_scene(str(tmp_path), dem_keep="west")
    out = str(tmp_path / "o.tif")
    msg = _expect_error(_params(sc, out), "the DEM covers")
    assert "missing: " in msg and "east" in msg.split("missing: ")[1]
    assert not os.path.exists(out)
    # a constant height for the missing part, only when asked
    res = _run(_params(sc, out, DEM_MISSING_HEIGHT=200.0))
    assert os.path.exists(res["OUTPUT"])


def test_output_in_a_missing_folder(provider_loaded, scene, tmp_path):
    out = str(tmp_path / "missing" / "folder" / "o.tif")
    _expect_error(_params(scene, out), "does not exist")
    assert not os.path.exists(os.path.dirname(out))


def test_target_crs_without_inverse(provider_loaded, scene, tmp_path):
    _expect_error(_params(scene, str(tmp_path / "o.tif"), TARGET_CRS="EPSG:4978"), "geocentric")
    _expect_error(
        _params(
            scene, str(tmp_path / "o2.tif"), TARGET_CRS="PROJ4:+proj=airy +lat_0=47 +lon_0=19 +datum=WGS84"
        ),
        "no inverse",
    )


def test_cancel_during_the_warp(provider_loaded, scene, tmp_path):
    from qgis.core import QgsProcessingFeedback

    out = str(tmp_path / "cancelled.tif")
    with open(out, "wb") as f:
        f.write(b"earlier result")

    class CancelAt20(QgsProcessingFeedback):
        def __init__(self):
            super().__init__()
            self.progressChanged.connect(self._check)  # a bound method: no reference cycle

        def _check(self, p):
            if p >= 20:
                self.cancel()

    fb = CancelAt20()
    _expect_error(_params(scene, out), "Cancelled", feedback=fb)
    with open(out, "rb") as f:
        assert f.read() == b"earlier result"
    assert not [n for n in os.listdir(tmp_path) if ".part" in n]


@pytest.mark.parametrize("cancel_at", [0.5, 5.0, 12.0, 60.0, 95.0])
def test_cancel_at_any_moment_including_the_planning(provider_loaded, scene, tmp_path, cancel_at):
    """Regression (issue 10 §5): during "Checking the inputs…" (the planning: footprint, exact
    nodes, verification) the bar sat at 0 % and cancel was ignored until the warp began. Now
    the bar moves there (its first PLAN_SHARE) and a cancel at any moment stops the run at the
    next check: an existing output untouched, no temporary file left."""
    from qgis.core import QgsProcessingFeedback
    from rpc_ortho.provider.orthorectify import PLAN_SHARE

    out = str(tmp_path / "ortho.tif")
    with open(out, "wb") as f:
        f.write(b"earlier result")

    class CancelAt(QgsProcessingFeedback):
        def __init__(self):
            super().__init__()
            self.steps, self.after, self.commands = [], [], []
            self.progressChanged.connect(self._check)

        def _check(self, p):
            (self.after if self.isCanceled() else self.steps).append(p)
            if p >= cancel_at:
                self.cancel()

        def pushCommandInfo(self, info):
            self.commands.append(info)
            super().pushCommandInfo(info)

    fb = CancelAt()
    _expect_error(_params(scene, out), "Cancelled", feedback=fb)
    fb.progressChanged.disconnect()
    with open(out, "rb") as f:
        assert f.read() == b"earlier result"
    assert not [n for n in os.listdir(tmp_path) if n != "ortho.tif"], os.listdir(tmp_path)
    assert len(fb.after) <= 1, "stopped at the first check after the cancel"
    if cancel_at < 100 * PLAN_SHARE:
        # cancelled while planning: the warp never started (its command is logged just before)
        assert not fb.commands
        # the bar stays in the planning share (it may reach its end: the last check is the "planned" tick)
        assert fb.steps and max(fb.steps) <= 100 * PLAN_SHARE
        assert len({round(p, 2) for p in fb.steps}) >= (3 if cancel_at > 1 else 2)
    else:
        assert fb.commands and max(fb.steps) >= 100 * PLAN_SHARE
