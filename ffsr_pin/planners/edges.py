"""Admissible initial attitudes of a planar system on any path: the edges of the inadmissible θ0 set.

The journal version of the paper (Nanos & Papadopoulos, IEEE TAES 51(3), 2015) calls an initial base angle θ0
admissible when the motion along the whole path keeps |S| ≥ |S0| with no change of sign. Write

    f(θ0) = min_σ s S(q(σ; θ0)) − |S0|,     s = sign S at the start,

where q(σ; θ0) is the configuration curve that eqs (8)–(9) integrate from the start at θ0. f is continuous in
θ0 where the start exists (a run that meets a DS has min s S = 0), and θ0 is admissible exactly when f ≥ 0.
The edges of the inadmissible set are therefore the roots of f:

1. a coarse scan (:func:`ffsr_pin.analysis.scan.scan_theta0`, every run followed to B, not stopped at the margin)
   classifies θ0 on a grid and brackets every change of class between neighbouring samples;
2. each bracket is refined by Brent's method (``scipy.optimize.brentq``) on f to ``EDGE_TOLERANCE_DEG``.

Where f jumps instead of crossing zero (the start leaves the configured branch's reach, the run exceeds the
joint limits, or a DS appears between two samples) f is set to −|S0| on the inadmissible side; Brent's method
then converges to the jump as a bisection on the classification would, and the edge is reported with kind
``jump``. Two edges closer than the coarse grid's step are not resolved (``plan.edge_samples``, default 180: 2°).

The minimum over σ is taken on the follower's dense samples and polished by the vertex of the parabola
through the smallest sample and its neighbours. Nothing here depends on the path's kind: it works on any
:class:`~ffsr_pin.paths.base.Path`; on a straight line :mod:`ffsr_pin.planners.planar` (section IV) cross-checks it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import brentq

from ffsr_pin.errors import FfsrError
from ffsr_pin.model import attitude as att
from ffsr_pin.planners.base import Plan
from ffsr_pin.planners.intervals import merge_intervals
from ffsr_pin.planners.pointing import pointing_lines
from ffsr_pin.planners.recommend import PlanarBand, PlanarRecommendation

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem

EDGE_TOLERANCE_DEG = 1e-4
"""Brent's tolerance on θ0 [deg]: the edges are located to better than 1e-3°."""
EDGE_TOLERANCES = dict(method="DOP853", rtol=1e-9, atol=1e-10)
"""Integration tolerances of f's evaluations: min |S| to about 1e-7 of its scale."""
EDGE_SUBSTEPS = 16
"""Points per integrator step at which S is sampled for its minimum along the path."""


@dataclass
class Edge:
    """One edge of the inadmissible set: θ0 [deg] at A, ``kind`` (``margin``: f crosses 0; ``jump``: f jumps),
    and f at the edge (0 for a margin edge, up to round-off)."""

    theta0_deg: float
    kind: str
    gap: float
    evaluations: int

    def to_json(self) -> dict:
        return {"theta0_deg": self.theta0_deg, "kind": self.kind, "gap": self.gap, "evaluations": self.evaluations}


@dataclass
class EdgePlan(PlanarBand, Plan):
    """The inadmissible and admissible θ0 intervals at A ([from, to] in degrees, counter-clockwise, as
    :class:`~ffsr_pin.planners.planar.PlanarPlan`'s), from the roots of f."""

    measure: str
    margin: float
    samples: int
    edges: list[Edge]
    inadmissible_deg: list[list[float]]
    admissible_deg: list[list[float]]
    seconds: float = 0.0
    unresolved: list[list[float]] = field(default_factory=list)
    extras: dict = field(default_factory=dict)
    """The pointing cones' sets (JSON)."""
    recommendation: PlanarRecommendation | None = None
    recommends: bool = False

    @property
    def edges_deg(self) -> list[float]:
        return sorted(e.theta0_deg for e in self.edges)

    def to_json(self) -> dict:
        return {
            "method": "edges: roots of min S - S0 along the path",
            "measure": self.measure,
            "margin": self.margin,
            "samples": self.samples,
            "tangent_configurations": [],
            "edges": [e.to_json() for e in self.edges],
            "edges_deg": self.edges_deg,
            "inadmissible_deg": self.inadmissible_deg,
            "admissible_deg": self.admissible_deg,
            "unresolved_brackets_deg": self.unresolved,
            "seconds": self.seconds,
            **self.extras,
            **self.recommendation_json(),
        }

    def table(self) -> str:
        fmt = lambda intervals: ", ".join(f"[{a:.3f}, {b:.3f}]" for a, b in intervals) or "none"  # noqa: E731
        lines = [
            f"edges of the inadmissible theta0 set (roots of min S - S0 along the path): measure {self.measure}, "
            f"margin S0 = {self.margin:g}, coarse grid {self.samples} samples",
        ]
        for e in self.edges:
            lines.append(
                f"  edge at theta0 = {e.theta0_deg:9.4f} deg  ({e.kind}, f = {e.gap:.2e}, {e.evaluations} evaluations)"
            )
        lines += [
            f"inadmissible theta0 at A [deg]: {fmt(self.inadmissible_deg)}",
            f"admissible theta0 at A [deg]:   {fmt(self.admissible_deg)}",
        ]
        if self.unresolved:
            lines.append(f"brackets not refined (f has one sign at both ends): {fmt(self.unresolved)}")
        lines += pointing_lines(self.extras)
        lines.append(f"(intervals run counter-clockwise; from > to wraps through 0; {self.seconds:.2f} s)")
        return "\n".join(lines + self.recommendation_lines())


