"""Singularity measures: one object per measure, one file each, and the registry that names them.

Adding a measure: write ``measures/<name>.py`` with a :class:`~ffsr_pin.model.measures.base.Measure` subclass and
add it to :data:`REGISTRY` below.
"""

from __future__ import annotations

from ffsr_pin.errors import MeasureError
from ffsr_pin.model.measures.augmented import Augmented
from ffsr_pin.model.measures.base import Measure
from ffsr_pin.model.measures.generalized_jacobian import GeneralizedJacobian
from ffsr_pin.model.measures.in_plane import InPlane
from ffsr_pin.model.measures.manipulability import Manipulability

REGISTRY: dict[str, Measure] = {m.name: m for m in (Augmented(), GeneralizedJacobian(), InPlane(), Manipulability())}
"""Every measure by its ``singularity.measure`` name."""


def get_measure(name: str) -> Measure:
    """The registered measure called ``name``; a MeasureError listing the others otherwise."""
    try:
        return REGISTRY[name]
    except (KeyError, TypeError):
        raise MeasureError(f"unknown singularity measure {name!r}; choose one of {', '.join(REGISTRY)}") from None


__all__ = ["Measure", "REGISTRY", "get_measure"]
