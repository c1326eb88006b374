"""A moving path: from rest to a moving point's position, velocity and acceleration, then along its motion.

A capture (Aghili, IEEE T-RO 28(3), 2012) asks the end-effector to start at rest and to *meet* the target's grasp
point at a capture time T chosen by the planner, with the same position and velocity, and then, optionally, to
track it for a while. A rest-to-rest path cannot end in motion; this one is given by knots t_0 = 0 < t_1 = T < … <
t_m, each with a position, velocity and acceleration (x_k, ẋ_k, ẍ_k): the start A at rest, the grasp point's states
at T and, while tracking, at T + j h (:func:`capture_knots`).

**Geometry and time law, as any path.** On span k, [t_k, t_{k+1}] of length h_k, the end-effector is

    r_E(t) = P_k(u),   u = w_k(τ),   τ = (t − t_k) / h_k,

with P_k a quintic Hermite in the span's parameter u ∈ [0, 1] and w_k its time law. With the basis

    H0 = 1 − 10u³ + 15u⁴ − 6u⁵,   H1 = u − 6u³ + 8u⁴ − 3u⁵,   H2 = (u² − 3u³ + 3u⁴ − u⁵) / 2,
    H3 = (u³ − 2u⁴ + u⁵) / 2,      H4 = −4u³ + 7u⁴ − 3u⁵,       H5 = 10u³ − 15u⁴ + 6u⁵,

P_k = H0 P(0) + H1 P′(0) + H2 P″(0) + H3 P″(1) + H4 P′(1) + H5 P(1) (primes: d/du), so it takes its end data
exactly. Every span ends with w″ = 0 and u̇ = w′(1) / h, so there P′ = h ẋ / w′(1) and P″ = h² ẍ / w′(1)² give the
knot's velocity and acceleration exactly (ṙ_E = P′ u̇, r̈_E = P″ u̇² + P′ ü).

- The first span starts at rest through its time law, w_0 = H5 + β H4 (w′ = w″ = 0 at τ = 0; w′ = β and w″ = 0 at
  τ = 1; increasing for β ≤ 2.5), so its geometry may leave A in any direction: ṙ_E = P′ u̇ and r̈_E = P″ u̇² + P′ ü
  vanish at t = 0 whatever P′(0) and P″(0) are. β = |ẋ_1| h_0 / |x_1 − A| (within :data:`END_RATES`) makes the end
  tangent as long as the chord, |P′(1)| = |x_1 − A|. With zero angular momentum the followers integrate in the
  geometry only (the configuration-space path does not depend on the timing), and their steps grow with how sharply
  the curve bends and how unevenly it is parametrised. When the grasp point moves back towards A, a curve that
  leaves A along its chord must turn round in a hairpin just before x_1; so P′(0) and P″(0) are the free data that
  minimise the geometry's jerk ∫₀¹ |P‴(u)|² du, the minimum-jerk criterion of Flash & Hogan (J. Neurosci. 5(7),
  1985) in the path's parameter (:data:`MIN_JERK`: a fixed linear map of the other four data). The curve then
  starts to turn at A and spreads the turn over the span (the batched engine takes about a fifth fewer steps on
  Example 1's capture window); on a straight approach at an even pace, (P′(0), P″(0)) = (x_1 − A, 0), the line.
  Without tracking, the end acceleration is free (NaN at the knot): the contact needs the position and velocity
  only. Then the curve of least jerk is the one with none, the parabola through A tangent to ẋ_1 at x_1, and the
  knot's acceleration is set to its (:meth:`BatchedMovingPaths._free_end_accelerations`; a seventh fewer steps
  again).
- The tracking spans are the grasp point's motion itself: w_k(τ) = τ, P′ = h ẋ, P″ = h² ẍ at both ends, the
  quintic Hermite in time through the grasp point's states.

The path fraction σ grows by Δσ_k u on span k: Δσ_0 on the first, then c h_k on each tracking span, with c the
first span's end rate Δσ_0 β / h_0 (so σ̇ is continuous) and Δσ_0 + c (t_m − t_1) = 1. Then p′(σ) = P′ / Δσ_k and
p″(σ) = P″ / Δσ_k², both continuous at the knots (both sides give ẋ / c and ẍ / c²), and the time law
(:class:`MovingTimeLaw`) maps t ↔ σ through w_k: C² at the knots, one span for the followers. The followers, the
torques and the replay take a :class:`MovingPath` as they take any path; :class:`BatchedMovingPaths` is the batched
engine's form, one motion per sample (each its own knots and duration), and :meth:`BatchedMovingPaths.path` gives
the same motion as one path.
"""

