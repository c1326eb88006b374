"""``ffsr reorient``'s defaults, then the planner (:mod:`~ffsr_pin.manoeuvre.planner`).

The start attitude: the given θ0 or quaternion, else the configuration's ``initial``; the start joint angles: the
given ones, else the configured IK branch at the path start. The target: the given attitude, else the plan's
recommended start (which the caller computed, and which must be admissible), whose robustness radius sets the
default tolerance (a tenth of it, at most
:data:`DEFAULT_TOLERANCE_CAP_DEG`).

The package's modules, in the order the method reads: :mod:`~ffsr_pin.manoeuvre.trajectory` (the joint family),
:mod:`~ffsr_pin.manoeuvre.attitude` (eqs 1, 9 along it), :mod:`~ffsr_pin.manoeuvre.batched_attitude` (the search's
integrator), :mod:`~ffsr_pin.manoeuvre.sensitivity` (its exact Jacobian), :mod:`~ffsr_pin.manoeuvre.search` (least
squares for the coefficients), :mod:`~ffsr_pin.manoeuvre.economy` (the least effort among the manoeuvres that reach
the target), :mod:`~ffsr_pin.manoeuvre.polish` (at the accurate tolerances),
:mod:`~ffsr_pin.manoeuvre.motion` (the sampled state and its torques), :mod:`~ffsr_pin.manoeuvre.refusals`,
:mod:`~ffsr_pin.manoeuvre.result`, :mod:`~ffsr_pin.manoeuvre.planner` (all of it together).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.dynamics.state import DEFAULT_SAMPLES
from ffsr_pin.errors import InputValueError, ManoeuvreNotFound
from ffsr_pin.manoeuvre.economy import DEFAULT_OBJECTIVE
from ffsr_pin.manoeuvre.planner import plan_reorientation
from ffsr_pin.manoeuvre.refusals import check_joint_angles
from ffsr_pin.manoeuvre.result import ReorientResult
from ffsr_pin.model import attitude as att

if TYPE_CHECKING:
    from ffsr_pin.planners.base import Recommended
    from ffsr_pin.problem import Problem

__all__ = [
    "DEFAULT_TOLERANCE_CAP_DEG",
    "ManoeuvreNotFound",
    "ReorientResult",
    "default_tolerance_deg",
    "plan_reorientation",
    "recommended_target",
    "reorient_problem",
    "same_target",
]

DEFAULT_TOLERANCE_CAP_DEG = 1.0
"""The default attitude tolerance [deg]: a tenth of the target's robustness radius, at most this."""


def recommended_target(recommended: Recommended | None, problem: Problem) -> tuple[np.ndarray, float | None]:
    """(the plan's recommended start attitude, its robustness radius [deg] or None), from the plan's
    ``recommended`` (:attr:`ffsr_pin.planners.base.Plan.recommended`, which the caller computed).

    Refused (:class:`ManoeuvreNotFound`, option ``target``) when there is none, or when it is not admissible: a
    spatial plan recommends its most robust start even when that start keeps min |measure| inside the margin, and
    then no admissible start exists to turn the base to."""
    follower = problem.follower
    if recommended is None:
        cones = follower.pointing
        under = f" under the pointing limits ({'; '.join(c.describe() for c in cones)})" if cones else ""
        raise ManoeuvreNotFound(
            f"the plan recommends no start (no admissible initial attitude was found{under}); give the target attitude",
            option="target",
        )
    margin = abs(float(follower.margin))
    if recommended.min_abs_measure is not None and recommended.min_abs_measure < margin:
        raise ManoeuvreNotFound(
            f"no admissible start exists for this path and margin, so there is nothing to turn the base to: the most "
            f"robust start found keeps min |{follower.measure_name}| = {recommended.min_abs_measure:.4g}, inside the "
            f"margin |S0| = {margin:g}; lower singularity.margin or change the path (see ffsr plan, ffsr scan, "
            "ffsr search), or give the target attitude",
            option="target",
        )
    planar = recommended.theta0_deg is not None  # a planar recommendation is a unit quaternion by construction
    target = recommended.quaternion if planar else att.check_quaternion(recommended.quaternion)
    return target, recommended.robustness_deg


