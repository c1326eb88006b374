"""End-effector orientation profiles of 6-D tasks (see :mod:`.base`) and their registry (:mod:`.task`)."""

from ffsr_pin.paths.orientation.base import OrientationProfile, OrientationTask
from ffsr_pin.paths.orientation.hold import Hold
from ffsr_pin.paths.orientation.slerp import Slerp
from ffsr_pin.paths.orientation.task import FREE, REGISTRY, orientation_modes, orientation_task
from ffsr_pin.paths.orientation.waypoints import Waypoints

__all__ = [
    "OrientationProfile",
    "OrientationTask",
    "Hold",
    "Slerp",
    "Waypoints",
    "FREE",
    "REGISTRY",
    "orientation_modes",
    "orientation_task",
]
