"""Batched inverse kinematics at a path point (eq 28) for K base attitudes at once.

For each attitude, p(q) = R0ᵀ r_E is solved by the damped Gauss–Newton iteration of :mod:`.per_sample` from
the same deterministic seeds (a Halton sequence over (−π, π]^N), all K × seeds backtracking descents in lockstep.
A seed drops out once it has converged, stalled at a local minimum of the residual or met a solution already
found; all of an attitude's seeds drop out once it has as many distinct regular roots as its arm can have
(:func:`~ffsr_pin.follow.ik.per_sample.isolated_solution_bound`: 2 for a planar 2R chain, 4 for a spatial 3R one). The distinct
solutions of each attitude then go through the same :func:`~ffsr_pin.follow.ik.per_sample.select_branch` as a single start, so
the branch is chosen exactly as today. An attitude whose branch is not found exactly once is handed back
(``None``) for the thorough per-sample search of :meth:`~ffsr_pin.problem.Problem.start_joint_angles`.
"""

from __future__ import annotations

import numpy as np

from ffsr_pin.errors import AmbiguousBranch, BranchNotFound, ConfigError
from ffsr_pin.follow.ik.per_sample import (
    DISTINCT_ANGLE, DUPLICATE_ANGLE, DUPLICATE_RESIDUAL, ITERATIONS, POSITION_TOLERANCE, STALLED_STEP, IKSolution,
    gauss_newton_steps, is_new, isolated_solution_bound, regular_roots, select_branch, within_limits,
    wrap_angles,
)
from ffsr_pin.follow.engine.rates import BatchModel, rotation_matrices
from ffsr_pin.follow.ik import redundant
from ffsr_pin.model.reach import halton_joint_angles


def _add_distinct_roots(attitudes: np.ndarray, roots: np.ndarray, known: np.ndarray, count: np.ndarray) -> None:
    """Record each root (M, N) [rad] of attitude ``attitudes`` (M,), sorted, in ``known`` (K, B, N) unless that
    attitude has it already (ik.DISTINCT_ANGLE, wrapped) or has B; ``count`` (K,) counts them. Roots of the same
    attitude are taken one per round, so two found at once are compared with each other too."""
    occurrence = np.arange(attitudes.size) - np.searchsorted(attitudes, attitudes, side="left")
    slots = np.arange(known.shape[1])
    for rank in range(int(occurrence.max()) + 1 if attitudes.size else 0):
        pick = occurrence == rank
        k, q = attitudes[pick], roots[pick]
        gap = np.abs(wrap_angles(q[:, None, :] - known[k]))
        seen = np.any(np.all(gap < DISTINCT_ANGLE, axis=2) & (slots[None] < count[k][:, None]), axis=1)
        new = ~seen & (count[k] < known.shape[1])
        known[k[new], count[k[new]]] = q[new]
        count[k[new]] += 1


def seed_count(dof: int) -> int:
    return 16 if dof <= 2 else 24 if dof == 3 else 48


def batch_start_joint_angles(problem, quaternions: np.ndarray, bm: BatchModel | None = None, seeds: int | None = None,
                             with_reasons: bool = False):
    """The start state at path.start for each attitude (K, 4): a redundant arm's by ``redundancy.start``
    (:mod:`.redundant`, with the seeded search below as its fallback), every other arm's by the seeded search."""
    if not redundant.applies(problem):
        return seeded_start_joint_angles(problem, quaternions, bm, seeds, with_reasons)
    quats = np.asarray(quaternions, dtype=float).reshape(-1, 4)
    fallback_seeds = seeds or redundant.FALLBACK_SEEDS
    out, reasons = redundant.redundant_start_joint_angles(
        problem, quats, lambda rows: seeded_start_joint_angles(problem, quats[rows], bm, fallback_seeds, with_reasons=True),
        screen=True)
    return (out, reasons) if with_reasons else out


