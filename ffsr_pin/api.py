"""The Python API, shaped like the CLI: load a problem, then ``follow``, ``plan``, ``scan`` and ``torques``.

Each method returns the result object whose ``to_json()`` is what the matching ``ffsr`` command prints
as JSON (:class:`~ffsr_pin.follow.accurate.FollowResult`, :class:`~ffsr_pin.planners.planar.PlanarPlan` /
:class:`~ffsr_pin.planners.edges.EdgePlan` / :class:`~ffsr_pin.planners.spatial.SpatialPlan`,
:class:`~ffsr_pin.analysis.scan.ScanResult`, :class:`~ffsr_pin.dynamics.TorqueResult`)::

    import ffsr_pin

    study = ffsr_pin.load("configs/example1.yaml")   # or a dict with the same keys
    run = study.follow(theta0_deg=150.0)              # meets a DS: run.reached is False
    band = study.plan().inadmissible_deg              # [[80.45, 270.96]]

Errors are :class:`~ffsr_pin.errors.FfsrError` subclasses with a ``reason`` code.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ffsr_pin import bounds
from ffsr_pin.config import Config, load_config, parse_config
from ffsr_pin.errors import ConfigError, InputValueError
from ffsr_pin.problem import Problem
from ffsr_pin.processes import check_workers
from ffsr_pin.quoting import quoted

MANOEUVRE_ARGUMENTS = (
    "from_theta0_deg",
    "from_quaternion",
    "from_q",
    "to_theta0_deg",
    "to_quaternion",
    "tolerance_deg",
    "max_rate",
    "max_torque",
    "duration",
    "objective",
)
"""The arguments :meth:`Study.reorient` and :meth:`Study.mission` share (those of ``ffsr reorient``'s flags)."""

if TYPE_CHECKING:
    from ffsr_pin.planners.base import Plan, Recommended


@dataclass(frozen=True)
class Study:
    """One configuration's problem (robot, path, measure, margin, h_CM, branch) and what can be asked of it."""

    problem: Problem

    @property
    def config(self) -> Config:
        return self.problem.config

    def attitude(self, theta0_deg: float | None = None, quaternion=None) -> np.ndarray:
        """The start attitude [e1, e2, e3, n]: θ0 [deg] (planar), a quaternion, or the configuration's ``initial``."""
        if theta0_deg is not None:
            theta0_deg = bounds.ANGLE_DEG.check(theta0_deg, "theta0_deg", option="attitude")
        if quaternion is not None:
            quaternion = bounds.check_numbers(
                quaternion, 4, "quaternion", "Euler parameters [e1, e2, e3, n]", option="attitude"
            )
        return self.problem.attitude(theta0_deg, quaternion)

    def follow(self, theta0_deg: float | None = None, quaternion=None, q=None, to: str = "end"):
        """``ffsr follow``: integrate eqs (8)–(9) along the path from the start (or from state ``q`` [rad] on the
        path, at the given attitude) to its ``to`` end; a :class:`~ffsr_pin.follow.accurate.FollowResult`."""
        if to not in ("end", "start"):
            raise InputValueError(f"to must be 'end' or 'start', got {quoted(to)}", option="to")
        attitude = self.attitude(theta0_deg, quaternion)
        follower = self.problem.follower
        if q is not None:
            joint_angles = bounds.check_numbers(q, self.problem.robot.dof, "q", "joint angles [rad]", option="q")
            fraction = follower.check_on_path(joint_angles, attitude)
        else:
            fraction = 0.0 if to == "end" else 1.0
            joint_angles = self.problem.start_joint_angles(attitude, fraction)
        return follower.follow(joint_angles, attitude, start_fraction=fraction, to=to)

    def plan(self) -> Plan:
        """``ffsr plan``: the admissible initial attitudes (see :func:`ffsr_pin.planners.plan`)."""
        from ffsr_pin.planners import plan

        return plan(self.problem)

    def scan(self, samples: int | None = None, workers: int | None = None, progress: bool = False):
        """``ffsr scan``: every initial attitude on a grid (θ0 planar, SO(3) spatial); a ScanResult."""
        from ffsr_pin.analysis.scan import scan_grid

        samples = (
            self.config.scan.samples
            if samples is None
            else bounds.SCAN_SAMPLES.check(samples, "samples", option="samples")
        )
        bounds.check_sample_memory(samples, bounds.SCAN_BYTES_PER_SAMPLE, "samples", option="samples")
        workers = self.config.scan.workers if workers is None else check_workers(workers, "workers")
        return scan_grid(self.config, samples, workers=workers, progress=progress, planar=self.problem.robot.planar)

    def torques(self, theta0_deg: float | None = None, quaternion=None, samples: int | None = None):
        """``ffsr torques``: joint torques along the motion (eq 3) and their forward-dynamics replay."""
        from ffsr_pin.dynamics import DEFAULT_SAMPLES, joint_torques

        samples = (
            DEFAULT_SAMPLES if samples is None else bounds.TORQUE_SAMPLES.check(samples, "samples", option="samples")
        )
        bounds.check_sample_memory(samples, bounds.TORQUE_BYTES_PER_SAMPLE, "samples", option="samples")
        attitude = self.attitude(theta0_deg, quaternion)
        joint_angles = self.problem.start_joint_angles(attitude)
        return joint_torques(self.problem.follower, joint_angles, attitude, samples=samples)

    def reorient(
        self,
        from_theta0_deg: float | None = None,
        from_quaternion=None,
        from_q=None,
        to_theta0_deg: float | None = None,
        to_quaternion=None,
        tolerance_deg: float | None = None,
        max_rate: float | None = None,
        max_torque: float | None = None,
        duration: float | None = None,
        samples: int | None = None,
        progress=None,
        objective: str | None = None,
    ):
        """``ffsr reorient``: an arm-only manoeuvre from the start state to the plan's recommended start (or the given
        target); a :class:`~ffsr_pin.manoeuvre.ReorientResult` (see :func:`ffsr_pin.manoeuvre.reorient.reorient_problem`).
        ``objective``: ``"travel"`` (the default) or ``"torque"``, what it is chosen by among the manoeuvres that
        reach the target (:mod:`ffsr_pin.manoeuvre.economy`)."""
        from ffsr_pin.manoeuvre.reorient import reorient_problem

        arguments = self._manoeuvre_arguments({k: v for k, v in locals().items() if k in MANOEUVRE_ARGUMENTS})
        return reorient_problem(
            self.problem,
            samples=self._time_samples(samples, 1),
            progress=progress,
            recommended=self._recommended_unless(to_theta0_deg, to_quaternion),
            **arguments,
        )

    def _recommended_unless(self, to_theta0_deg: float | None, to_quaternion) -> Recommended | None:
        """The plan's recommended start, the manoeuvres' default target, when no target is given (else None)."""
        if to_theta0_deg is not None or to_quaternion is not None:
            return None
        from ffsr_pin.planners.default_target import recommended_start

        return recommended_start(self.problem)

    def _time_samples(self, samples, phases: int) -> int:
        """``samples`` time samples (default: the commands' 801) within the commands' bounds on time samples and the memory."""
        from ffsr_pin.dynamics import DEFAULT_SAMPLES

        samples = (
            DEFAULT_SAMPLES if samples is None else bounds.TORQUE_SAMPLES.check(samples, "samples", option="samples")
        )
        bounds.check_sample_memory(samples, phases * bounds.TORQUE_BYTES_PER_SAMPLE, "samples", option="samples")
        return samples

    def _manoeuvre_arguments(self, given: dict) -> dict:
        """The arguments of :meth:`reorient` and :meth:`mission` (``given``: name → value, the names of
        :data:`MANOEUVRE_ARGUMENTS`), each within its ``ffsr reorient`` flag's bounds."""

        def checked(value, bound: bounds.Bounds, name: str, option: str):
            return None if value is None else bound.check(value, name, option=option)

        def numbers(value, size: int, name: str, what: str, option: str):
            return None if value is None else bounds.check_numbers(value, size, name, what, option=option)

        euler, g = "Euler parameters [e1, e2, e3, n]", given
        return dict(
            from_theta0_deg=checked(g["from_theta0_deg"], bounds.ANGLE_DEG, "from_theta0_deg", "attitude"),
            from_quaternion=numbers(g["from_quaternion"], 4, "from_quaternion", euler, "attitude"),
            from_q=numbers(g["from_q"], self.problem.robot.dof, "from_q", "joint angles [rad]", "from_q"),
            to_theta0_deg=checked(g["to_theta0_deg"], bounds.ANGLE_DEG, "to_theta0_deg", "target"),
            to_quaternion=numbers(g["to_quaternion"], 4, "to_quaternion", euler, "target"),
            tolerance_deg=checked(g["tolerance_deg"], bounds.TOLERANCE_DEG, "tolerance_deg", "tolerance"),
            max_rate=checked(g["max_rate"], bounds.MAX_RATE, "max_rate", "limits"),
            max_torque=checked(g["max_torque"], bounds.MAX_TORQUE, "max_torque", "limits"),
            duration=checked(g["duration"], bounds.DURATION_S, "duration", "limits"),
            objective=self._objective(g["objective"]),
        )

    @staticmethod
    def _objective(objective) -> str | None:
        """``objective`` if it is None (the default) or one of the manoeuvres' objectives, else an InputValueError."""
        from ffsr_pin.manoeuvre.economy import OBJECTIVES

        if objective is not None and objective not in OBJECTIVES:
            raise InputValueError(
                f"objective must be one of {', '.join(OBJECTIVES)}, got {quoted(objective)}", option="objective"
            )
        return objective

    def mission(
        self,
        from_theta0_deg: float | None = None,
        from_quaternion=None,
        from_q=None,
        to_theta0_deg: float | None = None,
        to_quaternion=None,
        tolerance_deg: float | None = None,
        max_rate: float | None = None,
        max_torque: float | None = None,
        duration: float | None = None,
        samples: int | None = None,
        progress=None,
        objective: str | None = None,
    ):
        """``ffsr mission``: :meth:`reorient` (the same arguments: θ0 [deg], quaternions, q [rad], tolerance [deg],
        max rate [rad/s], max torque [N m], duration [s]), then the path from the state it reaches, as one timeline
        of ``samples`` time samples per phase; a :class:`~ffsr_pin.manoeuvre.mission.MissionResult`."""
        from ffsr_pin.manoeuvre.mission import mission_problem

        arguments = self._manoeuvre_arguments({k: v for k, v in locals().items() if k in MANOEUVRE_ARGUMENTS})
        return mission_problem(
            self.problem,
            samples=self._time_samples(samples, 2),
            progress=progress,
            recommended=self._recommended_unless(to_theta0_deg, to_quaternion),
            **arguments,
        )

    def capture(
        self,
        theta0_deg: float | None = None,
        quaternion=None,
        attitudes: int = 32,
        max_rate: float | None = None,
        max_torque: float | None = None,
        from_theta0_deg: float | None = None,
        from_quaternion=None,
        samples: int = 801,
        progress=None,
    ):
        """``ffsr capture``: the window of capture times with one attitude (θ0 [deg] or a quaternion) or ``attitudes``
        of a grid, the approach, the contact and the braking; a :class:`~ffsr_pin.intercept.run.CaptureRun` (its
        ``to_json()`` is the command's JSON)."""
        from ffsr_pin.intercept.run import run_capture

        one = None if theta0_deg is None and quaternion is None else self.attitude(theta0_deg, quaternion)
        reorient = None
        if from_theta0_deg is not None or from_quaternion is not None:
            reorient = {"from_theta0_deg": from_theta0_deg, "from_quaternion": from_quaternion}
        return run_capture(
            self.problem, one, attitudes, max_rate, max_torque, samples, reorient=reorient, progress=progress
        )

    def search(
        self,
        theta0_deg: float | None = None,
        quaternion=None,
        any_attitude: bool = False,
        settings=None,
        progress: bool = False,
    ):
        """``ffsr search``: a path from A to B admissible from the start (θ0 [deg], a quaternion, or the
        configuration's ``initial``; ``any_attitude`` searches the start too), by CMA-ES over the free waypoints;
        ``settings`` a :class:`~ffsr_pin.planners.search.SearchSettings` (its ``any_attitude`` is this argument's).
        A :class:`~ffsr_pin.planners.search.SearchResult`."""
        import dataclasses

        from ffsr_pin.planners.search import SearchSettings, search_path

        if any_attitude and (theta0_deg is not None or quaternion is not None):
            raise InputValueError("search: give a start attitude or any_attitude=True, not both", option="any_attitude")
        if not isinstance(any_attitude, bool):
            raise InputValueError(
                f"any_attitude must be True or False, got {quoted(any_attitude)}", option="any_attitude"
            )
        if settings is not None and not isinstance(settings, SearchSettings):
            raise InputValueError(f"settings must be a SearchSettings, got {quoted(settings)}")
        settings = dataclasses.replace(_checked_settings(settings or SearchSettings()), any_attitude=any_attitude)
        return search_path(self.problem, self.attitude(theta0_deg, quaternion), settings, progress=progress)


def _checked_settings(settings):
    """``settings`` (a SearchSettings) with every field within its ``ffsr search`` flag's bounds."""
    import dataclasses

    from ffsr_pin.paths.batched import BATCHED_TYPES

    if not (isinstance(settings.kind, str) and settings.kind in BATCHED_TYPES):
        raise InputValueError(f"settings.kind must be one of {', '.join(BATCHED_TYPES)}, got {quoted(settings.kind)}")
    return dataclasses.replace(
        settings,
        waypoints=bounds.SEARCH_WAYPOINTS.check(settings.waypoints, "settings.waypoints"),
        evaluations=bounds.SEARCH_EVALUATIONS.check(settings.evaluations, "settings.evaluations"),
        max_length_ratio=bounds.SEARCH_LENGTH_RATIO.check(settings.max_length_ratio, "settings.max_length_ratio"),
        clearance=bounds.SEARCH_CLEARANCE.check(settings.clearance, "settings.clearance"),
        population=bounds.SEARCH_POPULATION.check(settings.population, "settings.population"),
        seed=bounds.SEED.check(settings.seed, "settings.seed"),
        workers=check_workers(settings.workers, "settings.workers"),
    )


def load(source: str | Path | dict[str, Any], folder: str | Path | None = None) -> Study:
    """A :class:`Study` from a configuration file, or from a dict with the same keys (relative file names in it
    are taken from ``folder``, default the working directory)."""
    if not isinstance(source, (str, Path, dict)):
        raise ConfigError(f"load needs a configuration file name or a dict of its keys, got {quoted(source)}")
    if isinstance(source, dict):
        base = Path.cwd() if folder is None else Path(folder)
        config = parse_config(source, "<configuration dict>", base.resolve())
    else:
        config = load_config(source)
    return Study(Problem.from_config(config))


__all__ = ["Study", "load"]
