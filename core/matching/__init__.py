<<<<<<< HEAD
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
=======
"""GCPs found by image matching: the scan, orthorectified through the current model, against a
reference orthophoto (NCC, sub-pixel peak, RANSAC consistency); proposals, never adjusted here.

The public names below are the package's API (ui/ and provider/ import only these); the
modules are proposals, correlate, consistency and rasters.
"""

from .proposals import MatchCancelledError, MatchOptions, MatchResult, ProposedGcp, propose_gcps

__all__ = ["MatchCancelledError", "MatchOptions", "MatchResult", "ProposedGcp", "propose_gcps"]
>>>>>>> 9630334 (test_layering: core.report sits just above core.sensor (it imports only core.files, so any layer may use it); core.matching's public names in its __init__ (propose_gcps, MatchOptions, MatchResult, ProposedGcp, MatchCancelledError) and among the test's subpackages; core/matching/proposals.py on the allowlist for its owner (propose_gcps 84 lines))
