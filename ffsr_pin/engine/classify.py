"""Classify a chunk of initial attitudes with the batched engine: batched IK at A, then one batched follow.

:func:`classify_chunk` is the unit of work of scans and campaigns: a process builds its problem (one model
and its data) once and is then handed chunks of a few hundred attitudes. Each returned
:class:`~ffsr_pin.scan.ScanSample` means what the per-sample :func:`ffsr_pin.scan.classify` means.
"""

from __future__ import annotations

import numpy as np

from ffsr_pin import attitude as att
from ffsr_pin.config import Config
from ffsr_pin.problem import RETRY_STARTS
from ffsr_pin.engine.ik import batch_start_joint_angles
from ffsr_pin.engine.integrator import BatchFollower, supports

_CACHE: dict = {}



def engine_for(problem) -> BatchFollower | None:
    """The problem's batched follower (built once per problem), or None when the engine does not apply."""
    engine = getattr(problem, "_batch_follower", None)
    if engine is None and supports(problem.follower):
        engine = BatchFollower(problem.follower)
        problem._batch_follower = engine
    return engine


def _problem(problem_or_config):
    if not isinstance(problem_or_config, Config):
        return problem_or_config
    cached = _CACHE.get("problem")
    if cached is None or _CACHE.get("config") != problem_or_config:
        from ffsr_pin.scan import scan_problem

        cached = scan_problem(problem_or_config)
        _CACHE.update(config=problem_or_config, problem=cached)
    return cached


def start_states(problem, quaternions: np.ndarray) -> tuple[list[np.ndarray | None], list[str | None]]:
    """Joint angles at A on the configured branch for each attitude, or None with the reason it has none.

    As :meth:`~ffsr_pin.problem.Problem.start_joint_angles`: the quick search, then, where the configured
    branch was not found exactly once, the thorough one with ``RETRY_STARTS`` seeds (both batched).
    """
    engine = engine_for(problem)
    bm = engine.bm if engine is not None else None
    joints = batch_start_joint_angles(problem, quaternions, bm)
    reasons: list[str | None] = [None] * len(joints)
    retry = [k for k, q in enumerate(joints) if q is None]
    if retry:
        found, why = batch_start_joint_angles(problem, quaternions[retry], bm, seeds=RETRY_STARTS, with_reasons=True)
        for k, q, reason in zip(retry, found, why):
            joints[k], reasons[k] = q, reason
    return joints, reasons


def classify_chunk(problem_or_config, quaternions: np.ndarray, stop_at_margin: bool = True) -> list:
    """Classify each initial attitude of ``quaternions`` (K, 4): IK at A on the configured branch, then follow.

    ``problem_or_config``: a :class:`~ffsr_pin.problem.Problem`, or a configuration (its scan problem is built
    once per process and reused). Where the engine does not apply (damping, a pose task) the per-sample
    follower classifies.
    """
    from ffsr_pin.scan import ScanSample, classify

    problem = _problem(problem_or_config)
    quaternions = np.asarray(quaternions, dtype=float).reshape(-1, 4)
    engine = engine_for(problem)
    if engine is None:
        return [classify(problem, q, stop_at_margin) for q in quaternions]
    planar = problem.robot.planar
    theta = [float(np.degrees(att.planar_angle(q))) if planar else None for q in quaternions]
    joints, reasons = start_states(problem, quaternions)
    ok = [k for k, q in enumerate(joints) if q is not None]
    samples: list = [None] * len(quaternions)
    for k, reason in enumerate(reasons):
        if reason is not None:
            samples[k] = ScanSample(quaternions[k], False, False, np.nan, np.nan, reason, None, theta[k])
    if ok:
        result = engine.follow(np.array([joints[k] for k in ok]), quaternions[ok], stop_at_margin=stop_at_margin)
        for i, k in enumerate(ok):
            singular_start = result.stop_reason[i] == "singular_start"
            samples[k] = ScanSample(
                quaternion=quaternions[k],
                admissible=bool(result.admissible[i]),
                reached=bool(result.reached[i]),
                min_abs_measure=float(result.min_abs_measure[i]),
                stop_fraction=float(result.stop_fraction[i]),
                stop_reason=result.stop_reason[i],
                joint_angles=None if singular_start else joints[k],
                theta0_deg=theta[k],
            )
    return samples