from __future__ import annotations

from bisect import bisect_right

import numpy as np

from ffsr_pin.errors import InputValueError
from ffsr_pin.paths.base import Path
from ffsr_pin.paths.batched import BatchedPaths

HERMITE = np.array(
    [  # rows: H0 … H5 (of P(0), P′(0), P″(0), P″(1), P′(1), P(1)); columns: u⁰ … u⁵
        [1.0, 0.0, 0.0, -10.0, 15.0, -6.0],
        [0.0, 1.0, 0.0, -6.0, 8.0, -3.0],
        [0.0, 0.0, 0.5, -1.5, 1.5, -0.5],
        [0.0, 0.0, 0.0, 0.5, -1.0, 0.5],
        [0.0, 0.0, 0.0, -4.0, 7.0, -3.0],
        [0.0, 0.0, 0.0, 10.0, -15.0, 6.0],
    ]
)
"""Coefficients of the quintic Hermite basis in powers of u (module doc)."""


def _derivatives(coefficients: np.ndarray, count: int) -> list[np.ndarray]:
    """Power-series coefficients (rows: functions, columns: u⁰ … u⁵) of the functions and their first ``count``
    derivatives: c_j u^j → j c_j u^(j−1)."""
    out = [np.atleast_2d(coefficients)]
    for _ in range(count):
        c = out[-1]
        out.append(np.concatenate([c[:, 1:] * np.arange(1, 6), np.zeros((c.shape[0], 1))], axis=1))
    return out


DERIVATIVES = _derivatives(HERMITE, 2)
"""The Hermite basis's power coefficients and those of its first two derivatives."""
END_RATES = (0.2, 2.0)
"""The range of the first span's end rate β = w_0′(1): w_0 increases on [0, 1] for β ≤ 2.5."""


def _min_jerk_map() -> np.ndarray:
    """(2, 4): the free start data (P′(0), P″(0)) of a quintic Hermite that minimise ∫₀¹ |P‴|² du, as a linear map
    of the fixed data (P(0), P″(1), P′(1), P(1)). With G the Gram matrix of the basis's third derivatives,
    G_ij = ∫₀¹ H_i‴ H_j‴ du, the minimum has G_FF x_F + G_FX x_X = 0 (F: the free rows 1 and 2, X: the others)."""
    third = _derivatives(HERMITE, 3)[3]
    moments = 1.0 / (np.arange(6)[:, None] + np.arange(6)[None] + 1.0)  # ∫₀¹ u^(i+j) du
    gram = third @ moments @ third.T
    free, fixed = [1, 2], [0, 3, 4, 5]
    return -np.linalg.solve(gram[np.ix_(free, free)], gram[np.ix_(free, fixed)])


MIN_JERK = _min_jerk_map()
"""The first span's (P′(0), P″(0)) from (P(0), P″(1), P′(1), P(1)): the minimum-jerk geometry (module doc)."""


def from_rest_law(beta: np.ndarray) -> np.ndarray:
    """w_0 = H5 + β H4 (w_0(0) = w_0′(0) = w_0″(0) = 0, w_0(1) = 1, w_0′(1) = β, w_0″(1) = 0) and its two
    derivatives, for each β (B,): (B, 3, 6) power coefficients."""
    laws = np.asarray(beta, dtype=float)[:, None] * HERMITE[4] + HERMITE[5]
    return np.stack(_derivatives(laws, 2), axis=1)


LINEAR = np.array(_derivatives(np.array([0.0, 1.0, 0.0, 0.0, 0.0, 0.0]), 2))[:, 0]
"""w(τ) = τ and its derivatives: a tracking span's time law."""


