"""Joint trajectories with free shape coefficients, from rest to a given end state (Tortopidis & Papadopoulos 2007,
ref. [5], whose rest-to-rest family this generalises to a moving end).

    q(t) = q_from + (q_end − q_from) s(τ) + T q̇_end e₁(τ) + T² q̈_end e₂(τ) + Σ_k c_k b_k(τ),      τ = t / T ∈ [0, 1]

- s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, the quintic rest-to-rest blend (eq 31's law): s(0) = 0, s(1) = 1, and its first
  two derivatives vanish at both ends.
- e₁(τ) = −4τ³ + 7τ⁴ − 3τ⁵ and e₂(τ) = ½ τ³ (1 − τ)², the quintic Hermite functions of the end rate and the end
  acceleration: both vanish with their first two derivatives at τ = 0 and vanish at τ = 1, where e₁′ = 1, e₁″ = 0,
  e₂′ = 0 and e₂″ = 1. So q(T) = q_end, q̇(T) = q̇_end and q̈(T) = q̈_end: the motion ends in the state a path
  starts from (:class:`EndState`). Under h_CM ≠ 0 that state moves (the base keeps turning, and holding the
  end-effector still at A takes joint motion); with h_CM = 0 it is at rest, and the family is rest-to-rest.
- b_k(τ) = 64 τ³ (1 − τ)³ P_k(2τ − 1), k = 0 … K−1, with P_k the Legendre polynomials: b_k and its first two
  derivatives vanish at τ = 0 and τ = 1, so the coefficients change neither end state. The factor 64 makes
  |b_0| ≤ 1, so a coefficient c_k [rad] is about the size of the excursion it adds.

The motion starts at rest (q̇ = q̈ = 0) at q_from. Each joint has its own K coefficients (N·K in all). Pure
functions of (τ, coefficients), vectorised over time.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.polynomial import Polynomial
from numpy.polynomial import legendre as leg
from numpy.polynomial.polynomial import polyval

BLEND = Polynomial([0.0, 0.0, 0.0, 10.0, -15.0, 6.0])
"""s(τ): the quintic rest-to-rest blend."""
END_RATE = Polynomial([0.0, 0.0, 0.0, -4.0, 7.0, -3.0])
"""e₁(τ): the end rate's Hermite function (e₁′(1) = 1)."""
END_ACCELERATION = Polynomial([0.0, 0.0, 0.0, 0.5, -1.0, 0.5])
"""e₂(τ): the end acceleration's Hermite function (e₂″(1) = 1)."""


@dataclass(frozen=True)
class EndState:
    """The joint state a manoeuvre ends in: ``q`` [rad], ``rate`` q̇ [rad/s], ``acceleration`` q̈ [rad/s²] (N each).

    It is the state the next phase starts from (the path's start state at the attitude reached, see
    :func:`~ffsr_pin.manoeuvre.join.path_start_state`), so that q, q̇ and q̈, and with them the torques of eq (3),
    are continuous where the phases join."""

    q: np.ndarray
    rate: np.ndarray
    acceleration: np.ndarray

    @classmethod
    def at_rest(cls, q) -> EndState:
        q = np.asarray(q, dtype=float)
        return cls(q, np.zeros_like(q), np.zeros_like(q))

    def distance(self, other: EndState, duration: float) -> float:
        """The largest difference of the two states, in [rad] over a manoeuvre of ``duration`` T [s]: |Δq|, T |Δq̇|
        and T² |Δq̈| (what each changes of the trajectory)."""
        return float(
            max(
                np.max(np.abs(self.q - other.q)),
                duration * np.max(np.abs(self.rate - other.rate)),
                duration**2 * np.max(np.abs(self.acceleration - other.acceleration)),
            )
        )

    def as_vector(self, duration: float) -> np.ndarray:
        """[q, T q̇, T² q̈] [rad] (3N): the state on one scale, for a manoeuvre of ``duration`` T [s]."""
        return np.concatenate([self.q, duration * self.rate, duration**2 * self.acceleration])

    @classmethod
    def from_vector(cls, vector: np.ndarray, duration: float) -> EndState:
        """The inverse of :meth:`as_vector`."""
        q, rate, acceleration = np.split(np.asarray(vector, dtype=float), 3)
        return cls(q, rate / duration, acceleration / duration**2)

    def fixed_part(self, q_from: np.ndarray, duration: float) -> np.ndarray:
        """The part of q(τ) that does not depend on the coefficients, as power series in τ (N × 6)."""
        P = np.zeros((q_from.size, 6))
        P[:, 0] = q_from
        P += (self.q - q_from)[:, None] * BLEND.coef[None, :]
        P += duration * self.rate[:, None] * END_RATE.coef[None, :]
        P += duration**2 * self.acceleration[:, None] * END_ACCELERATION.coef[None, :]
        return P


