"""Planners: which initial attitudes are admissible.

:func:`plan` is what ``ffsr plan`` and :meth:`ffsr_pin.api.Study.plan` run:

- a planar robot on a straight line: the tangency method of section IV (:mod:`ffsr_pin.planners.planar`) *and* the edge
  finder (:mod:`ffsr_pin.planners.edges`), reported together with their cross-check (they must agree); the two
  are independent, so they run at once on two cores: the tangency method, then the cones and the recommendation
  that follow from its intervals, in a forked child (:class:`~ffsr_pin.processes.CallBeside`), and the edge
  finder here, its scan on the cores the child leaves (one process when ``scan.workers`` is 1);
- a planar robot on any other path: the edge finder, the roots of min_σ S(θ0) − S0;
- for a planar robot with pointing limits, either way, the plain admissible intervals intersected with each cone's
  (:mod:`ffsr_pin.planners.pointing`);
- for a planar robot, either way, the recommended θ0 (the middle of the widest admissible interval) and its
  robustness radius (:mod:`ffsr_pin.planners.recommend`);
- a spatial robot: section V (:mod:`ffsr_pin.planners.spatial`), which assumes a straight line; on any other path, or for
  an arm that is not 3-dof, it says so and recommends the most robust start from an SO(3) scan and its
  optimisation.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from ffsr_pin.paths.line import is_straight
from ffsr_pin.planners.base import Plan, Recommended

if TYPE_CHECKING:
    from ffsr_pin.planners.edges import EdgePlan
    from ffsr_pin.planners.planar import PlanarPlan
    from ffsr_pin.problem import Problem

AGREEMENT_DEG = 0.01
"""The two planar methods agree when every edge of one is within this of an edge of the other [deg]."""


def cross_check(tangency_deg: list[float], edges_deg: list[float]) -> dict:
    """How far apart the edges of the two planar methods are [deg] (None when their counts differ)."""

    def gap(a: float, b: float) -> float:
        return abs((a - b + 180.0) % 360.0 - 180.0)

    same_count = len(tangency_deg) == len(edges_deg)
    worst = (
        max((min(gap(a, b) for b in edges_deg) for a in tangency_deg), default=0.0)
        if same_count and edges_deg
        else (0.0 if same_count else None)
    )
    return {
        "tangency_edges_deg": tangency_deg,
        "edge_finder_edges_deg": edges_deg,
        "max_difference_deg": worst,
        "agree": worst is not None and worst <= AGREEMENT_DEG,
        "tolerance_deg": AGREEMENT_DEG,
    }


def plan(problem: Problem, progress: bool = False, first: Callable[[], None] | None = None) -> Plan:
    """The plan of the problem: a :class:`~ffsr_pin.planners.planar.PlanarPlan` (with the edge finder's result and the
    cross-check in ``extras``), an :class:`~ffsr_pin.planners.edges.EdgePlan` or a
    :class:`~ffsr_pin.planners.spatial.SpatialPlan` (see the module docstring); each a
    :class:`~ffsr_pin.planners.base.Plan`, whose ``recommended`` is the start it recommends.

    ``first``: called in this process before the plan's own work, once the processes that work beside it have
    started (the tangency method's child on a line, the robust start's pool for a spatial robot), so that they use
    the time it takes; an error it raises stops them and the plan (``ffsr plan``'s estimate of a long plan)."""
    first = first or (lambda: None)
    if problem.robot.planar:
        from ffsr_pin.planners.edges import planar_edges

        plain = problem.without_pointing()  # the singularity band first, then the cones
        from ffsr_pin.processes import CallBeside, pool_size

        cores = pool_size(problem.config.scan.workers)
        if not is_straight(problem.path):
            first()
            return _with_recommendation(problem, planar_edges(plain, progress=progress, beside=cores > 1))

        # Imported before the fork: the child runs them, and this process unpickles their results (PlanarPlan,
        # RobustnessRadius), so both would load (and, without bytecode files, compile) them otherwise.
        # Both also follow paths one by one (scipy's solve_ivp, which the first follow would import in each).
        import scipy.integrate  # noqa: F401

        import ffsr_pin.analysis.classify  # noqa: F401
        import ffsr_pin.analysis.robustness  # noqa: F401
        import ffsr_pin.planners.planar  # noqa: F401

        # The two methods are independent: the tangency method, then the recommendation it leads to, runs in a
        # child process while the edge finder runs here, each on a core (the same results as one after the other;
        # see CallBeside), so the edge finder's scan keeps to this process; the child is done first, and the edge
        # finder's second half of root searches takes the core it leaves.
        with CallBeside(_tangency_plan, problem, plain, parallel=cores > 1) as tangency:
            first()
            try:
                edges = planar_edges(plain, workers=max(1, cores - 1), progress=progress, beside=cores > 1)
            except Exception:
                tangency.result()  # the tangency method's error first, as when it ran first
                raise
            result, plain_edges = tangency.result()
        pointing = result.extras.pop("pointing", None)
        result.extras["edge_finder"] = edges.to_json()
        result.extras["cross_check"] = cross_check(plain_edges, edges.edges_deg)
        if pointing is not None:
            result.extras["pointing"] = pointing
        return result
    from ffsr_pin.planners.spatial import plan_spatial

    return plan_spatial(problem, first=first)


def _tangency_plan(problem: Problem, plain: Problem) -> tuple[PlanarPlan, list[float]]:
    """Section IV on ``plain`` (the problem without its pointing limits), with the cones and the recommendation
    applied; and its edges before the cones, which the cross-check compares."""
    from ffsr_pin.planners.planar import plan_planar

    result = plan_planar(plain)
    edges = result.edges_deg
    return _with_recommendation(problem, result), edges


def _with_recommendation(problem: Problem, result: PlanarPlan | EdgePlan) -> PlanarPlan | EdgePlan:
    """A planar plan with the pointing cones applied and the recommended θ0 (in place)."""
    from ffsr_pin.planners.pointing import apply_pointing
    from ffsr_pin.planners.recommend import planar_recommendation

    apply_pointing(problem, result)
    result.recommendation = planar_recommendation(problem, result.admissible_deg)
    result.recommends = True
    return result


__all__ = ["plan", "cross_check", "AGREEMENT_DEG", "Plan", "Recommended"]
