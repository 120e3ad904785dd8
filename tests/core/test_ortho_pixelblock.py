"""core/ortho/pixelblock.py (issue 12): the block arithmetic in lattice-cell layout, float32.

The truth here is the method written out pixel by pixel in float64 — bilinear interpolation of
the node fields at each pixel centre, GDAL's bilinear DEM (cells ``⌊u − ½⌋``, weights ``u − ½ −
⌊u − ½⌋``) at the pixel's DEM position in the kinked cells, the correction ∂F/∂h·(h − ĥ) — on a
random map: random smooth node fields, random kinked cells, nodes off the DEM, blocks that start
and end inside lattice cells and on the last node.  (That the method itself equals GDAL's exact
transformer is tested against GDAL in test_ortho_pixel.py.)  This catches what the vectorised
layout can get wrong: tile indices, the padded last node, the references, the validity."""

from __future__ import annotations

import numpy as np
import pytest

from core.ortho import pixelblock, pixelwarp
from core.ortho.demedge import dem_heights_gdal
from core.ortho.pixelmap import PixelMap


def _random_map(
    seed: int, step: int = 16, nx: int = 23, ny: int = 17, off_dem: bool = False, shift_u: float = 0.0
) -> PixelMap:
    rng = np.random.default_rng(seed)
    gx, gy = np.meshgrid(np.arange(nx) * step + 0.5, np.arange(ny) * step + 0.5)
    rows_d, cols_d = 40, 50
    dem = 200.0 + 30.0 * rng.random((rows_d, cols_d))
    fields = {
        "col": 3000.0 + 1.02 * gx + 0.03 * gy + 0.4 * rng.random((ny, nx)),
        "row": 2000.0 - 0.02 * gx + 0.98 * gy + 0.4 * rng.random((ny, nx)),
        "u": 2.0 + gx / 9.0 + gy / 97.0 + 0.001 * rng.random((ny, nx)),
        "v": 1.5 + gy / 8.5 - gx / 120.0 + 0.001 * rng.random((ny, nx)),
        "dcol": 0.5 + 0.01 * rng.random((ny, nx)),
        "drow": -0.7 + 0.01 * rng.random((ny, nx)),
    }
    if off_dem:  # the last node columns leave the DEM
        fields["u"] += np.where(gx > (nx - 4) * step, 30.0, 0.0)
    fields["u"] += shift_u  # into the DEM's outer band (GDAL's edge rules) and beyond
    pm = PixelMap(step, nx, ny, fields, dem, (8000, 7000))
    node_h, inside = dem_heights_gdal(dem, fields["u"], fields["v"])
    pm.fields["h"] = np.where(np.isfinite(node_h), node_h, 215.0)
    kinked = rng.random((ny - 1, nx - 1)) < 0.3
    off = ~inside  # as build_pixel_map flags them: outside the window's cell centres
    off_cells = off[:-1, :-1] | off[:-1, 1:] | off[1:, :-1] | off[1:, 1:]
    pm.kinked = kinked | off_cells
    pm.off_dem = off_cells
    return pm


