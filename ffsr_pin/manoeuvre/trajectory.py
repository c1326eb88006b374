"""Rest-to-rest joint trajectories with free shape coefficients (Tortopidis & Papadopoulos 2007, ref. [5]).

    q(t) = q_from + (q_end − q_from) s(τ) + Σ_k c_k b_k(τ),      τ = t / T ∈ [0, 1]

- s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, the quintic rest-to-rest blend (eq 31's law): s(0) = 0, s(1) = 1, and its first
  two derivatives vanish at both ends.
- b_k(τ) = 64 τ³ (1 − τ)³ P_k(2τ − 1), k = 0 … K−1, with P_k the Legendre polynomials: b_k and its first two
  derivatives vanish at τ = 0 and τ = 1, so the motion starts and ends at rest (q̇ = q̈ = 0) at q_from and q_end
  whatever the coefficients. The factor 64 makes |b_0| ≤ 1, so a coefficient c_k [rad] is about the size of the
  excursion it adds.

Each joint has its own K coefficients (N·K in all). Pure functions of (τ, coefficients), vectorised over time.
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
    """q(t) of the module docstring: ``q_from``, ``q_end`` [rad] (N), ``coefficients`` [rad] (N×K), ``duration``
    T [s]. ``position``, ``velocity`` [rad/s] and ``acceleration`` [rad/s²] take times t [s] (scalar or K-array)."""

    q_from: np.ndarray
    q_end: np.ndarray
    coefficients: np.ndarray
    duration: float

    @classmethod
    def make(cls, q_from, q_end, coefficients, duration: float) -> JointTrajectory:
        q_from, q_end = np.asarray(q_from, dtype=float), np.asarray(q_end, dtype=float)
        coefficients = np.asarray(coefficients, dtype=float).reshape(q_from.size, -1)
        return cls(q_from, q_end, coefficients, float(duration))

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
        P[:, 0] = self.q_from
        blend = BLEND.coef
        P[:, : blend.size] += (self.q_end - self.q_from)[:, None] * blend[None, :]
        for k, b in enumerate(basis):
            P[:, : b.coef.size] += self.coefficients[:, k : k + 1] * b.coef[None, :]
        dP = P[:, 1:] * np.arange(1, degree + 1)[None, :]
        ddP = dP[:, 1:] * np.arange(1, degree)[None, :]
        return P, dP, ddP

    def _evaluate(self, t, order: int) -> np.ndarray:
        tau = np.asarray(t, dtype=float) / self.duration
        values = polyval(tau, self._polynomials[order].T) * self.duration ** (-order)  # N (× samples)
        return values if np.ndim(t) == 0 else values.T

    def position(self, t) -> np.ndarray:
        return self._evaluate(t, 0)

    def velocity(self, t) -> np.ndarray:
        return self._evaluate(t, 1)

    def acceleration(self, t) -> np.ndarray:
        return self._evaluate(t, 2)

    def state(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(q, q̇) at one time t [s], in one polynomial evaluation (what an integrator's right-hand side needs)."""
        P, dP, _ = self._polynomials
        tau = float(t) / self.duration
        values = polyval(tau, self._stacked.T)
        n = self.q_from.size
        return values[:n], values[n:] / self.duration

    @cached_property
    def _stacked(self) -> np.ndarray:
        P, dP, _ = self._polynomials
        return np.vstack([P, np.pad(dP, ((0, 0), (0, 1)))])

    def with_duration(self, duration: float) -> JointTrajectory:
        """The same path in joint space, run in ``duration`` [s] (rates scale as 1/T, accelerations as 1/T²)."""
        return JointTrajectory(self.q_from, self.q_end, self.coefficients, float(duration))
