"""Many paths at once: B splines or polylines, each through its own waypoints (B, m, d), evaluated in numpy.

The batched engine (:mod:`ffsr_pin.follow.engine.integrator`) follows a batch of samples in lockstep; here each
sample may carry its own path. Every evaluation takes the fractions σ (M,) and the sample each belongs to,
``rows`` (M,), and returns (M, d):

- :class:`BatchedSplines`: the natural cubic spline of :mod:`ffsr_pin.paths.spline` (chord-length knots
  σ_k, p″ = 0 at both ends), its second derivatives M_k at the knots solved for every sample at once from the
  tridiagonal system (h_k = σ_{k+1} − σ_k)

      h_{k−1} M_{k−1} + 2 (h_{k−1} + h_k) M_k + h_k M_{k+1} = 6 [(P_{k+1} − P_k)/h_k − (P_k − P_{k−1})/h_{k−1}],

  and on [σ_k, σ_{k+1}], with a = σ_{k+1} − σ and b = σ − σ_k [1],

      p(σ) = [M_k a³ + M_{k+1} b³] / (6 h_k) + (P_k / h_k − M_k h_k / 6) a + (P_{k+1} / h_k − M_{k+1} h_k / 6) b;

- :class:`BatchedPolylines`: the straight segments of :mod:`ffsr_pin.paths.polyline`, at rest at every
  waypoint (its knots are per-sample rest fractions, and so is its time law, :class:`BatchedTimeLaw`);
- :class:`SharedPath`: one :class:`~ffsr_pin.paths.base.Path` for every sample (any type): the engine's usual case.

Each also gives the single :class:`~ffsr_pin.paths.base.Path` of one sample (:meth:`BatchedPaths.path`), which
the per-sample follower takes: the two are the same curve (tested against scipy's ``CubicSpline``).

[1] W. H. Press et al., *Numerical Recipes*, 3rd ed., section 3.3 (cubic spline interpolation).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable

import numpy as np

from ffsr_pin.errors import InputValueError
from ffsr_pin.paths.base import Path, check_duration
from ffsr_pin.paths.polyline import Polyline
from ffsr_pin.paths.spline import Spline
from ffsr_pin.paths.timelaw import quintic_acceleration, quintic_fraction, quintic_rate, quintic_time

GAUSS_NODES = 32
"""Gauss–Legendre nodes per span of the batched arc length (as :attr:`Path.length`)."""


def span_index(knots: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Per row: the k with knots[k] ≤ value < knots[k + 1], clipped to the spans (knots (M, r), values (M,))."""
    return np.clip(np.sum(knots <= values[:, None], axis=1) - 1, 0, knots.shape[1] - 2)


class BatchedTimeLaw:
    """The quintic rest-to-rest law of :class:`~ffsr_pin.paths.timelaw.QuinticTimeLaw`, with rest fractions
    (B, r) per sample and one ``duration`` [s]; ``rows`` picks the sample of each value."""

    def __init__(self, rest_fractions: np.ndarray, duration: float) -> None:
        self.rest_fractions = np.asarray(rest_fractions, dtype=float)
        self.duration = float(duration)
        self.knot_times = self.rest_fractions * self.duration

    def _span(self, t: np.ndarray, rows: np.ndarray):
        times, fractions = self.knot_times[rows], self.rest_fractions[rows]
        k = span_index(times, t)
        m = np.arange(t.size)
        return fractions[m, k], fractions[m, k + 1] - fractions[m, k], times[m, k], times[m, k + 1] - times[m, k]

    def fraction(self, t: np.ndarray, rows: np.ndarray) -> np.ndarray:
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        s0, ds, t0, dt = self._span(t, rows)
        return s0 + ds * quintic_fraction(t - t0, dt)

    def rate(self, t: np.ndarray, rows: np.ndarray) -> np.ndarray:
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        _, ds, t0, dt = self._span(t, rows)
        return ds * quintic_rate(t - t0, dt)

    def acceleration(self, t: np.ndarray, rows: np.ndarray) -> np.ndarray:
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        _, ds, t0, dt = self._span(t, rows)
        return ds * quintic_acceleration(t - t0, dt)

    def time(self, sigma: np.ndarray, rows: np.ndarray) -> np.ndarray:
        sigma = np.clip(np.asarray(sigma, dtype=float), 0.0, 1.0)
        fractions, times = self.rest_fractions[rows], self.knot_times[rows]
        k = span_index(fractions, sigma)
        m = np.arange(sigma.size)
        s0, ds = fractions[m, k], fractions[m, k + 1] - fractions[m, k]
        return times[m, k] + quintic_time((sigma - s0) / ds, 1.0) * (times[m, k + 1] - times[m, k])


