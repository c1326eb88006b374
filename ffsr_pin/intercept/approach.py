"""The approach of a capture: from rest to the target's grasp point, met at the capture time T with the same
position and velocity (Aghili, IEEE T-RO 28(3), 2012: predict the target's motion, and meet the grasp point with
zero relative velocity at a time the planner chooses).

For one capture time T the end-effector's motion is a :class:`~ffsr_pin.paths.moving.MovingPath`: from the start
A at rest to the grasp point's position and velocity at T (and its acceleration when tracking follows), then, for
``capture.track_s`` seconds, through the grasp point's states every :data:`TRACK_STEP` at most
(:func:`~ffsr_pin.paths.moving.capture_knots`). The grasp's knots depend on T only, so they are computed once per T
for every start (attitude).
A pose task also meets the grasp frame's orientation and angular velocity
(:class:`~ffsr_pin.paths.orientation.moving.MovingOrientationTask`). The approach is then an ordinary problem: the
configuration's robot, measure, margin, h_CM, pointing limits and redundancy settings, on this path
(:func:`approach_problem`), which every follower, the torques and the replay take as they take any path.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from ffsr_pin.config.capture import CaptureConfig
from ffsr_pin.errors import ConfigError, InputValueError
from ffsr_pin.paths.moving import BatchedMovingPaths, MovingPath, capture_knots
from ffsr_pin.paths.orientation.moving import MovingOrientationTask

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem

TRACK_STEP = 0.25
"""[s] the longest interval between the grasp point's states that the tracking segment passes through."""
REACH_GRID = 2001
"""Times at which the grasp point's distance from the CM is sampled over the window, to find its closest approach."""


