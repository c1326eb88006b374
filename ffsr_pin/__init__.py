"""ffsr_pin: path planning for free-floating space robots that avoids dynamic singularities.

Implements Nanos & Papadopoulos, "On Cartesian Motions with Singularities Avoidance for Free-floating Space
Robots", on Pinocchio models loaded from URDF.

The names below are imported on first use (PEP 562), so that ``import ffsr_pin.cli`` stays light: the
``ffsr`` command installs its signal handling before Pinocchio and numpy are loaded.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "Config": "ffsr_pin.config",
    "load_config": "ffsr_pin.config",
    "FfsrError": "ffsr_pin.errors",
    "FollowResult": "ffsr_pin.follow.accurate",
    "PathFollower": "ffsr_pin.follow.accurate",
    "MomentumModel": "ffsr_pin.model.momentum",
    "MomentumTerms": "ffsr_pin.model.momentum",
    "singularity_measure": "ffsr_pin.model.momentum",
    "solve_rates": "ffsr_pin.model.momentum",
    "Line": "ffsr_pin.paths",
    "Problem": "ffsr_pin.problem",
    "FreeFloatingRobot": "ffsr_pin.model.robot",
    "load_robot": "ffsr_pin.model.robot",
    "Study": "ffsr_pin.api",
    "load": "ffsr_pin.api",
}

__all__ = sorted(_EXPORTS)
__version__ = "0.1.0"


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
