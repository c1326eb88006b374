"""The planar band under pointing limits: the admissible θ0 intervals intersected with each cone's.

A planar base turns about z only, so at one instant a cone is an interval of θ0 (keep-in: the axis within the
cone; keep-out: the complement). Along the motion the base turns, by an amount that depends on the start, so
the initial θ0 that keep a cone all the way form the set where

    g_c(θ0) = min_σ margin_c(θ0(σ; θ0)) ≥ 0     [deg],

with θ0(σ; θ0) the base angle the follower integrates from the start θ0 (eqs 8–9), followed to B without
stopping at the cone. g_c is continuous where the start exists, so its edges are found as the singularity
band's are (:mod:`ffsr_pin.planners.edges`): a coarse θ0 grid, batched, brackets every change of sign, and
Brent's method refines each bracket. The band with the cones is the intersection of the plain admissible
intervals (sections IV / the edge finder) with each cone's set: :func:`apply_pointing`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import brentq

from ffsr_pin.errors import FfsrError
from ffsr_pin.model import attitude as att
from ffsr_pin.planners.intervals import complement, intersect, union

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem

POINTING_TOLERANCE_DEG = 1e-4
"""Brent's tolerance on θ0 [deg] for a cone's edges."""
POINTING_TOLERANCES = dict(method="DOP853", rtol=1e-9, atol=1e-10)
"""Integration tolerances of g_c's evaluations (the edge finder's)."""
POINTING_SUBSTEPS = 16
"""Points per integrator step at which the margins are sampled for their minimum along the motion."""
NO_START_DEG = -180.0
"""g_c where the run cannot start: a margin no cone can reach (the plain band excludes these θ0 anyway)."""


class PointingGap:
    """g_c(θ0) [deg] for every cone c at once: the smallest margins along the motion from θ0 [deg] at A."""

    def __init__(self, problem: Problem) -> None:
        self.problem = problem.variant(POINTING_TOLERANCES, substeps=POINTING_SUBSTEPS, diagnostics=False)
        self.evaluations = 0

    def __call__(self, theta0_deg: float) -> np.ndarray:
        self.evaluations += 1
        quaternion = att.planar_quaternion(np.radians(theta0_deg))
        try:
            result = self.problem.follower.follow(
                self.problem.start_joint_angles(quaternion), quaternion, stop_at_pointing=False
            )
        except FfsrError:
            return np.full(len(self.problem.follower.pointing), NO_START_DEG)
        return np.array([p.min_margin_deg for p in result.pointing])


def coarse_gaps(problem: Problem, grid_deg: np.ndarray) -> np.ndarray:
    """g_c on a θ0 grid [deg] (G, C), batched: IK at A, then each motion followed to B through the cones."""
    from ffsr_pin.analysis.classify import scan_problem, start_states
    from ffsr_pin.follow.engine import engine_for

    fast = scan_problem(problem)
    quaternions = np.array([att.planar_quaternion(np.radians(t)) for t in grid_deg])
    gaps = np.full((len(grid_deg), len(problem.follower.pointing)), NO_START_DEG)
    engine = engine_for(fast)
    joints, _ = start_states(fast, quaternions)
    ok = [k for k, q in enumerate(joints) if q is not None]
    if not ok:
        return gaps
    if engine is None:  # an orientation the engine does not follow: the per-sample follower
        gap = PointingGap(problem)
        for k in ok:
            gaps[k] = gap(float(grid_deg[k]))
        return gaps
    result = engine.follow(np.array([joints[k] for k in ok]), quaternions[ok], stop_at_pointing=False)
    for i, k in enumerate(ok):
        if result.stop_reason[i] != "singular_start":
            gaps[k] = result.pointing_min_deg[i]
    return gaps


def cone_sets(problem: Problem, samples: int | None = None) -> list[dict]:
    """For each pointing constraint of a planar problem: the initial θ0 [deg] that keep it along the whole
    motion (``allowed_deg``, counter-clockwise intervals), its edges, and its instantaneous θ0 interval."""
    constraints = problem.follower.pointing
    samples = samples or problem.config.plan.edge_samples
    grid = np.arange(samples) * 360.0 / samples
    step = 360.0 / samples
    gaps = coarse_gaps(problem, grid)
    gap = PointingGap(problem)
    out = []
    for c, constraint in enumerate(constraints):
        inside = gaps[:, c] >= 0.0
        edges: list[float] = []
        for k in range(samples):
            if inside[k] == inside[(k + 1) % samples]:
                continue
            a, b = float(grid[k]), float(grid[k]) + step
            fa, fb = gap(a)[c], gap(b)[c]
            if (fa >= 0.0) == (fb >= 0.0):  # the batched grid and the accurate g disagree at an end: keep the grid's
                edges.append((a + step / 2.0) % 360.0)
                continue
            edges.append(
                float(brentq(lambda t: gap(t)[c], a, b, xtol=POINTING_TOLERANCE_DEG, rtol=4 * np.finfo(float).eps))
                % 360.0
            )
        edges.sort()
        if not edges:
            allowed = [[0.0, 360.0]] if inside[0] else []
        else:
            allowed = []
            for e, nxt in zip(edges, edges[1:] + edges[:1]):
                width = (nxt - e) % 360.0 or 360.0
                probe = [ok for t, ok in zip(grid, inside) if 0.0 < (t - e) % 360.0 < width]
                keep = probe[0] if probe else gap((e + width / 2.0) % 360.0)[c] >= 0.0
                if keep:
                    allowed.append([round(e, 9), round(nxt, 9)])
            allowed = union(allowed)
        out.append(
            {
                "name": constraint.name,
                "kind": constraint.kind,
                "limit_deg": constraint.limit_deg,
                "instant_theta0_deg": constraint.theta0_interval_deg(),
                "edges_deg": edges,
                "allowed_deg": allowed,
            }
        )
    return out


def apply_pointing(problem: Problem, result) -> None:
    """Intersect a planar plan's admissible θ0 intervals with each cone's set (in place); the plain intervals and
    each cone's set go to ``extras["pointing"]``. Nothing happens without pointing limits."""
    if not problem.follower.pointing:
        return
    sets = cone_sets(problem)
    plain = result.admissible_deg
    admissible = plain
    for s in sets:
        admissible = intersect(admissible, s["allowed_deg"])
    result.extras["pointing"] = {
        "constraints": [c.to_json() for c in problem.follower.pointing],
        "cones": sets,
        "admissible_without_pointing_deg": plain,
        "inadmissible_without_pointing_deg": result.inadmissible_deg,
    }
    result.admissible_deg = admissible
    result.inadmissible_deg = complement(admissible)


def pointing_lines(extras: dict) -> list[str]:
    """The lines a plan's table adds for its pointing limits (none without them)."""
    info = extras.get("pointing")
    if not info:
        return []
    fmt = lambda intervals: ", ".join(f"[{a:.2f}, {b:.2f}]" for a, b in intervals) or "none"  # noqa: E731
    lines = [
        f"without the pointing limits, admissible theta0 at A [deg]: {fmt(info['admissible_without_pointing_deg'])}"
    ]
    for cone in info["cones"]:
        lines.append(
            f"pointing {cone['name']} ({cone['kind']}, {cone['limit_deg']:g} deg) kept along the motion from theta0 [deg]: {fmt(cone['allowed_deg'])}"
        )
    return lines
