"""The per-sample follower's verdict on a candidate path (the configuration's accurate tolerances), and on the
configured path from the same start; computed ahead, on a core that the scoring leaves over.

The search's answer is the first of its best candidates that the per-sample follower finds admissible
(:func:`~ffsr_pin.planners.search.run.search_path`). Those follows need not wait for the last generation: with a
spare core (:func:`~ffsr_pin.planners.search.pool.scoring_workers`), :class:`Ahead` follows the configured path
from the given start as soon as the search begins, and the best admissible candidate of each generation while
the next ones are scored (one at a time, each in a forked child: :class:`~ffsr_pin.processes.CallBeside`). The
verification then reads the verdicts that are ready or under way and computes the others itself: the same
candidates in the same order, each verdict the same follower's, so the answer is the sequential one.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.errors import FfsrError
from ffsr_pin.model.reach import check_path_in_reach
from ffsr_pin.paths.batched import BATCHED_TYPES
from ffsr_pin.planners.keepout import KeepOut, trajectory_clearance
from ffsr_pin.planners.search.settings import SearchSpec
from ffsr_pin.problem import build_follower
from ffsr_pin.processes import CallBeside

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem


def follow_candidate(
    problem: Problem,
    spec: SearchSpec,
    points: np.ndarray,
    quaternion: np.ndarray,
    keep_out: KeepOut | None,
    names: list[str],
) -> dict:
    """One candidate followed by the per-sample follower (the configuration's accurate tolerances), with the
    exact reach check of its curve and its clearance from the body along the trajectory."""
    path = BATCHED_TYPES[spec.settings.kind](points[None], float(spec.config.path.duration)).path(0)
    out = {
        "path": path,
        "admissible": False,
        "min_abs_measure": float("nan"),
        "reached": False,
        "clearance_m": None,
        "rejected": None,
        "pointing_margin_deg": None,
        "joint_angles": spec.joint_angles,
        "stop_reason": "out_of_reach",
    }
    try:
        check_path_in_reach(path, spec.reach, names)
        joint_angles = spec.joint_angles if spec.joint_angles is not None else problem.start_joint_angles(quaternion)
        out["joint_angles"] = joint_angles
        follower = build_follower(problem.config, problem.robot, path, None, {})
        result = follower.follow(joint_angles, quaternion)
    except FfsrError as error:
        out["stop_reason"] = out["rejected"] = error.reason
        if out["joint_angles"] is None:
            out["joint_angles"] = np.full(problem.robot.dof, np.nan)
        return out
    clearance = None if keep_out is None else trajectory_clearance(keep_out, result.joint_angles)
    length_ok = path.length <= spec.settings.max_length_ratio * spec.line_length * (1.0 + 1e-9)
    clear = clearance is None or clearance >= spec.settings.clearance
    rejected = (
        None
        if result.admissible and length_ok and clear
        else "inside_margin"
        if result.reached and not result.admissible
        else result.stop_reason
        if not result.admissible
        else "too_long"
        if not length_ok
        else "keep_out"
    )
    out.update(
        admissible=rejected is None,
        min_abs_measure=float(result.min_abs_measure),
        rejected=rejected,
        reached=bool(result.reached),
        clearance_m=clearance,
        stop_reason=result.stop_reason,
        pointing_margin_deg=min((p.min_margin_deg for p in result.pointing), default=None),
    )
    return out


def configured_path(problem: Problem, joint_angles: np.ndarray, quaternion: np.ndarray) -> dict:
    """The configured path followed from the start (joint angles, attitude): the JSON's ``baseline`` entries."""
    line = problem.follower.follow(joint_angles, quaternion)
    return {
        "admissible": bool(line.admissible),
        "min_abs_measure": float(line.min_abs_measure),
        "stop_reason": line.stop_reason,
        "singular_point": None if line.singular_point is None else [float(v) for v in line.singular_point],
    }


class Ahead:
    """The verdicts of :func:`follow_candidate` and :func:`configured_path`, each computed in a forked child
    while the search goes on (``parallel``), or here when asked for (see the module docstring). Use it as a
    context manager: leaving the block stops the children still running."""

    def __init__(self, problem: Problem, spec: SearchSpec, parallel: bool) -> None:
        self.problem, self.spec, self.parallel = problem, spec, parallel
        self.keep_out = None if spec.box is None else KeepOut(problem.robot, spec.box, spec.settings.clearance)
        count = spec.settings.waypoints + 2
        self.names = ["path.points[0]"] + [f"path.points[{k}]" for k in range(1, count)]
        self.calls: dict[int, CallBeside] = {}
        self.line: CallBeside | None = None
        if parallel and spec.joint_angles is not None:  # a given start: the configured path's verdict now
            self.line = CallBeside(configured_path, problem, spec.joint_angles, spec.quaternion)

    def propose(self, key: int, points: np.ndarray, quaternion: np.ndarray) -> None:
        """Follow candidate ``key`` (its waypoints and attitude) in a child, unless another is still followed."""
        if not self.parallel or key in self.calls or not all(call.ready() for call in self.calls.values()):
            return
        if self.line is not None and not self.line.ready():
            return
        self.calls[key] = CallBeside(
            follow_candidate, self.problem, self.spec, points, quaternion, self.keep_out, self.names
        )

    def keep_only(self, keys) -> None:
        """Stop following ahead the candidates that are not among ``keys`` (those the verification tries)."""
        for key in [key for key in self.calls if key not in set(int(k) for k in keys)]:
            self.calls.pop(key).__exit__(None, None, None)

    def candidate(self, key: int, points: np.ndarray, quaternion: np.ndarray) -> dict:
        """The verdict on candidate ``key``: the child's, or computed here."""
        call = self.calls.get(key)
        if call is not None:
            return call.result()
        return follow_candidate(self.problem, self.spec, points, quaternion, self.keep_out, self.names)

    def baseline(self, joint_angles: np.ndarray, quaternion: np.ndarray) -> dict:
        """The configured path's verdict from this start: the child's for the given start, or computed here."""
        if self.line is not None and self.spec.joint_angles is not None:
            same = np.array_equal(joint_angles, self.spec.joint_angles)
            if same and np.array_equal(quaternion, self.spec.quaternion):
                return self.line.result()
        return configured_path(self.problem, joint_angles, quaternion)

    def __enter__(self) -> Ahead:
        return self

    def __exit__(self, *exc) -> None:
        for call in [*self.calls.values(), *([self.line] if self.line is not None else [])]:
            call.__exit__(*exc)
