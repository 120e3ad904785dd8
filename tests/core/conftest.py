"""Fixtures shared by the core tests.

`doc` and `model`: the synthetic IRS-1C LISS-III-like push-broom scene of
tests/synthetic/pushbroom_scene.py (default parameters), as its metadata document and as the
PushbroomModel read from it; one of each per test module. A module that needs another
scene defines its own `doc` (tests/core/test_pushbroom_io.py does); it wins.
"""

from __future__ import annotations

import pytest

from core.pushbroom.metadata import pushbroom_from_dict
from tests.synthetic.pushbroom_scene import synthetic_liss3_document


@pytest.fixture(scope="module")
def doc():
    return synthetic_liss3_document()


@pytest.fixture(scope="module")
def model(doc):
    return pushbroom_from_dict(doc)
