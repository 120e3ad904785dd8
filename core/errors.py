"""Exceptions raised by the core. Each message names the problem and the fix."""

from . import OrientationError


class InputError(OrientationError):
    """Input data is malformed: NaN, wrong shape, too few points, unknown CRS."""


class GeometryError(OrientationError):
    """Points are present but their geometry cannot determine the model
    (collinear, duplicate, degenerate)."""


class ConvergenceError(OrientationError):
    """An iterative solution did not converge."""


class ProjectFileError(OrientationError):
    """A project file is corrupt, of a future version, or fails validation."""


class RpcError(OrientationError):
    """RPCs cannot be generated, written or read as asked."""


class SensorModelError(OrientationError):
    """A sensor model (e.g. push-broom metadata) is invalid or cannot be evaluated."""
