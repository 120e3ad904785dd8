"""Single-threaded BLAS for short, tall least-squares work (the RPC fits).

On small machines (2 vCPUs that are often hyperthreads of one core) OpenBLAS's idle worker
threads spin after each call and slow the Python thread that alternates BLAS calls with
PROJ and NumPy work: the 3rd-order RPC fit runs ≈ 2× faster with one BLAS thread
(bench/rpc_fit.py).  ``single_threaded_blas()`` sets OpenBLAS to one thread for the duration
of a block and restores the previous count; with another BLAS it does nothing.
"""

from __future__ import annotations

import ctypes
import functools
import threading
from contextlib import contextmanager

_LOCK = threading.Lock()
_DEPTH = [0, 0]  # nesting depth, thread count to restore


@functools.lru_cache(maxsize=1)
def _openblas():
    for name in ("libblas.so.3", "libopenblas.so.0", "libopenblas.so"):
        try:
            lib = ctypes.CDLL(name)
        except OSError:
            continue
        if hasattr(lib, "openblas_set_num_threads") and hasattr(lib, "openblas_get_num_threads"):
            lib.openblas_get_num_threads.restype = ctypes.c_int
            return lib
    return None


@contextmanager
def single_threaded_blas():
    """One OpenBLAS thread inside the block (nested blocks are fine)."""
    lib = _openblas()
    if lib is None:
        yield
        return
    with _LOCK:
        if _DEPTH[0] == 0:
            _DEPTH[1] = int(lib.openblas_get_num_threads())
            lib.openblas_set_num_threads(1)
        _DEPTH[0] += 1
    try:
        yield
    finally:
        with _LOCK:
            _DEPTH[0] -= 1
            if _DEPTH[0] == 0:
                lib.openblas_set_num_threads(_DEPTH[1])


def blas_single_threaded(fn):
    """Decorator: run ``fn`` inside :func:`single_threaded_blas`."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with single_threaded_blas():
            return fn(*args, **kwargs)

    return wrapper
