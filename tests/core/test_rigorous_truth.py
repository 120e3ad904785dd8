"""The default geometry against a physically exact photo (tests/physical_truth.py).

The truth is an ECEF camera over a WGS84 terrain with ≥ 300 m of relief, rays traced in
ECEF (in vacuum, or bent through the ICAO standard atmosphere), built without the
plugin's code. Fiducials and GCPs are measured exactly; the project goes through the
real path: solve_project → FrameSensor → terrain-independent RPC fit → VRT → GDAL's RPC
transformer with RPC_DEM (what gdalwarp does for every orthophoto pixel). For each of
169 check points over the whole image the error is where the orthophoto puts the
ground point: GDAL's pixel for the surveyed point is traced back to the terrain by the
truth, and the horizontal distance between the two ground points is the orthophoto's
displacement (m, and in GSD = scan pixel × photo scale).

Run as a module to print the figures:  .venv/bin/python -m tests.core.test_rigorous_truth
"""

from __future__ import annotations

import os

import numpy as np
import pyproj
import pytest
from osgeo import gdal, osr

from core.project import document as pj
from core.project.orientation import solve_project
from core.rpc import fit as rpc_fit
from core.rpc import io as rpc_io
from tests.physical_truth import PhysicalPhoto, Terrain, horizontal_distance_m

gdal.UseExceptions()

# (id, focal mm, photo scale number, scan pixel µm, object CRS, camera lon°, lat°, tilts °)
# "…_coarse": the same photo scanned at 280 µm, small enough to render and orthorectify
SCENES = {
    "c88_1:30000_eov": (88.0, 30000.0, 70.0, "EPSG:23700", 19.05, 47.45, (1.6, -1.1, 32.0)),
    "c152_1:40000_utm": (152.0, 40000.0, 50.0, "EPSG:32634", 21.6, 47.9, (-0.9, 1.4, -118.0)),
    "c88_1:20000_utm": (88.0, 20000.0, 70.0, "EPSG:32634", 20.4, 46.6, (0.7, 1.9, 71.0)),
}
COARSE = {"c88_1:30000_eov_coarse": (88.0, 30000.0, 280.0, "EPSG:23700", 19.05, 47.45, (1.6, -1.1, 32.0))}
FIDUCIALS_MM = {
    "1": (-110.0, 110.0),
    "2": (110.0, 110.0),
    "3": (110.0, -110.0),
    "4": (-110.0, -110.0),
    "5": (0.0, 112.0),
    "6": (112.0, 0.0),
    "7": (0.0, -112.0),
    "8": (-112.0, 0.0),
}


