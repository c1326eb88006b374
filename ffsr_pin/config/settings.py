"""``scan:`` and ``plan:``: how many attitudes a scan samples and on how many processes, and the settings of
``ffsr plan`` (the spatial tangency grid, the robust start's search, the planar edge finder's grid).

The counts of ``plan:`` are bounded: the attitudes of the SO(3) scan, the robust start's starts, the edge finder's
θ0 grid and the (q1, q2) grid each keep a result per point, so each must fit in memory (as ``ffsr scan``'s samples,
:func:`ffsr_pin.bounds.check_sample_memory`), and a search takes at most :data:`MAX_PLAN_EVALUATIONS` steps. How
long such a plan takes is estimated by ``ffsr plan`` (:func:`plan_follows`), which asks for confirmation above ten
minutes.
"""

from __future__ import annotations

from dataclasses import dataclass

from ffsr_pin.bounds import SCAN_BYTES_PER_SAMPLE, check_sample_memory
from ffsr_pin.config.values import MAX_ANGLE, positive_int, require_number, section
from ffsr_pin.errors import ConfigError, FfsrError
from ffsr_pin.processes import check_workers
from ffsr_pin.quoting import quoted

KNOWN = {
    "scan": {"samples", "workers"},
    "plan": {"q1", "q2", "samples", "starts", "evaluations", "edge_samples"},
}


@dataclass
class ScanConfig:
    samples: int = 360
    workers: int = 0  # 0: all cores


@dataclass
class PlanConfig:
    """Settings of ``ffsr plan``; q1/q2 None: the spatial planner's default grid."""

    q1: list[float] | None = None  # [rad]
    q2: list[float] | None = None  # [rad]
    samples: int = 128
    starts: int = 2
    evaluations: int = 60
    edge_samples: int = 180


def parse_scan(data: dict, source: str) -> ScanConfig:
    """The optional ``scan:`` section."""
    scan = section(data, "scan", source, KNOWN["scan"], required=False)
    samples = positive_int(scan, "samples", 360, f"{source}: scan.samples")
    workers = scan.get("workers", 0)
    try:
        workers = check_workers(workers, f"{source}: scan.workers")
    except FfsrError as error:
        raise ConfigError(str(error)) from None
    return ScanConfig(samples=samples, workers=workers)


MAX_PLAN_EVALUATIONS = 100_000
"""Most steps of the robust start's pattern search (``plan.evaluations``)."""


def plan_follows(plan: PlanConfig, planar: bool, grid_points: int) -> tuple[int, int]:
    """About how many follows a plan runs: (in parallel over the scan's processes, one after another).

    Planar: the edge finder's θ0 scan (``edge_samples``), then about 60 for the roots and the recommendation.
    Spatial, counted in the batched engine's follows (what ``ffsr plan`` times): the SO(3) scan (``samples``), the
    pattern search (``starts`` × ``evaluations``, in batches) and the robustness radius (at most
    :data:`RADIUS_FOLLOWS`); and section V's work at each point of the (q1, q2) grid (``grid_points``): its roots,
    tangent attitudes and integrations, about :data:`SECTION_V_FOLLOWS_PER_POINT` follows' worth."""
    if planar:
        return plan.edge_samples, 60
    return plan.samples + plan.starts * plan.evaluations + RADIUS_FOLLOWS, SECTION_V_FOLLOWS_PER_POINT * grid_points


RADIUS_FOLLOWS = 1000
"""Attitudes the robustness radius classifies at most, about: its doubling and k-section rounds of 3 shells of 32,
each with the next round guessed beside it (Example 2: 17 shells, 704 attitudes with the guesses)."""
SECTION_V_FOLLOWS_PER_POINT = 60
"""Section V's work at one (q1, q2) point, in the batched engine's follows: Example 2's 6 points take about 0.6 s of
CPU (the margin's roots, the tangent circle's brentq roots, their integrations at the plan's tolerances), about
50 times an engine follow of its SO(3) scan (2 ms per attitude)."""


def _bounded_count(plan: dict, key: str, default: int, source: str, minimum: int = 1) -> int:
    where = f"{source}: plan.{key}"
    value = positive_int(plan, key, default, where, minimum=minimum)
    try:
        check_sample_memory(value, SCAN_BYTES_PER_SAMPLE, where)
    except FfsrError as error:
        raise ConfigError(str(error)) from None
    return value


def parse_plan(data: dict, source: str) -> PlanConfig:
    """The optional ``plan:`` section (see the module docstring)."""
    plan = section(data, "plan", source, KNOWN["plan"], required=False)
    angles = {}
    for key in ("q1", "q2"):
        value = plan.get(key)
        if value is None:
            angles[key] = None
            continue
        values = value if isinstance(value, list) else [value]
        if not values:
            raise ConfigError(f"{source}: plan.{key} must hold at least one angle [rad], got {quoted(value)}")
        angles[key] = [require_number(v, f"{source}: plan.{key}", MAX_ANGLE, " rad") for v in values]
    if angles["q1"] is not None and angles["q2"] is not None:
        try:
            check_sample_memory(
                len(angles["q1"]) * len(angles["q2"]), SCAN_BYTES_PER_SAMPLE, f"{source}: the plan.q1 × plan.q2 grid of"
            )
        except FfsrError as error:
            raise ConfigError(str(error)) from None
    evaluations = positive_int(plan, "evaluations", 60, f"{source}: plan.evaluations")
    if evaluations > MAX_PLAN_EVALUATIONS:
        raise ConfigError(
            f"{source}: plan.evaluations is {quoted(evaluations)}; give at most {MAX_PLAN_EVALUATIONS} "
            "steps of the robust start's search (60 by default)"
        )
    return PlanConfig(
        q1=angles["q1"],
        q2=angles["q2"],
        samples=_bounded_count(plan, "samples", 128, source),
        starts=_bounded_count(plan, "starts", 2, source),
        evaluations=evaluations,
        edge_samples=_bounded_count(plan, "edge_samples", 180, source, minimum=8),
    )