@dataclass(frozen=True)
class Approach:
    """What one capture approach is built from: the target's motion (``grasp(t)``), the capture settings, the
    dimension of the task's points (2: planar), and ``offset`` [s], the target's time when the approach starts
    (after a reorientation; capture times are the target's, so an approach lasts T − offset + track_s)."""

    motion: Any
    settings: CaptureConfig
    dimension: int
    offset: float = 0.0
    _knots: dict = field(default_factory=dict, compare=False, repr=False)

    def grasp_state(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(position [m], velocity [m/s], acceleration [m/s²]) of the grasp point at the approach's time t [s]."""
        g = self.motion.grasp(self.offset + float(t))
        return g.position, g.velocity, g.acceleration

    def duration(self, capture_time: float) -> float:
        """[s] from the start of the approach to the grasp: T − offset + track_s."""
        return float(capture_time) - self.offset + self.settings.track_s

    def knots(self, start: np.ndarray, capture_time: float):
        """(times, positions, velocities, accelerations) of the approach from ``start`` met at ``capture_time``,
        times from the approach's start."""
        start = np.asarray(start, dtype=float)[: self.dimension]
        key = (self.offset, float(capture_time))  # the grasp's knots are every start's: once per T
        if key not in self._knots:
            relative = float(capture_time) - self.offset
            self._knots[key] = capture_knots(start, relative, self.grasp_state, self.settings.track_s, TRACK_STEP)
        times, positions, velocities, accelerations = (a.copy() for a in self._knots[key])
        positions[0] = start
        return times, positions, velocities, accelerations

    def path(self, start: np.ndarray, capture_time: float) -> MovingPath:
        return MovingPath(*self.knots(start, capture_time))

    def paths(self, starts: np.ndarray, capture_times: np.ndarray) -> BatchedMovingPaths:
        """One approach per sample: starts (B, d) [m] and capture times (B,) [s] (every sample the same number of
        knots, since track_s is one)."""
        starts = np.atleast_2d(np.asarray(starts, dtype=float))[:, : self.dimension]
        unique, which = np.unique(np.asarray(capture_times, dtype=float), return_inverse=True)
        tables = [self.knots(starts[0], T) for T in unique]  # the grasp's knots once per T
        times, positions, velocities, accelerations = (np.array([t[i] for t in tables])[which] for i in range(4))
        positions[:, 0] = starts
        return BatchedMovingPaths(times, positions, velocities, accelerations)

    def orientation_task(self, path: MovingPath, capture_time: float) -> MovingOrientationTask:
        """The grasp frame's orientation, angular velocity and acceleration at the knots of the approach ``path``
        after the start (without tracking, the angular acceleration at T is left zero)."""
        return self._orientation_task(path.knot_times, path.waypoint_fractions, float(path._batch.beta[0]))

    def orientation_tasks(self, paths: BatchedMovingPaths) -> list[MovingOrientationTask]:
        """:meth:`orientation_task` of each approach of ``paths`` (the grasp frame's states once per T)."""
        return [
            self._orientation_task(paths.times[b], paths.fractions[b], float(paths.beta[b])) for b in range(paths.count)
        ]

    def _orientation_task(self, times: np.ndarray, fractions: np.ndarray, beta: float) -> MovingOrientationTask:
        key = ("frames", self.offset, tuple(times))
        if key not in self._knots:
            states = [self.motion.grasp(self.offset + float(t)) for t in times[1:]]
            alphas = np.array([s.angular_acceleration for s in states])
            if times.size == 2:
                alphas[:] = 0.0
            rotations = np.array([s.rotation for s in states])
            self._knots[key] = (rotations, np.array([s.angular_velocity for s in states]), alphas)
        rotations, omegas, alphas = self._knots[key]
        return MovingOrientationTask(
            times=np.array(times, dtype=float),
            fractions=np.array(fractions, dtype=float),
            beta=beta,
            rotations=rotations,
            angular_velocities=omegas,
            angular_accelerations=alphas,
        )


def check_pose_task(settings: CaptureConfig, robot, source: str) -> None:
    """A pose task needs as many joints as task rows (3 planar, 6 spatial): refuse it on a smaller arm."""
    rows = 3 if robot.planar else 6
    if settings.task == "pose" and robot.dof < rows:
        what = "x, y and the angle" if robot.planar else "position and orientation"
        raise ConfigError(
            f"{source}: capture.task pose meets the grasp frame's {what} ({rows}-D), but the arm has {robot.dof} "
            f"joints: it needs at least {rows}; use capture.task: position (the grasp point only)"
        )


def approach_problem(
    problem: Problem, approach: Approach, path: MovingPath, capture_time: float, tolerances=None, **options
):
    """The configuration's problem on the approach ``path`` (met at ``capture_time``): its follower built with the
    configuration's settings and these ``tolerances`` / follower ``options``; a pose task follows the grasp frame's
    orientation (which the batched engine follows in its batched form, each sample its own)."""
    from ffsr_pin.problem import build_follower

    config = problem.config
    options = {"pointing": problem.follower.pointing, **options}
    pose = approach.settings.task == "pose"
    try:
        follower = build_follower(
            replace(config, path=replace(config.path, orientation="hold" if pose else "free")),
            problem.robot,
            path,
            tolerances,
            options,
        )
    except InputValueError as error:
        raise ConfigError(f"{config.source}: {error}") from None
    if pose:
        follower.orientation_task = approach.orientation_task(path, capture_time)
        follower.orientation = "moving"
    return replace(problem, path=path, follower=follower, spec=None)


def closest_approach(approach: Approach, reach, window: tuple[float, float]) -> tuple[float, float, float]:
    """(time [s], distance [m] from the CM, excess [m] outside the reach) of the grasp point where it comes nearest
    to the arm's reach (``reach``: :class:`~ffsr_pin.model.reach.Reach`) in the window, by a grid of
    :data:`REACH_GRID` times."""
    times = np.linspace(window[0], window[1], REACH_GRID)
    points = approach.motion.grasp_positions(times)[:, : approach.dimension]
    radius = np.linalg.norm(points, axis=1)
    excess = reach.excess(radius)
    k = int(np.argmin(excess))
    return float(times[k]), float(radius[k]), float(excess[k])


def check_window_in_reach(approach: Approach, reach, source: str) -> None:
    """Refuse a window in which the grasp point never comes within the arm's reach (with the CM fixed), saying
    where and when it comes closest."""
    from ffsr_pin.model.reach import TOLERANCE

    low, high = approach.settings.window
    t, radius, excess = closest_approach(approach, reach, (low, high))
    if excess > TOLERANCE:
        side = "beyond" if radius > reach.outer else "inside"
        raise ConfigError(
            f"{source}: the grasp point never comes within the arm's reach ({reach.inner:.4g}…{reach.outer:.4g} m "
            f"from the CM) in capture.window [{low:g}, {high:g}] s: it comes closest at t = {t:.4g} s, {radius:.4g} m "
            f"from the CM ({excess:.4g} m {side} it); move the window, target.position or the grasp"
        )
