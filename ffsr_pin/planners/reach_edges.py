"""Where the start A leaves the reach of the configured inverse-kinematics branch, as θ0 turns (section IV).

The arm's workspace relative to the CM is fixed in the base frame, so turning the base by θ0 can carry A out of it;
there the path cannot even start, and the band of inadmissible θ0 gains an edge that no tangency gives.

On the grid, A has the configured branch where the seeded batched search finds it exactly once
(:func:`ffsr_pin.follow.ik.start.batch_start_joint_angles`, the scans' first search: a solution of the inverse
kinematics on the branch, so one exists), the whole grid in one call, about 30 times cheaper than the per-attitude
search; the per-attitude search (:meth:`~ffsr_pin.problem.Problem.start_joint_angles`) decides where it is not
conclusive (out of reach, quickly), and between grid points as the edges are refined.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.errors import FfsrError
from ffsr_pin.model import attitude as att

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem

REACH_GRID = 120
"""θ0 samples (3° apart) at which the start's inverse kinematics is tried when looking for reach edges."""


def start_reach_edges(problem: Problem, grid: int = REACH_GRID) -> list[float]:
    """θ0 [deg] where the configured inverse-kinematics branch at A appears or disappears.

    The arm's workspace relative to the CM is fixed in the base frame, so turning the base by θ0 can carry A
    out of it; there the path cannot even start, and the band of inadmissible θ0 gains an edge. Found on a
    grid and refined by bisection to 1e-6 rad.
    """
    from ffsr_pin.analysis.classify import scan_problem
    from ffsr_pin.follow.ik.start import batch_start_joint_angles

    def startable(theta_rad: float) -> bool:
        try:
            problem.start_joint_angles(att.planar_quaternion(theta_rad))
        except FfsrError:
            return False
        return True

    thetas = np.linspace(0.0, 2.0 * np.pi, grid, endpoint=False)
    # On the scan variant (the same robot and branch): its engine and IK seed table are those the recommendation's
    # shells use next, in this process, so they are built once.
    found = batch_start_joint_angles(scan_problem(problem), np.array([att.planar_quaternion(t) for t in thetas]))
    states = [q is not None or startable(t) for q, t in zip(found, thetas)]
    edges = []
    for k in range(grid):
        a, b = thetas[k], thetas[k] + 2.0 * np.pi / grid
        if states[k] == states[(k + 1) % grid]:
            continue
        state_a = states[k]
        while b - a > 1e-6:
            mid = 0.5 * (a + b)
            a, b = (mid, b) if startable(mid) == state_a else (a, mid)
        edges.append(float(np.degrees(0.5 * (a + b))) % 360.0)
    return edges