def hermite_basis(u: np.ndarray, order: int) -> np.ndarray:
    """d^order/du^order of H0 … H5 at u (M,): shape (M, 6)."""
    return np.power.outer(np.asarray(u, dtype=float), np.arange(6)) @ DERIVATIVES[order].T


def _powers(x: np.ndarray) -> np.ndarray:
    """(M, 6): 1, x, …, x⁵ of each x (M,) (products, cheaper than ``np.power``)."""
    x = np.asarray(x, dtype=float).reshape(-1)
    out = np.empty((x.size, 6))
    out[:, 0] = 1.0
    out[:, 1] = x
    for j in range(2, 6):
        out[:, j] = out[:, j - 1] * x
    return out


def check_knots(times, positions, velocities, accelerations):
    """The knots (B, m + 1) and their values (B, m + 1, d) as float arrays, or one clear error."""
    times = np.atleast_2d(np.asarray(times, dtype=float))
    values = [np.asarray(v, dtype=float) for v in (positions, velocities, accelerations)]
    values = [v[None] if v.ndim == 2 else v for v in values]
    B, m = times.shape
    if m < 2 or any(v.ndim != 3 or v.shape[:2] != (B, m) or v.shape[2] not in (2, 3) for v in values):
        raise InputValueError(
            f"a moving path needs knot times (B, m ≥ 2) and positions, velocities, accelerations (B, m, 2 or 3), got "
            f"{times.shape} and {[v.shape for v in values]}"
        )
    free = np.isnan(values[2][:, -1]).all(axis=1) if m == 2 else np.zeros(B, dtype=bool)  # a free end acceleration
    values[2] = values[2].copy()
    values[2][free, -1] = 0.0
    if not all(np.all(np.isfinite(v)) for v in (times, *values)):
        raise InputValueError(
            "a moving path's knots contain NaN or infinity (only the end acceleration of a one-span path may be NaN: "
            "free)"
        )
    if np.any(times[:, 0] != 0.0) or np.any(np.diff(times, axis=1) <= 0.0):
        raise InputValueError("a moving path's knot times must start at 0 and increase")
    if np.any(values[1][:, 0] != 0.0) or np.any(values[2][:, 0] != 0.0):
        raise InputValueError("a moving path starts at rest: its first knot's velocity and acceleration are zero")
    values[2][free, -1] = np.nan
    return times, *values


