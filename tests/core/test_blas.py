"""core._blas: one OpenBLAS thread inside the block, the previous count restored after."""

from __future__ import annotations

import pytest

from core import _blas


def test_single_threaded_blas_sets_and_restores_the_thread_count():
    lib = _blas._openblas()
    if lib is None:
        pytest.skip("the BLAS is not OpenBLAS")
    lib.openblas_set_num_threads(2)
    before = lib.openblas_get_num_threads()
    with _blas.single_threaded_blas():
        assert lib.openblas_get_num_threads() == 1
        with _blas.single_threaded_blas():  # nested
            assert lib.openblas_get_num_threads() == 1
        assert lib.openblas_get_num_threads() == 1
    assert lib.openblas_get_num_threads() == before


def test_restored_after_an_exception():
    lib = _blas._openblas()
    if lib is None:
        pytest.skip("the BLAS is not OpenBLAS")
    before = lib.openblas_get_num_threads()
    with pytest.raises(ValueError):
        with _blas.single_threaded_blas():
            raise ValueError("boom")
    assert lib.openblas_get_num_threads() == before
