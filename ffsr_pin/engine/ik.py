"""Batched inverse kinematics at a path point (eq 28) for K base attitudes at once.

For each attitude, p(q) = R0ᵀ r_E is solved by the damped Gauss–Newton iteration of :mod:`ffsr_pin.ik` from
the same deterministic seeds (a Halton sequence over (−π, π]^N), all K × seeds iterations in lockstep; a seed
drops out once it has converged. The distinct solutions of each attitude then go through the same
:func:`~ffsr_pin.ik.select_branch` as a single start, so the branch is chosen exactly as today. An attitude
whose branch is not found exactly once is handed back (``None``) for the thorough per-sample search of
:meth:`~ffsr_pin.problem.Problem.start_joint_angles`.
"""

from __future__ import annotations

import numpy as np

from ..errors import AmbiguousBranch, BranchNotFound, ConfigError
from ..ik import IKSolution, POSITION_TOLERANCE, _start_points, _within_limits, select_branch, wrap_angles
from .rates import BatchModel, rotation_matrices

ITERATIONS = 60
"""Gauss–Newton iterations per seed (as in ik.solve_ik)."""


def seed_count(dof: int) -> int:
    return 16 if dof <= 2 else 24 if dof == 3 else 48


def _positions_and_jacobians(bm: BatchModel, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """r_E relative to the CM (M, 3) and ∂r_E/∂q (M, 3, N), base frame, base held still.

    With the base still, ∂r_E/∂q is the end-effector Jacobian minus the CM's, i.e. ⁰J12 of the momentum
    terms before the base's reaction is eliminated (the same Pinocchio pass as the rates).
    """
    terms = bm.terms(Q)
    return terms.ee, terms.full_J12


def batch_start_joint_angles(problem, quaternions: np.ndarray, bm: BatchModel | None = None, seeds: int | None = None,
                             with_reasons: bool = False):
    """The configured branch at path.start for each attitude (K, 4); None where the search is not conclusive.

    ``seeds``: Gauss–Newton starts per attitude (default: as many as ik.solve_ik uses). ``with_reasons``: also
    return, per attitude, why there is none: ``out_of_reach`` (no solution at all), ``no_branch`` (none on the
    configured branch) or ``ambiguous_branch`` (several), the reasons of :func:`ffsr_pin.scan.classify`.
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
    seeds = _start_points(n, seeds or seed_count(n))
    if posture is not None:
        seeds = np.vstack([posture, seeds])
    S = seeds.shape[0]
    Q = np.tile(seeds, (K, 1))  # attitude-major: row k*S + s
    T = np.repeat(targets, S, axis=0)
    norm = np.full(K * S, np.inf)
    active = np.arange(K * S)
    identity = np.eye(len(dims))
    found = np.full((K, S, n), np.nan)  # converged seeds, per attitude
    for _ in range(ITERATIONS + 1):
        X, J = _positions_and_jacobians(bm, Q[active])
        error = T[active] - X[:, dims]
        norm[active] = np.sqrt(np.einsum("ki,ki->k", error, error))
        converged = norm[active] < POSITION_TOLERANCE
        found[active[converged] // S, active[converged] % S] = Q[active[converged]]
        moving = ~converged
        # A seed converging onto a solution its attitude already has stops early (as in ik.solve_ik).
        close = moving & (norm[active] < 1e-3)
        if np.any(close):
            c = active[close]
            gap = np.abs(wrap_angles(Q[c][:, None, :] - found[c // S]))
            with np.errstate(invalid="ignore"):
                duplicate = np.any(np.all(gap < 1e-2, axis=2), axis=1)
            moving[np.flatnonzero(close)[duplicate]] = False
        if not np.any(moving) or _ == ITERATIONS:
            break
        active, error, J = active[moving], error[moving], J[moving][:, dims]
        damping = 1e-6 + 1e-3 * np.minimum(norm[active], 1.0)
        JJt = J @ np.swapaxes(J, 1, 2) + damping[:, None, None] * identity
        step = np.einsum("kji,kj->ki", J, np.linalg.solve(JJt, error[:, :, None])[:, :, 0])
        Q[active] = Q[active] + step
    lower, upper = robot.model.lowerPositionLimit[7:], robot.model.upperPositionLimit[7:]
    out: list[np.ndarray | None] = []
    reasons: list[str | None] = []
    for k in range(K):
        solutions: list[IKSolution] = []
        for s in range(S):
            i = k * S + s
            if norm[i] >= 1e-9:
                continue
            q = _within_limits(wrap_angles(Q[i]), lower, upper)
            if q is None:
                continue
            if not any(np.max(np.abs(wrap_angles(q - o.joint_angles))) < 1e-6 for o in solutions):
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
