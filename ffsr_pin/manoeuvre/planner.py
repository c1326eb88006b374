"""The arm-only reorientation of the free-floating base: from the current state to an admissible start of the path.

Method: G. Tortopidis and E. Papadopoulos, "On point-to-point motion planning for underactuated space
manipulator systems", Robotics and Autonomous Systems 55(2), 2007 (reference [5] of Nanos & Papadopoulos).
With thrusters and reaction wheels off, the angular momentum is conserved, h_CM = R0 (⁰D ⁰ω0 + ⁰D_q q̇)
(eq 1), and not integrable: a closed or open loop of the joints turns the base, so the arm alone can bring
the base to any attitude. The joints follow the family of :mod:`~ffsr_pin.manoeuvre.trajectory`, from rest at
q_from to the end state (q_end, q̇_end, q̈_end),

    q(t) = q_from + (q_end − q_from) s(τ) + T q̇_end e₁(τ) + T² q̈_end e₂(τ) + Σ_k c_k b_k(τ),     τ = t/T,

and the base attitude is the integral of eq (9) with ⁰ω0 = ⁰D⁻¹ (R0ᵀ h_CM − ⁰D_q q̇) along it
(:mod:`~ffsr_pin.manoeuvre.attitude`). The free coefficients c are found by least squares
(:mod:`~ffsr_pin.manoeuvre.search`) so that the final attitude meets the target inside the joint limits and the
pointing cones, and among those that do, one of least effort (:mod:`~ffsr_pin.manoeuvre.economy`: joint
travel or torque); the manoeuvre is then sampled with its torques (:mod:`~ffsr_pin.manoeuvre.motion`) and checked
(:mod:`~ffsr_pin.manoeuvre.refusals`).

- q_from: the given joint angles, or the configured IK branch at the path start for the start attitude.
- The end state: the path's start state (:func:`~ffsr_pin.manoeuvre.join.path_start_state`) at the attitude the
  manoeuvre reaches, q_A on the configured IK branch with, under h_CM ≠ 0, its rates q̇_A and q̈_A: the end-effector
  is on the path start and the path follows on with no jump, whatever the tolerance (:func:`anchor_end`).
- Duration T: with zero momentum the attitude reached does not depend on the timing, rates scale as 1/T and
  torques (RNEA, gravity off) as 1/T², so T is the shortest that meets ``max_rate`` and ``max_torque`` (the
  path's duration when neither is given). With h_CM ≠ 0 the base drifts during the manoeuvre and the search is
  repeated at each new T.

Speed: the path from the state the manoeuvre ends in (``then``, one accurate follow) is followed in a forked child
(:class:`~ffsr_pin.processes.CallBeside`) while this process samples the manoeuvre and its torques, from the same
end attitude (the sampled trajectory's last, computed alike and checked equal).

Not modelled: self-collision of the arm, contact of the arm with the spacecraft body, actuator dynamics and
flexibility. A manoeuvre can sweep the arm through the base; check it (its figure, or the meshcat scene) before use.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.dynamics.state import DEFAULT_SAMPLES
from ffsr_pin.errors import InputValueError, ManoeuvreNotFound
from ffsr_pin.follow.accurate import pointing_summary
from ffsr_pin.manoeuvre.attitude import attitude_error, check_drift
from ffsr_pin.manoeuvre.economy import DEFAULT_OBJECTIVE, OBJECTIVES
from ffsr_pin.manoeuvre.join import path_start_state
from ffsr_pin.manoeuvre.motion import check_implied_duration, joint_peaks, peaks, sample_motion
from ffsr_pin.manoeuvre.polish import POLISH_GOAL, polish
from ffsr_pin.manoeuvre.refusals import (
    check_joint_angles,
    check_pointing,
    raise_if_missed,
    raise_if_outside,
    raise_if_over,
    raise_if_retimed_misses,
)
from ffsr_pin.manoeuvre.result import ReorientResult
from ffsr_pin.manoeuvre.search import Search
from ffsr_pin.manoeuvre.trajectory import EndState
from ffsr_pin.model import attitude as att
from ffsr_pin.model.actuators import actuator_limits
from ffsr_pin.processes import CallBeside, available_cores

if TYPE_CHECKING:
    from ffsr_pin.follow.results import FollowResult
    from ffsr_pin.problem import Problem

ANCHOR_ROUNDS = 30
"""Rounds of the fixed point between the attitude a manoeuvre reaches and the path's start state there."""
ANCHOR_TOLERANCE = 1e-8
"""[rad] The end state has settled when it moves less than this in a round (|Δq|, T |Δq̇|, T² |Δq̈|)."""
ANCHOR_ACCEPT = 1e-6
"""[rad] The largest mismatch left after :data:`ANCHOR_ROUNDS` that is accepted (about 1e-6 m at the end-effector,
far inside the path follower's 1 mm): more is refused."""
DURATION_ROUNDS = 8
"""Rounds of re-planning at a new duration under non-zero momentum."""
DURATION_OVERSHOOT = 1.1
"""Under non-zero momentum a longer manoeuvre drifts more and needs more motion: each new duration is this much
longer than the limits' scaling asks, so that the rounds end quickly (the duration is then not the shortest)."""
LIMIT_SLACK = 0.99
"""Under non-zero momentum a round is accepted with the peaks this far inside the limits, which leaves room for the
final polish's small change of the coefficients."""


