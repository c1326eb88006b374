"""Slerp from R_a at σ_a to R_b at σ_b: R_E(σ) = exp([ω (σ − σ_a)]) R_a with ω = log(R_b R_aᵀ) / (σ_b − σ_a).

The end-effector turns about one fixed (inertial) axis at a constant rate per unit σ [rad].
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ffsr_pin.errors import InputValueError
from ffsr_pin.paths.orientation.base import OrientationProfile, OrientationTask, require_end


class Slerp(OrientationProfile):
    """``path.orientation: slerp``: from the start orientation to ``path.end_rpy`` at B."""

    mode = "slerp"

    def __init__(self, rotation_a: np.ndarray, fraction_a: float, rotation_b: np.ndarray, fraction_b: float) -> None:
        self._rotation_a = np.array(rotation_a, dtype=float)
        self._fraction_a = float(fraction_a)
        span = float(fraction_b) - self._fraction_a
        self._rate = (
            pin.log3(np.asarray(rotation_b, dtype=float) @ self._rotation_a.T) / span if span > 0 else np.zeros(3)
        )

    @classmethod
    def configure(cls, end_rotation, waypoint_rotations, waypoint_fractions) -> OrientationTask:
        if end_rotation is None:
            raise InputValueError(
                f"path.orientation {cls.mode} needs path.end_rpy, the end-effector's orientation at B [rad]"
            )
        return OrientationTask(cls, (np.asarray(end_rotation, dtype=float),), (1.0,))

    @classmethod
    def anchored(cls, task, start_rotation, start_fraction, to) -> Slerp:
        require_end(cls.mode, to)
        return cls(start_rotation, start_fraction, np.asarray(task.rotations[0]), 1.0)

    def rotation(self, sigma: float) -> np.ndarray:
        return pin.exp3(self._rate * (float(sigma) - self._fraction_a)) @ self._rotation_a

    def angular_rate(self, sigma: float) -> np.ndarray:
        return self._rate.copy()
