"""Path Independent and Path Dependent Workspaces, PIW and PDW (paper section III, Fig. 4a).

For a planar 2-dof free-floating robot the end-effector position relative to the CM is r_E = R(θ0) p(q), so its
distance from the CM, ρ(q) = |p(q)|, depends on the joint angles only, and every point of the plane at a
reachable distance can be reached with any θ0. A dynamic singularity is a configuration on S(q1, q2) = 0
(eq 12); the radii ρ met on the singularity curves (eq 14 with S* = 0) are the PDW: there a path may meet a
singularity, depending on how it got there. The rest of the reachable annulus is the PIW, where no path meets one.
Both are unions of annuli, given here as intervals [ρ_min, ρ_max] of radius [m].
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import minimize, minimize_scalar

from ffsr_pin.errors import FfsrError
from ffsr_pin.model.planar_singularity import LevelLoop, fit_singularity_function, level_set_loops

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem

CURVE_SAMPLES = 2000
"""Samples along each singularity curve before the extremes of ρ are refined."""


@dataclass
class Workspace:
    """PDW and PIW of a planar robot as intervals `[r_min, r_max]` [m] of end-effector radius from the CM.

    ``reach`` is [min, max] radius over all configurations; ``path_radius`` the [min, max] radius along the
    configured path, and ``path_in_pdw`` whether the path has points in the PDW (it may then meet a DS).
    """

    reach: list[float]
    pdw: list[list[float]]
    piw: list[list[float]]
    singular_curves: int
    path_radius: list[float]
    path_in_pdw: bool

    def to_json(self) -> dict:
        return {
            "reach": self.reach,
            "pdw": self.pdw,
            "piw": self.piw,
            "singular_curves": self.singular_curves,
            "path_radius": self.path_radius,
            "path_in_pdw": self.path_in_pdw,
        }

    def table(self) -> str:
        fmt = lambda intervals: ", ".join(f"[{a:.4f}, {b:.4f}]" for a, b in intervals) or "none"
        return "\n".join(
            [
                f"reach      [{self.reach[0]:.4f}, {self.reach[1]:.4f}] m (end-effector distance from the system CM)",
                f"PDW        {fmt(self.pdw)} m  (S = 0 occurs: a path may meet a dynamic singularity)",
                f"PIW        {fmt(self.piw)} m  (no dynamic singularity can occur)",
                f"path       radius [{self.path_radius[0]:.4f}, {self.path_radius[1]:.4f}] m, "
                + ("has points in the PDW" if self.path_in_pdw else "lies in the PIW"),
                f"({self.singular_curves} singularity curves S = 0 in (q1, q2))",
            ]
        )


def merge_intervals(intervals: list[list[float]], tolerance: float = 1e-9) -> list[list[float]]:
    """Union of intervals [a, b]; two closer than ``tolerance`` [m] become one."""
    merged: list[list[float]] = []
    for a, b in sorted(intervals):
        if merged and a <= merged[-1][1] + tolerance:
            merged[-1][1] = max(merged[-1][1], b)
        else:
            merged.append([a, b])
    return merged


def _radius_range_on(loop: LevelLoop, radius) -> list[float]:
    """[min, max] of ρ along one closed singularity curve (a continuous function on a loop)."""
    s = np.linspace(0.0, loop.span, CURVE_SAMPLES + 1)
    q1, q2 = loop.point(s)
    values = np.array([radius(a, b) for a, b in zip(q1, q2)])
    step = s[1] - s[0]
    out = []
    for sign in (1.0, -1.0):
        i = int(np.argmin(sign * values))
        f = lambda x: sign * radius(*(float(v) for v in loop.point(np.clip(x, 0.0, loop.span))))
        res = minimize_scalar(
            f, bounds=(max(s[i] - step, 0.0), min(s[i] + step, loop.span)), method="bounded", options={"xatol": 1e-12}
        )
        out.append(min(sign * res.fun, sign * values[i]) * sign)
    return [float(out[0]), float(out[1])]


def reach(radius) -> list[float]:
    """[min, max] of ρ(q) over the torus: a grid, then a local refinement from the best grid points."""
    grid = np.linspace(-np.pi, np.pi, 64, endpoint=False)
    values = np.array([[radius(a, b) for b in grid] for a in grid])
    out = []
    for sign in (1.0, -1.0):
        i, j = np.unravel_index(np.argmin(sign * values), values.shape)
        res = minimize(
            lambda x: sign * radius(x[0], x[1]),
            [grid[i], grid[j]],
            method="Nelder-Mead",
            options={"xatol": 1e-12, "fatol": 1e-14, "maxiter": 2000},
        )
        out.append(sign * min(res.fun, sign * values[i, j]))
    return [float(out[0]), float(out[1])]


def planar_workspace(problem: Problem) -> Workspace:
    """PDW and PIW (Fig. 4a) of the problem's planar 2-dof robot, and where its path lies."""
    robot = problem.robot
    if not robot.planar or robot.dof != 2:
        raise FfsrError(
            f"{robot.source}: ffsr workspace handles planar robots with 2 joints (this one is "
            f"{'planar' if robot.planar else 'spatial'} with {robot.dof} joints)"
        )
    mm = problem.follower.mm
    radius = lambda q1, q2: float(np.linalg.norm(mm.end_effector_position(np.array([q1, q2]))[:2]))
    function = fit_singularity_function(problem.robot, problem.follower.measure)
    loops = level_set_loops(function, 0.0)
    total = reach(radius)
    pdw = merge_intervals([_radius_range_on(loop, radius) for loop in loops])
    pdw = [[max(a, total[0]), min(b, total[1])] for a, b in pdw]
    path_radius = path_radius_range(problem.path)
    return Workspace(
        reach=total,
        pdw=pdw,
        piw=complement(total, pdw),
        singular_curves=len(loops),
        path_radius=path_radius,
        path_in_pdw=overlaps(pdw, path_radius),
    )


def complement(total: list[float], pdw: list[list[float]]) -> list[list[float]]:
    """The PIW: the reach `[ρ_min, ρ_max]` [m] minus the (sorted, disjoint) PDW intervals."""
    piw, lower = [], total[0]
    for a, b in pdw:
        if a > lower + 1e-9:
            piw.append([lower, a])
        lower = max(lower, b)
    if lower < total[1] - 1e-9:
        piw.append([lower, total[1]])
    return piw


def path_radius_range(path) -> list[float]:
    """[min, max] distance [m] of any path from the CM: its sampled points, and its point nearest the CM exactly."""
    radii = np.linalg.norm(path.points_to_draw(), axis=1)
    nearest = path.closest(np.zeros(path.dimension))[1]
    return [float(min(radii.min(), nearest)), float(radii.max())]


def overlaps(intervals: list[list[float]], span: list[float]) -> bool:
    """Whether any interval `[a, b]` [m] meets ``span`` [lo, hi]: a path with radii there may meet a DS."""
    return any(a <= span[1] and b >= span[0] for a, b in intervals)
