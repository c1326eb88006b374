"""One orientation per waypoint, slerp on each segment (``path.rpy``).

From the start orientation R_s at σ_s the end-effector turns to R_k at the next waypoint fraction σ_k, then
from R_k to R_{k+1}, each segment a :class:`~.slerp.Slerp`. ω_E jumps at the waypoints: on a polyline the
motion is at rest there, so the joint rates stay continuous.
"""

from __future__ import annotations

import numpy as np

from ffsr_pin.paths.orientation.base import OrientationProfile
from ffsr_pin.paths.orientation.slerp import Slerp


class Waypoints(OrientationProfile):
    def __init__(
        self, start_rotation: np.ndarray, start_fraction: float, rotations: list[np.ndarray], fractions: list[float]
    ) -> None:
        ahead = [(f, R) for f, R in zip(fractions, rotations) if f > start_fraction + 1e-12]
        knots = [float(start_fraction)] + [f for f, _ in ahead]
        frames = [np.asarray(start_rotation, dtype=float)] + [R for _, R in ahead]
        self._knots = np.array(knots)
        self._segments = [Slerp(frames[k], knots[k], frames[k + 1], knots[k + 1]) for k in range(len(knots) - 1)] or [
            Slerp(frames[0], knots[0], frames[0], knots[0])
        ]

    def _segment(self, sigma: float) -> Slerp:
        k = int(np.clip(np.searchsorted(self._knots, sigma, side="right") - 1, 0, len(self._segments) - 1))
        return self._segments[k]

    def rotation(self, sigma: float) -> np.ndarray:
        return self._segment(sigma).rotation(sigma)

    def angular_rate(self, sigma: float) -> np.ndarray:
        return self._segment(sigma).angular_rate(sigma)

    @property
    def breakpoints(self) -> np.ndarray:
        return self._knots[1:-1].copy()
