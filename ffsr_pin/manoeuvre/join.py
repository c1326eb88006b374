"""Joining the phases of a timeline so that q, q̇ and q̈, and with them the joint torques of eq (3), are continuous.

A phase that hands over to a path (a reorientation before it; a grasp's aftermath) must end in the state the path
starts from, rates included. With h_CM = 0 a rest-to-rest path starts at rest. Under h_CM ≠ 0 it does not: the base
keeps turning, and holding the end-effector still at A takes joint motion, q̇_A ≠ 0 and q̈_A ≠ 0 (eq 8 and its
derivative, :func:`~ffsr_pin.dynamics.trajectory.path_state`). Ending at rest there gives a replay that leaves the
path (0.47 m on Example 1 with h_CM = [0, 0, 5] N m s), however exact each phase is on its own.

- :func:`path_start_state`: (q_A, q̇_A, q̈_A) of the path at a given base attitude, on the configured IK branch;
- :func:`join_trajectories`: two sampled phases on one time axis, the join sample once;
- :func:`join_jumps`: the largest jumps of q, q̇ and τ across a join, to check the continuity.

The attitude a phase reaches depends on the state it ends in, which depends on that attitude: the planner finds the
fixed point (:func:`~ffsr_pin.manoeuvre.planner.anchor_end`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.dynamics.state import Trajectory
from ffsr_pin.dynamics.trajectory import path_state
from ffsr_pin.manoeuvre.trajectory import EndState
from ffsr_pin.model import attitude as att

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem


def path_start_state(problem: Problem, quaternion: np.ndarray) -> EndState:
    """The joint state (q_A [rad], q̇_A [rad/s], q̈_A [rad/s²]) in which the path starts at base attitude
    ``quaternion``: q_A on the configured IK branch at the path start, the rates of eq (8) and their derivative at
    t = 0 (zero when h_CM = 0, since the time law starts at rest)."""
    follower = problem.follower
    quaternion = att.normalised(np.asarray(quaternion, dtype=float))
    q = np.asarray(problem.start_joint_angles(quaternion), dtype=float)
    if not np.any(follower.h_cm):
        return EndState.at_rest(q)
    orientation = follower.orientation_profile(q, quaternion, 0.0)
    state = path_state(follower, 0.0, q, quaternion, orientation)
    return EndState(q, state.joint_rates.copy(), state.joint_accelerations)


def join_trajectories(first: Trajectory, second: Trajectory, offset: float) -> Trajectory:
    """``first`` then ``second`` shifted by ``offset`` [s], without ``second``'s first sample (``first``'s last);
    ``second``'s quaternions are put in ``first``'s hemisphere (q and −q are one attitude)."""
    sign = 1.0 if float(first.quaternions[-1] @ second.quaternions[0]) >= 0.0 else -1.0
    configurations = second.configurations.copy()
    configurations[:, 3:7] *= sign

    def cat(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.concatenate([a, b[1:]])

    return Trajectory(
        times=cat(first.times, second.times + offset),
        fractions=cat(np.zeros_like(first.times), second.fractions),
        joint_angles=cat(first.joint_angles, second.joint_angles),
        joint_rates=cat(first.joint_rates, second.joint_rates),
        joint_accelerations=cat(first.joint_accelerations, second.joint_accelerations),
        quaternions=cat(first.quaternions, sign * second.quaternions),
        base_angular_velocity=cat(first.base_angular_velocity, second.base_angular_velocity),
        ee=cat(first.ee, second.ee),
        configurations=cat(first.configurations, configurations),
        velocities=cat(first.velocities, second.velocities),
        accelerations=cat(first.accelerations, second.accelerations),
    )


@dataclass(frozen=True)
class JoinJumps:
    """The largest jumps across a join, between the last sample of one phase and the first of the next: joint
    angles ``q`` [rad], rates ``qdot`` [rad/s], accelerations ``qddot`` [rad/s²], torques ``tau`` [N m], base
    attitude ``attitude_deg`` [deg]."""

    q: float
    qdot: float
    qddot: float
    tau: float
    attitude_deg: float

    def to_json(self) -> dict:
        return {
            "q_rad": self.q,
            "qdot_rad_s": self.qdot,
            "qddot_rad_s2": self.qddot,
            "tau_Nm": self.tau,
            "attitude_deg": self.attitude_deg,
        }


def join_jumps(
    first: Trajectory, first_torques: np.ndarray, second: Trajectory, second_torques: np.ndarray
) -> JoinJumps:
    """:class:`JoinJumps` of ``first``'s end against ``second``'s start (each phase sampled on its own)."""

    def jump(a: np.ndarray, b: np.ndarray) -> float:
        return float(np.max(np.abs(a[-1] - b[0])))

    return JoinJumps(
        q=jump(first.joint_angles, second.joint_angles),
        qdot=jump(first.joint_rates, second.joint_rates),
        qddot=jump(first.joint_accelerations, second.joint_accelerations),
        tau=jump(first_torques, second_torques),
        attitude_deg=float(np.degrees(att.same_attitude_distance(first.quaternions[-1], second.quaternions[0]))),
    )
