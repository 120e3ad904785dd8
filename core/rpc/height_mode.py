"""How an RPC's heights relate to the DEM (method.md §6): `HeightMode` and the metadata keys
that record it beside the RPCs (written by core/rpc/io.py, read by Orthorectify)."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import RpcError

__all__ = [
    "GEOID_GRID_KEY",
    "HEIGHTS_NATIVE_KEY",
    "HEIGHT_MODES",
    "HEIGHT_MODE_KEY",
    "VERTICAL_DATUM_KEY",
    "HeightMode",
]

HEIGHT_MODE_KEY = "RPCORTHO_HEIGHT_MODE"
GEOID_GRID_KEY = "RPCORTHO_GEOID_GRID"
VERTICAL_DATUM_KEY = "RPCORTHO_VERTICAL_DATUM"
HEIGHTS_NATIVE_KEY = "RPCORTHO_HEIGHTS_NATIVE"
HEIGHT_MODES = ("consistent", "ellipsoidal")


@dataclass(frozen=True)
class HeightMode:
    """How the RPC heights relate to the DEM (method.md §6).

    mode: "consistent" (GCP heights and DEM in one vertical datum, DEM CRS not
    compound) or "ellipsoidal" (RPC heights ellipsoidal; declare the DEM's vertical CRS).
    geoid_grid: the grid that converted orthometric GCP heights to ellipsoidal ones —
    required for "ellipsoidal" unless ``native``.  native: the heights are ellipsoidal by
    construction, nothing was converted (e.g. a push-broom line-of-sight model in WGS84
    ECEF): ``HeightMode("ellipsoidal", native=True)``; only with "ellipsoidal".
    vertical_datum: free text, e.g. "Baltic 1977", "EGM96" or "WGS84 ellipsoid".
    The Orthorectify step reads the mode (`HEIGHT_MODE_KEY`): "ellipsoidal" — native or
    converted — makes it give GDAL ellipsoidal DEM heights (core/ortho/dem_heights.py); a converted
    record's `geoid_grid` is the DEM's assumed geoid when nothing else declares it.
    """

    mode: str = "consistent"
    geoid_grid: str | None = None
    vertical_datum: str | None = None
    native: bool = False

    def __post_init__(self):
        if self.mode not in HEIGHT_MODES:
            raise RpcError(f"Height mode {self.mode!r} is unknown: use 'consistent' or 'ellipsoidal'.")
        if self.native and self.mode != "ellipsoidal":
            raise RpcError(
                "Only ellipsoidal heights can be native (ellipsoidal by construction): use "
                "HeightMode('ellipsoidal', native=True), or 'consistent' without native."
            )
        if self.mode == "ellipsoidal" and not self.geoid_grid and not self.native:
            raise RpcError(
                "Ellipsoidal height mode needs the geoid grid used to convert the heights "
                "(e.g. 'egm96_15.gtx'), or native=True when the heights are ellipsoidal by "
                "construction (nothing converted)."
            )

    def to_metadata(self) -> dict:
        md = {HEIGHT_MODE_KEY: self.mode}
        if self.geoid_grid:
            md[GEOID_GRID_KEY] = str(self.geoid_grid)
        if self.vertical_datum:
            md[VERTICAL_DATUM_KEY] = str(self.vertical_datum)
        if self.native:
            md[HEIGHTS_NATIVE_KEY] = "YES"
        return md

    @classmethod
    def from_metadata(cls, md: dict) -> HeightMode | None:
        if not md or HEIGHT_MODE_KEY not in md:
            return None
        native = str(md.get(HEIGHTS_NATIVE_KEY, "")).strip().upper() in ("YES", "TRUE", "1")
        return cls(
            md[HEIGHT_MODE_KEY], md.get(GEOID_GRID_KEY) or None, md.get(VERTICAL_DATUM_KEY) or None, native
        )
