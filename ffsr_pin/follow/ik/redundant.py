"""The start posture of a redundant arm at a path point (eq 28), chosen on its self-motion manifold.

A redundant arm (N joints for a d-row position task, N > d) reaches p(q) = R0ᵀ r_E (base frame, CM fixed) on an
(N − d)-dimensional manifold of postures, so the multi-start search of :mod:`.per_sample` / :mod:`.batched`
never finds "all" solutions: it runs all its seeds to the end and returns whichever it met first. Here,
for K attitudes at once (``redundancy.start``, :mod:`ffsr_pin.config.redundancy`):

1. **One damped least-squares solve** from the reference posture (``initial.q``, else ``REFERENCE_POSTURE``): the
   backtracking damped Gauss–Newton descent of :func:`~.per_sample.gauss_newton_steps` (Δq = Jᵀ(J Jᵀ + λI)⁻¹e, the
   damped least squares of Nakamura & Hanafusa 1986 and Wampler 1986),
   one start per attitude instead of dozens. An attitude where it does not converge inside the joint limits is
   handed to the multi-start search (``fallback``), and the climb starts from what that finds.
2. **The climb** (``max_measure``): the projected-gradient ascent of an objective f along the manifold, in the
   manner of Nakamura's gradient projection. Each step moves along u = (I − J⁺J)∇f, J = ∂p/∂q, by a length h
   [rad], and re-projects onto p(q) = target by the same descent (a few Gauss–Newton steps: the step leaves
   the manifold by O(h²)). A step is kept when the re-projected posture is on target, inside the joint limits
   and raises f; otherwise h is halved. It ends when h < ``MIN_STEP``, |u| < ``GRADIENT_TOLERANCE`` or after
   ``CLIMB_ITERATIONS`` steps. f = log|w|, w the configured singularity measure (the manipulability √det(S Sᵀ)
   of the generalized Jacobian for a redundant arm); ∇f by the forward differences of
   :mod:`ffsr_pin.follow.nullspace`, all K (1 + N) configurations in one Pinocchio pass.
3. ``nearest``: the same ascent with f = −½|q − initial.q|² (∇f = initial.q − q, no Pinocchio pass): the point
   of the manifold nearest ``initial.q`` [rad] that the descent from it leads to.

Branch conditions (``initial.branch``) still apply: a climbed posture that breaks them is replaced by the
multi-start search's. For a pose task the posture is climbed on the position task's measure (the batched
model is a position model), and the orientation task is anchored at it as usual.

Cost (measured on configs/ur5_spacecraft.yaml, 512 attitudes): 430 configurations through Pinocchio per
reachable attitude (the descent, then per climb step a few re-projection evaluations and 1 + N for the
gradient), 148 per attitude over the scan, against up to 48 seeds × 60 evaluations = 2,880 for the multi-start
search (and 128 more seeds where it finds nothing). A target beyond the shoulder's reach costs none.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ffsr_pin.follow.engine.rates import BatchModel, rotation_matrices
from ffsr_pin.follow.ik.per_sample import (
    ITERATIONS,
    POSITION_TOLERANCE,
    STALLED_STEP,
    gauss_newton_steps,
    within_limits,
)
from ffsr_pin.follow.nullspace import gradient_configurations, log_gradient, null_space_projection
from ffsr_pin.model.momentum import MomentumModel
from ffsr_pin.model.reach import arm_reach

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem

FIRST_ARM_JOINT = 2
"""Pinocchio's index of the first arm joint (0 is the universe, 1 the free-flyer root)."""

