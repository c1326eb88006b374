"""The economy of a manoeuvre: among the joint motions that reach the target, one of least effort.

The objectives (what the manoeuvre is chosen by; :data:`DEFAULT_OBJECTIVE` unless asked):

- ``travel``: the joints' path length Σⱼ ∫|q̇ⱼ| dt [rad], the default. It does not depend on the duration with zero
  momentum (a rest-to-rest path in joint space scaled in time), so it is what a manoeuvre costs in motion whatever
  the limits that set T. A small tie-breaker λ T³ ∫ Σⱼ q̈ⱼ² dt (λ = :data:`ACCELERATION_WEIGHT`, also
  duration-free) is added: the path of least travel alone turns sharply, and buys its last few percent of travel
  with twice the torque integral (Example 1 from 150°, 4 coefficients per joint: 15.4 rad, 137 N m at most and
  Σ∫τ² dt = 5.1e4 N² m² s without it; 15.9 rad, 98 N m and 2.6e4 with it), and an open-loop replay of such a
  motion drifts more.
- ``torque``: Σⱼ ∫τⱼ² dt [N² m² s], the actuators' effort, τ = H q̈ + c_h (eq 3, the reduced dynamics from Pinocchio's
  CRBA and non-linear effects, :func:`~ffsr_pin.dynamics.inverse.reduced_dynamics`).

Method: sequential least-squares quadratic programming (D. Kraft, "A software package for sequential quadratic
programming", DFVLR-FB 88-28, 1988; ``scipy.optimize.minimize(method="SLSQP")``), from a manoeuvre that already
reaches the target, on the search's fixed-step integration (:mod:`~ffsr_pin.manoeuvre.batched_attitude`): minimise
the objective subject to the end's attitude error e(c) = 0 and the limits of
:class:`~ffsr_pin.manoeuvre.approach.Constrained` (each joint inside its limits, every cone's margin ≥ 0, with
buffers, at the step times), whose Jacobians are exact (:mod:`~ffsr_pin.manoeuvre.sensitivity`). The travel's
|q̇| is smoothed as √(q̇² + δ²), δ = :data:`TRAVEL_SMOOTHING`, with its exact gradient (and the tie-breaker's), on
the half-step grid by the trapezoid rule; the torque integral is Simpson's rule on :data:`TORQUE_SAMPLES` step times, its gradient by central differences of
that fixed-grid sum (a smooth function of c). The economised manoeuvre is kept only when the accurate integration
(:func:`~ffsr_pin.manoeuvre.attitude.integrate_attitude`) confirms it within the tolerance and every limit, with
less effort; the search then polishes it as any other.

What it does not reach: SLSQP finds a local optimum near the manoeuvre it starts from, with the same end state
q_end, so with each joint's net turn fixed. The least travel found for any joint motion is computed apart
(:mod:`ffsr_pin.manoeuvre.least_travel`, seeded by ``scripts/travel_lower_bound.py``'s grid search): Example 1 from
150°, 13.91 rad within the 1° tolerance, by a path that winds joint 2 one whole turn (end state q_end + 2π e₂, the
same configuration), against 15.65 rad here. This family with that end state, fitted to that path and economised,
travels 14.6 rad (8 coefficients per joint; 14.2 without the tie-breaker, at 153 N m). It is not taken: the end state
is the path's start state on the IK branch (the anchoring and ``then`` start there), a second search costs about a
second, and from the search's own starts (c = 0 and the screened random ones) that end state economises to 19.4 rad
(18.3 with q2 − 2π): only a start near the least-travel path, which takes the grid search's minutes to find, gets to
14.6.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.polynomial.polynomial import polyval
from scipy.integrate import simpson
from scipy.optimize import minimize

from ffsr_pin.dynamics.inverse import reduced_dynamics
from ffsr_pin.dynamics.state import space_model
from ffsr_pin.manoeuvre.attitude import BaseRate
from ffsr_pin.manoeuvre.trajectory import bump_basis
from ffsr_pin.model import attitude as att
from ffsr_pin.model.robot import base_linear_velocity

if TYPE_CHECKING:
    from ffsr_pin.manoeuvre.search import Search

OBJECTIVES = ("travel", "torque")
"""What a manoeuvre can be chosen by (see the module docstring)."""
DEFAULT_OBJECTIVE = "travel"
"""The objective when none is given."""
ACCELERATION_WEIGHT = 1e-4
"""λ of the travel objective's tie-breaker λ T³ ∫ Σⱼ q̈ⱼ² dt (dimensionless for a rest-to-rest motion)."""
TRAVEL_SMOOTHING = 1e-3
"""δ [rad/s] of the smoothed |q̇| = √(q̇² + δ²) (adds at most δ T per joint to the travel)."""
ECONOMY_COUNT = 5
"""Shape coefficients per joint the economy works with (a manoeuvre found with fewer is padded with zeros, the same
motion), within :data:`ECONOMY_UNKNOWNS`. Example 1 from 150° (the only example with so few joints that the count
binds: Example 2 and the UR5 keep 4 and 2): 15.90 rad of travel and 98 N m at most with 4; 15.65 rad and 94 N m
with 5, at the same CPU; 15.42 rad with 6, but 120 N m, and a 1000 s mission's open-loop replay then leaves the
path by 1.4 mm, beyond its 1 mm; 15.25 rad with 8 and 120 iterations."""
ECONOMY_UNKNOWNS = 12
"""At most this many unknowns are added by the padding (a 6-joint arm keeps 2 per joint)."""
ECONOMY_ITERATIONS = 35
"""SLSQP iterations at most."""
TORQUE_SAMPLES = 21
"""Step times at which the torque objective is evaluated (Simpson's rule: the motion is a polynomial in time)."""
TORQUE_STEP = 1e-6
"""[rad] Central-difference step of the torque integral's gradient."""


