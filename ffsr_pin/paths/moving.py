"""A moving path: the end-effector's position given as a function of time, for meeting a moving grasp point.

A capture (Aghili, IEEE T-RO 28(3), 2012) asks the end-effector to start at rest and to *meet* the target's grasp
point at a capture time T chosen by the planner, with the same position and velocity, and then, optionally, to
track it for a while. A rest-to-rest path p(σ) cannot end in motion, so here the motion x(t) is given directly:
piecewise quintic Hermite in time through knots t_0 = 0 < t_1 < … < t_m, each with a position, velocity and
acceleration (x_k, ẋ_k, ẍ_k). On a span [t_k, t_{k+1}] of length h, with τ = (t − t_k) / h,

    x(t) = H0(τ) x_k + H1(τ) h ẋ_k + H2(τ) h² ẍ_k + H3(τ) h² ẍ_{k+1} + H4(τ) h ẋ_{k+1} + H5(τ) x_{k+1},

    H0 = 1 − 10τ³ + 15τ⁴ − 6τ⁵,   H1 = τ − 6τ³ + 8τ⁴ − 3τ⁵,   H2 = (τ² − 3τ³ + 3τ⁴ − τ⁵) / 2,
    H3 = (τ³ − 2τ⁴ + τ⁵) / 2,      H4 = −4τ³ + 7τ⁴ − 3τ⁵,       H5 = 10τ³ − 15τ⁴ + 6τ⁵,

so x, ẋ and ẍ take their knot values exactly and are continuous (the joint torques of eq 3 too). A capture's
knots are the start A at rest (x_0 = A, ẋ_0 = ẍ_0 = 0), the grasp point's (p, v, a) at T, and, while tracking, the
grasp point's at T + j h for j = 1 … n (:func:`capture_knots`).

**Through every layer as any path.** A :class:`MovingPath` is a :class:`~ffsr_pin.paths.base.Path` whose time law
is linear, σ = t / t_m (:class:`LinearTimeLaw`: σ̇ = 1 / t_m, σ̈ = 0), and whose geometry is the motion itself:

    p(σ) = x(σ t_m),   p′(σ) = t_m ẋ(σ t_m),   p″(σ) = t_m² ẍ(σ t_m),

so ṙ_E = p′ σ̇ = ẋ and r̈_E = p″ σ̇² = ẍ (eqs 8 and 3 see the motion, not a geometry retimed). The followers, the
torques and the replay take it unchanged. :class:`BatchedMovingPaths` is the batched engine's form, one motion per
sample (each its own knots and duration), and :meth:`BatchedMovingPaths.path` gives the same motion as one path.
"""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass

import numpy as np

from ffsr_pin.errors import InputValueError
from ffsr_pin.paths.base import Path
from ffsr_pin.paths.batched import BatchedPaths

HERMITE = np.array(
    [  # rows: H0 … H5 (of x_k, h ẋ_k, h² ẍ_k, h² ẍ_{k+1}, h ẋ_{k+1}, x_{k+1}); columns: τ⁰ … τ⁵
        [1.0, 0.0, 0.0, -10.0, 15.0, -6.0],
        [0.0, 1.0, 0.0, -6.0, 8.0, -3.0],
        [0.0, 0.0, 0.5, -1.5, 1.5, -0.5],
        [0.0, 0.0, 0.0, 0.5, -1.0, 0.5],
        [0.0, 0.0, 0.0, -4.0, 7.0, -3.0],
        [0.0, 0.0, 0.0, 10.0, -15.0, 6.0],
    ]
)
"""Coefficients of the quintic Hermite basis in powers of τ (module doc)."""


def hermite_basis(tau: np.ndarray, order: int) -> np.ndarray:
    """d^order/dτ^order of H0 … H5 at τ (M,): shape (M, 6)."""
    return np.power.outer(np.asarray(tau, dtype=float), np.arange(6)) @ DERIVATIVES[order].T


def _derivatives(coefficients: np.ndarray, count: int) -> list[np.ndarray]:
    """Power-series coefficients (rows: functions, columns: τ⁰ … τ⁵) of the functions and their first ``count``
    derivatives in τ: c_j τ^j → j c_j τ^(j−1)."""
    out = [coefficients]
    for _ in range(count):
        c = out[-1]
        out.append(np.concatenate([c[:, 1:] * np.arange(1, 6), np.zeros((c.shape[0], 1))], axis=1))
    return out


DERIVATIVES = _derivatives(HERMITE, 2)
"""The Hermite basis's power coefficients and those of its first two derivatives in τ."""


