"""The whole timeline of a mission: the arm-only reorientation of the base, then the path from the state it reaches.

Phase 1 is :func:`~ffsr_pin.manoeuvre.reorient.reorient_problem`'s manoeuvre on [0, T₁]; it ends in the state the
path starts from at the attitude it reaches, rates included (:mod:`~ffsr_pin.manoeuvre.join`): at rest when
h_CM = 0, and moving under h_CM ≠ 0, where the base keeps turning and holding the end-effector at A takes joint
motion. Phase 2 is the path of the configuration, followed from that state under its time law
(:func:`~ffsr_pin.dynamics.joint_torques`), on [T₁, T₁ + T₂]. So q, q̇ and q̈, and the joint torques of eq (3)
(RNEA on the actual q(t) of each phase), are continuous at the join (``join_jumps`` in the JSON measures it).

The two sampled trajectories are put on one time axis (the path's first sample is the reorientation's last, and
appears once), and one ABA replay (:func:`~ffsr_pin.dynamics.replay`) drives the free-floating model
through both phases with the joined torques: its end-effector is compared with the path during phase 2 only, and
its momentum with (0, h_CM) all the way. The mission is admissible only if that replay stays within
:data:`~ffsr_pin.dynamics.forward.REPLAY_TOLERANCE` of the path.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, TextIO

import numpy as np

from ffsr_pin.dynamics.forward import REPLAY_TOLERANCE, ReplayResult, replay, replay_holds
from ffsr_pin.dynamics.inverse import momentum_checks
from ffsr_pin.dynamics.state import DEFAULT_SAMPLES, Trajectory, space_model
from ffsr_pin.dynamics.torques import TorqueResult, joint_torques, write_trajectory_csv
from ffsr_pin.errors import MissionPathStops
from ffsr_pin.manoeuvre.join import JoinJumps, join_jumps, join_trajectories
from ffsr_pin.manoeuvre.reorient import ReorientResult, reorient_problem
from ffsr_pin.manoeuvre.result import effort

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem

PHASES = ("reorient", "path")
"""The phase names of the timeline (the CSV's ``phase`` column)."""


@dataclass
class MissionResult:
    """Reorientation then path, on one time axis ``trajectory.times`` [s] (K samples).

    ``torques`` τ [N m] (K×N, RNEA of each phase); ``phase`` the phase name of each sample (the join sample, at
    ``join_time`` [s], is the reorientation's last); ``replay`` the ABA replay of the whole timeline, its
    ``max_path_error`` [m] measured during the path phase; momentum scales [N s], [N m s] as in
    :class:`~ffsr_pin.dynamics.TorqueResult`.
    """

    reorient: ReorientResult
    path: TorqueResult
    trajectory: Trajectory
    torques: np.ndarray
    phase: np.ndarray
    join_time: float
    replay: ReplayResult
    jumps: JoinJumps
    linear_momentum_scale: float
    angular_momentum_scale: float
    planar: bool
    joint_names: list[str] = field(default_factory=list)

    @property
    def duration(self) -> float:
        """T₁ + T₂ [s]."""
        return float(self.trajectory.times[-1])

    @property
    def max_abs_torque(self) -> np.ndarray:
        """Largest |τ_i| [N m] of each joint over both phases."""
        return np.max(np.abs(self.torques), axis=0)

    @property
    def replay_holds(self) -> bool:
        """The ABA replay of the whole timeline stays within :data:`~ffsr_pin.dynamics.forward.REPLAY_TOLERANCE`
        of the path during the path phase."""
        return replay_holds(self.replay.max_path_error)

    @cached_property
    def path_over_limits(self) -> str | None:
        """What of the path phase breaks a joint's rate or torque bound, the reorientation's (the flags', else the
        URDF's: :mod:`~ffsr_pin.model.actuators`), or "" within them; None when the reorientation recorded no
        per-joint bounds (nothing checked). The path's time law is fixed (``path.duration``): a verdict, not a
        duration to stretch."""
        from ffsr_pin.model.actuators import ActuatorLimits

        if not {"max_joint_rate", "max_joint_torque", "rate_source", "torque_source"} <= set(self.reorient.limits):
            return None
        limits = ActuatorLimits.from_json(self.reorient.limits)
        from ffsr_pin.manoeuvre.motion import joint_peaks

        breach = limits.breach(*joint_peaks(self.path.trajectory, self.path.torques), self.joint_names)
        return f"the path phase needs {breach}" if breach else ""

    @property
    def admissible(self) -> bool:
        """The path from the reoriented state is admissible (its margin and every pointing cone hold), the
        reorientation kept every pointing cone, the path phase keeps every joint's bounds (:attr:`path_over_limits`),
        and the run's own replay flies the path (:attr:`replay_holds`): no verdict contradicts the replay."""
        return bool(
            self.path.follow.admissible
            and all(p.min_margin_deg >= 0.0 for p in self.reorient.pointing)
            and not self.path_over_limits
            and self.replay_holds
        )

    @property
    def momentum_drift(self) -> float:
        """The replay's largest |h − h_CM| [N m s] over the timeline."""
        return self.replay.angular_momentum_drift

    def to_json(self, trajectory: bool = False) -> dict:
        out = {
            "reorient": self.reorient.to_json(),
            "path": self.path.follow.to_json(),
            "duration": self.duration,
            "join_time": self.join_time,
            "samples": int(self.trajectory.times.size),
            "max_abs_torque": [float(x) for x in self.max_abs_torque],
            "effort": effort(self.trajectory, self.torques),
            "replay_max_error": self.replay.max_path_error,
            "replay_max_tracking_error": self.replay.max_tracking_error,
            "replay_tolerance": REPLAY_TOLERANCE,
            "path_within_limits": None if self.path_over_limits is None else not self.path_over_limits,
            "path_over_limits": self.path_over_limits or None,
            "join_jumps": self.jumps.to_json(),
            "momentum_drift": self.momentum_drift,
            "momentum_scale": self.angular_momentum_scale,
            "linear_momentum_drift": self.replay.linear_momentum_drift,
            "linear_momentum_scale": self.linear_momentum_scale,
            "admissible": self.admissible,
        }
        if trajectory:
            tr = self.trajectory
            out["trajectory"] = {
                "time": tr.times.tolist(),
                "phase": self.phase.tolist(),
                "q": tr.joint_angles.tolist(),
                "quaternion": tr.quaternions.tolist(),
                "tau": self.torques.tolist(),
                "ee": tr.ee.tolist(),
            }
        return out

    def write_csv(self, stream: TextIO) -> None:
        """The timeline as CSV: the columns of the torques CSV (its writer), plus ``phase``."""
        write_trajectory_csv(stream, self.trajectory, self.torques, extra={"phase": self.phase})


def join(problem: Problem, reoriented: ReorientResult, samples: int = DEFAULT_SAMPLES) -> MissionResult:
    """The path after ``reoriented`` (its torques by RNEA, ``samples`` time samples), both phases on one time axis,
    and their ABA replay.

    Raises :class:`MissionPathStops` when the path from the reoriented state meets a DS or leaves a pointing cone.
    """
    follower = problem.follower
    robot = follower.robot
    then = reoriented.then
    if not then.reached:
        raise MissionPathStops(
            f"the path from the reoriented state stops at fraction {then.stop_fraction:.4f} ({then.stop_reason}); "
            "choose another target attitude (see ffsr plan)",
            option="target",
        )
    path = joint_torques(follower, reoriented.end_q, reoriented.end_quaternion, samples=samples, with_replay=False)
    join_time = reoriented.duration
    trajectory = join_trajectories(reoriented.trajectory, path.trajectory, join_time)
    jumps = join_jumps(reoriented.trajectory, reoriented.torques, path.trajectory, path.torques)
    torques = np.concatenate([reoriented.torques, path.torques[1:]])
    phase = np.array([PHASES[0]] * reoriented.trajectory.times.size + [PHASES[1]] * (path.trajectory.times.size - 1))
    model = space_model(robot.model)
    h_cm = np.asarray(follower.h_cm, dtype=float)
    linear_scale, angular_scale, _, _ = momentum_checks(model, trajectory, h_cm)
    replayed = replay(
        model,
        robot,
        follower.path,
        trajectory,
        torques,
        h_cm,
        on_path=trajectory.times >= join_time,
        breaks=(reoriented.trajectory.times.size - 1,),
    )
    return MissionResult(
        reorient=reoriented,
        path=path,
        trajectory=trajectory,
        torques=torques,
        phase=phase,
        join_time=float(join_time),
        replay=replayed,
        jumps=jumps,
        linear_momentum_scale=linear_scale,
        angular_momentum_scale=angular_scale,
        planar=robot.planar,
        joint_names=list(robot.joint_names),
    )


def mission_problem(
    problem: Problem, samples: int | None = None, progress: Callable[[str], None] | None = None, **reorient
) -> MissionResult:
    """``ffsr mission``: :func:`~ffsr_pin.manoeuvre.reorient.reorient_problem` (its keyword arguments: ``from_theta0_deg``,
    ``from_quaternion``, ``from_q``, ``to_theta0_deg``, ``to_quaternion``, ``tolerance_deg`` [deg], ``max_rate``
    [rad/s], ``max_torque`` [N m], ``duration`` [s]), then :func:`join` with ``samples`` per phase."""
    samples = DEFAULT_SAMPLES if samples is None else samples
    reoriented = reorient_problem(problem, samples=samples, progress=progress, **reorient)
    return join(problem, reoriented, samples)
