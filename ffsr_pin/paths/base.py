"""The ``Path`` interface: end-effector geometry parametrised by the path fraction σ ∈ [0, 1].

Every layer of the toolkit (follow, the start inverse kinematics, scans, torques, replay, viz, plots, the
workspace check, the JSON output) takes a :class:`Path` and never asks which kind it is. A new path type is
one file in this package that subclasses :class:`Path` and registers its YAML ``type`` name in
``paths/__init__.py``.

Geometry and timing are separate. A path gives the position p(σ) [m] in the inertial frame (origin at the
system CM), its derivatives p′(σ) [m] and p″(σ) [m] with respect to σ, and the fractions at which the motion
comes to rest (:attr:`Path.rest_fractions`). Its :attr:`Path.time_law` maps time to σ (the paper's quintic
rest-to-rest law, eqs 29–32, generalised to several rest points): the end-effector velocity and acceleration
are then

    ṙ_E = p′(σ) σ̇,        r̈_E = p″(σ) σ̇² + p′(σ) σ̈.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from functools import cached_property

import numpy as np

from ffsr_pin.errors import InputValueError
from ffsr_pin.paths.timelaw import QuinticTimeLaw

DRAW_POINTS = 201
"""Points at which a path is drawn (plots, viz) and first sampled to find the closest point."""


class Path(ABC):
    """End-effector geometry p(σ), σ ∈ [0, 1], followed in ``duration`` seconds.

    Subclasses implement :meth:`position`, :meth:`tangent` and :meth:`second_derivative` (vectorised: σ of
    shape (K,) gives (K, d)), and set ``duration`` and ``dimension``. They may override
    :attr:`rest_fractions` (default: at rest only at both ends) and :attr:`kind` (the YAML ``type``).
    """

    kind: str = "path"
    duration: float
    dimension: int

    # -- geometry (override) ---------------------------------------------------------------------------------
    @abstractmethod
    def position(self, sigma: float | np.ndarray) -> np.ndarray:
        """p(σ) [m]: shape (d,) for a scalar σ, (K, d) for K fractions."""

    @abstractmethod
    def tangent(self, sigma: float | np.ndarray) -> np.ndarray:
        """p′(σ) = dp/dσ [m] (the end-effector velocity per unit rate of σ)."""

    @abstractmethod
    def second_derivative(self, sigma: float | np.ndarray) -> np.ndarray:
        """p″(σ) = d²p/dσ² [m]."""

    @property
    def rest_fractions(self) -> np.ndarray:
        """The σ at which the motion comes to rest, increasing, from 0 to 1 (the time law's knots)."""
        return np.array([0.0, 1.0])

    @classmethod
    def from_points(cls, points: object, duration: float = 10.0, where: str = "path.points") -> Path:
        """The path through the defining ``points`` (the YAML ``path.points``); ``where`` names them in errors."""
        build: Callable[..., Path] = cls  # each path type's __init__ takes (points, duration, where)
        return build(points, duration, where=where)

    @property
    def waypoint_fractions(self) -> np.ndarray:
        """σ of the points that define the path, start and end included (a 6-D task may give one orientation
        per point after the start); the rest fractions by default."""
        return self.rest_fractions

    # -- derived (shared by every path) ------------------------------------------------------------------------
    @cached_property
    def time_law(self) -> QuinticTimeLaw:
        """σ(t), σ̇(t), σ̈(t) and t(σ): one quintic rest-to-rest law per span between rest fractions."""
        return QuinticTimeLaw(self.rest_fractions, self.duration)

    @property
    def start(self) -> np.ndarray:
        """p(0) [m]."""
        return self.position(0.0)

    @property
    def end(self) -> np.ndarray:
        """p(1) [m]."""
        return self.position(1.0)

    @cached_property
    def length(self) -> float:
        """Arc length [m], by Gauss–Legendre quadrature of |p′(σ)| on each span between rest and waypoint fractions."""
        nodes, weights = np.polynomial.legendre.leggauss(32)
        total = 0.0
        knots = np.union1d(self.rest_fractions, self.waypoint_fractions)
        for a, b in zip(knots[:-1], knots[1:]):
            sigma = 0.5 * (b - a) * nodes + 0.5 * (a + b)
            total += 0.5 * (b - a) * float(weights @ np.linalg.norm(self.tangent(sigma), axis=-1))
        return total

    def points_to_draw(self, count: int = DRAW_POINTS) -> np.ndarray:
        """(count, d) points along the path [m], for plots and the viewer (every rest point included)."""
        sigma = np.union1d(np.linspace(0.0, 1.0, count), self.rest_fractions)
        return self.position(sigma)

    def velocity(self, t: float | np.ndarray) -> np.ndarray:
        """ṙ_E(t) = p′(σ(t)) σ̇(t) [m/s]."""
        law = self.time_law
        return self.tangent(law.fraction(t)) * np.asarray(law.rate(t))[..., None]

    def acceleration(self, t: float | np.ndarray) -> np.ndarray:
        """r̈_E(t) = p″(σ) σ̇² + p′(σ) σ̈ [m/s²]."""
        law = self.time_law
        sigma, rate, accel = (
            law.fraction(t),
            np.asarray(law.rate(t))[..., None],
            np.asarray(law.acceleration(t))[..., None],
        )
        return self.second_derivative(sigma) * rate**2 + self.tangent(sigma) * accel

    def closest(self, point: np.ndarray) -> tuple[float, float]:
        """(σ, distance [m]) of the path point closest to ``point`` (its first ``dimension`` coordinates).

        Sampled at :data:`DRAW_POINTS`, then refined by Newton's method on the stationarity condition
        g(σ) = (p(σ) − x) · p′(σ) = 0 (g′ = |p′|² + (p − x) · p″), kept within the best sample's neighbours.
        """
        point = np.asarray(point, dtype=float)[: self.dimension]
        sigma = np.union1d(np.linspace(0.0, 1.0, DRAW_POINTS), np.union1d(self.rest_fractions, self.waypoint_fractions))
        distances = np.linalg.norm(self.position(sigma) - point, axis=1)
        k = int(np.argmin(distances))
        lo, hi = sigma[max(k - 1, 0)], sigma[min(k + 1, sigma.size - 1)]
        best_s, best_d = float(sigma[k]), float(distances[k])
        s = best_s
        for _ in range(30):
            r, t = self.position(s) - point, self.tangent(s)
            slope = float(t @ t + r @ self.second_derivative(s))
            if slope <= 0.0:
                break
            step = float(r @ t) / slope
            s = float(np.clip(s - step, lo, hi))
            d = float(np.linalg.norm(self.position(s) - point))
            if d < best_d:
                best_s, best_d = s, d
            if abs(step) < 1e-15:
                break
        return best_s, best_d

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Distance [m] of each point (K×≥d) from the path."""
        points = np.atleast_2d(points)
        return np.array([self.closest(p)[1] for p in points])

    def to_json(self) -> dict:
        """The path as the JSON output and the campaign store describe it."""
        return {"type": self.kind, "duration": self.duration, "length": self.length, **self.describe()}

    def describe(self) -> dict:
        """The defining points of the path (override): e.g. ``{"start": ..., "end": ...}``."""
        return {}


def check_points(points: object, where: str, minimum: int) -> np.ndarray:
    """A (K, 2) or (K, 3) array of finite waypoints [m], K ≥ ``minimum``, no two consecutive equal."""
    try:
        array = np.array(points, dtype=float)
    except (TypeError, ValueError):
        raise InputValueError(f"{where} must be a list of points, each of 2 or 3 numbers") from None
    if array.shape == (0,):  # [] : no point, so not "each of 2 or 3 numbers" either
        raise InputValueError(f"{where} needs at least {minimum} points, got none")
    if array.ndim != 2 or array.shape[1] not in (2, 3):
        raise InputValueError(f"{where} must be a list of points, each of 2 or 3 numbers")
    if array.shape[0] < minimum:
        raise InputValueError(f"{where} needs at least {minimum} points, got {array.shape[0]}")
    if not np.all(np.isfinite(array)):
        raise InputValueError(f"{where} contains NaN or infinity")
    steps = np.linalg.norm(np.diff(array, axis=0), axis=1)
    if np.any(steps < 1e-9):
        k = int(np.argmin(steps))
        raise InputValueError(
            f"{where}: points {k} and {k + 1} are both {array[k].tolist()}: zero length between them; remove the repeated point"
        )
    return array


def chord_fractions(points: np.ndarray) -> tuple[np.ndarray, float]:
    """(σ_k, total): each waypoint's share of the total chord length [m], from exactly 0 to exactly 1."""
    chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
    total = float(chords.sum())
    fractions = np.concatenate([[0.0], np.cumsum(chords) / total])
    fractions[-1] = 1.0
    return fractions, total


def check_duration(duration: float) -> float:
    duration = float(duration)
    if not (np.isfinite(duration) and duration > 0):
        raise InputValueError(f"path duration must be a positive number of seconds, got {duration}")
    return duration
