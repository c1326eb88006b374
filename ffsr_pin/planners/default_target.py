"""The default target of a manoeuvre: the plan's recommended start, from only what the recommendation needs.

``ffsr reorient`` and ``ffsr mission`` turn the base to the plan's recommended start unless told otherwise; they
need the recommended attitude and the default tolerance it sets, a tenth of its robustness radius δ at most
:data:`~ffsr_pin.manoeuvre.reorient.DEFAULT_TOLERANCE_CAP_DEG`, not the whole plan (:func:`recommended_start`).

So the radius is not searched to its end when it is large: δ matters only up to :data:`SUFFICIENT_RADIUS_DEG`
(ten times the cap), and when the shells at that radius and at ⅓ and ⅔ of it all pass (the inner shells the
bisection of :mod:`ffsr_pin.analysis.robustness` checks after it ends), that radius is given, a lower bound of δ
with the same sampled statement, which sets the same tolerance as δ itself (:func:`sufficient_radius`: one batch of
3 shells, where the plan's k-section classified 17 to 21 shells for Examples 1 and 2). When one of them fails, the
plan's own radius is computed, as ``ffsr plan`` does.

Speed, for a spatial robot: the pattern search's trials are split over the pool's processes (nothing runs beside
it here, unlike section V in ``ffsr plan``), and :class:`StartAhead` gives the attitude as soon as it is searched,
its verdict computed in a forked child while the caller searches the manoeuvre to it.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ffsr_pin.analysis.robustness import RobustnessRadius
    from ffsr_pin.planners.base import Recommended
    from ffsr_pin.planners.robust_start import Recommendation, SearchedStart
    from ffsr_pin.problem import Problem

SUFFICIENT_RADIUS_DEG = 10.0
"""[deg] A robustness radius this large sets the default tolerance's cap (a tenth of it,
:data:`~ffsr_pin.manoeuvre.reorient.DEFAULT_TOLERANCE_CAP_DEG`); a test checks the two agree."""
SUFFICIENT_SHELLS = (1.0 / 3.0, 2.0 / 3.0, 1.0)
"""The shells checked, as fractions of :data:`SUFFICIENT_RADIUS_DEG`: the radius and the bisection's inner shells."""


def sufficient_shells(centre: np.ndarray, planar: bool) -> np.ndarray:
    """The attitudes of :data:`SUFFICIENT_SHELLS` around ``centre`` (±δ in θ0 when ``planar``, else
    :data:`~ffsr_pin.analysis.robustness.DIRECTIONS` directions each), shell after shell."""
    from ffsr_pin.analysis.robustness import shell

    return np.concatenate([shell(centre, f * SUFFICIENT_RADIUS_DEG, planar) for f in SUFFICIENT_SHELLS])


def sufficient_verdict(admissible: object, planar: bool) -> RobustnessRadius | None:
    """:data:`SUFFICIENT_RADIUS_DEG` as a :class:`~ffsr_pin.analysis.robustness.RobustnessRadius` when every one of
    the verdicts ``admissible`` (of :func:`sufficient_shells`, in order) is admissible; else None (the radius is
    smaller, or a pocket lies inside it: the caller computes it in full)."""
    from ffsr_pin.analysis.robustness import DIRECTIONS, RobustnessRadius

    if not bool(np.all(np.asarray(admissible, dtype=bool))):
        return None
    return RobustnessRadius(SUFFICIENT_RADIUS_DEG, 2 if planar else DIRECTIONS, len(SUFFICIENT_SHELLS), None, None)


def sufficient_radius(
    admissible: Callable[[np.ndarray], object], centre: np.ndarray, planar: bool
) -> RobustnessRadius | None:
    """:func:`sufficient_verdict` of :func:`sufficient_shells`, classified by ``admissible`` in one batch."""
    return sufficient_verdict(admissible(sufficient_shells(centre, planar)), planar)