def bump_basis(count: int) -> list[Polynomial]:
    """b_0 … b_{count−1} as polynomials in τ (see the module docstring)."""
    window = 64.0 * Polynomial([0.0, 1.0]) ** 3 * Polynomial([1.0, -1.0]) ** 3
    shifted = Polynomial([-1.0, 2.0])  # 2τ − 1
    out = []
    for k in range(count):
        legendre_k = Polynomial(leg.leg2poly([0.0] * k + [1.0]))
        out.append(window * legendre_k(shifted))
    return out


@dataclass(frozen=True)
class JointTrajectory:
    """q(t) of the module docstring: ``q_from`` [rad] (N), the ``end`` state, ``coefficients`` [rad] (N×K),
    ``duration`` T [s]. ``position``, ``velocity`` [rad/s] and ``acceleration`` [rad/s²] take times t [s] (scalar or
    K-array)."""

    q_from: np.ndarray
    end: EndState
    coefficients: np.ndarray
    duration: float

    @classmethod
    def make(cls, q_from, end, coefficients, duration: float) -> JointTrajectory:
        """``end``: an :class:`EndState`, or end joint angles [rad] to reach at rest."""
        q_from = np.asarray(q_from, dtype=float)
        end = end if isinstance(end, EndState) else EndState.at_rest(end)
        coefficients = np.asarray(coefficients, dtype=float).reshape(q_from.size, -1)
        return cls(q_from, end, coefficients, float(duration))

    @property
    def q_end(self) -> np.ndarray:
        return self.end.q

    @property
    def count(self) -> int:
        """Shape coefficients per joint (K)."""
        return self.coefficients.shape[1]

    @cached_property
    def _polynomials(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Each joint's q_j(τ) as power-series coefficients (N × degree+1), and those of dq/dτ and d²q/dτ²."""
        basis = bump_basis(self.count)
        degree = max([5] + [b.degree() for b in basis])
        P = np.zeros((self.q_from.size, degree + 1))
        P[:, :6] = self.end.fixed_part(self.q_from, self.duration)
        for k, b in enumerate(basis):
            P[:, : b.coef.size] += self.coefficients[:, k : k + 1] * b.coef[None, :]
        dP = P[:, 1:] * np.arange(1, degree + 1)[None, :]
        ddP = dP[:, 1:] * np.arange(1, degree)[None, :]
        return P, dP, ddP

    def _evaluate(self, t, order: int) -> np.ndarray:
        """The ``order``-th derivative at t; at t = T exactly the end state's own value, which the power series gives
        only up to the rounding of its cancelling terms (a few 1e-12 rad/s at τ = 1 with K = 4)."""
        tau = np.asarray(t, dtype=float) / self.duration
        values = polyval(tau, self._polynomials[order].T) * self.duration ** (-order)  # N (× samples)
        end = (self.end.q, self.end.rate, self.end.acceleration)[order]
        if np.ndim(t) == 0:
            return end.copy() if tau == 1.0 else values
        values[:, tau == 1.0] = end[:, None]
        return values.T

    def position(self, t) -> np.ndarray:
        return self._evaluate(t, 0)

    def velocity(self, t) -> np.ndarray:
        return self._evaluate(t, 1)

    def acceleration(self, t) -> np.ndarray:
        return self._evaluate(t, 2)

    def state(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(q, q̇) at one time t [s], in one product of the stacked power series with the powers of τ (what an
        integrator's right-hand side needs; numpy's ``polyval`` costs ten times as much on one scalar)."""
        stacked, exponents = self._stacked
        values = stacked @ ((float(t) / self.duration) ** exponents)
        n = self.q_from.size
        return values[:n], values[n:] / self.duration

    @cached_property
    def _stacked(self) -> tuple[np.ndarray, np.ndarray]:
        """The power series of q and of dq/dτ, one joint per row (2N × degree+1), and the exponents 0 … degree."""
        P, dP, _ = self._polynomials
        return np.vstack([P, np.pad(dP, ((0, 0), (0, 1)))]), np.arange(P.shape[1], dtype=float)

    def with_duration(self, duration: float) -> JointTrajectory:
        """The same end state reached in ``duration`` [s]. From rest to rest it is the same path in joint space (rates
        scale as 1/T, accelerations as 1/T²); a moving end state keeps its rates [rad/s], so the path changes."""
        return JointTrajectory(self.q_from, self.end, self.coefficients, float(duration))
