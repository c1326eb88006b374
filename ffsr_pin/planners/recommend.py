"""The recommended initial base angle of a planar robot, and how exactly it must be set.

The recommendation is the middle of the widest admissible θ0 interval at A; its robustness radius ±δ [deg]
(:mod:`ffsr_pin.analysis.robustness`, classified by the batched engine) says how far the base may turn from it before
the motion meets the margin S0, a dynamic singularity or a pointing limit (whose smallest margins along the
recommended motion it also gives). Its shells are classified in one batch of the engine, asked for in advance from
the plan's intervals (:class:`PrefetchedVerdicts`): the radius is the search's own, in one call instead of one per
round.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.analysis.prefetch import PrefetchedVerdicts
from ffsr_pin.model.attitude import planar_quaternion
from ffsr_pin.planners.base import Recommended

if TYPE_CHECKING:
    from ffsr_pin.analysis.robustness import RobustnessRadius
    from ffsr_pin.follow.accurate import PointingMargin
    from ffsr_pin.problem import Problem


@dataclass
class PlanarRecommendation:
    """θ0 [deg], the middle of the widest admissible interval, its half-width [deg], its robustness radius (a
    bisection's lower bound, to ``tolerance_deg``), and each pointing cone's smallest margin along its motion (None
    without cones)."""

    theta0_deg: float
    half_width_deg: float
    robustness: RobustnessRadius
    tolerance_deg: float
    pointing: list[PointingMargin] | None = None

    def to_json(self) -> dict:
        out = {
            "theta0_deg": self.theta0_deg,
            "half_width_deg": self.half_width_deg,
            **self.robustness.to_json(),
            "robustness_tolerance_deg": self.tolerance_deg,
        }
        if self.pointing is not None:
            out["pointing"] = [p.to_json() for p in self.pointing]
        return out

    def line(self) -> str:
        """The recommendation in one line of a plan's table."""
        return (
            f"recommended theta0 {self.theta0_deg:.2f} deg (the middle of the widest admissible interval, "
            f"half-width {self.half_width_deg:.2f} deg); robustness radius ±{self.robustness.degrees:.2f} deg, "
            f"sampled: the theta0 tested within it (±δ shells by bisection to {self.tolerance_deg:g} deg) are admissible"
        )

    def recommended(self) -> Recommended:
        degrees = self.robustness.degrees
        return Recommended(
            quaternion=planar_quaternion(np.radians(self.theta0_deg)),
            joint_angles=None,
            min_abs_measure=None,
            robustness_deg=None if degrees is None else float(degrees),
            how="middle of the widest admissible θ0 interval (ffsr plan)",
            theta0_deg=self.theta0_deg,
        )


class PlanarBand:
    """What the planar plans share: a band of θ0 intervals and, from :func:`ffsr_pin.planners.plan`, the recommended
    θ0 (``recommendation``; ``recommends`` says whether it was asked for, and so whether the JSON has the key)."""

    recommendation: PlanarRecommendation | None
    recommends: bool

    @property
    def recommended(self) -> Recommended | None:
        return None if self.recommendation is None else self.recommendation.recommended()

    def recommendation_lines(self) -> list[str]:
        """The table's line of the recommendation, if there is one."""
        return [] if self.recommendation is None else [self.recommendation.line()]

    def recommendation_json(self) -> dict:
        """``{"recommended": ...}`` when the plan was asked for one (null when no θ0 is admissible), else ``{}``."""
        if not self.recommends:
            return {}
        return {"recommended": None if self.recommendation is None else self.recommendation.to_json()}


def widest_middle(admissible_deg: list[list[float]]) -> tuple[float, float]:
    """(θ0, half-width) [deg]: the middle of the widest of ``admissible_deg`` (not empty) and its half-width."""
    lo, hi = max(admissible_deg, key=lambda ab: (ab[1] - ab[0]) % 360.0 or 360.0)
    width = (hi - lo) % 360.0 or 360.0
    return float((lo + width / 2.0) % 360.0), width / 2.0


def planar_recommendation(problem: Problem, admissible_deg: list[list[float]]) -> PlanarRecommendation | None:
    """The recommendation for the widest of ``admissible_deg`` ([from, to] in degrees, counter-clockwise), or None
    when no θ0 is admissible. The radius is a bisection's lower bound (to ``robustness_tolerance_deg``) and the
    half-width the plan's exact one: they differ by less."""
    if not admissible_deg:
        return None
    from ffsr_pin.analysis.classify import classify_chunk, scan_problem
    from ffsr_pin.analysis.robustness import TOLERANCE_DEG, robustness_radius

    theta0, half_width = widest_middle(admissible_deg)
    fast = scan_problem(problem)
    centre = planar_quaternion(np.radians(theta0))
    engine = PrefetchedVerdicts(lambda q: [s.admissible for s in classify_chunk(fast, q)])
    engine.prefetch(lambda q: robustness_radius(q, centre, planar=True), admissible_deg)
    radius = robustness_radius(engine, centre, planar=True)
    pointing = None
    if problem.follower.pointing:  # the cones' smallest margins along the recommended motion (accurate tolerances)
        pointing = list(problem.follow_from_attitude(planar_quaternion(np.radians(theta0))).pointing)
    return PlanarRecommendation(theta0, half_width, radius, TOLERANCE_DEG, pointing)