class Travel:
    """Σⱼ ∫ √(q̇ⱼ² + δ²) dt [rad] and its gradient for the K = ``count`` family of the search at T = ``duration``."""

    def __init__(self, search: Search, count: int, duration: float) -> None:
        batch = search.batch(count, duration)
        self.n, self.count = search.q_from.size, count
        self.rate_basis = batch._db / duration  # (K, G): ∂q̇_j/∂c_jk on the half-step grid
        self.fixed_rates = batch._dq0 / duration  # (G, N)
        grid = self.fixed_rates.shape[0]
        self.weights = np.full(grid, duration / (grid - 1))
        self.weights[[0, -1]] *= 0.5
        tau = np.linspace(0.0, 1.0, grid)
        basis = bump_basis(count)
        self.acceleration_basis = np.array([b.deriv(2)(tau) for b in basis]).reshape(count, grid) / duration**2
        fixed = batch.end.fixed_part(batch.q_from, duration)
        self.fixed_accelerations = polyval(tau, (fixed[:, 2:] * np.arange(2, 6) * np.arange(1, 5)).T).T / duration**2
        self.smoothing = ACCELERATION_WEIGHT * duration**3  # ∫q̈² dt scales as 1/T³

    def __call__(self, c: np.ndarray) -> tuple[float, np.ndarray]:
        C = c.reshape(self.n, self.count)
        rates = self.fixed_rates + (C @ self.rate_basis).T
        smooth = np.sqrt(rates**2 + TRAVEL_SMOOTHING**2)
        gradient = (self.weights[:, None] * rates / smooth).T @ self.rate_basis.T
        accelerations = self.fixed_accelerations + (C @ self.acceleration_basis).T
        value = float(self.weights @ smooth.sum(axis=1)) + self.smoothing * float(
            self.weights @ (accelerations**2).sum(axis=1)
        )
        gradient = (
            gradient + 2.0 * self.smoothing * (self.weights[:, None] * accelerations).T @ self.acceleration_basis.T
        )
        return value, gradient.ravel()

    def value(self, c: np.ndarray) -> float:
        return self(c)[0]


