"""Search the path itself: a spline (or polyline) from A to B that is admissible from a given start.

The paper fixes the path and solves for the start; when no start works (a fixed attitude, tight pointing limits)
the dual problem is to move the path. Its references do this locally (Xu et al., ref. [7], deviate the
end-effector near a DS; Papadopoulos, ref. [6], plans point to point away from DS), and Calzolari, Lampariello
and Giordano ("Singularity maps of space robots and their application to gradient-based trajectory planning",
RSS 2020) use the singular set as a constraint of a trajectory optimisation. Here the candidates are

    p(σ) = the spline (or polyline) through A, W_1, …, W_K, B,       x = (W_1, …, W_K[, attitude])

with K free interior waypoints [m] (and, with ``any_attitude``, the start attitude: θ0 [rad] for a planar base,
a rotation vector [rad] from the configured attitude for a spatial one). Each candidate is followed from its
start (eqs 8–9, the batched engine, a whole generation in one batch per worker) and scored by its smallest margin
along the motion, in units of |S0| (of |S(A)| when S0 = 0):

    score = min( (min_σ |S| − |S0|) / |S0|,  min_c margin_c / 10° )

minus 1 and the shortfall (1 − stop fraction) when the motion does not reach B, and minus 1 plus the depth [m]
over L_line when it enters the keep-out volume around the body (:mod:`ffsr_pin.planners.keepout`) or leaves the
joint limits. A candidate longer than ``ratio`` L_line is first shrunk toward the line onto that length
(:mod:`~ffsr_pin.planners.search.repair`: CMA-ES is told its path's score, less a penalty on the distance of the
repair). A candidate whose curve leaves the reach (sampled at ``REACH_SAMPLES`` points) is not followed.
The score is maximised by CMA-ES (N. Hansen, "The CMA Evolution Strategy: A Tutorial", arXiv:1604.00772; the
``cma`` package), seeded so that a run repeats. A path that stays in the PIW (:mod:`ffsr_pin.analysis.workspace`,
``workspace_spatial``: shells of radius about the CM) cannot meet a DS from any start, so CMA-ES starts from the
line's waypoints moved radially into the nearest PIW shell (:func:`piw_waypoints`; the line's own where the
shells do not apply: h_CM ≠ 0, a pose task, no PIW).

Candidates are scored with looser tolerances than a scan's (``scorer.SCORING_TOLERANCES``: a score only ranks
them). CMA-ES runs until the budget, its own termination, or, once an admissible candidate is known, until the
best score is certain: at its bound (from a given start no path scores above (|S(A)| − |S0|) / |S0|, since min |S|
along a motion is at most the start's), or gaining less than ``run.STALL_GAIN`` in ``run.STALL_GENERATIONS``
generations, below what the scores resolve.

The best candidates are then followed again by the per-sample follower (the reference, accurate tolerances):
the first that it finds admissible, that stays in the reach (checked exactly) and clear of the body along its
trajectory is the answer; if none is, the best candidate is reported with ``admissible`` false.

The modules: ``settings`` (:class:`SearchSettings`, the flags; :class:`SearchSpec`, what each process is given),
``scorer`` (the score and its named tiers, :class:`~ffsr_pin.planners.search.scorer.ScoreTier`), ``repair`` (the
length limit as a repair), ``shells`` (the
first guess in the PIW), ``pool`` (a generation scored over a process pool), ``verdict`` (the per-sample
follower's verdicts; the configured path's computed ahead on a spare core), ``result`` (:class:`SearchResult`) and ``run``
(:func:`search_path`: CMA-ES, then the verification).
"""

from __future__ import annotations

from ffsr_pin.planners.search.result import SearchResult
from ffsr_pin.planners.search.run import make_spec, search_path, start_robustness
from ffsr_pin.planners.search.scorer import CandidateScorer, Scores, ScoreTier, check_engine, decode
from ffsr_pin.planners.search.settings import (
    DEFAULT_CLEARANCE,
    DEFAULT_EVALUATIONS,
    DEFAULT_LENGTH_RATIO,
    DEFAULT_POPULATION,
    DEFAULT_WAYPOINTS,
    MAX_WAYPOINTS,
    SearchSettings,
    SearchSpec,
)
from ffsr_pin.planners.search.shells import piw_shells, piw_waypoints
from ffsr_pin.planners.search.verdict import follow_candidate

__all__ = [
    "CandidateScorer",
    "DEFAULT_CLEARANCE",
    "DEFAULT_EVALUATIONS",
    "DEFAULT_LENGTH_RATIO",
    "DEFAULT_POPULATION",
    "DEFAULT_WAYPOINTS",
    "MAX_WAYPOINTS",
    "ScoreTier",
    "Scores",
    "SearchResult",
    "SearchSettings",
    "SearchSpec",
    "check_engine",
    "decode",
    "follow_candidate",
    "make_spec",
    "piw_shells",
    "piw_waypoints",
    "search_path",
    "start_robustness",
]
