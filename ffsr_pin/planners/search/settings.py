"""The search's settings (``ffsr search``'s flags) and what every scoring process is given (:class:`SearchSpec`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.errors import InputValueError
from ffsr_pin.model.reach import Reach
from ffsr_pin.paths.batched import BATCHED_TYPES
from ffsr_pin.planners.keepout import BodyBox

if TYPE_CHECKING:
    from ffsr_pin.config import Config

DEFAULT_WAYPOINTS = 2
MAX_WAYPOINTS = 12
"""More free waypoints than this only add dimensions to the search (each adds d coordinates)."""
DEFAULT_EVALUATIONS = 960
DEFAULT_POPULATION = 24
"""Candidates per CMA-ES generation: one batch of the engine (split over the workers)."""
DEFAULT_CLEARANCE = 0.05
"""[m] between the end-effector and the body's box."""
DEFAULT_LENGTH_RATIO = 2.0


@dataclass(frozen=True)
class SearchSettings:
    """How to search: the path ``kind`` (``spline`` or ``polyline``), free ``waypoints`` K, the budget of
    ``evaluations`` (candidate paths followed), ``max_length_ratio`` over the line's length, ``clearance`` [m]
    from the body, CMA-ES's ``population`` and ``seed``, and the processes (``workers``, 0: every core)."""

    kind: str = "spline"
    waypoints: int = DEFAULT_WAYPOINTS
    evaluations: int = DEFAULT_EVALUATIONS
    max_length_ratio: float = DEFAULT_LENGTH_RATIO
    clearance: float = DEFAULT_CLEARANCE
    population: int = DEFAULT_POPULATION
    seed: int = 1
    workers: int = 1
    any_attitude: bool = False

    def check(self) -> None:
        if self.kind not in BATCHED_TYPES:
            raise InputValueError(f"search path type {self.kind!r}: give one of {', '.join(BATCHED_TYPES)}")
        if not (isinstance(self.waypoints, int) and 1 <= self.waypoints <= MAX_WAYPOINTS):
            raise InputValueError(f"waypoints must be 1 to {MAX_WAYPOINTS} free interior points, got {self.waypoints}")
        if not (isinstance(self.evaluations, int) and self.evaluations >= 1):
            raise InputValueError(f"the budget must be at least 1 evaluation, got {self.evaluations}")
        if not (np.isfinite(self.max_length_ratio) and self.max_length_ratio >= 1.0):
            raise InputValueError(
                f"the length ratio must be at least 1 (the line's own length), got {self.max_length_ratio}"
            )
        if not (np.isfinite(self.clearance) and self.clearance >= 0.0):
            raise InputValueError(f"the clearance must be a length ≥ 0 [m], got {self.clearance}")
        if not (isinstance(self.population, int) and self.population >= 4):
            raise InputValueError(f"the population must be at least 4 candidates, got {self.population}")


@dataclass(frozen=True)
class SearchSpec:
    """What every process needs to score candidates (picklable): the configuration, the settings, A and B [m],
    the start (joint angles at A and attitude; the reference attitude when it is searched), the reach, the
    body's box, the line's length [m] and the margin's scale."""

    config: Config
    settings: SearchSettings
    start: np.ndarray
    end: np.ndarray
    joint_angles: np.ndarray | None
    quaternion: np.ndarray
    reach: Reach
    box: BodyBox | None
    line_length: float
    scale: float
    planar: bool
