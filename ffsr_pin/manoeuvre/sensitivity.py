"""The exact Jacobian of the search's fixed-step integration: the variational equation of eq (9) along it.

Method: internal numerical differentiation (H. G. Bock, "Numerical treatment of inverse problems in chemical
reaction kinetics", in K. H. Ebert et al. (eds), Modelling of Chemical Reaction Systems, Springer 1981): the
derivative of the discrete scheme itself, stage by stage, so that it is the exact derivative of what
:class:`~ffsr_pin.manoeuvre.batched_attitude.BatchedAttitude` computes (to rounding), not of the ODE. It replaces the
N·K + 1 integrations of a forward-difference Jacobian by one integration of the candidate and of its 4 × N·K
sensitivities Y′ = ∂y/∂c.

The RK4 stages of eq (9) are f_s = G(Y_s) ω_s with G(y) = ½ [[n I + ε×], [−εᵀ]] (so B(ω) y = G(y) ω), and

    ω_s = ⁰D⁻¹ (R(Y_s)ᵀ h_CM − ⁰D_q q̇)                               (eq 1, at the stage's configuration)
    f′_s = B(ω_s) Y′_s + G(Y_s) ω′_s
    ω′_s = −⁰D⁻¹ ∂L/∂q · ∂q/∂c − ⁰D⁻¹ ⁰D_q · ∂q̇/∂c + ⁰D⁻¹ ∂(Rᵀh_CM)/∂Y · Y′_s
    ∂q_j/∂c_jk = b_k(τ),   ∂q̇_j/∂c_jk = b_k′(τ) / T                       (the joint family is linear in c)
    ∂(Rᵀh)/∂Y · Y′ = [Rᵀh]× δθ,   δθ = 4 G(Ŷ)ᵀ Y′ / |Y|                  (R(Ŷ + G(Ŷ)δθ) = R exp(δθ×))

with L = ⁰D ⁰ω0 + ⁰D_q q̇ the angular momentum about the CM (base frame) and ∂L/∂q its derivative at fixed
velocities: Pinocchio's derivative of the centroidal momentum, ``computeCentroidalDynamicsDerivatives`` (dh/dq at
v = (0, ω, q̇), base at the identity attitude; the momentum about the CM does not depend on the base's linear
velocity, so zero linear momentum need not be imposed). L is linear in the velocities: with zero momentum ω_s does
not depend on the attitude, and one call at each grid point's (ω, q̇) gives it; otherwise the calls at (0, 0, q̇)
and at each unit base rate give ∂L/∂q at any stage's ω. What the search needs of the sensitivities is the body
rotation vector's, ∂θ/∂c = 4 G(ŷ)ᵀ Y′ / |y| at each step time; :func:`margin_gradients` gives the pointing
margins' derivative in it, :func:`gap_gradients` the joint-limit gaps', and :func:`gradients_of` all of them. A test compares all of it with finite differences of the fixed-step integration.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ffsr_pin.follow.engine.rates import rotation_matrices
from ffsr_pin.manoeuvre.batched_attitude import BatchedAttitude, _omega_matrices
from ffsr_pin.model.momentum_derivatives import MomentumDerivatives
from ffsr_pin.model.robot import ARM_Q, beyond_joint_limits


def rate_maps(y: np.ndarray) -> np.ndarray:
    """G(y) (..., 4, 3) for y = [e1, e2, e3, n] (..., 4): eq (9)'s rate of y is G(y) ⁰ω0."""
    y = 0.5 * np.asarray(y, dtype=float)
    e1, e2, e3, n = y[..., 0], y[..., 1], y[..., 2], y[..., 3]
    out = np.empty(y.shape[:-1] + (4, 3))
    out[..., 0, 0], out[..., 0, 1], out[..., 0, 2] = n, -e3, e2
    out[..., 1, 0], out[..., 1, 1], out[..., 1, 2] = e3, n, -e1
    out[..., 2, 0], out[..., 2, 1], out[..., 2, 2] = -e2, e1, n
    out[..., 3, 0], out[..., 3, 1], out[..., 3, 2] = -e1, -e2, -e3
    return out


def cross_matrix(u: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])


@dataclass
class Sensitivities:
    """One candidate on the grid of step times (M + 1): ``quaternions`` (M + 1, 4), unit; ``rotations``
    ∂θ/∂c (M + 1, 3, P), θ the body rotation vector [rad per rad of coefficient]; ``joint_angles`` (M + 1, N) and
    ``basis`` b_k(τ) (K, M + 1) at the step times, with which ∂q_j/∂c_jk = b_k."""

    quaternions: np.ndarray
    rotations: np.ndarray
    joint_angles: np.ndarray
    basis: np.ndarray


