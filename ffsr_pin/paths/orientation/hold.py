"""Hold the end-effector's start orientation along the whole path: R_E(σ) = R_s, ω_E = 0."""

from __future__ import annotations

import numpy as np

from ffsr_pin.paths.orientation.base import OrientationProfile, OrientationTask


class Hold(OrientationProfile):
    mode = "hold"

    def __init__(self, start_rotation: np.ndarray) -> None:
        self._rotation = np.array(start_rotation, dtype=float)

    @classmethod
    def configure(cls, end_rotation, waypoint_rotations, waypoint_fractions) -> OrientationTask:
        return OrientationTask(cls)

    @classmethod
    def anchored(cls, task, start_rotation, start_fraction, to) -> Hold:
        return cls(start_rotation)

    def rotation(self, sigma: float) -> np.ndarray:
        return self._rotation

    def angular_rate(self, sigma: float) -> np.ndarray:
        return np.zeros(3)