REFERENCE_POSTURE = 0.6
"""[rad] Every joint angle of the fixed reference posture (when there is no ``initial.q``): a bent arm, away from
the stretched (q = 0) and folded singular postures of common arms."""
CLIMB_ITERATIONS = 30
"""Climb steps (accepted or rejected) at most."""
FIRST_STEP, MAX_STEP, MIN_STEP = 0.2, 0.5, 2e-3
"""[rad] The climb's first step along the manifold, its largest, and the step below which it stops."""
GROWTH = 1.5
"""An accepted step lengthens the next one by this factor (up to MAX_STEP); a rejected one halves it."""
PROJECTION_ITERATIONS = 8
"""Descent evaluations to re-project a climb step onto p(q) = target (quadratic convergence: 2e-2 m → 1e-12 m in four)."""
GRADIENT_TOLERANCE = 1e-3
"""|u| [1/rad, or rad for ``nearest``] below which the posture is a maximum along the manifold."""
FALLBACK_SEEDS = 16
"""Halton seeds of the batched multi-start search where the one descent failed (an attitude whose target is out
of reach fails them all: the scan's retry with more seeds is not run for a redundant arm, see
:func:`ffsr_pin.follow.ik.start.start_states`)."""
SOLVED = 1e-9
"""[m] Residual below which a descent has reached the target (as the multi-start search's)."""

SCREEN_MARGIN = 0.02
"""A target farther than (1 + this) ρ_s + ``SCREEN_SLACK`` from the shoulder is out of reach (see :func:`shoulder_reach`)."""
SCREEN_SLACK = 1e-3  # [m]

Fallback = Callable[[np.ndarray], tuple[list, list]]
"""The multi-start search for the attitudes of some indices: (joint angles or None, reason or None) for each."""


def is_redundant(problem: Problem) -> bool:
    """Whether the problem's arm has more joints than its task has rows (a self-motion manifold at every point)."""
    return problem.robot.dof > problem.follower.mm.task_rows


def applies(problem: Problem) -> bool:
    """Whether the start posture is chosen here (a redundant arm, ``redundancy.start`` other than ``first``)."""
    return is_redundant(problem) and problem.config.redundancy.start != "first"


def position_model(problem: Problem) -> BatchModel:
    """The batched position model of the problem's robot (built once per problem)."""
    bm = problem.caches.redundant_ik_model
    if bm is None:
        mm = problem.follower.mm
        bm = BatchModel(mm if not mm.orientation_task else MomentumModel(problem.robot))
        problem.caches.redundant_ik_model = bm
    return bm


def shoulder_reach(problem: Problem) -> tuple[np.ndarray, float]:
    """The shoulder s (the first arm joint's origin relative to the CM at q = 0, base frame) [m] and the largest
    distance ρ_s [m] of the end-effector from it over the joint limits (:func:`~ffsr_pin.model.reach.arm_reach`
    about s), computed once per problem. A target beyond ρ_s from s is out of reach at that attitude: the search
    skips it instead of running its seeds to the end (most of a spacecraft's attitudes put the path point
    behind the base, out of the arm's reach)."""
    cached = problem.caches.shoulder_reach
    if cached is None:
        robot, mm = problem.robot, problem.follower.mm
        data = robot.model.createData()
        q = robot.pinocchio_configuration(np.zeros(robot.dof), np.array([0.0, 0.0, 0.0, 1.0]))
        pin.forwardKinematics(robot.model, data, q)
        centre = data.oMi[FIRST_ARM_JOINT].translation - pin.centerOfMass(robot.model, data, q, False)
        cached = (np.array(centre), arm_reach(mm, centre).outer)
        problem.caches.shoulder_reach = cached
    return cached


def shoulder_gap(problem: Problem, targets: np.ndarray) -> np.ndarray:
    """How far [m] each base-frame target (K, d) lies beyond the shoulder's reach ρ_s (negative inside)."""
    centre, radius = shoulder_reach(problem)
    return np.linalg.norm(targets - centre[: targets.shape[1]], axis=1) - radius


def out_of_shoulder_reach(problem: Problem, targets: np.ndarray) -> np.ndarray:
    """Whether each base-frame target (K, d) [m] lies beyond the shoulder's reach (with ``SCREEN_MARGIN``)."""
    return shoulder_gap(problem, targets) > SCREEN_MARGIN * shoulder_reach(problem)[1] + SCREEN_SLACK