class BatchedMovingPaths(BatchedPaths):
    """B motions, each through its own knots: times (B, m + 1) [s] from 0, positions [m], velocities [m/s] and
    accelerations [m/s²] (B, m + 1, d), the first at rest. Sample b lasts ``durations[b]``, its last knot."""

    kind = "moving"
    extends_past_end = True
    """Past its end (σ > 1, t > duration) each motion goes on along its last span's polynomials (geometry and time
    law), smooth: the batched engine's last step, which overshoots the end before its event locates it, then sees
    no kink in the right-hand side, as it would with the tangent held at σ = 1 (its error estimate would reject the
    step on a curved path). Before the start it is held at t = 0. The one path (:meth:`path`) stops at its end."""

    def __init__(self, times, positions, velocities, accelerations) -> None:  # no waypoints: not super().__init__
        self.times, self.points, self.velocities, self.accelerations = check_knots(
            times, positions, velocities, accelerations
        )
        self.count, self.dimension = self.points.shape[0], self.points.shape[2]
        self.durations = self.times[:, -1].copy()
        self.duration = float(self.durations.max())
        self.beta, self.fractions = self._parametrisation()
        self._free_end_accelerations()
        self.start_laws = from_rest_law(self.beta)  # (B, 3, 6)
        self.waypoint_fractions = np.tile([0.0, 1.0], (self.count, 1))
        self.rest_fractions = self.waypoint_fractions
        self.polynomials = self._polynomials()

    def _parametrisation(self) -> tuple[np.ndarray, np.ndarray]:
        """(β (B,), σ of the knots (B, m + 1)): β = |ẋ_1| h_0 / |x_1 − A| within :data:`END_RATES`, so that the
        first span's end tangent is as long as its chord (|P′(1)| = |x_1 − A|); the tracking spans' σ
        grows at the rate c = Δσ_0 β / h_0 that the first span ends with (σ̇ continuous), and Δσ_0 + c Σ h_k = 1."""
        h = np.diff(self.times, axis=1)
        chord = np.linalg.norm(self.points[:, 1] - self.points[:, 0], axis=1)
        speed = np.linalg.norm(self.velocities[:, 1], axis=1) * h[:, 0]
        beta = np.clip(speed / np.maximum(chord, 1e-12), *END_RATES)
        first = 1.0 / (1.0 + beta * (self.durations - self.times[:, 1]) / h[:, 0])
        rate = first * beta / h[:, 0]
        fractions = np.concatenate(
            [np.zeros((self.count, 1)), first[:, None] + rate[:, None] * (self.times[:, 1:] - self.times[:, 1:2])],
            axis=1,
        )
        fractions[:, -1] = 1.0
        return beta, fractions

    def _free_end_accelerations(self) -> None:
        """A one-span path whose end acceleration is NaN (free) ends with the one of its zero-jerk curve, the parabola
        P = A + (2c − s) u + (s − c) u² (c = x_1 − A, s = P′(1) = h ẋ_1 / β): P″(1) = 2 (s − c), so
        ẍ_1 = P″(1) (β / h)², stored as the knot's acceleration (the minimum-jerk start data then give the parabola)."""
        free = np.isnan(self.accelerations[:, -1]).any(axis=1)
        if not np.any(free):
            return
        h, beta = self.times[free, 1][:, None], self.beta[free][:, None]
        chord = self.points[free, 1] - self.points[free, 0]
        slope = h * self.velocities[free, 1] / beta
        self.accelerations[free, 1] = 2.0 * (slope - chord) * (beta / h) ** 2

    def _polynomials(self) -> np.ndarray:
        """(3, B, m, 6, d): P_k, P′_k and P″_k of every span as power series in u (module doc)."""
        P, V, A = self.points, self.velocities, self.accelerations
        h = np.diff(self.times, axis=1)[..., None]  # (B, m, 1)
        slope_end, curve_end = h * V[:, 1:], h**2 * A[:, 1:]
        slope_end[:, 0] /= self.beta[:, None]  # the first span ends at u̇ = β / h_0
        curve_end[:, 0] /= self.beta[:, None] ** 2
        slope_start, curve_start = h * V[:, :-1], h**2 * A[:, :-1]
        fixed = np.stack([P[:, 0], curve_end[:, 0], slope_end[:, 0], P[:, 1]], axis=1)  # (B, 4, d)
        slope_start[:, 0], curve_start[:, 0] = np.einsum("fx,bxd->fbd", MIN_JERK, fixed)  # the law is at rest
        data = np.stack([P[:, :-1], slope_start, curve_start, curve_end, slope_end, P[:, 1:]], axis=2)
        return np.stack([np.einsum("ij,bmid->bmjd", D, data) for D in DERIVATIVES])

    def _laws(self, k: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """(M, 3, 6): the time law w_k of each span index k of samples ``rows``, with its derivatives."""
        return np.where((k == 0)[:, None, None], self.start_laws[rows], LINEAR[None])

    # -- the time law ----------------------------------------------------------------------------------------
    def _time_span(self, t: np.ndarray, rows: np.ndarray):
        t = np.maximum(np.asarray(t, dtype=float).reshape(-1), 0.0)  # past the end: the last span goes on
        times = self.times[rows]
        k = np.clip(np.sum(times <= t[:, None], axis=1) - 1, 0, times.shape[1] - 2)
        m = np.arange(t.size)
        h = times[m, k + 1] - times[m, k]
        laws = self._laws(k, rows)  # (M, 3, 6)
        tau = _powers((t - times[m, k]) / h)
        w = np.einsum("mj,mrj->mr", tau, laws)  # w, w′, w″ at τ
        fractions = self.fractions[rows]
        return k, h, fractions[m, k], fractions[m, k + 1] - fractions[m, k], w

    def fraction(self, t, rows):
        _, _, s0, ds, w = self._time_span(t, rows)
        return s0 + ds * w[:, 0]

    def rate(self, t, rows):
        _, h, _, ds, w = self._time_span(t, rows)
        return ds * w[:, 1] / h

    def acceleration(self, t, rows):
        _, h, _, ds, w = self._time_span(t, rows)
        return ds * w[:, 2] / h**2

    def time(self, sigma, rows):
        k, u = self._span(sigma, rows)
        tau = np.where(k == 0, from_rest_inverse(u, self.start_laws[rows, 0]), u)
        times = self.times[rows]
        m = np.arange(u.size)
        return times[m, k] + tau * (times[m, k + 1] - times[m, k])

    def spans(self) -> int:
        return 1

    def rate_at_fraction(self, sigma, rows, iterations: int = 6) -> np.ndarray:
        """σ̇ [1/s] at the fractions σ of samples ``rows``, cheaply: τ from u on the first span by a few Newton steps
        from the cubic start τ ≈ (u / c₃)^(1/3) (relative error ~1e-10 after 6; :meth:`time` is the bracketed inverse),
        the constant c on the tracking spans. For peak rates along a motion, where σ is what the integration carries."""
        k, u = self._span(sigma, rows)
        c3, c4, c5 = self.start_laws[rows, 0, 3:].T  # w_0 = c₃τ³ + c₄τ⁴ + c₅τ⁵ (its other coefficients are 0)
        tau = np.clip(np.cbrt(u / c3), 0.0, 1.0)
        for _ in range(iterations):
            square = tau * tau
            slope = square * (3.0 * c3 + tau * (4.0 * c4 + 5.0 * c5 * tau))
            w = square * tau * (c3 + tau * (c4 + c5 * tau))
            tau = np.clip(tau - (w - u) / np.maximum(slope, 1e-12), 0.0, 1.0)
        slope = tau * tau * (3.0 * c3 + tau * (4.0 * c4 + 5.0 * c5 * tau))
        h = self.times[rows, 1] - self.times[rows, 0]
        return self.fractions[rows, 1] * np.where(k == 0, slope, self.beta[rows]) / h

    # -- the geometry ------------------------------------------------------------------------------------------
    def _span(self, sigma, rows) -> tuple[np.ndarray, np.ndarray]:
        """(span k, u) of each σ (u > 1 on the last span past the end)."""
        sigma = np.maximum(np.asarray(sigma, dtype=float).reshape(-1), 0.0)
        if self.fractions.shape[1] == 2:  # one span (no tracking): σ = u
            return np.zeros(sigma.size, dtype=int), sigma
        fractions = self.fractions[rows]
        k = np.clip(np.sum(fractions <= sigma[:, None], axis=1) - 1, 0, fractions.shape[1] - 2)
        m = np.arange(sigma.size)
        return k, (sigma - fractions[m, k]) / (fractions[m, k + 1] - fractions[m, k])

    def _geometry(self, sigma, rows, order: int) -> np.ndarray:
        k, u = self._span(sigma, rows)
        ds = self.fractions[rows, k + 1] - self.fractions[rows, k]
        return np.einsum("mj,mjd->md", _powers(u), self.polynomials[order, rows, k]) / ds[:, None] ** order

    def position(self, sigma, rows):
        return self._geometry(sigma, rows, 0)

    def tangent(self, sigma, rows):
        return self._geometry(sigma, rows, 1)

    def second_derivative(self, sigma, rows):
        return self._geometry(sigma, rows, 2)

    def motion(self, t: np.ndarray, rows: np.ndarray, order: int = 0) -> np.ndarray:
        """r_E, ṙ_E or r̈_E (``order`` 0, 1, 2) [m, m/s, m/s²] (M, d) of samples ``rows`` (M,) at times t (M,) [s]."""
        k, h, _, _, w = self._time_span(t, rows)
        powers = _powers(w[:, 0])
        P = [np.einsum("mj,mjd->md", powers, self.polynomials[r, rows, k]) for r in range(order + 1)]
        if order == 0:
            return P[0]
        rate, accel = (w[:, 1] / h)[:, None], (w[:, 2] / h**2)[:, None]
        return P[1] * rate if order == 1 else P[2] * rate**2 + P[1] * accel

    def lengths(self) -> np.ndarray:
        return np.array([self.path(b).length for b in range(self.count)])

    def path(self, b: int) -> MovingPath:
        return MovingPath(self.times[b], self.points[b], self.velocities[b], self.accelerations[b])


def from_rest_inverse(u: np.ndarray, laws: np.ndarray) -> np.ndarray:
    """τ with w_0(τ) = u for each row (``laws`` (M, 6): w_0's coefficients; w_0 increases on [0, 1]): Newton's
    method from the cubic start τ ≈ (u / c₃)^(1/3), kept in a bracket that each step narrows, until |w_0(τ) − u| ≤ 1e-14."""
    u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    lo, hi = np.zeros_like(u), np.ones_like(u)
    tau = np.clip(np.cbrt(u / laws[:, 3]), 0.0, 1.0)
    slope = laws[:, 1:] * np.arange(1, 6)
    for _ in range(60):
        powers = _powers(tau)
        g = np.einsum("mj,mj->m", powers, laws) - u
        done = np.abs(g) <= 1e-14
        if np.all(done):
            break
        lo, hi = np.where(g < 0.0, tau, lo), np.where(g > 0.0, tau, hi)
        step = g / np.maximum(np.einsum("mj,mj->m", powers[:, :5], slope), 1e-300)
        new = tau - step
        bisect = (new <= lo) | (new >= hi)  # outside the bracket: bisect
        tau = np.where(done, tau, np.where(bisect, 0.5 * (lo + hi), new))  # a converged row stays
    return np.where(u >= 1.0, 1.0, np.where(u <= 0.0, 0.0, tau))


class MovingTimeLaw:
    """σ(t) of a :class:`MovingPath` (the interface of :class:`~ffsr_pin.paths.timelaw.QuinticTimeLaw`): at rest
    only at the start; cheap for one time at a time (the followers' calls)."""

    def __init__(self, path: MovingPath) -> None:
        self._batch, self._knots = path._batch, path._knots
        self.duration = path.duration

    @property
    def rest_fractions(self) -> np.ndarray:
        return np.array([0.0, 1.0])

    @property
    def knot_times(self) -> np.ndarray:
        return np.array([0.0, self.duration])

    def _scalar(self, t: float) -> tuple[float, float, float, np.ndarray]:
        knots = self._knots
        t = min(max(float(t), 0.0), self.duration)
        k = min(max(bisect_right(knots, t) - 1, 0), len(knots) - 2)
        h = knots[k + 1] - knots[k]
        tau = (t - knots[k]) / h
        law = self._batch.start_laws[0] if k == 0 else LINEAR
        s0, s1 = self._batch.fractions[0, k], self._batch.fractions[0, k + 1]
        return s0, s1 - s0, h, law @ np.array([1.0, tau, tau * tau, tau**3, tau**4, tau**5])

    def _call(self, t, which: int):
        if np.ndim(t) == 0:
            s0, ds, h, w = self._scalar(t)
            return np.float64(s0 + ds * w[0] if which == 0 else ds * w[which] / h**which)
        flat = np.clip(np.asarray(t, dtype=float).reshape(-1), 0.0, self.duration)  # held at the end, as any law
        rows = np.zeros(flat.size, dtype=int)
        method = (self._batch.fraction, self._batch.rate, self._batch.acceleration)[which]
        return method(flat, rows).reshape(np.shape(t))

    def fraction(self, t):
        return self._call(t, 0)

    def rate(self, t):
        return self._call(t, 1)

    def acceleration(self, t):
        return self._call(t, 2)

    def time(self, sigma):
        flat = np.clip(np.asarray(sigma, dtype=float).reshape(-1), 0.0, 1.0)
        out = self._batch.time(flat, np.zeros(flat.size, dtype=int))
        return out.reshape(np.shape(sigma)) if np.ndim(sigma) else np.float64(out[0])


class MovingPath(Path):
    """One motion through knots ``times`` (m + 1,) [s] from 0, with positions [m], velocities [m/s] and
    accelerations [m/s²] (m + 1, d) there, from rest, as a :class:`~ffsr_pin.paths.base.Path` (module doc)."""

    kind = "moving"

    def __init__(self, times, positions, velocities, accelerations) -> None:
        self._batch = BatchedMovingPaths(times, positions, velocities, accelerations)
        self.dimension = self._batch.dimension
        self.duration = float(self._batch.durations[0])
        self.knot_times = self._batch.times[0].copy()
        self._knots = [float(t) for t in self.knot_times]
        self._fractions = [float(s) for s in self._batch.fractions[0]]
        self._law = MovingTimeLaw(self)

    def __reduce__(self):
        b = self._batch
        return (MovingPath, (b.times[0], b.points[0], b.velocities[0], b.accelerations[0]))

    @property
    def time_law(self) -> MovingTimeLaw:
        return self._law

    @property
    def waypoint_fractions(self) -> np.ndarray:
        """σ of the knots (the arc length is integrated span by span between them)."""
        return self._batch.fractions[0].copy()

    def _at(self, sigma, order: int) -> np.ndarray:
        """d^order p / dσ^order at σ (a scalar: the followers' case, kept cheap; or an array)."""
        if np.ndim(sigma) == 0:
            knots = self._fractions
            s = min(max(float(sigma), 0.0), 1.0)
            k = min(max(bisect_right(knots, s) - 1, 0), len(knots) - 2)
            ds = knots[k + 1] - knots[k]
            u = (s - knots[k]) / ds
            powers = np.array([1.0, u, u * u, u**3, u**4, u**5])
            return (powers @ self._batch.polynomials[order, 0, k]) / ds**order
        sigma = np.asarray(sigma, dtype=float)
        flat = np.clip(sigma.reshape(-1), 0.0, 1.0)
        out = self._batch._geometry(flat, np.zeros(flat.size, dtype=int), order)
        return out.reshape(sigma.shape + (self.dimension,))

    def position(self, sigma):
        return self._at(sigma, 0)

    def tangent(self, sigma):
        return self._at(sigma, 1)

    def second_derivative(self, sigma):
        return self._at(sigma, 2)

    def motion(self, t, order: int = 0) -> np.ndarray:
        """r_E(t), ṙ_E(t) or r̈_E(t) [m, m/s, m/s²] at times t [s] (held at the end after it)."""
        flat = np.clip(np.asarray(t, dtype=float).reshape(-1), 0.0, self.duration)
        out = self._batch.motion(flat, np.zeros(flat.size, dtype=int), order)
        return out.reshape(np.shape(t) + (self.dimension,))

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
    inertial frame (their first d = len(start) coordinates are used). Without tracking the approach's end
    acceleration is left free (NaN: the grasp needs the same position and velocity only, the impulse does not see
    accelerations), so the path takes its zero-jerk curve, a parabola; with tracking it takes the grasp point's, so
    that the motion and its torques run on without a jump. Returns (times, positions, velocities, accelerations) for
    :class:`MovingPath` / :class:`BatchedMovingPaths`.
    """
    start = np.asarray(start, dtype=float)
    d = start.size
    steps = int(np.ceil(track_s / track_step - 1e-9)) if track_s > 0.0 else 0
    times = np.concatenate([[0.0], capture_time + np.linspace(0.0, track_s, steps + 1)])
    states = [grasp(float(t)) for t in times[1:]]
    positions = np.array([start] + [np.asarray(s[0], dtype=float)[:d] for s in states])
    velocities = np.array([np.zeros(d)] + [np.asarray(s[1], dtype=float)[:d] for s in states])
    accelerations = np.array([np.zeros(d)] + [np.asarray(s[2], dtype=float)[:d] for s in states])
    if steps == 0:
        accelerations[1] = np.nan  # free
    return times, positions, velocities, accelerations