class Scene:
    """A physical photo, its exact measurements, the project a user would build and the check points."""

    def __init__(self, name: str, atmosphere: bool, tmp_dir: str):
        focal, scale, pixel_um, crs, lon, lat, tilt = {**SCENES, **COARSE}[name]
        self.name, self.crs, self.tmp = name, crs, tmp_dir
        self.terrain = Terrain(lon, lat)
        mean_h = self.terrain.base_m + 0.5 * self.terrain.relief_m
        self.photo = PhysicalPhoto(
            lon, lat, mean_h + focal * 1e-3 * scale, tilt, focal, pixel_um, self.terrain, atmosphere
        )
        self.gsd_m = pixel_um * 1e-6 * scale
        w, h = self.photo.width, self.photo.height
        self._to_crs = pyproj.Transformer.from_crs("EPSG:4326", crs, always_xy=True)
        # GCPs: a 4 × 4 grid over the photo; check points: 13 × 13 over the whole image, edges included
        f = np.array([0.06, 0.36, 0.64, 0.94])
        gc, gr = np.meshgrid(f * w, f * h)
        self.gcp_px = np.column_stack([gc.ravel(), gr.ravel()])
        self.gcp_ground = self.photo.pixel_to_ground(gc.ravel(), gr.ravel())
        f = np.linspace(0.0, 1.0, 13)
        cc, cr = np.meshgrid(f * w, f * h)
        self.check_px = np.column_stack([cc.ravel(), cr.ravel()])
        self.check_ground = self.photo.pixel_to_ground(cc.ravel(), cr.ravel())
        hs = self.check_ground[2]
        self.height_range = (float(hs.min()) - 30.0, float(hs.max()) + 30.0)
        self.scan = self._write_scan()
        self.dem = self._write_dem()

    def project(self, **settings) -> pj.Project:
        fid_px = {k: self.photo.mm_to_pixel(*v) for k, v in FIDUCIALS_MM.items()}
        lon, lat, h = self.gcp_ground
        x, y = self._to_crs.transform(lon, lat)
        return pj.Project(
            image=pj.ImageInfo(self.scan, self.photo.width, self.photo.height),
            camera=pj.CameraCalibration(focal_mm=self.photo.focal_mm, fiducials_mm=dict(FIDUCIALS_MM)),
            object_crs=self.crs,
            fiducials=[pj.FiducialMeasurement(k, float(c), float(r)) for k, (c, r) in fid_px.items()],
            gcps=[
                pj.ControlPoint(f"G{i}", float(c), float(r), float(xx), float(yy), float(zz))
                for i, ((c, r), xx, yy, zz) in enumerate(zip(self.gcp_px, x, y, h))
            ],
            settings=pj.Settings(**{"dem": self.dem, **settings}),
        )

    def _write_scan(self) -> str:
        path = os.path.join(self.tmp, f"{self.name.replace(':', '_')}_scan.tif")
        if not os.path.exists(path):
            ds = gdal.GetDriverByName("GTiff").Create(
                path, self.photo.width, self.photo.height, 1, gdal.GDT_Byte, ["SPARSE_OK=TRUE"]
            )
            ds.FlushCache()
            del ds
        return path

    def _write_dem(self) -> str:
        """The terrain on a 20 m grid in the object CRS (heights at cell centres)."""
        path = os.path.join(self.tmp, f"{self.name.replace(':', '_')}_dem.tif")
        lon, lat, _ = self.check_ground
        x, y = self._to_crs.transform(lon, lat)
        cell = 20.0
        x0, y1 = np.floor(x.min() / cell) * cell - 1000, np.ceil(y.max() / cell) * cell + 1000
        nx = int((x.max() - x0 + 1000) / cell) + 1
        ny = int((y1 - y.min() + 1000) / cell) + 1
        xs = x0 + cell * (np.arange(nx) + 0.5)
        ys = y1 - cell * (np.arange(ny) + 0.5)
        gx, gy = np.meshgrid(xs, ys)
        glon, glat = self._to_crs.transform(gx, gy, direction="INVERSE")
        z = self.terrain.height(glon, glat).astype(np.float32)
        ds = gdal.GetDriverByName("GTiff").Create(path, nx, ny, 1, gdal.GDT_Float32)
        ds.SetGeoTransform((x0, cell, 0.0, y1, 0.0, -cell))
        srs = osr.SpatialReference()
        srs.SetFromUserInput(self.crs)
        ds.SetProjection(srs.ExportToWkt())
        ds.GetRasterBand(1).WriteArray(z)
        ds = None
        return path

    def orthophoto_errors(self, **settings) -> dict:
        """Solve with `settings`, fit and write the RPC, and measure where GDAL's RPC + DEM
        chain puts each check point: max/RMS displacement (m, GSD) and the solution."""
        solution = solve_project(self.project(**settings))
        fit = rpc_fit.fit_rpc_terrain_independent(
            solution.sensor(), self.height_range, orientation=solution.resection
        )
        tag = "_".join(f"{k}-{v}" for k, v in sorted(settings.items()))
        vrt = rpc_io.write_vrt(
            self.scan,
            fit.rpc,
            out_path=os.path.join(self.tmp, f"{self.name.replace(':', '_')}_{tag}.vrt"),
            overwrite=True,
        )
        ds = gdal.Open(vrt)
        tr = gdal.Transformer(
            ds, None, ["METHOD=RPC", f"RPC_DEM={self.dem}", "RPC_DEMINTERPOLATION=bilinear"]
        )
        lon, lat, _ = self.check_ground
        pts, ok = tr.TransformPoints(1, list(zip(lon, lat, np.zeros(lon.size))))
        pts = np.asarray(pts, float)
        assert all(ok)
        ds = tr = None
        # the ground that truly appears at the pixel GDAL takes for each check point
        lon2, lat2, _ = self.photo.pixel_to_ground(pts[:, 0], pts[:, 1])
        d = horizontal_distance_m(lon, lat, lon2, lat2)
        return {
            "max_m": float(d.max()),
            "rms_m": float(np.sqrt(np.mean(d**2))),
            "max_gsd": float(d.max() / self.gsd_m),
            "rms_gsd": float(np.sqrt(np.mean(d**2)) / self.gsd_m),
            "max_px": float(
                np.max(np.hypot(pts[:, 0] - self.check_px[:, 0], pts[:, 1] - self.check_px[:, 1]))
            ),
            "rpc_fit_max_px": float(fit.max_px),
            "solution": solution,
        }

    def render_coordinate_scan(self, grid: int = 61) -> tuple[str, float]:
        """A 2-band Float32 scan whose pixels hold the easting and northing (object CRS, m,
        relative to the first GCP) of the ground each pixel truly sees — traced on a
        `grid` × `grid` lattice and interpolated bicubically. After orthorectification
        (bilinear) each orthophoto pixel then holds the ground it shows, so its value minus
        its own position is the orthophoto's displacement there. Returns the path and the
        interpolation's own max error (m) at 200 traced random pixels."""
        from scipy.interpolate import RectBivariateSpline

        w, h = self.photo.width, self.photo.height
        t = np.linspace(0.0, 1.0, grid)
        gc, gr = t * w, t * h
        cc, rr = np.meshgrid(gc, gr)
        lon, lat, _ = self.photo.pixel_to_ground(cc, rr)
        x, y = self._to_crs.transform(lon, lat)
        self.origin = (float(x[0, 0]), float(y[0, 0]))
        fx = RectBivariateSpline(gr, gc, x - self.origin[0], kx=3, ky=3)
        fy = RectBivariateSpline(gr, gc, y - self.origin[1], kx=3, ky=3)
        rng = np.random.default_rng(5)
        pc, pr = rng.uniform(0, w, 200), rng.uniform(0, h, 200)
        tl, tb, _ = self.photo.pixel_to_ground(pc, pr)
        tx, ty = self._to_crs.transform(tl, tb)
        err = np.hypot(
            fx(pr, pc, grid=False) + self.origin[0] - tx, fy(pr, pc, grid=False) + self.origin[1] - ty
        )
        path = os.path.join(self.tmp, f"{self.name.replace(':', '_')}_coords.tif")
        ds = gdal.GetDriverByName("GTiff").Create(path, w, h, 2, gdal.GDT_Float32)
        centres_c, centres_r = np.arange(w) + 0.5, np.arange(h) + 0.5
        ds.GetRasterBand(1).WriteArray(fx(centres_r, centres_c).astype(np.float32))
        ds.GetRasterBand(2).WriteArray(fy(centres_r, centres_c).astype(np.float32))
        ds.FlushCache()
        del ds
        return path, float(err.max())

    def orthophoto_displacements(self, **settings) -> dict:
        """The real orthophoto (core/ortho/, bilinear) of the coordinate scan with the RPCs of
        `settings`: max/RMS displacement over every orthophoto pixel away from the scan edge."""
        import core.ortho as ortho

        scan, interp_m = self.render_coordinate_scan()
        solution = solve_project(self.project(**settings))
        fit = rpc_fit.fit_rpc_terrain_independent(
            solution.sensor(), self.height_range, orientation=solution.resection
        )
        tag = "_".join(f"{k}-{v}" for k, v in sorted(settings.items()))
        vrt = rpc_io.write_vrt(
            scan, fit.rpc, out_path=os.path.join(self.tmp, f"coords_{tag}.vrt"), overwrite=True
        )
        out = os.path.join(self.tmp, f"coords_{tag}_ortho.tif")
        # at half the GSD: where an output pixel is larger than the scan's ground pixel, GDAL
        # widens the bilinear kernel and its taps' centroid moves by up to ~0.15 px (a
        # resampling effect on this measurement, not geometry: 1.2 m at the full GSD here)
        plan = ortho.plan_orthorectify(
            vrt, self.dem, out, self.crs, resolution_m=self.gsd_m / 2, resampling="bilinear", nodata=-1e6
        )
        ortho.run_orthorectify(plan)
        ds = gdal.Open(out)
        gt = ds.GetGeoTransform()
        vx = ds.GetRasterBand(1).ReadAsArray().astype(float)
        vy = ds.GetRasterBand(2).ReadAsArray().astype(float)
        ds = None
        xs = gt[0] + gt[1] * (np.arange(vx.shape[1]) + 0.5) - self.origin[0]
        ys = gt[3] + gt[5] * (np.arange(vx.shape[0]) + 0.5) - self.origin[1]
        gx, gy = np.meshgrid(xs, ys)
        valid = (np.abs(vx) < 1e5) & (np.abs(vy) < 1e5)
        # away from the scan's edge (bilinear needs both neighbours): 2 output pixels in
        inner = valid.copy()
        for axis in (0, 1):
            for shift in (-2, -1, 1, 2):
                inner &= np.roll(valid, shift, axis=axis)
        d = np.hypot(vx - gx, vy - gy)[inner]
        return {
            "max_m": float(d.max()),
            "rms_m": float(np.sqrt(np.mean(d**2))),
            "max_gsd": float(d.max() / self.gsd_m),
            "pixels": int(d.size),
            "interpolation_max_m": interp_m,
            "solution": solution,
        }


