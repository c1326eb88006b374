"""Singularity avoidance for spatial systems (paper section V, Example 2).

The end-effector follows the straight line AB (eqs 29–32). Its position is r_E = R0(ε, n) p(q) (eq 28), with
p(q) [m] the end-effector relative to the fixed CM in the base frame. As it moves, the joint angles trace a
configuration-space curve with tangent c = q̇ (eq 33). The margin surface S(q) = S0 (eq 34) bounds the joint
angles that are too close to a dynamic singularity. At the limit the curve just touches the surface:

    ∇S · q̇ = ∂S/∂q1 q̇1 + ∂S/∂q2 q̇2 + ∂S/∂q3 q̇3 = 0                       (eqs 35–36)

The method, for every (q1, q2) of a grid:

1. q3 from S(q1, q2, q3) = S0. For the ``in_plane`` measure S = f0(q2) + f1(q2) s3 + f2(q2) c3 (eq 34); f0, f1,
   f2 are read off the momentum layer (S at q3 = 0, π/2, π) and the equation is solved in closed form. Any
   other measure is solved numerically (bracketing over q3 and Brent's method).
2. The base attitudes R0 that put R0 p(q) on the line AB (eqs 28–29) and make the curve tangent (eq 36).
   |R0 p| = |p| fixes the point x on AB (a quadratic in the path fraction σ, at most two roots); the
   attitudes that carry p to x are one circle, R0 = Rot(x̂, ψ) R_min; on it eq (36) is one scalar equation
   in ψ, solved by bracketing over the whole circle and Brent's method. This finds every solution.
3. Each tangent state is integrated back to A (its initial attitude) and the whole path A → B is followed
   from there, which tells whether that start is admissible.

Beyond the paper, the plan recommends the most robust start (:mod:`ffsr_pin.planners.robust_start`). Steps 1–3
(:func:`section_v`) run beside it in a forked child, started just before its process pool, which then also follows
the recommended start (:mod:`ffsr_pin.planners.beside`): they use a core while the robust start mostly waits on
the pool, and only the child imports scipy.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.errors import FfsrError
from ffsr_pin.follow.accurate import FollowResult
from ffsr_pin.model import attitude as att
from ffsr_pin.model.measures import get_measure
from ffsr_pin.model.measures.in_plane import coefficients
from ffsr_pin.model.so3 import quaternion_from_rotation_vector, quaternion_product
from ffsr_pin.paths.line import require_line
from ffsr_pin.planners.base import Plan, Recommended
from ffsr_pin.planners.robust_start import (
    Recommendation,
    most_robust_attitude,
    recommend_robust_start,
)
from ffsr_pin.planners.tangent_circle import circle_cosines, circle_model

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem

DEFAULT_Q1 = tuple(np.linspace(-np.pi, np.pi, 6, endpoint=False) + np.pi / 6)
"""Default q1 grid [rad] of the tangency search when the configuration has no ``plan.q1``: 6 azimuths."""
DEFAULT_Q2 = tuple(np.linspace(-np.pi, np.pi, 4, endpoint=False) + np.pi / 4)
"""Default q2 grid [rad] when the configuration has no ``plan.q2``: 4 elevations."""
GRADIENT_STEP = 1e-6
"""Central-difference step [rad] for ∂S/∂q (eq 35)."""
CIRCLE_SAMPLES = 180
"""Brackets per circle of attitudes when solving eq (36) for ψ."""
Q3_SAMPLES = 720
"""Brackets over q3 ∈ (−π, π] when the margin surface is solved numerically."""
BOUNDARY_TOLERANCE = 1e-6
"""A tangent start touches |S| = |S0|; it counts as admissible when min |S| ≥ |S0| (1 − this)."""


# -- step 1: the margin surface (eq 34) ---------------------------------------------------------------------
def in_plane_coefficients(mm, q1: float, q2: float) -> tuple[float, float, float]:
    """f0(q2), f1(q2), f2(q2) of eq (34), from S at q3 = 0, π/2 and π."""
    return coefficients(get_measure("in_plane"), mm, q1, q2)


def margin_q3(follower, q1: float, q2: float, margin: float | None = None, closed_form: bool = True) -> list[float]:
    """Every q3 ∈ (−π, π] [rad] with S(q1, q2, q3) = S0 (eq 34).

    The measure's own closed form is used when it has one (``in_plane``: eq 34); otherwise, or with
    ``closed_form=False``, the equation is solved by bracketing over q3 and Brent's method.
    """
    margin = follower.margin if margin is None else margin
    roots = follower.measure_object.margin_q3(follower.mm, q1, q2, margin) if closed_form else None
    if roots is not None:
        return roots

    def gap(q3: float) -> float:
        return follower.measure(np.array([q1, q2, q3])) - margin

    from scipy.optimize import brentq

    grid = np.linspace(-np.pi, np.pi, Q3_SAMPLES + 1)
    values = [gap(x) for x in grid]
    return [
        float(brentq(gap, a, b, xtol=1e-14))
        for a, b, fa, fb in zip(grid[:-1], grid[1:], values[:-1], values[1:])
        if fa * fb < 0
    ]


def measure_gradient(follower, joint_angles: np.ndarray, step: float = GRADIENT_STEP) -> np.ndarray:
    """n = ∇S = [∂S/∂q1, ∂S/∂q2, ∂S/∂q3] (eq 35), by central differences."""
    joint_angles = np.asarray(joint_angles, dtype=float)
    gradient = np.empty(joint_angles.size)
    for i in range(joint_angles.size):
        dq = np.zeros(joint_angles.size)
        dq[i] = step
        gradient[i] = (follower.measure(joint_angles + dq) - follower.measure(joint_angles - dq)) / (2.0 * step)
    return gradient


def _path_parameter(follower, fraction: float) -> float:
    """The independent variable of ``follower.rates`` at a path fraction: σ itself, or the time [s]."""
    return follower.parameter(fraction)


def tangency_cosine(follower, joint_angles: np.ndarray, quaternion: np.ndarray, fraction: float) -> float:
    """cos(∇S, q̇): zero where the configuration curve is tangent to the surface S = const (eq 36)."""
    gradient = measure_gradient(follower, joint_angles)
    qdot, _ = follower.rates(_path_parameter(follower, fraction), np.asarray(joint_angles, dtype=float), quaternion)
    return float(gradient @ qdot / (np.linalg.norm(gradient) * np.linalg.norm(qdot)))


# -- step 2: attitudes that put the end-effector on AB and make the curve tangent (eqs 28, 29, 36) ----------
def _rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation (as [e1, e2, e3, n]) that turns unit vector a into unit vector b."""
    axis = np.cross(a, b)
    s, c = np.linalg.norm(axis), float(a @ b)
    if s < 1e-12:
        if c > 0:
            return np.array([0.0, 0.0, 0.0, 1.0])
        normal = np.cross(a, np.eye(3)[np.argmin(np.abs(a))])
        return np.concatenate([normal / np.linalg.norm(normal), [0.0]])
    return quaternion_from_rotation_vector(axis / s * np.arctan2(s, c))


