"""Property-based mutation fuzzing of every reader (tests/fuzz.py, tests/fuzz_targets.py).

Each case mutates a valid file (the example project, a camera JSON, fiducial / GCP /
distortion / calibration CSVs, a Georeferencer `.points` file, push-broom metadata), reads
it as the plugin does and, in half of the cases, uses the result (orientation of the
example project, the push-broom footprint). The only exceptions allowed are the project's own
(`core.OrientationError`: ProjectFileError, SensorModelError, InputError, …); a case that
takes longer than 10 s fails (hypothesis deadline). derandomize=True: the same cases on
every run. The case counts are printed at the end of the session (tests/conftest.py) and
`test_fuzz_case_count` checks that this module ran at least 10 000 of them.
"""

from __future__ import annotations

import datetime
import json
import random
import warnings

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from core._blas import single_threaded_blas
from tests import fuzz
from tests.fuzz_targets import targets

CASES = {
    "project": 1400,
    "camera": 1400,
    "fiducial_csv": 1200,
    "gcp_csv": 1200,
    "points": 1200,
    "distortion_csv": 1200,
    "calibration_csv": 1200,
    "pushbroom": 1400,
}
MIN_TOTAL = 10_000
SUFFIX = {"project": ".rpcortho.json", "camera": ".json", "pushbroom": ".json", "points": ".points"}


def _fuzz(kind: str, tmp_path_factory):
    seed, fn = targets()[kind]
    folder = tmp_path_factory.mktemp(f"fuzz_{kind}")
    path = str(folder / (kind + SUFFIX.get(kind, ".csv")))
    with open(path, "wb") as f:
        f.write(seed)
    fuzz.run_case(kind + " (seed)", lambda: fn(path))  # the unmutated file is accepted
    assert fuzz.COUNTS[kind + " (seed)"]["ok"] >= 1, f"the {kind} seed file is not accepted"
    is_json = SUFFIX.get(kind, ".csv").endswith("json")
    seed_doc = json.loads(seed) if is_json else seed.decode()

    @settings(
        max_examples=CASES[kind],
        derandomize=True,
        deadline=datetime.timedelta(seconds=10),
        database=None,
        suppress_health_check=list(HealthCheck),
    )
    # one integer per case, the mutation's own Random seeded by it: hypothesis sees a fixed
    # draw shape whatever the mutated document looks like (st.randoms() drew through
    # hypothesis, whose consistency check then tripped on document-dependent draw bounds)
    @given(seed=st.integers(min_value=0, max_value=2**63 - 1))
    def case(seed: int):
        rnd = random.Random(seed)
        data = fuzz.mutate_json(seed_doc, rnd) if is_json else fuzz.mutate_csv(seed_doc, rnd)
        with open(path, "wb") as f:
            f.write(data)
        use = rnd.random() < 0.5  # half the accepted files also go through the orientation (CPU)
        fuzz.run_case(kind, lambda: fn(path, use))

    with warnings.catch_warnings(), single_threaded_blas():
        warnings.simplefilter("ignore")
        case()


@pytest.mark.parametrize("kind", list(CASES))
def test_fuzz_reader_raises_only_project_errors(kind, tmp_path_factory):
    _fuzz(kind, tmp_path_factory)
    assert sum(fuzz.COUNTS[kind].values()) >= CASES[kind]


def test_fuzz_case_count():
    """Runs after the reader cases (same module, defined last)."""
    ran = {k: sum(fuzz.COUNTS[k].values()) for k in CASES}
    if not all(ran.values()):
        pytest.skip("not every fuzz target ran in this session (selected tests)")
    assert sum(ran.values()) >= MIN_TOTAL, ran
    # the mutations copy what they insert: a shared NASTY_VALUES entry mutated in place changed
    # later cases' data generation (hypothesis FlakyStrategyDefinition in full runs)
    assert repr(fuzz.NASTY_VALUES) == fuzz.NASTY_REPR
