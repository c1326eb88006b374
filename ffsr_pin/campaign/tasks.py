"""What a worker runs: one chunk of one case's attitudes, classified; or the robustness radius of a case's best
attitude once all its chunks are in; or, for a capture case, its whole capture window (:func:`capture_task`).

A task receives a :class:`~ffsr_pin.campaign.cases.Case` (URDF text and every parameter) and the chunk's
attitudes, or the radius's centre and upper bracket (the radius's own shells are tasks too); nothing is read
from the client's disk. Each worker process
builds a case's model and follower once and keeps it (:func:`case_problem`, keyed on the case's hash).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ffsr_pin.analysis.classify import ScanSample, classify_chunk, scan_problem
from ffsr_pin.analysis.robustness import RobustnessRadius, robustness_radius
from ffsr_pin.analysis.scan import chunks
from ffsr_pin.campaign.cases import Case
from ffsr_pin.errors import FfsrError

PROBLEMS_PER_WORKER = 16
"""Cases whose models a worker keeps (a campaign's chunks arrive roughly case by case)."""


@dataclass
class ChunkResult:
    """The samples of attitudes ``start`` .. ``start + len(samples) - 1`` of case ``case_index``."""

    case_index: int
    chunk: int
    start: int
    samples: list[ScanSample]


@dataclass
class RadiusResult:
    """The robustness radius of case ``case_index``'s best attitude."""

    case_index: int
    radius: RobustnessRadius


@dataclass
class CaptureResult:
    """The capture of case ``case_index``: the JSON object of ``ffsr capture`` (``payload``)."""

    case_index: int
    payload: dict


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


def shell_task(case: Case, quaternions: np.ndarray) -> np.ndarray:
    """The Dask task of one piece of a radius's round of shells: whether each attitude is admissible (K,)."""
    return np.array([s.admissible for s in run_chunk(case, quaternions)], dtype=bool)


def radius_task(case: Case, centre: np.ndarray, upper_deg: float | None) -> RadiusResult:
    """The Dask task: the robustness radius δ [deg] of ``centre`` (the case's best admissible attitude
    [e1, e2, e3, n]) as ``ffsr scan`` computes it (:func:`~ffsr_pin.analysis.scan.best_robustness`). ``upper_deg``: the
    distance of the case's nearest inadmissible sample, if any.

    The bisection runs here, and each of its rounds of shells is split into :func:`shell_task` pieces over the
    whole cluster, as ``ffsr scan`` splits them over its processes (Dask's tasks launched from a task: this one
    leaves its worker's thread pool while it waits, so that even one worker runs the pieces)."""
    from distributed import worker_client

    problem = case_problem(case)
    with worker_client() as client:

        def admissible(quaternions: np.ndarray) -> np.ndarray:
            pieces = chunks(np.asarray(quaternions, dtype=float), sum(client.nthreads().values()))
            return np.concatenate(client.gather(client.map(shell_task, [case] * len(pieces), pieces, pure=False)))

        radius = robustness_radius(
            admissible,
            np.asarray(centre, dtype=float),
            problem.robot.planar,
            upper_deg=upper_deg,
            centre_admissible=True,
        )
    return RadiusResult(case_index=case.index, radius=radius)


def capture_task(case: Case) -> CaptureResult:
    """The Dask task of a capture case: its window (every capture time with ``case.samples`` attitudes of the grid
    a scan spreads), the best (T, attitude), its approach, the contact and the braking, as ``ffsr capture`` plans
    them (:func:`~ffsr_pin.intercept.run.run_capture`; the timeline's ABA replay is left out)."""
    from ffsr_pin.intercept.run import run_capture
    from ffsr_pin.problem import Problem

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        problem = Problem.from_config(case.config(), urdf_text=case.urdf_text)
    try:
        run = run_capture(problem, attitudes=case.samples, replay=False)
    except FfsrError as error:  # the planning failed where ffsr capture would say so: the case's reason
        return CaptureResult(case_index=case.index, payload=failed_capture(str(error)))
    return CaptureResult(case_index=case.index, payload=run.payload)


def failed_capture(reason: str) -> dict:
    """The stored JSON of a capture whose planning failed: no capture, ``reason`` (an error's message) why."""
    approach = {"admissible": False, "min_abs_measure": None, "stop_reason": reason, "pointing": []}
    return {"capture_time": None, "attitude": None, "approach": approach, "contact": None, "after": None, "window": []}
