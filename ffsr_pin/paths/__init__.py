"""End-effector paths (see :mod:`ffsr_pin.paths.base` for the interface), the time law (eqs 29–32), and the
orientation profiles of 6-D tasks (:mod:`ffsr_pin.paths.orientation`).

``PATH_TYPES`` maps each YAML ``path.type`` to its class; a new path type is one module here plus one entry.
"""

from ffsr_pin.paths.arc import Arc
from ffsr_pin.paths.base import Path
from ffsr_pin.paths.line import Line
from ffsr_pin.paths.polyline import Polyline
from ffsr_pin.paths.spline import Spline
from ffsr_pin.paths.timelaw import QuinticTimeLaw, quintic_acceleration, quintic_fraction, quintic_rate, quintic_time

PATH_TYPES: dict[str, type[Path]] = {"line": Line, "polyline": Polyline, "arc": Arc, "spline": Spline}

__all__ = [
    "Path",
    "Line",
    "Polyline",
    "Arc",
    "PATH_TYPES",
    "QuinticTimeLaw",
    "quintic_fraction",
    "quintic_rate",
    "quintic_acceleration",
    "quintic_time",
]
