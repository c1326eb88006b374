"""The per-sample follower's tolerances, its thresholds of a singular start, and its evaluation budget.

The tolerances are scipy's ``solve_ivp`` options (:data:`ACCURATE` for one follow, :data:`FAST` for scans); the
budget bounds the right-hand-side evaluations of one follow, growing with the path's spans, after which the
integration is abandoned as stalled or out of budget (the batched engine's step budget is a sixth of it:
:data:`ffsr_pin.follow.engine.integrator.EVALUATIONS_PER_STEP`).
"""

from __future__ import annotations

import numpy as np

from ffsr_pin.errors import IntegrationOutOfBudget, IntegrationStalled

ACCURATE = dict(method="DOP853", rtol=1e-11, atol=1e-12)
"""Tolerances for a single follow: path error ~1e-9 m and momentum drift ~1e-12."""
FAST = dict(method="RK45", rtol=1e-7, atol=1e-9)
"""Tolerances for scans, where only the classification and min |measure| (to ~1e-4) are needed."""

SPAN_NUDGE = 1e-12
"""p′ is evaluated this far (in σ) inside the current span, so that a corner's two tangents are not mixed."""

SINGULAR_START_RATIO = 1e-9
"""A start whose |r| is below this fraction of the Hadamard bound of S is declared already singular."""
WIDE_SINGULAR_RATIO = 1e-4
"""For a wide S (a redundant arm), r = det(S Sᵀ) never changes sign: the motion is declared singular when r
falls to this fraction of its start value (the manipulability to 1 % of its start). There the minimum-norm
joint rates per metre of path exceed a hundred times their start value, and the integration would
otherwise creep towards a singularity it may only reach asymptotically."""
MAX_EVALUATIONS = 50_000
"""Right-hand-side evaluations of a follow along a path of one span after which it is abandoned as stalled."""
EVALUATIONS_PER_SPAN = 500
"""More evaluations for each further span of the path (between its rest and waypoint fractions): a polyline or
spline of thousands of waypoints takes tens to hundreds of evaluations per span where it is far from any DS."""
CREEP_EVALUATIONS = MAX_EVALUATIONS // 2
"""An integration out of budget that spent this many evaluations without crossing a span's end creeps (towards a
singularity); one that kept crossing spans ran out of budget for the path's many spans."""


def path_spans(path) -> int:
    """The spans of a path: the intervals between its rest and waypoint fractions (a line has one)."""
    return max(1, int(np.union1d(path.rest_fractions, path.waypoint_fractions).size) - 1)


def evaluation_budget(path) -> int:
    """Right-hand-side evaluations a follow along ``path`` may take: MAX_EVALUATIONS, plus EVALUATIONS_PER_SPAN for
    each span after the first (the batched engine's step budget is a sixth of it)."""
    return MAX_EVALUATIONS + EVALUATIONS_PER_SPAN * (path_spans(path) - 1)


def out_of_budget(path, at: float, since_span: int) -> IntegrationOutOfBudget | IntegrationStalled:
    """The error of a follow along ``path`` that used up its budget at path fraction ``at``, ``since_span``
    evaluations after it last crossed a span's end: out of budget (still making progress), or stalled (creeping)."""
    budget, span_count = evaluation_budget(path), path_spans(path)
    if since_span < CREEP_EVALUATIONS:
        return IntegrationOutOfBudget(
            f"the integration ran out of its budget of {budget} evaluations at fraction {at:.4g} of the path, "
            f"still making progress: the path's {span_count} spans (between its waypoints) are too many or too "
            f"tight for it ({MAX_EVALUATIONS} + {EVALUATIONS_PER_SPAN} per span); give fewer or smoother waypoints"
        )
    return IntegrationStalled(
        f"the integration stalled at fraction {at:.4g} of the path after {budget} evaluations (the motion "
        "creeps towards a singularity); choose another start attitude"
    )
