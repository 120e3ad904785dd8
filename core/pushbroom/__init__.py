"""The push-broom line-of-sight sensor model and its scene metadata reader.

The public names below are the package's API (ui/ and provider/ import only these); the
modules are model (the line-of-sight model, time and orbit) and metadata (the JSON reader/writer).
"""

from .metadata import pushbroom_from_dict, read_pushbroom, write_pushbroom
from .model import Attitude, Ephemeris, LinearArray, PushbroomModel, parse_utc

__all__ = [
    "Attitude",
    "Ephemeris",
    "LinearArray",
    "PushbroomModel",
    "parse_utc",
    "pushbroom_from_dict",
    "read_pushbroom",
    "write_pushbroom",
]
