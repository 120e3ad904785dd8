"""settings.geoid_grid is a grid file name or path, never PROJ syntax (it was pasted
unescaped into a PROJ pipeline: "egm96_15.gtx +step +proj=affine +zoff=100" added 100 m)."""

from __future__ import annotations

import os
import shutil

import numpy as np
import pytest

from core.errors import InputError, ProjectFileError
from core.geodesy import HeightConverter, check_grid_name, proj_search_paths
from core.project import document as pj
from core.project.orientation import solve_project
from tests.core.test_orientation import synthetic_project

INJECTED = "egm96_15.gtx +step +proj=affine +zoff=100"


@pytest.fixture(scope="module")
def egm96():
    try:
        return HeightConverter("egm96_15.gtx")
    except InputError as exc:  # pragma: no cover - proj-data missing
        pytest.skip(str(exc))


@pytest.mark.parametrize(
    "grid", [INJECTED, "egm96_15.gtx,other.gtx", "@egm96_15.gtx", '"egm96_15.gtx"', "+grids=egm96_15.gtx"]
)
def test_proj_syntax_is_refused(grid, egm96):
    with pytest.raises(InputError, match="grid file name or path"):
        HeightConverter(grid)
    with pytest.raises(InputError):
        check_grid_name(grid)


def test_the_injected_pipeline_no_longer_adds_100_m(egm96):
    """On the old code HeightConverter(INJECTED) gave N + 100 m."""
    try:
        n = HeightConverter(INJECTED).geoid_undulation(19.0, 47.5)
    except InputError:
        return
    assert abs(float(n) - float(egm96.geoid_undulation(19.0, 47.5))) < 1e-6  # pragma: no cover


def test_a_path_with_spaces_is_a_grid_path(egm96, tmp_path):
    found = [os.path.join(d, "egm96_15.gtx") for d in proj_search_paths()]
    src = next((p for p in found if os.path.isfile(p)), None)
    if src is None:  # pragma: no cover
        pytest.skip("egm96_15.gtx is not a file in PROJ's search paths")
    folder = tmp_path / "my geoids"
    folder.mkdir()
    path = folder / "egm 96.gtx"
    shutil.copyfile(src, path)
    lon, lat = np.array([18.0, 19.5, 21.0]), np.array([46.0, 47.5, 48.0])
    n = HeightConverter(str(path)).geoid_undulation(lon, lat)
    assert np.allclose(n, egm96.geoid_undulation(lon, lat))


def test_the_project_file_refuses_proj_syntax_in_geoid_grid(tmp_path):
    _, project = synthetic_project(5)
    project.settings.height_mode = "ellipsoidal"
    project.settings.geoid_grid = "egm96_15.gtx"
    doc = pj.project_to_dict(project, str(tmp_path))
    assert pj.project_from_dict(doc, str(tmp_path)).settings.geoid_grid == "egm96_15.gtx"
    doc["settings"]["geoid_grid"] = INJECTED
    with pytest.raises(ProjectFileError, match="settings.geoid_grid"):
        pj.project_from_dict(doc, str(tmp_path))


def test_solving_with_an_injected_grid_fails_instead_of_shifting_100_m(egm96):
    _, project = synthetic_project(7)
    project.settings.height_mode = "ellipsoidal"
    project.settings.geoid_grid = "egm96_15.gtx"
    ref = solve_project(project)
    project.settings.geoid_grid = INJECTED
    with pytest.raises(InputError):
        sol = solve_project(project)
        assert abs(sol.exterior.z0 - ref.exterior.z0) < 1e-6  # old code: 100 m higher


@pytest.mark.parametrize(
    "text", ["\x00", "a\x00b.gtx", "EPSG:99999999", "{", "PROJCS[", "+proj=longlat", " ", INJECTED]
)
def test_the_dem_geoid_refuses_anything_but_a_grid_or_a_vertical_crs(text):
    from core.ortho.dem_heights import check_geoid

    with pytest.raises(InputError):
        check_geoid(text)


def test_the_dem_geoid_accepts_grids_and_vertical_crs():
    from core.ortho.dem_heights import check_geoid

    for text in ("egm96_15.gtx", "/data/geoids/my geoid.tif", "EPSG:3855", "EPSG:5773"):
        assert check_geoid(text) == text
