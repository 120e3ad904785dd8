"""Progress and cancel of an orthorectification, during the planning too.

The planning phase (checks, DEM coverage, footprint, the method's nodes and its verification on
whole rows) takes seconds on a large scan. ``plan_orthorectify(progress=…)`` reports it and can be
cancelled there: its loops call :func:`_planning_tick`, which maps the loop's own fraction into the
range of the current :func:`_planning_stage` and raises WarpCancelledError when ``progress``
returns False. The state is per thread (QGIS runs algorithms in worker threads at once); without a
``progress`` the ticks do nothing.
"""

from __future__ import annotations

import threading
from contextlib import contextmanager
from typing import Callable

from .. import OrientationError

ProgressFn = Callable[[float, str], bool]
"""``progress(fraction 0…1, message) -> keep_going``; return False to cancel."""


class WarpCancelledError(OrientationError):
    """The user cancelled the orthorectification; nothing was written at the output path."""


_PLANNING = threading.local()


class _PlanningProgress:
    def __init__(self, progress: ProgressFn):
        self.progress = progress
        self.lo, self.hi = 0.0, 1.0
        self.last = 0.0


@contextmanager
def _planning_progress(progress: ProgressFn | None):
    """Within the block, `_planning_tick` reports to `progress` (fraction 0…1 of the planning)."""
    before = getattr(_PLANNING, "state", None)
    _PLANNING.state = _PlanningProgress(progress) if progress is not None else None
    try:
        yield
    finally:
        _PLANNING.state = before


def _planning_range(lo: float, hi: float) -> None:
    """The ticks from now on fill [lo, hi] of the whole planning (top-level steps)."""
    st = getattr(_PLANNING, "state", None)
    if st is not None:
        st.lo, st.hi = lo, hi


@contextmanager
def _planning_stage(lo: float, hi: float):
    """The ticks inside the block fill [lo, hi] of the enclosing stage's range."""
    st = getattr(_PLANNING, "state", None)
    if st is None:
        yield
        return
    outer = (st.lo, st.hi)
    span = outer[1] - outer[0]
    st.lo, st.hi = outer[0] + span * lo, outer[0] + span * hi
    try:
        yield
    finally:
        st.lo, st.hi = outer


def _planning_tick(fraction: float = 0.0, message: str = "checking the inputs") -> None:
    """Report `fraction` (0…1) of the current planning stage; WarpCancelledError on a cancel.
    Reported values never go back (a stage run again, e.g. for the next candidate, does not
    move the bar backwards)."""
    st = getattr(_PLANNING, "state", None)
    if st is None:
        return
    f = st.lo + (st.hi - st.lo) * min(max(float(fraction), 0.0), 1.0)
    st.last = max(st.last, f)
    if not st.progress(st.last, message):
        raise WarpCancelledError(
            "orthorectification cancelled while checking the inputs and planning: nothing was written"
        )
