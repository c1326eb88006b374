"""The whole timeline of a capture on one time axis: (the reorientation,) the approach, the contact, the braking.

Times are the target's clock [s] from now. The approach ends at the grasp time T + track_s with the chaser's state
before the impact; the braking starts at the same instant with the state after it, so the timeline has two rows at
exactly that time (the velocities jump there, the configuration does not) and ends with the joints at rest. Each
row carries the target's pose (its CM and attitude ``[e1, e2, e3, n]``, inertial frame): its free motion up to the
grasp, then where the stack carries it. A berthing (``capture.berth``) follows the braking from its last sample.

:func:`replay_timeline` checks the whole of it in forward dynamics: the approach's joint torques (eq 3) through
``pin.aba`` on the chaser, the contact's impulse on the replayed state (``impulseDynamics``, on the chaser–target
model), then the braking torques through ``pin.aba`` on the stack, the end-effector compared with the plan's at
every sample (:func:`~ffsr_pin.capture.after.replay_capture`, the capture helper's).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from typing import TextIO

import numpy as np

from ffsr_pin.capture.locked import frame_poses
from ffsr_pin.model.robot import ARM_Q, ARM_V

PHASES = ("reorient", "approach", "braking", "berth")


@dataclass
class Timeline:
    """Rows at ``times`` [s]: q, q̇, q̈ [rad, rad/s, rad/s²] (K×N), the base's quaternion (K×4) and ⁰ω0 [rad/s]
    (K×3, base frame), τ [N m] (K×N), the end-effector [m] (K×3), the target's CM [m] (K×3) and attitude (K×4),
    and each row's ``phase``."""

    times: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    qddot: np.ndarray
    quaternion: np.ndarray
    omega0: np.ndarray
    tau: np.ndarray
    ee: np.ndarray
    target_position: np.ndarray
    target_quaternion: np.ndarray
    phase: np.ndarray
    configurations: np.ndarray
    """The chaser's Pinocchio configurations (K×nq: base pose and joints), for an animation; not in the CSV."""

    def write_csv(self, stream: TextIO) -> None:
        """The columns of the torques CSV (``ffsr torques``), then ``target_x`` … ``target_n`` and ``phase``."""
        n = self.q.shape[1]
        header = (
            ["time_s"]
            + [f"q{i + 1}_rad" for i in range(n)]
            + [f"qdot{i + 1}_rad_s" for i in range(n)]
            + [f"qddot{i + 1}_rad_s2" for i in range(n)]
            + ["e1", "e2", "e3", "n"]
            + ["omega0_x_rad_s", "omega0_y_rad_s", "omega0_z_rad_s"]
            + [f"tau{i + 1}_Nm" for i in range(n)]
            + ["ee_x_m", "ee_y_m", "ee_z_m"]
            + ["target_x", "target_y", "target_z", "target_e1", "target_e2", "target_e3", "target_n", "phase"]
        )
        columns = [self.times, self.q, self.qdot, self.qddot, self.quaternion, self.omega0, self.tau, self.ee]
        rows = np.column_stack(columns + [self.target_position, self.target_quaternion])
        writer = csv.writer(stream)
        writer.writerow(header)
        for row, phase in zip(rows, self.phase):
            writer.writerow([repr(float(x)) for x in row] + [phase])


