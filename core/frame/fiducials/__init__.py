"""Fiducial marks on a scan: the mark kinds and their templates (``marks``), reading overviews
and windows of a scan (``source``), snapping a click to a mark's centre (``refine``) and
finding every mark of a camera's layout automatically (``detect``)."""

from .detect import DetectedMark, Detection, DetectionCancelled, check_consistency, detect_fiducials
from .marks import KINDS, MarkSpec, MarkTemplate, estimate_radius_px, learned_template, render_template
from .refine import SnapResult, ncc_map, refine_symmetric, snap_to_mark, symmetry_search
from .source import GdalScan, read_centred

__all__ = [
    "KINDS",
    "DetectedMark",
    "Detection",
    "DetectionCancelled",
    "GdalScan",
    "MarkSpec",
    "MarkTemplate",
    "SnapResult",
    "check_consistency",
    "detect_fiducials",
    "estimate_radius_px",
    "learned_template",
    "ncc_map",
    "read_centred",
    "refine_symmetric",
    "render_template",
    "snap_to_mark",
    "symmetry_search",
]
