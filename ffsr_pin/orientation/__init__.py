"""End-effector orientation profiles of 6-D tasks (see :mod:`.base`)."""

from ffsr_pin.orientation.base import OrientationProfile
from ffsr_pin.orientation.hold import Hold
from ffsr_pin.orientation.slerp import Slerp
from ffsr_pin.orientation.task import OrientationTask
from ffsr_pin.orientation.waypoints import Waypoints

ORIENTATION_MODES = ("free", "hold", "slerp", "waypoints")
"""``free``: a position task (no orientation); the others are :class:`OrientationTask` modes."""

__all__ = ["OrientationProfile", "OrientationTask", "Hold", "Slerp", "Waypoints", "ORIENTATION_MODES"]
