"""One orientation per waypoint, slerp on each segment (``path.rpy``).

From the start orientation R_s at σ_s the end-effector turns to R_k at the next waypoint fraction σ_k, then
from R_k to R_{k+1}, each segment a :class:`~.slerp.Slerp`. ω_E jumps at the waypoints: on a polyline the
motion is at rest there, so the joint rates stay continuous.
"""

from __future__ import annotations

import numpy as np

from ffsr_pin.errors import InputValueError
from ffsr_pin.paths.orientation.base import OrientationProfile, OrientationTask, require_end
from ffsr_pin.paths.orientation.slerp import Slerp


class Waypoints(OrientationProfile):
    mode = "waypoints"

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

    @classmethod
    def configure(cls, end_rotation, waypoint_rotations, waypoint_fractions) -> OrientationTask:
        fractions = np.asarray(waypoint_fractions, dtype=float)
        if waypoint_rotations is None or len(waypoint_rotations) != fractions.size:
            raise InputValueError(
                f"path.orientation {cls.mode} needs path.rpy: one [r, p, y] [rad] per point after the start ({fractions.size})"
            )
        rotations = tuple(np.asarray(R, dtype=float) for R in waypoint_rotations)
        return OrientationTask(cls, rotations, tuple(float(f) for f in fractions))

    @classmethod
    def anchored(cls, task, start_rotation, start_fraction, to) -> Waypoints:
        require_end(cls.mode, to)
        return cls(start_rotation, start_fraction, [np.asarray(R) for R in task.rotations], list(task.fractions))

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