@pytest.fixture(scope="module")
def scenes(tmp_path_factory):
    tmp = str(tmp_path_factory.mktemp("truth"))
    cache = {}

    def get(name, atmosphere):
        if (name, atmosphere) not in cache:
            cache[name, atmosphere] = Scene(name, atmosphere, tmp)
        return cache[name, atmosphere]

    return get


def test_the_truth_has_the_relief_and_scales_asked_for(scenes):
    for name in SCENES:
        s = scenes(name, False)
        lo, hi = s.height_range
        assert hi - lo - 60.0 >= 300.0  # relief over the photo's check points
        z_cam = s.photo.centre
        assert np.isfinite(z_cam).all()
        # the truth's exact GCPs reproject (traced rays) on their pixels by construction; check
        # the scale: GSD 1.4–2.8 m, the footprint of a 23 cm photo 4.6–9.2 km
        assert 1.0 < s.gsd_m < 3.0


@pytest.mark.parametrize("name", list(SCENES))
def test_default_frame_orthophoto_is_within_a_tenth_of_a_gsd_in_vacuum(scenes, name):
    """Vacuum truth: the default frame (ENU through ECEF), refraction off (there is no air)."""
    s = scenes(name, False)
    assert pj.Settings().frame == "enu"
    e = s.orthophoto_errors(refraction=False)
    assert e["max_gsd"] < 0.1, e


