"""The null-space climb of a redundant arm along the path: q̇ = S⁺ṙ + (I − S⁺S)·k∇w.

This is the gradient projection of Nakamura (Y. Nakamura, *Advanced Robotics: Redundancy and Optimization*,
1991, after Liégeois 1977) applied to the generalized Jacobian S of eq (7), as Nenchev, Umetani & Yoshida do to
keep a free-flying arm away from dynamic singularities (the paper's reference [4]: "Analysis of a redundant
free-flying spacecraft/manipulator system", IEEE T-RA 8(1), 1992). w is the configured singularity measure
(for a redundant arm, the manipulability √det(S Sᵀ)); the climb uses ∇ log |w|, which has units of 1/rad
whatever the measure's scale.

**It does not move the end-effector.** S (I − S⁺S) = 0, so the term adds nothing to S q̇ = R0ᵀṙ_E − J11 D⁻¹ R0ᵀh
(eq 8): the end-effector follows the same path, and ω0 = D⁻¹(R0ᵀh − Dq q̇) keeps the angular momentum at h_CM,
since the base's rate is computed from the whole q̇. The projector is the exact one, I − Sᵀ(S Sᵀ)⁻¹S, also
when the task rates are damped least squares.

**The gain k** is not a constant. With u = (I − S⁺S)∇ log|w| [1/rad] and the task's minimum-norm joint rate
q̇_T = S⁺ṙ (per unit of the independent variable, σ or t),

    q̇_N = β |q̇_T| · u / √(|u|² + γ²),      so  |q̇_N| < β |q̇_T|,

with β = ``redundancy.gain`` [-] and γ = ``SATURATION`` [1/rad]. Far from the best posture (|u| ≫ γ) the arm
moves along the self-motion manifold at β times the task's rate; near it (|u| ≪ γ) the term is the plain
gradient k∇w with k = β|q̇_T|/γ, so it settles instead of chattering. Because the bound is relative to the
task's rate, the climb stops where the path is at rest (rest-to-rest time law: q̇ = 0 at A and B, finite q̈),
cannot outrun the task near a DS (both grow together, and the follower integrates r·q̇, r = det(S Sᵀ), so both
stay finite), and never steps the integration harder than the path itself does.

**The gradient** is a forward difference along the N joint axes with a fixed step ``GRADIENT_STEP``: N
further configurations per evaluation, stacked into the same Pinocchio pass as the rates' own configuration
(the batched engine evaluates all K(1 + N) in one loop). A fixed basis and a fixed step make it a smooth
function of q, which the adaptive integrators need; its O(ε) bias only tilts the climb direction slightly.
An analytic gradient would need ∂S/∂q, for which Pinocchio has no single pass (S mixes the centroidal map's
and the Jacobian's derivatives).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

GRADIENT_STEP = 1e-4
"""ε [rad]: the forward-difference step of ∇ log|w| (round-off of log|w|, ~1e-14, stays below 1e-10 in the gradient)."""
SATURATION = 1.0
"""γ [1/rad]: the size of the projected log-gradient below which the climb is linear in it (w changes by a factor
e over one radian of self-motion)."""
LOG_FLOOR = 1e-300
"""|w| is floored here before the logarithm (a measure that is exactly 0 is at a DS, where the follower stops)."""


def gradient_configurations(joint_angles: np.ndarray) -> np.ndarray:
    """The configurations (M (1 + N), N) whose measures give ∇ log|w| at each row of ``joint_angles`` (M, N) [rad]:
    the rows themselves, then the rows moved by ε along joint 1, then along joint 2, ..."""
    Q = np.asarray(joint_angles, dtype=float).reshape(-1, joint_angles.shape[-1])
    M, N = Q.shape
    moved = np.repeat(Q[None], N, axis=0) + GRADIENT_STEP * np.eye(N)[:, None, :]
    return np.concatenate([Q, moved.reshape(M * N, N)])


def log_gradient(measures: np.ndarray, rows: int) -> np.ndarray:
    """∇ log|w| (M, N) [1/rad] from the measures at :func:`gradient_configurations` (M (1 + N),)."""
    log_w = np.log(np.maximum(np.abs(np.asarray(measures, dtype=float)), LOG_FLOOR))
    base, moved = log_w[:rows], log_w[rows:].reshape(-1, rows)  # (N, M)
    return ((moved - base[None]) / GRADIENT_STEP).T


def null_space_projection(S: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """(I − S⁺S) v for each S (M, m, N) and v (M, N), with the exact S⁺ = Sᵀ(S Sᵀ)⁻¹ (S of full row rank)."""
    Sv = np.einsum("kij,kj->ki", S, vectors)
    SSt = S @ np.swapaxes(S, 1, 2)
    return vectors - np.einsum("kji,kj->ki", S, np.linalg.solve(SSt, Sv[:, :, None])[:, :, 0])


@dataclass(frozen=True)
class NullSpaceClimb:
    """The climb term of the module docstring, with its gain β [-] (``redundancy.gain``)."""

    gain: float = 0.5

    def scaled_rates(self, S: np.ndarray, r: np.ndarray, r_qdot: np.ndarray, gradient: np.ndarray) -> np.ndarray:
        """r·q̇_N (M, N) for the stacks S (M, m, N), r (M,), r·q̇_T (M, N) and ∇ log|w| (M, N) [1/rad]."""
        u = null_space_projection(S, gradient)
        size = np.sqrt(np.einsum("ki,ki->k", u, u) + SATURATION**2)
        task = np.sqrt(np.einsum("ki,ki->k", r_qdot, r_qdot))  # |r q̇_T| = |r| |q̇_T|
        return (self.gain * np.sign(r) * task / size)[:, None] * u


def configured_climb(redundancy) -> NullSpaceClimb | None:
    """The climb of a ``redundancy:`` section (:class:`~ffsr_pin.config.redundancy.RedundancyConfig`), or None for
    ``null_space: none``; a follower applies it only to a redundant arm (dof > task rows)."""
    return NullSpaceClimb(gain=float(redundancy.gain)) if redundancy.null_space == "climb" else None