@dataclass(frozen=True)
class LinearTimeLaw:
    """σ(t) = t / duration: the time law of a motion given in time (the interface of
    :class:`~ffsr_pin.paths.timelaw.QuinticTimeLaw`, with rest only at the start)."""

    duration: float

    @property
    def rest_fractions(self) -> np.ndarray:
        return np.array([0.0, 1.0])

    @property
    def knot_times(self) -> np.ndarray:
        return np.array([0.0, self.duration])

    def fraction(self, t):
        return np.clip(np.asarray(t, dtype=float), 0.0, self.duration) / self.duration

    def rate(self, t):
        return np.full(np.shape(t), 1.0 / self.duration)

    def acceleration(self, t):
        return np.zeros(np.shape(t))

    def time(self, sigma):
        return np.clip(np.asarray(sigma, dtype=float), 0.0, 1.0) * self.duration


def check_knots(times: np.ndarray, positions: np.ndarray, velocities: np.ndarray, accelerations: np.ndarray):
    """The knots (B, m + 1) and their values (B, m + 1, d) as float arrays, or one clear error."""
    times = np.atleast_2d(np.asarray(times, dtype=float))
    values = [np.asarray(v, dtype=float) for v in (positions, velocities, accelerations)]
    values = [v[None] if v.ndim == 2 else v for v in values]
    B, m = times.shape
    if m < 2 or any(v.shape[:2] != (B, m) or v.ndim != 3 or v.shape[2] not in (2, 3) for v in values):
        raise InputValueError(
            f"a moving path needs knot times (B, m ≥ 2) and positions, velocities, accelerations (B, m, 2 or 3), got "
            f"{times.shape} and {[v.shape for v in values]}"
        )
    if not all(np.all(np.isfinite(v)) for v in (times, *values)):
        raise InputValueError("a moving path's knots contain NaN or infinity")
    if np.any(times[:, 0] != 0.0) or np.any(np.diff(times, axis=1) <= 0.0):
        raise InputValueError("a moving path's knot times must start at 0 and increase")
    return times, *values


class BatchedMovingPaths(BatchedPaths):
    """B motions x_b(t), each through its own knots: times (B, m + 1) [s] from 0, and positions [m], velocities
    [m/s] and accelerations [m/s²] (B, m + 1, d) there. Sample b is followed in ``durations[b]`` = its last knot."""

    kind = "moving"

    def __init__(self, times, positions, velocities, accelerations) -> None:  # no waypoints: not super().__init__
        self.times, self.points, self.velocities, self.accelerations = check_knots(
            times, positions, velocities, accelerations
        )
        self.count, self.dimension = self.points.shape[0], self.points.shape[2]
        self.durations = self.times[:, -1].copy()
        self.duration = float(self.durations.max())
        self.waypoint_fractions = np.tile([0.0, 1.0], (self.count, 1))
        self.rest_fractions = self.waypoint_fractions
        self.polynomials = self._polynomials()

    def _polynomials(self) -> np.ndarray:
        """(3, B, m, 6, d): on each span, x, ẋ and ẍ as polynomials in τ, the powers τ⁰ … τ⁵ of x(t_k + τ h),
        each derivative already divided by h^order."""
        P, V, A = self.points, self.velocities, self.accelerations
        h = np.diff(self.times, axis=1)[..., None]  # (B, m, 1)
        data = np.stack(
            [P[:, :-1], h * V[:, :-1], h**2 * A[:, :-1], h**2 * A[:, 1:], h * V[:, 1:], P[:, 1:]], axis=2
        )  # (B, m, 6 basis, d)
        return np.stack([np.einsum("ij,bmid->bmjd", D, data) / h[..., None] ** r for r, D in enumerate(DERIVATIVES)])

    # -- the time law σ = t / t_m of each sample -------------------------------------------------------------
    def fraction(self, t, rows):
        return np.clip(np.asarray(t, dtype=float), 0.0, self.durations[rows]) / self.durations[rows]

    def rate(self, t, rows):
        return 1.0 / self.durations[rows]

    def time(self, sigma, rows):
        return np.clip(np.asarray(sigma, dtype=float), 0.0, 1.0) * self.durations[rows]

    def spans(self) -> int:
        return 1

    # -- the motion in time ------------------------------------------------------------------------------------
    def motion(self, t: np.ndarray, rows: np.ndarray, order: int = 0) -> np.ndarray:
        """x, ẋ or ẍ (``order`` 0, 1, 2) [m, m/s, m/s²] (M, d) of samples ``rows`` (M,) at times t (M,) [s]."""
        t = np.clip(np.asarray(t, dtype=float).reshape(-1), 0.0, self.durations[rows])
        times = self.times[rows]
        k = np.clip(np.sum(times <= t[:, None], axis=1) - 1, 0, times.shape[1] - 2)
        m = np.arange(t.size)
        tau = (t - times[m, k]) / (times[m, k + 1] - times[m, k])
        return np.einsum("mj,mjd->md", np.power.outer(tau, np.arange(6)), self.polynomials[order, rows, k])

    def position(self, sigma, rows):
        return self.motion(np.asarray(sigma, dtype=float) * self.durations[rows], rows)

    def tangent(self, sigma, rows):
        D = self.durations[rows]
        return self.motion(np.asarray(sigma, dtype=float) * D, rows, 1) * D[:, None]

    def second_derivative(self, sigma, rows):
        D = self.durations[rows]
        return self.motion(np.asarray(sigma, dtype=float) * D, rows, 2) * D[:, None] ** 2

    def lengths(self) -> np.ndarray:
        """Arc length [m] of each motion, Gauss–Legendre on each span between its knots."""
        return np.array([self.path(b).length for b in range(self.count)])

    def path(self, b: int) -> MovingPath:
        return MovingPath(self.times[b], self.points[b], self.velocities[b], self.accelerations[b])

    def select(self, rows: np.ndarray) -> BatchedMovingPaths:
        """The motions of samples ``rows`` as a batch of their own."""
        return BatchedMovingPaths(self.times[rows], self.points[rows], self.velocities[rows], self.accelerations[rows])


