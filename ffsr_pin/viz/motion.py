"""The motions a scene shows: runs of the follower resampled on the animation's frames, as Pinocchio configurations."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ffsr_pin.follow.accurate import FollowResult


@dataclass
class Run:
    """One motion to show: a label and the integration result of :meth:`PathFollower.follow`."""

    label: str
    result: FollowResult

    @property
    def duration(self) -> float:
        """Motion time [s] on the quintic law, to B or to the point where it stopped."""
        return float(self.result.times[-1] - self.result.times[0])


@dataclass
class Motion:
    """A sampled motion that is not a path following (an arm-only reorientation): what :class:`Run` reads of a
    :class:`~ffsr_pin.follow.accurate.FollowResult`. ``times`` [s], ``joint_angles`` [rad] (K×N), ``quaternions`` (K×4)."""

    times: np.ndarray
    joint_angles: np.ndarray
    quaternions: np.ndarray
    reached: bool = True
    singular_point: np.ndarray | None = None


def resample(result: FollowResult, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Joint angles and unit quaternions at ``times`` [s] (clamped to the run), by interpolation of the samples."""
    t = result.times
    joint_angles = np.column_stack([np.interp(times, t, column) for column in result.joint_angles.T])
    quaternions = np.array(result.quaternions, dtype=float)
    for k in range(1, len(quaternions)):  # same hemisphere, so that interpolation does not flip
        if quaternions[k] @ quaternions[k - 1] < 0:
            quaternions[k:] *= -1
    quaternions = np.column_stack([np.interp(times, t, column) for column in quaternions.T])
    return joint_angles, quaternions / np.linalg.norm(quaternions, axis=1, keepdims=True)


def configurations(robot, joint_angles: np.ndarray, quaternions: np.ndarray) -> np.ndarray:
    """Pinocchio configurations with the base placed so that the system CM stays at the origin."""
    return np.array(
        [
            robot.pinocchio_configuration(q, e, robot.base_position_for_fixed_cm(q, e))
            for q, e in zip(joint_angles, quaternions)
        ]
    )


def task_point(robot, point: np.ndarray) -> np.ndarray:
    """A path point in 3-D [m]: a planar robot's 2-D points are put at the end-effector's height z."""
    point = np.asarray(point, dtype=float)
    if point.size == 3:
        return point
    import pinocchio as pin

    q = robot.pinocchio_configuration(np.zeros(robot.dof), np.array([0.0, 0.0, 0.0, 1.0]))
    pin.framesForwardKinematics(robot.model, robot.data, q)
    return np.array([point[0], point[1], robot.data.oMf[robot.ee_frame_id].translation[2]])
