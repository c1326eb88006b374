"""``singularity:``: the measure of a DS (:mod:`ffsr_pin.model.measures`), its margin S0 on that measure's
scale, and the damping λ of damped least squares (reference [7]).
"""

from __future__ import annotations

from dataclasses import dataclass

from ffsr_pin.config.values import require_number, section
from ffsr_pin.errors import ConfigError
from ffsr_pin.model.measures import REGISTRY
from ffsr_pin.quoting import quoted

KNOWN = {"measure", "margin", "damping"}


@dataclass
class SingularityConfig:
    measure: str = "generalized_jacobian"
    margin: float = 0.0
    damping: float = 0.0  # λ of damped least squares (reference [7]); 0: exact rates, stop at a DS


def parse_singularity(data: dict, source: str) -> SingularityConfig:
    """The optional ``singularity:`` section."""
    singularity = section(data, "singularity", source, KNOWN, required=False)
    measure = singularity.get("measure", "generalized_jacobian")
    if (
        not isinstance(measure, str) or measure not in REGISTRY
    ):  # the registry itself: a measure registered at run time is known
        raise ConfigError(
            f"{source}: singularity.measure {quoted(measure)} is unknown; choose one of {', '.join(REGISTRY)}"
        )
    margin = require_number(singularity.get("margin", 0.0), f"{source}: singularity.margin")
    damping = require_number(singularity.get("damping", 0.0), f"{source}: singularity.damping")
    if damping < 0:
        raise ConfigError(f"{source}: singularity.damping must be ≥ 0, got {damping}")
    return SingularityConfig(measure=measure, margin=margin, damping=damping)
