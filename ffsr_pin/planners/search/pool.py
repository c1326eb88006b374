"""The search's process pool: each worker builds its :class:`~ffsr_pin.planners.search.scorer.CandidateScorer`
once, from the search's problem (a forked worker shares its loaded robot, as a scan's do), and a generation of
candidates is scored in one batch per worker.

A generation is split over no more workers than give each :data:`MIN_ROWS` candidates: below that a batch costs
the engine's steps, not its rows (the samples step in lockstep until the slowest is done, and each step's Python
and numpy calls cost about the same for 12 rows as for 24). On Example 2's paper start a worker took 0.163 s of
CPU for each half of a generation of 24 and one process 0.160 s for the whole of it, so the second worker saved
nothing; the default population is scored in the search's own process, and a core left over follows the
configured path meanwhile (:mod:`~ffsr_pin.planners.search.verdict`)."""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor
from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.planners.search.scorer import CandidateScorer, Scores
from ffsr_pin.planners.search.settings import SearchSettings, SearchSpec
from ffsr_pin.processes import die_with_parent, pool_size, raise_if_interrupted, terminate_pool

MIN_ROWS = 24
"""Candidates per scoring worker at least (see the module docstring)."""

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem

_WORKER_SCORER: CandidateScorer | None = None


def _init_worker(spec: SearchSpec, problem: Problem | None = None, parent_pid: int | None = None) -> None:
    global _WORKER_SCORER
    if parent_pid is not None:  # dies with the search; Ctrl-C is the parent's
        import warnings

        die_with_parent(parent_pid, ignore_interrupt=True)
        warnings.simplefilter("ignore", UserWarning)
    _WORKER_SCORER = CandidateScorer(spec, problem)


def _score_in_worker(X: np.ndarray) -> Scores:
    return _WORKER_SCORER(X)


class GenerationScorer:
    """Scores a generation in one batch per process: split over a process pool as a scan's chunks are
    (:mod:`ffsr_pin.analysis.scan`), or in this process with one worker."""

    def __init__(self, spec: SearchSpec, problem: Problem | None = None) -> None:
        """``problem``: the search's problem (its robot is not loaded again); None: each worker builds its own."""
        self.workers = scoring_workers(spec.settings)
        self.pool = None
        if self.workers == 1:
            _init_worker(spec, problem)
        else:
            self.pool = ProcessPoolExecutor(
                max_workers=self.workers, initializer=_init_worker, initargs=(spec, problem, os.getpid())
            )

    def __call__(self, X: np.ndarray) -> Scores:
        if self.pool is None:
            return _score_in_worker(X)
        parts = [part for part in np.array_split(X, self.workers) if len(part)]
        results = list(self.pool.map(_score_in_worker, parts))
        raise_if_interrupted()
        return Scores.concatenate(results)

    def __enter__(self) -> GenerationScorer:
        return self

    def __exit__(self, kind, *exc) -> None:
        if self.pool is not None:
            if kind is not None:  # an error, Ctrl-C or SIGTERM: stop the workers now
                terminate_pool(self.pool)
            else:
                self.pool.shutdown()
            self.pool = None


def scoring_workers(settings: SearchSettings) -> int:
    """The processes that score a generation: ``settings.workers`` (0: every core), but no more than give each
    worker :data:`MIN_ROWS` of the population's candidates."""
    return max(1, min(pool_size(settings.workers), settings.population // MIN_ROWS))
