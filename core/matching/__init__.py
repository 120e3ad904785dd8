"""GCPs found by image matching: the scan, orthorectified through the current sensor model,
against a reference orthophoto (and a DEM for Z).

The public names below are the package's API (ui/ and provider/ import only these); the
modules are proposals (the whole "Find more GCPs" step), consistency (RANSAC against the
model), correlate (NCC, sub-pixel peaks, corner strength) and rasters (windowed reading).
Sensors reach it only through core.sensor's protocol.
"""

from .consistency import Consistency, consistent_matches
from .proposals import MatchCancelledError, MatchOptions, MatchResult, ProposedGcp, propose_gcps

__all__ = [
    "Consistency",
    "MatchCancelledError",
    "MatchOptions",
    "MatchResult",
    "ProposedGcp",
    "consistent_matches",
    "propose_gcps",
]
