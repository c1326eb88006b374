"""ffsr_pin: path planning for free-floating space robots that avoids dynamic singularities.

Implements Nanos & Papadopoulos, "On Cartesian Motions with Singularities Avoidance for Free-floating Space
Robots", on Pinocchio models loaded from URDF.

The names below are imported on first use (PEP 562), so that ``import ffsr_pin.cli`` stays light: the
``ffsr`` command installs its signal handling before Pinocchio and numpy are loaded.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "Config": "config", "load_config": "config", "FfsrError": "errors", "FollowResult": "follow",
    "PathFollower": "follow", "MomentumModel": "momentum", "MomentumTerms": "momentum",
    "singularity_measure": "momentum", "solve_rates": "momentum", "Line": "paths", "Problem": "problem",
    "FreeFloatingRobot": "robot", "load_robot": "robot", "Study": "api", "load": "api",
}

__all__ = sorted(_EXPORTS)
__version__ = "0.1.0"


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