class SharedPath:
    """One path for every sample of a batch (the engine's default): the batched interface over a :class:`Path`."""

    def __init__(self, path: Path) -> None:
        self.single = path
        self.law = path.time_law
        self.rest_fractions = np.asarray(path.rest_fractions, dtype=float)

    def knots(self, rows: np.ndarray) -> np.ndarray:
        """Rest fractions (M, r) of the samples ``rows``."""
        return np.broadcast_to(self.rest_fractions, (rows.size, self.rest_fractions.size))

    def tangent(self, sigma: np.ndarray, rows: np.ndarray) -> np.ndarray:
        return np.asarray(self.single.tangent(sigma), dtype=float).reshape(sigma.size, -1)

    def fraction(self, t: np.ndarray, rows: np.ndarray) -> np.ndarray:
        return self.law.fraction(t)

    def rate(self, t: np.ndarray, rows: np.ndarray) -> np.ndarray:
        return np.asarray(self.law.rate(t))

    def time(self, sigma: np.ndarray, rows: np.ndarray) -> np.ndarray:
        return self.law.time(sigma)

    def spans(self) -> int:
        """The most spans between rest or waypoint fractions of any sample (the step budget grows with them)."""
        return max(1, np.union1d(self.rest_fractions, self.single.waypoint_fractions).size - 1)


