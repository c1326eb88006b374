"""``ffsr reorient``'s defaults, then the planner (:mod:`~ffsr_pin.manoeuvre.planner`).

The start attitude: the given θ0 or quaternion, else the configuration's ``initial``; the start joint angles: the
given ones, else the configured IK branch at the path start. The target: the given attitude, else the plan's
recommended start, whose robustness radius sets the default tolerance (a tenth of it, at most
:data:`DEFAULT_TOLERANCE_CAP_DEG`).

The package's modules, in the order the method reads: :mod:`~ffsr_pin.manoeuvre.trajectory` (the joint family),
:mod:`~ffsr_pin.manoeuvre.attitude` (eqs 1, 9 along it), :mod:`~ffsr_pin.manoeuvre.batched_attitude` (the search's
integrator), :mod:`~ffsr_pin.manoeuvre.search` (least squares for the coefficients),
:mod:`~ffsr_pin.manoeuvre.motion` (the sampled state and its torques), :mod:`~ffsr_pin.manoeuvre.refusals`,
:mod:`~ffsr_pin.manoeuvre.result`, :mod:`~ffsr_pin.manoeuvre.planner` (all of it together).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ffsr_pin.dynamics.state import DEFAULT_SAMPLES
from ffsr_pin.errors import InputValueError, ManoeuvreNotFound
from ffsr_pin.manoeuvre.planner import plan_reorientation
from ffsr_pin.manoeuvre.refusals import check_joint_angles
from ffsr_pin.manoeuvre.result import ReorientResult
from ffsr_pin.model import attitude as att

__all__ = [
    "DEFAULT_TOLERANCE_CAP_DEG",
    "ManoeuvreNotFound",
    "ReorientResult",
    "default_tolerance_deg",
    "plan_reorientation",
    "recommended_target",
    "reorient_problem",
]

DEFAULT_TOLERANCE_CAP_DEG = 1.0
"""The default attitude tolerance [deg]: a tenth of the target's robustness radius, at most this."""


def recommended_target(problem, progress: bool = False) -> tuple[np.ndarray, float | None]:
    """(the plan's recommended start attitude, its robustness radius [deg] or None): ``recommended.theta0_deg``
    of a planar plan, ``recommended.initial_quaternion`` of a spatial one."""
    from ffsr_pin.planners import plan

    planned = plan(problem).to_json()
    recommended = planned.get("recommended")
    if not recommended:
        cones = problem.follower.pointing
        under = f" under the pointing limits ({'; '.join(c.describe() for c in cones)})" if cones else ""
        raise ManoeuvreNotFound(
            f"the plan recommends no start (no admissible initial attitude was found{under}); give the target attitude",
            option="target",
        )
    if recommended.get("admissible") is False:
        best = recommended.get("min_abs_measure")
        scanned = recommended.get("scan_best_min_abs_measure")
        found = (
            "" if best is None else f": the most robust start found keeps min |{planned.get('measure')}| = {best:.4g}"
        )
        if scanned is not None:
            found += f" (the scan's best {scanned:.4g})"
        raise ManoeuvreNotFound(
            f"no admissible start exists for this path and margin, so there is nothing to turn the base to{found}, "
            f"inside the margin |S0| = {abs(float(planned.get('margin', float('nan')))):g}; lower "
            "singularity.margin or change the path (see ffsr plan, ffsr scan, ffsr search), or give the target attitude",
            option="target",
        )
    if "theta0_deg" in recommended:
        target = att.planar_quaternion(np.radians(recommended["theta0_deg"]))
    else:
        target = att.check_quaternion(recommended["initial_quaternion"])
    radius = recommended.get("robustness_deg")
    return target, None if radius is None else float(radius)


def default_tolerance_deg(robustness_deg: float | None) -> float:
    """A tenth of the robustness radius, at most :data:`DEFAULT_TOLERANCE_CAP_DEG` (the cap when it is unknown)."""
    if robustness_deg is None or not np.isfinite(robustness_deg) or robustness_deg <= 0.0:
        return DEFAULT_TOLERANCE_CAP_DEG
    return float(min(DEFAULT_TOLERANCE_CAP_DEG, robustness_deg / 10.0))


def reorient_problem(
    problem,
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
) -> ReorientResult:
    """``ffsr reorient``'s defaults, then :func:`plan_reorientation`.

    The start attitude: ``from_theta0_deg`` [deg] (planar) or ``from_quaternion``, else the configuration's
    ``initial``. The target: ``to_theta0_deg`` or ``to_quaternion``, else the plan's recommended start, whose
    robustness radius sets the default tolerance (:func:`default_tolerance_deg`; 1° for a given target).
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
        target, radius = recommended_target(problem)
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
    )
