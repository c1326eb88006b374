"""Batched inverse kinematics at a path point (eq 28) for K base attitudes at once.

For each attitude, p(q) = R0ᵀ r_E is solved by the damped Gauss–Newton iteration of :mod:`.per_sample` from
the same deterministic seeds (a Halton sequence over (−π, π]^N), all K × seeds backtracking descents in lockstep
(:mod:`.descent`). A seed drops out once it has converged, stalled at a local minimum of the residual or met a
solution already found; all of an attitude's seeds drop out once it has as many distinct regular roots as its arm
can have (:func:`~ffsr_pin.follow.ik.per_sample.isolated_solution_bound`: 2 for a planar 2R chain, 4 for a
spatial 3R one). A square arm with h_CM = 0 is first seeded from the table of its solutions over the target
sphere (:mod:`.seed_table`), and only the attitudes it leaves inconclusive get this exhaustive search. The distinct
solutions of each attitude then go through the same :func:`~ffsr_pin.follow.ik.per_sample.select_branch` as a single start, so
the branch is chosen exactly as today. An attitude whose branch is not found exactly once is handed back
(``None``) for the thorough search with more seeds; which search runs for which arm is decided by the
inverse kinematics' one entry point, :mod:`.start`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.errors import AmbiguousBranch, BranchNotFound, ConfigError
from ffsr_pin.follow.engine.rates import BatchModel, rotation_matrices
from ffsr_pin.follow.ik.descent import Descent, descend
from ffsr_pin.follow.ik.per_sample import (
    DISTINCT_ANGLE,
    IKSolution,
    isolated_solution_bound,
    select_branch,
    within_limits,
    wrap_angles,
)
from ffsr_pin.follow.ik.seed_table import SeedTable, build_seed_table
from ffsr_pin.model.reach import halton_joint_angles

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem


def seed_count(dof: int) -> int:
    return 16 if dof <= 2 else 24 if dof == 3 else 48


def start_targets(problem: Problem, quaternions: np.ndarray) -> tuple[np.ndarray, list[int]]:
    """The base-frame targets R0ᵀ r_E (K, d) [m] of path.start for attitudes (K, 4), and the coordinates ``dims``
    of p(q) they match (x, y for a planar system)."""
    robot = problem.robot
    dims = [0, 1] if robot.planar else [0, 1, 2]
    point = np.asarray(problem.path.position(0.0), dtype=float)
    point3 = np.concatenate([point, np.zeros(3 - point.size)])
    if robot.planar:
        point3[2] = problem.follower.mm.end_effector_position(np.zeros(robot.dof))[2]
    return np.einsum("kji,j->ki", rotation_matrices(quaternions), point3)[:, dims], dims


def seed_table_for(problem: Problem, bm: BatchModel, bound: int | None) -> SeedTable | None:
    """The problem's table of IK seeds over its target sphere (built once), or None where it does not apply: an
    arm without a bound on its isolated solutions (not square, or a tree) or h_CM ≠ 0."""
    if bound is None or np.any(problem.follower.h_cm != 0.0):
        return None
    table = problem.caches.ik_seed_table
    if table is None:
        targets, dims = start_targets(problem, np.array([[0.0, 0.0, 0.0, 1.0]]))
        table = build_seed_table(bm, float(np.linalg.norm(targets[0])), dims, bound, seed_count(problem.robot.dof))
        problem.caches.ik_seed_table = table
    return table


def _branches(
    problem: Problem, descent: Descent, posture: np.ndarray | None
) -> list[tuple[np.ndarray | None, str | None]]:
    """Each target's configured branch (joint angles [rad], or None) and the reason it has none, from the seeds of a
    descent. The distinct solutions within the joint limits (ik.is_new's test, in the seeds' order) and the
    branch conditions are evaluated for all targets at once; a target with exactly one solution on the branch takes
    it (as select_branch would), any other goes through select_branch itself (its error, or its choice among several)."""
    robot = problem.robot
    lower, upper = robot.model.lowerPositionLimit[7:], robot.model.upperPositionLimit[7:]
    inside, fits = within_limits(descent.joint_angles, lower, upper)
    S, n = descent.seeds, robot.dof
    K = descent.residual.size // S
    Q, residual = inside.reshape(K, S, n), descent.residual.reshape(K, S)
    solved = (residual < 1e-9) & fits.reshape(K, S)
    kept = solved.copy()  # a solution none of the earlier kept seeds has (ik.DISTINCT_ANGLE, wrapped)
    for i in range(1, S):
        same = np.all(np.abs(wrap_angles(Q[:, i : i + 1] - Q[:, :i])) < DISTINCT_ANGLE, axis=2)
        kept[:, i] &= ~np.any(same & kept[:, :i], axis=1)
    on_branch = kept.copy()
    for condition in problem.branch:
        on_branch &= condition.holds_at(inside).reshape(K, S)
    single = on_branch.sum(axis=1) == 1
    out: list[tuple[np.ndarray | None, str | None]] = []
    for k in range(K):
        if single[k]:
            out.append((Q[k, np.argmax(on_branch[k])].copy(), None))
            continue
        solutions = [IKSolution(joint_angles=Q[k, i], residual=float(residual[k, i])) for i in np.flatnonzero(kept[k])]
        solutions.sort(key=lambda sol: tuple(np.round(sol.joint_angles, 9)))
        try:
            out.append((select_branch(solutions, problem.branch, "path.start", posture).joint_angles.copy(), None))
        except BranchNotFound:
            out.append((None, "no_branch" if solutions else "out_of_reach"))
        except (AmbiguousBranch, ConfigError):
            out.append((None, "ambiguous_branch"))
    return out


def seeded_start_joint_angles(
    problem: Problem,
    quaternions: np.ndarray,
    bm: BatchModel | None = None,
    seeds: int | None = None,
    with_reasons: bool = False,
):
    """The configured branch at path.start for each attitude (K, 4); None where the search is not conclusive.

    ``seeds``: Gauss–Newton starts per attitude of the exhaustive search (default: as many as ik.solve_ik uses,
    after the seed table where it applies; given, the exhaustive search alone). ``with_reasons``: also
    return, per attitude, why there is none: ``out_of_reach`` (no solution at all), ``no_branch`` (none on the
    configured branch) or ``ambiguous_branch`` (several), the reasons of :func:`ffsr_pin.analysis.classify.classify`.
    """
    robot = problem.robot
    bm = bm if bm is not None else BatchModel(problem.follower.mm)
    quats = np.asarray(quaternions, dtype=float).reshape(-1, 4)
    K, n = quats.shape[0], robot.dof
    targets, dims = start_targets(problem, quats)
    posture = None if problem.config.initial.q is None else np.array(problem.config.initial.q, dtype=float)
    bound = isolated_solution_bound(robot)
    table = seed_table_for(problem, bm, bound) if seeds is None else None
    found: list[tuple[np.ndarray | None, str | None]] = [(None, None)] * K
    exhaustive = np.arange(K)
    if table is not None:
        conclusive, usable, descent = table.search(bm, targets, dims)
        if descent is not None:
            for k, branch in zip(np.flatnonzero(usable), _branches(problem, descent, posture)):
                found[k] = branch
        exhaustive = np.flatnonzero(~conclusive)
    if exhaustive.size:
        starts = halton_joint_angles(n, seeds or seed_count(n))
        if posture is not None:
            starts = np.vstack([posture, starts])
        descent = descend(
            bm, targets[exhaustive], np.broadcast_to(starts, (exhaustive.size,) + starts.shape), dims, bound
        )
        for k, branch in zip(exhaustive, _branches(problem, descent, posture)):
            found[k] = branch
    out = [q for q, _ in found]
    return (out, [reason for _, reason in found]) if with_reasons else out
