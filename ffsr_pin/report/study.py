"""One study of a configuration: every computation a report shows, run once and kept in a small dataclass.

The study answers "which initial attitudes are safe for this motion?" with the toolkit's own functions:

- the paper's method (``plan``): section IV's θ0 intervals for a planar robot, section V's tangent starts and
  the most robust start for a spatial one;
- a scan of initial attitudes (a θ0 grid or an SO(3) grid), whose admissible fraction is given with its
  Wilson score interval (95 %) for a spatial robot, where the fraction is an estimate;
- the recommended start, followed accurately; the worst sampled start, followed to its end or to the dynamic
  singularity (DS) it meets; a singular motion to show next to the recommended one, where one exists;
- the joint torques of the recommended motion (eq 3) and their forward-dynamics replay;
- the meshcat animation of both motions, as meshcat's self-contained HTML page;
- with ``target:`` and ``capture:`` sections, the capture (:mod:`ffsr_pin.report.capture`).

Nothing here writes a file or prints; ``ffsr report`` (cli/report.py) does.
"""

from __future__ import annotations

import importlib.metadata
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.errors import FfsrError, InputValueError
from ffsr_pin.model import attitude as att

if TYPE_CHECKING:
    from ffsr_pin.analysis.classify import ScanSample
    from ffsr_pin.analysis.scan import ScanResult
    from ffsr_pin.dynamics import TorqueResult
    from ffsr_pin.follow.accurate import FollowResult
    from ffsr_pin.manoeuvre.mission import MissionResult
    from ffsr_pin.planners.base import Plan, Recommended
    from ffsr_pin.problem import Problem
    from ffsr_pin.report.capture import CaptureStudy

CONFIDENCE = 0.95
"""Confidence level of the admissible fraction's interval."""
SINGULAR_TRIES = 6
"""Inadmissible samples followed (earliest stop first) when looking for a motion that meets a DS."""
TORQUE_SAMPLES = 401
"""Time samples of the torque trajectory: enough for smooth curves on a page."""
PACKAGES = ("ffsr_pin", "pin", "numpy", "scipy", "matplotlib", "meshcat")


@dataclass
class Start:
    """An initial state at A: attitude [e1, e2, e3, n], joint angles [rad], and how it was chosen."""

    label: str
    quaternion: np.ndarray
    joint_angles: np.ndarray | None
    min_abs_measure: float
    robustness_deg: float | None = None
    planar: bool = False

    @property
    def theta0_deg(self) -> float:
        return float(np.degrees(att.planar_angle(self.quaternion)) % 360.0)


@dataclass
class Study:
    """Everything a report shows about one configuration (see the module docstring)."""

    config_path: Path
    config_text: str
    problem: Problem
    robot_info: dict
    plan: Plan | None
    """None where the plan's method holds on straight lines only (``plan_json`` then says so)."""
    plan_json: dict
    scan: ScanResult
    admissible_fraction: float
    fraction_interval: tuple[float, float]
    recommended: Start
    recommended_run: FollowResult
    worst: Start | None
    worst_run: FollowResult | None
    singular_run: FollowResult | None
    torques: TorqueResult | None
    torque_error: str | None
    animation_html: str | None
    """meshcat's page of the motions (None: left out of the report)."""
    animation_info: dict | None
    versions: dict[str, str]
    seconds: dict[str, float] = field(default_factory=dict)
    mission: MissionResult | None = None
    """The mission from the given start attitude (the report's mission section): a MissionResult, or None."""
    mission_error: str | None = None
    """Why there is no mission (its planning failed), or None."""
    capture: CaptureStudy | None = None
    """The capture of the configuration's target (the report's capture section), or None without one."""

    @property
    def planar(self) -> bool:
        return bool(self.problem.robot.planar)