def anchor_end(
    problem: Problem, search: Search, c: np.ndarray, duration: float, err: float
) -> tuple[np.ndarray, float, float]:
    """(c, attitude error [rad], limit excursion [rad]) once the manoeuvre ends in the path's start state at the
    attitude it reaches, whatever the tolerance on that attitude.

    The search aims the end state at the path's start at the *target* attitude; the attitude reached differs from
    it by up to the tolerance, and the path then starts from the reached attitude, with its own q_A (the IK branch
    there) and, under h_CM ≠ 0, its own q̇_A and q̈_A (:func:`~ffsr_pin.manoeuvre.join.path_start_state`). A new end
    state moves the attitude reached a little, so the two are iterated to their fixed point x = g(x), x the end
    state. While the polish (:func:`~ffsr_pin.manoeuvre.polish.polish`) lowers the attitude error each round follows g; once it stalls
    (a search that met a loose tolerance in a local minimum), the rounds are Anderson-accelerated (depth 1: D. G.
    Anderson, "Iterative procedures for nonlinear integral equations", J. ACM 12(4), 1965), since the plain
    iteration contracts by only about 0.5 a round there. Raises :class:`ManoeuvreNotFound` when they do not settle.
    """
    excess = 0.0
    mismatch = np.inf
    polishing = True
    previous: tuple[np.ndarray, np.ndarray] | None = None  # (x, g(x)) of the last round
    for _ in range(ANCHOR_ROUNDS):
        reached = search.end_attitude(search.joints(c, duration))
        end = path_start_state(problem, reached)
        mismatch = end.distance(search.end, duration)
        search.say(f"the path's start state at the attitude reached is {mismatch:.3g} rad from the end state")
        if mismatch <= ANCHOR_TOLERANCE:
            return c, err, excess
        x, gx = search.end.as_vector(duration), end.as_vector(duration)
        step = gx
        if not polishing and previous is not None:
            df = (gx - x) - (previous[1] - previous[0])
            if float(df @ df) > 0.0:
                gamma = float((gx - x) @ df) / float(df @ df)
                step = gx - gamma * (gx - previous[1])
        previous = (x, gx)
        search.anchor(EndState.from_vector(step, duration))
        err, excess = search.error(c, duration)
        if excess > 0.0:
            return c, err, excess
        if polishing:
            before = err
            c, err, excess = polish(search, c, duration, err)
            polishing = err <= POLISH_GOAL or err < 0.5 * before
    if mismatch > ANCHOR_ACCEPT:
        raise ManoeuvreNotFound(
            f"the manoeuvre's end state does not settle on the path's start state at the attitude it reaches "
            f"({mismatch:.3g} rad apart after {ANCHOR_ROUNDS} rounds); choose a nearer target or another duration",
            option="target",
        )
    return c, err, excess


def _signed_towards(quaternion: np.ndarray, target: np.ndarray) -> np.ndarray:
    """``quaternion`` or −``quaternion``, whichever is nearer ``target`` in R⁴ (the same attitude)."""
    return -quaternion if np.dot(quaternion, target) < 0.0 else quaternion


def then_follow(follower, q_end: np.ndarray, end_quaternion: np.ndarray) -> FollowResult:
    """The path followed from the state the manoeuvre ends in (q_end at ``end_quaternion``): ``then``."""
    fraction = follower.check_on_path(q_end, end_quaternion)
    return follower.follow(q_end, end_quaternion, start_fraction=fraction)


class _Lengthen(Exception):
    """The manoeuvre planned at the default duration breaks a URDF limit under momentum: plan it again from
    ``duration`` [s], lengthened further while it still breaks one."""

    def __init__(self, duration: float) -> None:
        super().__init__(duration)
        self.duration = duration


