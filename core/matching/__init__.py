"""GCPs found by image matching: the scan, orthorectified through the current sensor model,
against a reference orthophoto (and a DEM for Z).

The public names below are the package's API (ui/ and provider/ import only these); the
modules are proposals (the whole "Find more GCPs" step), consistency (RANSAC against the
model), correlate (NCC, sub-pixel peaks, corner strength) and rasters (windowed reading).
Sensors reach it only through core.sensor's protocol.
"""

from .._lazy import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "consistency": (
            "Consistency",
            "consistent_matches",
        ),
        "proposals": (
            "MatchCancelledError",
            "MatchOptions",
            "MatchResult",
            "ProposedGcp",
            "propose_gcps",
        ),
    },
)