def wilson_interval(successes: int, trials: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (scipy's ``binomtest``)."""
    from scipy.stats import binomtest

    if trials == 0:
        return (0.0, 1.0)
    ci = binomtest(successes, trials).proportion_ci(confidence_level=confidence, method="wilson")
    return float(ci.low), float(ci.high)


def package_versions() -> dict[str, str]:
    out = {}
    for name in PACKAGES:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def _same_attitude(a, b) -> bool:
    """q and −q are one attitude."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return bool(abs(abs(float(a @ b)) - 1.0) < 1e-9)


def _robustness_deg(start: Start, recommended: Recommended | None, scan_json: dict) -> float | None:
    """``robustness_deg`` of the recommended start, when the plan or the scan result carries it for that start.

    A plan gives it with its ``recommended`` start; a scan (its JSON, ``scan_json``) for its best sample
    (``robustness_centre``).
    """
    if recommended is not None and recommended.robustness_deg is not None:
        return recommended.robustness_deg
    if scan_json.get("robustness_deg") is None:
        return None
    centre = scan_json.get("robustness_centre") or {}
    if "quaternion" in centre:
        quaternion = centre["quaternion"]
    elif "theta0_deg" in centre:
        quaternion = att.planar_quaternion(np.radians(centre["theta0_deg"]))
    else:
        return None
    return float(scan_json["robustness_deg"]) if _same_attitude(quaternion, start.quaternion) else None


def _recommended(problem: Problem, plan: Plan | None, scan: ScanResult) -> Start:
    """The plan's recommended start if it has one, else the scan's sample with the largest min |measure|."""
    planar = problem.robot.planar
    recommended = None if plan is None else plan.recommended
    if recommended is not None:  # planar: the middle of the widest admissible interval, its |S| not yet known
        start = Start(
            recommended.how,
            recommended.quaternion,
            recommended.joint_angles,
            float("nan") if recommended.min_abs_measure is None else recommended.min_abs_measure,
            None,
            planar,
        )
    else:
        admissible = [s for s in scan.samples if s.admissible]
        if not admissible:
            raise FfsrError(
                f"{problem.config.source}: no sampled initial attitude is admissible, so there is no start to recommend"
            )
        best = max(admissible, key=lambda s: s.min_abs_measure)
        start = Start(
            "scan sample with the largest min |measure|",
            best.quaternion,
            best.joint_angles,
            best.min_abs_measure,
            None,
            planar,
        )
    start.robustness_deg = _robustness_deg(start, recommended, scan.to_json())
    return start


def scan_intervals(scan) -> tuple[list[list[float]], list[list[float]]]:
    """(admissible, inadmissible) θ0 intervals [deg] of a planar scan on an even grid: runs of samples of one
    class, each edge half-way between two samples of different classes (the grid's resolution)."""
    theta = np.array([s.theta0_deg for s in scan.samples]) % 360.0
    order = np.argsort(theta)
    theta, classes = theta[order], [bool(scan.samples[i].admissible) for i in order]
    if all(classes) or not any(classes):
        return ([[0.0, 360.0]], []) if classes[0] else ([], [[0.0, 360.0]])
    n = len(theta)
    edges = [((theta[k] + (theta[(k + 1) % n] + (360.0 if k + 1 == n else 0.0))) / 2.0) % 360.0 for k in range(n)]
    admissible, inadmissible = [], []
    changes = [k for k in range(n) if classes[k] != classes[(k + 1) % n]]  # the class changes after sample k
    for a, b in zip(changes, changes[1:] + changes[:1]):
        (admissible if classes[(a + 1) % n] else inadmissible).append([float(edges[a]), float(edges[b])])
    return admissible, inadmissible


def _worst_order(scan) -> list:
    """Followed samples, worst first: smallest min |measure|, then earliest stop (a stopped run is capped at |S0|)."""
    followed = [s for s in scan.samples if s.joint_angles is not None and np.isfinite(s.min_abs_measure)]
    return sorted(followed, key=lambda s: (s.min_abs_measure, s.stop_fraction))


def _follow(problem: Problem, sample: ScanSample) -> FollowResult:
    return problem.follower.follow(sample.joint_angles, sample.quaternion)


def run_study(
    config_path: str | Path,
    samples: int | None = None,
    workers: int | None = None,
    playback: float = 6.0,
    animation: bool = True,
    mission_from: tuple | None = None,
    capture_attitudes: int | None = None,
) -> Study:
    """Run every computation of a report on the configuration at ``config_path``.

    ``mission_from``: (θ0 [deg] or None, quaternion or None), a start from which the mission (the reorientation to
    the recommended start, then the path; :mod:`ffsr_pin.manoeuvre.mission`) is planned too.

    ``samples``: attitudes of the scan (default: ``scan.samples`` of the configuration). ``animation``: also
    the meshcat scene (with the robot's meshes, the largest part of the page for a robot such as the UR5).

    ``capture_attitudes``: initial attitudes scanned with each capture time, when the configuration has ``target:``
    and ``capture:`` sections (default :data:`~ffsr_pin.report.capture.DEFAULT_ATTITUDES`); with ``mission_from``
    the capture, too, starts from that attitude: the base reoriented first (as ``ffsr capture`` does from a given start).
    """
    from ffsr_pin.analysis.scan import scan_attitudes, scan_theta0
    from ffsr_pin.config import load_config
    from ffsr_pin.model.robot import robot_summary
    from ffsr_pin.model.so3 import so3_grid
    from ffsr_pin.problem import Problem
    from ffsr_pin.viz import Run, scene_html

    seconds: dict[str, float] = {}
    clock = time.perf_counter()

    def lap(name: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        seconds[name] = now - clock
        clock = now

    config_path = Path(config_path)
    config = load_config(config_path)
    config_text = config_path.read_text(encoding="utf-8")
    samples = config.scan.samples if samples is None else samples
    workers = config.scan.workers if workers is None else workers
    problem = Problem.from_config(config, load_visuals=animation)
    planar = problem.robot.planar
    if mission_from is not None:  # the mission's start, checked before the plan and the scan it would follow
        try:
            problem.attitude(*mission_from)
        except FfsrError as error:
            raise InputValueError(f"the mission's start: {error}", option="mission_start") from None
    from ffsr_pin.report.capture import DEFAULT_ATTITUDES, run_capture_study, wants_capture

    if wants_capture(config):  # its settings and the window's reach, checked before the plan and the scan
        from ffsr_pin.intercept.plan import capture_setup

        capture_setup(problem)
    lap("load")

    from ffsr_pin.errors import StraightLineRequired
    from ffsr_pin.planners import plan as make_plan

    try:  # what ``ffsr plan`` runs: section IV (and the edge finder) or section V; on curves their fallbacks
        plan = make_plan(problem)
        plan_json = plan.to_json()
    except StraightLineRequired as error:  # a method that holds on lines only: the verdict comes from the scan
        plan = None
        plan_json = {
            "measure": problem.follower.measure_name,
            "margin": float(problem.follower.margin),
            "note": str(error),
        }
    lap("plan")

    scan = (
        scan_theta0(config, samples, workers, progress=False)
        if planar
        else scan_attitudes(config, so3_grid(samples), workers, progress=False)
    )
    admissible_count = int(sum(s.admissible for s in scan.samples))
    lap("scan")

    recommended = _recommended(problem, plan, scan)
    joint_angles = (
        recommended.joint_angles
        if recommended.joint_angles is not None
        else problem.start_joint_angles(recommended.quaternion)
    )
    recommended_run = problem.follower.follow(joint_angles, recommended.quaternion)
    recommended.joint_angles = recommended_run.start.joint_angles
    if not np.isfinite(recommended.min_abs_measure):  # a planar plan's recommendation: min |S| of its motion
        recommended.min_abs_measure = recommended_run.min_abs_measure
    worst = worst_run = singular_run = None
    ranked = _worst_order(scan)
    if ranked:
        sample = ranked[0]
        worst_run = _follow(problem, sample)
        worst = Start(
            "scan sample with the smallest min |measure|",
            sample.quaternion,
            sample.joint_angles,
            worst_run.min_abs_measure,
            planar=planar,
        )
        if worst_run.singular_point is not None:
            singular_run = worst_run
        else:
            tries = sorted((s for s in ranked if not s.admissible and s is not sample), key=lambda s: s.stop_fraction)
            for candidate in tries[:SINGULAR_TRIES]:
                run = _follow(problem, candidate)
                if run.singular_point is not None:
                    singular_run = run
                    break
    lap("follow")

    from ffsr_pin.dynamics import joint_torques

    torques, torque_error = None, None
    try:
        torques = joint_torques(
            problem.follower, recommended_run.start.joint_angles, recommended.quaternion, samples=TORQUE_SAMPLES
        )
    except FfsrError as error:
        torque_error = str(error)
    lap("torques")

    mission, mission_error = None, None
    if mission_from is not None:
        from ffsr_pin.manoeuvre.mission import mission_problem
        from ffsr_pin.manoeuvre.reorient import default_tolerance_deg

        try:  # to the recommended start, as ``ffsr reorient`` aims by default (without planning again)
            mission = mission_problem(
                problem,
                samples=TORQUE_SAMPLES,
                from_theta0_deg=mission_from[0],
                from_quaternion=mission_from[1],
                to_quaternion=recommended.quaternion,
                tolerance_deg=default_tolerance_deg(recommended.robustness_deg),
            )
        except FfsrError as error:
            mission_error = str(error)
        lap("mission")

    capture = None
    if wants_capture(config):
        attitudes = DEFAULT_ATTITUDES if capture_attitudes is None else capture_attitudes
        capture = run_capture_study(problem, attitudes, animation, from_attitude=mission_from)
        lap("capture")

    def label(prefix: str, start_quaternion) -> str:
        if planar:
            return f"{prefix}: θ0 = {float(np.degrees(att.planar_angle(start_quaternion)) % 360.0):.1f}°"
        return f"{prefix}: ε = {np.round(start_quaternion, 4).tolist()}"

    runs = [Run(label("recommended", recommended.quaternion), recommended_run)]
    if singular_run is not None:
        runs.append(Run(label("singular", singular_run.start.quaternion), singular_run))
    animation_html, info = (
        scene_html(problem.robot, problem.path, runs, playback=playback) if animation else (None, None)
    )
    lap("animation")

    return Study(
        config_path=config_path,
        config_text=config_text,
        problem=problem,
        robot_info=robot_summary(problem.robot),
        plan=plan,
        plan_json=plan_json,
        scan=scan,
        admissible_fraction=scan.admissible_fraction,
        fraction_interval=wilson_interval(admissible_count, len(scan.samples)),
        recommended=recommended,
        recommended_run=recommended_run,
        worst=worst,
        worst_run=worst_run,
        singular_run=singular_run,
        torques=torques,
        torque_error=torque_error,
        animation_html=animation_html,
        animation_info=None if info is None else info.to_json(),
        versions=package_versions(),
        seconds=seconds,
        mission=mission,
        mission_error=mission_error,
        capture=capture,
    )
