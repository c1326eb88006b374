"""Straight-line end-effector paths and the quintic time law (paper eqs 16, 29–32).

Points are in the inertial frame whose origin is the system CM. A path is parametrised by the fraction
``sigma`` ∈ [0, 1] from its start A to its end B: r_E(sigma) = A + sigma (B − A). The paper's eq (30) takes
x_E = s(t); here s(t) is normalised to the fraction, so x_E = x_A + sigma(t) (x_B − x_A).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InputValueError


def quintic_fraction(t: np.ndarray | float, duration: float) -> np.ndarray:
    """Eq (31) for a rest-to-rest motion: sigma(t) = 10τ³ − 15τ⁴ + 6τ⁵, τ = t / t_fin."""
    tau = np.clip(np.asarray(t, dtype=float) / duration, 0.0, 1.0)
    return tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)


def quintic_rate(t: np.ndarray | float, duration: float) -> np.ndarray:
    """d sigma / dt [1/s] of eq (31): 30 τ² (1 − τ)² / t_fin."""
    tau = np.clip(np.asarray(t, dtype=float) / duration, 0.0, 1.0)
    return 30.0 * tau**2 * (1.0 - tau) ** 2 / duration


def quintic_acceleration(t: np.ndarray | float, duration: float) -> np.ndarray:
    """d² sigma / dt² [1/s²] of eq (31): 60 τ (1 − τ)(1 − 2τ) / t_fin²."""
    tau = np.clip(np.asarray(t, dtype=float) / duration, 0.0, 1.0)
    return 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / duration**2


def quintic_time(sigma: np.ndarray | float, duration: float) -> np.ndarray:
    """The time [s] at which the quintic law reaches the fraction sigma (its inverse, by bisection)."""
    sigma = np.clip(np.asarray(sigma, dtype=float), 0.0, 1.0)
    lo, hi = np.zeros_like(sigma), np.ones_like(sigma)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        below = quintic_fraction(mid, 1.0) < sigma
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    return 0.5 * (lo + hi) * duration


@dataclass(frozen=True)
class StraightPath:
    """A straight line from ``start`` (A) to ``end`` (B) [m], followed in ``duration`` [s] (eq 31)."""

    start: np.ndarray
    end: np.ndarray
    duration: float = 10.0

    def __post_init__(self) -> None:
        start = np.asarray(self.start, dtype=float).reshape(-1)
        end = np.asarray(self.end, dtype=float).reshape(-1)
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "end", end)
        if start.shape != end.shape or start.size not in (2, 3):
            raise InputValueError(f"path start {start.tolist()} and end {end.tolist()} need 2 or 3 coordinates each")
        if not (np.all(np.isfinite(start)) and np.all(np.isfinite(end))):
            raise InputValueError(f"path start {start.tolist()} or end {end.tolist()} contains NaN or infinity")
        if np.linalg.norm(end - start) < 1e-9:
            raise InputValueError(f"path has zero length: start and end are both {start.tolist()}")
        if not (np.isfinite(self.duration) and self.duration > 0):
            raise InputValueError(f"path duration must be a positive number of seconds, got {self.duration}")

    @property
    def dimension(self) -> int:
        return self.start.size

    @property
    def displacement(self) -> np.ndarray:
        """B − A [m]: the end-effector velocity per unit rate of the fraction sigma."""
        return self.end - self.start

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.displacement))

    def point(self, sigma: float | np.ndarray) -> np.ndarray:
        """r_E(sigma) [m]."""
        sigma = np.asarray(sigma, dtype=float)
        return self.start + np.multiply.outer(sigma, self.displacement)

    def velocity(self, t: float) -> np.ndarray:
        """Eq (32): ṙ_E(t) [m/s] under the quintic law."""
        return self.displacement * float(quintic_rate(t, self.duration))

    def fraction_of(self, point: np.ndarray) -> float:
        """The fraction of the orthogonal projection of ``point`` onto the line."""
        d = self.displacement
        return float(np.dot(np.asarray(point)[: d.size] - self.start, d) / np.dot(d, d))

    def distance_to_line(self, point: np.ndarray) -> float:
        """Distance [m] of ``point`` from the (infinite) line AB."""
        point = np.asarray(point)[: self.dimension]
        return float(np.linalg.norm(point - self.point(self.fraction_of(point))))

    def slope_form(self) -> dict[str, float]:
        """Eq (16a) / (29): y = K1 x + L1 (and z = K2 x + L2 in space). Needs x_A ≠ x_B."""
        dx = self.displacement[0]
        if abs(dx) < 1e-12:
            raise InputValueError("the slope form y = K x + L of eqs (16)/(29) needs a path that is not parallel to y")
        K1 = self.displacement[1] / dx
        form = {"K1": float(K1), "L1": float(self.start[1] - K1 * self.start[0])}
        if self.dimension == 3:
            K2 = self.displacement[2] / dx
            form.update(K2=float(K2), L2=float(self.start[2] - K2 * self.start[0]))
        return form