def path_fractions_at_radius(path, radius: float) -> list[float]:
    """The fractions σ ∈ [0, 1] of the points of AB at distance ``radius`` [m] from the CM."""
    path = require_line(path, "the tangency method of section V (eqs 28-29)")
    A, d = np.asarray(path.start, dtype=float), path.displacement
    a, b, c = d @ d, 2.0 * A @ d, A @ A - radius**2
    disc = b * b - 4.0 * a * c
    if disc < 0:
        return []
    roots = {(-b + sign * np.sqrt(disc)) / (2.0 * a) for sign in (1.0, -1.0)}
    return sorted(float(s) for s in roots if -1e-12 <= s <= 1.0 + 1e-12)


@dataclass
class TangentState:
    """A state on AB where the configuration curve touches S = S0: q [rad], attitude, path fraction σ."""

    joint_angles: np.ndarray
    quaternion: np.ndarray
    fraction: float
    cosine: float
    path_distance: float


def tangent_attitudes(follower, joint_angles: np.ndarray) -> list[TangentState]:
    """Every attitude with R0 p(q) on AB (eqs 28–29) at which ∇S · q̇ = 0 (eq 36), for the given q."""
    joint_angles = np.asarray(joint_angles, dtype=float)
    p = follower.mm.full_terms(joint_angles).ee
    radius = float(np.linalg.norm(p))
    gradient = measure_gradient(follower, joint_angles)
    d3 = follower.path.dimension
    batch = circle_model(follower)
    states: list[TangentState] = []
    for fraction in path_fractions_at_radius(follower.path, radius):
        x = np.concatenate([follower.path.point(fraction), np.zeros(3 - d3)])
        base = _rotation_between(p / radius, x / np.linalg.norm(x))
        axis = x / np.linalg.norm(x)
        parameter = _path_parameter(follower, fraction)

        def attitude_at(psi: float) -> np.ndarray:
            return quaternion_product(quaternion_from_rotation_vector(axis * psi), base)

        def cosine(psi: float) -> float:
            qdot, _ = follower.rates(parameter, joint_angles, attitude_at(psi))
            return float(gradient @ qdot / (np.linalg.norm(gradient) * np.linalg.norm(qdot)))

        from scipy.optimize import brentq

        grid = np.linspace(-np.pi, np.pi, CIRCLE_SAMPLES + 1)
        values = (
            np.array([cosine(psi) for psi in grid])
            if batch is None
            else circle_cosines(follower, batch, joint_angles, gradient, parameter, axis, base, grid)
        )
        for a, b, fa, fb in zip(grid[:-1], grid[1:], values[:-1], values[1:]):
            if fa * fb < 0 and abs(fa - fb) < 1.0:  # a sign change, not a jump through a singular S
                psi = brentq(cosine, a, b, xtol=1e-15, rtol=1e-15)
                quaternion = att.normalised(attitude_at(psi))
                if quaternion[3] > 0:
                    quaternion = -quaternion  # the paper prints n < 0
                ee = att.rotation_matrix(quaternion) @ p
                if any(att.same_attitude_distance(quaternion, s.quaternion) < 1e-9 for s in states):
                    continue
                states.append(
                    TangentState(
                        joint_angles.copy(),
                        quaternion,
                        fraction,
                        cosine(psi),
                        float(follower.path.distance(ee[:d3])[0]),
                    )
                )
    return states


