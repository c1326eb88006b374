"""What a worker runs: one chunk of one case's attitudes, classified.

A task receives a :class:`~ffsr_pin.campaign.cases.Case` (URDF text and every parameter) and the chunk's
attitudes; nothing is read from the client's disk. Each worker process builds a case's model and follower
once and keeps it (:func:`case_problem`, keyed on the case's hash).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..engine import classify_chunk
from ..scan import ScanSample, scan_problem
from .cases import Case

PROBLEMS_PER_WORKER = 16
"""Cases whose models a worker keeps (a campaign's chunks arrive roughly case by case)."""


@dataclass
class ChunkResult:
    """The samples of attitudes ``start`` .. ``start + len(samples) - 1`` of case ``case_index``."""

    case_index: int
    chunk: int
    start: int
    samples: list[ScanSample]


@lru_cache(maxsize=PROBLEMS_PER_WORKER)
def case_problem(case: Case):
    """The case's problem (robot from its URDF text, path, follower with the scan's tolerances), built once.

    The client built every case before submitting it and showed the user its warnings (such as Table II's
    inertia); a worker would print them again on its own stderr, once per case and worker."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return scan_problem(case.config(), urdf_text=case.urdf_text)


def run_chunk(case: Case, quaternions: np.ndarray) -> list[ScanSample]:
    """Classify each initial attitude of the chunk with the batched engine, as ``ffsr scan`` does (the only place
    a campaign calls the classifier)."""
    return classify_chunk(case_problem(case), np.asarray(quaternions, dtype=float))


def chunk_task(case: Case, chunk: int, start: int, quaternions: np.ndarray) -> ChunkResult:
    """The Dask task: one chunk of one case."""
    return ChunkResult(case_index=case.index, chunk=chunk, start=start, samples=run_chunk(case, quaternions))