def signed_minimum(result) -> float:
    """min_σ s S along a follow result (s = sign of S at its start); 0 where it met a DS."""
    if result.stop_reason == "singularity":
        return 0.0
    values = np.sign(result.measures[0] or 1.0) * result.measures
    k = int(np.argmin(values))
    best = float(values[k])
    if 0 < k < values.size - 1:  # the vertex of the parabola through the smallest sample and its neighbours
        x, y = result.fractions[k - 1 : k + 2], values[k - 1 : k + 2]
        if x[0] < x[1] < x[2] or x[0] > x[1] > x[2]:
            a, b, c = np.polyfit(x - x[1], y, 2)
            if a > 0:
                vertex = -b / (2 * a)
                if min(x - x[1]) <= vertex <= max(x - x[1]):
                    best = min(best, float(c - b * b / (4 * a)))
    return best


class MarginGap:
    """f(θ0) [measure's units]: min_σ s S − |S0| from θ0 [deg], or −|S0| where the run cannot start or is not
    admissible for another reason (joint limits). Counts its evaluations.

    Each value is kept (``follows`` counts the runs): Brent's method evaluates f again at both ends of the bracket
    that :func:`planar_edges` has just evaluated, and its root is its last evaluation, which the edge's kind reads.
    The same θ0 gives the same value bit for bit, so the kept one is what a run would give; on Example 1 the 17
    evaluations of its two edges take 11 follows."""

    def __init__(self, problem: Problem) -> None:
        self.problem = problem
        self.margin = abs(problem.follower.margin)
        self.evaluations = 0
        self.follows = 0
        self._values: dict[float, float] = {}

    def __call__(self, theta0_deg: float) -> float:
        self.evaluations += 1
        theta0_deg = float(theta0_deg)
        if theta0_deg not in self._values:
            self.follows += 1
            self._values[theta0_deg] = self._follow(theta0_deg)
        return self._values[theta0_deg]

    def _follow(self, theta0_deg: float) -> float:
        quaternion = att.planar_quaternion(np.radians(theta0_deg))
        try:
            result = self.problem.follower.follow(self.problem.start_joint_angles(quaternion), quaternion)
        except FfsrError:  # no start on the configured branch, singular start, stalled: inadmissible
            return -self.margin
        gap = signed_minimum(result) - self.margin
        if result.joint_limit_violation > 0.0 or (not result.reached and gap >= 0.0):
            return min(gap, -self.margin)
        return gap


def edge_problem(problem: Problem):
    """The problem followed with the tolerances of f's evaluations (``EDGE_TOLERANCES``), on the same robot."""
    return problem.variant(EDGE_TOLERANCES, substeps=EDGE_SUBSTEPS, diagnostics=False)


