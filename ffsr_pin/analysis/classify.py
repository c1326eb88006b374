"""Classify initial attitudes: IK at A on the configured branch, follow the path, admissible or not.

Two ways that mean the same (tested against each other):

- :func:`classify`, one attitude with the per-sample follower (the reference);
- :func:`classify_chunk`, the unit of work of scans and campaigns: a chunk of a few hundred attitudes with the
  batched engine (batched IK at A, then one batched follow). A process builds its problem (one model and its
  data) once and is then handed chunks.

Each returns :class:`ScanSample` s. A scan's problem (:func:`scan_problem`) follows with ``SCAN_TOLERANCES``
and stops as soon as the outcome is known (|measure| falls to |S0|).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ffsr_pin.config import Config
from ffsr_pin.errors import FfsrError
from ffsr_pin.follow.engine import engine_for
from ffsr_pin.follow.ik.start import start_states
from ffsr_pin.model import attitude as att
from ffsr_pin.problem import Problem

SCAN_TOLERANCES = dict(method="DOP853", rtol=1e-6, atol=1e-8)
"""Tolerances of a scan: about 8 steps along the path; the classification agrees with ACCURATE re-integration."""
SCAN_SUBSTEPS = 12
"""Points per integrator step at which |measure| is sampled for min |measure|."""


@dataclass
class ScanSample:
    """One initial attitude and its outcome. ``min_abs_measure`` is down to |S0| at most when stopped early."""

    quaternion: np.ndarray
    admissible: bool
    reached: bool
    min_abs_measure: float
    stop_fraction: float
    stop_reason: str
    joint_angles: np.ndarray | None = None
    theta0_deg: float | None = None
    pointing_stop: str | None = None
    """The pointing constraint that stopped the motion (stop reason ``pointing``), else None."""
    pointing_margin_deg: float | None = None
    """The smallest margin [deg] of every pointing constraint along the motion (up to where it stopped); None
    without constraints or where nothing was followed."""

    def to_json(self) -> dict:
        out = {
            "admissible": self.admissible,
            "reached": self.reached,
            "min_abs_measure": self.min_abs_measure,
            "stop_fraction": self.stop_fraction,
            "stop_reason": self.stop_reason,
        }
        if self.pointing_stop is not None:
            out["pointing_stop"] = self.pointing_stop
        if self.pointing_margin_deg is not None:
            out["pointing_margin_deg"] = self.pointing_margin_deg
        if self.theta0_deg is not None:
            out["theta0_deg"] = self.theta0_deg
        else:
            out["quaternion"] = [float(x) for x in self.quaternion]
        return out


def classify(problem: Problem, quaternion: np.ndarray, stop_at_margin: bool = True) -> ScanSample:
    """Inverse kinematics at A on the configured branch, follow, classify."""
    theta0 = float(np.degrees(att.planar_angle(quaternion))) if problem.robot.planar else None
    try:
        joint_angles = problem.start_joint_angles(quaternion)
        result = problem.follower.follow(joint_angles, quaternion, stop_at_margin=stop_at_margin)
    except FfsrError as error:  # no branch at A, singular start: this attitude cannot be used
        reason = error.reason
        return ScanSample(
            quaternion, False, False, np.nan, np.nan, reason, None, theta0
        )  # nothing followed: null in JSON
    return ScanSample(
        quaternion=quaternion,
        admissible=result.admissible,
        reached=result.reached,
        min_abs_measure=result.min_abs_measure,
        stop_fraction=result.stop_fraction,
        stop_reason=result.stop_reason,
        joint_angles=result.start.joint_angles,
        theta0_deg=theta0,
        pointing_stop=None if result.pointing_stop is None else result.pointing_stop["name"],
        pointing_margin_deg=min((p.min_margin_deg for p in result.pointing), default=None),
    )


def scan_problem(source: Config | Problem, urdf_text: str | None = None) -> Problem:
    """The problem of a configuration, following with ``SCAN_TOLERANCES`` and no momentum diagnostic.

    ``source``: a configuration, or a problem already built from one (its robot is not loaded again).
    ``urdf_text``: the robot's URDF text, to build it from instead of the configuration's files.
    """
    if isinstance(source, Problem):  # built once per problem: a process forked after it inherits its tables
        if source.caches.scan_variant is None:
            source.caches.scan_variant = source.variant(SCAN_TOLERANCES, substeps=SCAN_SUBSTEPS, diagnostics=False)
        return source.caches.scan_variant
    return Problem.from_config(
        source, tolerances=SCAN_TOLERANCES, urdf_text=urdf_text, substeps=SCAN_SUBSTEPS, diagnostics=False
    )


def prepared_scan_problem(source: Problem) -> Problem:
    """The scan problem of ``source`` with its engine and its IK seed table built (where they apply): what a pool's
    processes forked after this call share, instead of each building its own (about 0.1 s of CPU per process
    for Example 2's table)."""
    problem = scan_problem(source)
    if engine_for(problem) is not None:
        start_states(problem, np.array([[0.0, 0.0, 0.0, 1.0]]))  # the first IK of a problem builds its seed table
    return problem


_CACHE: dict = {}


def _problem(problem_or_config):
    if not isinstance(problem_or_config, Config):
        return problem_or_config
    cached = _CACHE.get("problem")
    if cached is None or _CACHE.get("config") != problem_or_config:
        cached = scan_problem(problem_or_config)
        _CACHE.update(config=problem_or_config, problem=cached)
    return cached


def classify_chunk(problem_or_config, quaternions: np.ndarray, stop_at_margin: bool = True) -> list:
    """Classify each initial attitude of ``quaternions`` (K, 4): IK at A on the configured branch, then follow.

    ``problem_or_config``: a :class:`~ffsr_pin.problem.Problem`, or a configuration (its scan problem is built
    once per process and reused). Where the engine does not apply (see
    :func:`~ffsr_pin.follow.engine.supports`) the per-sample follower classifies.
    """
    problem = _problem(problem_or_config)
    quaternions = np.asarray(quaternions, dtype=float).reshape(-1, 4)
    engine = engine_for(problem)
    if engine is None:
        return [classify(problem, q, stop_at_margin) for q in quaternions]
    planar = problem.robot.planar
    theta = [float(np.degrees(att.planar_angle(q))) if planar else None for q in quaternions]
    joints, reasons = start_states(problem, quaternions)
    ok = [k for k, q in enumerate(joints) if q is not None]
    samples: list = [None] * len(quaternions)
    for k, reason in enumerate(reasons):
        if reason is not None:
            samples[k] = ScanSample(quaternions[k], False, False, np.nan, np.nan, reason, None, theta[k])
    if ok:
        result = engine.follow(np.array([joints[k] for k in ok]), quaternions[ok], stop_at_margin=stop_at_margin)
        for i, k in enumerate(ok):
            singular_start = result.stop_reason[i] == "singular_start"
            samples[k] = ScanSample(
                quaternion=quaternions[k],
                admissible=bool(result.admissible[i]),
                reached=bool(result.reached[i]),
                min_abs_measure=float(result.min_abs_measure[i]),
                stop_fraction=float(result.stop_fraction[i]),
                stop_reason=result.stop_reason[i],
                joint_angles=None if singular_start else joints[k],
                theta0_deg=theta[k],
                pointing_stop=result.pointing_stop[i],
                pointing_margin_deg=float(result.pointing_min_deg[i].min()) if result.pointing_min_deg.size else None,
            )
    return samples


__all__ = [
    "SCAN_TOLERANCES",
    "SCAN_SUBSTEPS",
    "ScanSample",
    "classify",
    "classify_chunk",
    "prepared_scan_problem",
    "scan_problem",
    "start_states",
]