# -- step 3: integrate back to A and along the whole path ----------------------------------------------------
@dataclass
class TangentSolution:
    """A tangent state of the method and the start it gives at A (``initial_*``, None if A is not reached)."""

    tangent: TangentState
    initial_q: np.ndarray | None
    initial_quaternion: np.ndarray | None
    on_branch: bool
    admissible: bool
    reached: bool
    min_abs_measure: float
    stop_reason: str

    def to_json(self) -> dict:
        vector = lambda v: None if v is None else [float(x) for x in v]  # noqa: E731
        return {
            "tangent_q": vector(self.tangent.joint_angles),
            "tangent_quaternion": vector(self.tangent.quaternion),
            "tangent_fraction": self.tangent.fraction,
            "tangency_cosine": self.tangent.cosine,
            "tangent_path_distance": self.tangent.path_distance,
            "initial_q": vector(self.initial_q),
            "initial_quaternion": vector(self.initial_quaternion),
            "on_branch": self.on_branch,
            "reached": self.reached,
            "admissible": self.admissible,
            "min_abs_measure": self.min_abs_measure,
            "stop_reason": self.stop_reason,
        }


def boundary_admissible(result: FollowResult, margin: float) -> bool:
    """Admissible, allowing a start that touches the margin (a tangent state) to round-off."""
    return bool(
        result.reached
        and not result.sign_changed
        and result.min_abs_measure >= abs(margin) * (1.0 - BOUNDARY_TOLERANCE)
    )


PLAN_TOLERANCES = dict(rtol=1e-9, atol=1e-11)
"""Tolerances of the batched engine for the plan's integrations: initial states to ~1e-9, min |S| to ~1e-8."""


def integrate_solutions(problem: Problem, tangents: list[TangentState]) -> list[TangentSolution]:
    """:func:`integrate_solution` for every tangent state at once, with the batched engine (two batches: back
    to A, then A → B). Falls back to the per-sample follower where the engine does not apply."""
    from ffsr_pin.follow.engine import BatchFollower, supports

    follower = problem.follower
    if not tangents:
        return []
    if not supports(follower):
        return [integrate_solution(problem, t) for t in tangents]
    engine = BatchFollower(follower, tolerances=PLAN_TOLERANCES, substeps=8, interpolate_minimum=False)
    back = engine.follow(
        np.array([t.joint_angles for t in tangents]),
        np.array([t.quaternion for t in tangents]),
        np.array([t.fraction for t in tangents]),
        to="start",
        stop_at_pointing=False,
    )
    out: list[TangentSolution | None] = [None] * len(tangents)
    ok = []
    for k, t in enumerate(tangents):
        if back.stop_reason[k] == "singular_start":
            out[k] = TangentSolution(t, None, None, False, False, False, 0.0, "SingularStartError")
        elif not back.reached[k]:
            out[k] = TangentSolution(
                t, None, None, False, False, False, float(back.min_abs_measure[k]), "back: " + back.stop_reason[k]
            )
        else:
            ok.append(k)
    if ok:
        q_start, quat_start = back.end_joint_angles[ok], back.end_quaternions[ok]
        forward = engine.follow(q_start, quat_start)
        for i, k in enumerate(ok):
            reached, min_abs = bool(forward.reached[i]), float(forward.min_abs_measure[i])
            admissible = (
                reached and not forward.sign_changed[i] and min_abs >= abs(follower.margin) * (1.0 - BOUNDARY_TOLERANCE)
            )
            out[k] = TangentSolution(
                tangent=tangents[k],
                initial_q=q_start[i],
                initial_quaternion=quat_start[i],
                on_branch=all(c.holds(q_start[i]) for c in problem.branch),
                admissible=bool(admissible),
                reached=reached,
                min_abs_measure=min_abs,
                stop_reason=forward.stop_reason[i],
            )
    return out


