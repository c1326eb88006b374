"""The search's answer: the path found, its start, and how the per-sample follower judges it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.model import attitude as att
from ffsr_pin.planners.search.settings import SearchSettings

if TYPE_CHECKING:
    from ffsr_pin.analysis.robustness import RobustnessRadius
    from ffsr_pin.paths.base import Path


@dataclass
class SearchResult:
    """The answer: the path found, its start, and how the per-sample follower judges it (``admissible``,
    ``min_abs_measure``, ``margin`` = min |S| − |S0|); ``engine_score`` is the search's score of it."""

    path: Path
    quaternion: np.ndarray
    joint_angles: np.ndarray
    planar: bool
    measure: str
    margin_value: float
    admissible: bool
    min_abs_measure: float
    reached: bool
    stop_reason: str
    rejected: str | None
    """Why the answer is not admissible: the follower's stop reason, ``inside_margin`` (reached B inside the
    margin), ``too_long`` (beyond the length limit), ``keep_out`` (too close to the body); None if it is."""
    line_length: float
    evaluations: int
    generations: int
    seconds: float
    engine_score: float
    engine_admissible: bool
    clearance_m: float | None
    pointing_margin_deg: float | None
    baseline: dict
    settings: SearchSettings
    keep_out: str | None
    verified: int
    robustness: RobustnessRadius | None = None
    stopped: str = ""
    """Why the search ended: ``budget``, CMA-ES's own termination (e.g. the score stopped improving), or the best
    score's stall once an admissible candidate is known (``run.STALL_GAIN``)."""

    @property
    def margin(self) -> float:
        return (
            float(self.min_abs_measure - abs(self.margin_value)) if np.isfinite(self.min_abs_measure) else float("nan")
        )

    def start_json(self) -> dict:
        out = {"quaternion": [float(x) for x in self.quaternion], "q": [float(x) for x in self.joint_angles]}
        if self.planar:
            out["theta0_deg"] = float(np.degrees(att.planar_angle(self.quaternion)) % 360.0)
        return out

    def to_json(self) -> dict:
        path = self.path
        out = {
            "path": {
                "type": path.kind,
                "points": path.describe()["points"],
                "duration": path.duration,
                "length": path.length,
            },
            "measure": self.measure,
            "measure_margin": self.margin_value,
            "min_abs_measure": self.min_abs_measure,
            "margin": self.margin,
            "admissible": self.admissible,
            "reached": self.reached,
            "stop_reason": self.stop_reason,
            "rejected": self.rejected,
            "length_ratio": path.length / self.line_length,
            "line_length": self.line_length,
            "evaluations": self.evaluations,
            "generations": self.generations,
            "stopped": self.stopped,
            "seconds": self.seconds,
            "start": self.start_json(),
            "baseline": self.baseline,
            "clearance_m": self.clearance_m,
            "keep_out": self.keep_out,
            "engine_score": self.engine_score,
            "verified_candidates": self.verified,
            "settings": {
                "type": self.settings.kind,
                "waypoints": self.settings.waypoints,
                "evaluations": self.settings.evaluations,
                "max_length_ratio": self.settings.max_length_ratio,
                "clearance": self.settings.clearance,
                "population": self.settings.population,
                "seed": self.settings.seed,
                "any_attitude": self.settings.any_attitude,
            },
        }
        if self.pointing_margin_deg is not None:
            out["pointing_margin_deg"] = self.pointing_margin_deg
        if self.robustness is not None:
            out.update(self.robustness.to_json())
        return out