def out_of_reach_message(problem: Problem, quaternion: np.ndarray, fraction: float = 0.0) -> str:
    """Why the path point of ``fraction`` cannot be reached at this attitude (a screened target)."""
    point = np.asarray(problem.path.position(fraction), dtype=float)
    gap = float(shoulder_gap(problem, base_targets(problem, np.asarray(quaternion, dtype=float)[None], fraction))[0])
    return (
        f"path point {np.round(point, 4).tolist()} is out of reach at this attitude: {gap:.4g} m beyond the arm's "
        "reach from its shoulder (with the CM fixed); choose another attitude"
    )


def base_targets(problem: Problem, quaternions: np.ndarray, fraction: float = 0.0) -> np.ndarray:
    """R0ᵀ r_E (K, d) [m]: the path point of ``fraction`` in the base frame of each attitude, task rows only."""
    point = np.asarray(problem.path.position(fraction), dtype=float)
    point3 = np.zeros(3)
    point3[: point.size] = point
    if problem.robot.planar:
        point3[2] = problem.follower.mm.end_effector_position(np.zeros(problem.robot.dof))[2]
    targets = np.einsum("kji,j->ki", rotation_matrices(quaternions), point3)
    return targets[:, :2] if problem.robot.planar else targets


def reference_posture(problem: Problem) -> np.ndarray:
    """``initial.q`` [rad], else ``REFERENCE_POSTURE`` in every joint, clipped into the joint limits."""
    if problem.config.initial.q is not None:
        return np.array(problem.config.initial.q, dtype=float)
    model = problem.robot.model
    return np.clip(
        np.full(problem.robot.dof, REFERENCE_POSTURE), model.lowerPositionLimit[7:], model.upperPositionLimit[7:]
    )