@pytest.mark.parametrize("name", list(SCENES))
def test_projected_frame_reports_its_cost_within_20_percent_of_the_measured_error(scenes, name):
    s = scenes(name, False)
    e = s.orthophoto_errors(frame="projected", refraction=False)
    cost = e["solution"].frame_cost
    assert e["max_gsd"] > 0.2  # the flat frame is measurably off for these photos …
    assert abs(cost["max_m"] - e["max_m"]) < 0.2 * e["max_m"], (cost, e)  # … and says by how much
    assert any("flat projected frame" in w for w in e["solution"].warnings)


@pytest.mark.parametrize("name", list(SCENES))
def test_refraction_corrected_by_default_and_its_error_without(scenes, name):
    """Truth traced through the ICAO standard atmosphere: the defaults (ENU, refraction on)
    stay within 0.1 GSD; without the correction the error is shown (and larger)."""
    s = scenes(name, True)
    assert pj.Settings().refraction is True
    with_corr = s.orthophoto_errors()
    without = s.orthophoto_errors(refraction=False)
    assert with_corr["max_gsd"] < 0.1, with_corr
    assert without["max_gsd"] > 2 * with_corr["max_gsd"], (with_corr, without)
    rep = with_corr["solution"].photo.refraction
    assert rep is not None and rep.k_urad > 10.0


def test_reports_state_the_flat_frame_cost_and_the_refraction(scenes):
    """JSON, HTML and the text log carry the flat frame's cost (and its warning) and the
    refraction's size at the image edge, equal to an independent evaluation."""
    from core import report as rp
    from core.project.orientation import format_orientation_report, orientation_report

    s = scenes("c88_1:30000_eov", True)
    flat = solve_project(s.project(frame="projected"))
    rep = rp.report_from_orientation(orientation_report(flat), flat.project)
    cost = rep["geometry"]["flat_frame_cost"]
    assert cost["max_m"] == flat.frame_cost["max_m"] and cost["heights"] == "dem"
    assert cost["warning"] is True and cost["max_gsd"] > 0.2
    page = rp.render_html(rep)
    assert f'data-key="geometry.flat_frame_cost.max_gsd">{cost["max_gsd"]:.2f}<' in page
    assert "WARNING" in page and any("flat projected frame" in n for n in rep["notes"])
    text = format_orientation_report(flat)
    assert "flat projected frame's cost" in text and f"{cost['max_m']:.3f} m" in text

    # without a readable DEM the cost is taken over the height range (the GCPs' heights)
    nodem = solve_project(s.project(frame="projected", dem=os.path.join(s.tmp, "missing.tif")))
    assert nodem.frame_cost["heights"] == "height range"
    assert nodem.frame_cost["max_m"] == nodem.frame_cost["range_max_m"]
    assert abs(nodem.frame_cost["max_m"] - cost["max_m"]) < 0.2 * cost["max_m"]

    sol = solve_project(s.project())
    rep = rp.report_from_orientation(orientation_report(sol), sol.project)
    assert rep["geometry"]["frame"] == "enu" and rep["geometry"]["flat_frame_cost"] is None
    refr = rep["geometry"]["refraction"]
    # independently: Bertram's K (ASPRS Manual) from the camera's and the GCPs' mean height,
    # at the corner of the scan (its half-width in mm · √2)
    big_h = float(sol.centre_crs[2]) / 1000.0
    small_h = float(np.mean(s.gcp_ground[2])) / 1000.0
    k = 2410 * big_h / (big_h**2 - 6 * big_h + 250) - 2410 * small_h**2 / (
        (small_h**2 - 4 * small_h + 250) * big_h
    )
    r = 0.5 * s.photo.width * s.photo.pixel_mm * np.sqrt(2.0)
    edge_um = k * 1e-3 * (r + r**3 / s.photo.focal_mm**2)
    assert refr["applied"] is True and refr["k_urad"] == pytest.approx(k, rel=1e-9)
    assert refr["edge_um"] == pytest.approx(edge_um, rel=1e-6)
    assert refr["edge_px"] == pytest.approx(edge_um / 70.0, rel=1e-6)
    assert f'data-key="geometry.refraction.edge_um">{edge_um:.1f}<' in rp.render_html(rep)
    assert "corrected" in format_orientation_report(sol)


