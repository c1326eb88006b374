"""The least joint travel of an arm-only reorientation of a planar robot at zero momentum: what economy can reach.

With h_CM = 0, eq (1) gives the base's rate ω0 = a(q)·q̇, a(q) = −⁰D⁻¹ ⁰D_q (planar: ⁰D is the whole system's
inertia about the CM for the base's rotation about z, a scalar, and ⁰D_q a row). The angle a joint path turns the base by,

    Δθ0 = ∫ a(q)·dq        [rad],

depends on the path only (its holonomy), not on its timing. So the least travel Σⱼ ∫|q̇ⱼ| dt of a manoeuvre that
turns the base by a given angle is the shortest joint path in the L1 metric with that holonomy: an isoperimetric
problem, as for the coupled rigid bodies of C. Fernandes, L. Gurvits and Z. Li, "Near-optimal nonholonomic motion
planning for a system of coupled rigid bodies", IEEE Trans. Automatic Control 39(3), 1994. By Pontryagin's principle
its extremals move one joint at a time (the L1 ball's vertices) except on singular arcs, so they turn corners.

Solved here by direct transcription (J. T. Betts, *Practical Methods for Optimal Control and Estimation Using
Nonlinear Programming*, 2nd ed., SIAM 2010, ch. 4):

- the path is a polyline of N steps d_k [rad] from q_from; its travel Σ_k |d_k|₁ is written Σ_k (p_k + n_k) with
  d_k = p_k − n_k, p_k, n_k ≥ 0, the linear-programming form of an L1 norm, so the objective is linear;
- the holonomy is Σ_k ∫₀¹ a(x_k + s d_k)·d_k ds, x_k the step's start, by Gauss–Legendre quadrature on each step,
  a(q) from Pinocchio's centroidal map at each node and ∂a/∂q by central differences;
- the end is the path's start state at the attitude reached, θ_target + δ with |δ| ≤ the tolerance (the manoeuvre's
  own end condition, :func:`~ffsr_pin.manoeuvre.join.path_start_state`), with each joint wound a whole number of
  turns (``winding``: the same configuration);
- SLSQP (D. Kraft, DFVLR-FB 88-28, 1988; ``scipy.optimize.minimize``) from a seed path finds a local optimum near
  it. Which optimum depends on the seed: ``scripts/travel_lower_bound.py`` seeds it with its grid search's staircase.

A polyline is itself a manoeuvre: each step a straight rest-to-rest move in joint space, whose travel is exactly
|d_k|₁ at any timing (self-collision is not modelled, as nowhere in the manoeuvres: Example 1's least-travel path
folds the arm at q2 = π and winds the elbow a whole turn). :func:`sequence_end_attitude` turns the base along such a sequence with the manoeuvre's
accurate integrator of eq (9) (:func:`~ffsr_pin.manoeuvre.attitude.integrate_attitude`), an independent check of the
holonomy computed here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import minimize

from ffsr_pin.manoeuvre.attitude import BaseRate, integrate_attitude
from ffsr_pin.manoeuvre.join import path_start_state
from ffsr_pin.manoeuvre.trajectory import JointTrajectory
from ffsr_pin.model import attitude as att

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem

QUADRATURE_NODES = 4
"""Gauss–Legendre nodes per step (a step of 0.25 rad integrates a to about 1e-13 rad)."""
DIFFERENCE_STEP = 1e-6
"""[rad] Central-difference step of ∂a/∂q and of the end state's ∂q_end/∂θ."""
ITERATIONS = 500
"""SLSQP iterations at most."""


