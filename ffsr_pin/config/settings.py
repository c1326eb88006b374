"""``scan:`` and ``plan:``: how many attitudes a scan samples and on how many processes, and the settings of
``ffsr plan`` (the spatial tangency grid, the robust start's search, the planar edge finder's grid).
"""

from __future__ import annotations

from dataclasses import dataclass

from ffsr_pin.config.values import positive_int, require_number, section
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
        angles[key] = [require_number(v, f"{source}: plan.{key}") for v in values]
    return PlanConfig(
        q1=angles["q1"],
        q2=angles["q2"],
        samples=positive_int(plan, "samples", 128, f"{source}: plan.samples"),
        starts=positive_int(plan, "starts", 2, f"{source}: plan.starts"),
        evaluations=positive_int(plan, "evaluations", 60, f"{source}: plan.evaluations"),
        edge_samples=positive_int(plan, "edge_samples", 180, f"{source}: plan.edge_samples", minimum=8),
    )
