"""Profile: the per-pixel warp with its overviews computed in memory against the warp followed
by BuildOverviews("AVERAGE") on the reopened file (the same plan, the same product), and a
third variant (not the product's code: patched here) that flushes GDAL's block cache after
every row of blocks, to see whether NUM_THREADS compression overlapping the warp pays.

    .venv/bin/python bench/ortho_overviews.py --data-dir bench/output --size 6000x5700 --dem 4326

Prints wall and CPU (process time, all threads) of run_orthorectify per variant and run, and
checks that both products have the same pixels at every level.  Not a timed test: the figures
move with the machine's load; compare CPU times on a shared machine.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

import numpy as np  # noqa: E402
from osgeo import gdal  # noqa: E402

import core.ortho as ortho  # noqa: E402
from core.ortho import pixelwarp, warp  # noqa: E402


def _levels(path: str) -> list[np.ndarray]:
    ds = gdal.Open(path)
    band = ds.GetRasterBand(1)
    return [band.ReadAsArray()] + [band.GetOverview(i).ReadAsArray() for i in range(band.GetOverviewCount())]


def _flushing_rows():
    """_OverviewRows.add patched to call FlushCache after each finished row of blocks (every
    block in the cache is complete then: rows of blocks and whole rows of overview blocks)."""
    real = pixelwarp._OverviewRows.add

    def add(self, arr, x0, y0):
        ok = real(self, arr, x0, y0)
        if ok and x0 + arr.shape[2] >= self.size[0]:
            self.ds.FlushCache()
        return ok

    return real, add


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data-dir", default=os.path.join(ROOT, "bench", "output"))
    ap.add_argument("--size", default="6000x5700")
    ap.add_argument("--dem", default="4326", choices=("aligned", "4326", "utm"))
    ap.add_argument("--runs", type=int, default=2)
    ap.add_argument("--out-dir", default=None, help="where the products go (default: a temporary folder)")
    a = ap.parse_args()
    dem = os.path.join(a.data_dir, f"dem_{a.size}" + ("" if a.dem == "aligned" else "_" + a.dem) + ".tif")
    vrt = os.path.join(a.data_dir, f"in_{a.size}.vrt")
    out_dir = a.out_dir or tempfile.mkdtemp(prefix="ortho_ovr_")
    real = warp._overviews_in_warp
    variants = {"BuildOverviews after": lambda plan: [], "in memory": real, "in memory, flushed": real}
    real_add, flushing_add = _flushing_rows()
    paths = {}
    for run in range(a.runs):
        for name, fn in variants.items():
            out = os.path.join(out_dir, name.replace(" ", "_") + ".tif")
            plan = ortho.plan_orthorectify(vrt, dem, out, "EPSG:23700")
            assert plan.method == "per-pixel", plan.method
            warp._overviews_in_warp = fn
            pixelwarp._OverviewRows.add = flushing_add if name.endswith("flushed") else real_add
            try:
                t0, c0 = time.perf_counter(), time.process_time()
                ortho.run_orthorectify(plan)
                wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            finally:
                warp._overviews_in_warp = real
                pixelwarp._OverviewRows.add = real_add
            paths[name] = out
            mb = os.path.getsize(out) / 1e6
            print(f"run {run + 1} {name:>20}: wall {wall:5.2f} s, CPU {cpu:5.2f} s, {mb:.1f} MB")
    ref, *others = (_levels(p) for p in paths.values())
    same = all(len(o) == len(ref) and all(np.array_equal(x, y) for x, y in zip(o, ref)) for o in others)
    print(f"levels {[x.shape[::-1] for x in ref]}: identical pixels in the three: {same}")


if __name__ == "__main__":
    main()
