"""Manoeuvres of the free-floating system that are not a Cartesian path: arm-only reorientation of the base
(:mod:`~ffsr_pin.manoeuvre.reorient`, its defaults, and :mod:`~ffsr_pin.manoeuvre.planner`, the method) on joint
trajectories with free shape coefficients (:mod:`~ffsr_pin.manoeuvre.trajectory`), and the mission, that
reorientation then the path (:mod:`~ffsr_pin.manoeuvre.mission`)."""

import importlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the names as mypy and the API reference read them
    from ffsr_pin.errors import ManoeuvreNotFound, MissionPathStops
    from ffsr_pin.manoeuvre.mission import MissionResult
    from ffsr_pin.manoeuvre.planner import plan_reorientation
    from ffsr_pin.manoeuvre.result import ReorientResult
    from ffsr_pin.manoeuvre.trajectory import JointTrajectory

_EXPORTS = {
    "plan_reorientation": "ffsr_pin.manoeuvre.planner",
    "ReorientResult": "ffsr_pin.manoeuvre.result",
    "ManoeuvreNotFound": "ffsr_pin.errors",
    "MissionPathStops": "ffsr_pin.errors",
    "JointTrajectory": "ffsr_pin.manoeuvre.trajectory",
    "MissionResult": "ffsr_pin.manoeuvre.mission",
}
"""Each name of the package and its module, imported on first use (PEP 562): a reorientation does not load the
mission's replay (and its scipy.interpolate)."""


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_EXPORTS})


__all__ = [
    "plan_reorientation",
    "ReorientResult",
    "ManoeuvreNotFound",
    "MissionPathStops",
    "JointTrajectory",
    "MissionResult",
]
