"""The push-broom line-of-sight sensor model and its scene metadata reader.

The public names below are the package's API (ui/ and provider/ import only these); the
modules are model (the line-of-sight model, time and orbit) and metadata (the JSON reader/writer).
"""

from .._lazy import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "metadata": (
            "pushbroom_from_dict",
            "read_pushbroom",
            "write_pushbroom",
        ),
        "model": (
            "Attitude",
            "Ephemeris",
            "LinearArray",
            "PushbroomModel",
            "parse_utc",
        ),
    },
)