def integrate_solution(problem: Problem, tangent: TangentState) -> TangentSolution:
    """Back from the tangent state to A (its initial attitude), then the whole path A → B from there."""
    follower = problem.follower
    try:
        back = follower.follow(
            tangent.joint_angles,
            tangent.quaternion,
            start_fraction=tangent.fraction,
            to="start",
            stop_at_pointing=False,
        )  # going back only finds A: the forward motion is judged
    except FfsrError as error:
        return TangentSolution(tangent, None, None, False, False, False, 0.0, error.reason)
    if not back.reached:
        return TangentSolution(
            tangent, None, None, False, False, False, back.min_abs_measure, "back: " + back.stop_reason
        )
    q_start, quat_start = back.end.joint_angles, back.end.quaternion
    on_branch = all(c.holds(q_start) for c in problem.branch)
    forward = follower.follow(q_start, quat_start)
    return TangentSolution(
        tangent=tangent,
        initial_q=q_start,
        initial_quaternion=quat_start,
        on_branch=on_branch,
        admissible=boundary_admissible(forward, follower.margin),
        reached=forward.reached,
        min_abs_measure=forward.min_abs_measure,
        stop_reason=forward.stop_reason,
    )


# -- the planner -------------------------------------------------------------------------------------------
@dataclass
class SpatialPlan(Plan):
    """Section V's tangent starts on the (q1, q2) grid (or, off its assumptions, a ``note`` saying so), and the most
    robust start (``recommendation``)."""

    measure: str
    margin: float
    grid: list[tuple[float, float]]
    solutions: list[TangentSolution]
    recommendation: Recommendation | None
    skipped: list[dict] = field(default_factory=list)
    """The (q1, q2) points of the grid that gave no tangent state, and why."""
    note: str = ""

    @property
    def recommended(self) -> Recommended | None:
        r = self.recommendation
        if r is None:
            return None
        return Recommended(
            quaternion=np.asarray(r.initial_quaternion, dtype=float),
            joint_angles=np.asarray(r.initial_q, dtype=float),
            min_abs_measure=float(r.min_abs_measure),
            robustness_deg=None
            if r.robustness is None or r.robustness.degrees is None
            else float(r.robustness.degrees),
            how="most robust start of ffsr plan",
        )

    def to_json(self) -> dict:
        return {
            "measure": self.measure,
            "margin": self.margin,
            "method": "scan and optimisation" if self.note else "tangency (section V)",
            "note": self.note,
            "grid": [[float(a), float(b)] for a, b in self.grid],
            "skipped": self.skipped,
            "solutions": [s.to_json() for s in self.solutions],
            "recommended": None if self.recommendation is None else self.recommendation.to_json(),
        }

    def table(self) -> str:
        fmt = lambda v, k=4: "-" if v is None else "[" + ", ".join(f"{x:.{k}f}" for x in v) + "]"  # noqa: E731
        lines = (
            [self.note]
            if self.note
            else [
                f"spatial plan (section V): measure {self.measure}, margin S0 = {self.margin:g}, {len(self.grid)} (q1, q2) points",
                f"{'tangent q [rad]':>28}  {'tangent quaternion':>34}  {'sigma':>5}  {'initial quaternion':>34}  {'branch':>6}  {'admissible':>10}  {'min |S|':>8}",
            ]
        )
        for s in self.solutions:
            lines.append(
                f"{fmt(s.tangent.joint_angles):>28}  {fmt(s.tangent.quaternion):>34}  {s.tangent.fraction:5.3f}  "
                f"{fmt(s.initial_quaternion):>34}  {str(s.on_branch):>6}  {str(s.admissible):>10}  {s.min_abs_measure:8.3f}"
            )
        for point in self.skipped:
            lines.append(f"(q1, q2) = ({point['q1']:g}, {point['q2']:g}): no tangent state, {point['why']}")
        if self.recommendation is not None:
            r = self.recommendation
            lines.append(
                f"recommended start (the largest min |S| along the path that the SO(3) scan and its search found): quaternion {fmt(r.initial_quaternion)}, "
                f"q {fmt(r.initial_q)}, min |S| {r.min_abs_measure:.3f}, admissible {r.admissible}"
            )
            for p in r.pointing:
                lines.append(
                    f"pointing {p.name}: smallest margin {p.min_margin_deg:.3f} deg along the recommended motion (at fraction {p.fraction_at_min:.4f})"
                )
            if r.robustness is not None:
                lines.append(
                    f"robustness radius {r.robustness.degrees:.2f} deg, sampled: the attitudes tested within it are admissible "
                    f"({r.robustness.directions} directions per shell, {r.robustness.shells} shells; a start of "
                    "smaller min |S| may have a larger radius, see ffsr scan)"
                )
        return "\n".join(lines)


