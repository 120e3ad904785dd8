"""Property-based fuzzing of the algorithms' parameters at their core entry points
(tests/fuzz_params.py): `core.ortho.plan_orthorectify` (what Orthorectify checks and plans
before it writes) and the three RPC fits of Generate RPC VRT (terrain-independent, closed
form, GCP-only) with random height ranges, orders and regularizations. Only the project's
own errors may come out; no case may take longer than 10 s (hypothesis deadline);
derandomized. Counts go to tests/fuzz.py's summary."""

from __future__ import annotations

import datetime
import os
import random
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import core.ortho as ortho
from core._blas import single_threaded_blas
from core.project import document as pj
from core.project.orientation import solve_project
from core.rpc import fit as rpc_fit
from tests import fuzz, fuzz_params
from tests.core.test_ortho import make_scene
from tests.fuzz_targets import EXAMPLE

PLAN_CASES = 150
FIT_CASES = 300


def _settings(n: int):
    return settings(
        max_examples=n,
        derandomize=True,
        deadline=datetime.timedelta(seconds=10),
        database=None,
        suppress_health_check=list(HealthCheck),
    )


@pytest.fixture(scope="module")
def small_scene(tmp_path_factory):
    return make_scene(str(tmp_path_factory.mktemp("fuzz_plan")), width=240, height=220)


def test_fuzz_orthorectify_parameters(small_scene):
    sc = small_scene
    out = os.path.join(sc["folder"], "o.tif")

    @_settings(PLAN_CASES)
    @given(rnd=st.randoms(use_true_random=False))
    def case(rnd: random.Random):
        kw = fuzz_params.ortho_kwargs(rnd, sc["centre"])
        fuzz.run_case(
            "orthorectify plan parameters", lambda: ortho.plan_orthorectify(sc["src"], sc["dem"], out, **kw)
        )

    case()
    assert sum(fuzz.COUNTS["orthorectify plan parameters"].values()) >= PLAN_CASES


@pytest.fixture(scope="module")
def solution():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return solve_project(pj.load(EXAMPLE))


def test_fuzz_rpc_fit_parameters(solution):
    s = solution
    sensor = s.sensor()
    g = s.gcps
    zs = [q.z for q in g]
    lon, lat, h = s.frame.to_geodetic(np.array([q.x for q in g]), np.array([q.y for q in g]), np.array(zs))
    col, row = np.array([q.col for q in g]), np.array([q.row for q in g])

    @_settings(FIT_CASES)
    @given(rnd=st.randoms(use_true_random=False), method=st.sampled_from(["terrain", "closed", "gcp"]))
    def case(rnd: random.Random, method: str):
        kw = fuzz_params.fit_kwargs(rnd, (min(zs), max(zs)))

        def fit():
            if method == "terrain":
                return rpc_fit.fit_rpc_terrain_independent(
                    sensor, kw["height_range"], order=kw["order"], regularization=kw["regularization"]
                )
            if method == "closed":
                return rpc_fit.fit_rpc_closed_form(s.photo, s.frame, kw["height_range"], sensor=sensor)
            return rpc_fit.fit_rpc_from_gcps(
                lon,
                lat,
                h,
                col,
                row,
                order=kw["order"],
                regularization=kw["regularization"],
                width=s.photo.width,
                height=s.photo.height,
            )

        fuzz.run_case(f"RPC fit parameters ({method})", fit)

    with warnings.catch_warnings(), single_threaded_blas():
        warnings.simplefilter("ignore")
        case()
    assert (
        sum(sum(c.values()) for k, c in fuzz.COUNTS.items() if k.startswith("RPC fit parameters"))
        >= FIT_CASES
    )
