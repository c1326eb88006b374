"""Beyond the paper: the most robust start, the one on the configured branch whose smallest |S| along the whole path
is largest.

:func:`most_robust_attitude` takes the best samples of an SO(3) scan (:mod:`ffsr_pin.model.so3`) and refines them
by a batched pattern search on rotation-vector perturbations (a compass search, :func:`pattern_search`); its
robustness radius (:mod:`ffsr_pin.analysis.robustness`) says how exactly it must be set. Under pointing limits the
search keeps its motion away from the cones' edges (:func:`sample_robustness`).

Speed: a caller that leaves the pool's other cores idle (the default target of a manoeuvre) splits each
pattern-search iteration over the pool, a start's trials on each process (:func:`search_start`'s ``split``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.model import attitude as att
from ffsr_pin.model.so3 import so3_grid

if TYPE_CHECKING:
    from ffsr_pin.analysis.robustness import RobustnessRadius
    from ffsr_pin.problem import Problem


@dataclass
class Recommendation:
    """The start on the configured branch that maximises the smallest |S| along the whole path, and its
    robustness radius (see :mod:`ffsr_pin.analysis.robustness`)."""

    initial_q: np.ndarray
    initial_quaternion: np.ndarray
    min_abs_measure: float
    admissible: bool
    evaluations: int
    scan_best: float
    robustness: RobustnessRadius | None = None
    pointing: list = field(default_factory=list)
    """Each pointing cone's smallest margin along the recommended motion (:class:`~ffsr_pin.follow.accurate.PointingMargin`)."""

    def to_json(self) -> dict:
        return {
            "initial_q": [float(x) for x in self.initial_q],
            "initial_quaternion": [float(x) for x in self.initial_quaternion],
            "min_abs_measure": self.min_abs_measure,
            "admissible": self.admissible,
            "evaluations": self.evaluations,
            "scan_best_min_abs_measure": self.scan_best,
            **({} if self.robustness is None else self.robustness.to_json()),
            **({"pointing": [p.to_json() for p in self.pointing]} if self.pointing else {}),
        }


POINTING_PADDING_DEG = 5.0
"""Under pointing limits, a start whose motion comes closer than this [deg] to a cone's edge counts as
proportionally less robust (min |S| times margin / padding): min |S| alone put the recommended start on the edge."""


def sample_robustness(sample) -> float:
    """What the robust start maximises, read off a scan sample (a :class:`~ffsr_pin.analysis.classify.ScanSample`): min |S|
    along A → B on the configured branch, scaled down under pointing limits where the motion passes within
    ``POINTING_PADDING_DEG`` of a cone's edge; 0 if S changed sign; when the path fails, −(1 − stop fraction),
    so that the search is pulled towards runs that get further."""
    if sample.reached:
        if not sample.admissible:
            return 0.0
        if sample.pointing_margin_deg is None:
            return sample.min_abs_measure
        return sample.min_abs_measure * min(1.0, sample.pointing_margin_deg / POINTING_PADDING_DEG)
    return -(1.0 - float(np.nan_to_num(sample.stop_fraction, nan=0.0)))


POOL_SAMPLES = 512
"""The robust start's SO(3) scan uses the process pool above this many samples."""
SEARCH_RADIUS = 0.05
"""First step [rad] of the pattern search around each start (the old simplex's size)."""
SEARCH_DIRECTIONS = 12
"""Rotation directions tried per pattern-search iteration."""


