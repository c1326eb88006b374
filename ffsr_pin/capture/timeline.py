"""The whole timeline of a capture on one time axis: (the reorientation,) the approach, the contact, the braking.

Times are the target's clock [s] from now. The approach ends at the grasp time T + track_s with the chaser's state
before the impact; the braking starts at the same instant with the state after it, so the timeline has two rows at
exactly that time (the velocities jump there, the configuration does not) and ends with the joints at rest. Each
row carries the target's pose (its CM and attitude ``[e1, e2, e3, n]``, inertial frame): its free motion up to the
grasp, then where the stack carries it.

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

from ffsr_pin.model.robot import ARM_Q, ARM_V

PHASES = ("reorient", "approach", "braking")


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
    """One phase from a :class:`~ffsr_pin.analysis.dynamics.Trajectory` and its torques, from ``offset`` [s]."""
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


def _braking(after) -> Timeline:
    """The braking, the target's pose from the stack (it is fixed on the end-effector now, no longer free)."""
    braking, samples = after.braking, after.timeline()
    times = after.capture_time + braking.times
    position, quaternion = samples["target_position"], samples["target_quaternion"]
    return Timeline(
        times=times,
        q=braking.configurations[:, ARM_Q],
        qdot=braking.velocities[:, ARM_V],
        qddot=braking.accelerations[:, ARM_V],
        quaternion=braking.configurations[:, 3:7],
        omega0=braking.velocities[:, 3:6],
        tau=braking.torques,
        ee=braking.ee,
        target_position=position,
        target_quaternion=quaternion,
        phase=np.full(times.size, PHASES[2]),
        configurations=braking.configurations,
    )


def join(*phases: Timeline) -> Timeline:
    """The phases one after the other; a phase that starts where the previous ended at rest (the reorientation's
    last sample is the approach's first) keeps that sample once."""
    parts = [phases[0]]
    for phase in phases[1:]:
        previous = parts[-1]
        same = phase.times[0] == previous.times[-1] and previous.phase[-1] == PHASES[0]
        parts.append(_rows(phase, slice(1, None)) if same else phase)
    names = Timeline.__dataclass_fields__
    return Timeline(**{name: np.concatenate([getattr(p, name) for p in parts]) for name in names})


def _rows(timeline: Timeline, rows: slice) -> Timeline:
    return Timeline(**{name: getattr(timeline, name)[rows] for name in Timeline.__dataclass_fields__})


def capture_timeline(plan, after) -> Timeline:
    """The reorientation (if any), the approach and the braking of a planned capture, on the target's clock."""
    motion = plan.setup.motion
    phases = []
    if plan.reorient is not None:
        phases.append(_phase(plan.reorient.trajectory, plan.reorient.torques, 0.0, motion, PHASES[0]))
    phases.append(_phase(plan.torques.trajectory, plan.torques.torques, plan.offset, motion, PHASES[1]))
    phases.append(_braking(after))
    return join(*phases)


def replay_timeline(plan, after) -> float:
    """The largest distance [m] between the end-effector replayed in forward dynamics and the planned one, over the
    approach and the braking: :func:`~ffsr_pin.capture.after.replay_capture` (the approach's torques by ABA on the
    chaser–target model from the approach's start, the grasp's impulse on the state reached, the braking's torques
    by ABA on the stack)."""
    from ffsr_pin.capture.after import replay_capture

    trajectory = plan.torques.trajectory
    replayed = replay_capture(
        after,
        plan.offset + trajectory.times,
        plan.torques.torques,
        trajectory.configurations[0],
        trajectory.velocities[0],
        plan.setup.motion,
    )
    approach_error = float(np.linalg.norm(replayed.ee_approach - trajectory.ee, axis=1).max())
    return max(approach_error, replayed.braking_error)
