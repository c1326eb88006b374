"""Orientation profiles of a 6-D task: the end-effector's orientation R_E(σ) along the path.

A 6-D task asks the end-effector to follow the path *and* an orientation. The orientation is anchored at the
start state of each integration (the inverse kinematics places the position only), so a profile is made per
call from the start orientation R_s at the start fraction σ_s, from an :class:`OrientationTask` (the immutable
part the configuration names). The follower only asks the profile for

    R_E(σ) (inertial frame)   and   ω_E(σ) = dR_E/dσ as an angular velocity per unit σ [rad].

One implementation per file: :mod:`.hold`, :mod:`.slerp` (towards one end orientation) and :mod:`.waypoints`
(one orientation per waypoint, slerp per segment). Each is registered under its ``path.orientation`` name
(:attr:`OrientationProfile.mode`) in :data:`ffsr_pin.paths.orientation.task.REGISTRY`, which both followers read:
adding a profile is one file with an :class:`OrientationProfile` subclass plus one registry entry.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ffsr_pin.errors import InputValueError


class OrientationProfile(ABC):
    """R_E(σ) and ω_E(σ) per unit σ, from the start orientation of one integration."""

    mode: ClassVar[str] = ""
    """The ``path.orientation`` name of the profile."""
    piecewise_constant: ClassVar[bool] = True
    """ω_E is constant between the task's knots (0, 1 and its ``fractions``): the batched engine tabulates it
    once per follow (:mod:`ffsr_pin.follow.engine.orientation`); a profile that is not is followed per sample."""

    @classmethod
    @abstractmethod
    def configure(
        cls, end_rotation: np.ndarray | None, waypoint_rotations: list | None, waypoint_fractions: np.ndarray
    ) -> OrientationTask:
        """The task of this mode from the follower's arguments: the end orientation at B (inertial), one
        orientation per waypoint after the start and the waypoints' fractions; InputValueError when one it
        needs is missing."""

    @classmethod
    @abstractmethod
    def anchored(
        cls, task: OrientationTask, start_rotation: np.ndarray, start_fraction: float, to: str
    ) -> OrientationProfile:
        """The profile of one integration from R_s at σ_s towards the ``to`` end (``end`` or ``start``)."""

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

    ``kind``: the registered profile; ``rotations`` (inertial) and ``fractions``: what it was configured with
    (``slerp``: the end orientation at σ = 1; ``waypoints``: one orientation per waypoint after the start).
    """

    kind: type[OrientationProfile]
    rotations: tuple = ()
    fractions: tuple = ()

    @property
    def mode(self) -> str:
        return self.kind.mode

    @property
    def knots(self) -> np.ndarray:
        """The fractions σ where ω_E may change: 0, 1 and the task's fractions."""
        return np.union1d([0.0, 1.0], np.asarray(self.fractions, dtype=float))

    def profile(self, start_rotation: np.ndarray, start_fraction: float, to: str = "end") -> OrientationProfile:
        return self.kind.anchored(self, start_rotation, start_fraction, to)


def require_end(mode: str, to: str) -> None:
    """An InputValueError unless the integration runs to the path's end (a profile towards B's orientation)."""
    if to != "end":
        raise InputValueError(
            f"orientation {mode} interpolates towards the orientation at the path's end: integrate to the end"
        )