def pattern_search(
    evaluate, centres: np.ndarray, values: np.ndarray, evaluations: int
) -> tuple[np.ndarray, np.ndarray, int]:
    """Maximise ``evaluate`` over SO(3) from several starts in lockstep: a compass search on rotation vectors.

    Each iteration tries ``SEARCH_DIRECTIONS`` rotations of the current step about every start still
    searching (one batch); a start moves to the best one if it improves, else halves its step. A start stops
    when its step falls below 1e-4 rad or it has spent ``evaluations``.
    """
    from ffsr_pin.analysis.robustness import rotate, sphere_directions

    directions = sphere_directions(SEARCH_DIRECTIONS)
    best, best_value = centres.copy(), values.copy()
    step = np.full(len(centres), SEARCH_RADIUS)
    spent = np.zeros(len(centres), dtype=int)
    count = 0
    while True:
        active = np.flatnonzero((step > 1e-4) & (spent + SEARCH_DIRECTIONS <= evaluations))
        if not active.size:
            return best, best_value, count
        trial = np.vstack([rotate(best[k], step[k] * directions) for k in active])
        scores = evaluate(trial).reshape(active.size, SEARCH_DIRECTIONS)
        count += trial.shape[0]
        spent[active] += SEARCH_DIRECTIONS
        for i, k in enumerate(active):
            j = int(np.argmax(scores[i]))
            if scores[i, j] > best_value[k]:
                best[k], best_value[k] = trial[i * SEARCH_DIRECTIONS + j], scores[i, j]
            else:
                step[k] *= 0.5


def robust_start_classifier(problem: Problem, samples: int, workers: int = 0, radius: bool = True):
    """The :class:`~ffsr_pin.analysis.scan.Classifier` of :func:`most_robust_attitude`: a pool pays off for a large scan,
    or for the radius's rounds of shells; its start-up costs more than a small scan on one core."""
    from ffsr_pin.analysis.scan import Classifier

    return Classifier(problem, workers if samples > POOL_SAMPLES or radius else 1)


def most_robust_attitude(
    problem: Problem,
    samples: int = 128,
    starts: int = 2,
    evaluations: int = 60,
    workers: int = 0,
    radius: bool = True,
    classifier=None,
    scanned: list | None = None,
) -> Recommendation:
    """Maximise min |S| over SO(3): the best ``starts`` of an SO(3) scan, refined by a batched pattern search.

    ``radius``: also the robustness radius of the result (:mod:`ffsr_pin.analysis.robustness`). ``classifier``: a
    :func:`robust_start_classifier` to use (else one is started and closed here); ``scanned``: the samples
    of its scan of ``so3_grid(samples)``, if already classified.
    """
    if classifier is None:
        with robust_start_classifier(problem, samples, workers, radius) as own:
            return most_robust_attitude(problem, samples, starts, evaluations, workers, radius, own)
    searched = search_start(problem, samples, starts, evaluations, classifier, scanned)
    # The radius's first round of shells depends on no verdict: the pool classifies it while this process follows
    # the recommended start with the configured (accurate) tolerances, which decides whether there is a radius.
    ahead = StartRobustness(classifier, searched.scanned, searched.quaternion) if radius else None
    recommendation = followed_start(problem, searched)
    if ahead is not None and recommendation.admissible:
        recommendation.robustness = ahead.radius()
    return recommendation


@dataclass
class SearchedStart:
    """The best attitude of the SO(3) scan and its pattern search (w ≤ 0, one of ±q), before it is followed; the
    classifications it took, and the scan's samples and best min |S|."""

    quaternion: np.ndarray
    evaluations: int
    scanned: list
    scan_best: float


def search_start(
    problem: Problem,
    samples: int,
    starts: int,
    evaluations: int,
    classifier,
    scanned: list | None = None,
    split: bool = False,
) -> SearchedStart:
    """The best ``starts`` of the SO(3) scan of ``so3_grid(samples)`` (``scanned``, else classified here by
    ``classifier``), refined by :func:`pattern_search` of at most ``evaluations`` each over the pool.

    ``split``: each iteration's trials split over the pool's processes, one start's :data:`SEARCH_DIRECTIONS` each,
    for a caller that leaves the pool's other cores idle meanwhile (the default target of a manoeuvre: no
    section V beside it). The verdicts are the same (the engine follows each attitude alone, whatever the batch)."""
    scanned = classifier(so3_grid(samples)) if scanned is None else scanned
    ranked = sorted(scanned, key=lambda s: -s.min_abs_measure if s.admissible else np.inf)
    centres = np.array([s.quaternion for s in ranked[:starts]])
    values = np.array([sample_robustness(s) for s in ranked[:starts]])

    # Unsplit, each iteration's trials are one lockstep of the engine, in one process: the steps of a lockstep cost
    # their numpy calls whatever their rows, so 12 attitudes cost nearly as much as 24 (0.07 against 0.10 CPU s for
    # Example 2's), and a split adds CPU on cores that section V (plan) also needs. Split, the wait per iteration
    # is the 12's: for a caller whose other cores would idle.
    chunk = {"smallest_chunk": SEARCH_DIRECTIONS} if split else {}

    def evaluate(quaternions: np.ndarray) -> np.ndarray:
        return np.array([sample_robustness(s) for s in classifier(quaternions, **chunk)])

    best, best_values, count = pattern_search(evaluate, centres, values, evaluations)
    best_quat = att.normalised(best[int(np.argmax(best_values))])
    if best_quat[3] > 0:
        best_quat = -best_quat
    return SearchedStart(best_quat, count + samples + len(centres), scanned, float(ranked[0].min_abs_measure))