def plan_grid(problem: Problem) -> list[tuple[float, float]]:
    """The (q1, q2) points [rad] to try: ``plan: {q1: [...], q2: [...]}`` of the configuration, else a coarse grid."""
    plan = problem.config.plan
    q1 = DEFAULT_Q1 if plan.q1 is None else plan.q1
    q2 = DEFAULT_Q2 if plan.q2 is None else plan.q2
    return [(float(a), float(b)) for a in q1 for b in q2]


def tangency_applies(problem: Problem) -> bool:
    """Section V's tangency method needs a square 3×3 S: a 3-dof arm on a position task."""
    return problem.robot.dof == 3 and problem.follower.mm.task_rows == 3


def plan_spatial(problem: Problem, recommend: bool = True, first: Callable[[], None] | None = None) -> SpatialPlan:
    """Section V: tangent states over the (q1, q2) grid, their initial attitudes, and the most robust start.

    Where the tangency method does not apply (an arm that is not 3-dof, or a 6-D task), the plan says so
    and gives the most robust start found by the SO(3) scan and its optimisation. ``first``: as
    :func:`ffsr_pin.planners.plan`'s, called once the robust start's pool has its scan (before anything else
    where there is no pool).
    """
    from ffsr_pin.paths.line import is_straight

    follower = problem.follower
    note = ""
    if not tangency_applies(problem):
        note = (
            f"the tangency method of section V needs a 3-dof arm on a position task (square 3×3 S); this one has "
            f"{problem.robot.dof} joints and a {follower.mm.task_rows}-row task, so the plan comes from an SO(3) scan "
            "and its optimisation"
        )
    elif not is_straight(problem.path):
        note = (
            f"the tangency method of section V assumes a straight line (eqs 28–29); this path is {_with_article(problem.path)}, "
            "so the plan comes from an SO(3) scan and its optimisation"
        )
    if note or not recommend:
        (first or (lambda: None))()
    if note:
        return SpatialPlan(follower.measure_name, follower.margin, [], [], recommend_robust_start(problem), note=note)
    require_line(problem.path, "the tangency method of section V (eqs 28-36)")
    grid = plan_grid(problem)
    if not recommend:
        solutions, skipped = section_v(problem, grid)
        return SpatialPlan(follower.measure_name, follower.margin, grid, solutions, None, skipped)
    from ffsr_pin.planners.beside import section_v_beside_the_robust_start

    (solutions, skipped), recommendation = section_v_beside_the_robust_start(problem, grid, section_v, first)
    return SpatialPlan(follower.measure_name, follower.margin, grid, solutions, recommendation, skipped)


def section_v(problem: Problem, grid: list[tuple[float, float]]) -> tuple[list[TangentSolution], list[dict]]:
    """The tangent states at the (q1, q2) points of ``grid`` (eqs 33–36), integrated to their initial attitudes and
    then along the path; and the points that have none, with the reason."""
    follower = problem.follower
    tangents, skipped = [], []
    for q1, q2 in grid:
        on_margin = margin_q3(follower, q1, q2)
        states = [t for q3 in on_margin for t in tangent_attitudes(follower, np.array([q1, q2, q3]))]
        tangents += states
        if not states:
            why = "no attitude makes the path tangent there" if on_margin else "no q3 puts S on the margin there"
            skipped.append({"q1": q1, "q2": q2, "why": why})
    return integrate_solutions(problem, tangents), skipped


def _with_article(path) -> str:
    kind = getattr(path, "kind", type(path).__name__)
    return f"{'an' if kind[:1] in 'aeiou' else 'a'} {kind}"


__all__ = ["SpatialPlan", "plan_spatial", "plan_grid", "tangency_applies", "most_robust_attitude", "Recommendation"]
