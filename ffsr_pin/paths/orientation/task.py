"""The configured orientation of a 6-D task (``path.orientation``), turned into a profile per integration.

The profiles themselves are one file each (:mod:`.hold`, :mod:`.slerp`, :mod:`.waypoints`); this module is the
one place that knows them all, so that the interface (:mod:`.base`) imports none of its implementations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ffsr_pin.errors import InputValueError
from ffsr_pin.paths.orientation.base import OrientationProfile
from ffsr_pin.paths.orientation.hold import Hold
from ffsr_pin.paths.orientation.slerp import Slerp
from ffsr_pin.paths.orientation.waypoints import Waypoints


@dataclass(frozen=True)
class OrientationTask:
    """The configured orientation of a 6-D task, turned into a profile at the start of each integration.

    ``mode``: ``hold`` (keep the start orientation), ``slerp`` (turn at a constant rate in σ to
    ``rotations[0]`` at the end) or ``waypoints`` (``rotations[k]`` at ``fractions[k]``, the path's waypoints
    after the start; slerp on each segment).
    """

    mode: str
    rotations: tuple = ()
    fractions: tuple = ()

    def profile(self, start_rotation: np.ndarray, start_fraction: float, to: str = "end") -> OrientationProfile:
        if self.mode == "hold":
            return Hold(start_rotation)
        if to != "end":
            raise InputValueError(
                f"orientation {self.mode} interpolates towards the orientation at the path's end: integrate to the end"
            )
        if self.mode == "slerp":
            return Slerp(start_rotation, start_fraction, np.asarray(self.rotations[0]), 1.0)
        if self.mode == "waypoints":
            return Waypoints(
                start_rotation, start_fraction, [np.asarray(R) for R in self.rotations], list(self.fractions)
            )
        raise InputValueError(f"orientation {self.mode!r} is unknown; choose hold, slerp or waypoints")
