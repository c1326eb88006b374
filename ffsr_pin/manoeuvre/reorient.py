"""Arm-only reorientation of the free-floating base: from the current state to an admissible start of the path.

Method: G. Tortopidis and E. Papadopoulos, "On point-to-point motion planning for underactuated space
manipulator systems", Robotics and Autonomous Systems 55(2), 2007 (reference [5] of Nanos & Papadopoulos).
With thrusters and reaction wheels off, the angular momentum is conserved, h_CM = R0 (⁰D ⁰ω0 + ⁰D_q q̇)
(eq 1), and not integrable: a closed or open loop of the joints turns the base, so the arm alone can bring
the base to any attitude. The joints follow the rest-to-rest family of :mod:`~ffsr_pin.manoeuvre.trajectory`,

    q(t) = q_from + (q_end − q_from) s(t/T) + Σ_k c_k b_k(t/T),

and the base attitude is the integral of eq (9) with ⁰ω0 = ⁰D⁻¹ (R0ᵀ h_CM − ⁰D_q q̇) along it. The free
coefficients c are found by ``scipy.optimize.least_squares`` (Levenberg–Marquardt) so that the final attitude
meets the target: the residual is the rotation vector of R_targetᵀ R_end (3 entries; for a planar system its z
entry, the error in θ0), plus a penalty on the joint angles within :data:`LIMIT_BUFFER` of (or beyond) their
limits, a penalty on each pointing cone's shortfall below :data:`POINTING_BUFFER_DEG` (its margin,
:mod:`ffsr_pin.model.pointing`, at each step time) and a small regulariser on c.

- During the search eq (9) is integrated for many coefficient vectors at once by the fixed-step RK4 of
  :mod:`~ffsr_pin.manoeuvre.batched_attitude` (one batched Pinocchio pass), so that the N·K + 1 columns of a
  forward-difference Jacobian, passed to least_squares as ``jac``, cost one batch.
- Starts, for K = 2, 4, 6 coefficients per joint in turn: c = 0, the best of the previous K padded with zeros,
  and the :data:`RANDOM_STARTS` best of :data:`SCREENED` seeded random vectors, all ranked in one batch by their
  residual (multi-start with a cheap screening; large loops turn the base most, the ranking sees which of them
  keep the limits).
- A run that meets the tolerance inside every limit is refined by a run without the regulariser and polished by
  Gauss–Newton steps whose error comes from the accurate integrator (solve_ivp with the accurate follower's
  tolerances, :data:`~ffsr_pin.follow.accurate.ACCURATE`, as is every reported number), holding the active
  cone margins and joint limits to first order.
- A search that has not succeeded within :data:`SEARCH_BUDGET_S` stops and reports its best with the limit that
  binds.

- q_from: the given joint angles, or the configured IK branch at the path start for the start attitude.
- q_end: the configured IK branch at the path start for the *target* attitude, so the manoeuvre ends at rest
  with the end-effector on the path start, ready for ``follow``.
- Duration T: with zero momentum the attitude reached does not depend on the timing, rates scale as 1/T and
  torques (RNEA, gravity off) as 1/T², so T is the shortest that meets ``max_rate`` and ``max_torque`` (the
  path's duration when neither is given). With h_CM ≠ 0 the base drifts during the manoeuvre and the search is
  repeated at each new T.

Not modelled: self-collision of the arm, contact of the arm with the spacecraft body, actuator dynamics and
flexibility. A manoeuvre can sweep the arm through the base; check it (its figure, or the meshcat scene) before use.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp
from scipy.optimize import least_squares

from ffsr_pin.analysis.dynamics import (
    DEFAULT_SAMPLES,
    Trajectory,
    constrained_acceleration,
    inverse_dynamics,
    space_model,
)
from ffsr_pin.analysis.trajectory_csv import write_trajectory_csv
from ffsr_pin.errors import FfsrError, InputValueError, ManoeuvreNotFound
from ffsr_pin.follow.accurate import ACCURATE, FollowResult, PathFollower, PointingMargin, pointing_summary
from ffsr_pin.follow.engine.rates import BatchModel, rotation_matrices
from ffsr_pin.manoeuvre.batched_attitude import BatchedAttitude
from ffsr_pin.manoeuvre.trajectory import RestToRestTrajectory
from ffsr_pin.model import attitude as att
from ffsr_pin.model.pointing import margins_deg
from ffsr_pin.model.robot import ARM_Q, ARM_V, base_linear_velocity, beyond_joint_limits

if TYPE_CHECKING:
    from ffsr_pin.planners.base import Recommended
    from ffsr_pin.problem import Problem

DEFAULT_TOLERANCE_CAP_DEG = 1.0
"""The default attitude tolerance [deg]: a tenth of the target's robustness radius, at most this."""
BASIS_COUNTS = (2, 4, 6)
"""Shape coefficients per joint tried in turn (N·K unknowns)."""
RANDOM_STARTS = 2
"""Screened random starts per basis size, after the start from c = 0 (see :meth:`_Search.ranked`)."""
SCREENED = 240
"""Random coefficient vectors screened per basis size for those starts."""
SCREEN_SCALES = (1.0, 2.0, 3.0)
"""Their standard deviations [rad], in turn."""
SCREEN_BATCH = 80
"""Candidates per batch of the screening (memory: about 0.3 MB per candidate at 100 steps)."""
REGULARISER = 1e-3
"""Weight of ‖c‖ [rad] in the residual, against the attitude error [rad]."""
LIMIT_WEIGHT = 10.0
"""Weight of the joint-limit excursion [rad] in the residual."""
LIMIT_BUFFER = 0.01
"""The search penalises the joint angles closer than this [rad] to their limits and accepts a run inside them,
so that its optimum does not sit on a limit (as :data:`POINTING_BUFFER_DEG` for the cones)."""
LIMIT_SAMPLES = 201
"""Times at which the joint limits are checked during the search (the result is checked on its full grid)."""
POINTING_WEIGHT = 10.0
"""Weight of a pointing cone's shortfall [rad] (the negative part of its smallest margin) in the residual."""
POINTING_BUFFER_DEG = 0.5
"""The search penalises a cone's margin below this [deg] and accepts a run whose margins are all ≥ 0 (the
penalty's optimum lies a little inside the buffer); the accurate integration, which differs from the fast one by
far less, then still keeps every margin ≥ 0 between the samples."""
MAX_EVALUATIONS = 20
"""Residual evaluations per least-squares run, per unknown + 1 (Levenberg–Marquardt's count)."""
SEARCH_GOAL = 0.5
"""A least-squares run stops at this fraction of the tolerance inside every limit (the fixed-step integrator's
error is far below it); the polish then drives the error down at the accurate tolerances."""
SEARCH_STEP = 1e-6
"""Relative finite-difference step of the search's Jacobian (the fixed-step integrator has no step-selection noise)."""
STALL_TOLERANCE = 1e-6
"""least_squares' ftol and xtol: a run whose relative progress falls below this has stalled in a local minimum
(a run that succeeds ends earlier, at its goal) and gives way to the next start."""
MAX_DRIFT_TURNS = 100.0
"""Turns of the base that h_CM ≠ 0 alone may cause during a manoeuvre (its rate at the start times T): a longer
manoeuvre is refused before it is integrated (the search's fixed steps cannot follow a few turns, let alone this)."""
ATTITUDE_EVALUATIONS = 50_000
"""Right-hand sides of eq (9) one accurate integration may take (a manoeuvre takes a few thousand; 100 turns of
drift about 20,000): more is refused, not waited for."""
SEARCH_BUDGET_S = 240.0
"""Wall-clock budget [s] of one search: past it, the best manoeuvre found is checked and reported as not found."""
REFINE_GOAL = 1e-7
"""Attitude error [rad] the regulariser-free run aims at on the fixed-step integrator (its error is ~1e-9 rad)."""
REFINE_EVALUATIONS = 10
"""Residual evaluations of that run, per unknown + 1: the polish finishes what it leaves."""
POLISH_GOAL = 1e-9
"""Attitude error [rad] the polish aims at, at the accurate tolerances."""
POLISH_STEP = 1e-6
"""Finite-difference step [rad] of the polish's Jacobian (relative for coefficients above 1 rad)."""
POLISH_HALVINGS = 3
"""Halvings of a polish step that leaves a limit or does not lower the error."""
POLISH_ITERATIONS = 4
"""Gauss–Newton steps of the polish at most."""
COEFFICIENT_BOUND = 4.0 * np.pi
"""Largest |c_k| [rad] the search accepts without a penalty (beyond it, weighted as a joint-limit excursion)."""
DURATION_ROUNDS = 8
"""Rounds of re-planning at a new duration under non-zero momentum."""
DURATION_OVERSHOOT = 1.1
"""Under non-zero momentum a longer manoeuvre drifts more and needs more motion: each new duration is this much
longer than the limits' scaling asks, so that the rounds end quickly (the duration is then not the shortest)."""
LIMIT_SLACK = 0.99
"""Under non-zero momentum a round is accepted with the peaks this far inside the limits, which leaves room for the
final polish's small change of the coefficients."""


