"""Scans of initial attitudes: each sample is followed along the path and classified.

For every initial attitude (a θ0 grid for a planar system, a grid on SO(3) for a spatial one) the start
configuration comes from inverse kinematics at A on the configured branch; the path is then followed with
the fast tolerances and stopped as soon as the outcome is known (|measure| falls to |S0|).
The samples are spread over the machine's cores with the standard library's process pool, in chunks of a
few hundred attitudes that each process classifies with the batched engine (:mod:`ffsr_pin.follow.engine`); the
per-sample follower (``engine=False``) stays the reference.

Speed: the scan's follower uses looser tolerances (``SCAN_TOLERANCES``), samples |measure| densely within
each step, and skips the momentum-drift diagnostic, which a classification does not use.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass, field
from functools import partial

import numpy as np

from ffsr_pin.analysis.classify import ScanSample, classify, prepared_scan_problem, scan_problem
from ffsr_pin.config import Config
from ffsr_pin.errors import InputValueError
from ffsr_pin.model import attitude as att
from ffsr_pin.problem import Problem
from ffsr_pin.processes import die_with_parent, fork_context, pool_size, raise_if_interrupted, terminate_pool

CHUNK = 1024
"""Attitudes per chunk handed to a process by the batched scan. The engine steps a chunk in one lockstep (its
:data:`~ffsr_pin.follow.engine.integrator.WINDOW`; a larger follow is a continuous batch, refilled as samples
finish), so a chunk's slow tail is paid once per chunk: a few large chunks per worker."""

_WORKER_PROBLEM = None


@dataclass
class ScanResult:
    """The samples of the base grid; ``refined``: the extra samples of boundary refinement; ``robustness``:
    the robustness radius of the best admissible sample (a :class:`~ffsr_pin.analysis.robustness.RobustnessRadius`)."""

    samples: list[ScanSample]
    measure: str
    margin: float
    refined: list[ScanSample] = field(default_factory=list)
    robustness: object = None

    @property
    def admissible_fraction(self) -> float:
        return float(np.mean([s.admissible for s in self.samples])) if self.samples else 0.0

    def to_json(self) -> dict:
        from ffsr_pin.analysis.refine import fraction_estimate

        out = {
            "measure": self.measure,
            "margin": self.margin,
            "samples": len(self.samples),
            "admissible_fraction": self.admissible_fraction,
            **fraction_estimate(self.samples, self.refined),
        }
        if self.robustness is not None:
            out.update(self.robustness.to_json())
            out["robustness_centre"] = self.robustness.centre.to_json()
        out["results"] = [s.to_json() for s in self.samples]
        if self.refined:
            out["refined_results"] = [s.to_json() for s in self.refined]
        return out


def theta0_grid(samples: int) -> np.ndarray:
    """θ0 [deg] evenly spaced over [0°, 360°)."""
    return np.arange(samples) * 360.0 / samples


def _init_worker(source: Config | Problem, parent_pid: int | None = None) -> None:
    global _WORKER_PROBLEM
    if parent_pid is not None:  # a pool worker: it dies with the scan (also on SIGKILL); Ctrl-C is the parent's
        die_with_parent(parent_pid, ignore_interrupt=True)
        warnings.simplefilter("ignore", UserWarning)  # the parent loaded the same robot and said it once
    _WORKER_PROBLEM = scan_problem(source)


def _classify_in_worker(quaternion: np.ndarray, stop_at_margin: bool = True) -> ScanSample:
    return classify(_WORKER_PROBLEM, quaternion, stop_at_margin)


def _classify_chunk_in_worker(quaternions: np.ndarray, stop_at_margin: bool = True) -> list[ScanSample]:
    from ffsr_pin.analysis.classify import classify_chunk

    return classify_chunk(_WORKER_PROBLEM, quaternions, stop_at_margin)