def _reference(pm: PixelMap, x0: int, y0: int, w: int, h: int):
    """Pixel by pixel, float64: (col, row, ok)."""
    s = pm.step_px
    xs, ys = np.meshgrid(np.arange(x0, x0 + w), np.arange(y0, y0 + h))
    i = np.minimum(xs // s, pm.nx - 2)
    j = np.minimum(ys // s, pm.ny - 2)
    tx, ty = (xs - i * s) / s, (ys - j * s) / s

    def bil(name):
        f = pm.fields[name]
        top = f[j, i] + tx * (f[j, i + 1] - f[j, i])
        bottom = f[j + 1, i] + tx * (f[j + 1, i + 1] - f[j + 1, i])
        return top + ty * (bottom - top)

    col, row = bil("col"), bil("row")
    kinked = pm.kinked[j, i]
    hh, _ = dem_heights_gdal(pm.dem, bil("u"), bil("v"))  # GDAL's rule (test_ortho_demedge.py)
    ok = np.isfinite(hh)
    dh = np.where(kinked & ok, hh - bil("h"), 0.0)
    col = col + bil("dcol") * dh
    row = row + bil("drow") * dh
    return col, row, ok | ~kinked


def _reference_field(pm: PixelMap, name: str, w: int, h: int) -> np.ndarray:
    """The field ``name`` bilinear at every pixel centre of [0, w) × [0, h)."""
    s = pm.step_px
    xs, ys = np.meshgrid(np.arange(w), np.arange(h))
    i, j = np.minimum(xs // s, pm.nx - 2), np.minimum(ys // s, pm.ny - 2)
    tx, ty = (xs - i * s) / s, (ys - j * s) / s
    f = pm.fields[name]
    top = f[j, i] + tx * (f[j, i + 1] - f[j, i])
    bottom = f[j + 1, i] + tx * (f[j + 1, i + 1] - f[j + 1, i])
    return top + ty * (bottom - top)


BLOCKS = [
    (0, 0, 64, 48),
    (5, 3, 100, 77),
    (16, 32, 48, 16),
    (0, 0, 353, 257),
    (340, 250, 13, 7),
    (352, 256, 1, 1),
    (7, 37, 200, 1),  # rows inside one cell row: only those rows computed
    (0, 41, 353, 5),
]


@pytest.mark.parametrize("off_dem, shift_u", [(False, 0.0), (True, 0.0), (False, 6.6), (False, -2.3)])
@pytest.mark.parametrize("seed", [1, 2])
def test_block_positions_equal_the_method_pixel_by_pixel(seed, off_dem, shift_u):
    """shift_u 6.6: the right nodes in the outer band (nearest cell) and off the DEM; −2.3: the
    left ones in the extrapolated half cell, the nearest-cell band and off it."""
    pm = _random_map(seed, off_dem=off_dem, shift_u=shift_u)
    assert (pm.nx - 1) * pm.step_px == 352 and (pm.ny - 1) * pm.step_px == 256  # the last node's pixel
    for block in BLOCKS:
        col, row, ok = pm.coords(*block)
        rc, rr, rok = _reference(pm, *block)
        assert col.shape == rc.shape == ok.shape
        assert (ok == rok).all(), block
        d = np.hypot(col - rc, row - rr)[rok]
        if not d.size:  # the last pixel, off the DEM
            continue
        assert d.max() < 2e-3, (block, d.max())  # float32 relative to the block's references
        assert np.median(d) < 2e-4
    if off_dem or shift_u:
        assert not pm.coords(0, 0, 353, 257)[2].all()
    if shift_u:
        col, row, ok = pm.coords(0, 0, 353, 257)
        rc, rr, rok = _reference(pm, 0, 0, 353, 257)
        u = _reference_field(pm, "u", 353, 257)
        band = rok & ((u < 0.5) | (u > pm.dem.shape[1] - 0.5))
        assert band.sum() > 100 and np.hypot(col - rc, row - rr)[band].max() < 2e-3


def test_the_window_index_picks_the_pixel_containing_the_position():
    """pixelwarp._Worker: the index into the source window it asks for is ⌊row⌋ · width + ⌊col⌋
    of the window, the positions outside the source masked."""
    pm = _random_map(3, off_dem=True)
    pm.source_size = (3250, 2150)  # the right part of the block falls outside the source

    class Plan:
        pixel_map = pm

    block = (0, 0, 353, 257)
    (c0, r0, c1, r1), index, bad = pixelwarp._Worker(Plan())(block)
    col, row, ok = pm.coords(*block)
    inside = ok & (col >= 0) & (row >= 0) & (col < 3250) & (row < 2150)
    assert bad is not None and (bad == ~inside).all() and inside.sum() > 1000
    want = (np.floor(row[inside]) - r0) * (c1 - c0) + np.floor(col[inside]) - c0
    got = index[inside]
    near_edge = (np.abs(col - np.round(col)) < 1e-3) | (np.abs(row - np.round(row)) < 1e-3)
    assert (got == want)[~near_edge[inside]].all()
    assert index.min() >= 0 and index.max() < (c1 - c0) * (r1 - r0)
    assert c0 == int(np.floor(col[inside].min())) and c1 == int(np.floor(col[inside].max())) + 1


@pytest.mark.parametrize("block_px", [(1024, 512), (64, 32)])
def test_the_verification_rows_get_the_warp_s_positions_bit_for_bit(monkeypatch, block_px):
    """pixel_map_deviation measures ``coords(0, y, w, 1)``; the warp computes whole canonical
    blocks.  Both give every pixel the same float32 value (the references are per canonical
    block), so what is verified is what is warped.  With small canonical blocks a request crossing
    several of them gets each one's references, one crossing a row of blocks is cut at its edge
    (coords); all equal the pixel-by-pixel method."""
    monkeypatch.setattr(pixelblock, "BLOCK_PX", block_px)
    pm = _random_map(4, off_dem=True)
    w, h = 353, 257
    bw, bh = block_px
    warped = {}
    for by in range(0, h, bh):
        for bx in range(0, w, bw):
            cw, ch = min(bw, w - bx), min(bh, h - by)
            c, r, cref, rref, _ = pixelblock.block_positions(pm, bx, by, cw, ch)
            assert (cref == cref[0]).all() and (rref == rref[0]).all()
            warped[(bx, by)] = (c.astype(np.float64) + cref, r.astype(np.float64) + rref)
    for y in (0, 5, 31, 32, 100, 255, 256):
        col, row, _ = pm.coords(0, y, w, 1)
        for x0 in range(0, w, bw):
            wc, wr = warped[(x0, y // bh * bh)]
            assert np.array_equal(col[0, x0 : x0 + bw], wc[y % bh]), (y, x0)
            assert np.array_equal(row[0, x0 : x0 + bw], wr[y % bh]), (y, x0)
    col, row, ok = pm.coords(0, 0, w, h)
    rc, rr, rok = _reference(pm, 0, 0, w, h)
    assert (ok == rok).all() and np.hypot(col - rc, row - rr)[rok].max() < 2e-3
    with pytest.raises(ValueError, match="canonical block"):
        pixelblock.block_positions(pm, 0, bh - 1, 4, 2)