class Connection:
    """a(q) = −⁰D⁻¹ ⁰D_q of a planar robot at zero momentum (dθ0 = a·dq [rad]), from the terms of eq (1) that the
    manoeuvre's integrator uses (:class:`~ffsr_pin.manoeuvre.attitude.BaseRate`), and its Jacobian ∂a/∂q by central
    differences."""

    def __init__(self, problem: Problem) -> None:
        if not problem.robot.planar:
            raise ValueError("the least-travel analysis is for planar robots (the base turns about z)")
        if np.any(problem.follower.h_cm):
            raise ValueError(
                "the least-travel analysis is for zero momentum (with h_CM ≠ 0 the turn depends on timing)"
            )
        self.base_rate, self.dof = BaseRate(problem.follower), problem.robot.dof

    def rates(self, points: np.ndarray) -> np.ndarray:
        """a at each row of ``points`` (P × N joint angles [rad]): P × N [rad/rad]."""
        out = np.empty_like(points)
        for row, q in enumerate(points):
            D, Dq = self.base_rate.terms(q)
            out[row] = -Dq[0] / D[0, 0]
        return out

    def with_jacobian(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(a, J) at each row of ``points``: J[p, k, i] = ∂a_k/∂q_i (P × N × N)."""
        jacobian = np.empty(points.shape + (self.dof,))
        for i in range(self.dof):
            step = np.zeros(self.dof)
            step[i] = DIFFERENCE_STEP
            jacobian[:, :, i] = (self.rates(points + step) - self.rates(points - step)) / (2.0 * DIFFERENCE_STEP)
        return self.rates(points), jacobian


def _nodes(q_from: np.ndarray, steps: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(the quadrature's points on each step, K × G × N [rad]; its nodes in [0, 1]; its weights)."""
    nodes, weights = np.polynomial.legendre.leggauss(QUADRATURE_NODES)
    nodes, weights = (nodes + 1.0) / 2.0, weights / 2.0
    starts = q_from + np.vstack([np.zeros(q_from.size), np.cumsum(steps, axis=0)[:-1]])
    return starts[:, None, :] + nodes[None, :, None] * steps[:, None, :], nodes, weights


def base_turn(connection: Connection, q_from: np.ndarray, steps: np.ndarray) -> float:
    """Δθ0 [rad] along the polyline from ``q_from`` by ``steps`` (K × N [rad])."""
    points, _, weights = _nodes(q_from, steps)
    a = connection.rates(points.reshape(-1, q_from.size)).reshape(points.shape)
    return float(np.einsum("g,kgn,kn->", weights, a, steps))


def holonomy(connection: Connection, q_from: np.ndarray, steps: np.ndarray) -> tuple[float, np.ndarray]:
    """(Δθ0 [rad] along the polyline from ``q_from`` by ``steps`` (K × N), its gradient with respect to the steps)."""
    points, nodes, weights = _nodes(q_from, steps)
    K, G, N = points.shape
    a, J = connection.with_jacobian(points.reshape(-1, N))
    a, J = a.reshape(K, G, N), J.reshape(K, G, N, N)
    angle = float(np.einsum("g,kgn,kn->", weights, a, steps))
    pulled = np.einsum("kgni,kn->kgi", J, steps)  # Jᵀ d at each node
    by_step = np.einsum("g,kgi->ki", weights, a + nodes[None, :, None] * pulled)
    by_start = np.einsum("g,kgi->ki", weights, pulled)
    later = np.cumsum(by_start[::-1], axis=0)[::-1]  # a step moves the start of every later step
    return angle, by_step + np.vstack([later[1:], np.zeros(N)])


@dataclass(frozen=True)
class LeastTravel:
    """A local optimum of the module docstring's problem: the polyline's ``steps`` (K × N) [rad] from ``q_from``, its
    ``travel`` Σ|d|₁ [rad], the base ``turn`` it gives [rad] (by the quadrature), the end attitude's offset ``delta``
    [rad] from the target within the tolerance, ``end_q`` (the path's start state there, wound), and SLSQP's
    ``converged`` and ``message``."""

    q_from: np.ndarray
    steps: np.ndarray
    travel: float
    turn: float
    delta: float
    end_q: np.ndarray
    converged: bool
    message: str

    @property
    def corners(self) -> np.ndarray:
        """The polyline's vertices [rad] ((K + 1) × N)."""
        return self.q_from + np.vstack([np.zeros(self.q_from.size), np.cumsum(self.steps, axis=0)])


def end_state_at(problem: Problem, theta0: float, winding: np.ndarray, near: np.ndarray | None = None) -> np.ndarray:
    """The path's start joint angles [rad] at base angle ``theta0`` [rad], each joint wound ``winding`` turns; with
    ``near`` (an unwound end state), each angle is first taken within π of it, so that the end moves continuously."""
    q = path_start_state(problem, att.planar_quaternion(theta0)).q
    if near is not None:
        q = near + (q - near + np.pi) % (2.0 * np.pi) - np.pi
    return q + 2.0 * np.pi * winding


def resampled(corners: np.ndarray, steps: int) -> np.ndarray:
    """The polyline through ``corners`` ((M + 1) × N [rad]) as ``steps`` + 1 vertices equally spaced in travel."""
    lengths = np.abs(np.diff(corners, axis=0)).sum(axis=1)
    where = np.interp(
        np.linspace(0.0, lengths.sum(), steps + 1), np.r_[0.0, np.cumsum(lengths)], np.arange(len(corners))
    )
    return np.array([np.interp(where, np.arange(len(corners)), corners[:, j]) for j in range(corners.shape[1])]).T


def least_travel(
    problem: Problem,
    q_from: np.ndarray,
    seed: np.ndarray,
    theta_from: float,
    theta_target: float,
    tolerance: float,
    winding: np.ndarray | None = None,
) -> LeastTravel:
    """The least-travel polyline near ``seed`` (its vertices, (K + 1) × N [rad], from ``q_from``; only its shape is
    used) from base angle ``theta_from`` to within ``tolerance`` [rad] of ``theta_target`` [rad] (the turn taken as
    the shorter way, plus whole turns of the base if the seed makes them), ending in the path's start state there
    wound by ``winding`` turns per joint (default: the nearest to the seed's end)."""
    connection = Connection(problem)
    q_from = np.asarray(q_from, dtype=float)
    seed = np.asarray(seed, dtype=float)
    n, K = q_from.size, seed.shape[0] - 1
    end_0 = end_state_at(problem, theta_target, np.zeros(n))
    if winding is None:
        winding = np.rint((seed[-1] - end_0) / (2.0 * np.pi))
    winding = np.asarray(winding, dtype=float)
    seed_steps = np.diff(seed, axis=0)
    seed_steps[-1] += end_state_at(problem, theta_target, winding) - seed[-1]
    seed_turn = base_turn(connection, q_from, seed_steps)
    shortest = (theta_target - theta_from + np.pi) % (2.0 * np.pi) - np.pi
    wanted = shortest + 2.0 * np.pi * np.rint((seed_turn - shortest) / (2.0 * np.pi))

    def end_at(theta0: float) -> np.ndarray:
        return end_state_at(problem, theta0, winding, near=end_0)

    def unpack(z: np.ndarray) -> tuple[np.ndarray, float]:
        return (z[: K * n] - z[K * n : 2 * K * n]).reshape(K, n), float(z[-1])

    def end_constraint(z: np.ndarray) -> np.ndarray:
        steps, delta = unpack(z)
        return q_from + steps.sum(axis=0) - end_at(theta_target + delta)

    def end_jacobian(z: np.ndarray) -> np.ndarray:
        delta = unpack(z)[1]
        slope = (end_at(theta_target + delta + DIFFERENCE_STEP) - end_at(theta_target + delta - DIFFERENCE_STEP)) / (
            2.0 * DIFFERENCE_STEP
        )
        plus = np.tile(np.eye(n), K)
        return np.hstack([plus, -plus, -slope[:, None]])

    def turn_constraint(z: np.ndarray) -> float:
        steps, delta = unpack(z)
        return base_turn(connection, q_from, steps) - (wanted + delta)

    def turn_jacobian(z: np.ndarray) -> np.ndarray:
        gradient = holonomy(connection, q_from, unpack(z)[0])[1].ravel()
        return np.concatenate([gradient, -gradient, [-1.0]])

    z0 = np.concatenate([np.maximum(seed_steps, 0.0).ravel(), np.maximum(-seed_steps, 0.0).ravel(), [0.0]])
    objective = np.concatenate([np.ones(2 * K * n), [0.0]])
    result = minimize(
        lambda z: float(objective @ z),
        z0,
        jac=lambda z: objective,
        bounds=[(0.0, None)] * (2 * K * n) + [(-tolerance, tolerance)],
        constraints=[
            {"type": "eq", "fun": end_constraint, "jac": end_jacobian},
            {"type": "eq", "fun": turn_constraint, "jac": turn_jacobian},
        ],
        method="SLSQP",
        options={"maxiter": ITERATIONS, "ftol": 1e-12},
    )
    steps, delta = unpack(result.x)
    return LeastTravel(
        q_from=q_from,
        steps=steps,
        travel=float(np.abs(steps).sum()),
        turn=base_turn(connection, q_from, steps),
        delta=delta,
        end_q=end_at(theta_target + delta),
        converged=bool(result.success),
        message=str(result.message),
    )


def sequence_end_attitude(problem: Problem, corners: np.ndarray, theta_from: float) -> float:
    """The base angle [rad] after the straight rest-to-rest moves between successive ``corners`` ((K + 1) × N
    [rad]), each integrated by the manoeuvre's accurate integrator of eq (9) at zero momentum (1 s per move: the
    angle does not depend on the timing). Each move's turn is unwrapped along its solution's steps."""
    follower = problem.follower
    quaternion = att.planar_quaternion(theta_from)
    angles = [theta_from]
    for a, b in zip(corners[:-1], corners[1:], strict=True):
        move = JointTrajectory.make(a, b, np.zeros((a.size, 0)), 1.0)
        solution = integrate_attitude(follower, move, quaternion, np.zeros(3))
        angles += [att.planar_angle(att.normalised(y)) for y in solution.y.T[1:]]
        quaternion = att.normalised(solution.y[:, -1])
    return float(np.unwrap(angles)[-1])
