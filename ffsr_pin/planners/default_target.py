"""The default target of a manoeuvre: the plan's recommended start, from only what the recommendation needs.

``ffsr reorient`` and ``ffsr mission`` turn the base to the plan's recommended start unless told otherwise; they
need the recommendation, not the whole plan (:func:`recommended_start`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ffsr_pin.planners.base import Recommended
    from ffsr_pin.problem import Problem


def recommended_start(problem: Problem) -> Recommended | None:
    """The plan's recommended start (:attr:`ffsr_pin.planners.base.Plan.recommended` of
    :func:`ffsr_pin.planners.plan`), from only what the recommendation needs: the default target of a manoeuvre.

    A planar straight line: the tangency method alone, without the edge finder that ``ffsr plan`` runs beside it as
    a cross-check (the plan's intervals are the tangency method's; the edges only join its JSON); any other planar
    path: the edge finder. Either way the pointing cones, then the recommendation, as the plan does. A spatial
    robot: the most robust start (:func:`~ffsr_pin.planners.robust_start.recommend_robust_start`), without section
    V's tangent states, which the recommendation does not use. A test checks it against the plan's."""
    from ffsr_pin.paths.line import is_straight

    if not problem.robot.planar:
        from ffsr_pin.planners.robust_start import recommend_robust_start
        from ffsr_pin.planners.spatial import SpatialPlan

        follower = problem.follower
        return SpatialPlan(follower.measure_name, follower.margin, [], [], recommend_robust_start(problem)).recommended
    from ffsr_pin.planners.pointing import apply_pointing
    from ffsr_pin.planners.recommend import planar_recommendation

    plain = problem.without_pointing()  # the singularity band first, then the cones
    if is_straight(problem.path):
        from ffsr_pin.planners.planar import plan_planar

        result = plan_planar(plain)
    else:
        from ffsr_pin.planners.edges import planar_edges

        result = planar_edges(plain)
    apply_pointing(problem, result)
    recommendation = planar_recommendation(problem, result.admissible_deg)
    return None if recommendation is None else recommendation.recommended()
