"""End-effector orientation profiles of 6-D tasks (see :mod:`.base`)."""

from ffsr_pin.paths.orientation.base import OrientationProfile
from ffsr_pin.paths.orientation.hold import Hold
from ffsr_pin.paths.orientation.slerp import Slerp
from ffsr_pin.paths.orientation.task import OrientationTask
from ffsr_pin.paths.orientation.waypoints import Waypoints

ORIENTATION_MODES = ("free", "hold", "slerp", "waypoints")
"""``free``: a position task (no orientation); the others are :class:`OrientationTask` modes."""

__all__ = ["OrientationProfile", "OrientationTask", "Hold", "Slerp", "Waypoints", "ORIENTATION_MODES"]
