"""The per-sample follower's verdict on a candidate path (the configuration's accurate tolerances), and on the
configured path from the same start, computed ahead on a core that the scoring leaves over.

The search's answer is the first of its best candidates that the per-sample follower finds admissible
(:func:`~ffsr_pin.planners.search.run.search_path`), and its JSON gives the configured path's verdict from the
same start. For a given start that one need not wait for the last generation: with a spare core
(:func:`~ffsr_pin.planners.search.pool.scoring_workers`), :class:`Ahead` follows it in a forked child
(:class:`~ffsr_pin.processes.CallBeside`) as soon as the search begins, and the verification reads it: the same
follower's verdict, so the answer is the sequential one. The candidates themselves are followed when the search
ends: following each generation's best ahead as well (tried) cost 2.7 s of CPU in children on Example 2's paper
start and made the search slower on the shared 2-core machine (wall 9.6 s against 6.3 s), the children taking
the CPU and the parent's pages being copied after each fork.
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
    """The verdicts of :func:`follow_candidate` and :func:`configured_path`; the configured path's from the given
    start computed in a forked child while the search goes on (``parallel``), the others here when asked for (see
    the module docstring). Use it as a context manager: leaving the block stops a child still running."""

    def __init__(self, problem: Problem, spec: SearchSpec, parallel: bool) -> None:
        self.problem, self.spec = problem, spec
        self.keep_out = None if spec.box is None else KeepOut(problem.robot, spec.box, spec.settings.clearance)
        count = spec.settings.waypoints + 2
        self.names = ["path.points[0]"] + [f"path.points[{k}]" for k in range(1, count)]
        self.line: CallBeside | None = None
        if parallel and spec.joint_angles is not None:  # a given start: the configured path's verdict now
            self.line = CallBeside(configured_path, problem, spec.joint_angles, spec.quaternion)

    def candidate(self, points: np.ndarray, quaternion: np.ndarray) -> dict:
        """The verdict on a candidate (its waypoints and attitude)."""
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
        if self.line is not None:
            self.line.__exit__(*exc)
