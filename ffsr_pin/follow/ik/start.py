"""The start state at a path point (eq 28): the one entry point of the inverse kinematics, which owns its dispatch.

With the CM fixed the end-effector must be at R0ᵀ r_E in the base frame; which search finds the joint angles:

1. a redundant arm with ``redundancy.start`` other than ``first``: one damped least-squares descent from the
   reference posture, then the climb along the self-motion manifold (:mod:`.redundant`); where the descent
   fails, the multi-start search below is its fallback (per attitude: the per-sample search; batched:
   ``redundant.FALLBACK_SEEDS`` seeds, without the retry);
2. any other arm: the multi-start search for the configured branch (``initial.branch``),

   - one attitude (:func:`start_joint_angles`): Gauss–Newton from Halton seeds and ``initial.q``
     (:func:`~.per_sample.solve_ik`), then :func:`~.per_sample.select_branch`;
   - K attitudes (:func:`start_states`): the seed table of a square arm with h_CM = 0 (:mod:`.seed_table`),
     then the exhaustive lockstep descents (:mod:`.batched`), then the same branch selection;

   both retried with ``RETRY_STARTS`` seeds where the configured branch is not found exactly once.

:meth:`ffsr_pin.problem.Problem.start_joint_angles` and the scans' :func:`ffsr_pin.analysis.classify.start_states`
are these functions.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.errors import AmbiguousBranch, BranchNotFound, OutOfReachError
from ffsr_pin.follow.engine import engine_for
from ffsr_pin.follow.engine.rates import BatchModel
from ffsr_pin.follow.ik import redundant
from ffsr_pin.follow.ik.batched import seeded_start_joint_angles
from ffsr_pin.follow.ik.per_sample import IKSolution, select_branch, solve_ik
from ffsr_pin.model import attitude as att
from ffsr_pin.paths import Line

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem

RETRY_STARTS = 128
"""Inverse-kinematics starts of the second, thorough search."""


def branches_at(
    problem: Problem,
    quaternion: np.ndarray,
    fraction: float = 0.0,
    starts: int | None = None,
    posture: np.ndarray | None = None,
) -> list[IKSolution]:
    """Every inverse-kinematics solution with the end-effector at the path point of ``fraction`` (one attitude)."""
    quaternion = att.check_quaternion(quaternion)
    point = problem.path.position(fraction)
    point3 = np.concatenate([point, np.zeros(3 - point.size)])
    if problem.robot.planar:
        point3[2] = problem.follower.mm.end_effector_position(np.zeros(problem.robot.dof))[2]
    target = att.rotation_matrix(quaternion).T @ point3
    solutions, residual = solve_ik(
        problem.follower.mm, target, starts=starts, extra_starts=None if posture is None else [posture]
    )
    if not solutions:
        where = "path.start / path.end" if isinstance(problem.path, Line) else "the path points"
        raise OutOfReachError(
            f"path point {np.round(point, 4).tolist()} is out of reach by {residual:.4g} m "
            f"(closest the end-effector gets with the CM fixed); move {where}"
        )
    return solutions


def searched_joint_angles(problem: Problem, quaternion: np.ndarray, fraction: float = 0.0) -> np.ndarray:
    """The configured branch at the path point of ``fraction``, by the multi-start search of one attitude; where
    the branch is not found exactly once, searched again with ``RETRY_STARTS`` starts."""
    where = problem.config.path.point_names()[0] if fraction == 0.0 else f"path point at fraction {fraction:g}"
    posture = None if problem.config.initial.q is None else np.array(problem.config.initial.q)
    try:
        return select_branch(
            branches_at(problem, quaternion, fraction, posture=posture), problem.branch, where, posture
        ).joint_angles
    except (BranchNotFound, AmbiguousBranch):  # reachable, but the branch was not found exactly once
        solutions = branches_at(problem, quaternion, fraction, starts=RETRY_STARTS, posture=posture)
        return select_branch(solutions, problem.branch, where, posture).joint_angles


def start_joint_angles(problem: Problem, quaternion: np.ndarray, fraction: float = 0.0) -> np.ndarray:
    """The start state of one attitude at the path point of ``fraction`` (see the module docstring); the
    search's error (out of reach, no branch, ...) where there is none."""
    if not redundant.applies(problem):
        return searched_joint_angles(problem, quaternion, fraction)
    quaternion = att.check_quaternion(quaternion)
    found, _ = redundant.redundant_start_joint_angles(
        problem,
        quaternion[None],
        lambda rows: ([searched_joint_angles(problem, quaternion, fraction)], [None]),
        fraction,
        screen=True,
    )
    if found[0] is None:  # beyond the shoulder's reach (the search raises its own errors)
        raise OutOfReachError(redundant.out_of_reach_message(problem, quaternion, fraction))
    return found[0]


def batch_start_joint_angles(
    problem: Problem,
    quaternions: np.ndarray,
    bm: BatchModel | None = None,
    seeds: int | None = None,
    with_reasons: bool = False,
):
    """The start state at path.start for each attitude (K, 4), one search, no retry: a redundant arm's by
    ``redundancy.start`` (with the seeded search as its fallback), every other arm's by the seeded search
    (:func:`~.batched.seeded_start_joint_angles`: None where it is not conclusive). ``with_reasons``: also the
    reason of each None."""
    if not redundant.applies(problem):
        return seeded_start_joint_angles(problem, quaternions, bm, seeds, with_reasons)
    quats = np.asarray(quaternions, dtype=float).reshape(-1, 4)
    fallback_seeds = seeds or redundant.FALLBACK_SEEDS
    out, reasons = redundant.redundant_start_joint_angles(
        problem,
        quats,
        lambda rows: seeded_start_joint_angles(problem, quats[rows], bm, fallback_seeds, with_reasons=True),
        screen=True,
    )
    return (out, reasons) if with_reasons else out


def start_states(
    problem: Problem, quaternions: np.ndarray, bm: BatchModel | None = None
) -> tuple[list[np.ndarray | None], list[str | None]]:
    """Joint angles at A on the configured branch for each attitude, or None with the reason it has none
    (``out_of_reach``, ``no_branch``, ``ambiguous_branch``): the batched search, then, where the configured branch
    was not found exactly once, the thorough one with ``RETRY_STARTS`` seeds (a redundant arm: one descent, a
    few seeds where it fails, no retry; see ``redundant.FALLBACK_SEEDS``). ``bm``: the batched model to use
    (default: the problem's engine's, else one of its own)."""
    if bm is None:
        engine = engine_for(problem)
        bm = engine.bm if engine is not None else None
    if redundant.applies(problem):
        return batch_start_joint_angles(problem, quaternions, bm, with_reasons=True)
    joints = batch_start_joint_angles(problem, quaternions, bm)
    reasons: list[str | None] = [None] * len(joints)
    retry = [k for k, q in enumerate(joints) if q is None]
    if retry:
        found, why = batch_start_joint_angles(problem, quaternions[retry], bm, seeds=RETRY_STARTS, with_reasons=True)
        for k, q, reason in zip(retry, found, why):
            joints[k], reasons[k] = q, reason
    return joints, reasons
