"""Joint torques along a followed motion (paper eq 3), their checks, and their forward-dynamics replay: ``ffsr torques``.

Once eqs (8)–(9) have given the joint angles q(t) and the attitude (ε, n)(t) under the path's time law (eq 31)
(:func:`~ffsr_pin.dynamics.trajectory.plan_trajectory`), eq (3) gives the torques that make the motion happen, by
RNEA and by the reduced form (:mod:`~ffsr_pin.dynamics.inverse`), and ``pin.aba`` replays them
(:mod:`~ffsr_pin.dynamics.forward`). Non-zero angular momentum h_CM (the configuration's ``momentum``) is honoured
throughout.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TextIO

import numpy as np

from ffsr_pin.dynamics.forward import REPLAY_TOLERANCE, ReplayResult, path_distance, replay, replay_holds
from ffsr_pin.dynamics.inverse import inverse_dynamics, momentum_checks, reduced_torques
from ffsr_pin.dynamics.state import DEFAULT_SAMPLES, Trajectory, space_model
from ffsr_pin.dynamics.trajectory import plan_trajectory
from ffsr_pin.errors import DynamicSingularityError
from ffsr_pin.follow.accurate import FollowResult, PathFollower
from ffsr_pin.model.robot import ARM_V


@dataclass
class TorqueResult:
    """Joint torques of eq (3) along a followed motion, their checks, and the replay.

    ``torques`` τ [N m] (K×N, from RNEA); ``base_wrench`` (K×6, [N] and [N m], the base components of RNEA);
    ``reduced_torques`` from H q̈ + c_h. Momentum scales: ``linear_momentum_scale`` [N s] is the largest sum
    over the bodies of m_i |v_i| along the motion, ``angular_momentum_scale`` [N m s] the largest sum of the
    bodies' |h_i| about the CM (at least |h_CM|): the size of the terms that must cancel.
    """

    trajectory: Trajectory
    torques: np.ndarray
    base_wrench: np.ndarray
    reduced_torques: np.ndarray
    h_cm: np.ndarray
    duration: float
    follow: FollowResult
    linear_momentum_scale: float
    angular_momentum_scale: float
    planned_linear_momentum_drift: float
    planned_angular_momentum_drift: float
    path_error_max: float = 0.0
    replay: ReplayResult | None = None
    planar: bool = False
    joint_names: list[str] = field(default_factory=list)

    @property
    def admissible(self) -> bool:
        """The path is admissible from its start, and the replay (when there is one) stays within
        :data:`~ffsr_pin.dynamics.forward.REPLAY_TOLERANCE` of it: no verdict contradicts the run's own replay."""
        return bool(self.follow.admissible and (self.replay is None or replay_holds(self.replay.max_path_error)))

    @property
    def max_abs_torque(self) -> np.ndarray:
        """Largest |τ_i| [N m] of each joint over the motion."""
        return np.max(np.abs(self.torques), axis=0)

    @property
    def base_wrench_max(self) -> float:
        """Largest |component| of the base force [N] or moment [N m] that RNEA asks of the free base."""
        return float(np.max(np.abs(self.base_wrench)))

    @property
    def reduced_form_difference(self) -> float:
        """Largest |τ_RNEA − (H q̈ + c_h)| [N m]."""
        return float(np.max(np.abs(self.torques - self.reduced_torques)))

    def to_json(self, trajectory: bool = True) -> dict:
        tr = self.trajectory
        out = {
            "duration": self.duration,
            "samples": int(tr.times.size),
            "momentum": [float(x) for x in self.h_cm],
            "admissible": self.admissible,
            "min_abs_measure": self.follow.min_abs_measure,
            "max_abs_torque": [float(x) for x in self.max_abs_torque],
            "base_wrench_max": self.base_wrench_max,
            "reduced_form_difference": self.reduced_form_difference,
            "linear_momentum_scale": self.linear_momentum_scale,
            "angular_momentum_scale": self.angular_momentum_scale,
            "planned_linear_momentum_drift": self.planned_linear_momentum_drift,
            "planned_angular_momentum_drift": self.planned_angular_momentum_drift,
            "path_error_max": self.path_error_max,
        }
        if self.replay is not None:
            out.update(
                replay_max_error=self.replay.max_path_error,
                replay_tolerance=REPLAY_TOLERANCE,
                replay_max_tracking_error=self.replay.max_tracking_error,
                replay_final_joint_error=self.replay.final_joint_error,
                replay_linear_momentum_drift=self.replay.linear_momentum_drift,
                replay_angular_momentum_drift=self.replay.angular_momentum_drift,
            )
        else:
            out["replay_max_error"] = None
        out["start"] = self.follow.start.to_json()
        out["end"] = self.follow.end.to_json()
        if trajectory:
            out["trajectory"] = {
                "time": tr.times.tolist(),
                "q": tr.joint_angles.tolist(),
                "qdot": tr.joint_rates.tolist(),
                "qddot": tr.joint_accelerations.tolist(),
                "quaternion": tr.quaternions.tolist(),
                "omega0": tr.base_angular_velocity.tolist(),
                "tau": self.torques.tolist(),
                "ee": tr.ee.tolist(),
            }
        return out

    def write_csv(self, stream: TextIO, extra: dict[str, Sequence | np.ndarray] | None = None) -> None:
        """The whole trajectory as CSV (:func:`write_trajectory_csv`)."""
        write_trajectory_csv(stream, self.trajectory, self.torques, extra)