def followed_start(problem: Problem, searched: SearchedStart) -> Recommendation:
    """The :class:`Recommendation` of ``searched``, followed with the configured (accurate) tolerances; no radius."""
    final = problem.follow_from_attitude(searched.quaternion)
    return Recommendation(
        initial_q=final.start.joint_angles,
        initial_quaternion=searched.quaternion,
        min_abs_measure=final.min_abs_measure,
        admissible=final.admissible,
        evaluations=searched.evaluations,
        scan_best=searched.scan_best,
        pointing=final.pointing,
    )


class _Asked(Exception):
    """Stops a search at its first request for verdicts (:meth:`StartRobustness.__init__`)."""


class StartRobustness:
    """The robustness radius of the recommended start ``centre`` (admissible: the accurate follower's verdict), the
    scan's nearest inadmissible sample bracketing it from above. Each round of the k-section's shells is one batch
    on one process, and the round that follows if all of its shells pass runs beside it on another
    (:class:`~ffsr_pin.analysis.lookahead.LookaheadVerdicts`). The first round and its guess are submitted at once
    (they depend on no verdict), so that the pool works on them while the caller follows the centre; :meth:`radius`
    then runs the search.

    Not :func:`~ffsr_pin.analysis.scan.best_robustness`'s prefetch (one batch of the shells that the scan's nearest
    verdicts predict): the recommended start is the scan's most robust region, whose radius reaches towards the
    nearest failing sample, where a nearest-sample guess is wrong from the second round on (Example 2: 544 attitudes
    prefetched for the 96 of the first round, then the 448 of the later rounds anyway). The guess here is one round
    deep and costs no wait: the process it runs on would idle otherwise."""

    def __init__(self, classifier, scanned: list, centre: np.ndarray) -> None:
        from ffsr_pin.analysis.lookahead import LookaheadVerdicts
        from ffsr_pin.analysis.scan import nearest_failing_deg

        self.centre = centre
        quaternions = np.array([s.quaternion for s in scanned])
        self.upper = nearest_failing_deg(quaternions, np.array([s.admissible for s in scanned], dtype=bool), centre)
        self.verdicts = LookaheadVerdicts(classifier)

        def asked(quaternions: np.ndarray) -> list[bool]:
            raise _Asked

        try:  # the search's first request, after it named the first round and its guess: both are under way
            self._search(asked)
        except _Asked:
            pass

    def _search(self, admissible) -> RobustnessRadius:
        from ffsr_pin.analysis.robustness import robustness_radius

        return robustness_radius(
            admissible,
            self.centre,
            planar=False,
            upper_deg=self.upper,
            centre_admissible=True,
            ahead=self.verdicts.ahead,
        )

    def radius(self) -> RobustnessRadius:
        """The search, each round's verdicts from the batch started for it when it was named or guessed."""
        try:
            return self._search(self.verdicts)
        finally:
            self.verdicts.close()  # the last wrong guess, if it still waits


def recommend_robust_start(problem: Problem, classifier=None, scanned: list | None = None) -> Recommendation:
    """:func:`most_robust_attitude` with the configuration's ``plan:`` settings (samples, starts, evaluations) and
    ``scan.workers``; ``classifier`` and ``scanned`` as there."""
    plan = problem.config.plan
    return most_robust_attitude(
        problem,
        samples=plan.samples,
        starts=plan.starts,
        evaluations=plan.evaluations,
        workers=problem.config.scan.workers,
        classifier=classifier,
        scanned=scanned,
    )