class _Converged(Exception):
    """Raised inside a residual evaluation to end a least-squares run that is good enough."""

    def __init__(self, coefficients: np.ndarray) -> None:
        super().__init__()
        self.coefficients = coefficients


class _TooManyTurns(Exception):
    """Raised inside eq (9)'s right-hand side once an integration has used :data:`ATTITUDE_EVALUATIONS`."""


class _OutOfTime(Exception):
    """Raised inside an evaluation once the search has used its budget (:data:`SEARCH_BUDGET_S`)."""


@dataclass
class _Candidates:
    """What the search needs of P candidates integrated by the fixed-step scheme: ``errors`` (P × 3, or × 1 planar)
    [rad], each joint's largest ``gap`` beyond its limits (P × N) [rad], negative inside, pointing ``margins``
    (P × steps + 1 × cones) [deg], and the planar end angle ``theta`` (P) [rad] counted continuously from the
    start's (None for a spatial system)."""

    errors: np.ndarray
    gap: np.ndarray
    margins: np.ndarray
    theta: np.ndarray | None

    @property
    def excess(self) -> np.ndarray:
        """Each joint's largest excursion beyond its limits (P × N) [rad], 0 inside."""
        return np.maximum(0.0, self.gap)

    def met(self, row: int, good_enough: float) -> bool:
        """Candidate ``row`` ends within ``good_enough`` [rad] inside the joint limits with every margin ≥ 0."""
        inside = not self.margins.shape[-1] or float(np.min(self.margins[row])) >= 0.0
        return bool(np.linalg.norm(self.errors[row]) <= good_enough and not np.any(self.excess[row]) and inside)


def _active_rows(found: _Candidates, steps: np.ndarray) -> np.ndarray:
    """Forward-difference gradients (rows × unknowns) of the pointing margins [deg] and joint-limit gaps [rad]
    within their buffers at the centre candidate (row 0 of ``found``; row 1 + i is unknown i moved by steps[i]),
    each at its worst sample of the centre."""
    rows = []
    for cone in range(found.margins.shape[-1]):
        k = int(np.argmin(found.margins[0, :, cone]))
        if found.margins[0, k, cone] < POINTING_BUFFER_DEG:
            rows.append((found.margins[1:, k, cone] - found.margins[0, k, cone]) / steps)
    for joint in np.flatnonzero(found.gap[0] > -LIMIT_BUFFER):
        rows.append((found.gap[1:, joint] - found.gap[0, joint]) / steps)
    return np.array(rows).reshape(-1, steps.size)


def _padded(c: np.ndarray, count: int) -> np.ndarray:
    """Coefficients (N × K') padded with zeros to K = ``count`` per joint, flattened."""
    out = np.zeros((c.shape[0], count))
    out[:, : c.shape[1]] = c
    return out.ravel()


