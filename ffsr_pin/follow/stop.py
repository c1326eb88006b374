"""Why an integration along the path stopped: one enumeration for both followers.

The per-sample follower (:mod:`ffsr_pin.follow.accurate`) and the batched engine (:mod:`ffsr_pin.follow.engine`)
report these, and the JSON of ``follow`` and ``scan`` prints their values. A :class:`StopReason` is a ``str``
(:class:`enum.StrEnum`), so it compares, hashes, formats and serialises as its value: ``"reached"`` and
``StopReason.REACHED`` are the same to a reader of the JSON and to code that tests ``== "reached"``.
"""

from __future__ import annotations

import sys
from enum import Enum

if sys.version_info >= (3, 11):
    from enum import StrEnum
else:  # Python 3.10: the same behaviour, spelled out

    class StrEnum(str, Enum):
        def __str__(self) -> str:
            return str(self.value)

        def __format__(self, spec: str) -> str:
            return format(str(self.value), spec)


class StopReason(StrEnum):
    RUNNING = "running"
    """Not stopped yet (the engine's state of a sample still integrating; never in a result)."""
    REACHED = "reached"
    """Got to the target end of the path."""
    SINGULARITY = "singularity"
    """Met a dynamic singularity: the DS event r of eq (8) (see :mod:`ffsr_pin.model.measures.base`)."""
    MARGIN = "margin"
    """|measure| fell to |S0| (``stop_at_margin``: the outcome of a scan's sample is known)."""
    JOINT_LIMIT = "joint_limit"
    """Left the joint limits (the engine with ``stop_at_margin``)."""
    STALLED = "stalled"
    """The integration crept and was abandoned (its step budget, or a step too small)."""
    SINGULAR_START = "singular_start"
    """The start itself is at a DS."""
    POINTING = "pointing"
    """A pointing constraint's margin fell through 0 (:mod:`ffsr_pin.model.pointing`)."""
    BUDGET = "budget"
    """Out of steps while still advancing: too many path spans for the budget, not a singularity."""


CODES: tuple[StopReason, ...] = tuple(StopReason)
"""The reasons in a fixed order: the engine keeps each sample's as an integer index into it (0: running)."""


def code(reason: StopReason) -> int:
    """The engine's integer code of ``reason`` (its index in :data:`CODES`)."""
    return CODES.index(reason)
