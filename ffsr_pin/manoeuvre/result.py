"""The result of an arm-only reorientation: the manoeuvre, its checks, and the path followed from its end state."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ffsr_pin.dynamics.state import Trajectory
from ffsr_pin.follow.accurate import FollowResult, PointingMargin
from ffsr_pin.manoeuvre.trajectory import JointTrajectory
from ffsr_pin.model import attitude as att


def effort(trajectory: Trajectory, torques: np.ndarray) -> dict:
    """What a sampled motion costs, by the trapezoid rule on its samples: ``joint_travel_rad`` Σⱼ ∫|q̇ⱼ| dt [rad] and
    ``torque_squared_integral`` Σⱼ ∫τⱼ² dt [N² m² s] (``torques`` K×N [N m])."""
    times = trajectory.times
    return {
        "joint_travel_rad": float(np.sum(np.trapezoid(np.abs(trajectory.joint_rates), times, axis=0))),
        "torque_squared_integral": float(np.sum(np.trapezoid(torques**2, times, axis=0))),
    }


@dataclass
class ReorientResult:
    """An arm-only manoeuvre from rest at (``from_q``, ``from_quaternion``) to the path's start state at (``end_q``,
    ``end_quaternion``): at rest when h_CM = 0, moving with the path's start rates otherwise.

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
    joints: JointTrajectory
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
    objective: str = "travel"
    """What the manoeuvre was chosen by among those that reach the target (:mod:`~ffsr_pin.manoeuvre.economy`)."""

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
    def effort(self) -> dict:
        """What the manoeuvre costs (:func:`effort`)."""
        return effort(self.trajectory, self.torques)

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
            "objective": self.objective,
            "effort": self.effort,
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
        from ffsr_pin.dynamics.torques import write_trajectory_csv  # here: only a CSV needs the torques' module

        write_trajectory_csv(stream, self.trajectory, self.torques)