def descend(
    bm: BatchModel, Q: np.ndarray, targets: np.ndarray, iterations: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The backtracking damped least-squares descent of p(q) = target from each row of Q (K, N) [rad]: the end
    postures, their residuals [m] (K,) and position Jacobians ∂p/∂q (K, d, N). ``iterations`` counts evaluations."""
    d = targets.shape[1]
    Q = np.array(Q, dtype=float)
    X, J = bm.positions_and_jacobians(Q)
    J = J[:, :d]
    error = targets - X[:, :d]
    norm = np.sqrt(np.einsum("ki,ki->k", error, error))
    step = gauss_newton_steps(J, error, norm)
    for _ in range(iterations):
        active = np.flatnonzero(
            (norm >= POSITION_TOLERANCE) & (np.sqrt(np.einsum("ki,ki->k", step, step)) >= STALLED_STEP)
        )
        if not active.size:
            break
        trial = Q[active] + step[active]
        X, J_trial = bm.positions_and_jacobians(trial)
        trial_error = targets[active] - X[:, :d]
        trial_norm = np.sqrt(np.einsum("ki,ki->k", trial_error, trial_error))
        better = trial_norm < norm[active]
        a = active[better]
        Q[a], error[a], norm[a], J[a] = trial[better], trial_error[better], trial_norm[better], J_trial[better][:, :d]
        step[a] = gauss_newton_steps(J[a], error[a], norm[a])
        step[active[~better]] *= 0.5
    return Q, norm, J


class Objective:
    """f and ∇f (per row of a stack of postures) for the climb: log|w| (``max_measure``) or −½|q − q_ref|²."""

    def __init__(self, problem: Problem, bm: BatchModel, start: str, reference: np.ndarray) -> None:
        self.problem, self.bm, self.start, self.reference = problem, bm, start, reference

    def __call__(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self.start == "nearest":
            gap = Q - self.reference
            return -0.5 * np.einsum("ki,ki->k", gap, gap), -gap
        terms = self.bm.terms(gradient_configurations(Q))
        measures = self.bm.measure(self.problem.follower.measure_name, terms)
        return np.log(np.maximum(np.abs(measures[: Q.shape[0]]), 1e-300)), log_gradient(measures, Q.shape[0])


def climb(objective: Objective, bm: BatchModel, Q: np.ndarray, targets: np.ndarray, J: np.ndarray) -> np.ndarray:
    """The projected-gradient ascent of the module docstring from postures Q (K, N) on the manifold, with their
    position Jacobians J (K, d, N); the postures where it ends."""
    Q = np.array(Q, dtype=float)
    value, gradient = objective(Q)
    h = np.full(Q.shape[0], FIRST_STEP)
    for _ in range(CLIMB_ITERATIONS):
        u = null_space_projection(J, gradient)
        size = np.sqrt(np.einsum("ki,ki->k", u, u))
        h[size < GRADIENT_TOLERANCE] = 0.0
        active = np.flatnonzero(h >= MIN_STEP)
        if not active.size:
            break
        trial = Q[active] + (h[active] / size[active])[:, None] * u[active]
        trial, residual, J_trial = descend(bm, trial, targets[active], PROJECTION_ITERATIONS)
        trial_value, trial_gradient = objective(trial)
        fits = within_limits(trial, bm.lower, bm.upper)[1]
        better = (residual < SOLVED) & fits & (trial_value > value[active])
        a = active[better]
        Q[a], value[a], gradient[a], J[a] = trial[better], trial_value[better], trial_gradient[better], J_trial[better]
        h[a] = np.minimum(GROWTH * h[a], MAX_STEP)
        h[active[~better]] *= 0.5
    return Q


def redundant_start_joint_angles(
    problem: Problem, quaternions: np.ndarray, fallback: Fallback, fraction: float = 0.0, screen: bool = False
) -> tuple[list, list]:
    """The start posture at the path point of ``fraction`` for each attitude (K, 4), by ``redundancy.start``
    (``max_measure`` or ``nearest``), and the reason where there is none (the ``fallback``'s: ``out_of_reach``,
    ``no_branch``, ...). ``screen``: an attitude whose target lies beyond the shoulder's reach
    (:func:`out_of_shoulder_reach`) is ``out_of_reach`` without a search (else the fallback says why)."""
    bm = position_model(problem)
    quats = np.asarray(quaternions, dtype=float).reshape(-1, 4)
    K = quats.shape[0]
    targets = base_targets(problem, quats, fraction)
    reference = reference_posture(problem)
    reasons: list = [None] * K
    far = out_of_shoulder_reach(problem, targets) if screen else np.zeros(K, dtype=bool)
    for k in np.flatnonzero(far):
        reasons[k] = "out_of_reach"
    Q, residual, J = np.tile(reference, (K, 1)), np.full(K, np.inf), np.zeros((K, targets.shape[1], problem.robot.dof))
    near = np.flatnonzero(~far)
    if near.size:
        Q[near], residual[near], J[near] = descend(bm, Q[near], targets[near], ITERATIONS)
    solved = (residual < SOLVED) & within_limits(Q, bm.lower, bm.upper)[1]
    missed = np.flatnonzero(~solved & ~far)
    if missed.size:  # the multi-start search where the one descent did not converge inside the limits
        found, why = fallback(missed)
        for k, q, reason in zip(missed, found, why):
            reasons[k] = reason
            if q is not None:
                Q[k], solved[k] = q, True
        if np.any(solved[missed]):
            Q[solved], _, J[solved] = descend(bm, Q[solved], targets[solved], 0)
    out: list = [None] * K
    rows = np.flatnonzero(solved)
    if rows.size:
        climbed = climb(
            Objective(problem, bm, problem.config.redundancy.start, reference), bm, Q[rows], targets[rows], J[rows]
        )
        inside = within_limits(climbed, bm.lower, bm.upper)[0]
        for i, k in enumerate(rows):
            out[k] = inside[i]
    broken = [k for k in rows if not all(c.holds(out[k]) for c in problem.branch)]
    if broken:  # the climb left the configured branch: the multi-start search's posture, unclimbed
        found, why = fallback(np.array(broken))
        for k, q, reason in zip(broken, found, why):
            out[k], reasons[k] = q, reason
    return out, reasons
