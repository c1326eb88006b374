"""``ffsr capture``: choose the capture time and the start attitude, then plan the approach to the grasp.

1. The target's motion is predicted over the window (:class:`~ffsr_pin.capture.target.TargetMotion`), and a window
   in which the grasp point never comes within the arm's reach is refused (:func:`~.approach.check_window_in_reach`).
2. Every (T, attitude) of the window is classified (:func:`~.window.classify_window`, the batched engine), and each
   T's best attitude is named by ``capture.objective`` (Aghili 2012: the planner chooses the capture time; for
   ``impulse``, Ma, Flores-Abad & Pham: the intercept that passes the least impulse on).
3. With ``max_torque``, each T's best attitude is checked against it (eq 3 along its approach), the next one tried
   if it fails (:data:`TORQUE_TRIES` in all). Without ``max_rate`` / ``max_torque`` each joint is bounded by its
   URDF ``<limit velocity effort>`` (:mod:`ffsr_pin.model.actuators`): the rates in the window, the torques of the
   chosen approach, and the window's only if that approach needs more.
4. The best (T, attitude) is followed again with the accurate tolerances, and its joint torques computed (eq 3, RNEA)
   on a time grid that ends exactly at the grasp (:func:`~ffsr_pin.dynamics.joint_torques`).

With ``from_theta0_deg`` / ``from_quaternion`` the base is first reoriented by the arm alone
(:func:`~ffsr_pin.manoeuvre.reorient.reorient_problem`, as ``ffsr mission``) to the attitude the window prefers; the
target keeps moving meanwhile, so the window is scanned again for the reached state, its approach starting when the
reorientation ends (the window's times stay the target's clock, from now).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ffsr_pin.config.capture import CaptureConfig, parse_capture
from ffsr_pin.errors import ConfigError, FfsrError
from ffsr_pin.intercept.approach import Approach, approach_problem, check_pose_task, check_window_in_reach
from ffsr_pin.intercept.window import WindowResult, WindowSample, classify_window, contact_impulses
from ffsr_pin.model import attitude as att

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem

TORQUE_TRIES = 3
"""Attitudes tried per capture time against ``max_torque`` (best first by the objective)."""
TORQUE_CHECK_SAMPLES = 201
"""Time samples of the torque check of each capture time (the chosen approach gets ``samples``)."""
BRAKING_HORIZON = 60.0
"""[s] the target's motion is predicted this long after the window (for the braking and what follows)."""
MAX_TARGET_TURNS = 1000
"""The most turns of the target over its predicted motion (1000 turns take about 15 s to integrate here)."""
PROBE_PAIRS = 64
"""(T, attitude) pairs timed to estimate a window's run (a window this small is not timed)."""
MIN_APPROACH = 1e-3
"""[s] the shortest approach after a reorientation; capture times closer to its end are left out."""


@dataclass
class CaptureSetup:
    """What a capture is planned from: the problem, the capture settings, the target's motion and the approach."""

    problem: Any
    settings: CaptureConfig
    motion: Any
    approach: Approach

    @property
    def times(self) -> np.ndarray:
        """The window's capture times [s]."""
        return np.linspace(*self.settings.window, self.settings.samples)


def check_target_turns(spec, horizon: float, source: str) -> None:
    """Refuse a target that would turn more than :data:`MAX_TARGET_TURNS` times over ``horizon`` [s]: its
    prediction's integration grows with its turns. A torque-free body's |ω| is at most |I ω0| / I_min (its angular
    momentum is constant, its inertia at least I_min about any axis)."""
    inertia = np.asarray(spec.inertia, dtype=float)
    bound = float(np.linalg.norm(inertia @ spec.angular_velocity) / np.linalg.eigvalsh(inertia)[0])  # [rad/s]
    turns = bound * horizon / (2.0 * np.pi)
    if turns > MAX_TARGET_TURNS:
        raise ConfigError(
            f"{source}: the target would turn up to {turns:.4g} times in the {horizon:.4g} s its motion is predicted "
            f"for (capture.window's T_max + capture.track_s + {BRAKING_HORIZON:g} s, at up to {np.degrees(bound):.4g} "
            f"deg/s); at most {MAX_TARGET_TURNS} turns are predicted: give an earlier window or a slower "
            "target.angular_velocity_deg_s"
        )


