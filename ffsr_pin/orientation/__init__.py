"""End-effector orientation profiles of 6-D tasks (see :mod:`.base`)."""

from .base import OrientationProfile, OrientationTask
from .hold import Hold
from .slerp import Slerp
from .waypoints import Waypoints

ORIENTATION_MODES = ("free", "hold", "slerp", "waypoints")
"""``free``: a position task (no orientation); the others are :class:`OrientationTask` modes."""

__all__ = ["OrientationProfile", "OrientationTask", "Hold", "Slerp", "Waypoints", "ORIENTATION_MODES"]
