"""The time law σ(t): the paper's quintic rest-to-rest law (eqs 29–32), generalised to several rest points.

The paper moves the end-effector along its line with x_E = s(t), s a quintic polynomial that starts and ends
at rest (eq 31). Here the law is written for the path fraction σ ∈ [0, 1], so it applies to any path: between
consecutive *rest fractions* σ_0 = 0 < σ_1 < … < σ_m = 1 it is one quintic

    σ(t) = σ_k + (σ_{k+1} − σ_k) · (10τ³ − 15τ⁴ + 6τ⁵),   τ = (t − t_k) / (t_{k+1} − t_k),

with zero rate and acceleration at both knots. Each span's duration is proportional to its share of σ (for
a polyline, whose σ is the arc-length fraction, that is the share of the length). With one span this is
exactly eq (31) with t_fin = ``duration``.

This is the only place where σ and t are converted into each other.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ffsr_pin.errors import InputValueError

MAX_DURATION = 1e9
"""[s] (about 32 years): a longer duration is refused; eq (31)'s powers of 1/t_fin would underflow."""


def quintic_fraction(t: np.ndarray | float, duration: float) -> np.ndarray:
    """Eq (31) for a rest-to-rest motion: σ(t) = 10τ³ − 15τ⁴ + 6τ⁵, τ = t / t_fin."""
    tau = np.clip(np.asarray(t, dtype=float) / duration, 0.0, 1.0)
    return tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)


def quintic_rate(t: np.ndarray | float, duration: float) -> np.ndarray:
    """dσ/dt [1/s] of eq (31): 30 τ² (1 − τ)² / t_fin."""
    tau = np.clip(np.asarray(t, dtype=float) / duration, 0.0, 1.0)
    return 30.0 * tau**2 * (1.0 - tau) ** 2 / duration


def quintic_acceleration(t: np.ndarray | float, duration: float) -> np.ndarray:
    """d²σ/dt² [1/s²] of eq (31): 60 τ (1 − τ)(1 − 2τ) / t_fin²."""
    tau = np.clip(np.asarray(t, dtype=float) / duration, 0.0, 1.0)
    return 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / duration**2


def quintic_time(sigma: np.ndarray | float, duration: float) -> np.ndarray:
    """The time [s] at which eq (31) reaches σ (its inverse, by bisection to machine precision)."""
    sigma = np.clip(np.asarray(sigma, dtype=float), 0.0, 1.0)
    lo, hi = np.zeros_like(sigma), np.ones_like(sigma)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        below = quintic_fraction(mid, 1.0) < sigma
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    # The law is flat at both ends (σ = 1 − O((1 − τ)³)): bisection stops ~1e-6 short there; the ends are exact.
    tau = np.where(sigma >= 1.0, 1.0, np.where(sigma <= 0.0, 0.0, 0.5 * (lo + hi)))
    return tau * duration


@dataclass(frozen=True)
class QuinticTimeLaw:
    """A piecewise quintic rest-to-rest law through ``rest_fractions`` (σ knots), in ``duration`` [s] overall."""

    rest_fractions: np.ndarray
    duration: float
    knot_times: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        knots = np.asarray(self.rest_fractions, dtype=float)
        if knots.ndim != 1 or knots.size < 2 or knots[0] != 0.0 or knots[-1] != 1.0 or np.any(np.diff(knots) <= 0):
            raise InputValueError(f"rest fractions must increase from 0 to 1, got {knots.tolist()}")
        if not (np.isfinite(self.duration) and 0.0 < self.duration <= MAX_DURATION):
            raise InputValueError(
                f"path duration must be a positive number of seconds up to {MAX_DURATION:g}, got {self.duration}"
            )
        object.__setattr__(self, "rest_fractions", knots)
        object.__setattr__(self, "knot_times", knots * float(self.duration))

    def _span(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """For each time: (σ_k, Δσ_k, t_k, Δt_k) of the span it lies in."""
        k = np.clip(np.searchsorted(self.knot_times, t, side="right") - 1, 0, self.knot_times.size - 2)
        s0, t0 = self.rest_fractions[k], self.knot_times[k]
        return s0, self.rest_fractions[k + 1] - s0, t0, self.knot_times[k + 1] - t0

    def fraction(self, t: np.ndarray | float) -> np.ndarray:
        """σ(t)."""
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        s0, ds, t0, dt = self._span(t)
        return s0 + ds * quintic_fraction(t - t0, dt)

    def rate(self, t: np.ndarray | float) -> np.ndarray:
        """σ̇(t) [1/s]."""
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        _, ds, t0, dt = self._span(t)
        return ds * quintic_rate(t - t0, dt)

    def acceleration(self, t: np.ndarray | float) -> np.ndarray:
        """σ̈(t) [1/s²]."""
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        _, ds, t0, dt = self._span(t)
        return ds * quintic_acceleration(t - t0, dt)

    def time(self, sigma: np.ndarray | float) -> np.ndarray:
        """t(σ) [s], the inverse of :meth:`fraction`."""
        sigma = np.clip(np.asarray(sigma, dtype=float), 0.0, 1.0)
        k = np.clip(np.searchsorted(self.rest_fractions, sigma, side="right") - 1, 0, self.rest_fractions.size - 2)
        s0, ds = self.rest_fractions[k], self.rest_fractions[k + 1] - self.rest_fractions[k]
        t0, dt = self.knot_times[k], self.knot_times[k + 1] - self.knot_times[k]
        return t0 + quintic_time((sigma - s0) / ds, 1.0) * dt
