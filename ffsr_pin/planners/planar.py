"""Singularity avoidance for a planar 2-dof free-floating robot: the tangency method of paper section IV.

The singularity function S(q1, q2) = k0(q1) + k1(q1) sin q2 + k2(q1) cos q2 of eqs (12)–(13) and its margin
curves S = S* (eq 14) are :mod:`ffsr_pin.model.planar_singularity`'s. On them:

- the slope of a configuration curve (eqs 15–19) comes from the rates of eq (8) (``PathFollower.rates``),
  and that of the margin curve from the gradient of S (eq 21). The tangency λ1 = λ2 of eq (22) is written
  without divisions as ``dS/dσ = ∂S/∂q1 q̇1 + ∂S/∂q2 q̇2 = 0``;
- the path constraint (eqs 23–27) puts the end-effector R(θ0) p(q) on the path's line n·r = n·A. With
  p = ρ (cos α, sin α) in the base frame and n = (cos β, sin β) it reads ρ cos(θ0 + α − β) = n·A, so
  ``θ0 = β − α ± acos(n·A / ρ)``: the two roots of eq (26) (whose middle term has the opposite sign in the
  paper's text), valid for any straight path, vertical ones included.

Every tangent configuration on the path segment is integrated back to A (eq 11 backwards, ``to="start"``),
which gives a candidate edge of the band of inadmissible θ0. Besides tangencies, the band can also change
where the configuration curve meets the margin curve exactly at A or at B, and where A leaves the configured
branch's reach (:mod:`ffsr_pin.planners.reach_edges`); these give candidate edges too. Each interval between
consecutive candidate edges is then classified by following the path from one θ0 inside it, so the band is right
however many tangencies there are (:mod:`ffsr_pin.planners.intervals` merges them).

Speed: the grid along each margin curve that brackets the tangencies is evaluated in one batch (the engine's stacked
eq 8, :meth:`TangencySolver._table`); the brackets are then refined point by point with the follower's rates. For a
caller that leaves the second core idle (the default target of a manoeuvre), the independent integrations (each
candidate back to A, each interval's check) run half in a forked child (:func:`plan_planar`'s ``beside``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, cast

import numpy as np
from scipy.optimize import brentq

from ffsr_pin.errors import FfsrError
from ffsr_pin.follow.accurate import PathFollower
from ffsr_pin.follow.engine.rates import BatchModel
from ffsr_pin.follow.ik.per_sample import wrap_angles
from ffsr_pin.model import attitude as att
from ffsr_pin.model.momentum import MomentumModel
from ffsr_pin.model.planar_singularity import (
    LevelLoop,
    SingularityFunction,
    fit_singularity_function,
    level_set_loops,
)
from ffsr_pin.paths.line import require_line
from ffsr_pin.planners.base import Plan
from ffsr_pin.planners.intervals import merge_intervals, same_angle
from ffsr_pin.planners.pointing import pointing_lines
from ffsr_pin.planners.reach_edges import start_reach_edges
from ffsr_pin.planners.recommend import PlanarBand, PlanarRecommendation
from ffsr_pin.processes import CallBeside

if TYPE_CHECKING:
    from ffsr_pin.paths import Line
    from ffsr_pin.problem import Problem

LOOP_SAMPLES = 600
"""Samples along each closed margin curve where the tangency and end-point conditions are bracketed."""
BACK_INTEGRATION = dict(method="DOP853", rtol=1e-9, atol=1e-10)
"""Tolerances of the integration from a tangency back to A: its θ0 there to about 1e-6 rad."""


# -- eqs (15)–(27): tangency with the path constraint -----------------------------------------------------------
@dataclass
class Candidate:
    """A configuration on a margin curve that may bound the band: a tangency (eq 22) or an end point.

    ``kind``: "tangent" (configuration curve tangent to S = ``level``), "start" or "end" (the margin curve met
    exactly at A or B). ``theta0`` [rad], ``joint_angles`` [rad], ``fraction`` on the path. ``status``:
    "edge" (integrated back to A on the configured branch), "outside path", "singular going back",
    "other branch" (back at A on another inverse-kinematics branch), "not an edge" (the classes on both
    sides agree). ``initial_theta0_deg`` and ``initial_q`` are the state reached at A.
    """

    kind: str
    level: float
    theta0: float
    joint_angles: np.ndarray
    fraction: float
    status: str = "edge"
    initial_theta0_deg: float | None = None
    initial_q: np.ndarray | None = None

    def to_json(self) -> dict:
        return {
            "kind": self.kind,
            "level": self.level,
            "theta0": float(np.mod(self.theta0, 2 * np.pi)),
            "q": [float(x) for x in wrap_angles(self.joint_angles)],
            "fraction": self.fraction,
            "status": self.status,
            "initial_theta0_deg": self.initial_theta0_deg,
            "initial_q": None if self.initial_q is None else [float(x) for x in self.initial_q],
        }


@dataclass
class IntervalCheck:
    """One θ0 [deg] inside an interval between candidate edges, followed from A and classified."""

    theta0_deg: float
    admissible: bool
    min_abs_measure: float
    stop_reason: str


@dataclass
class PlanarPlan(PlanarBand, Plan):
    """The result of section IV: the band of inadmissible initial base angles θ0 at A.

    Intervals are ``[from, to]`` in degrees in [0, 360), running counter-clockwise from ``from`` to ``to``;
    an interval with from > to wraps through 0°. One interval [0, 360] means every θ0.
    """

    measure: str
    margin: float
    s_min: float
    s_max: float
    fit_error: float
    levels: list[float]
    candidates: list[Candidate]
    checks: list[IntervalCheck]
    inadmissible_deg: list[list[float]]
    admissible_deg: list[list[float]]
    seconds: float = 0.0
    extras: dict = field(default_factory=dict)
    """The edge finder's result and the cross-check (on a line), and the pointing cones' sets (JSON)."""
    recommendation: PlanarRecommendation | None = None
    recommends: bool = False

    @property
    def tangent_configurations(self) -> list[list[float]]:
        """`[θ0, q1, q2]` [rad] of every tangency on the path segment (θ0 in [0, 2π), q in (−π, π])."""
        return [
            [float(np.mod(c.theta0, 2 * np.pi))] + [float(x) for x in wrap_angles(c.joint_angles)]
            for c in self.candidates
            if c.kind == "tangent" and c.status != "outside path"
        ]

    @property
    def edges_deg(self) -> list[float]:
        return sorted({x for interval in self.inadmissible_deg for x in interval if interval != [0.0, 360.0]})

    def to_json(self) -> dict:
        return {
            "measure": self.measure,
            "margin": self.margin,
            "s_min": self.s_min,
            "s_max": self.s_max,
            "fit_error": self.fit_error,
            "levels": self.levels,
            "tangent_configurations": self.tangent_configurations,
            "inadmissible_deg": self.inadmissible_deg,
            "admissible_deg": self.admissible_deg,
            "candidates": [c.to_json() for c in self.candidates],
            "checks": [vars(c) for c in self.checks],
            "seconds": self.seconds,
            **self.extras,
            **self.recommendation_json(),
        }

    def table(self) -> str:
        lines = [
            f"section IV plan: measure {self.measure}, margin S0 = {self.margin:g}, "
            f"S_min = {self.s_min:.4g}, S_max = {self.s_max:.4g}",
            "",
            f"{'kind':<8} {'S*':>6} {'theta0':>8} {'q1':>8} {'q2':>8} {'fraction':>8}  {'status':<20} {'theta0 at A [deg]':>17}",
        ]
        for c in self.candidates:
            q = wrap_angles(c.joint_angles)
            at_a = "" if c.initial_theta0_deg is None else f"{c.initial_theta0_deg:.3f}"
            lines.append(
                f"{c.kind:<8} {c.level:>6g} {np.mod(c.theta0, 2 * np.pi):>8.4f} {q[0]:>8.4f} {q[1]:>8.4f} "
                f"{c.fraction:>8.4f}  {c.status:<20} {at_a:>17}"
            )
        fmt = lambda intervals: ", ".join(f"[{a:.2f}, {b:.2f}]" for a, b in intervals) or "none"
        lines += [
            "",
            f"inadmissible theta0 at A [deg]: {fmt(self.inadmissible_deg)}",
            f"admissible theta0 at A [deg]:   {fmt(self.admissible_deg)}",
        ]
        lines += pointing_lines(self.extras)
        lines.append(f"(intervals run counter-clockwise; from > to wraps through 0; {self.seconds:.2f} s)")
        check = self.extras.get("cross_check")
        if check is not None:
            found = ", ".join(f"{x:.4f}" for x in check["edge_finder_edges_deg"]) or "none"
            difference = check["max_difference_deg"]
            lines.append(
                f"edge finder (roots of min S - S0 along the path): edges {found} deg; "
                + (
                    "a different number of edges: the methods DISAGREE"
                    if difference is None
                    else f"largest difference {difference:.2e} deg ({'agree' if check['agree'] else 'DISAGREE'} within {check['tolerance_deg']:g} deg)"
                )
            )
        return "\n".join(lines + self.recommendation_lines())


class TangencySolver:
    """Eqs (15)–(27) along the margin curves of one planar problem."""

    def __init__(self, problem: Problem, function: SingularityFunction) -> None:
        self.problem = problem
        self.follower = problem.follower
        self.mm: MomentumModel = problem.follower.mm
        self.function = function
        path = require_line(problem.path, "the tangency method of section IV (eqs 15-27)")
        direction = path.displacement / path.length
        self.normal = np.array([-direction[1], direction[0]])
        self.offset = float(self.normal @ path.start)  # the line: n·r = offset (eqs 16a / 23)
        self.beta = float(np.arctan2(self.normal[1], self.normal[0]))
        follower = self.follower
        batched = follower.climb is None and not self.mm.orientation_task
        self.batch = BatchModel(self.mm, follower.damping) if batched else None
        """The loops' sample tables in one Pinocchio pass per point (:meth:`_table`); None: point by point."""

    # -- kinematics at a configuration ----------------------------------------------------------------------
    def ee_base(self, q1: float, q2: float) -> np.ndarray:
        """p(q) [m]: the end-effector relative to the CM in the base frame (x, y) — h1, h2 of eq (25)."""
        return self.follower.terms(np.array([q1, q2], dtype=float)).ee[:2]

    def path_angles(self, q1: float, q2: float) -> tuple[float, float, float]:
        """The two θ0 of eqs (24)–(27) that put R(θ0) p(q) on the path's line, and w = n·A / ρ (|w| ≤ 1 needed)."""
        p = self.ee_base(q1, q2)
        rho, alpha = float(np.hypot(*p)), float(np.arctan2(p[1], p[0]))
        w = self.offset / rho
        spread = float(np.arccos(np.clip(w, -1.0, 1.0)))
        return self.beta - alpha + spread, self.beta - alpha - spread, w

    def fraction(self, theta0: float, q1: float, q2: float) -> float:
        p = self.ee_base(q1, q2)
        c, s = np.cos(theta0), np.sin(theta0)
        line = cast("Line", self.problem.path)  # section IV: the path is a line (checked when the plan is built)
        return line.fraction_of(np.array([c * p[0] - s * p[1], s * p[0] + c * p[1]]))

    def tangency(self, theta0: float, q1: float, q2: float) -> float:
        """dS/dσ = ∇S · q̇ (eq 22 without divisions: λ1 = λ2 ⇔ ∂S/∂q1 q̇1 + ∂S/∂q2 q̇2 = 0)."""
        q = np.array([q1, q2], dtype=float)
        quat = att.planar_quaternion(theta0)
        sigma = float(np.clip(self.fraction(theta0, q1, q2), 0.0, 1.0))
        t = self.follower.parameter(sigma)  # rates per unit σ, or per second at the path point's time when timed
        _r, r_qdot, _ = self.follower.scaled_rates(t, q, quat)  # r q̇: same zeros, smooth
        dS1, dS2 = self.function.gradient(q1, q2)
        return float(dS1 * r_qdot[0] + dS2 * r_qdot[1]) * np.sign(_r)

    def configuration_slope(self, theta0: float, q1: float, q2: float) -> float:
        """λ1 of eqs (15)/(19): dq2/dq1 of the configuration curve, from the rates of eq (8)."""
        qdot, _ = self.follower.rates(0.0, np.array([q1, q2], dtype=float), att.planar_quaternion(theta0))
        return float(qdot[1] / qdot[0])

    def _sample(self, q1: float, q2: float) -> tuple[float, float, float, float, float, float]:
        """(θ+, θ−, w, f+, f−, ρ) at one point of a margin curve (f± = dS/dσ at θ±, NaN off the line)."""
        theta_plus, theta_minus, w = self.path_angles(q1, q2)
        rho = float(np.hypot(*self.ee_base(q1, q2)))
        if abs(w) > 1.0:
            return theta_plus, theta_minus, w, np.nan, np.nan, rho
        return theta_plus, theta_minus, w, self.tangency(theta_plus, q1, q2), self.tangency(theta_minus, q1, q2), rho

    def _table(self, q1s: np.ndarray, q2s: np.ndarray) -> np.ndarray:
        """:meth:`_sample` at every point (K, 6), stacked over the points as the batched engine stacks eq (8)
        (:class:`~ffsr_pin.follow.engine.rates.BatchModel`, which the engine's tests check against the follower's
        rates): one Pinocchio pass per point and the algebra over all of them, in place of a dozen small numpy calls
        per point. Only the signs of f± and of |w| − 1 and ρ − |A| are read from the table (they bracket the
        roots, which :meth:`tangency` and :meth:`ee_base` refine point by point), and round-off does not change a
        sign that is not 0 to the last digit. Point by point where the engine's rates are not the follower's (a
        null-space climb, an orientation task)."""
        if self.batch is None:
            return np.array([self._sample(a, b) for a, b in zip(q1s, q2s)])
        follower = self.follower
        terms = self.batch.terms(np.column_stack([q1s, q2s]), positions=True)
        p = terms.ee[:, :2]
        rho, alpha = np.hypot(p[:, 0], p[:, 1]), np.arctan2(p[:, 1], p[:, 0])
        w = self.offset / rho
        spread = np.arccos(np.clip(w, -1.0, 1.0))
        dS1, dS2 = self.function.gradient(q1s, q2s)
        line = cast("Line", self.problem.path)
        table = np.empty((q1s.size, 6))
        table[:, 2], table[:, 5] = w, rho
        for column, theta0 in ((0, self.beta - alpha + spread), (1, self.beta - alpha - spread)):
            c, s = np.cos(theta0), np.sin(theta0)
            position = np.column_stack([c * p[:, 0] - s * p[:, 1], s * p[:, 0] + c * p[:, 1]])
            d = line.displacement
            sigma = np.clip((position - line.start) @ d / (d @ d), 0.0, 1.0)
            velocity = np.array([follower.ee_motion(follower.parameter(x))[0] for x in sigma])
            quaternions = np.column_stack([np.zeros((theta0.size, 2)), np.sin(theta0 / 2), np.cos(theta0 / 2)])
            r, r_qdot, _ = self.batch.scaled_rates(terms, quaternions, follower.h_cm, velocity)
            table[:, 0 + column] = theta0
            table[:, 3 + column] = (dS1 * r_qdot[:, 0] + dS2 * r_qdot[:, 1]) * np.sign(r)
        table[np.abs(w) > 1.0, 3:5] = np.nan
        return table

    # -- solving along one loop -----------------------------------------------------------------------------
    def solve_loop(self, loop: LevelLoop, samples: int = LOOP_SAMPLES) -> list[Candidate]:
        """Every tangency and end-point meeting on one margin loop, by bracketing on a fine grid.

        On the grid s_i along the loop, the two roots θ± of eq (27) give two functions f±(s) = dS/dσ; a sign
        change between neighbours brackets a tangency, refined by Brent's method. Where |n·A| = ρ the roots θ±
        meet (a fold), and f+ continues into f−: u ∈ [−1, 1] ↦ s = s_fold + (s_inner − s_fold) u², root θ_sign(u),
        brackets a tangency across the fold. Meetings with the margin curve at A or B are where ρ(q) = |A|, |B|.
        """
        s = np.linspace(0.0, loop.span, samples + 1)
        q1s, q2s = loop.point(s)
        table = self._table(np.asarray(q1s, dtype=float), np.asarray(q2s, dtype=float))  # θ+, θ−, w, f+, f−, ρ
        valid = np.abs(table[:, 2]) <= 1.0
        f = {1: table[:, 3], -1: table[:, 4]}
        rho = table[:, 5]
        found: list[Candidate] = []

        def at(x: float, sign: int) -> tuple[float, float, float]:
            q1, q2 = (float(v) for v in loop.point(x))
            return self.path_angles(q1, q2)[0 if sign > 0 else 1], q1, q2

        def tangency_at(x: float, sign: int) -> float:
            return self.tangency(*at(x, sign))

        def add(kind: str, x: float, sign: int) -> None:
            theta0, q1, q2 = at(x, sign)
            found.append(Candidate(kind, loop.level, theta0, np.array([q1, q2]), self.fraction(theta0, q1, q2)))

        for i in range(s.size - 1):
            if valid[i] and valid[i + 1]:
                for sign in (1, -1):
                    fa, fb = f[sign][i], f[sign][i + 1]
                    if fa * fb < 0.0 or fa == 0.0:
                        add("tangent", brentq(tangency_at, s[i], s[i + 1], args=(sign,), xtol=1e-13), sign)
            elif valid[i] != valid[i + 1]:  # a fold of eq (27) between s_i and s_i+1
                inner = i if valid[i] else i + 1
                if f[1][inner] * f[-1][inner] < 0.0:
                    w_edge = lambda x: abs(self.path_angles(*(float(v) for v in loop.point(x)))[2]) - 1.0
                    s_fold = brentq(w_edge, s[i], s[i + 1], xtol=1e-15)
                    to_s = lambda u: (s_fold + (s[inner] - s_fold) * u * u, 1 if u >= 0 else -1)
                    u = brentq(lambda u: tangency_at(*to_s(u)), -1.0, 1.0, xtol=1e-13)
                    add("tangent", *to_s(u))
        for kind, point in (("start", self.problem.path.start), ("end", self.problem.path.end)):
            radius = float(np.linalg.norm(point))
            gap = lambda x: float(np.hypot(*self.ee_base(*(float(v) for v in loop.point(x))))) - radius
            for i in np.flatnonzero((rho[:-1] - radius) * (rho[1:] - radius) < 0.0):
                q1, q2 = (float(v) for v in loop.point(brentq(gap, s[i], s[i + 1], xtol=1e-14)))
                p = self.ee_base(q1, q2)
                theta0 = float(np.arctan2(point[1], point[0]) - np.arctan2(p[1], p[0]))
                found.append(Candidate(kind, loop.level, theta0, np.array([q1, q2]), 0.0 if kind == "start" else 1.0))
        return found


