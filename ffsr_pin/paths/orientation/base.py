"""Orientation profiles of a 6-D task: the end-effector's orientation R_E(σ) along the path.

A 6-D task asks the end-effector to follow the path *and* an orientation. The orientation is anchored at the
start state of each integration (the inverse kinematics places the position only), so a profile is made per
call from the start orientation R_s at the start fraction σ_s by an :class:`OrientationTask` (the immutable
part the configuration names). The follower only asks the profile for

    R_E(σ) (inertial frame)   and   ω_E(σ) = dR_E/dσ as an angular velocity per unit σ [rad].

One implementation per file: :mod:`.hold`, :mod:`.slerp` (towards one end orientation) and :mod:`.waypoints`
(one orientation per waypoint, slerp per segment); :mod:`.task` turns the configured mode into one of them.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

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
