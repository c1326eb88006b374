"""Hold the end-effector's start orientation along the whole path: R_E(σ) = R_s, ω_E = 0."""

from __future__ import annotations

import numpy as np

from ffsr_pin.paths.orientation.base import OrientationProfile


class Hold(OrientationProfile):
    def __init__(self, start_rotation: np.ndarray) -> None:
        self._rotation = np.array(start_rotation, dtype=float)

    def rotation(self, sigma: float) -> np.ndarray:
        return self._rotation

    def angular_rate(self, sigma: float) -> np.ndarray:
        return np.zeros(3)