def capture_setup(problem: Problem) -> CaptureSetup:
    """The capture settings and the target's predicted motion of the problem's configuration, checked."""
    from ffsr_pin.capture.target import TargetMotion
    from ffsr_pin.model.reach import arm_reach

    config = problem.config
    if config.target is None:
        raise ConfigError(
            f"{config.source}: missing section 'target:', the body to capture (see configs/*_capture.yaml)"
        )
    settings = parse_capture(config.raw, config.source)
    check_pose_task(settings, problem.robot, config.source)
    if settings.start == "posture" and config.initial.q is None:
        raise ConfigError(f"{config.source}: capture.start posture needs initial.q, the arm's joint angles [rad]")
    horizon = settings.window[1] + settings.track_s + BRAKING_HORIZON
    check_target_turns(config.target, horizon, config.source)
    motion = TargetMotion(config.target, horizon)
    approach = Approach(motion, settings, problem.robot.task_dimension)
    check_window_in_reach(approach, arm_reach(problem.follower.mm), config.source)
    return CaptureSetup(problem, settings, motion, approach)


def window_estimate(
    problem: Problem,
    attitudes: int,
    one_attitude: bool = False,
    max_rate: float | None = None,
    engine: bool = True,
) -> tuple[float, float, int]:
    """(seconds, seconds per pair, pairs): how long the window's (T, attitude) pairs would take to classify here,
    timed now on a probe of about :data:`PROBE_PAIRS` of them after one pair that builds the engine's tables
    (nothing is timed for a window of at most :data:`PROBE_PAIRS` pairs: it is short). The engine's cost per pair
    falls with its batch, so the probe overestimates a large window (measured: 6 ms against 2.2 ms a pair for
    16,384 pairs): what it calls long takes minutes at least. ``attitudes``: of the grid, unless ``one_attitude``."""
    import time

    setup = capture_setup(problem)
    quaternions = attitude_grid(problem, 1 if one_attitude else attitudes)
    times = setup.times
    pairs = int(times.size * len(quaternions))
    if pairs <= PROBE_PAIRS:
        return 0.0, 0.0, pairs
    k = min(len(quaternions), PROBE_PAIRS)
    n = max(1, min(times.size, PROBE_PAIRS // k))
    classify_window(problem, setup.approach, times[:1], quaternions[:1], max_rate, engine)  # builds its tables
    started = time.perf_counter()
    classify_window(problem, setup.approach, times[-n:], quaternions[-k:], max_rate, engine)
    per_pair = (time.perf_counter() - started) / (n * k)
    return per_pair * pairs, per_pair, pairs


def attitude_grid(problem: Problem, count: int) -> np.ndarray:
    """``count`` initial attitudes as ``ffsr scan`` spreads them: θ0 over [0°, 360°), or an SO(3) grid."""
    if problem.robot.planar:
        from ffsr_pin.analysis.scan import theta0_grid

        return np.array([att.planar_quaternion(np.radians(t)) for t in theta0_grid(count)])
    from ffsr_pin.model.so3 import so3_grid

    return so3_grid(count)


@dataclass
class CapturePlan:
    """The window, the chosen (T, attitude) (``best``, None if none works) and its accurate approach: ``torques``
    (a :class:`~ffsr_pin.dynamics.TorqueResult` on a grid ending at the grasp); ``reorient`` the manoeuvre
    before it (or None) and ``offset`` [s] when the approach starts."""

    setup: CaptureSetup
    window: WindowResult
    best: WindowSample | None
    torques: Any = None
    reorient: Any = None
    offset: float = 0.0
    reason: str | None = None
    limits: Any = None
    """The :class:`~ffsr_pin.model.actuators.ActuatorLimits` the approach was judged against."""

    @property
    def capture_time(self) -> float | None:
        """T [s], the target's time when the end-effector meets the grasp point."""
        return None if self.best is None else self.best.capture_time

    @property
    def grasp_time(self) -> float:
        """[s] the target's time when the grasp closes: T + track_s."""
        return self.best.capture_time + self.setup.settings.track_s

    def approach_json(self) -> dict:
        if self.best is None:
            return {"admissible": False, "min_abs_measure": None, "stop_reason": self.reason, "pointing": []}
        follow = self.torques.follow
        return {
            "admissible": follow.admissible,
            "min_abs_measure": follow.min_abs_measure,
            "stop_reason": follow.stop_reason,
            "pointing": [p.to_json() for p in follow.pointing],
            "start_time": self.offset,
            "duration": self.torques.duration,
            "max_joint_rate": float(np.max(np.abs(self.torques.trajectory.joint_rates))),
            "base_rate_deg_s": float(
                np.degrees(np.max(np.linalg.norm(self.torques.trajectory.base_angular_velocity, axis=1)))
            ),
            "max_abs_torque": [float(x) for x in self.torques.max_abs_torque],
            "start": follow.start.to_json(),
            "end": follow.end.to_json(),
        }


def approach_for(setup: CaptureSetup, sample: WindowSample, tolerances=None, **options):
    """The approach problem of one (T, attitude) sample, from its start point."""
    path = setup.approach.path(sample.start_point, sample.capture_time)
    return approach_problem(setup.problem, setup.approach, path, sample.capture_time, tolerances, **options)


def approach_torques(setup: CaptureSetup, sample: WindowSample, samples: int, with_replay: bool = False):
    """The accurate approach of ``sample`` and its joint torques (eq 3) on ``samples`` times ending at the grasp."""
    from ffsr_pin.dynamics import joint_torques

    problem = approach_for(setup, sample)
    return joint_torques(problem.follower, sample.start_joint_angles, sample.quaternion, samples, with_replay)


def enforce_torque(setup: CaptureSetup, window: WindowResult, max_torque) -> None:
    """Each T's admissible attitudes, best first by the objective, are checked against |τ| ≤ ``max_torque`` [N m]
    (one bound, or each joint's)
    until one passes; those that fail become inadmissible (``max_torque``), and after :data:`TORQUE_TRIES` failures
    the rest too (``max_torque_unchecked``). Attitudes after the one that passes are not checked."""
    from ffsr_pin.intercept.window import ranked

    for i in range(len(window.times)):
        candidates = ranked([s for s in window.at(i) if s.admissible], window.objective)
        for tried, sample in enumerate(candidates):
            if tried >= TORQUE_TRIES:
                sample.admissible, sample.stop_reason = False, "max_torque_unchecked"
                continue
            try:
                torque = approach_torques(setup, sample, TORQUE_CHECK_SAMPLES).max_abs_torque
            except FfsrError as error:
                sample.admissible, sample.stop_reason = False, error.reason
                continue
            if np.all(torque <= np.asarray(max_torque) * (1.0 + 1e-6)):
                break
            sample.admissible, sample.stop_reason = False, "max_torque"
    window.refresh()


def plan_capture(
    problem: Problem,
    quaternions: np.ndarray | None = None,
    attitudes: int = 32,
    max_rate: float | None = None,
    max_torque: float | None = None,
    samples: int = 801,
    engine: bool = True,
    reorient: dict | None = None,
    progress=None,
) -> CapturePlan:
    """Plan a capture (module doc). ``quaternions``: the initial attitudes (default: ``attitudes`` of a grid);
    ``reorient``: the keyword arguments of :func:`~ffsr_pin.manoeuvre.reorient.reorient_problem` for the manoeuvre
    first (``from_theta0_deg`` / ``from_quaternion`` ...); ``samples``: time samples of the chosen approach."""
    from ffsr_pin.model.actuators import actuator_limits

    setup = capture_setup(problem)
    limits = actuator_limits(problem.robot.model, max_rate, max_torque)
    if quaternions is None:
        quaternions = attitude_grid(problem, attitudes)
    window = classify_window(problem, setup.approach, setup.times, quaternions, limits.rate, engine, progress)
    if setup.settings.objective == "impulse":
        contact_impulses(problem, setup.approach, window, setup.settings.grasp)
    if max_torque is not None:
        enforce_torque(setup, window, max_torque)
    plan = CapturePlan(setup, window, None)
    ranking = window.ranking()
    if reorient is not None and ranking:
        plan = _after_reorientation(setup, ranking[0], reorient, max_rate, max_torque, engine, progress, limits)
        ranking = plan.window.ranking()
    plan.limits = limits
    if not ranking:
        plan.reason = plan.reason or "no (T, attitude) of the window is admissible"
        return plan
    plan.best = ranking[0]
    plan.torques = approach_torques(plan.setup, plan.best, samples)
    if max_torque is None:
        within_urdf_torque(plan, samples)
    return plan


def within_urdf_torque(plan: CapturePlan, samples: int) -> None:
    """Without ``max_torque``: the chosen approach within each joint's URDF effort, else the window checked against
    it (:func:`enforce_torque`) and the next best chosen, :data:`TORQUE_TRIES` times at most; ``best`` None (with
    the reason) when none is within it."""
    limits = plan.limits
    for tried in range(TORQUE_TRIES):
        if not limits.torque_exceeded(plan.torques.max_abs_torque):
            return
        plan.best.admissible, plan.best.stop_reason = False, "max_torque"
        if tried == 0:
            enforce_torque(plan.setup, plan.window, limits.torque)
        plan.window.refresh()
        ranking = plan.window.ranking()
        if not ranking:
            break
        plan.best = ranking[0]
        plan.torques = approach_torques(plan.setup, plan.best, samples)
    else:
        if not limits.torque_exceeded(plan.torques.max_abs_torque):
            return
        plan.best.admissible, plan.best.stop_reason = False, "max_torque"
        plan.window.refresh()
    plan.best = plan.torques = None
    plan.reason = "no (T, attitude) of the window is within the joints' torque limits (the URDF's <limit effort>)"


def _after_reorientation(setup, preferred, reorient, max_rate, max_torque, engine, progress, limits) -> CapturePlan:
    """Reorient to the ``preferred`` sample's attitude, then scan the window again from the reached state, the
    approach starting at the manoeuvre's end."""
    from dataclasses import replace

    from ffsr_pin.manoeuvre.reorient import reorient_problem

    manoeuvre = reorient_problem(
        setup.problem, to_quaternion=preferred.quaternion, max_rate=max_rate, max_torque=max_torque, **reorient
    )
    offset = float(manoeuvre.duration)
    times = setup.times[setup.times >= offset + MIN_APPROACH]
    approach = replace(setup.approach, offset=offset)
    moved = replace(setup, approach=approach)
    if times.size == 0:
        empty = WindowResult(
            times, manoeuvre.end_quaternion[None], [], setup.settings.objective, setup.problem.robot.planar
        )
        plan = CapturePlan(moved, empty, None, reorient=manoeuvre, offset=offset)
        plan.reason = f"the reorientation ends at t = {offset:.4g} s, after the window's last capture time"
        return plan
    window = classify_window(
        setup.problem,
        approach,
        times,
        manoeuvre.end_quaternion[None],
        limits.rate,
        engine,
        progress,
        start=(manoeuvre.end_q, manoeuvre.end_quaternion),
    )
    if setup.settings.objective == "impulse":
        contact_impulses(setup.problem, approach, window, setup.settings.grasp)
    if max_torque is not None:
        enforce_torque(moved, window, max_torque)
    return CapturePlan(moved, window, None, reorient=manoeuvre, offset=offset)


def after_grasp(plan: CapturePlan, max_torque: float | None = None, samples: int | None = None):
    """The grasp at the end of the approach and the braking of the stack (:func:`~ffsr_pin.capture.after.grasp_and_brake`):
    the shortest braking within ``max_torque`` [N m] if given, else one of ``capture.braking_s``, judged against each
    joint's URDF effort bound."""
    from ffsr_pin.capture.after import grasp_and_brake
    from ffsr_pin.capture.braking import DEFAULT_SAMPLES
    from ffsr_pin.model.actuators import actuator_limits

    setup, trajectory = plan.setup, plan.torques.trajectory
    return grasp_and_brake(
        setup.problem.robot,
        setup.motion,
        plan.grasp_time,
        trajectory.configurations[-1],
        trajectory.velocities[-1],
        max_torque=max_torque,
        duration=None if max_torque is not None else setup.settings.braking_s,
        grasp=setup.settings.grasp,
        measure=setup.problem.config.singularity.measure,
        orientation_task=setup.settings.task == "pose",
        samples=DEFAULT_SAMPLES if samples is None else samples,
        torque_bounds=None if max_torque is not None else actuator_limits(setup.problem.robot.model).torque,
    )
