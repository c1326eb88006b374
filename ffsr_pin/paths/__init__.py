"""End-effector paths (see :mod:`ffsr_pin.paths.base` for the interface) and the time law.

``PATH_TYPES`` maps each YAML ``path.type`` to its class; a new path type is one module here plus one entry.
"""

from .base import Path
from .arc import Arc
from .line import Line
from .polyline import Polyline
from .spline import Spline
from .timelaw import QuinticTimeLaw, quintic_acceleration, quintic_fraction, quintic_rate, quintic_time

PATH_TYPES: dict[str, type[Path]] = {"line": Line, "polyline": Polyline, "arc": Arc, "spline": Spline}

__all__ = [
    "Path", "Line", "Polyline", "Arc", "PATH_TYPES", "QuinticTimeLaw",
    "quintic_fraction", "quintic_rate", "quintic_acceleration", "quintic_time",
]