# -- the whole method -----------------------------------------------------------------------------------------
def singularity_function(problem: Problem) -> SingularityFunction:
    """Eq (13)'s k_i for the problem's robot, fitted from its measure (det A)."""
    return fit_singularity_function(problem.robot, problem.follower.measure)


def _back_to_a(problem: Problem, backwards: PathFollower, c: Candidate) -> tuple[str, float | None, np.ndarray | None]:
    """(status, θ0 [deg] at A, q at A) of candidate ``c``: integrated back to A (eq 11 backwards) unless it is a
    start candidate or lies outside the path; "other branch" when A is reached on another IK branch."""
    if c.kind == "tangent" and not -1e-9 <= c.fraction <= 1.0 + 1e-9:
        return "outside path", None, None
    quat = att.planar_quaternion(c.theta0)
    if c.kind == "start":
        q_a, quat_a = c.joint_angles, quat
    else:
        try:
            back = backwards.follow(c.joint_angles, quat, start_fraction=float(np.clip(c.fraction, 0, 1)), to="start")
        except FfsrError:
            return "singular going back", None, None
        if not back.reached:
            return "singular going back", None, None
        q_a, quat_a = back.end.joint_angles, back.end.quaternion
    try:
        configured = problem.start_joint_angles(quat_a)
    except FfsrError:
        configured = None
    status = "other branch" if configured is None or np.max(np.abs(wrap_angles(configured - q_a))) > 1e-5 else c.status
    return status, float(np.degrees(att.planar_angle(quat_a))), wrap_angles(q_a)