def test_the_orthophoto_itself_is_within_a_tenth_of_a_gsd(tmp_path):
    """core/ortho/'s real orthophoto (bilinear) of a scan whose pixels hold their true ground
    coordinates: at every orthophoto pixel the default is within 0.1 GSD, with the atmosphere
    traced; the flat frame is off by its reported cost."""
    s = Scene("c88_1:30000_eov_coarse", True, str(tmp_path))
    e = s.orthophoto_displacements()
    assert e["interpolation_max_m"] < 0.01 * s.gsd_m  # the rendering itself is exact enough
    assert e["pixels"] > 2_000_000
    assert e["max_gsd"] < 0.1, e
    flat = s.orthophoto_displacements(frame="projected")
    cost = flat["solution"].frame_cost
    assert abs(cost["max_m"] - flat["max_m"]) < 0.2 * flat["max_m"], (cost, flat)


def _figures():
    import tempfile

    tmp = tempfile.mkdtemp(prefix="rpc_truth_")
    for name in SCENES:
        vac = Scene(name, False, tmp)
        atm = Scene(name, True, tmp)
        enu = vac.orthophoto_errors(refraction=False)
        flat = vac.orthophoto_errors(frame="projected", refraction=False)
        cost = flat["solution"].frame_cost
        a_on = atm.orthophoto_errors()
        a_off = atm.orthophoto_errors(refraction=False)
        print(
            f"{name}: GSD {vac.gsd_m:.2f} m, heights {vac.height_range[0]:.0f}–{vac.height_range[1]:.0f} m\n"
            f"  vacuum, default ENU:        max {enu['max_gsd']:.3f} GSD ({enu['max_m']:.3f} m), "
            f"RMS {enu['rms_gsd']:.3f} GSD\n"
            f"  vacuum, projected frame:    max {flat['max_gsd']:.3f} GSD ({flat['max_m']:.3f} m); "
            f"reported cost {cost['max_m']:.3f} m = {cost['max_gsd']:.3f} GSD "
            f"({100 * (cost['max_m'] / flat['max_m'] - 1):+.1f} %; over the height range "
            f"{cost['range_max_m']:.3f} m)\n"
            f"  atmosphere, defaults:       max {a_on['max_gsd']:.3f} GSD ({a_on['max_m']:.3f} m), "
            f"K {a_on['solution'].photo.refraction.k_urad:.1f} µrad\n"
            f"  atmosphere, refraction off: max {a_off['max_gsd']:.3f} GSD ({a_off['max_m']:.3f} m)"
        )


if __name__ == "__main__":
    _figures()
    import tempfile

    s = Scene("c88_1:30000_eov_coarse", True, tempfile.mkdtemp(prefix="rpc_truth_"))
    for kw in ({}, {"refraction": False}, {"frame": "projected"}):
        e = s.orthophoto_displacements(**kw)
        extra = ""
        if e["solution"].frame_cost:
            extra = f"; reported cost {e['solution'].frame_cost['max_m']:.3f} m"
        print(
            f"orthophoto of the 280 µm scan (GSD {s.gsd_m:.1f} m), {kw or 'defaults'}: max "
            f"{e['max_gsd']:.4f} GSD ({e['max_m']:.3f} m), RMS {e['rms_m']:.3f} m over "
            f"{e['pixels']} px{extra}"
        )
