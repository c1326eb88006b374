"""The search's starts: multi-start with a cheap screening (:mod:`~ffsr_pin.manoeuvre.search`).

For each basis size K the least-squares runs start from the given starts (c = 0, the previous duration's answer,
the previous K's best padded with zeros) and the :data:`RANDOM_STARTS` best of :data:`SCREENED` seeded random
coefficient vectors, all ranked by the norm of their residual on the fixed-step integrator
(:mod:`~ffsr_pin.manoeuvre.batched_attitude`), :data:`SCREEN_BATCH` at a time: a batch of integrations judges a
start that a whole least-squares run would cost otherwise. Large loops turn the base most, but only some keep the
cones and the joint limits, which the ranking sees.

Speed: the later half of the batches is integrated in a forked child (:class:`~ffsr_pin.processes.CallBeside`) on
the core the search leaves idle; the batches are the same, so are the scores.
"""

from __future__ import annotations

import numpy as np

from ffsr_pin.processes import CallBeside, available_cores

RANDOM_STARTS = 2
"""Screened random starts per basis size, after the start from c = 0 (see :func:`ranked`)."""
SCREENED = 240
"""Random coefficient vectors screened per basis size for those starts."""
SCREEN_SCALES = (1.0, 2.0, 3.0)
"""Their standard deviations [rad], in turn."""
SCREEN_BATCH = 80
"""Candidates per batch of the screening (memory: about 0.3 MB per candidate at 100 steps)."""


def ranked(
    search, starts: list[np.ndarray], count: int, duration: float, rng: np.random.Generator, regulariser: float
) -> list[np.ndarray]:
    """``starts`` and the :data:`RANDOM_STARTS` best of :data:`SCREENED` seeded random coefficient vectors (normal,
    standard deviations :data:`SCREEN_SCALES` [rad] in turn), best first by the norm of the residual of ``search``
    (a :class:`~ffsr_pin.manoeuvre.search.Search`) with ``regulariser``, for K = ``count`` coefficients per joint at
    T = ``duration``."""
    size = search.q_from.size * count
    scales = np.resize(np.asarray(SCREEN_SCALES, dtype=float), SCREENED)[:, None]
    C = np.vstack([np.array(starts).reshape(-1, size), rng.normal(size=(SCREENED, size)) * scales])
    batches = [C[i : i + SCREEN_BATCH] for i in range(0, len(C), SCREEN_BATCH)]
    half, counted = (len(batches) + 1) // 2, search.evaluations + len(C)

    def scores(part: list[np.ndarray]) -> np.ndarray:
        rows = [np.linalg.norm(search.residual_rows(b, duration, regulariser)[0], axis=1) for b in part]
        return np.concatenate([np.zeros(0), *rows])

    search.batch(count, duration)  # built here: the child inherits the integrator
    with CallBeside(scores, batches[half:], parallel=available_cores() > 1) as beside:
        score = np.concatenate([scores(batches[:half]), beside.result()])
    search.evaluations = counted  # wherever they were integrated
    fixed = len(starts)
    chosen = list(range(fixed)) + [fixed + i for i in np.argsort(score[fixed:])[:RANDOM_STARTS]]
    return [C[i] for i in sorted(chosen, key=lambda i: score[i])]
