"""RPC Ortho core: photogrammetry and RPC generation with no QGIS and no Qt.

Only numpy, scipy, pyproj and GDAL (osgeo) may be imported below this package.
Conventions are pinned in docs/architecture.md and ../shared/docs/method.md.
"""

__all__ = ["OrientationError"]


class OrientationError(ValueError):
    """Base class of every error the core raises about the user's data.

    The message always names the problem and what to do about it; the UI and the
    Processing provider show it as it is.
    """
