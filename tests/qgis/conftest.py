"""Fixtures shared by the QGIS tests: the plugin's Processing provider, the synthetic scene
written as an orientation project, and the Fiducials/Ground control docks.

A test module that needs another set-up defines a fixture of the same name; it wins.
"""

from __future__ import annotations

import pytest

from tests.qgis.test_docks_support import CANVAS_PX, close_docks, prepare_canvas


@pytest.fixture(scope="module")
def provider_loaded(qgis_iface, qgis_processing):
    """The plugin loaded, its Processing provider registered (initProcessing); unloaded after the module."""
    import rpc_ortho

    plugin = rpc_ortho.classFactory(qgis_iface)
    plugin.initProcessing()
    yield
    plugin.unload()


@pytest.fixture(scope="session")
def write_scene_project():
    """`write(folder, pixel_size_um) -> (scene, paths)`: the synthetic photo
    (tests/synthetic/frame_scene.py) written to `folder` (scan, DEM, camera, measurements; no
    truth ortho) with its orientation project (`paths["project"]`)."""
    from tests.synthetic import frame_scene as sc

    def write(folder: str, pixel_size_um: float):
        scene = sc.build_scene(pixel_size_um=pixel_size_um)
        paths = sc.write_scene(scene, folder, truth_ortho=False)
        sc.write_project(scene, paths)
        return scene, paths

    return write


@pytest.fixture
def make_docks(qgis_iface, qgis_new_project):
    """`make(shown=True) -> (session, stack, fid, gcp)`: new docks on one session, on a new project.

    shown: the docks are shown with their scan canvases CANVAS_PX square and exposed (for clicks).
    Every dock made is cleaned up and deleted after the test.
    """
    from rpc_ortho.ui import create_docks

    made = []

    def make(shown: bool = True):
        session, stack, fid, gcp = create_docks(qgis_iface)
        made.append((fid, gcp))
        if shown:
            for d in (fid, gcp):
                d.canvas.setFixedSize(CANVAS_PX, CANVAS_PX)
                d.show()
                prepare_canvas(d.canvas)
        return session, stack, fid, gcp

    yield make
    for fid, gcp in made:
        close_docks(fid, gcp)