class MovingPath(Path):
    """One motion x(t) through knots ``times`` (m + 1,) [s] from 0, with positions [m], velocities [m/s] and
    accelerations [m/s²] (m + 1, d) there, as a :class:`~ffsr_pin.paths.base.Path` (module doc)."""

    kind = "moving"

    def __init__(self, times, positions, velocities, accelerations) -> None:
        self._batch = BatchedMovingPaths(times, positions, velocities, accelerations)
        self.dimension = self._batch.dimension
        self.duration = float(self._batch.durations[0])
        self.knot_times = self._batch.times[0].copy()
        self._knots = [float(t) for t in self.knot_times]

    def __reduce__(self):
        b = self._batch
        return (MovingPath, (b.times[0], b.points[0], b.velocities[0], b.accelerations[0]))

    @property
    def time_law(self) -> LinearTimeLaw:  # type: ignore[override]
        return LinearTimeLaw(self.duration)

    @property
    def waypoint_fractions(self) -> np.ndarray:
        """σ of the knots (the arc length is integrated span by span between them)."""
        return self.knot_times / self.duration

    def _at(self, sigma, order: int) -> np.ndarray:
        """d^order p / dσ^order at σ (a scalar: the followers' case, kept cheap; or an array)."""
        if np.ndim(sigma) == 0:
            t = min(max(float(sigma), 0.0), 1.0) * self.duration
            k = min(max(bisect_right(self._knots, t) - 1, 0), len(self._knots) - 2)
            tau = (t - self._knots[k]) / (self._knots[k + 1] - self._knots[k])
            powers = np.array([1.0, tau, tau * tau, tau**3, tau**4, tau**5])
            return (powers @ self._batch.polynomials[order, 0, k]) * self.duration**order
        sigma = np.asarray(sigma, dtype=float)
        flat = sigma.reshape(-1)
        out = self._batch.motion(flat * self.duration, np.zeros(flat.size, dtype=int), order)
        return (out * self.duration**order).reshape(sigma.shape + (self.dimension,))

    def position(self, sigma):
        return self._at(sigma, 0)

    def tangent(self, sigma):
        return self._at(sigma, 1)

    def second_derivative(self, sigma):
        return self._at(sigma, 2)

    def motion(self, t, order: int = 0) -> np.ndarray:
        """x(t), ẋ(t) or ẍ(t) [m, m/s, m/s²] at times t [s]."""
        return self._at(np.asarray(t, dtype=float) / self.duration, order) / self.duration**order

    def describe(self) -> dict:
        b = self._batch
        return {
            "start": b.points[0, 0].tolist(),
            "end": b.points[0, -1].tolist(),
            "end_velocity": b.velocities[0, -1].tolist(),
            "knot_times": self.knot_times.tolist(),
        }


def capture_knots(start: np.ndarray, capture_time: float, grasp, track_s: float = 0.0, track_step: float = 0.25):
    """The knots of one capture approach: the start A [m] at rest at t = 0, the grasp point at ``capture_time`` T
    [s], then every ``track_step`` [s] (at most; evenly) while tracking it for ``track_s`` [s].

    ``grasp(t)`` gives the grasp point's (position [m], velocity [m/s], acceleration [m/s²]) at time t in the
    inertial frame (their first d = len(start) coordinates are used). Returns (times, positions, velocities,
    accelerations) for :class:`MovingPath` / :class:`BatchedMovingPaths`.
    """
    start = np.asarray(start, dtype=float)
    d = start.size
    steps = int(np.ceil(track_s / track_step - 1e-9)) if track_s > 0.0 else 0
    times = np.concatenate([[0.0], capture_time + np.linspace(0.0, track_s, steps + 1)])
    states = [grasp(float(t)) for t in times[1:]]
    positions = np.array([start] + [np.asarray(s[0], dtype=float)[:d] for s in states])
    velocities = np.array([np.zeros(d)] + [np.asarray(s[1], dtype=float)[:d] for s in states])
    accelerations = np.array([np.zeros(d)] + [np.asarray(s[2], dtype=float)[:d] for s in states])
    return times, positions, velocities, accelerations
