"""What every plan is: the base of the planners' results, and the start it recommends.

:func:`ffsr_pin.planners.plan` returns a :class:`~ffsr_pin.planners.planar.PlanarPlan` (section IV),
an :class:`~ffsr_pin.planners.edges.EdgePlan` (a planar robot on any path) or a
:class:`~ffsr_pin.planners.spatial.SpatialPlan` (section V). Each keeps its own details for its JSON and its
table; what a consumer needs of any of them (a report, a manoeuvre to the start) is :attr:`Plan.recommended`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Recommended:
    """The start a plan recommends at A.

    ``quaternion`` [e1, e2, e3, n]; ``joint_angles`` [rad], or None where the plan leaves them to the configured
    inverse-kinematics branch at A; ``min_abs_measure``, or None where the plan did not follow the motion (a planar
    plan recommends the middle of an interval); ``robustness_deg``: every attitude within that geodesic angle of it
    is admissible (±δ in θ0 for a planar robot), or None; ``theta0_deg`` for a planar robot; ``how``: the rule that
    chose it, in words.
    """

    quaternion: np.ndarray
    joint_angles: np.ndarray | None
    min_abs_measure: float | None
    robustness_deg: float | None
    how: str
    theta0_deg: float | None = None


class Plan(ABC):
    """A planner's result: its JSON (the contract of ``ffsr plan``'s JSON output), its table, and its recommended start."""

    @property
    @abstractmethod
    def recommended(self) -> Recommended | None:
        """The recommended start, or None (no admissible start was found, or the plan makes no recommendation)."""

    @abstractmethod
    def to_json(self) -> dict:
        """The plan as ``ffsr plan`` prints it in JSON."""

    @abstractmethod
    def table(self) -> str:
        """The plan as ``ffsr plan`` prints it."""