def _target_pose(motion, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    state = motion.state(np.asarray(times, dtype=float))
    return state.position, state.quaternion


def _phase(trajectory, torques, offset: float, motion, name: str) -> Timeline:
    """One phase from a :class:`~ffsr_pin.dynamics.Trajectory` and its torques, from ``offset`` [s]."""
    times = trajectory.times + offset
    position, quaternion = _target_pose(motion, times)
    return Timeline(
        times=times,
        q=trajectory.joint_angles,
        qdot=trajectory.joint_rates,
        qddot=trajectory.joint_accelerations,
        quaternion=trajectory.quaternions,
        omega0=trajectory.base_angular_velocity,
        tau=torques,
        ee=trajectory.ee,
        target_position=position,
        target_quaternion=quaternion,
        phase=np.full(times.size, name),
        configurations=trajectory.configurations,
    )


def _on_stack(after, motion, start: float, name: str) -> Timeline:
    """A phase of the stack (the braking, or the berthing: a :class:`~ffsr_pin.capture.braking.BrakingResult`) from
    ``start`` [s]; the target's pose from the stack (it is fixed on the end-effector now, no longer free)."""
    stack = after.stack
    position, quaternion = frame_poses(
        stack.model, stack.model.getFrameId(after.two_body.spec.name), motion.configurations
    )
    return Timeline(
        times=start + motion.times,
        q=motion.configurations[:, ARM_Q],
        qdot=motion.velocities[:, ARM_V],
        qddot=motion.accelerations[:, ARM_V],
        quaternion=motion.configurations[:, 3:7],
        omega0=motion.velocities[:, 3:6],
        tau=motion.torques,
        ee=motion.ee,
        target_position=position,
        target_quaternion=quaternion,
        phase=np.full(motion.times.size, name),
        configurations=motion.configurations,
    )


def join(*phases: Timeline) -> Timeline:
    """The phases one after the other; a phase that starts where the previous ended at rest (the reorientation's
    last sample is the approach's first, the braking's last the berthing's first) keeps that sample once."""
    parts = [phases[0]]
    for phase in phases[1:]:
        previous = parts[-1]
        at_rest = previous.phase[-1] == PHASES[0] or phase.phase[0] == PHASES[3]
        same = phase.times[0] == previous.times[-1] and at_rest
        parts.append(_rows(phase, slice(1, None)) if same else phase)
    names = Timeline.__dataclass_fields__
    return Timeline(**{name: np.concatenate([getattr(p, name) for p in parts]) for name in names})


def _rows(timeline: Timeline, rows: slice) -> Timeline:
    return Timeline(**{name: getattr(timeline, name)[rows] for name in Timeline.__dataclass_fields__})


def capture_timeline(plan, after, berth=None) -> Timeline:
    """The reorientation (if any), the approach, the braking and the berthing (``berth``, a
    :class:`~ffsr_pin.capture.berthing.BerthResult`, if any and if it reached its end) of a planned capture, on
    the target's clock."""
    motion = plan.setup.motion
    phases = []
    if plan.reorient is not None:
        phases.append(_phase(plan.reorient.trajectory, plan.reorient.torques, 0.0, motion, PHASES[0]))
    phases.append(_phase(plan.torques.trajectory, plan.torques.torques, plan.offset, motion, PHASES[1]))
    phases.append(_on_stack(after, after.braking, after.capture_time, PHASES[2]))
    if berth is not None and berth.stop_reason != "arm_singularity":
        phases.append(_on_stack(after, berth.motion, after.capture_time + after.braking.times[-1], PHASES[3]))
    return join(*phases)


def replay_timeline(plan, after, berth=None) -> float:
    """The largest distance [m] between the end-effector replayed in forward dynamics and the planned one, over the
    approach, the braking and the berthing: :func:`~ffsr_pin.capture.after.replay_capture` (the approach's torques
    by ABA on the chaser–target model from the approach's start, the grasp's impulse on the state reached, the
    braking's and then the berthing's torques by ABA on the stack, open loop throughout)."""
    from ffsr_pin.capture.after import replay_capture

    trajectory = plan.torques.trajectory
    replayed = replay_capture(
        after,
        plan.offset + trajectory.times,
        plan.torques.torques,
        trajectory.configurations[0],
        trajectory.velocities[0],
        plan.setup.motion,
        berth,
    )
    approach_error = float(np.linalg.norm(replayed.ee_approach - trajectory.ee, axis=1).max())
    return max(approach_error, replayed.braking_error, replayed.berth_error)