def recommended_start(problem: Problem) -> Recommended | None:
    """The plan's recommended start (:attr:`ffsr_pin.planners.base.Plan.recommended` of
    :func:`ffsr_pin.planners.plan`), from only what the recommendation needs: the default target of a manoeuvre.

    A planar straight line: the tangency method alone, without the edge finder that ``ffsr plan`` runs beside it as
    a cross-check (the plan's intervals are the tangency method's; the edges only join its JSON); any other planar
    path: the edge finder. Either way the pointing cones, then the recommended θ0, as the plan does. A spatial
    robot: the most robust start (:func:`~ffsr_pin.planners.robust_start.most_robust_attitude`), without section
    V's tangent states, which the recommendation does not use. The robustness radius: :data:`SUFFICIENT_RADIUS_DEG`
    when :func:`sufficient_radius` finds it, else the plan's. Tests check the attitude and the tolerance against
    the plan's."""
    if not problem.robot.planar:
        return _spatial_start(problem)
    from ffsr_pin.paths.line import is_straight
    from ffsr_pin.planners.pointing import apply_pointing

    plain = problem.without_pointing()  # the singularity band first, then the cones
    if is_straight(problem.path):
        from ffsr_pin.planners.planar import plan_planar
        from ffsr_pin.processes import pool_size

        # nothing else runs: its integrations on both cores, where the configuration gives two processes
        result = plan_planar(plain, beside=pool_size(problem.config.scan.workers) > 1)
    else:
        from ffsr_pin.planners.edges import planar_edges

        result = planar_edges(plain)
    apply_pointing(problem, result)
    return _planar_start(problem, result.admissible_deg)


def _planar_start(problem: Problem, admissible_deg: list[list[float]]) -> Recommended | None:
    """The recommended θ0 of the plan's intervals (:func:`~ffsr_pin.planners.recommend.widest_middle`) with
    :func:`sufficient_radius`, else :func:`~ffsr_pin.planners.recommend.planar_recommendation`'s in full."""
    from ffsr_pin.analysis.classify import classify_chunk, scan_problem
    from ffsr_pin.model.attitude import planar_quaternion
    from ffsr_pin.planners.recommend import PlanarRecommendation, planar_recommendation, widest_middle

    if not admissible_deg:
        return None
    theta0, half_width = widest_middle(admissible_deg)
    fast = scan_problem(problem)
    radius = sufficient_radius(
        lambda q: [s.admissible for s in classify_chunk(fast, q)], planar_quaternion(np.radians(theta0)), True
    )
    if radius is None:
        recommendation = planar_recommendation(problem, admissible_deg)
        return None if recommendation is None else recommendation.recommended()
    from ffsr_pin.analysis.robustness import TOLERANCE_DEG

    return PlanarRecommendation(theta0, half_width, radius, TOLERANCE_DEG).recommended()


def _spatial_searched(problem: Problem, classifier, meanwhile: Callable[[], None] | None = None) -> SearchedStart:
    """The robust start's SO(3) scan and its pattern search, split over the pool (no section V runs beside it);
    ``meanwhile`` runs in a thread while the pool scans and the pattern search waits on its rounds.

    The thread starts once the pool's workers are forked (at the scan's submission) and is joined before this
    returns, so no fork happens while it runs (a fork beside a thread inherits the locks it holds). The caller's
    imports (scipy's, about 0.5 s for a manoeuvre) took longer than Example 2's scan of 128 attitudes, and the
    pattern search then waited for them; its five rounds mostly wait on the pool, which leaves this process's
    interpreter to the thread."""
    from ffsr_pin.model.so3 import so3_grid
    from ffsr_pin.planners.robust_start import search_start

    plan = problem.config.plan
    scanning = classifier.submit(so3_grid(plan.samples))  # forks the pool's workers, all at once
    with ThreadPoolExecutor(1) as beside:
        imported = beside.submit(meanwhile) if meanwhile is not None else None
        scanned = classifier.collect(scanning)
        searched = search_start(problem, plan.samples, plan.starts, plan.evaluations, classifier, scanned, split=True)
        if imported is not None:
            imported.result()
    return searched


def _spatial_start(problem: Problem) -> Recommended | None:
    """The most robust start with :func:`sufficient_radius`, else with the plan's radius
    (:class:`~ffsr_pin.planners.robust_start.StartRobustness`, as
    :func:`~ffsr_pin.planners.robust_start.recommend_robust_start` gives it), on one classifier."""
    from ffsr_pin.planners.robust_start import followed_start, robust_start_classifier

    with robust_start_classifier(problem, problem.config.plan.samples, problem.config.scan.workers) as classifier:
        searched = _spatial_searched(problem, classifier)
        # The shells depend only on the attitude found: the pool classifies them while this process follows it
        # with the accurate tolerances (which decides whether there is a radius at all).
        shells = classifier.submit(sufficient_shells(searched.quaternion, False))
        found = followed_start(problem, searched)
        verdicts = [s.admissible for s in classifier.collect(shells)]
        return _judged(problem, searched, found, verdicts, classifier)