def _halves(function, items: list, beside: bool) -> list:
    """``[function(x) for x in items]``, the later half in a forked child when ``beside`` (the same values)."""
    half = (len(items) + 1) // 2
    with CallBeside(lambda: [function(x) for x in items[half:]], parallel=beside and len(items) > 1) as later:
        return [function(x) for x in items[:half]] + later.result()


def plan_planar(problem: Problem, loop_samples: int = LOOP_SAMPLES, beside: bool = False) -> PlanarPlan:
    """Section IV: the band of initial base angles θ0 at A whose path comes closer than |S0| to S = 0.

    ``beside``: the independent integrations (each candidate back to A, each interval's check) half in a forked
    child, for a caller that leaves the second core idle (the default target of a manoeuvre)."""
    from ffsr_pin.analysis.classify import classify

    started = time.perf_counter()
    require_line(problem.path, "the tangency method of section IV (eqs 15-27)")
    follower = problem.follower
    function = singularity_function(problem)
    margin = float(follower.margin)
    if margin == 0.0:
        raise FfsrError("singularity.margin is 0: section IV needs a margin S0 ≠ 0 (the paper uses S0 = 5)")
    s_min, s_max = function.extremes()
    # Admissible means |S| ≥ |S0| with no change of sign, so both margin curves S = ±|S0| can bound the band.
    levels = [abs(margin), -abs(margin)]
    levels = [lvl for lvl in levels if s_min < lvl < s_max]
    solver = TangencySolver(problem, function)
    backwards = PathFollower(
        problem.robot,
        problem.path,
        follower.measure_name,
        margin,
        follower.h_cm,
        tolerances=BACK_INTEGRATION,
        substeps=1,
        diagnostics=False,
    )  # only where each run ends is read (its event's state): no measure between steps, no drift or path error
    candidates: list[Candidate] = []
    for level in levels:
        for loop in level_set_loops(function, level):
            candidates += solver.solve_loop(loop, loop_samples)

    # Integrate each candidate back to A (eq 11 backwards): its θ0 there is a candidate edge. ``beside``: the later
    # half in a forked child (each integration is independent of the others).
    for c, (status, theta0_deg, q_a) in zip(
        candidates, _halves(lambda c: _back_to_a(problem, backwards, c), candidates, beside)
    ):
        c.status = status
        if theta0_deg is not None:
            c.initial_theta0_deg, c.initial_q = theta0_deg, q_a

    # Classify one θ0 inside each interval between consecutive candidate edges. Where the start A itself
    # leaves the configured branch's reach (the base-frame workspace turns with θ0), the band has edges too.
    edges: list[float] = []
    for c in candidates:
        if c.status == "edge" and not any(same_angle(c.initial_theta0_deg, e) for e in edges):
            edges.append(c.initial_theta0_deg % 360.0)
    for theta in start_reach_edges(problem):
        if not any(same_angle(theta, e) for e in edges):
            edges.append(theta % 360.0)
    edges.sort()
    checks: list[IntervalCheck] = []
    if not edges:
        probes = [0.0]
    else:
        probes = [(a + ((b - a) % 360.0) / 2.0) % 360.0 for a, b in zip(edges, edges[1:] + edges[:1])]
        if len(edges) == 1:
            probes = [(edges[0] + 180.0) % 360.0]
    samples = _halves(lambda theta: classify(problem, att.planar_quaternion(np.radians(theta))), probes, beside)
    for theta, sample in zip(probes, samples):
        checks.append(
            IntervalCheck(float(theta), bool(sample.admissible), float(sample.min_abs_measure), sample.stop_reason)
        )
    inadmissible, admissible = merge_intervals(edges, [c.admissible for c in checks])
    kept = {round(x, 9) for interval in inadmissible + admissible for x in interval}
    for c in candidates:
        if c.status == "edge" and round(c.initial_theta0_deg % 360.0, 9) not in kept:
            c.status = "not an edge"
    return PlanarPlan(
        measure=follower.measure_name,
        margin=margin,
        s_min=s_min,
        s_max=s_max,
        fit_error=function.fit_error,
        levels=levels,
        candidates=candidates,
        checks=checks,
        inadmissible_deg=inadmissible,
        admissible_deg=admissible,
        seconds=time.perf_counter() - started,
    )