def _classify_all_in_worker(quaternions: np.ndarray, stop_at_margin: bool = True) -> list[ScanSample]:
    """Each attitude of ``quaternions`` by the per-sample follower, in this worker."""
    return [_classify_in_worker(q, stop_at_margin) for q in quaternions]


MIN_CHUNK = 48
"""Fewest attitudes per chunk: smaller batches lose more to the lockstep's per-step overhead than they gain."""


def chunks(quaternions: np.ndarray, workers: int, size: int = CHUNK, smallest: int = MIN_CHUNK) -> list[np.ndarray]:
    """Consecutive chunks of at most ``size`` attitudes, at least one per worker when there are enough (chunks
    of at least ``smallest``).

    One per worker, not two: each chunk is one lockstep, whose every step costs its numpy calls whatever its
    rows, so a batch smaller than the workers' chunks (the robustness radius's 544 attitudes of Example 2) runs
    fastest as one lockstep on each (measured 3.9 against 5.3 s on 2 cores, median of 4 alternated)."""
    count = max(1, min(len(quaternions) // smallest, max(-(-len(quaternions) // size), workers)))
    return [c for c in np.array_split(quaternions, count) if len(c)]


class Classifier:
    """Classifies batches of initial attitudes over a process pool that lives as long as this object.

    Each process builds the scan problem once (one model and its data); a batch is split into chunks of a few
    hundred attitudes, each classified by the batched engine (``engine=True``) or sample by sample.
    """

    def __init__(
        self,
        source: Config | Problem,
        workers: int = 0,
        engine: bool = True,
        chunksize: int = 16,
        stop_at_margin: bool = True,
    ) -> None:
        """``source``: a configuration, or a problem already built from it (forked workers do not load its robot
        again, and share its scan variant's engine and IK seed table when they were built before: see
        :func:`~ffsr_pin.analysis.classify.scan_problem`)."""
        self.stop_at_margin = stop_at_margin
        self.workers = pool_size(workers)
        self.engine = engine
        self.chunksize = chunksize
        self.pool = None
        if self.workers == 1:
            _init_worker(source)
        else:
            if engine and isinstance(source, Problem):  # built once here: the workers fork with them
                prepared_scan_problem(source)
            self.pool = ProcessPoolExecutor(
                max_workers=self.workers,
                mp_context=fork_context(),  # the workers inherit the engine and seed table built just above
                initializer=_init_worker,
                initargs=(source, os.getpid()),
            )

    def __enter__(self) -> Classifier:
        return self

    def __exit__(self, kind, *exc) -> None:
        if kind is not None and self.pool is not None:  # an error, Ctrl-C or SIGTERM: stop the workers now
            terminate_pool(self.pool)
            self.pool = None
        self.close()

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown()
            self.pool = None

    def submit(self, quaternions: np.ndarray, smallest_chunk: int = MIN_CHUNK) -> Iterator[list[ScanSample]]:
        """Start classifying ``quaternions`` (K, 4) on the pool at once, and return their samples chunk by chunk,
        in order, as :meth:`collect` waits for them (the caller may work meanwhile). Without a pool nothing is
        computed until then. ``smallest_chunk``: the fewest attitudes worth a process of the pool (a small batch
        that must come back quickly may split finer)."""
        quaternions = np.asarray(quaternions, dtype=float).reshape(-1, 4)
        if self.engine:
            work = partial(_classify_chunk_in_worker, stop_at_margin=self.stop_at_margin)
            items = chunks(quaternions, self.workers, smallest=smallest_chunk)
            return map(work, items) if self.pool is None else self.pool.map(work, items)
        work = partial(_classify_in_worker, stop_at_margin=self.stop_at_margin)
        samples = (
            map(work, quaternions) if self.pool is None else self.pool.map(work, quaternions, chunksize=self.chunksize)
        )
        return ([sample] for sample in samples)

    def submit_whole(self, quaternions: np.ndarray) -> Future | None:
        """Start classifying ``quaternions`` (K, 4) as one chunk on one process of the pool, at once: its Future (of
        the samples, in order), which the caller may cancel while it waits in the pool's queue. None without a
        pool (nothing is started: the caller classifies them when it needs them)."""
        if self.pool is None:
            return None
        quaternions = np.asarray(quaternions, dtype=float).reshape(-1, 4)
        work = _classify_chunk_in_worker if self.engine else _classify_all_in_worker
        return self.pool.submit(work, quaternions, self.stop_at_margin)

    @staticmethod
    def collect(pending: Iterator[list[ScanSample]], bar=None) -> list[ScanSample]:
        """The samples of a :meth:`submit`, in order, once they are all classified."""
        samples: list[ScanSample] = []
        for chunk in pending:
            samples.extend(chunk)
            if bar is not None:
                bar.update(len(chunk))
            raise_if_interrupted()
        return samples

    def __call__(self, quaternions: np.ndarray, bar=None, smallest_chunk: int = MIN_CHUNK) -> list[ScanSample]:
        """The samples of ``quaternions`` (K, 4), in order (see :meth:`submit`)."""
        return self.collect(self.submit(quaternions, smallest_chunk), bar)

    def admissible(self, quaternions: np.ndarray) -> np.ndarray:
        return np.array([s.admissible for s in self(quaternions)], dtype=bool)


def scan_attitudes(
    source: Config | Problem,
    quaternions: np.ndarray,
    workers: int = 0,
    progress: bool = True,
    chunksize: int = 16,
    stop_at_margin: bool = True,
    engine: bool = True,
    refine: int = 0,
    robustness: bool = False,
) -> ScanResult:
    """Classify every initial attitude in ``quaternions`` (K×4); ``workers`` = 0 uses every core.

    ``source``: the configuration, or a problem already built from it (see :class:`Classifier`).

    With ``stop_at_margin=False`` every run goes on to B (or to its DS), so min |measure| is the whole path's.
    ``engine``: the batched engine on chunks of attitudes (default), or the per-sample follower.
    ``refine``: that many more samples where neighbouring samples disagree (see :mod:`ffsr_pin.analysis.refine`).
    ``robustness``: the robustness radius of the best admissible sample (see :mod:`ffsr_pin.analysis.robustness`).
    """
    quaternions = np.asarray(quaternions, dtype=float)
    config = source.config if isinstance(source, Problem) else source
    with Classifier(source, workers, engine, chunksize, stop_at_margin) as classifier:
        bar = _progress(len(quaternions) + refine, progress)
        samples = classifier(quaternions, bar)
        result = ScanResult(samples=samples, measure=config.singularity.measure, margin=config.singularity.margin)
        planar = samples[0].theta0_deg is not None if samples else False
        if refine > 0:
            from ffsr_pin.analysis.refine import refine_boundary

            result.refined = refine_boundary(classifier, samples, refine, planar, bar)
        bar.close()
        if robustness:
            result.robustness = best_robustness(classifier, result, planar)
    return result


def best_sample(admissible: np.ndarray, min_abs_measure: np.ndarray) -> int | None:
    """Index of the admissible sample with the largest min |measure| (the first of equals); None if none is."""
    admissible = np.asarray(admissible, dtype=bool)
    if not admissible.any():
        return None
    return int(np.argmax(np.where(admissible, np.asarray(min_abs_measure, dtype=float), -np.inf)))


def nearest_failing_deg(quaternions: np.ndarray, admissible: np.ndarray, centre: np.ndarray) -> float | None:
    """Geodesic angle [deg] from ``centre`` to the nearest inadmissible sample of ``quaternions`` (K, 4), the
    robustness radius's upper bracket; None if every sample is admissible."""
    failing = np.asarray(quaternions, dtype=float).reshape(-1, 4)[~np.asarray(admissible, dtype=bool)]
    if not failing.size:
        return None
    return float(np.degrees(2.0 * np.arccos(np.clip(np.max(np.abs(failing @ centre)), -1.0, 1.0))))


def best_robustness(classifier: Classifier, result: ScanResult, planar: bool, centre: ScanSample | None = None):
    """The robustness radius of ``centre``, by default the admissible sample with the largest min |measure|
    (None if none is); the nearest inadmissible sample brackets it from above.

    Its k-section asks for one round of shells after the other, each round a call of the pool that keeps the
    cores busy only while its ~100 attitudes run. So the search is run first on the verdicts of the scan's
    nearest samples, every attitude it asked about is classified in one batch, and the search then runs on the
    engine's verdicts kept from that batch (:class:`~ffsr_pin.analysis.prefetch.PrefetchedVerdicts`): the radius and
    the shells are the search's own; a wrong guess only costs the calls it did not save."""
    from ffsr_pin.analysis.prefetch import PrefetchedVerdicts
    from ffsr_pin.analysis.robustness import robustness_radius

    samples = result.samples + result.refined
    admissible = np.array([s.admissible for s in samples], dtype=bool)
    best = best_sample(admissible, [s.min_abs_measure for s in samples])
    if best is None:
        return None
    centre = centre if centre is not None else samples[best]
    quaternions = np.array([s.quaternion for s in samples])
    upper = nearest_failing_deg(quaternions, admissible, centre.quaternion)

    def search(verdicts):
        return robustness_radius(
            verdicts, centre.quaternion, planar, upper_deg=upper, centre_admissible=centre.admissible
        )

    verdicts = PrefetchedVerdicts(lambda q: list(classifier.admissible(q)))
    verdicts.prefetch_predicted(search, lambda q: nearest_verdicts(quaternions, admissible, q))
    radius = search(verdicts)
    radius.centre = centre
    return radius


def nearest_verdicts(quaternions: np.ndarray, admissible: np.ndarray, asked: np.ndarray) -> np.ndarray:
    """The verdict of the nearest of the classified ``quaternions`` (K, 4) (largest |q · q'|, the geodesic
    distance's order) for each of ``asked`` (M, 4): the guess the radius's prefetch runs its search on."""
    return np.asarray(admissible, dtype=bool)[np.argmax(np.abs(asked @ quaternions.T), axis=1)]


def scan_theta0(
    source: Config | Problem,
    samples: int,
    workers: int = 0,
    progress: bool = True,
    stop_at_margin: bool = True,
    engine: bool = True,
    refine: int = 0,
    robustness: bool = False,
) -> ScanResult:
    """Planar scan: θ0 evenly spaced over [0°, 360°)."""
    quaternions = np.array([att.planar_quaternion(np.radians(t)) for t in theta0_grid(samples)])
    return scan_attitudes(
        source,
        quaternions,
        workers,
        progress,
        stop_at_margin=stop_at_margin,
        engine=engine,
        refine=refine,
        robustness=robustness,
    )


def scan_grid(
    source: Config | Problem, samples: int, workers: int = 0, progress: bool = True, planar: bool = True, **options
) -> ScanResult:
    """``ffsr scan``'s grid: ``samples`` θ0 over [0°, 360°) for a planar system, an SO(3) grid for a spatial one.

    ``source``: the configuration, or its problem already built (see :class:`Classifier`); ``options``:
    ``engine``, ``refine``, ``robustness`` of :func:`scan_attitudes`.
    """
    if samples < 1:
        raise InputValueError(f"a scan needs a positive number of samples, got {samples}", option="samples")
    if planar:
        return scan_theta0(source, samples, workers, progress, **options)
    from ffsr_pin.model.so3 import so3_grid

    return scan_attitudes(source, so3_grid(samples), workers, progress, **options)


def _progress(total: int, enabled: bool):
    """The scan's bar on stderr; switched off, one that starts no thread (see :mod:`ffsr_pin.progress`)."""
    from ffsr_pin.progress import progress_bar

    return progress_bar(enabled, total=total, desc="scan", unit="attitude")
