"""Eq (9) along P rest-to-rest joint trajectories at once: the reorientation search's fast integrator.

The joints of a candidate follow :class:`~ffsr_pin.manoeuvre.trajectory.JointTrajectory`,

    q(t) = f(τ) + Σ_k c_k b_k(τ),     q̇(t) = (f′(τ) + Σ_k c_k b_k′(τ)) / T,

with f the part fixed by the start and end states (:meth:`~ffsr_pin.manoeuvre.trajectory.EndState.fixed_part`),

known in closed form for every coefficient vector c, so the configurations at which eq (1) is needed do not depend
on the attitude. On a common grid of M steps of τ the classical fourth-order Runge–Kutta scheme (stages at t_k,
t_k + h/2 twice and t_k + h) needs the 2M + 1 configurations τ = j / 2M only: all P × (2M + 1) of them go through
one pass of Pinocchio's centroidal map (⁰D and ⁰D⁻¹ ⁰Dq at each, :meth:`BatchedAttitude.momentum_terms`), and the quaternion stages are stacked numpy over the P candidates:

    ⁰ω0 = ⁰D⁻¹ (R0ᵀ h_CM − ⁰D_q q̇)                      (eq 1 solved for the base rate, base frame [rad/s])
    ε̇ = ½ (ε× + n I) ⁰ω0,   ṅ = −½ εᵀ ⁰ω0               (eq 9)

The quaternion is renormalised after each step (zero momentum: once at the end, see :meth:`BatchedAttitude._linear_runge_kutta`). A finite-difference Jacobian of the search (its N·K columns and
the centre) is one such batch, as are several starts. The fixed step makes each candidate a smooth, noise-free
function of c (an adaptive integrator's step selection is not), so forward differences with small steps are
exact to rounding; the search's answers are then checked, polished and reported with the accurate adaptive
integrator (:func:`~ffsr_pin.manoeuvre.reorient.integrate_attitude`), and a test compares the two.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.polynomial.polynomial import polyval

from ffsr_pin.follow.engine.rates import BatchModel, quaternion_rates, rotation_matrices
from ffsr_pin.manoeuvre.trajectory import EndState, bump_basis
from ffsr_pin.model.batched_linalg import inverse_batch
from ffsr_pin.model.momentum import MomentumModel
from ffsr_pin.model.robot import ARM_V, FreeFloatingRobot

STEPS = 100
"""Runge–Kutta steps over [0, T] (2·STEPS + 1 configurations per candidate)."""


@dataclass
class AttitudeBatch:
    """P candidates on the grid ``times`` [s] (M + 1): ``quaternions`` (P, M + 1, 4) [e1, e2, e3, n], unit, and
    ``joint_angles`` (P, M + 1, N) [rad] at the step times."""

    times: np.ndarray
    quaternions: np.ndarray
    joint_angles: np.ndarray

    @property
    def end(self) -> np.ndarray:
        """The attitudes (P, 4) at t = T."""
        return self.quaternions[:, -1]


class BatchedAttitude:
    """Integrates eq (9) for stacks of coefficient vectors of one family (``q_from``, ``end``, K per joint, T).

    ``end``: an :class:`~ffsr_pin.manoeuvre.trajectory.EndState`, or end joint angles [rad] reached at rest.

    ``quaternion``: the start attitude; ``h_cm`` [N m s] inertial. The basis values on the grid are computed once.
    """

    def __init__(
        self,
        robot: FreeFloatingRobot,
        q_from: np.ndarray,
        end: EndState | np.ndarray,
        count: int,
        duration: float,
        quaternion: np.ndarray,
        h_cm: np.ndarray,
        steps: int = STEPS,
        batch_model: BatchModel | None = None,
    ) -> None:
        # a position-task momentum model of the same robot: ⁰D and ⁰Dq do not depend on the task
        self.bm = batch_model if batch_model is not None else BatchModel(MomentumModel(robot))
        self.q_from = np.asarray(q_from, dtype=float)
        self.end = end if isinstance(end, EndState) else EndState.at_rest(end)
        self.count, self.duration, self.steps = int(count), float(duration), int(steps)
        self.quaternion = np.asarray(quaternion, dtype=float) / np.linalg.norm(quaternion)
        self.h_cm = np.asarray(h_cm, dtype=float)
        tau = np.linspace(0.0, 1.0, 2 * self.steps + 1)
        basis = bump_basis(self.count)
        self._b = np.array([b(tau) for b in basis]).reshape(self.count, tau.size)  # (K, G)
        self._db = np.array([b.deriv()(tau) for b in basis]).reshape(self.count, tau.size)
        fixed = self.end.fixed_part(self.q_from, self.duration)  # (N, 6) power series in τ
        self._q0 = polyval(tau, fixed.T).T  # (G, N)
        self._dq0 = polyval(tau, (fixed[:, 1:] * np.arange(1, fixed.shape[1])[None, :]).T).T
        self.times = tau[::2] * self.duration

    def joints(self, coefficients: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q (P, G, N) [rad], q̇ (P, G, N) [rad/s]) on the half-step grid for coefficients (P, N·K)."""
        C = np.asarray(coefficients, dtype=float).reshape(-1, self.q_from.size, self.count)
        q = self._q0[None] + np.einsum("pnk,kg->pgn", C, self._b)
        qdot = (self._dq0[None] + np.einsum("pnk,kg->pgn", C, self._db)) / self.duration
        return q, qdot

    def solve(self, coefficients: np.ndarray) -> AttitudeBatch:
        """Eq (9) by RK4 for each row of ``coefficients`` (P, N·K), from the start attitude."""
        q, qdot = self.joints(coefficients)
        P, G, N = q.shape
        D_inverse, D_inverse_Dq = self.momentum_terms(q.reshape(P * G, N))
        mm = self.bm.mm
        # −D⁻¹ Dq q̇ at every grid point: the part of ⁰ω0 that does not depend on the attitude
        arm_omega = np.zeros((P, G, 3))
        arm_omega[..., mm.w_cols] = -np.einsum("gij,gj->gi", D_inverse_Dq, qdot.reshape(P * G, N)).reshape(P, G, -1)
        D_inverse = D_inverse.reshape(P, G, *D_inverse.shape[1:])
        if np.any(self.h_cm):
            quaternions = self._runge_kutta(arm_omega, D_inverse)
        else:
            quaternions = self._linear_runge_kutta(arm_omega)
        return AttitudeBatch(self.times, quaternions, q[:, ::2])

    def momentum_terms(self, joint_angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(⁰D⁻¹ (K, k, k), ⁰D⁻¹ ⁰D_q (K, k, N)) at each row of ``joint_angles`` (K, N): the angular rows of
        Pinocchio's centroidal map at the identity base attitude, by the engine's pass
        (:meth:`~ffsr_pin.follow.engine.rates.BatchModel.centroidal_maps`: the compiled loop where it is built, bit
        for bit the Python loop's numbers). The momentum terms of eq 1 alone: the engine's
        :meth:`~ffsr_pin.follow.engine.rates.BatchModel.terms` also computes the end-effector's, which eq 9 does
        not need. Planar: the z row and column."""
        mm = self.bm.mm
        angular = self.bm.centroidal_maps(joint_angles)[:, 3:][:, mm.h_rows]
        D_inverse = inverse_batch(angular[:, :, 3:6][:, :, mm.w_cols])
        return D_inverse, D_inverse @ angular[:, :, ARM_V]

    def _linear_runge_kutta(self, omega: np.ndarray) -> np.ndarray:
        """RK4 of the linear eq (9), ẏ = B(t) y with B = ½ Ω(⁰ω0(t)) (zero momentum: ω0 does not depend on y): each
        step is the matrix M = I + h/6 (K1 + 2 K2 + 2 K3 + K4), K1 = B(t), K2 = B(t + h/2)(I + h/2 K1),
        K3 = B(t + h/2)(I + h/2 K2), K4 = B(t + h)(I + h K3), formed for all steps and candidates at once; the
        scaling by the renormalisation commutes with the linear steps, so it is applied once per stored attitude."""
        h = self.duration / self.steps
        B = _omega_matrices(omega)  # (P, G, 4, 4)
        B1, B2, B3 = B[:, 0:-1:2], B[:, 1::2], B[:, 2::2]
        eye = np.eye(4)
        K1 = B1
        K2 = B2 @ (eye + 0.5 * h * K1)
        K3 = B2 @ (eye + 0.5 * h * K2)
        K4 = B3 @ (eye + h * K3)
        M = eye + (h / 6.0) * (K1 + 2.0 * K2 + 2.0 * K3 + K4)  # (P, steps, 4, 4)
        P = omega.shape[0]
        out = np.empty((P, self.steps + 1, 4))
        y = np.tile(self.quaternion, (P, 1))
        out[:, 0] = y
        for k in range(self.steps):
            y = np.einsum("pij,pj->pi", M[:, k], y)  # |y| drifts from 1 by RK4's error only
            out[:, k + 1] = y
        return out / np.sqrt(np.einsum("psi,psi->ps", out, out))[..., None]

    def _runge_kutta(self, arm_omega: np.ndarray, D_inverse: np.ndarray) -> np.ndarray:
        """RK4 of eq (9) with h_CM ≠ 0: ⁰ω0 = −D⁻¹ Dq q̇ + D⁻¹ R0ᵀ h_CM depends on the stage's attitude."""
        mm = self.bm.mm

        def rate(quaternions: np.ndarray, j: int) -> np.ndarray:
            b_h = (np.swapaxes(rotation_matrices(quaternions), 1, 2) @ self.h_cm)[:, mm.h_rows]
            omega = arm_omega[:, j].copy()
            omega[:, mm.w_cols] += np.einsum("pij,pj->pi", D_inverse[:, j], b_h)
            return quaternion_rates(quaternions, omega)

        h = self.duration / self.steps
        P = arm_omega.shape[0]
        out = np.empty((P, self.steps + 1, 4))
        y = np.tile(self.quaternion, (P, 1))
        out[:, 0] = y
        for k in range(self.steps):
            j = 2 * k
            k1 = rate(y, j)
            k2 = rate(y + 0.5 * h * k1, j + 1)
            k3 = rate(y + 0.5 * h * k2, j + 1)
            k4 = rate(y + h * k3, j + 2)
            y = y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            y /= np.linalg.norm(y, axis=1)[:, None]
            out[:, k + 1] = y
        return out


def _omega_matrices(omega: np.ndarray) -> np.ndarray:
    """B (..., 4, 4) with B y = eq (9)'s rate of y = [e1, e2, e3, n] for base rates ⁰ω0 (..., 3) [rad/s]."""
    w1, w2, w3 = omega[..., 0], omega[..., 1], omega[..., 2]
    B = np.zeros(omega.shape[:-1] + (4, 4))
    B[..., 0, 1], B[..., 0, 2], B[..., 0, 3] = w3, -w2, w1
    B[..., 1, 0], B[..., 1, 2], B[..., 1, 3] = -w3, w1, w2
    B[..., 2, 0], B[..., 2, 1], B[..., 2, 3] = w2, -w1, w3
    B[..., 3, 0], B[..., 3, 1], B[..., 3, 2] = -w1, -w2, -w3
    return 0.5 * B