def refine_brackets(gap: MarginGap, grid: np.ndarray, changes: list[int]) -> list[Edge | list[float]]:
    """Step 2 of the module docstring for each change of class between the coarse grid's samples ``changes[i]`` and
    the next: the edge Brent's method finds, or the bracket [from, to] [deg] it cannot refine (f has one sign at
    both ends, one step further too)."""
    samples = grid.size
    step = 360.0 / samples
    found: list[Edge | list[float]] = []
    for k in changes:
        a = float(grid[k])
        b = a + step
        fa, fb = gap(a), gap(b)
        if (fa >= 0.0) == (fb >= 0.0):  # the coarse scan's class and f disagree at an end: look one step further
            for lo, hi in ((a - step, a), (b, b + step)):
                flo, fhi = gap(lo), gap(hi)
                if (flo >= 0.0) != (fhi >= 0.0):
                    a, b, fa, fb = lo, hi, flo, fhi
                    break
            else:
                found.append([a % 360.0, b % 360.0])
                continue
        before = gap.evaluations
        root = float(brentq(gap, a, b, xtol=EDGE_TOLERANCE_DEG, rtol=4 * np.finfo(float).eps))
        at_root = gap(root)
        kind = "margin" if abs(at_root) < 1e-3 * gap.margin else "jump"
        found.append(Edge(root % 360.0, kind, at_root, gap.evaluations - before))
    return found


def planar_edges(
    problem: Problem,
    samples: int | None = None,
    workers: int | None = None,
    progress: bool = False,
    beside: bool = False,
) -> EdgePlan:
    """The edges of the inadmissible θ0 set of a planar robot on the problem's path (see the module docstring).

    ``workers``: the coarse scan's processes (default ``scan.workers``). ``beside``: refine the second half of the
    brackets in a forked child (:class:`~ffsr_pin.processes.CallBeside`) while this process refines the first: each
    root search is a chain of a few accurate follows that only its own bracket's values steer, so the two halves
    are independent and give what one process gives. :func:`ffsr_pin.planners.plan` asks for it, since there the
    tangency method's child, which runs beside the whole edge finder, is done first."""
    from ffsr_pin.analysis.scan import MIN_CHUNK, Classifier, scan_theta0, theta0_grid

    started = time.perf_counter()
    config = problem.config
    if not problem.robot.planar:
        raise FfsrError(f"{problem.robot.source}: the θ0 edge finder applies to planar robots; this one is spatial")
    margin = float(problem.follower.margin)
    if margin == 0.0:
        raise FfsrError("singularity.margin is 0: the edges of the inadmissible set need a margin S0 ≠ 0")
    samples = samples or config.plan.edge_samples
    workers = config.scan.workers if workers is None else workers
    grid = theta0_grid(samples)
    if progress:
        scanned = scan_theta0(problem, samples, workers, progress=True, stop_at_margin=False).samples
    else:  # the scan's classifier without its progress bar, whose monitor thread would keep ``beside`` from forking
        with Classifier(problem, workers, stop_at_margin=False) as classifier:
            # In one process, one batch: the engine follows each sample on its own (the same classes), and a
            # second lockstep run would pay its per-step cost again (a third of this scan's time on Example 1).
            whole = samples if classifier.workers == 1 else MIN_CHUNK
            scanned = classifier(np.array([att.planar_quaternion(np.radians(t)) for t in grid]), smallest_chunk=whole)
    classes = [bool(s.admissible) for s in scanned]
    gap = MarginGap(edge_problem(problem))
    changes = [k for k in range(samples) if classes[k] != classes[(k + 1) % samples]]
    if beside and len(changes) > 1:
        from ffsr_pin.processes import CallBeside

        half = len(changes) // 2
        with CallBeside(refine_brackets, gap, grid, changes[half:]) as second:
            found = refine_brackets(gap, grid, changes[:half])
            found += second.result()
    else:
        found = refine_brackets(gap, grid, changes)
    edges = [e for e in found if isinstance(e, Edge)]
    unresolved = [e for e in found if not isinstance(e, Edge)]
    edges.sort(key=lambda e: e.theta0_deg)
    if not edges:
        interval_classes = [classes[0]]
    else:
        interval_classes = []
        for e, nxt in zip(edges, edges[1:] + edges[:1]):
            width = (nxt.theta0_deg - e.theta0_deg) % 360.0 or 360.0
            inside = [c for t, c in zip(grid, classes) if 0.0 < (t - e.theta0_deg) % 360.0 < width]
            interval_classes.append(inside[0] if inside else gap((e.theta0_deg + width / 2) % 360.0) >= 0.0)
    inadmissible, admissible = merge_intervals([e.theta0_deg for e in edges], interval_classes)
    return EdgePlan(
        measure=problem.follower.measure_name,
        margin=margin,
        samples=samples,
        edges=edges,
        inadmissible_deg=inadmissible,
        admissible_deg=admissible,
        seconds=time.perf_counter() - started,
        unresolved=unresolved,
    )