class Torque:
    """Σⱼ ∫ τⱼ² dt [N² m² s] by Simpson's rule on :data:`TORQUE_SAMPLES` of the step times, and its gradient, for the
    K = ``count`` family of the search at T = ``duration``.

    The torques do not depend on the base's attitude (no gravity, so the dynamics are the same in any rotated frame):
    each sample's state is put at the identity attitude with its base-frame rates, ⁰ω0 of eq (1) at the attitude the
    fixed-step integration reaches there (it matters only under h_CM ≠ 0) and the base's linear velocity for zero
    linear momentum."""

    def __init__(self, search: Search, count: int, duration: float) -> None:
        self.search, self.count, self.duration = search, count, duration
        self.model = space_model(search.follower.robot.model)
        self.data = self.model.createData()
        self.base_rate = BaseRate(search.follower)
        steps = search.batch(count, duration).steps
        self.rows = np.linspace(0, steps, TORQUE_SAMPLES).round().astype(int)

    def integral(self, c: np.ndarray) -> float:
        search = self.search
        robot = search.follower.robot
        found = search.batch(self.count, self.duration).solve(c[None])
        joints = search.joints(c, self.duration)
        times = found.times[self.rows]
        qdots, qddots = joints.velocity(times), joints.acceleration(times)
        identity = np.array([0.0, 0.0, 0.0, 1.0])
        squares = np.empty(times.size)
        for k, row in enumerate(self.rows):
            q, quaternion = found.joint_angles[0, row], found.quaternions[0, row]
            configuration = robot.pinocchio_configuration(q, identity)
            omega = self.base_rate(q, qdots[k], att.rotation_matrix(quaternion), search.h_cm)
            v = np.concatenate([np.zeros(3), omega, qdots[k]])
            v[:3] = base_linear_velocity(self.model, self.data, configuration, v)
            H, c_h = reduced_dynamics(self.model, configuration, v, self.data)
            squares[k] = float(np.sum((H @ qddots[k] + c_h) ** 2))
        return float(simpson(squares, x=times))

    value = integral

    def __call__(self, c: np.ndarray) -> tuple[float, np.ndarray]:
        gradient = np.empty(c.size)
        for p in range(c.size):
            up, down = c.copy(), c.copy()
            up[p] += TORQUE_STEP
            down[p] -= TORQUE_STEP
            gradient[p] = (self.integral(up) - self.integral(down)) / (2.0 * TORQUE_STEP)
        return self.integral(c), gradient


COSTS: dict[str, type[Travel] | type[Torque]] = {"travel": Travel, "torque": Torque}


def effort_of(search: Search, c: np.ndarray, duration: float, objective: str) -> float:
    """The ``objective`` of coefficients c (N × K) on the search's grid (see :class:`Travel`, :class:`Torque`)."""
    return COSTS[objective](search, c.shape[1], duration).value(c.ravel())


def economise(
    search: Search, c: np.ndarray, duration: float, err: float, objective: str
) -> tuple[np.ndarray, float, bool]:
    """(c, attitude error [rad], whether it was economised) for the manoeuvre of least ``objective`` found by SLSQP
    from c (N × K), which reaches the target inside every limit with the attitude error ``err`` [rad]: c itself
    (padded to :data:`ECONOMY_COUNT` per joint, the same motion) when the economised one does not hold at the
    accurate tolerances or costs no less."""
    from ffsr_pin.manoeuvre.approach import Constrained
    from ffsr_pin.manoeuvre.candidates import padded

    n = search.q_from.size
    count = max(c.shape[1], min(ECONOMY_COUNT, ECONOMY_UNKNOWNS // n))
    start = padded(c, count)
    cost = COSTS[objective](search, count, duration)
    constrained = Constrained(search, duration)
    reach = {"type": "eq", "fun": lambda x: constrained(x)[0].errors[0], "jac": lambda x: constrained(x)[1].error}
    before = cost.value(start)
    found = minimize(
        cost,
        start,
        jac=True,
        method="SLSQP",
        bounds=constrained.bounds(start.size),
        constraints=[reach, constrained.inequalities],
        options={"maxiter": ECONOMY_ITERATIONS},
    )
    after = cost.value(found.x) if np.all(np.isfinite(found.x)) else np.inf
    if after < before:
        economised, excess = search.error(found.x, duration)
        if economised <= search.coarse_tolerance and excess == 0.0:
            search.say(f"least {objective}: {before:.4g} → {after:.4g} in {found.nit} SLSQP iterations")
            return found.x.reshape(n, count), economised, True
    return start.reshape(n, count), err, False
