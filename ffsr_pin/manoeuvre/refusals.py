"""The refusals of an arm-only manoeuvre: bad start joint angles, a start or target outside a pointing cone, and a
search whose best leaves a cone, a joint limit, the attitude tolerance, or the rate and torque limits."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.errors import InputValueError, ManoeuvreNotFound
from ffsr_pin.follow.accurate import PathFollower
from ffsr_pin.manoeuvre.attitude import attitude_error, pointing_margins_along
from ffsr_pin.model.actuators import ActuatorLimits
from ffsr_pin.model.robot import ARM_Q

if TYPE_CHECKING:
    from ffsr_pin.manoeuvre.search import Search


def check_joint_angles(follower: PathFollower, joint_angles, what: str = "the start joint angles") -> np.ndarray:
    """``joint_angles`` as an array of the arm's N finite angles inside the URDF's limits, or an InputValueError."""
    robot = follower.robot
    q = np.asarray(joint_angles, dtype=float).reshape(-1)
    if q.size != robot.dof or not np.all(np.isfinite(q)):
        raise InputValueError(
            f"{what} need {robot.dof} finite joint angles [rad], got {np.round(q, 6).tolist()[:12]}", option="from_q"
        )
    lower, upper = robot.model.lowerPositionLimit[ARM_Q], robot.model.upperPositionLimit[ARM_Q]
    outside = [i for i in range(q.size) if not lower[i] <= q[i] <= upper[i]]
    if outside:
        i = outside[0]
        raise InputValueError(
            f"{what}: q{i + 1} = {q[i]:.6g} rad is outside the joint limits [{lower[i]:.6g}, {upper[i]:.6g}] rad",
            option="from_q",
        )
    return q


def check_pointing(follower: PathFollower, quaternion: np.ndarray, what: str, option: str = "target") -> None:
    """An InputValueError naming the first pointing cone that ``quaternion`` breaks; ``option``: the input that sets
    it (``target``, or ``from`` for the start attitude)."""
    margins = follower.pointing_margins(np.asarray(quaternion, dtype=float)[None, :])[0]
    for constraint, margin in zip(follower.pointing, margins):
        if margin < 0.0:
            raise InputValueError(
                f"{what} {np.round(quaternion, 4).tolist()} is outside the pointing limit {constraint.describe()} (by {-margin:.3g}°); "
                "an arm-only manoeuvre must keep every cone all the way, so choose an attitude inside it",
                option=option,
            )


def raise_if_outside(follower: PathFollower, margins: np.ndarray, fractions: np.ndarray, stopped: str = "") -> None:
    """ManoeuvreNotFound naming the first cone whose margin [deg] falls below 0 on the sampled manoeuvre."""
    for c, constraint in enumerate(follower.pointing):
        k = int(np.argmin(margins[:, c]))
        if margins[k, c] < 0.0:
            raise ManoeuvreNotFound(
                f"no arm-only manoeuvre found inside the pointing limit {constraint.describe()}{stopped}: the best leaves it by "
                f"{-margins[k, c]:.3g}° at {fractions[k]:.3f} of the way; widen the cone or choose a nearer target",
                option="target",
            )


def raise_if_missed(
    err: float, excess: float, tolerance_deg: float, c: np.ndarray, search: Search, duration: float
) -> None:
    stopped = f" (the search stopped at its {search.budget_s:g} s budget)" if search.out_of_time else ""
    if not np.isfinite(err):  # even the best candidate could not be integrated: say why
        search.motion(search.joints(c, duration))
    if excess > 0.0 and search.pointed:
        joints = search.joints(c, duration)
        solution = search.motion(joints)
        margins = pointing_margins_along(search.follower, solution, duration)
        if np.any(margins < 0.0):
            raise_if_outside(search.follower, margins, np.linspace(0.0, 1.0, margins.shape[0]), stopped)
    if excess > 0.0:
        raise ManoeuvreNotFound(
            f"no arm-only manoeuvre found inside the joint limits{stopped}: the best turns the base to {np.degrees(err):.3g}° of the "
            f"target but leaves the limits by {excess:.3g} rad; widen the URDF's joint limits or choose a nearer target"
        )
    if np.degrees(err) > tolerance_deg:
        raise ManoeuvreNotFound(
            f"no arm-only manoeuvre found within {tolerance_deg:g}° of the target{stopped}: the best ({c.size} coefficients) ends "
            f"{np.degrees(err):.3g}° off; relax the tolerance or choose a nearer target"
        )


def raise_if_over(
    rates: np.ndarray, peak_torques: np.ndarray, limits: ActuatorLimits, names: list[str], duration: float, fixed: bool
) -> None:
    """A :class:`ManoeuvreNotFound` (option ``limits``) naming the joint furthest over its rate or torque bound
    (``names``: the joints'; ``rates``, ``peak_torques``: each joint's peaks), if any is (1e-6 relative slack)."""
    breach = limits.breach(rates, peak_torques, names)
    if not breach:
        return
    kind = limits.worst(rates, peak_torques)[0]
    urdf = (limits.rate_source if kind == "rate" else limits.torque_source) == "urdf"
    how = "give a longer duration" if fixed else "the search could not meet it"
    raise ManoeuvreNotFound(
        f"the joint-{kind} limit binds: the manoeuvre in {duration:.6g} s needs {breach}; "
        f"{how if urdf else f'raise it or {how}'}",
        option="limits",
    )


def raise_if_retimed_misses(
    target: np.ndarray, end_quaternion: np.ndarray, tolerance_deg: float, duration: float
) -> None:
    """A :class:`ManoeuvreNotFound` when the manoeuvre retimed to ``duration`` [s] for the limits (the same path in
    joint space: without momentum the same attitude, up to the accurate integration's error) ends beyond the
    tolerance of ``target`` (the reported error's measure)."""
    error_deg = float(np.degrees(np.linalg.norm(attitude_error(target, end_quaternion, False))))
    if error_deg > tolerance_deg:
        raise ManoeuvreNotFound(
            f"the manoeuvre retimed to {duration:.6g} s for the limits ends {error_deg:.3g}° from the target, beyond "
            f"the tolerance of {tolerance_deg:g}° (the integration's error of the retimed motion); relax the tolerance"
        )