@dataclass
class ReorientResult:
    """An arm-only manoeuvre from (``from_q``, ``from_quaternion``) to rest at (``end_q``, ``end_quaternion``).

    Angles [rad], attitudes [e1, e2, e3, n], ``end_ee`` [m] (inertial, relative to the CM), ``duration`` [s],
    ``max_abs_joint_rate`` [rad/s] and ``max_abs_torque`` [N m] per joint, ``joint_limit_violation`` [rad],
    ``momentum_drift`` [N m s] (largest |h − h_CM| from Pinocchio's centroidal momentum on the sampled
    states). ``then``: the follow result of the path from the end state. ``trajectory`` and ``torques``
    (RNEA on the free-floating model) are sampled on ``samples`` times, as ``ffsr torques`` samples them.
    """

    planar: bool
    from_q: np.ndarray
    from_quaternion: np.ndarray
    from_ee: np.ndarray
    target_quaternion: np.ndarray
    tolerance_deg: float
    end_q: np.ndarray
    end_quaternion: np.ndarray
    end_ee: np.ndarray
    attitude_error_deg: float
    joints: RestToRestTrajectory
    trajectory: Trajectory
    torques: np.ndarray
    base_wrench_max: float
    joint_limit_violation: float
    momentum_drift: float
    h_cm: np.ndarray
    then: FollowResult
    evaluations: int = 0
    seconds: float = 0.0
    limits: dict = field(default_factory=dict)
    pointing: list[PointingMargin] = field(default_factory=list)
    """Each pointing cone's smallest margin [deg] along the manoeuvre (``fraction_at_min``: of its duration)."""
    pointing_margins: np.ndarray | None = field(default=None, repr=False)
    """The margins [deg] (K×C) at the trajectory's samples."""

    @property
    def duration(self) -> float:
        return self.joints.duration

    @property
    def coefficients(self) -> int:
        return int(self.joints.coefficients.size)

    @property
    def max_abs_joint_rate(self) -> np.ndarray:
        return np.max(np.abs(self.trajectory.joint_rates), axis=0)

    @property
    def max_abs_torque(self) -> np.ndarray:
        return np.max(np.abs(self.torques), axis=0)

    @property
    def turn_deg(self) -> float:
        """The geodesic angle [deg] from the start attitude to the target."""
        return float(np.degrees(att.same_attitude_distance(self.from_quaternion, self.target_quaternion)))

    def _state(self, q: np.ndarray, quaternion: np.ndarray, ee: np.ndarray) -> dict:
        out = {
            "q": [float(x) for x in q],
            "quaternion": [float(x) for x in quaternion],
            "ee": [float(x) for x in (ee[:2] if self.planar else ee)],
        }
        if self.planar:
            out["theta0_deg"] = float(np.degrees(att.planar_angle(quaternion)))
        return out

    def to_json(self) -> dict:
        target = {"quaternion": [float(x) for x in self.target_quaternion], "tolerance_deg": self.tolerance_deg}
        if self.planar:
            target["theta0_deg"] = float(np.degrees(att.planar_angle(self.target_quaternion)))
        return {
            "from": self._state(self.from_q, self.from_quaternion, self.from_ee),
            "target": target,
            "end": self._state(self.end_q, self.end_quaternion, self.end_ee),
            "turn_deg": self.turn_deg,
            "attitude_error_deg": self.attitude_error_deg,
            "duration": self.duration,
            "coefficients": self.coefficients,
            "coefficients_per_joint": self.joints.count,
            "max_abs_joint_rate": [float(x) for x in self.max_abs_joint_rate],
            "max_abs_torque": [float(x) for x in self.max_abs_torque],
            "base_wrench_max": self.base_wrench_max,
            "joint_limit_violation": self.joint_limit_violation,
            "momentum": [float(x) for x in self.h_cm],
            "momentum_drift": self.momentum_drift,
            "limits": self.limits,
            "pointing": [p.to_json() for p in self.pointing],
            "samples": int(self.trajectory.times.size),
            "evaluations": self.evaluations,
            "seconds": self.seconds,
            "then": self.then.to_json(),
        }

    def write_csv(self, stream) -> None:
        """The trajectory as CSV, with the columns of the torques CSV (its writer, reused)."""
        write_trajectory_csv(stream, self.trajectory, self.torques)


# -- eqs (1), (9) along a joint trajectory -------------------------------------------------------------------


def base_angular_velocity(
    follower: PathFollower, joint_angles: np.ndarray, joint_rates: np.ndarray, R0: np.ndarray, h_cm: np.ndarray
) -> np.ndarray:
    """⁰ω0 [rad/s] (base frame, 3 entries) from eq (1): ⁰D⁻¹ (R0ᵀ h_CM − ⁰D_q q̇); planar: about z only."""
    mm = follower.mm
    terms = mm.terms(joint_angles)
    omega = np.zeros(3)
    omega[mm.w_cols] = terms.D_inverse @ ((R0.T @ h_cm)[mm.h_rows] - terms.Dq @ joint_rates)
    return omega


def integrate_attitude(
    follower: PathFollower,
    joints: RestToRestTrajectory,
    quaternion: np.ndarray,
    h_cm: np.ndarray,
    dense: bool = False,
    tolerances: dict | None = None,
):
    """Integrate eq (9) over [0, T] along ``joints`` from ``quaternion``: the solve_ivp solution (``tolerances``:
    the accurate follower's, :data:`~ffsr_pin.follow.accurate.ACCURATE`, by default)."""
    identity = np.eye(3)
    spinning = bool(np.any(h_cm))
    calls = [0]

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        calls[0] += 1
        if calls[0] > ATTITUDE_EVALUATIONS:
            raise _TooManyTurns()
        quat = att.normalised(y)
        q, qdot = joints.state(t)
        omega = base_angular_velocity(follower, q, qdot, att.rotation_matrix(quat) if spinning else identity, h_cm)
        return att.quaternion_rate(quat, omega)

    options = ACCURATE if tolerances is None else tolerances
    start = att.normalised(np.asarray(quaternion, dtype=float))
    try:
        solution = solve_ivp(rhs, (0.0, joints.duration), start, dense_output=dense, **options)
    except _TooManyTurns:
        raise _too_long(
            follower,
            joints.state(0.0)[0],
            start,
            h_cm,
            joints.duration,
            f"eq (9) needed more than {ATTITUDE_EVALUATIONS} evaluations",
        ) from None
    if solution.status != 0:
        raise FfsrError(f"integration of eq (9) along the manoeuvre failed: {solution.message}")
    return solution


