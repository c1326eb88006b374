"""A polyline: straight segments through waypoints P_0 … P_m, coming to rest at each waypoint.

σ is the arc-length fraction: with segment lengths L_k and knots σ_k = (L_0 + … + L_{k−1}) / L,

    p(σ) = P_k + (σ − σ_k) / (σ_{k+1} − σ_k) · (P_{k+1} − P_k),   σ_k ≤ σ ≤ σ_{k+1},

so p′ = L · (unit direction of segment k) jumps at the waypoints and p″ = 0. The knots are the rest fractions:
each segment gets its own quintic rest-to-rest law (eq 31) and a share of the duration equal to its share of
the length, so the end-effector stops at every corner and the joint rates stay continuous.
"""

from __future__ import annotations

import numpy as np

from ffsr_pin.paths.base import Path, check_duration, check_points, chord_fractions


class Polyline(Path):
    """Straight segments through ``points`` [m] (K ≥ 2, no two consecutive equal), in ``duration`` [s]."""

    kind = "polyline"

    def __init__(self, points: object, duration: float = 10.0, where: str = "path.points") -> None:
        self._points = check_points(points, where, 2)
        self.dimension = self._points.shape[1]
        self.duration = check_duration(duration)
        self._knots, self._length = chord_fractions(self._points)  # σ is the arc-length fraction

    def __reduce__(self):  # picklable without the cached properties
        return (Polyline, (self._points, self.duration))

    @property
    def rest_fractions(self) -> np.ndarray:
        return self._knots

    def _segment(self, sigma: np.ndarray) -> np.ndarray:
        return np.clip(np.searchsorted(self._knots, sigma, side="right") - 1, 0, self._knots.size - 2)

    def position(self, sigma):
        sigma = np.asarray(sigma, dtype=float)
        k = self._segment(sigma)
        s0, s1 = self._knots[k], self._knots[k + 1]
        tau = ((sigma - s0) / (s1 - s0))[..., None]
        return self._points[k] + tau * (self._points[k + 1] - self._points[k])

    def tangent(self, sigma):
        k = self._segment(np.asarray(sigma, dtype=float))
        return (self._points[k + 1] - self._points[k]) / (self._knots[k + 1] - self._knots[k])[..., None]

    def second_derivative(self, sigma):
        return np.zeros(np.shape(sigma) + (self.dimension,))

    @property
    def length(self) -> float:
        return self._length

    def closest(self, point: np.ndarray) -> tuple[float, float]:
        """Closed form: the orthogonal projection onto each segment, the nearest of them."""
        point = np.asarray(point, dtype=float)[: self.dimension]
        a, b = self._points[:-1], self._points[1:]
        d = b - a
        tau = np.clip(np.einsum("ij,ij->i", point - a, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
        distances = np.linalg.norm(a + tau[:, None] * d - point, axis=1)
        k = int(np.argmin(distances))
        return float(self._knots[k] + tau[k] * (self._knots[k + 1] - self._knots[k])), float(distances[k])

    def describe(self) -> dict:
        return {"points": self._points.tolist(), "rest_fractions": self._knots.tolist()}
