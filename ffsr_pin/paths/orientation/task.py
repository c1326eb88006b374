"""The registry of orientation profiles, and the configured ``path.orientation`` turned into its task.

The profiles themselves are one file each (:mod:`.hold`, :mod:`.slerp`, :mod:`.waypoints`); this module is the
one place that knows them all, so that the interface (:mod:`.base`) imports none of its implementations. Both
followers (:mod:`ffsr_pin.follow.accurate` and the engine's :mod:`ffsr_pin.follow.engine.orientation`) and the
configuration's check take the modes from :data:`REGISTRY`.
"""

from __future__ import annotations

import numpy as np

from ffsr_pin.errors import InputValueError
from ffsr_pin.paths.orientation.base import OrientationProfile, OrientationTask
from ffsr_pin.paths.orientation.hold import Hold
from ffsr_pin.paths.orientation.slerp import Slerp
from ffsr_pin.paths.orientation.waypoints import Waypoints

FREE = "free"
"""``path.orientation: free``: a position task (no orientation, no profile)."""

REGISTRY: dict[str, type[OrientationProfile]] = {kind.mode: kind for kind in (Hold, Slerp, Waypoints)}
"""Every orientation profile by its ``path.orientation`` name."""


def orientation_modes() -> tuple[str, ...]:
    """``free`` and every registered profile's name (read when asked: a profile registered later is known)."""
    return (FREE, *REGISTRY)


def orientation_task(
    mode: str,
    end_rotation: np.ndarray | None = None,
    waypoint_rotations: list | None = None,
    waypoint_fractions: np.ndarray | tuple = (),
) -> OrientationTask | None:
    """The task of ``path.orientation`` ``mode`` (None for ``free``), from what that profile needs (see
    :meth:`~.base.OrientationProfile.configure`); an InputValueError naming the modes for an unknown one."""
    if mode == FREE:
        return None
    kind = REGISTRY.get(mode)
    if kind is None:
        raise InputValueError(f"path.orientation {mode!r} is unknown; choose one of {', '.join(orientation_modes())}")
    return kind.configure(end_rotation, waypoint_rotations, waypoint_fractions)