def same_target(
    problem: Problem, first: Recommended | None, second: Recommended | None, tolerance_deg: float | None
) -> bool:
    """Whether :func:`reorient_problem` turns the base to the same target with the same tolerance from either
    recommendation (``tolerance_deg``: the one given, if any), neither refused: then its manoeuvre is the same."""
    try:
        (a, radius_a), (b, radius_b) = recommended_target(first, problem), recommended_target(second, problem)
    except ManoeuvreNotFound:
        return False
    return bool(np.array_equal(a, b)) and (
        tolerance_deg is not None or default_tolerance_deg(radius_a) == default_tolerance_deg(radius_b)
    )


def default_tolerance_deg(robustness_deg: float | None) -> float:
    """A tenth of the robustness radius, at most :data:`DEFAULT_TOLERANCE_CAP_DEG` (the cap when it is unknown)."""
    if robustness_deg is None or not np.isfinite(robustness_deg) or robustness_deg <= 0.0:
        return DEFAULT_TOLERANCE_CAP_DEG
    return float(min(DEFAULT_TOLERANCE_CAP_DEG, robustness_deg / 10.0))


def reorient_problem(
    problem: Problem,
    from_theta0_deg: float | None = None,
    from_quaternion=None,
    from_q=None,
    to_theta0_deg: float | None = None,
    to_quaternion=None,
    tolerance_deg: float | None = None,
    max_rate: float | None = None,
    max_torque: float | None = None,
    duration: float | None = None,
    samples: int | None = None,
    progress: Callable[[str], None] | None = None,
    recommended: Recommended | None = None,
    objective: str | None = None,
) -> ReorientResult:
    """``ffsr reorient``'s defaults, then :func:`plan_reorientation`.

    The start attitude: ``from_theta0_deg`` [deg] (planar) or ``from_quaternion``, else the configuration's
    ``initial``. The target: ``to_theta0_deg`` or ``to_quaternion``, else ``recommended``, the plan's recommended
    start (the caller computes it: :func:`ffsr_pin.planners.default_target.recommended_start`), whose
    robustness radius sets the default tolerance (:func:`default_tolerance_deg`; 1° for a given target). The
    ``objective`` (default :data:`~ffsr_pin.manoeuvre.economy.DEFAULT_OBJECTIVE`) chooses among the manoeuvres that
    reach the target.
    """
    if tolerance_deg is not None and not (np.isfinite(tolerance_deg) and tolerance_deg > 0.0):
        raise InputValueError(
            f"the attitude tolerance must be a positive number of degrees, got {tolerance_deg}", option="tolerance"
        )
    if from_quaternion is not None:
        from_quaternion = att.check_quaternion(from_quaternion, "start quaternion")
    if to_quaternion is not None:
        to_quaternion = att.check_quaternion(to_quaternion, "target quaternion")
    quaternion = problem.attitude(from_theta0_deg, from_quaternion)
    if from_q is not None:
        from_q = check_joint_angles(problem.follower, from_q)
    if to_theta0_deg is None and to_quaternion is None:
        target, radius = recommended_target(recommended, problem)
    else:
        target, radius = problem.attitude(to_theta0_deg, to_quaternion), None
    tolerance = default_tolerance_deg(radius) if tolerance_deg is None else float(tolerance_deg)
    return plan_reorientation(
        problem,
        quaternion,
        target,
        tolerance,
        from_q=from_q,
        max_rate=max_rate,
        max_torque=max_torque,
        duration=duration,
        samples=DEFAULT_SAMPLES if samples is None else samples,
        progress=progress,
        objective=DEFAULT_OBJECTIVE if objective is None else objective,
    )