def _too_long(
    follower: PathFollower, q: np.ndarray, quaternion: np.ndarray, h_cm: np.ndarray, duration: float, why: str
) -> ManoeuvreNotFound:
    """The refusal of a manoeuvre of ``duration`` [s] during which h_CM alone spins the base too often."""
    drift = float(
        np.linalg.norm(base_angular_velocity(follower, q, np.zeros_like(q), att.rotation_matrix(quaternion), h_cm))
    )
    return ManoeuvreNotFound(
        f"a manoeuvre of {duration:.4g} s is too long under h_CM = {np.round(h_cm, 6).tolist()} N m s: the momentum alone turns the "
        f"base at {drift:.3g} rad/s, about {drift * duration / (2.0 * np.pi):.3g} turns in that time, and {why}; give a shorter "
        "duration or larger rate and torque limits",
        option="limits",
    )


def check_drift(
    follower: PathFollower, q: np.ndarray, quaternion: np.ndarray, h_cm: np.ndarray, duration: float
) -> None:
    """Refuse a manoeuvre of ``duration`` [s] whose drift under h_CM, at the start's rate, exceeds :data:`MAX_DRIFT_TURNS`."""
    if not np.any(h_cm):
        return
    drift = float(
        np.linalg.norm(base_angular_velocity(follower, q, np.zeros_like(q), att.rotation_matrix(quaternion), h_cm))
    )
    if drift * duration / (2.0 * np.pi) > MAX_DRIFT_TURNS:
        raise _too_long(
            follower, q, quaternion, h_cm, duration, f"more than {MAX_DRIFT_TURNS:g} turns is not a reorientation"
        )


def pointing_margins_along(
    follower: PathFollower, solution, duration: float, samples: int = LIMIT_SAMPLES
) -> np.ndarray:
    """The pointing margins [deg] (samples × C) on ``samples`` times of [0, T] from a dense eq-(9) solution."""
    quaternions = solution.sol(np.linspace(0.0, duration, samples)).T
    return follower.pointing_margins(quaternions)


def pointing_shortfall(margins: np.ndarray, buffer_deg: float = 0.0) -> np.ndarray:
    """Per cone, how far [rad] its smallest margin falls below ``buffer_deg`` (0 when it stays above)."""
    if margins.shape[-1] == 0:
        return np.zeros(0)
    return np.radians(np.maximum(0.0, buffer_deg - np.min(margins, axis=0)))


def attitude_error(target: np.ndarray, reached: np.ndarray, planar: bool) -> np.ndarray:
    """The rotation vector [rad] of R_targetᵀ R_reached (its z entry for a planar system)."""
    error = pin.log3(att.rotation_matrix(target).T @ att.rotation_matrix(att.normalised(reached)))
    return error[2:3] if planar else error


def joint_limit_excess(
    follower: PathFollower, joints: RestToRestTrajectory, samples: int = LIMIT_SAMPLES
) -> np.ndarray:
    """Per joint, the largest excursion [rad] beyond the URDF's limits over ``samples`` times (0 inside)."""
    q = joints.position(np.linspace(0.0, joints.duration, samples))
    return np.maximum(0.0, np.max(beyond_joint_limits(follower.robot.model, q), axis=0))


# -- the search ------------------------------------------------------------------------------------------------


