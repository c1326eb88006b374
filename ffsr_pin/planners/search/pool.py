"""The search's process pool: each worker builds its :class:`~ffsr_pin.planners.search.scorer.CandidateScorer`
once, and a generation of candidates is scored in one batch per worker."""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from ffsr_pin.planners.search.scorer import CandidateScorer, Scores
from ffsr_pin.planners.search.settings import SearchSpec
from ffsr_pin.processes import die_with_parent, pool_size, raise_if_interrupted, terminate_pool

_WORKER_SCORER: CandidateScorer | None = None


def _init_worker(spec: SearchSpec, parent_pid: int | None = None) -> None:
    global _WORKER_SCORER
    if parent_pid is not None:  # dies with the search; Ctrl-C is the parent's
        import warnings

        die_with_parent(parent_pid, ignore_interrupt=True)
        warnings.simplefilter("ignore", UserWarning)
    _WORKER_SCORER = CandidateScorer(spec)


def _score_in_worker(X: np.ndarray) -> Scores:
    return _WORKER_SCORER(X)


class GenerationScorer:
    """Scores a generation in one batch per process: split over a process pool as a scan's chunks are
    (:mod:`ffsr_pin.analysis.scan`), or in this process with one worker."""

    def __init__(self, spec: SearchSpec) -> None:
        self.workers = pool_size(spec.settings.workers)
        self.pool = None
        if self.workers == 1:
            _init_worker(spec)
        else:
            self.pool = ProcessPoolExecutor(
                max_workers=self.workers, initializer=_init_worker, initargs=(spec, os.getpid())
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
