"""The search's first guess: the line's waypoints moved into the PIW, where no start meets a DS.

A path that stays in the PIW (:mod:`ffsr_pin.analysis.workspace`, :mod:`ffsr_pin.analysis.workspace_spatial`:
shells of radius about the CM) cannot meet a DS from any start. The shells do not apply with h_CM ≠ 0, to a pose
task, or where there is no PIW; the waypoints are then the line's own.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.errors import FfsrError

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem

PIW_INSET = 0.1
"""A waypoint moved into a PIW shell lands this fraction of the shell's width inside it."""


def piw_shells(problem: Problem) -> list[list[float]]:
    """The PIW shells `[[r_min, r_max], …]` [m] about the system CM (planar: annuli), or [] where they do not apply."""
    try:
        if problem.robot.planar:
            from ffsr_pin.analysis.workspace import planar_workspace

            return planar_workspace(problem).piw
        from ffsr_pin.analysis.workspace_spatial import check_spatial_position_task, spatial_workspace

        check_spatial_position_task(problem)
        return spatial_workspace(problem).seed_shells  # never a redundant arm's shells inside the margin
    except FfsrError:  # h_CM ≠ 0, a pose task, a robot the workspace does not describe: no shells
        return []


def piw_waypoints(problem: Problem, waypoints: np.ndarray) -> np.ndarray:
    """The waypoints (K, d) [m] of the line, each moved along its radius about the CM into the nearest PIW shell
    (:data:`PIW_INSET` of its width inside), where no start meets a DS; unchanged without shells."""
    shells = [(a, b) for a, b in piw_shells(problem) if b - a > 0.0]
    if not shells:
        return waypoints
    out = np.array(waypoints, dtype=float)
    for k, point in enumerate(out):
        radius = float(np.linalg.norm(point))
        if radius == 0.0 or any(a <= radius <= b for a, b in shells):
            continue
        targets = [(a + PIW_INSET * (b - a)) if radius < a else (b - PIW_INSET * (b - a)) for a, b in shells]
        out[k] = point * (min(targets, key=lambda r: abs(r - radius)) / radius)
    return out