def seeded_start_joint_angles(problem, quaternions: np.ndarray, bm: BatchModel | None = None, seeds: int | None = None,
                              with_reasons: bool = False):
    """The configured branch at path.start for each attitude (K, 4); None where the search is not conclusive.

    ``seeds``: Gauss–Newton starts per attitude (default: as many as ik.solve_ik uses). ``with_reasons``: also
    return, per attitude, why there is none: ``out_of_reach`` (no solution at all), ``no_branch`` (none on the
    configured branch) or ``ambiguous_branch`` (several), the reasons of :func:`ffsr_pin.analysis.classify.classify`.
    """
    robot = problem.robot
    bm = bm if bm is not None else BatchModel(problem.follower.mm)
    quats = np.asarray(quaternions, dtype=float).reshape(-1, 4)
    K, n = quats.shape[0], robot.dof
    dims = [0, 1] if robot.planar else [0, 1, 2]
    point = np.asarray(problem.path.position(0.0), dtype=float)
    point3 = np.concatenate([point, np.zeros(3 - point.size)])
    if robot.planar:
        point3[2] = problem.follower.mm.end_effector_position(np.zeros(n))[2]
    targets = np.einsum("kji,j->ki", rotation_matrices(quats), point3)[:, dims]  # R0ᵀ r_E
    posture = None if problem.config.initial.q is None else np.array(problem.config.initial.q, dtype=float)
    seeds = halton_joint_angles(n, seeds or seed_count(n))
    if posture is not None:
        seeds = np.vstack([posture, seeds])
    S = seeds.shape[0]
    Q = np.tile(seeds, (K, 1))  # attitude-major: row k*S + s
    T = np.repeat(targets, S, axis=0)
    X, J = bm.positions_and_jacobians(Q)
    error = T - X[:, dims]
    norm = np.sqrt(np.einsum("ki,ki->k", error, error))
    J = J[:, dims]
    step = gauss_newton_steps(J, error, norm)
    found = np.zeros((K, S, n))  # converged seeds, per attitude (where ``has_found``)
    has_found = np.zeros((K, S), dtype=bool)
    bound = isolated_solution_bound(robot)
    roots, root_count = np.zeros((K, bound or 0, n)), np.zeros(K, dtype=int)
    unbounded = np.zeros(K, dtype=bool)  # attitudes with a singular root: every start runs (see ik.regular_roots)
    active = np.arange(K * S)
    for iteration in range(ITERATIONS + 1):
        converged = norm[active] < POSITION_TOLERANCE
        found[active[converged] // S, active[converged] % S] = Q[active[converged]]
        has_found[active[converged] // S, active[converged] % S] = True
        moving = ~converged & (np.sqrt(np.einsum("ki,ki->k", step[active], step[active])) >= STALLED_STEP)
        if bound is not None and np.any(converged):
            c = active[converged]
            regular = regular_roots(J[c])
            unbounded[c[~regular] // S] = True
            _add_distinct_roots(c[regular] // S, Q[c[regular]], roots, root_count)
            moving &= (root_count[active // S] < bound) | unbounded[active // S]  # else: it has all its solutions
        # A seed converging onto a solution its attitude already has stops early (as in ik.solve_ik).
        close = moving & (norm[active] < DUPLICATE_RESIDUAL)
        if np.any(close):
            c = active[close]
            gap = np.abs(wrap_angles(Q[c][:, None, :] - found[c // S]))
            duplicate = np.any(np.all(gap < DUPLICATE_ANGLE, axis=2) & has_found[c // S], axis=1)
            moving[np.flatnonzero(close)[duplicate]] = False
        active = active[moving]
        if active.size == 0 or iteration == ITERATIONS:
            break
        trial = Q[active] + step[active]  # backtracking: a step is taken only if it lowers the residual
        X, J_trial = bm.positions_and_jacobians(trial)
        trial_error = T[active] - X[:, dims]
        trial_norm = np.sqrt(np.einsum("ki,ki->k", trial_error, trial_error))
        better = trial_norm < norm[active]
        a = active[better]
        Q[a], error[a], norm[a], J[a] = trial[better], trial_error[better], trial_norm[better], J_trial[better][:, dims]
        step[a] = gauss_newton_steps(J[a], error[a], norm[a])
        step[active[~better]] *= 0.5
    lower, upper = robot.model.lowerPositionLimit[7:], robot.model.upperPositionLimit[7:]
    inside, fits = within_limits(Q, lower, upper)
    solved = (norm < 1e-9) & fits
    out: list[np.ndarray | None] = []
    reasons: list[str | None] = []
    for k in range(K):
        solutions: list[IKSolution] = []
        for i in k * S + np.flatnonzero(solved[k * S:(k + 1) * S]):
            q = inside[i]
            if is_new(q, [o.joint_angles for o in solutions]):
                solutions.append(IKSolution(joint_angles=q, residual=float(norm[i])))
        solutions.sort(key=lambda sol: tuple(np.round(sol.joint_angles, 9)))
        try:
            out.append(select_branch(solutions, problem.branch, "path.start", posture).joint_angles)
            reasons.append(None)
        except BranchNotFound:
            out.append(None)
            reasons.append("no_branch" if solutions else "out_of_reach")
        except (AmbiguousBranch, ConfigError):
            out.append(None)
            reasons.append("ambiguous_branch")
    return (out, reasons) if with_reasons else out
