"""The berthing checked by the accurate follower: the same motion from eq (8) with the stack's h ≠ 0.

A berthing (:mod:`ffsr_pin.capture.berthing`) is computed from the base-frame task: the joints by the arm's
fixed-base inverse kinematics, the base by the stack's conserved momentum. The end-effector then traces an
inertial path. Seen from the stack's CM, which drifts uniformly at p / M, that path is an ordinary one of the
toolkit's inertial frame (origin at the system CM, zero linear momentum), with the stack's angular momentum h about
its CM: the problem the accurate follower solves (:class:`~ffsr_pin.follow.accurate.PathFollower`, eqs 8–9 with
h_CM ≠ 0, integrated in time, with its DS and margin events). Followed from the berthing's start, it must give the
berthing's joint motion and base attitude: one formulation against the other.

The trace is :class:`TracePath`: the end-effector's positions, velocities and accelerations at the berthing's
samples (Pinocchio's frame velocity and classical acceleration on the stack), joined by a quintic Hermite in time
(scipy's ``BPoly.from_derivatives``), with σ = t / T. It does not start at rest (the stack turns), which is why it
is not a :class:`~ffsr_pin.paths.moving.MovingPath`.

For a square arm (as many joints as task rows) the motion along a path is unique, so the two must agree. A
redundant arm's follower resolves its self-motion with its own (generalized) Jacobian and the base-frame task with
the arm's: the two motions differ in the null space, and the check does not apply (:func:`follower_check` gives
None).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.interpolate import BPoly

from ffsr_pin.model.robot import ARM_Q, FreeFloatingRobot
from ffsr_pin.paths.base import Path


@dataclass(frozen=True)
class LinearTimeLaw:
    """σ = t / T (the trace is parametrised by time itself)."""

    duration: float

    def fraction(self, t):
        return np.clip(np.asarray(t, dtype=float) / self.duration, 0.0, 1.0)

    def rate(self, t):
        return np.full(np.shape(t), 1.0 / self.duration) if np.ndim(t) else 1.0 / self.duration

    def acceleration(self, t):
        return np.zeros(np.shape(t)) if np.ndim(t) else 0.0

    def time(self, sigma):
        return np.clip(np.asarray(sigma, dtype=float), 0.0, 1.0) * self.duration


class TracePath(Path):
    """A path through samples (times (K,) from 0 [s], positions, velocities, accelerations (K, d)) in time: a
    quintic Hermite r(t), p(σ) = r(σ T) (module doc)."""

    kind = "trace"

    def __init__(self, times, positions, velocities, accelerations) -> None:
        times = np.asarray(times, dtype=float)
        self.duration = float(times[-1])
        self.dimension = int(np.shape(positions)[1])
        data = np.stack([positions, velocities, accelerations], axis=1)  # (K, 3, d)
        self._r = BPoly.from_derivatives(times, data)
        self._law = LinearTimeLaw(self.duration)

    @property
    def time_law(self) -> LinearTimeLaw:
        return self._law

    def _at(self, sigma, order: int) -> np.ndarray:
        t = np.clip(np.asarray(sigma, dtype=float), 0.0, 1.0) * self.duration
        return self._r(t, nu=order) * self.duration**order

    def position(self, sigma):
        return self._at(sigma, 0)

    def tangent(self, sigma):
        return self._at(sigma, 1)

    def second_derivative(self, sigma):
        return self._at(sigma, 2)


@dataclass(frozen=True)
class FollowerCheck:
    """The follower along the berthing's trace: its verdict (``admissible``, ``min_abs_measure``, ``stop_reason``)
    and how far its motion is from the berthing's (``joint_deviation`` [rad], largest over its steps;
    ``attitude_deviation_deg`` at the end)."""

    admissible: bool
    min_abs_measure: float
    stop_reason: str
    joint_deviation: float
    attitude_deviation_deg: float

    def to_json(self) -> dict:
        return {
            "admissible": self.admissible,
            "min_abs_measure": self.min_abs_measure,
            "stop_reason": str(self.stop_reason),
            "joint_deviation": self.joint_deviation,
            "attitude_deviation_deg": self.attitude_deviation_deg,
        }


def inertial_trace(stack: FreeFloatingRobot, motion) -> TracePath:
    """The end-effector's path relative to the stack's CM along ``motion`` (a braking-type result of the stack)."""
    model, data, frame = stack.model, stack.model.createData(), stack.ee_frame_id
    d = stack.task_dimension
    positions, velocities, accelerations = [], [], []
    for q, v, a in zip(motion.configurations, motion.velocities, motion.accelerations):
        centre = pin.centerOfMass(model, data, q, v, a)  # also the kinematics of q, v, a
        pin.updateFramePlacements(model, data)
        positions.append((data.oMf[frame].translation - centre)[:d])
        velocity = pin.getFrameVelocity(model, data, frame, pin.LOCAL_WORLD_ALIGNED).linear - data.vcom[0]
        velocities.append(velocity[:d])
        acceleration = pin.getFrameClassicalAcceleration(model, data, frame, pin.LOCAL_WORLD_ALIGNED).linear
        accelerations.append((acceleration - data.acom[0])[:d])
    return TracePath(motion.times, np.array(positions), np.array(velocities), np.array(accelerations))


def follower_check(stack: FreeFloatingRobot, berth, measure: str, margin: float) -> FollowerCheck | None:
    """Follow the ``berth``'s inertial trace with the accurate follower (eq 8, h = the stack's) on the stack from
    the berthing's start, and compare (module doc); None for a redundant arm."""
    from ffsr_pin.follow.accurate import PathFollower
    from ffsr_pin.model import attitude as att

    rows = stack.task_dimension
    if stack.dof != rows:
        return None
    motion = berth.motion
    follower = PathFollower(
        stack, inertial_trace(stack, motion), measure=measure, margin=margin, h_cm=motion.momentum.angular
    )
    start = motion.configurations[0]
    result = follower.follow(start[ARM_Q], start[3:7])
    planned = np.array([berth.joint_law(float(t)) for t in result.times])
    deviation = float(np.abs(result.joint_angles - planned).max())
    turn = att.rotation_matrix(result.end.quaternion).T @ att.rotation_matrix(motion.configurations[-1, 3:7])
    attitude = float(np.degrees(np.linalg.norm(pin.log3(turn))))
    return FollowerCheck(result.admissible, result.min_abs_measure, result.stop_reason, deviation, attitude)


__all__ = ["FollowerCheck", "LinearTimeLaw", "TracePath", "follower_check", "inertial_trace"]
