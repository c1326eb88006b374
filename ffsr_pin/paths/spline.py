"""A C² curve through waypoints P_0 … P_m: scipy's natural cubic spline on the chord-length parameter.

The waypoints get the parameter values σ_k = (|P_1 − P_0| + … + |P_k − P_{k−1}|) / (total chord length)
(chord-length parametrisation), and each coordinate is interpolated by
``scipy.interpolate.CubicSpline(σ_k, P_k, bc_type="natural")``: piecewise cubic in σ, with p, p′ and p″
continuous, and p″ = 0 at both ends. p′ and p″ are the spline's own derivatives.

σ is not the arc-length fraction here. The motion is at rest at both ends because the time law (eq 31,
one quintic over the whole path) is: the spline itself has no rest points between the ends.
"""

from __future__ import annotations

import numpy as np

from ffsr_pin.paths.base import Path, check_duration, check_points, chord_fractions


class Spline(Path):
    """The natural cubic spline through ``points`` [m] (K ≥ 2) on chord length, in ``duration`` [s]."""

    kind = "spline"

    def __init__(self, points: object, duration: float = 10.0, where: str = "path.points") -> None:
        self._points = check_points(points, where, 2)
        self.dimension = self._points.shape[1]
        self.duration = check_duration(duration)
        from scipy.interpolate import CubicSpline  # here: importing the path types must not load scipy

        self._knots, _ = chord_fractions(self._points)
        self._spline = CubicSpline(self._knots, self._points, axis=0, bc_type="natural")
        self._first = self._spline.derivative(1)
        self._second = self._spline.derivative(2)

    def __reduce__(self):  # picklable without the cached properties
        return (Spline, (self._points, self.duration))

    def position(self, sigma):
        return self._spline(np.clip(sigma, 0.0, 1.0))

    def tangent(self, sigma):
        return self._first(np.clip(sigma, 0.0, 1.0))

    def second_derivative(self, sigma):
        return self._second(np.clip(sigma, 0.0, 1.0))

    @property
    def waypoint_fractions(self) -> np.ndarray:
        return self._knots

    def describe(self) -> dict:
        return {"points": self._points.tolist(), "waypoint_fractions": self._knots.tolist()}
