"""Orientation profiles of a 6-D task: the end-effector's orientation R_E(σ) along the path.

A 6-D task asks the end-effector to follow the path *and* an orientation. The orientation is anchored at the
start state of each integration (the inverse kinematics places the position only), so a profile is made per
call from the start orientation R_s at the start fraction σ_s by an :class:`OrientationTask` (the immutable
part the configuration names). The follower only asks the profile for

    R_E(σ) (inertial frame)   and   ω_E(σ) = dR_E/dσ as an angular velocity per unit σ [rad].

One implementation per file: :mod:`.hold`, :mod:`.slerp` (towards one end orientation) and :mod:`.waypoints`
(one orientation per waypoint, slerp per segment).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np


class OrientationProfile(ABC):
    """R_E(σ) and ω_E(σ) per unit σ, from the start orientation of one integration."""

    @abstractmethod
    def rotation(self, sigma: float) -> np.ndarray:
        """R_E(σ): the wanted end-effector orientation (3×3, inertial frame)."""

    @abstractmethod
    def angular_rate(self, sigma: float) -> np.ndarray:
        """ω_E per unit σ [rad] (inertial frame): the end-effector angular velocity is ω_E(σ) σ̇."""

    @property
    def breakpoints(self) -> np.ndarray:
        """Fractions where ω_E may jump (integrations break there); none by default."""
        return np.empty(0)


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
        from ffsr_pin.errors import InputValueError
        from ffsr_pin.orientation.hold import Hold
        from ffsr_pin.orientation.slerp import Slerp
        from ffsr_pin.orientation.waypoints import Waypoints

        if self.mode == "hold":
            return Hold(start_rotation)
        if to != "end":
            raise InputValueError(f"orientation {self.mode} interpolates towards the orientation at the path's end: integrate to the end")
        if self.mode == "slerp":
            return Slerp(start_rotation, start_fraction, np.asarray(self.rotations[0]), 1.0)
        if self.mode == "waypoints":
            return Waypoints(start_rotation, start_fraction, [np.asarray(R) for R in self.rotations], list(self.fractions))
        raise InputValueError(f"orientation {self.mode!r} is unknown; choose hold, slerp or waypoints")