def plan_reorientation(
    problem: Problem,
    quaternion: np.ndarray,
    target: np.ndarray,
    tolerance_deg: float,
    from_q: np.ndarray | None = None,
    max_rate: float | None = None,
    max_torque: float | None = None,
    duration: float | None = None,
    samples: int = DEFAULT_SAMPLES,
    progress: Callable[[str], None] | None = None,
    objective: str = DEFAULT_OBJECTIVE,
) -> ReorientResult:
    """Plan the arm-only manoeuvre of the module docstring.

    Args:
        problem: a :class:`~ffsr_pin.problem.Problem` (robot, path, branch, h_CM).
        quaternion: the start attitude [e1, e2, e3, n]; ``target``: the attitude to reach.
        tolerance_deg: how close [deg] the end attitude must come to ``target`` (> 0).
        from_q: the start joint angles [rad]; default the configured IK branch at the path start.
        max_rate: bound on every |q̇_i| [rad/s]; ``max_torque``: on every |τ_i| [N m].
        duration: T [s]; default the shortest that meets the limits, or the path's duration without limits.
        samples: time samples of the reported trajectory and of the checks of the limits.
        progress: called with one line per least-squares run.
        objective: what the manoeuvre is chosen by among those that reach the target, ``travel`` (Σⱼ ∫|q̇ⱼ| dt) or
            ``torque`` (Σⱼ ∫τⱼ² dt) (:mod:`~ffsr_pin.manoeuvre.economy`).

    Without ``max_rate`` and ``max_torque``, each joint is bounded by its URDF ``<limit velocity effort>``
    (:mod:`~ffsr_pin.model.actuators`): a manoeuvre that breaks one at the default duration is planned again in the
    duration that meets them all (exactly so without momentum, where it is the same path retimed), and a given
    ``duration`` that breaks one is refused.
    """
    started = time.monotonic()
    options = dict(from_q=from_q, max_rate=max_rate, max_torque=max_torque, samples=samples, progress=progress)
    try:
        return _planned(problem, quaternion, target, tolerance_deg, duration, objective, started, **options)
    except _Lengthen as longer:
        if progress is not None:
            progress(
                f"a joint breaks its URDF limit in the default duration: planning again in {longer.duration:.6g} s"
            )
        return _planned(
            problem, quaternion, target, tolerance_deg, None, objective, started, start=longer.duration, **options
        )