def _judged(
    problem: Problem, searched: SearchedStart, found: Recommendation, verdicts: list[bool], classifier=None
) -> Recommended | None:
    """The recommended start ``found`` (``searched`` followed) with its radius: :func:`sufficient_verdict` of the
    shells' ``verdicts``, else the plan's radius around it on ``classifier`` (or on one started here)."""
    from ffsr_pin.planners.robust_start import StartRobustness, robust_start_classifier
    from ffsr_pin.planners.spatial import SpatialPlan

    if found.admissible:
        found.robustness = sufficient_verdict(verdicts, False)
        if found.robustness is None and classifier is None:
            with robust_start_classifier(problem, problem.config.plan.samples, problem.config.scan.workers) as own:
                return _judged(problem, searched, found, verdicts, own)
        if found.robustness is None:  # the plan's radius, around the start already searched and followed
            found.robustness = StartRobustness(classifier, searched.scanned, searched.quaternion).radius()
    follower = problem.follower
    return SpatialPlan(follower.measure_name, follower.margin, [], [], found).recommended


def _verdict(problem: Problem, searched: SearchedStart) -> tuple[Recommendation, list[bool]]:
    """``searched`` followed with the accurate tolerances, and the verdicts of its :func:`sufficient_shells` (one
    batch of the engine): what :class:`StartAhead` computes beside the caller."""
    from ffsr_pin.analysis.classify import classify_chunk, scan_problem
    from ffsr_pin.planners.robust_start import followed_start

    found = followed_start(problem, searched)
    shells = classify_chunk(scan_problem(problem), sufficient_shells(searched.quaternion, False))
    return found, [bool(s.admissible) for s in shells]


class StartAhead:
    """The default target's attitude before its verdict, so that the manoeuvre to it is searched meanwhile.

    A spatial robot's recommended start is the attitude of the SO(3) scan and its pattern search; what follows it
    (the accurate follow, which says whether it is admissible, and the shells of :func:`sufficient_radius`, which
    set the default tolerance) changes the attitude no more. Here the pool is closed once the attitude is found,
    and those two run in a forked child (:class:`~ffsr_pin.processes.CallBeside`) while the caller works on
    :attr:`guess`: the start with the radius assumed sufficient (the common case, Example 2's, the UR5's).
    :meth:`result` is then the real :func:`recommended_start`; the caller keeps its work only where the two set
    the same target and tolerance. A planar robot (its attitude comes with its radius, 6 classifications later), one
    process, or no fork: :attr:`guess` is None and :meth:`result` is computed here at once. ``meanwhile``: called
    while the pool scans the attitudes (the caller's own imports, say), else first. Use it as a context manager:
    leaving the block stops the child."""

    def __init__(self, problem: Problem, meanwhile: Callable[[], None] | None = None) -> None:
        from ffsr_pin.planners.base import Recommended
        from ffsr_pin.planners.robust_start import robust_start_classifier
        from ffsr_pin.processes import CallBeside, pool_size

        self.guess: Recommended | None = None
        self._beside: CallBeside | None = None
        self._final: list = []
        if problem.robot.planar or pool_size(problem.config.scan.workers) < 2:
            if meanwhile is not None:
                meanwhile()
            self._final.append(recommended_start(problem))
            return
        self.problem = problem
        with robust_start_classifier(problem, problem.config.plan.samples, problem.config.scan.workers) as classifier:
            self.searched = _spatial_searched(problem, classifier, meanwhile)
        self._beside = CallBeside(_verdict, problem, self.searched)  # the pool's threads have ended: it may fork
        try:
            if self._beside.pid is None:
                self.result()
                return
        except BaseException:  # not yet in the caller's ``with``: stop the child here
            self._beside.__exit__()
            raise
        self.guess = Recommended(
            quaternion=np.asarray(self.searched.quaternion, dtype=float),
            joint_angles=None,
            min_abs_measure=None,
            robustness_deg=SUFFICIENT_RADIUS_DEG,
            how="most robust start of ffsr plan, its radius assumed sufficient",
        )

    def ready(self) -> bool:
        """Whether :meth:`result` would return without waiting for the child."""
        return bool(self._final) or self._beside is None or self._beside.ready()

    def result(self) -> Recommended | None:
        """:func:`recommended_start` of the problem."""
        if not self._final:
            assert self._beside is not None
            try:
                found, verdicts = self._beside.result()
                self._final.append(_judged(self.problem, self.searched, found, verdicts))
            except Exception as error:  # asked again (the caller's clean-up), the same error, not the work again
                self._final.append(error)
        if isinstance(self._final[0], Exception):
            raise self._final[0]
        return self._final[0]

    def __enter__(self) -> StartAhead:
        return self

    def __exit__(self, *exc) -> None:
        if self._beside is not None:
            self._beside.__exit__(*exc)