def write_trajectory_csv(
    stream: TextIO, trajectory: Trajectory, torques: np.ndarray, extra: dict[str, Sequence | np.ndarray] | None = None
) -> None:
    """A sampled motion as CSV on a text stream: time, q, q̇, q̈, quaternion, ⁰ω0, τ [N m] (K×N), end-effector
    position, one row per sample (the CLI gives the stream of an atomically written file); ``extra``: more columns
    (name → one value per sample, written as text), appended on the right. ``ffsr torques``, ``reorient`` and
    ``mission`` write their CSV with it.
    """
    tr = trajectory
    n = tr.joint_angles.shape[1]
    header = (
        ["time_s"]
        + [f"q{i + 1}_rad" for i in range(n)]
        + [f"qdot{i + 1}_rad_s" for i in range(n)]
        + [f"qddot{i + 1}_rad_s2" for i in range(n)]
        + ["e1", "e2", "e3", "n"]
        + ["omega0_x_rad_s", "omega0_y_rad_s", "omega0_z_rad_s"]
        + [f"tau{i + 1}_Nm" for i in range(n)]
        + ["ee_x_m", "ee_y_m", "ee_z_m"]
    )
    extra = extra or {}
    header += list(extra)
    rows = np.column_stack(
        [
            tr.times,
            tr.joint_angles,
            tr.joint_rates,
            tr.joint_accelerations,
            tr.quaternions,
            tr.base_angular_velocity,
            torques,
            tr.ee,
        ]
    )
    writer = csv.writer(stream)
    writer.writerow(header)
    for k, row in enumerate(rows):
        writer.writerow([repr(float(x)) for x in row] + [str(column[k]) for column in extra.values()])


def check_no_singularity(follow: FollowResult) -> None:
    """Torques are unbounded at a DS: refuse a motion that meets one, saying where."""
    if follow.reached:
        return
    where = (
        ""
        if follow.singular_point is None
        else f" at {np.round(follow.singular_point[: 2 if follow.start.planar else 3], 4).tolist()} m"
    )
    raise DynamicSingularityError(
        f"the motion meets a dynamic singularity{where}, {follow.stop_fraction:.3f} of the way along the path "
        f"(stopped: {follow.stop_reason}): the joint torques are unbounded there. Choose an admissible initial attitude "
        "(see ffsr plan / ffsr scan)",
        option="attitude",
    )


def joint_torques(
    follower: PathFollower,
    joint_angles: np.ndarray,
    quaternion: np.ndarray,
    samples: int = DEFAULT_SAMPLES,
    with_replay: bool = True,
) -> TorqueResult:
    """Follow the path from (q, attitude) at A, then the torques of eq (3) by RNEA and by H q̈ + c_h, and the replay.

    Raises :class:`DynamicSingularityError` when the motion meets a DS.
    """
    follow = follower.follow(joint_angles, quaternion)
    check_no_singularity(follow)
    robot = follower.robot
    model = space_model(robot.model)
    trajectory = plan_trajectory(
        follower, follow.start.joint_angles, follow.start.quaternion, samples, follow.orientation
    )
    generalized = inverse_dynamics(model, trajectory)
    h_cm = follower.h_cm.copy()
    linear_scale, angular_scale, planned_linear, planned_angular = momentum_checks(model, trajectory, h_cm)
    result = TorqueResult(
        trajectory=trajectory,
        torques=generalized[:, ARM_V].copy(),
        base_wrench=generalized[:, :6].copy(),
        reduced_torques=reduced_torques(model, trajectory),
        h_cm=h_cm,
        duration=follower.path.duration,
        follow=follow,
        linear_momentum_scale=linear_scale,
        angular_momentum_scale=angular_scale,
        planned_linear_momentum_drift=planned_linear,
        planned_angular_momentum_drift=planned_angular,
        path_error_max=float(np.max(path_distance(follower.path, trajectory.ee))),
        planar=robot.planar,
        joint_names=list(robot.joint_names),
    )
    if with_replay:
        result.replay = replay(model, robot, follower.path, trajectory, result.torques, h_cm)
    return result
