"""Eqs (1) and (9) along a joint trajectory: the base's rate and attitude during an arm-only manoeuvre.

With thrusters and reaction wheels off, the angular momentum is conserved, h_CM = R0 (⁰D ⁰ω0 + ⁰D_q q̇) (eq 1), so

    ⁰ω0 = ⁰D⁻¹ (R0ᵀ h_CM − ⁰D_q q̇)        (base frame [rad/s]; planar: about z only)

and the attitude is the integral of eq (9) with that rate, here by ``solve_ivp`` at the accurate follower's
tolerances (:data:`~ffsr_pin.follow.accurate.ACCURATE`), as is every reported number; the search's fast twin is
:mod:`~ffsr_pin.manoeuvre.batched_attitude`. Also what a manoeuvre is measured by: the attitude error, the joint-limit
excess and the pointing cones' margins along it, and the refusal of a manoeuvre during which h_CM alone would spin
the base too often.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp

from ffsr_pin.errors import FfsrError, ManoeuvreNotFound
from ffsr_pin.follow.accurate import ACCURATE, PathFollower
from ffsr_pin.manoeuvre.trajectory import JointTrajectory
from ffsr_pin.model import attitude as att
from ffsr_pin.model.linalg import solve_small
from ffsr_pin.model.robot import ARM_Q, ARM_V, beyond_joint_limits

LIMIT_SAMPLES = 201
"""Times at which the joint limits are checked during the search (the result is checked on its full grid)."""
MAX_DRIFT_TURNS = 100.0
"""Turns of the base that h_CM ≠ 0 alone may cause during a manoeuvre (its rate at the start times T): a longer
manoeuvre is refused before it is integrated (the search's fixed steps cannot follow a few turns, let alone this)."""
ATTITUDE_EVALUATIONS = 50_000
"""Right-hand sides of eq (9) one accurate integration may take (a manoeuvre takes a few thousand; 100 turns of
drift about 20,000): more is refused, not waited for."""


class _TooManyTurns(Exception):
    """Raised inside eq (9)'s right-hand side once an integration has used :data:`ATTITUDE_EVALUATIONS`."""


def base_angular_velocity(
    follower: PathFollower, joint_angles: np.ndarray, joint_rates: np.ndarray, R0: np.ndarray, h_cm: np.ndarray
) -> np.ndarray:
    """⁰ω0 [rad/s] (base frame, 3 entries) from eq (1): ⁰D⁻¹ (R0ᵀ h_CM − ⁰D_q q̇); planar: about z only. The terms
    are the follower's, kept for its next call at the same q (:meth:`~ffsr_pin.follow.accurate.PathFollower.terms`)."""
    mm = follower.mm
    terms = follower.terms(joint_angles)
    omega = np.zeros(3)
    omega[mm.w_cols] = terms.D_inverse @ ((R0.T @ h_cm)[mm.h_rows] - terms.Dq @ joint_rates)
    return omega


class BaseRate:
    """⁰ω0 of eq (1) along an integration, from Pinocchio's centroidal map alone: ⁰D and ⁰D_q are the angular rows
    of A_g at the identity base attitude (as in :meth:`~ffsr_pin.model.momentum.MomentumModel.full_terms`, which also
    computes the end-effector terms that eq (9) does not need). Own Pinocchio data; planar: about z only."""

    def __init__(self, follower: PathFollower) -> None:
        robot, mm = follower.robot, follower.mm
        self.model = robot.model
        self.data = self.model.createData()
        self.configuration = robot.pinocchio_configuration(np.zeros(robot.dof), np.array([0.0, 0.0, 0.0, 1.0]))
        self.h_rows, self.w_cols = mm.h_rows, mm.w_cols

    def terms(self, joint_angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(⁰D, ⁰D_q) at ``joint_angles`` [rad]: the rows of the base's rotation (planar: 1 × 1 and 1 × N)."""
        self.configuration[ARM_Q] = joint_angles
        angular = pin.computeCentroidalMap(self.model, self.data, self.configuration)[3:][self.h_rows]
        return angular[:, 3:6][:, self.w_cols], angular[:, ARM_V]

    def __call__(
        self, joint_angles: np.ndarray, joint_rates: np.ndarray, R0: np.ndarray, h_cm: np.ndarray
    ) -> np.ndarray:
        D, Dq = self.terms(joint_angles)
        omega = np.zeros(3)
        omega[self.w_cols] = solve_small(D, (R0.T @ h_cm)[self.h_rows] - Dq @ joint_rates)
        return omega


def integrate_attitude(
    follower: PathFollower,
    joints: JointTrajectory,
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
    base_rate = BaseRate(follower)

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        calls[0] += 1
        if calls[0] > ATTITUDE_EVALUATIONS:
            raise _TooManyTurns()
        quat = y / math.sqrt(y @ y)
        q, qdot = joints.state(t)
        return att.quaternion_rate(quat, base_rate(q, qdot, att.rotation_matrix(quat) if spinning else identity, h_cm))

    options = ACCURATE if tolerances is None else tolerances
    start = att.normalised(np.asarray(quaternion, dtype=float))
    try:
        solution = solve_ivp(rhs, (0.0, joints.duration), start, dense_output=dense, **options)
    except _TooManyTurns:
        why = f"eq (9) needed more than {ATTITUDE_EVALUATIONS} evaluations"
        q0 = joints.state(0.0)[0]
        if spinning and drift_turns(follower, q0, start, h_cm, joints.duration) >= 1.0:
            raise AttitudeTooCostly(_too_long(follower, q0, start, h_cm, joints.duration, why)) from None
        rate = float(np.max(np.abs(joints.velocity(np.linspace(0.0, joints.duration, LIMIT_SAMPLES)))))
        raise AttitudeTooCostly(
            ManoeuvreNotFound(
                f"a manoeuvre whose joints move at up to {rate:.3g} rad/s in {joints.duration:.4g} s cannot be "
                f"integrated: {why}; choose a nearer target or a longer duration",
                option="limits",
            )
        ) from None
    if solution.status != 0:
        raise FfsrError(f"integration of eq (9) along the manoeuvre failed: {solution.message}")
    return solution


class AttitudeTooCostly(ManoeuvreNotFound):
    """An accurate integration of eq (9) took more than :data:`ATTITUDE_EVALUATIONS` right-hand sides: the
    momentum spins the base too often (the message says so), or the joints move too fast. The search scores such a
    candidate as failed instead of stopping."""

    def __init__(self, cause: ManoeuvreNotFound) -> None:
        super().__init__(str(cause), option=cause.option)


def drift_turns(
    follower: PathFollower, q: np.ndarray, quaternion: np.ndarray, h_cm: np.ndarray, duration: float
) -> float:
    """The turns of the base that h_CM alone causes in ``duration`` [s], at its rate with the joints at rest at q."""
    drift = float(
        np.linalg.norm(base_angular_velocity(follower, q, np.zeros_like(q), att.rotation_matrix(quaternion), h_cm))
    )
    return drift * duration / (2.0 * np.pi)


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
    if drift_turns(follower, q, quaternion, h_cm, duration) > MAX_DRIFT_TURNS:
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


def joint_limit_excess(follower: PathFollower, joints: JointTrajectory, samples: int = LIMIT_SAMPLES) -> np.ndarray:
    """Per joint, the largest excursion [rad] beyond the URDF's limits over ``samples`` times (0 inside)."""
    q = joints.position(np.linspace(0.0, joints.duration, samples))
    return np.maximum(0.0, np.max(beyond_joint_limits(follower.robot.model, q), axis=0))