def affine_prefix(M: np.ndarray, F: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray | None]:
    """(M_k ⋯ M_1 M_0, S_{k+1}) for k = 0 … n − 1 of the recurrence S_{k+1} = M_k S_k + F_k from S_0 = 0, for M
    (n, 4, 4) and F (n, 4, P) (None: the products alone), by the doubling scan of W. D. Hillis and G. L. Steele,
    "Data parallel algorithms", Commun. ACM 29(12), 1986: the affine maps S ↦ M_k S + F_k compose as
    (M₂, F₂)∘(M₁, F₁) = (M₂ M₁, M₂ F₁ + F₂), and after the rounds of shift 1, 2, 4, … row k holds the composition
    of maps 0 … k. ⌈log₂ n⌉ rounds of batched products instead of n small ones from Python (the attitudes' products
    and then their sensitivities: 0.43 against 0.87 ms for the two recurrences at n = 100, P = 15); the same sums,
    associated otherwise (a test compares it with the loop)."""
    A, B = M.copy(), None if F is None else F.copy()
    shift = 1
    while shift < M.shape[0]:
        if B is not None:
            B[shift:] = A[shift:] @ B[:-shift] + B[shift:]
        A[shift:] = A[shift:] @ A[:-shift]
        shift *= 2
    return A, B