@dataclass
class _Search:
    follower: PathFollower
    q_from: np.ndarray
    q_end: np.ndarray
    quaternion: np.ndarray
    target: np.ndarray
    h_cm: np.ndarray
    tolerance: float  # [rad]
    progress: Callable[[str], None] | None
    evaluations: int = 0
    started: float = field(default_factory=time.monotonic)
    wrap: float | None = None
    """Planar: the unwrapped target angle θ_target + 2πk [rad] of the current least-squares run (None: spatial)."""
    out_of_time: bool = False
    """The search stopped at :data:`SEARCH_BUDGET_S`."""
    _batches: dict = field(default_factory=dict)
    _batch_model: BatchModel | None = None

    @property
    def planar(self) -> bool:
        return self.follower.robot.planar

    def joints(self, c: np.ndarray, duration: float) -> RestToRestTrajectory:
        return RestToRestTrajectory.make(self.q_from, self.q_end, c, duration)

    @property
    def pointed(self) -> bool:
        return bool(self.follower.pointing)

    def motion(self, joints: RestToRestTrajectory, tolerances: dict | None = None):
        """One accurate integration of eq (9) along ``joints`` (dense when there are pointing cones to sample)."""
        self.evaluations += 1
        return integrate_attitude(
            self.follower, joints, self.quaternion, self.h_cm, dense=self.pointed, tolerances=tolerances
        )

    def shortfall(self, joints: RestToRestTrajectory, solution, buffer_deg: float) -> np.ndarray:
        """Per pointing cone, its shortfall [rad] below ``buffer_deg`` along the motion (empty without cones)."""
        if not self.pointed:
            return np.zeros(0)
        return pointing_shortfall(pointing_margins_along(self.follower, solution, joints.duration), buffer_deg)

    def end_attitude(self, joints: RestToRestTrajectory, tolerances: dict | None = None) -> np.ndarray:
        return att.normalised(self.motion(joints, tolerances).y[:, -1])

    # -- the batched evaluations of the search (batched_attitude.py) ------------------------------------------
    def batch(self, count: int, duration: float) -> BatchedAttitude:
        """The fixed-step eq-(9) integrator of the K = ``count`` family at T = ``duration`` (one per family)."""
        key = (count, duration)
        if key not in self._batches:
            self._batches.clear()
            self._batches[key] = BatchedAttitude(
                self.follower.robot,
                self.q_from,
                self.q_end,
                count,
                duration,
                self.quaternion,
                self.h_cm,
                batch_model=self._batch_model,
            )
            self._batch_model = self._batches[key].bm
        return self._batches[key]

    def evaluate(self, C: np.ndarray, duration: float) -> _Candidates:
        """Eq (9) by the fixed-step integrator for each row of C (P × N·K), and what the residual needs."""
        C = np.atleast_2d(C)
        self.evaluations += C.shape[0]
        result = self.batch(C.shape[1] // self.q_from.size, duration).solve(C)
        if self.planar:
            theta = np.unwrap(2.0 * np.arctan2(result.quaternions[..., 2], result.quaternions[..., 3]), axis=1)[:, -1]
            errors = (
                (theta - self.wrap)[:, None]
                if self.wrap is not None
                else np.array([attitude_error(self.target, e, True) for e in result.end])
            )
        else:
            theta = None
            errors = np.array([attitude_error(self.target, e, False) for e in result.end])
        gap = np.max(beyond_joint_limits(self.follower.robot.model, result.joint_angles), axis=1)
        if self.pointed:
            P, G = result.quaternions.shape[:2]
            margins = margins_deg(self.follower.pointing, rotation_matrices(result.quaternions.reshape(-1, 4))).reshape(
                P, G, -1
            )
        else:
            margins = np.zeros(result.quaternions.shape[:2] + (0,))
        return _Candidates(errors, gap, margins, theta)

    def residual_rows(self, C: np.ndarray, duration: float, regulariser: float) -> tuple[np.ndarray, _Candidates]:
        """The residual (P × m) of each row of C: attitude error [rad], weighted joint-limit excursions beyond
        :data:`LIMIT_BUFFER` inside the limits, the pointing penalty, regularised c. The pointing penalty is each cone's shortfall [rad] below
        :data:`POINTING_BUFFER_DEG` at every step time, over √steps, so that its sum of squares is the mean squared
        shortfall: unlike the worst sample alone, it changes smoothly as a violation spreads or shrinks, which
        Levenberg–Marquardt needs. Coefficients beyond :data:`COEFFICIENT_BOUND` are penalised like a joint-limit
        excursion (a smooth hinge, so that the finite differences stay meaningful at the bound)."""
        C = np.atleast_2d(C)
        found = self.evaluate(C, duration)
        hinge = np.radians(np.maximum(0.0, POINTING_BUFFER_DEG - found.margins))  # (P, G, cones)
        short = np.swapaxes(hinge, 1, 2).reshape(C.shape[0], -1) / np.sqrt(max(hinge.shape[1], 1))
        beyond = LIMIT_WEIGHT * np.maximum(0.0, np.abs(C) - COEFFICIENT_BOUND)
        parts = [
            found.errors,
            LIMIT_WEIGHT * np.maximum(0.0, found.gap + LIMIT_BUFFER),
            POINTING_WEIGHT * short,
            beyond,
        ]
        if regulariser:
            parts.append(regulariser * C)
        return np.concatenate(parts, axis=1), found

    def fit(
        self, c0: np.ndarray, duration: float, regulariser: float, good_enough: float, evaluations: int
    ) -> np.ndarray:
        """Levenberg–Marquardt from c0 with the Jacobian of one batch (forward differences, step :data:`SEARCH_STEP`);
        ends early (:class:`_Converged`) at an attitude error below ``good_enough`` [rad] with every limit met."""

        def residual(c: np.ndarray) -> np.ndarray:
            self.check_budget()
            rows, found = self.residual_rows(c, duration, regulariser)
            if found.met(0, good_enough):
                raise _Converged(c.copy())
            return rows[0]

        def jacobian(c: np.ndarray) -> np.ndarray:
            self.check_budget()
            steps = SEARCH_STEP * np.maximum(1.0, np.abs(c))
            rows, _ = self.residual_rows(np.vstack([c, c + np.diag(steps)]), duration, regulariser)
            return ((rows[1:] - rows[0]) / steps[:, None]).T

        try:
            return least_squares(
                residual,
                c0,
                jac=jacobian,
                method="lm",
                x_scale=1.0,
                xtol=STALL_TOLERANCE,
                ftol=STALL_TOLERANCE,
                gtol=1e-12,
                max_nfev=evaluations,
            ).x
        except _Converged as done:
            return done.coefficients

    def check_budget(self) -> None:
        """:class:`_OutOfTime` once the search has run :data:`SEARCH_BUDGET_S`."""
        if time.monotonic() - self.started > SEARCH_BUDGET_S:
            raise _OutOfTime()

    def ranked(
        self, starts: list[np.ndarray], count: int, duration: float, rng: np.random.Generator
    ) -> list[np.ndarray]:
        """``starts`` and the :data:`RANDOM_STARTS` best of :data:`SCREENED` seeded random coefficient vectors
        (normal, standard deviations :data:`SCREEN_SCALES` [rad] in turn), best first by the norm of their
        residual: one batch, where a start drawn at random would cost a whole least-squares run to judge. Large
        loops turn the base most, but only some keep the cones and the joint limits, which the ranking sees."""
        size = self.q_from.size * count
        scales = np.resize(np.asarray(SCREEN_SCALES, dtype=float), SCREENED)[:, None]
        C = np.vstack([np.array(starts).reshape(-1, size), rng.normal(size=(SCREENED, size)) * scales])
        score = np.concatenate(
            [
                np.linalg.norm(self.residual_rows(C[i : i + SCREEN_BATCH], duration, REGULARISER)[0], axis=1)
                for i in range(0, C.shape[0], SCREEN_BATCH)
            ]
        )
        fixed = len(starts)
        chosen = list(range(fixed)) + [fixed + i for i in np.argsort(score[fixed:])[:RANDOM_STARTS]]
        return [C[i] for i in sorted(chosen, key=lambda i: score[i])]

    def wraps(self, c0: np.ndarray, duration: float) -> list[float]:
        """Planar: the two targets θ_target + 2πk nearest to where c0 ends (the turn the other way round is the
        second); the rotation-vector residual would jump at ±π. Spatial: [None]."""
        if not self.planar:
            return [None]
        end = float(self.evaluate(c0, duration).theta[0])
        theta_t = 2.0 * np.arctan2(self.target[2], self.target[3])
        k = (end - theta_t) / (2.0 * np.pi)
        nearest = np.round(k)
        other = nearest + (1.0 if k > nearest else -1.0)
        return [theta_t + 2.0 * np.pi * nearest, theta_t + 2.0 * np.pi * other]

    def error(self, c: np.ndarray, duration: float) -> tuple[float, float]:
        """(attitude error [rad] at the accurate tolerances, excursion [rad]: the largest of the joint-limit
        excursions and of the pointing cones' shortfalls below 0) of coefficients c."""
        joints = self.joints(c, duration)
        solution = self.motion(joints)
        excess = np.concatenate([joint_limit_excess(self.follower, joints), self.shortfall(joints, solution, 0.0)])
        return float(np.linalg.norm(attitude_error(self.target, solution.y[:, -1], self.planar))), float(np.max(excess))

    def say(self, message: str) -> None:
        if self.progress is not None:
            self.progress(f"[{time.monotonic() - self.started:6.1f} s] {message}")

    def solve(
        self, duration: float, warm: np.ndarray | None = None, polish: bool = True
    ) -> tuple[np.ndarray, float, float]:
        """Coefficients (N×K) that meet the tolerance inside the joint limits (polished unless ``polish`` is
        False), or the best found, with its (attitude error, limit excursion). At :data:`SEARCH_BUDGET_S` the
        search stops with the best so far (``out_of_time`` is then set)."""
        n = self.q_from.size
        rng = np.random.default_rng(20070201)
        best: tuple[float, np.ndarray, float, float] | None = None
        for count in BASIS_COUNTS:
            starts = []
            if warm is not None and warm.shape[1] <= count:
                starts.append(_padded(warm, count))
            if best is not None:
                starts.append(_padded(best[1], count))
            starts.append(np.zeros(n * count))
            try:
                starts = self.ranked(starts, count, duration, rng)
            except _OutOfTime:
                self.out_of_time = True
                break
            try:
                runs = [(c0, wrap) for c0 in starts for wrap in self.wraps(c0, duration)]
            except _OutOfTime:
                runs = []
            for index, (c0, wrap) in enumerate(runs):
                self.wrap = wrap
                try:
                    c = self.fit(
                        c0, duration, REGULARISER, SEARCH_GOAL * self.tolerance, MAX_EVALUATIONS * (c0.size + 1)
                    )
                except _OutOfTime:
                    self.out_of_time = True
                    break
                finally:
                    self.wrap = None
                err, excess = self.error(c, duration)
                self.say(
                    f"{count} coefficients per joint, start {index + 1}/{len(runs)}: attitude error "
                    f"{np.degrees(err):.4g}°, {'limit' if self.pointed else 'joint-limit'} excursion {excess:.3g} rad"
                )
                score = err + LIMIT_WEIGHT * excess
                if best is None or score < best[0]:
                    best = (score, c.reshape(n, count), err, excess)
                if err <= self.tolerance and excess == 0.0:
                    c, err = self.refine(c, duration, err)
                    return (
                        self.polish(c.reshape(n, count), duration, err)
                        if polish
                        else (c.reshape(n, count), err, excess)
                    )
            if self.out_of_time or not runs:
                self.out_of_time = True
                break
        if best is None:  # out of time before the first run ended: c = 0, checked
            c = np.zeros((n, BASIS_COUNTS[0]))
            err, excess = self.error(c, duration)
            return c, err, excess
        return best[1], best[2], best[3]

    def refine(self, c: np.ndarray, duration: float, err: float) -> tuple[np.ndarray, float]:
        """(c, its attitude error [rad]) after one more least-squares run from c without the regulariser, to
        :data:`REFINE_GOAL` on the fixed-step integrator, with the limits' penalties: the regulariser's pull,
        and the limits near which a search's answer often lies, would stop the polish's unconstrained steps.
        The run's answer is kept only if, at the accurate tolerances, it is inside every limit and closer."""
        try:
            trial = self.fit(c.ravel(), duration, 0.0, REFINE_GOAL, REFINE_EVALUATIONS * (c.size + 1))
        except _OutOfTime:
            self.out_of_time = True
            return c, err
        trial_err, trial_excess = self.error(trial, duration)
        if trial_excess > 0.0 or trial_err >= err:
            return c, err
        self.say(f"refined without the regulariser: attitude error {np.degrees(trial_err):.3g}°")
        return trial.reshape(c.shape), trial_err

    def polish(self, c: np.ndarray, duration: float, err: float) -> tuple[np.ndarray, float, float]:
        """Gauss–Newton minimum-norm steps, c ← c − J⁺ e, without the regulariser, until the attitude error at the
        accurate tolerances is about :data:`POLISH_GOAL`: e by the accurate integrator, J by forward differences of
        the fixed-step one (one batch; its error is far below the step's). A cone margin or joint angle within its
        buffer of its limit is held where it is to first order (its gradient row, right-hand side 0, joins J). A step that leaves the joint limits or
        the cones, or does not lower the error, is halved up to :data:`POLISH_HALVINGS` times, then ends it, keeping
        the last good c."""
        c = c.ravel().copy()
        count = c.size // self.q_from.size
        for _ in range(POLISH_ITERATIONS):
            if err <= POLISH_GOAL:
                break
            e0 = self.attitude_residual(c, duration)
            steps = POLISH_STEP * np.maximum(1.0, np.abs(c))
            found = self.evaluate(np.vstack([c, c + np.diag(steps)]), duration)
            J = ((found.errors[1:] - found.errors[0]) / steps[:, None]).T
            held = _active_rows(found, steps)
            step = np.linalg.pinv(np.vstack([J, held])) @ np.concatenate([e0, np.zeros(held.shape[0])])
            for _ in range(POLISH_HALVINGS + 1):
                trial = c - step
                trial_err, trial_excess = self.error(trial, duration)
                if trial_excess == 0.0 and trial_err < err:
                    break
                step = 0.5 * step
            else:
                break
            c, err = trial, trial_err
        self.say(f"polished at the accurate tolerances: attitude error {np.degrees(err):.3g}°")
        return c.reshape(self.q_from.size, count), err, 0.0

    def attitude_residual(self, c: np.ndarray, duration: float) -> np.ndarray:
        return attitude_error(self.target, self.end_attitude(self.joints(c, duration)), self.planar)


# -- the full state, torques and checks ------------------------------------------------------------------------


def sample_motion(
    follower: PathFollower, joints: RestToRestTrajectory, quaternion: np.ndarray, h_cm: np.ndarray, samples: int
) -> tuple[Trajectory, np.ndarray, float, float]:
    """(trajectory, joint torques K×N, largest base wrench, momentum drift) of the manoeuvre on ``samples`` times.

    The free-floating state at each time: base position for the CM at the origin, base linear velocity for zero
    linear momentum, base angular velocity of eq (1), base acceleration from momentum conservation given q̈
    (:func:`~ffsr_pin.analysis.dynamics.constrained_acceleration`); then RNEA (:func:`~ffsr_pin.analysis.dynamics.inverse_dynamics`).
    """
    robot = follower.robot
    model = space_model(robot.model)
    data = model.createData()
    solution = integrate_attitude(follower, joints, quaternion, h_cm, dense=True)
    times = np.linspace(0.0, joints.duration, samples)
    qs, qdots, qddots = joints.position(times), joints.velocity(times), joints.acceleration(times)
    quats = solution.sol(times).T
    quats /= np.linalg.norm(quats, axis=1)[:, None]
    omegas, ee = np.empty((samples, 3)), np.empty((samples, 3))
    configurations, velocities, accelerations = (
        np.empty((samples, model.nq)),
        np.empty((samples, model.nv)),
        np.empty((samples, model.nv)),
    )
    drift = 0.0
    for k in range(samples):
        omegas[k] = base_angular_velocity(follower, qs[k], qdots[k], att.rotation_matrix(quats[k]), h_cm)
        q = robot.pinocchio_configuration(qs[k], quats[k], robot.base_position_for_fixed_cm(qs[k], quats[k]))
        v = np.concatenate([np.zeros(3), omegas[k], qdots[k]])
        v[:3] = base_linear_velocity(model, data, q, v)  # zero linear momentum
        accelerations[k] = constrained_acceleration(model, data, robot.ee_frame_id, q, v, np.zeros(3), [], qddots[k])
        configurations[k], velocities[k] = q, v
        ee[k] = follower.ee_inertial(qs[k], quats[k])
        h = np.array(pin.computeCentroidalMomentum(model, data, q, v).angular)
        expected = np.asarray(h_cm, dtype=float)
        if robot.planar:
            h, expected = h[2:], expected[2:]
        drift = max(drift, float(np.linalg.norm(h - expected)))
    trajectory = Trajectory(
        times=times,
        fractions=times / joints.duration,
        joint_angles=qs,
        joint_rates=qdots,
        joint_accelerations=qddots,
        quaternions=quats,
        base_angular_velocity=omegas,
        ee=ee,
        configurations=configurations,
        velocities=velocities,
        accelerations=accelerations,
    )
    forces = inverse_dynamics(model, trajectory)
    return trajectory, forces[:, ARM_V].copy(), float(np.max(np.abs(forces[:, :6]))), drift


def _peaks(
    follower: PathFollower, joints: RestToRestTrajectory, quaternion: np.ndarray, h_cm: np.ndarray, samples: int
) -> tuple[float, float]:
    """(largest |q̇| [rad/s], largest |τ| [N m]) of the manoeuvre."""
    trajectory, torques, _, _ = sample_motion(follower, joints, quaternion, h_cm, samples)
    return float(np.max(np.abs(trajectory.joint_rates))), float(np.max(np.abs(torques)))


def _limit_duration(
    duration: float, rate: float, torque: float, max_rate: float | None, max_torque: float | None
) -> float:
    """The shortest duration [s] that meets the limits, by the 1/T (rates) and 1/T² (torques) scalings."""
    needed = []
    if max_rate is not None:
        needed.append(duration * rate / max_rate)
    if max_torque is not None:
        needed.append(duration * np.sqrt(torque / max_torque))
    return float(max(needed))


# -- the manoeuvre ---------------------------------------------------------------------------------------------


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


def plan_reorientation(
    problem,
    quaternion: np.ndarray,
    target: np.ndarray,
    tolerance_deg: float,
    from_q: np.ndarray | None = None,
    max_rate: float | None = None,
    max_torque: float | None = None,
    duration: float | None = None,
    samples: int = DEFAULT_SAMPLES,
    progress: Callable[[str], None] | None = None,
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
    """
    started = time.monotonic()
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
    check_pointing(follower, quaternion, "the start attitude")
    check_pointing(follower, target, "the target attitude")
    q_end = problem.start_joint_angles(target)
    search = _Search(follower, q_from, q_end, quaternion, target, h_cm, np.radians(tolerance_deg), progress)
    limited = max_rate is not None or max_torque is not None
    T = float(duration if duration is not None else problem.path.duration)
    zero_momentum = not np.any(h_cm)
    replan = not zero_momentum and limited and duration is None  # the drift depends on T: plan again at each new T
    check_drift(follower, q_from, quaternion, h_cm, T)
    c, err, excess = search.solve(T, polish=not replan)
    if replan:
        for _ in range(DURATION_ROUNDS):
            rate, torque = _peaks(follower, search.joints(c, T), quaternion, h_cm, samples)
            if (max_rate is None or rate <= LIMIT_SLACK * max_rate) and (
                max_torque is None or torque <= LIMIT_SLACK * max_torque
            ):
                break
            T = DURATION_OVERSHOOT * _limit_duration(T, rate, torque, max_rate, max_torque)
            check_drift(follower, q_from, quaternion, h_cm, T)
            search.say(f"duration {T:.6g} s for the limits; planning again (the momentum's drift depends on it)")
            c, err, excess = search.solve(T, warm=c, polish=False)
        if err <= search.tolerance and excess == 0.0:
            c, err, excess = search.polish(c, T, err)
    _raise_if_missed(err, excess, tolerance_deg, c, search, T)
    joints = search.joints(c, T)
    if zero_momentum and limited and duration is None:
        rate, torque = _peaks(follower, joints, quaternion, h_cm, samples)
        joints = joints.with_duration(_limit_duration(T, rate, torque, max_rate, max_torque) * (1.0 + 1e-9))
    trajectory, torques, wrench, drift = sample_motion(follower, joints, quaternion, h_cm, samples)
    _raise_if_over(trajectory, torques, max_rate, max_torque, joints.duration, duration is not None)
    margins = follower.pointing_margins(trajectory.quaternions)
    _raise_if_outside(follower, margins, trajectory.fractions)
    end_quaternion = trajectory.quaternions[-1]
    if np.dot(end_quaternion, target) < 0.0:
        end_quaternion = -end_quaternion
    fraction = follower.check_on_path(q_end, end_quaternion)
    then = follower.follow(q_end, end_quaternion, start_fraction=fraction)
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
        limits={"max_rate": max_rate, "max_torque": max_torque},
        pointing=pointing_summary(follower.pointing, margins, trajectory.fractions),
        pointing_margins=margins,
    )


def check_pointing(follower: PathFollower, quaternion: np.ndarray, what: str) -> None:
    """An InputValueError (option ``target``) naming the first pointing cone that ``quaternion`` breaks."""
    margins = follower.pointing_margins(np.asarray(quaternion, dtype=float)[None, :])[0]
    for constraint, margin in zip(follower.pointing, margins):
        if margin < 0.0:
            raise InputValueError(
                f"{what} {np.round(quaternion, 4).tolist()} is outside the pointing limit {constraint.describe()} (by {-margin:.3g}°); "
                "an arm-only manoeuvre must keep every cone all the way, so choose an attitude inside it",
                option="target",
            )


def _raise_if_outside(follower: PathFollower, margins: np.ndarray, fractions: np.ndarray, stopped: str = "") -> None:
    """ManoeuvreNotFound naming the first cone whose margin [deg] falls below 0 on the sampled manoeuvre."""
    for c, constraint in enumerate(follower.pointing):
        k = int(np.argmin(margins[:, c]))
        if margins[k, c] < 0.0:
            raise ManoeuvreNotFound(
                f"no arm-only manoeuvre found inside the pointing limit {constraint.describe()}{stopped}: the best leaves it by "
                f"{-margins[k, c]:.3g}° at {fractions[k]:.3f} of the way; widen the cone or choose a nearer target",
                option="target",
            )


def _raise_if_missed(
    err: float, excess: float, tolerance_deg: float, c: np.ndarray, search: _Search, duration: float
) -> None:
    stopped = f" (the search stopped at its {SEARCH_BUDGET_S:g} s budget)" if search.out_of_time else ""
    if excess > 0.0 and search.pointed:
        joints = search.joints(c, duration)
        solution = search.motion(joints)
        margins = pointing_margins_along(search.follower, solution, duration)
        if np.any(margins < 0.0):
            _raise_if_outside(search.follower, margins, np.linspace(0.0, 1.0, margins.shape[0]), stopped)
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


def _raise_if_over(
    trajectory: Trajectory,
    torques: np.ndarray,
    max_rate: float | None,
    max_torque: float | None,
    duration: float,
    fixed: bool,
) -> None:
    rate, torque = float(np.max(np.abs(trajectory.joint_rates))), float(np.max(np.abs(torques)))
    how = "give a longer duration" if fixed else "the search could not meet it"
    if max_rate is not None and rate > max_rate * (1.0 + 1e-6):
        raise ManoeuvreNotFound(
            f"the joint-rate limit binds: the manoeuvre in {duration:.6g} s needs |q̇| up to {rate:.4g} rad/s > {max_rate:g} rad/s; "
            f"raise the max rate or {how}",
            option="limits",
        )
    if max_torque is not None and torque > max_torque * (1.0 + 1e-6):
        raise ManoeuvreNotFound(
            f"the joint-torque limit binds: the manoeuvre in {duration:.6g} s needs |τ| up to {torque:.4g} N m > {max_torque:g} N m; "
            f"raise the max torque or {how}",
            option="limits",
        )


def recommended_target(recommended: Recommended | None, problem: Problem) -> tuple[np.ndarray, float | None]:
    """(the plan's recommended start attitude, its robustness radius [deg] or None), from the plan's
    ``recommended`` (:attr:`ffsr_pin.planners.base.Plan.recommended`, which the caller computed)."""
    if recommended is None:
        cones = problem.follower.pointing
        under = f" under the pointing limits ({'; '.join(c.describe() for c in cones)})" if cones else ""
        raise ManoeuvreNotFound(
            f"the plan recommends no start (no admissible initial attitude was found{under}); give the target attitude",
            option="target",
        )
    planar = recommended.theta0_deg is not None  # a planar recommendation is a unit quaternion by construction
    target = recommended.quaternion if planar else att.check_quaternion(recommended.quaternion)
    return target, recommended.robustness_deg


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
    recommended: Recommended | None = None,
) -> ReorientResult:
    """``ffsr reorient``'s defaults, then :func:`plan_reorientation`.

    The start attitude: ``from_theta0_deg`` [deg] (planar) or ``from_quaternion``, else the configuration's
    ``initial``. The target: ``to_theta0_deg`` or ``to_quaternion``, else ``recommended``, the plan's recommended
    start (the caller plans: ``ffsr_pin.planners.plan(problem).recommended``), whose robustness radius sets the
    default tolerance (:func:`default_tolerance_deg`; 1° for a given target).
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
    )
