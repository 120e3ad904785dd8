"""core/ortho/nodes.py (issue 12): RPC Ortho's evaluation of the per-pixel lattice nodes against
GDAL's own transformers — the exact RPC + DEM one the plain command uses at every node, and the
RPC one at constant heights for ∂F/∂h — on DEMs aligned with the target, in EPSG:4326, in UTM,
with a rotated geotransform and with edges under the output grid; and the fallback to GDAL's
transformers, with its logged reason, when ours is not replicated or disagrees."""

from __future__ import annotations

import math
import os
import threading

import numpy as np
import pytest
from osgeo import gdal, osr

import core.ortho as ortho
from core.ortho import nodes, pixelmap, verify
from core.ortho.inputs import _transform
from core.rpc.model import RpcModel
from tests.core.test_ortho import _reprojected_dem, make_scene


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    return make_scene(str(tmp_path_factory.mktemp("nodes")))


def _rotated_dem(scene, angle_deg: float, half_m: float | None = None) -> str:
    """The scene's DEM heights on a grid rotated by ``angle_deg`` about its centre (a rotated
    geotransform), cropped to ``half_m`` around the centre if given."""
    src = gdal.Open(scene["dem"])
    z = src.ReadAsArray()
    gt = src.GetGeoTransform()
    cell = gt[1]
    if half_m is not None:
        k = max(0, (z.shape[0] - int(math.ceil(2 * half_m / cell))) // 2)
        z = z[k : z.shape[0] - k, k : z.shape[1] - k]
    n_rows, n_cols = z.shape
    cx, cy = scene["centre"]
    c, s = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    w2, h2 = n_cols * cell / 2, n_rows * cell / 2
    rgt = (cx - c * w2 - s * h2, c * cell, s * cell, cy - s * w2 + c * h2, s * cell, -c * cell)
    path = os.path.join(scene["folder"], f"dem_rot{angle_deg:g}_{half_m}.tif")
    ds = gdal.GetDriverByName("GTiff").Create(path, n_cols, n_rows, 1, gdal.GDT_Float32)
    ds.SetGeoTransform(rgt)
    ds.SetProjection(src.GetProjection())
    ds.GetRasterBand(1).WriteArray(z)
    ds = None
    return path


def _edge_dem(scene) -> str:
    """A DEM rotated by 45° and cropped to just cover the image's footprint: the corners of the
    output grid (the footprint's bounding box) fall off it."""
    plan = ortho.plan_orthorectify(
        scene["src"], scene["dem"], os.path.join(scene["folder"], "fp.tif"), "EPSG:23700"
    )
    d = plan.coverage.footprint - np.array(scene["centre"])
    c = math.cos(math.radians(45.0))
    half = float(np.abs(np.column_stack([c * (d[:, 0] + d[:, 1]), c * (d[:, 1] - d[:, 0])])).max()) + 40.0
    return _rotated_dem(scene, 45.0, half)


def _dem_case(scene, case: str) -> str:
    if case == "aligned":
        return scene["dem"]
    if case == "rotated":
        return _rotated_dem(scene, 20.0)
    if case == "edge":
        return _edge_dem(scene)
    return _reprojected_dem(scene, int(case))


def _plan(scene, dem: str, out: str, target: str = "EPSG:23700"):
    return ortho.plan_orthorectify(scene["src"], dem, os.path.join(scene["folder"], out), target)


def _gdal_at_nodes(plan, src: str) -> tuple[np.ndarray, np.ndarray]:
    pm = plan.pixel_map
    gx, gy = np.meshgrid(np.arange(pm.nx) * pm.step_px + 0.5, np.arange(pm.ny) * pm.step_px + 0.5)
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    exact, ok = _transform(verify._output_transformer(plan, gdal.Open(src)), 1, pts)
    return exact, ok


@pytest.mark.parametrize("case", ["aligned", "4326", "32634", "rotated", "edge", "geographic target"])
def test_every_node_equals_gdal_s_exact_transformer(scene, case):
    """At every node (not only the check nodes): the same validity as GDAL's exact RPC + DEM
    transformer and the same source position to ≤ 1e-6 px; at the edge DEM, nodes off it; into a
    geographic target CRS (its GSD in degrees) PROJ still on the coarse lattice."""
    if case == "geographic target":
        plan = _plan(scene, scene["dem"], "nodes_geo.tif", "EPSG:4326")
    else:
        plan = _plan(scene, _dem_case(scene, case), f"nodes_{case}.tif")
    assert plan.method == "per-pixel", plan.method_reason
    pm = plan.pixel_map
    assert pm.checks["node_evaluation"] == "RPC Ortho", pm.checks["node_reason"]
    assert pm.checks["proj_lattice_px"] > pm.step_px  # PROJ on the coarse lattice, interpolated
    exact, ok = _gdal_at_nodes(plan, scene["src"])
    assert (pm.fields["col"].ravel() > -1e6)[ok].all()
    if case == "edge":
        assert 0 < (~ok).sum() < 0.3 * ok.size and pm.off_dem.any()
        # a node off the DEM carries F at a virtual height (the nearest DEM cell's), for the
        # interpolation only: its cells are flagged, each of their pixels gets its own DEM rule
        off = (~ok).reshape(pm.ny, pm.nx)
        touching = off[:-1, :-1] | off[:-1, 1:] | off[1:, :-1] | off[1:, 1:]
        assert pm.off_dem[touching].all() and pm.kinked[touching].all()
    else:
        assert ok.all()
    d = np.hypot(pm.fields["col"].ravel()[ok] - exact[ok, 0], pm.fields["row"].ravel()[ok] - exact[ok, 1])
    assert d.max() <= nodes.NODE_AGREEMENT_PX
    assert pm.checks["node_check_max_px"] <= nodes.NODE_AGREEMENT_PX
    assert "evaluated by RPC Ortho, equal to GDAL's transformer to" in plan.method_reason


def test_the_height_derivative_equals_gdal_s_at_constant_heights(scene):
    """∂F/∂h of ours against the central difference of GDAL's RPC transformer at RPC_HEIGHT h ± 0.5 m
    (its error, δ²/6 · ∂³F/∂h³, is below 1e-9 px/m here) at every node, on and off the image."""
    plan = _plan(scene, scene["dem"], "dh.tif")
    pm = plan.pixel_map
    src = gdal.Open(scene["src"])
    gx, gy = np.meshgrid(np.arange(pm.nx) * pm.step_px + 0.5, np.arange(pm.ny) * pm.step_px + 0.5)
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    geo, _ = nodes.node_geodesy(plan, gdal.Open(scene["dem"]), pm.nx, pm.ny, pm.step_px)
    rpc = RpcModel.from_gdal_metadata(src.GetMetadata("RPC"))
    dst = gdal.GetDriverByName("MEM").Create("", 1, 1, 1, gdal.GDT_Byte)
    dst.SetGeoTransform(plan.geotransform)
    dst.SetProjection(plan.target_wkt)
    for h in (120.0, 310.0):
        at = [
            _transform(gdal.Transformer(src, dst, ["METHOD=RPC", f"RPC_HEIGHT={h + dh!r}"]), 1, pts)[0]
            for dh in (-0.5, 0.5)
        ]
        ours = nodes.rpc_pixel(rpc, geo[:, 0], geo[:, 1], np.full(len(pts), h))
        assert np.abs(ours[:, :2] - _transform(
            gdal.Transformer(src, dst, ["METHOD=RPC", f"RPC_HEIGHT={h!r}"]), 1, pts
        )[0]).max() <= nodes.NODE_AGREEMENT_PX  # fmt: skip
        assert np.abs(ours[:, 2:] - (at[1] - at[0])).max() <= 1e-6
        assert np.abs(ours[:, 2:]).max() > 0.01  # the height moves the source position


def test_a_disagreeing_evaluation_falls_back_to_gdal_with_the_reason(scene, monkeypatch):
    """Ours off by 1e-5 px (> NODE_AGREEMENT_PX): the check against GDAL catches it, GDAL's
    transformers evaluate the nodes (equal to its exact transformer, the method still
    verified), and the reason is in the plan's geometry note."""
    real = nodes.rpc_pixel
    monkeypatch.setattr(nodes, "rpc_pixel", lambda *a: real(*a) + np.array([1e-5, 0.0, 0.0, 0.0]))
    plan = _plan(scene, _reprojected_dem(scene, 4326), "fallback.tif")
    assert plan.method == "per-pixel"
    pm = plan.pixel_map
    assert pm.checks["node_evaluation"] == "GDAL's transformers"
    assert pm.checks["node_reason"].startswith(
        "RPC Ortho's evaluation differed from GDAL's transformer by 1e-05 px"
    )
    note = [n for n in plan.notes if n.startswith("geometry:")][0]
    assert "GDAL's transformer at 3 heights because RPC Ortho's evaluation differed" in note
    exact, ok = _gdal_at_nodes(plan, scene["src"])
    assert ok.all()
    d = np.hypot(pm.fields["col"].ravel() - exact[:, 0], pm.fields["row"].ravel() - exact[:, 1])
    assert d.max() <= 1e-9


def test_an_option_ours_does_not_replicate_leaves_the_nodes_to_gdal(scene):
    """A transformer option outside what ours replicates (here RPC_HEIGHT_SCALE) and a compound
    DEM whose heights GDAL would shift vertically: GDAL's transformers, with the reason."""
    plan = _plan(scene, scene["dem"], "option.tif")
    plan.transformer_options = [*plan.transformer_options, "RPC_HEIGHT_SCALE=1.0"]
    assert pixelmap.choose_pixel_map(plan, gdal.Open(scene["src"]))
    pm = plan.pixel_map
    assert pm.checks["node_evaluation"] == "GDAL's transformers"
    assert pm.checks["node_reason"] == (
        "the transformer option RPC_HEIGHT_SCALE=1.0 is not replicated by RPC Ortho's evaluation"
    )
    assert "because the transformer option RPC_HEIGHT_SCALE=1.0 is not replicated" in plan.method_reason
    compound = os.path.join(scene["folder"], "dem_compound.tif")
    ds = gdal.Translate(compound, scene["dem"])
    srs = osr.SpatialReference()
    srs.SetFromUserInput("EPSG:23700+5787")  # EOV + EOMA 1980 height
    ds.SetSpatialRef(srs)
    ds = None
    plan.transformer_options = [o for o in plan.transformer_options if o.startswith("RPC_DEM")]
    dem = gdal.Open(compound)
    assert nodes.own_evaluation_unavailable(plan, dem).startswith("GDAL shifts the compound DEM's heights")
    plan.transformer_options.append("RPC_DEM_APPLY_VDATUM_SHIFT=FALSE")
    assert nodes.own_evaluation_unavailable(plan, dem) == ""
    bad = gdal.GetDriverByName("MEM").Create("", 1, 1)
    md = gdal.Open(scene["src"]).GetMetadata("RPC")
    bad.SetMetadata({**md, "LINE_NUM_COEFF": " ".join(md["LINE_NUM_COEFF"].split()[:19])}, "RPC")
    why = nodes.rpc_model(bad)
    assert why.startswith("RPC Ortho cannot read the RPCs (") and "LINE_NUM_COEFF has 19 values" in why


def test_the_proj_lattice_falls_back_to_every_node_when_its_interpolation_errs(scene, monkeypatch):
    """PROJ interpolated from the coarse lattice is checked at the coarse cells' centres: made
    to err there (a kink, as a grid-based datum shift would have), PROJ runs at every node."""
    real = nodes._projector
    calls = []

    def bent(plan, dem_ds):
        proj = real(plan, dem_ds)

        def bent_proj(pts):
            out = proj(pts)
            calls.append(len(pts))
            if len(calls) == 2:  # the check at the coarse cells' centres
                out[:, 0] += 1e-9
            return out

        return bent_proj

    monkeypatch.setattr(nodes, "_projector", bent)
    plan = _plan(scene, _reprojected_dem(scene, 4326), "projfall.tif")
    pm = plan.pixel_map
    assert pm.checks["proj_lattice_px"] == pm.step_px and pm.checks["proj_points"] == pm.nodes
    assert pm.checks["proj_ground_px"] > nodes.PROJ_TOLERANCE_GROUND_PX
    assert pm.checks["node_evaluation"] == "RPC Ortho"


def test_threads_give_the_same_rows_and_nodes_and_a_cancel_stops_them(scene):
    """The exact sample rows and our nodes computed in two threads are those of one thread, bit for
    bit; a cancel while the rows are verified stops the planning (and its threads)."""
    plan = _plan(scene, _reprojected_dem(scene, 4326), "threads.tif")
    src = gdal.Open(scene["src"])
    plan.threads = 1
    one = verify._exact_rows(plan, src, 9)
    plan.threads = 2
    two = verify._exact_rows(plan, src, 9)
    assert all((a == b).all() for r1, r2 in zip(one, two) for a, b in zip(r1, r2))
    pm = plan.pixel_map
    geo, _ = nodes.node_geodesy(plan, gdal.Open(_reprojected_dem(scene, 4326)), pm.nx, pm.ny, pm.step_px)
    rpc = RpcModel.from_gdal_metadata(src.GetMetadata("RPC"))
    h = pm.fields["h"].ravel()
    assert (nodes.own_nodes(rpc, geo, h, 200.0, 1) == nodes.own_nodes(rpc, geo, h, 200.0, 2)).all()
    before = threading.active_count()
    state = {"map": False, "rows": 0}

    def progress(f, msg):  # cancel at the 3rd row of the verification, after the map
        state["map"] |= msg == "the per-pixel map"
        state["rows"] += state["map"] and msg == "verifying the geometry"
        return state["rows"] < 3

    with pytest.raises(ortho.WarpCancelledError):
        ortho.plan_orthorectify(
            scene["src"],
            _reprojected_dem(scene, 4326),
            os.path.join(scene["folder"], "cancel_rows.tif"),
            "EPSG:23700",
            threads=2,
            progress=progress,
        )
    assert state["rows"] == 3 and threading.active_count() == before