class VariationalAttitude:
    """Eq (9) and its variational equation along one candidate of a :class:`BatchedAttitude`'s family."""

    def __init__(self, batch: BatchedAttitude) -> None:
        self.batch = batch
        self.model = batch.bm.model
        self.data = self.model.createData()
        self._derivatives = MomentumDerivatives(self.model, self.data)
        self._configuration = batch.bm.robot.pinocchio_configuration(
            np.zeros(batch.q_from.size), np.array([0.0, 0.0, 0.0, 1.0])
        )

    def _momentum_derivatives(self, q: np.ndarray, omega: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """∂L/∂q (G, 3, N) at each configuration q (G, N) and velocities (ω (G, 3) [rad/s] base frame, q̇ (G, N)),
        from Pinocchio's centroidal derivatives (:class:`~ffsr_pin.model.momentum_derivatives.MomentumDerivatives`)."""
        G = q.shape[0]
        configurations = np.tile(self._configuration, (G, 1))
        configurations[:, 7:] = q
        velocities = np.concatenate([np.zeros((G, 3)), omega, qdot], axis=1)
        return self._derivatives(configurations, velocities)[:, 3:, 6:]

    def solve(self, coefficients: np.ndarray) -> Sensitivities:
        """The candidate ``coefficients`` (N·K) integrated with its sensitivities."""
        batch = self.batch
        w_cols = batch.bm.mm.w_cols
        c = np.asarray(coefficients, dtype=float).reshape(1, -1)
        q, qdot = (x[0] for x in batch.joints(c))  # (G, N) on the half-step grid
        self._D_inverse, self._D_inverse_Dq = batch.momentum_terms(q)
        arm_omega = np.zeros((q.shape[0], 3))
        arm_omega[:, w_cols] = -np.einsum("gij,gj->gi", self._D_inverse_Dq, qdot)
        if np.any(batch.h_cm):
            Y, S = self._spinning(q, qdot, arm_omega)
        else:
            Y, S = self._linear(q, qdot, arm_omega)
        norms = np.linalg.norm(Y, axis=1)
        unit = Y / norms[:, None]
        rotations = 4.0 * np.einsum("kij,kip->kjp", rate_maps(unit), S) / norms[:, None, None]
        return Sensitivities(unit, rotations, q[::2], batch._b[:, ::2])

    def _coefficient_parts(self, dL_dq: np.ndarray, grid: slice | int = slice(None)) -> np.ndarray:
        """∂ω/∂c at fixed attitude ((G,) 3, N·K) at the grid points ``grid``, given ∂L/∂q there ((G,) 3, N)."""
        batch = self.batch
        mm = batch.bm.mm
        b, db = batch._b.T[grid], batch._db.T[grid] / batch.duration  # ((G,) K): ∂q_j/∂c_jk, ∂q̇_j/∂c_jk
        d_q = -self._D_inverse[grid] @ dL_dq[..., mm.h_rows, :]  # ((G,) k, N)
        d_qdot = -self._D_inverse_Dq[grid]
        N, K = d_q.shape[-1], b.shape[-1]
        out = np.zeros(d_q.shape[:-2] + (3, N, K))
        out[..., mm.w_cols, :, :] = d_q[..., None] * b[..., None, None, :] + d_qdot[..., None] * db[..., None, None, :]
        return out.reshape(out.shape[:-2] + (N * K,))

    def _linear(self, q: np.ndarray, qdot: np.ndarray, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Zero momentum: the linear RK4 of :meth:`BatchedAttitude._linear_runge_kutta`, y_{k+1} = M_k y_k, and its
        derivative S_{k+1} = M_k S_k + F_k, F_k = ∂y_{k+1}/∂c at fixed y_k from the stages (stacked over steps)."""
        batch = self.batch
        h = batch.duration / batch.steps
        W = self._coefficient_parts(self._momentum_derivatives(q, omega, qdot))  # (G, 3, P)
        B = _omega_matrices(omega)  # (G, 4, 4)
        B1, B2, B3 = B[0:-1:2], B[1::2], B[2::2]
        W1, W2, W3 = W[0:-1:2], W[1::2], W[2::2]
        eye = np.eye(4)
        K1 = B1
        K2 = B2 @ (eye + 0.5 * h * K1)
        K3 = B2 @ (eye + 0.5 * h * K2)
        K4 = B3 @ (eye + h * K3)
        M = eye + (h / 6.0) * (K1 + 2.0 * K2 + 2.0 * K3 + K4)
        Y = np.empty((batch.steps + 1, 4))
        Y[0] = batch.quaternion
        Y[1:] = affine_prefix(M)[0] @ batch.quaternion
        y = Y[:-1]
        k1 = np.einsum("kij,kj->ki", B1, y)
        y2 = y + 0.5 * h * k1
        k2 = np.einsum("kij,kj->ki", B2, y2)
        y3 = y + 0.5 * h * k2
        y4 = y + h * np.einsum("kij,kj->ki", B2, y3)
        d1 = rate_maps(y) @ W1
        d2 = rate_maps(y2) @ W2 + 0.5 * h * (B2 @ d1)
        d3 = rate_maps(y3) @ W2 + 0.5 * h * (B2 @ d2)
        d4 = rate_maps(y4) @ W3 + h * (B3 @ d3)
        F = (h / 6.0) * (d1 + 2.0 * d2 + 2.0 * d3 + d4)
        S = np.zeros((batch.steps + 1, 4, W.shape[2]))
        S[1:] = affine_prefix(M, F)[1]
        return Y, S

    def _spinning(self, q: np.ndarray, qdot: np.ndarray, arm_omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """h_CM ≠ 0: the RK4 of :meth:`BatchedAttitude._runge_kutta` (renormalised after each step), stage by stage
        with its derivative. ∂L/∂q is linear in ω: its q̇ part and one part per base rate, then each stage's."""
        batch = self.batch
        mm = batch.bm.mm
        h_rows, w_cols, h_cm = mm.h_rows, mm.w_cols, batch.h_cm
        G, N = q.shape
        zero = np.zeros((G, 3))
        arm_part = self._momentum_derivatives(q, zero, qdot)
        rate_parts = [
            self._momentum_derivatives(q, np.broadcast_to(u, (G, 3)), np.zeros_like(qdot)) for u in np.eye(3)[w_cols]
        ]
        D_inverse = self._D_inverse
        # ∂ω/∂c at fixed attitude is affine in the stage's ω: its q̇ part (with the q̇ columns) and one per base rate,
        # each stacked over the grid once
        fixed = self._coefficient_parts(arm_part)  # (G, 3, P)
        per_rate = [self._coefficient_parts(part) - self._coefficient_parts(np.zeros_like(part)) for part in rate_parts]
        rate_index = np.arange(3)[w_cols]

        def stage(y: np.ndarray, S: np.ndarray, g: int) -> tuple[np.ndarray, np.ndarray]:
            norm = float(np.sqrt(y @ y))
            u = rotation_matrices(y[None])[0].T @ h_cm
            omega = arm_omega[g].copy()
            omega[w_cols] += D_inverse[g] @ u[h_rows]
            d_omega = fixed[g].copy()
            for i, part in zip(rate_index, per_rate):
                d_omega += omega[i] * part[g]
            Gy = rate_maps(y)
            turn = cross_matrix(u) @ ((4.0 / norm**2) * (Gy.T @ S))  # ∂(Rᵀh)/∂Y · Y′ (G(y/|y|) = G(y)/|y|)
            d_omega[w_cols] += D_inverse[g] @ turn[h_rows]
            return Gy @ omega, _omega_matrices(omega) @ S + Gy @ d_omega

        h = batch.duration / batch.steps
        y, S = batch.quaternion.copy(), np.zeros((4, N * batch.count))
        ys, Ss = [y], [S]
        for k in range(batch.steps):
            g = 2 * k
            k1, s1 = stage(y, S, g)
            k2, s2 = stage(y + 0.5 * h * k1, S + 0.5 * h * s1, g + 1)
            k3, s3 = stage(y + 0.5 * h * k2, S + 0.5 * h * s2, g + 1)
            k4, s4 = stage(y + h * k3, S + h * s3, g + 2)
            y = y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            S = S + (h / 6.0) * (s1 + 2.0 * s2 + 2.0 * s3 + s4)
            norm = float(np.linalg.norm(y))  # the scheme renormalises after each step
            y = y / norm
            S = (S - np.outer(y, y @ S)) / norm
            ys.append(y)
            Ss.append(S)
        return np.array(ys), np.array(Ss)


def end_error_gradient(rotation_target: np.ndarray, found: Sensitivities, planar: bool) -> np.ndarray:
    """∂e/∂c (m × P) of the end's attitude error e = log3(R_targetᵀ R_end) (its z entry when planar, which is
    also the derivative of the unwrapped planar angle); ``rotation_target``: R_target (3 × 3)."""
    end = rotation_matrices(found.quaternions[-1:])[0]
    gradient = pin.Jlog3(rotation_target.T @ end) @ found.rotations[-1]
    return gradient[2:3] if planar else gradient


def margin_gradients(cones, found: Sensitivities) -> np.ndarray:
    """∂m/∂c (M + 1, C, P) [deg per rad] of each cone's margin at each step time.

    A cone's margin is affine in the angle φ = angle(R a, d) (:mod:`ffsr_pin.model.pointing`), and under
    R → R exp(δθ×), dφ = −δθ · (a × Rᵀd) / sin φ (0 on the cone's axis, where φ is not differentiable)."""
    R = rotation_matrices(found.quaternions)
    out = np.zeros((R.shape[0], len(cones), found.rotations.shape[2]))
    for i, cone in enumerate(cones):
        a, d = cone.body_axis, cone.direction
        local = np.einsum("kji,j->ki", R, d)  # Rᵀ d
        axis = np.einsum("kij,j->ki", R, a)
        sine = np.linalg.norm(np.cross(axis, d), axis=1)
        cosine = axis @ d
        angle = np.degrees(np.arctan2(sine, cosine))
        slope = np.asarray(cone.margin_from_angle(angle + 1.0)) - np.asarray(cone.margin_from_angle(angle))
        gradient = -np.cross(a, local) / np.where(sine > 1e-12, sine, np.inf)[:, None]  # ∂φ/∂δθ [rad/rad]
        out[:, i] = np.einsum("k,ki,kip->kp", slope * np.degrees(1.0), gradient, found.rotations)
    return out


def gap_gradients(model: pin.Model, found: Sensitivities) -> np.ndarray:
    """∂gap_j/∂c (N × P) of each joint's largest gap beyond its limits over the step times
    (:func:`~ffsr_pin.model.robot.beyond_joint_limits`): ±b_k(τ) at the step time of the largest, + at the upper
    limit and − at the lower."""
    q = found.joint_angles
    n, count = q.shape[1], found.basis.shape[0]
    worst = np.argmax(beyond_joint_limits(model, q), axis=0)
    at = q[worst, np.arange(n)]
    upper = at - model.upperPositionLimit[ARM_Q] >= model.lowerPositionLimit[ARM_Q] - at
    out = np.zeros((n, n, count))
    for j in range(n):
        out[j, j] = (1.0 if upper[j] else -1.0) * found.basis[:, worst[j]]
    return out.reshape(n, n * count)


@dataclass
class Gradients:
    """The exact gradients of one candidate in its P coefficients: ``error`` (m × P) of the end's attitude error
    [rad/rad], ``gap`` (N × P) of each joint's largest gap beyond its limits [rad/rad], ``margins`` (M + 1, C, P) of
    each cone's margin at each step time [deg/rad]."""

    error: np.ndarray
    gap: np.ndarray
    margins: np.ndarray


def gradients_of(found: Sensitivities, follower, rotation_target: np.ndarray) -> Gradients:
    """:class:`Gradients` of the integrated candidate ``found`` for the ``follower``'s robot and cones, towards
    the attitude R_target (3 × 3)."""
    robot = follower.robot
    return Gradients(
        end_error_gradient(rotation_target, found, robot.planar),
        gap_gradients(robot.model, found),
        margin_gradients(follower.pointing, found),
    )
