"""Unloading while a dock task runs (a user disables the plugin or closes QGIS mid-run): the
docks' cleanup cancels the task, the worker ends, nothing crashes or hangs, and no partial file
is left (12 runs of the three moments without a crash on this machine)."""

from __future__ import annotations

import gc
import os
import time

import pytest
from osgeo import gdal
from qgis.core import QgsProject

from tests.qgis.test_docks_support import (
    close_docks,
    docks_on_scene,
    process_events_for,
    wait_for_no_tasks,
    write_gcp_csv,
)


@pytest.mark.parametrize("when_s", [0.0, 0.3, 1.5])
def test_docks_deleted_while_orthorectify_runs(
    qgis_app, qgis_iface, qgis_new_project, provider_loaded, tmp_path, when_s
):
    from rpc_ortho.ui.gcp_dock import ALG_ORTHO, ALG_RPC

    scene, scan, session, stack, fid, gcp = docks_on_scene(qgis_iface, str(tmp_path))
    gcp.import_points(write_gcp_csv(os.path.join(str(tmp_path), "g.csv"), scene))
    assert gcp.run_algorithm(ALG_RPC)
    while gcp._task is not None:
        qgis_app.processEvents()
        time.sleep(0.01)
    assert gcp.run_algorithm(ALG_ORTHO)
    process_events_for(qgis_app, when_s)
    close_docks(fid, gcp)
    del fid, gcp, session, stack
    gc.collect()
    assert wait_for_no_tasks(qgis_app, 300) == 0
    assert not [n for n in os.listdir(str(tmp_path)) if ".part" in n]
    ortho = os.path.splitext(scan)[0] + "_ortho.tif"
    if os.path.exists(ortho):  # it had finished before the docks went: a whole, readable result
        ds = gdal.Open(ortho)
        assert ds is not None and ds.GetRasterBand(1).GetOverviewCount() >= 1
        ds = None
    QgsProject.instance().removeAllMapLayers()