class BatchedPaths(ABC):
    """B paths of one type through waypoints (B, m, d) [m], each in ``duration`` [s] (the interface of
    :class:`SharedPath`, with ``rows`` picking each value's path)."""

    kind = "path"
    single_type: Callable[..., Path] = Path
    """The one-path class of this type, called with (points, duration)."""

    def __init__(self, points: np.ndarray, duration: float) -> None:
        points = np.asarray(points, dtype=float)
        if points.ndim != 3 or points.shape[1] < 2 or points.shape[2] not in (2, 3) or not np.all(np.isfinite(points)):
            raise InputValueError(
                f"batched waypoints must be a finite array (B, m ≥ 2, 2 or 3), got shape {points.shape}"
            )
        chords = np.linalg.norm(np.diff(points, axis=1), axis=2)
        if np.any(chords < 1e-9):
            raise InputValueError("batched waypoints: two consecutive points of a path coincide")
        self.points = points
        self.count, self.dimension = points.shape[0], points.shape[2]
        self.duration = check_duration(duration)
        self.waypoint_fractions = np.concatenate(
            [np.zeros((self.count, 1)), np.cumsum(chords, axis=1) / chords.sum(axis=1)[:, None]], axis=1
        )
        self.waypoint_fractions[:, -1] = 1.0
        self.rest_fractions = self._rest_fractions()
        self.law = BatchedTimeLaw(self.rest_fractions, self.duration)

    def _rest_fractions(self) -> np.ndarray:
        return np.tile([0.0, 1.0], (self.count, 1))

    def knots(self, rows: np.ndarray) -> np.ndarray:
        return self.rest_fractions[rows]

    def fraction(self, t, rows):
        return self.law.fraction(t, rows)

    def rate(self, t, rows):
        return self.law.rate(t, rows)

    def time(self, sigma, rows):
        return self.law.time(sigma, rows)

    def spans(self) -> int:
        return self.points.shape[1] - 1

    def _segment(self, sigma: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(k, h_k): the waypoint span of each σ and its width."""
        knots = self.waypoint_fractions[rows]
        k = span_index(knots, sigma)
        m = np.arange(sigma.size)
        return k, knots[m, k + 1] - knots[m, k]

    # -- geometry (each path type gives these) ---------------------------------------------------------------
    @abstractmethod
    def position(self, sigma: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """p(σ) [m] (M, d) of path ``rows`` (M,) at fractions σ (M,)."""

    @abstractmethod
    def tangent(self, sigma: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """p′(σ) [m] (M, d) of path ``rows`` at fractions σ (the arc lengths integrate its norm)."""

    @abstractmethod
    def second_derivative(self, sigma: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """p″(σ) [m] (M, d) of path ``rows`` at fractions σ."""

    # -- derived ---------------------------------------------------------------------------------------------
    def samples(self, count: int) -> np.ndarray:
        """(B, count, d) points of every path at ``count`` fractions evenly spread over [0, 1], with its waypoints."""
        sigma = np.linspace(0.0, 1.0, count)
        rows = np.repeat(np.arange(self.count), count)
        return self.position(np.tile(sigma, self.count), rows).reshape(self.count, count, self.dimension)

    def lengths(self) -> np.ndarray:
        """Arc length [m] of each path: Gauss–Legendre quadrature of |p′(σ)| on each waypoint span."""
        nodes, weights = np.polynomial.legendre.leggauss(GAUSS_NODES)
        a, b = self.waypoint_fractions[:, :-1], self.waypoint_fractions[:, 1:]  # (B, m − 1)
        sigma = 0.5 * (b - a)[..., None] * nodes + 0.5 * (a + b)[..., None]  # (B, m − 1, G)
        rows = np.repeat(np.arange(self.count), sigma[0].size)
        speed = np.linalg.norm(self.tangent(sigma.ravel(), rows), axis=1).reshape(sigma.shape)
        return np.sum(0.5 * (b - a) * (speed @ weights), axis=1)

    def path(self, b: int) -> Path:
        """The single path of sample ``b`` (for the per-sample follower and the YAML)."""
        return self.single_type(self.points[b], self.duration)


class BatchedSplines(BatchedPaths):
    """Natural cubic splines on chord length (:class:`~ffsr_pin.paths.spline.Spline`), one per sample."""

    kind = "spline"
    single_type = Spline

    def __init__(self, points: np.ndarray, duration: float) -> None:
        super().__init__(points, duration)
        self.moments = self._moments()

    def _moments(self) -> np.ndarray:
        """M_k = p″(σ_k) (B, m, d): the tridiagonal system of the module doc, natural ends M_0 = M_m = 0."""
        P, knots = self.points, self.waypoint_fractions
        h = np.diff(knots, axis=1)  # (B, m − 1)
        B, m, d = P.shape
        moments = np.zeros((B, m, d))
        if m < 3:  # two points: the straight segment
            return moments
        slopes = np.diff(P, axis=1) / h[..., None]
        rhs = 6.0 * np.diff(slopes, axis=1)  # (B, m − 2, d)
        n = m - 2
        system = np.zeros((B, n, n))
        i = np.arange(n)
        system[:, i, i] = 2.0 * (h[:, :-1] + h[:, 1:])
        system[:, i[1:], i[:-1]] = h[:, 1:-1]
        system[:, i[:-1], i[1:]] = h[:, 1:-1]
        moments[:, 1:-1] = np.linalg.solve(system, rhs)
        return moments

    def _local(self, sigma: np.ndarray, rows: np.ndarray):
        sigma = np.clip(np.asarray(sigma, dtype=float), 0.0, 1.0)
        k, h = self._segment(sigma, rows)
        left = self.waypoint_fractions[rows, k]
        a = (left + h - sigma)[:, None]
        b = (sigma - left)[:, None]
        P0, P1 = self.points[rows, k], self.points[rows, k + 1]
        M0, M1 = self.moments[rows, k], self.moments[rows, k + 1]
        return a, b, h[:, None], P0, P1, M0, M1

    def position(self, sigma, rows):
        a, b, h, P0, P1, M0, M1 = self._local(sigma, rows)
        return (M0 * a**3 + M1 * b**3) / (6.0 * h) + (P0 / h - M0 * h / 6.0) * a + (P1 / h - M1 * h / 6.0) * b

    def tangent(self, sigma, rows):
        a, b, h, P0, P1, M0, M1 = self._local(sigma, rows)
        return (M1 * b**2 - M0 * a**2) / (2.0 * h) + (P1 - P0) / h - (M1 - M0) * h / 6.0

    def second_derivative(self, sigma, rows):
        a, b, h, _, _, M0, M1 = self._local(sigma, rows)
        return (M0 * a + M1 * b) / h


class BatchedPolylines(BatchedPaths):
    """Straight segments through each sample's waypoints (:class:`~ffsr_pin.paths.polyline.Polyline`), at rest
    at every waypoint: σ is each path's arc-length fraction, and its knots are the rest fractions."""

    kind = "polyline"
    single_type = Polyline

    def _rest_fractions(self) -> np.ndarray:
        return self.waypoint_fractions

    def position(self, sigma, rows):
        sigma = np.asarray(sigma, dtype=float)
        k, h = self._segment(sigma, rows)
        tau = ((sigma - self.waypoint_fractions[rows, k]) / h)[:, None]
        P0 = self.points[rows, k]
        return P0 + tau * (self.points[rows, k + 1] - P0)

    def tangent(self, sigma, rows):
        k, h = self._segment(np.asarray(sigma, dtype=float), rows)
        return (self.points[rows, k + 1] - self.points[rows, k]) / h[:, None]

    def second_derivative(self, sigma, rows):
        return np.zeros((np.size(sigma), self.dimension))

    def lengths(self) -> np.ndarray:
        return np.sum(np.linalg.norm(np.diff(self.points, axis=1), axis=2), axis=1)


BATCHED_TYPES: dict[str, type[BatchedPaths]] = {"spline": BatchedSplines, "polyline": BatchedPolylines}
"""The path types a batch of candidate paths may have (the YAML ``path.type`` of each)."""