def _planned(
    problem: Problem,
    quaternion: np.ndarray,
    target: np.ndarray,
    tolerance_deg: float,
    duration: float | None,
    objective: str,
    started: float,
    from_q: np.ndarray | None,
    max_rate: float | None,
    max_torque: float | None,
    samples: int,
    progress: Callable[[str], None] | None,
    start: float | None = None,
) -> ReorientResult:
    """:func:`plan_reorientation`; :class:`_Lengthen` when the default duration breaks a URDF limit under momentum.
    ``start``: the duration [s] to plan from instead of the path's, lengthened while a limit binds (the retry)."""
    follower = problem.follower
    robot = follower.robot
    if not (np.isfinite(tolerance_deg) and tolerance_deg > 0.0):
        raise InputValueError(
            f"the attitude tolerance must be a positive number of degrees, got {tolerance_deg}", option="tolerance"
        )
    for name, value in (("max rate", max_rate), ("max torque", max_torque), ("duration", duration)):
        if value is not None and not (np.isfinite(value) and value > 0.0):
            raise InputValueError(f"the {name} must be a positive number, got {value}")
    quaternion, target = (
        att.check_quaternion(quaternion, "start attitude"),
        att.check_quaternion(target, "target attitude"),
    )
    h_cm = np.asarray(follower.h_cm, dtype=float)
    if from_q is None:
        q_from = problem.start_joint_angles(quaternion)
    else:
        q_from = check_joint_angles(follower, from_q)
    check_pointing(follower, quaternion, "the start attitude", option="from")
    check_pointing(follower, target, "the target attitude")
    end = path_start_state(problem, target)
    if objective not in OBJECTIVES:
        raise InputValueError(
            f"the objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}", option="objective"
        )
    search = Search(follower, q_from, end, quaternion, target, h_cm, np.radians(tolerance_deg), progress)
    search.objective = objective
    limits = actuator_limits(robot.model, max_rate, max_torque)
    limited = max_rate is not None or max_torque is not None  # the flags: T is the shortest that meets them
    T = float(duration if duration is not None else (start or problem.path.duration))
    zero_momentum = not np.any(h_cm)
    # the drift depends on T: plan again at each new T (the flags' shortest, or the URDF's retry lengthening it)
    replan = not zero_momentum and (limited or start is not None) and duration is None
    check_drift(follower, q_from, quaternion, h_cm, T)
    c, err, excess = search.solve(T, polish=not replan)
    if replan:
        for _ in range(DURATION_ROUNDS):
            rates, torques = peaks(follower, search.joints(c, T), quaternion, h_cm, samples)
            if limits.within(rates, torques, LIMIT_SLACK):
                break
            T = DURATION_OVERSHOOT * limits.duration_for(T, rates, torques)
            check_drift(follower, q_from, quaternion, h_cm, T)
            check_implied_duration(T)
            search.say(f"duration {T:.6g} s for the limits; planning again (the momentum's drift depends on it)")
            c, err, excess = search.solve(T, warm=c, polish=False)
        if err <= search.coarse_tolerance and excess == 0.0:
            c, err, excess = polish(search, c, T, err)
    if excess == 0.0 and err <= search.tolerance:
        c, err, excess = anchor_end(problem, search, c, T, err)
    raise_if_missed(err, excess, tolerance_deg, c, search, T)
    q_end = search.end.q
    joints = search.joints(c, T)
    if zero_momentum and limited and duration is None:
        shortest = limits.duration_for(T, *peaks(follower, joints, quaternion, h_cm, samples))
        check_implied_duration(shortest)
        joints = joints.with_duration(shortest * (1.0 + 1e-9))
    retimed = joints.duration != T  # the same path in another duration: its attitude error is checked again
    while True:
        solution = search.motion(joints)
        # The attitude the path starts from: the sampled trajectory's last, as sample_motion computes it, so that the
        # path is followed beside the sampling (then_follow in a forked child; the sampling forks one of its own).
        last = solution.sol(np.linspace(0.0, joints.duration, samples)).T[-1:]
        end_quaternion = _signed_towards((last / np.linalg.norm(last, axis=1)[:, None])[0], target)
        with CallBeside(then_follow, follower, q_end, end_quaternion, parallel=available_cores() > 1) as then_beside:
            trajectory, torques, wrench, drift = sample_motion(
                follower, joints, quaternion, h_cm, samples, solution=solution
            )
            rates, peak_torques = joint_peaks(trajectory, torques)
            if (
                not (limited or retimed)
                and duration is None
                and start is None
                and not limits.within(rates, peak_torques)
            ):
                # a URDF limit broken in the default duration: the same path retimed to meet them all (zero
                # momentum), else planned again in a longer duration (the drift depends on T)
                longer = limits.duration_for(joints.duration, rates, peak_torques)
                check_implied_duration(DURATION_OVERSHOOT * longer)
                if not zero_momentum:
                    raise _Lengthen(DURATION_OVERSHOOT * longer)
                search.say(f"a joint breaks its URDF limit in {joints.duration:.6g} s: the same path in {longer:.6g} s")
                joints, retimed = joints.with_duration(longer * (1.0 + 1e-9)), True
                continue
            raise_if_over(rates, peak_torques, limits, robot.joint_names, joints.duration, duration is not None)
            if retimed:
                raise_if_retimed_misses(target, trajectory.quaternions[-1], tolerance_deg, joints.duration)
            margins = follower.pointing_margins(trajectory.quaternions)
            raise_if_outside(follower, margins, trajectory.fractions)
            sampled_end = _signed_towards(trajectory.quaternions[-1], target)
            if np.array_equal(sampled_end, end_quaternion):
                then = then_beside.result()
            else:  # not the attitude followed beside (never seen): the path from the sampled one, here
                end_quaternion = sampled_end
                then = then_follow(follower, q_end, end_quaternion)
        break
    return ReorientResult(
        planar=robot.planar,
        from_q=q_from,
        from_quaternion=quaternion,
        from_ee=follower.ee_inertial(q_from, quaternion),
        target_quaternion=target,
        tolerance_deg=float(tolerance_deg),
        end_q=q_end,
        end_quaternion=end_quaternion,
        end_ee=follower.ee_inertial(q_end, end_quaternion),
        attitude_error_deg=float(np.degrees(np.linalg.norm(attitude_error(target, end_quaternion, False)))),
        joints=joints,
        trajectory=trajectory,
        torques=torques,
        base_wrench_max=wrench,
        joint_limit_violation=follower.joint_limit_violation(trajectory.joint_angles),
        momentum_drift=drift,
        h_cm=h_cm,
        then=then,
        evaluations=search.evaluations,
        seconds=time.monotonic() - started,
        limits={
            "max_rate": max_rate,
            "max_torque": max_torque,
            **limits.to_json(),
            "duration_from": _duration_from(duration, limited, start is not None or (retimed and not limited)),
        },
        pointing=pointing_summary(follower.pointing, margins, trajectory.fractions),
        pointing_margins=margins,
        objective=objective,
    )


def _duration_from(duration: float | None, limited: bool, lengthened: bool) -> str:
    """Where the manoeuvre's duration came from, for the JSON's ``limits``: ``given`` (the caller's), ``flags`` (the
    shortest within the flags' bounds), ``urdf`` (the path's, lengthened to meet a URDF bound) or ``path`` (the
    path's duration)."""
    if duration is not None:
        return "given"
    if limited:
        return "flags"
    return "urdf" if lengthened else "path"
