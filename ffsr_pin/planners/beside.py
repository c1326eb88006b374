"""Section V beside the robust start: how ``ffsr plan`` of a spatial robot shares the cores.

The robust start (:mod:`~ffsr_pin.planners.robust_start`) mostly waits on its pool: the SO(3) scan, the pattern
search's rounds and the robustness radius's. Section V (:func:`~ffsr_pin.planners.spatial.section_v`) runs beside
it in a child forked before the pool (no thread runs yet, so nothing the fork copies is locked; where the
configuration gives two processes), sharing no interpreter lock with the rounds that are the critical path. The
child also follows the recommended start with the accurate tolerances (:func:`followed_start`) once the pattern
search sends it (:class:`StartChannel`), while this process computes the start's robustness radius: so only the
child imports scipy (its root finder and solve_ivp, about 0.7 s), on the core the pool's rounds leave, and this
process forks the pool as soon as the problem is built. The radius is computed before the follow's verdict, and
kept only where the start is admissible, as when the follow came first.

Where nothing is forked (one process, or threads already running), section V runs in a thread started once the
pool's workers are forked (a fork beside a thread can inherit its locks), with a follower of its own (its own
Pinocchio data), and the recommendation is followed here, as :func:`~ffsr_pin.planners.robust_start.recommend_robust_start`
does.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from multiprocessing import Pipe
from typing import TYPE_CHECKING

from ffsr_pin.model.so3 import so3_grid
from ffsr_pin.processes import CallBeside, pool_size

if TYPE_CHECKING:
    from ffsr_pin.planners.robust_start import Recommendation, SearchedStart
    from ffsr_pin.problem import Problem

SectionV = Callable[["Problem", list], tuple[list, list]]
"""Section V on a (q1, q2) grid: (its solutions, the points it skipped)."""


class StartChannel:
    """The searched start, from this process to the child forked before it was known: :meth:`send` here,
    :meth:`receive` in the child (which waits for it). Only what the follow reads crosses the pipe (the attitude
    and two numbers, a few hundred bytes: a write that never waits for the reader, whose buffer holds 64 KiB; the
    scan's samples stay here). Called in this process instead (the child failed, or none was forked, and
    :class:`~ffsr_pin.processes.CallBeside` computes its function here), :meth:`receive` gives what was sent."""

    def __init__(self) -> None:
        self._receiving, self._sending = Pipe(duplex=False)
        self._owner = os.getpid()
        self._sent: SearchedStart | None = None

    def send(self, searched: SearchedStart, forked: bool) -> None:
        """Keep ``searched`` for :meth:`receive` here, and send it to the child if one was ``forked``."""
        self._sent = searched
        if forked:
            self._sending.send((searched.quaternion, searched.evaluations, searched.scan_best))

    def receive(self) -> SearchedStart:
        from ffsr_pin.planners.robust_start import SearchedStart

        if os.getpid() == self._owner:
            assert self._sent is not None, "receive() in the sending process before send()"
            return self._sent
        quaternion, evaluations, scan_best = self._receiving.recv()
        return SearchedStart(quaternion, evaluations, [], scan_best)

    def close(self) -> None:
        self._receiving.close()
        self._sending.close()


def section_v_then_follow(problem: Problem, grid: list, channel: StartChannel, section_v: SectionV):
    """The child's work: ``section_v`` on ``grid``, then the accurate follow of the start the channel brings."""
    from ffsr_pin.planners.robust_start import followed_start

    solutions = section_v(problem, grid)
    return solutions, followed_start(problem, channel.receive())


def section_v_beside_the_robust_start(
    problem: Problem, grid: list, section_v: SectionV, first: Callable[[], None] | None
) -> tuple[tuple[list, list], Recommendation]:
    """((section V's solutions, the grid points it skipped), the recommended start with its radius): ``section_v``
    (:func:`~ffsr_pin.planners.spatial.section_v`) and the follow in a child beside the robust start's pool
    (module doc). ``first``: as :func:`~ffsr_pin.planners.plan`'s, called while the pool scans."""
    channel = StartChannel()
    try:
        return _beside(problem, grid, section_v, first, channel)
    finally:
        channel.close()


def _beside(problem: Problem, grid: list, section_v: SectionV, first: Callable[[], None] | None, channel: StartChannel):
    from ffsr_pin.planners.robust_start import (
        StartRobustness,
        recommend_robust_start,
        robust_start_classifier,
        search_start,
    )

    plan, workers = problem.config.plan, problem.config.scan.workers
    with (
        CallBeside(section_v_then_follow, problem, grid, channel, section_v, parallel=pool_size(workers) > 1) as forked,
        ThreadPoolExecutor(1) as beside,
    ):
        with robust_start_classifier(problem, plan.samples, workers) as classifier:
            scanning = classifier.submit(so3_grid(plan.samples))  # forks the pool's workers, all at once
            if first is not None:
                first()  # while the pool scans, before a thread starts (its error then leaves no thread behind)
            own = (
                problem.variant(problem.spec.tolerances, **problem.spec.follower_options)
                if forked.pid is None and problem.spec is not None
                else None
            )
            if own is not None:  # no child: section V in a thread, the recommendation followed here
                integrating = beside.submit(section_v, own, grid)
                recommendation = recommend_robust_start(problem, classifier, classifier.collect(scanning))
                return integrating.result(), recommendation
            searched = search_start(
                problem, plan.samples, plan.starts, plan.evaluations, classifier, classifier.collect(scanning)
            )
            channel.send(searched, forked=forked.pid is not None)
            robustness = StartRobustness(classifier, searched.scanned, searched.quaternion).radius()
        solutions, recommendation = forked.result()
    recommendation.robustness = robustness if recommendation.admissible else None
    return solutions, recommendation
