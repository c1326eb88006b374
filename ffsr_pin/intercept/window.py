"""The capture window: every capture time T of ``capture.window`` with every initial attitude, admissible or not.

For each pair (T, attitude) the approach (:mod:`ffsr_pin.intercept.approach`) is followed from the start state at
rest, as ``ffsr scan`` follows a path: the start from the inverse kinematics at A on the configured branch (once per
attitude, for every T), then eqs (8)–(9) with the scan's tolerances, stopped as soon as the outcome is known. All
the pairs go through the batched engine at once (:meth:`~ffsr_pin.follow.engine.BatchFollower.follow` with one
:class:`~ffsr_pin.paths.moving.BatchedMovingPaths` motion per sample, each to its own duration when h_CM ≠ 0 and
the followers integrate in time), which samples the measure as a scan's engine does (its ``substeps``, a parabola's
vertex between the samples); a pose task's orientation, each pair its own, in its batched form
(:class:`~ffsr_pin.paths.orientation.moving.BatchedMovingOrientation`). The per-sample follower is the reference
(``engine=False``).

A pair is admissible when its approach is (DS margin, joint limits, pointing cones: the follower's verdict) and its
joint rates stay within ``max_rate`` [rad/s] (one bound for every joint, or one per joint: the URDF's, see
:mod:`ffsr_pin.model.actuators`). The engine records the peak |q̇| and |ω0| over its right-hand-side
evaluations (:class:`PeakRates`; they lie on or next to the integrated motion), the per-sample follower at its
samples. Each T's best attitude is the admissible one that the objective prefers (:func:`ranked`):

- ``margin``: the largest min |measure| along the approach (the paper's DS clearance); ties, as when the smallest
  |measure| is the start's for every T, go to the smaller peak base rate;
- ``base_rate``: the smallest peak base angular rate |ω0| [deg/s] along it (the least attitude disturbance);
- ``impulse``: the smallest angular impulse the contact passes to the base (Ma, Flores-Abad & Pham: choose the
  intercept so that contact passes the least impulse on), measured as the jump |Δω0| [deg/s] of the base's angular
  velocity at the grasp (:func:`contact_impulses`).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.errors import FfsrError
from ffsr_pin.follow.engine.integrator import BatchFollower, supports
from ffsr_pin.intercept.approach import Approach, approach_problem
from ffsr_pin.model import attitude as att

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem

ENGINE_CHUNK = 4096
"""(T, attitude) pairs per batched follow (memory and progress; the lockstep keeps each sample's own steps). An
approach takes about 25 lockstep iterations, its slowest pair's steps, each with a fixed numpy cost that the
chunk's pairs share: 4096 pairs take 15 % less CPU than 1024, for a few MB of state."""


@dataclass
class WindowSample:
    """One (T, attitude): the approach's outcome. Rates are peaks along the approach: ``max_joint_rate`` [rad/s],
    ``base_rate_deg_s`` |ω0| [deg/s]; ``end_*`` the state at the grasp (None where it was not reached)."""

    capture_time: float
    quaternion: np.ndarray
    admissible: bool
    min_abs_measure: float
    stop_reason: str
    stop_fraction: float
    max_joint_rate: float = np.nan
    base_rate_deg_s: float = np.nan
    rate_ratio: float = 0.0
    """The peak of max_i |q̇_i| / bound_i along the approach (above 1: beyond a joint's rate bound)."""
    pointing_margin_deg: float | None = None
    start_joint_angles: np.ndarray | None = None
    start_point: np.ndarray | None = None
    end_joint_angles: np.ndarray | None = None
    end_quaternion: np.ndarray | None = None
    impulse: float = np.nan
    """|Δω0| [deg/s], the base's angular-velocity jump at the grasp (only for the objective ``impulse``)."""

    def to_json(self, planar: bool) -> dict:
        out = {
            "T": self.capture_time,
            "admissible": self.admissible,
            "min_abs_measure": self.min_abs_measure,
            "base_rate": self.base_rate_deg_s,
            "max_joint_rate": self.max_joint_rate,
            "stop_reason": self.stop_reason,
            "stop_fraction": self.stop_fraction,
        }
        if planar:
            out["theta0_deg"] = float(np.degrees(att.planar_angle(self.quaternion)))
        else:
            out["quaternion"] = [float(x) for x in self.quaternion]
        if self.pointing_margin_deg is not None:
            out["pointing_margin_deg"] = self.pointing_margin_deg
        if np.isfinite(self.impulse):
            out["base_rate_jump_deg_s"] = self.impulse
        return out


@dataclass
class WindowRow:
    """One capture time T [s]: admissible if any attitude is; ``best`` the sample the objective prefers (among the
    admissible ones, else the one with the largest min |measure|), ``reason`` why T fails (None if it works)."""

    capture_time: float
    admissible: bool
    best: WindowSample
    reason: str | None
    admissible_count: int

    def to_json(self, planar: bool) -> dict:
        return {
            "T": self.capture_time,
            "admissible": self.admissible,
            "min_abs_measure": self.best.min_abs_measure,
            "base_rate": self.best.base_rate_deg_s,
            "reason": self.reason,
            "admissible_attitudes": self.admissible_count,
            "best": self.best.to_json(planar),
        }


@dataclass
class WindowResult:
    """Every pair (``samples``, T-major: T index i, attitude j at i·K + j), one row per T, and the objective."""

    times: np.ndarray
    quaternions: np.ndarray
    samples: list[WindowSample]
    objective: str
    planar: bool
    rows: list[WindowRow] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.refresh()

    def refresh(self) -> None:
        """The rows again, from the samples (after a check has changed some)."""
        self.rows = [row(self.at(i), T, self.objective) for i, T in enumerate(self.times)]

    def at(self, i: int) -> list[WindowSample]:
        """The samples of capture time i, one per attitude."""
        K = len(self.quaternions)
        return self.samples[i * K : (i + 1) * K]

    def ranking(self) -> list[WindowSample]:
        """Every admissible pair, best first by the objective."""
        return ranked([s for s in self.samples if s.admissible], self.objective)

    @property
    def admissible_fraction(self) -> float:
        return float(np.mean([r.admissible for r in self.rows])) if self.rows else 0.0

    def to_json(self) -> list[dict]:
        return [r.to_json(self.planar) for r in self.rows]


def objective_key(sample: WindowSample, objective: str) -> float:
    """The number the objective minimises for one admissible sample."""
    if objective == "margin":
        return -sample.min_abs_measure
    if objective == "base_rate":
        return sample.base_rate_deg_s
    return sample.impulse


def ranked(samples: list[WindowSample], objective: str) -> list[WindowSample]:
    """``samples`` best first by ``objective``; ties (min |measure| is often the start's, the same for every T) go to
    the smaller peak base rate (for ``base_rate``: the larger min |measure|), then the earlier T and attitude."""
    second = "margin" if objective == "base_rate" else "base_rate"
    return sorted(samples, key=lambda s: (objective_key(s, objective), objective_key(s, second), s.capture_time))


def row(samples: list[WindowSample], capture_time: float, objective: str) -> WindowRow:
    good = [s for s in samples if s.admissible]
    if good:
        return WindowRow(float(capture_time), True, ranked(good, objective)[0], None, len(good))
    measures = [s.min_abs_measure if np.isfinite(s.min_abs_measure) else -np.inf for s in samples]
    reasons = Counter(s.stop_reason for s in samples)
    reason = ", ".join(f"{k} {n}" if len(samples) > 1 else k for k, n in reasons.most_common())
    return WindowRow(float(capture_time), False, samples[int(np.argmax(measures))], reason, 0)


PEAK_SAMPLES = 8
"""Intervals of each accepted engine step at which :class:`PeakRates` evaluates the rates."""


class PeakRates(BatchFollower):
    """The batched engine, also keeping each sample's peak joint rate |q̇|∞ [rad/s] and base rate |ω0| [rad/s].

    Along every *accepted* step, at :data:`PEAK_SAMPLES` + 1 points: the derivative of the step's dense output
    (Dormand–Prince's, through the step's stages) is F = dy/dλ there, with no more Pinocchio passes; the rates per
    unit p are F_q / F_p, and |ω0| = 2 |ε̇| for a unit quaternion; per second they are multiplied by ṗ (σ̇ of the
    sample's time law at the point's σ, or 1 in time). Points past the path's end, where the last step overshoots
    before its event stops it, do not count. (A stage's own state is not on the motion: near a DS its rates can be
    far off.) Between the points a peak can only be under-estimated.
    """

    tasks: list | None = None
    """A pose task's orientation for each sample of the next follow (its own approach's), or None."""
    rate_scale: np.ndarray | None = None
    """1 / each joint's rate bound [s/rad] (0: not bounded), for the third peak, max_i |q̇_i| / bound_i."""

    def follow(self, joint_angles, quaternions, *args, **kwargs):
        self.peaks = np.zeros((np.asarray(joint_angles).reshape(-1, self.n).shape[0], 3))
        return super().follow(joint_angles, quaternions, *args, **kwargs)

    def _orientation_rates(self, joint_angles, quaternions, start_fraction, to):
        if self.tasks is None:
            return super()._orientation_rates(joint_angles, quaternions, start_fraction, to)
        from ffsr_pin.paths.orientation.moving import BatchedMovingOrientation

        rotations = [self.follower.ee_rotation_inertial(q, e) for q, e in zip(joint_angles, quaternions)]
        return BatchedMovingOrientation([task.profile(R) for task, R in zip(self.tasks, rotations)])

    def _accept(self, st, step) -> None:
        from ffsr_pin.follow.engine.tableau import P as DENSE

        rows, y, hk, stages = step.rows, step.y, step.h, step.stages
        n = self.n
        # y(θ) = y + h Σ_j c_j θ^(j+1) with c = stagesᵀ DENSE: both it and dy/dλ = Σ_j (j+1) c_j θ^j are fixed
        # weights of the seven stages at each θ (one matrix product each)
        orders = np.arange(1, DENSE.shape[1] + 1)
        theta = np.linspace(0.0, 1.0, PEAK_SAMPLES + 1)[:, None]
        F = np.matmul((DENSE @ (orders * theta ** (orders - 1)).T).T, stages)  # (M, θ, D): dy/dλ at each θ
        p = y[:, :1] + hk[:, None] * (stages[:, :, 0] @ (DENSE @ (theta**orders).T))  # (M, θ)
        with np.errstate(divide="ignore", invalid="ignore"):
            per_p = 1.0 / np.abs(F[:, :, 0])
            if not self.timed:  # p is σ: times σ̇ at the time of σ
                per_p = per_p * self.track.rate_at_fraction(p.ravel(), np.repeat(rows, theta.size)).reshape(p.shape)
            joint = np.max(np.abs(F[:, :, 1 : 1 + n]), axis=2) * per_p
            base = 2.0 * np.linalg.norm(F[:, :, 1 + n :], axis=2) * per_p
            scale = np.zeros(n) if self.rate_scale is None else self.rate_scale
            ratio = np.max(np.abs(F[:, :, 1 : 1 + n]) * scale, axis=2) * per_p
        peaks = np.stack([joint, base, ratio], axis=2)  # (M, θ, 3)
        end = self.p_end if np.ndim(self.p_end) == 0 else self.p_end[rows][:, None]
        peaks[(p < 0.0) | (p > end)] = 0.0  # the step's part past the path's end (where the event stops it)
        peaks = np.where(np.isfinite(peaks), peaks, np.inf).max(axis=1)
        self.peaks[rows] = np.maximum(self.peaks[rows], peaks)  # a step's rows are distinct samples
        super()._accept(st, step)


def _starts(scan, approach: Approach, quaternions: np.ndarray, start=None):
    """(joint angles or None, reason or None, start point [m]) per attitude: IK at path.start on the branch, the
    configuration's initial.q where ``capture.start`` is ``posture``, or the state ``start`` (q, attitude) given."""
    from ffsr_pin.analysis.classify import start_states

    K = len(quaternions)
    if start is not None or approach.settings.start == "posture":
        q = np.asarray(scan.config.initial.q if start is None else start[0], dtype=float)
        points = [scan.follower.ee_inertial(q, e)[: approach.dimension] for e in quaternions]
        return [q.copy() for _ in range(K)], [None] * K, np.array(points)
    joints, reasons = start_states(scan, quaternions)
    return joints, reasons, np.tile(np.asarray(scan.path.start, dtype=float), (K, 1))


def classify_window(
    problem: Problem,
    approach: Approach,
    times: np.ndarray,
    quaternions: np.ndarray,
    max_rate: float | np.ndarray | None = None,
    engine: bool = True,
    progress=None,
    start=None,
) -> WindowResult:
    """Every (T, attitude) of ``times`` (n,) [s] × ``quaternions`` (K, 4): IK once per attitude, then the approaches
    (module doc). ``problem``: the configuration's; ``progress(done, total)`` is called after each batch; ``start``:
    the start state (joint angles, attitude) itself, for one attitude (after a reorientation); ``max_rate``: the
    bound [rad/s] on every |q̇_i|, or each joint's (n,), +inf where none."""
    from ffsr_pin.analysis.classify import SCAN_SUBSTEPS, SCAN_TOLERANCES, scan_problem

    scan = scan_problem(problem)
    times, quaternions = np.asarray(times, dtype=float), np.asarray(quaternions, dtype=float).reshape(-1, 4)
    K = len(quaternions)
    joints, reasons, points = _starts(scan, approach, quaternions, start)
    samples = [
        WindowSample(float(T), quaternions[j], False, np.nan, reasons[j] or "", np.nan, start_point=points[j])
        for T in times
        for j in range(K)
    ]
    pairs = [(i, j) for i in range(len(times)) for j in range(K) if joints[j] is not None]
    first = approach_problem(
        scan,
        approach,
        approach.path(points[0], times[-1]),
        float(times[-1]),
        SCAN_TOLERANCES,
        substeps=SCAN_SUBSTEPS,
        diagnostics=False,
    )
    bound = np.broadcast_to(np.inf if max_rate is None else np.asarray(max_rate, dtype=float), (problem.robot.dof,))
    scale = np.where(np.isfinite(bound), 1.0 / bound, 0.0)
    if engine and supports(first.follower):
        _engine_pass(first, approach, times, points, joints, pairs, samples, K, progress, scale)
    else:
        _per_sample_pass(first, approach, times, points, joints, pairs, samples, K, progress, scale)
    for s in samples:
        if s.admissible and s.rate_ratio > 1.0 + 1e-6:
            s.admissible, s.stop_reason = False, "max_rate"
    return WindowResult(times, quaternions, samples, approach.settings.objective, problem.robot.planar)


def _engine_pass(first, approach, times, points, joints, pairs, samples, K, progress, scale) -> None:
    """All pairs through the batched engine, :data:`ENGINE_CHUNK` at a time, with the engine's own tolerances and
    measure sampling, as a scan's (h_CM ≠ 0 too: in time, each sample ends at its own approach's duration)."""
    # One lockstep per chunk, not the engine's refilled window of 256: bench_capture measured 0.76 ms a pair with
    # the window and 0.56 ms in one lockstep (64 T x 64 attitudes), as the approaches end within a few steps alike.
    peaks = PeakRates(first.follower, window=ENGINE_CHUNK)
    peaks.rate_scale = scale
    groups = [pairs[k : k + ENGINE_CHUNK] for k in range(0, len(pairs), ENGINE_CHUNK)]
    done = 0
    for group in groups:
        rows_t, rows_a = np.array([p[0] for p in group]), np.array([p[1] for p in group])
        paths = approach.paths(points[rows_a], times[rows_t])
        if peaks.follower.orientation == "moving":  # a pose task: each pair its grasp frame's orientation
            peaks.tasks = approach.orientation_tasks(paths)
        Q = np.array([joints[j] for j in rows_a])
        attitudes = np.array([samples[j].quaternion for j in rows_a])
        result = peaks.follow(Q, attitudes, stop_at_margin=True, paths=paths)
        for m, (i, j) in enumerate(group):
            s = samples[i * K + j]
            s.admissible, s.min_abs_measure = bool(result.admissible[m]), float(result.min_abs_measure[m])
            s.stop_reason, s.stop_fraction = result.stop_reason[m], float(result.stop_fraction[m])
            s.max_joint_rate, s.base_rate_deg_s = float(peaks.peaks[m, 0]), float(np.degrees(peaks.peaks[m, 1]))
            s.rate_ratio = float(peaks.peaks[m, 2])
            if result.pointing_min_deg.size:
                s.pointing_margin_deg = float(result.pointing_min_deg[m].min())
            s.start_joint_angles = joints[j]
            if result.reached[m]:
                s.end_joint_angles, s.end_quaternion = result.end_joint_angles[m], result.end_quaternions[m]
        done += len(group)
        if progress is not None:
            progress(done, len(pairs))


def retarget(follower, approach: Approach, path, capture_time: float) -> None:
    """Point ``follower`` at another approach ``path`` (and, for a pose task, its orientation)."""
    follower.path = path
    if follower.orientation == "moving":
        follower.orientation_task = approach.orientation_task(path, capture_time)


def follow_peaks(follower, result, scale) -> tuple[float, float, float]:
    """(peak |q̇|∞ [rad/s], peak |ω0| [rad/s], peak max_i |q̇_i| ``scale_i``) at the samples of a per-sample
    ``result``."""
    joint = base = ratio = 0.0
    for p, q, e in zip(result.times if follower.timed else result.fractions, result.joint_angles, result.quaternions):
        qdot, omega = follower.rates(float(p), q, e, orientation=result.orientation)
        rate = follower.per_second(float(p))
        joint, base = max(joint, float(np.max(np.abs(qdot))) * rate), max(base, float(np.linalg.norm(omega)) * rate)
        ratio = max(ratio, float(np.max(np.abs(qdot) * scale)) * rate)
    return joint, base, ratio


def _per_sample_pass(first, approach, times, points, joints, pairs, samples, K, progress, scale) -> None:
    """The reference: each pair by the per-sample follower (scan tolerances, stopped at the margin)."""
    follower = first.follower
    for done, (i, j) in enumerate(pairs, start=1):
        s = samples[i * K + j]
        retarget(follower, approach, approach.path(points[j], times[i]), float(times[i]))
        try:
            result = follower.follow(joints[j], s.quaternion, stop_at_margin=True)
        except FfsrError as error:
            s.stop_reason = error.reason
            continue
        s.admissible, s.min_abs_measure = result.admissible, result.min_abs_measure
        s.stop_reason, s.stop_fraction = result.stop_reason, result.stop_fraction
        joint, base, s.rate_ratio = follow_peaks(follower, result, scale)
        s.max_joint_rate, s.base_rate_deg_s = joint, float(np.degrees(base))
        s.pointing_margin_deg = min((p.min_margin_deg for p in result.pointing), default=None)
        s.start_joint_angles = joints[j]
        if result.reached:
            s.end_joint_angles, s.end_quaternion = result.end.joint_angles, result.end.quaternion
        if progress is not None:
            progress(done, len(pairs))


def chaser_state_at_grasp(follower, approach: Approach, sample: WindowSample) -> tuple[np.ndarray, np.ndarray]:
    """The chaser's Pinocchio (q, v) at the end of ``sample``'s approach (its end state, its rates of eq 8 there;
    the base placed so that the CM stays at the origin, its linear velocity from zero linear momentum)."""
    from ffsr_pin.dynamics.state import space_model
    from ffsr_pin.dynamics.trajectory import rates_in_time
    from ffsr_pin.model.robot import base_linear_velocity

    retarget(follower, approach, approach.path(sample.start_point, sample.capture_time), sample.capture_time)
    orientation = follower.orientation_profile(sample.start_joint_angles, sample.quaternion, 0.0)
    q_end, quaternion = sample.end_joint_angles, att.normalised(sample.end_quaternion)
    qdot, omega = rates_in_time(follower, follower.path.duration, q_end, quaternion, orientation=orientation)
    robot = follower.robot
    q = robot.pinocchio_configuration(q_end, quaternion, robot.base_position_for_fixed_cm(q_end, quaternion))
    v = np.concatenate([np.zeros(3), omega, qdot])
    model = space_model(robot.model)
    v[:3] = base_linear_velocity(model, model.createData(), q, v)
    return q, v


def contact_impulses(problem: Problem, approach: Approach, window: WindowResult, grasp: str) -> None:
    """The angular impulse the base receives at the grasp, for every admissible sample (the objective ``impulse``;
    Ma, Flores-Abad & Pham): the grasp's ``impulseDynamics`` (:func:`~ffsr_pin.capture.contact.impact`) at the end
    state of its approach, and the jump |Δω0| [deg/s] of the base's angular velocity it makes (one number in one
    unit, where λ mixes N s and N m s)."""
    from ffsr_pin.capture.contact import impact
    from ffsr_pin.capture.stack import two_body_model

    two = two_body_model(problem.robot, problem.config.target)
    follower = None
    for sample in window.samples:
        if not sample.admissible:
            continue
        if follower is None:
            path = approach.path(sample.start_point, sample.capture_time)
            follower = approach_problem(problem, approach, path, sample.capture_time).follower
        q, v = chaser_state_at_grasp(follower, approach, sample)
        target = approach.motion.state(sample.capture_time + approach.settings.track_s)
        result = impact(two, two.configuration(q, target), two.velocity(v, target), grasp)
        sample.impulse = float(np.degrees(np.linalg.norm(result.base_angular_velocity_jump)))
    window.refresh()
