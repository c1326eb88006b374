"""PIW and PDW of a spatial robot: shells of radius about the system CM (paper section III, Fig. 4a, in 3-D).

With h_CM = 0 and the CM fixed at the inertial origin the end-effector lies at r_E = R0 p(q), p(q) its position
relative to the CM in the base frame (:meth:`MomentumModel.end_effector_position`). Its distance from the CM,
ρ = |p(q)| [m], does not depend on the base attitude R0, which may be any: the reach, the PDW and the PIW are
shells ρ_min ≤ |r_E| ≤ ρ_max, given as intervals `[ρ_min, ρ_max]` [m].

- The PDW is the set of radii |p(q)| over the DS locus {q : S(q) = 0} of the configured measure (the follower's
  :meth:`PathFollower.measure`): there a path may meet a DS, depending on the attitude it started from.
- The PIW is the reach minus the PDW: along a path that stays there no configuration is on the locus, so S
  keeps its sign from A to B at every start attitude and the path cannot meet a DS.
- A redundant arm (more joints than task rows, manipulability ≥ 0) has no sign change of S at a DS; its locus is
  the measure's margin {q : measure(q) = |S0|}, and the PDW the radii at which the margin can be met. Off the locus
  the measure minus |S0| keeps one sign over a shell, so a shell is named by what holds in it, found on
  configurations moved to its radii (:func:`shell_sides`): the PIW where every configuration is outside the margin
  (a path there cannot meet it), ``inside_margin`` where every one is inside it (no start there is admissible: the
  UR5's innermost and outermost shells), and the PDW where both occur (the locus crosses it between grid lines).

The locus is sampled by a root finder, not by thresholding: the joints but one (the *line joint*) take the
points of a grid (a full grid for up to two of them, a Halton sequence for more), and along the line joint each
sign change of S − level between LINE_SAMPLES samples is refined by Brent's method (or, for a measure with a
closed form in the last joint, eq (34)'s :meth:`Measure.margin_q3`). Locus radii closer than the merge gap
belong to one shell; each shell's ends are then refined by a local optimisation of |p(q)| on the locus (SLSQP).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import brentq, minimize

from ffsr_pin.analysis.workspace import complement, merge_intervals, overlaps, path_radius_range
from ffsr_pin.errors import FfsrError
from ffsr_pin.model.reach import arm_reach, halton_joint_angles, joint_box

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem

GRID_LINES = 4096
"""Lines per locus: a full grid of GRID_LINES^(1/n) points per gridded joint for n ≤ 2 of them, Halton points
for more. A joint that neither the measure nor the radius depends on (joint 1 of Example 2, about which the
system is symmetric) is held at 0 and not gridded."""
INVARIANCE_TOLERANCE = 1e-9
"""Relative change of the measure and the radius below which a joint counts as one they do not depend on."""
LINE_SAMPLES = 48
"""Samples of the line joint per line; each sign change between two of them is refined by brentq."""
MERGE_FRACTION = 0.02
"""Locus radii closer than this fraction of ρ_max belong to one shell (the merge gap)."""
PATH_SAMPLES = 401
"""Points of the path's radius profile |r_E(σ)|, σ ∈ [0, 1]."""
SIDE_SAMPLES = 1024
"""Halton configurations whose radii seed the configurations that tell a redundant arm's shell apart."""
SIDE_PROBES = 8
"""Configurations moved to each shell's radii (from the samples of nearest radius) to tell which side it is on."""


@dataclass
class SpatialWorkspace:
    """Reach, PDW and PIW of a spatial robot as intervals `[r_min, r_max]` [m] of end-effector radius from the CM.

    ``level``: the value of the measure on the locus (0 for a DS, |S0| for a redundant arm's margin).
    ``locus_points``: the locus configurations found. ``resolution``: the grid, and ``radius_m`` [m], the largest
    gap between consecutive locus radii inside a reported PDW shell (``merge_gap_m``: the largest gap merged).
    ``path_sigma`` / ``path_radii`` [m]: the path's radius profile (for the figure; not in the JSON).
    """

    reach: list[float]
    pdw: list[list[float]]
    piw: list[list[float]]
    path_radius: list[float]
    path_in_pdw: bool
    measure: str
    level: float
    locus_points: int
    resolution: dict
    method: str
    note: str
    statement: str
    inside_margin: list[list[float]] | None = None
    """A redundant arm's shells where every configuration is inside the margin (None for a square arm)."""
    path_sigma: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    path_radii: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))

    def to_json(self) -> dict:
        return {
            "reach": self.reach,
            "pdw": self.pdw,
            "piw": self.piw,
            **({} if self.inside_margin is None else {"inside_margin": self.inside_margin}),
            "path_radius": self.path_radius,
            "path_in_pdw": self.path_in_pdw,
            "measure": self.measure,
            "level": self.level,
            "locus_points": self.locus_points,
            "resolution": self.resolution,
            "method": self.method,
            "note": self.note,
            "statement": self.statement,
        }

    @property
    def seed_shells(self) -> list[list[float]]:
        """Where a path search seeds its waypoints (:func:`ffsr_pin.planners.search.piw_waypoints`): the PIW, where
        no start meets the margin; without one, every radius but the shells inside the margin, where no start can
        be admissible; [] when neither applies."""
        if self.piw or not self.inside_margin:
            return self.piw
        return complement(self.reach, self.inside_margin)

    def table(self) -> str:
        fmt = lambda intervals: ", ".join(f"[{a:.4f}, {b:.4f}]" for a, b in intervals) or "none"
        locus = f"{self.measure} = {self.level:g}"
        return "\n".join(
            [
                f"reach      [{self.reach[0]:.4f}, {self.reach[1]:.4f}] m (shell about the system CM, any base attitude)",
                f"PDW        {fmt(self.pdw)} m  ({locus} occurs at these radii)",
                f"PIW        {fmt(self.piw)} m  "
                + (
                    f"(no configuration with {locus})"
                    if self.inside_margin is None
                    else f"(every configuration has {self.measure} > {self.level:g}: the margin cannot be met)"
                ),
                *(
                    []
                    if self.inside_margin is None
                    else [
                        f"inside     {fmt(self.inside_margin)} m  (every configuration has {self.measure} < {self.level:g}: no start is admissible there)"
                    ]
                ),
                f"path       radius [{self.path_radius[0]:.4f}, {self.path_radius[1]:.4f}] m, "
                + (
                    "has points inside the margin"
                    if self.inside_margin and overlaps(self.inside_margin, self.path_radius)
                    else ("has points in the PDW" if self.path_in_pdw else "lies in the PIW")
                ),
                self.statement,
                f"({self.locus_points} locus points; radius resolution {self.resolution['radius_m']:.2g} m; {self.method})",
                self.note,
            ]
        )


def locus_level(problem: Problem) -> float:
    """The measure's value on the locus: 0 (a DS) for a square S, |S0| for a redundant arm (see module doc)."""
    follower = problem.follower
    if follower.mm.dof > follower.mm.task_rows:
        if follower.margin == 0.0:
            raise FfsrError(
                f"{problem.config.source}: ffsr workspace on a redundant arm gives the radii where the "
                f"{follower.measure_name} measure meets the margin; set singularity.margin > 0"
            )
        return abs(follower.margin)
    return 0.0


def check_spatial_position_task(problem: Problem) -> None:
    """Refuse what the shells do not describe: a planar robot, a pose task, or h_CM ≠ 0."""
    source, follower = problem.config.source, problem.follower
    if problem.robot.planar:
        raise FfsrError(f"{source}: the spatial workspace needs a spatial robot; this one is planar")
    if follower.mm.orientation_task:
        raise FfsrError(
            f"{source}: ffsr workspace handles position tasks; path.orientation is {follower.orientation!r}, "
            "use path.orientation: free"
        )
    if np.any(follower.h_cm != 0.0):
        raise FfsrError(
            f"{source}: ffsr workspace needs momentum: [0, 0, 0] (with h_CM ≠ 0 the start attitude changes the "
            f"motion); got {np.round(follower.h_cm, 6).tolist()}"
        )


def _line_joint(problem: Problem, level: float) -> tuple[int, bool]:
    """(index of the line joint, whether the measure's closed form in it is used)."""
    follower, dof = problem.follower, problem.robot.dof
    measure = follower.measure_object
    if measure.margin_q3(follower.mm, 0.0, 0.0, level) is not None:
        return dof - 1, True
    lower, upper = joint_box(problem.robot)
    samples = lower + (upper - lower) * (0.5 + halton_joint_angles(dof, 16) / (2.0 * np.pi))
    step = 1e-4
    sensitivity = np.zeros(dof)
    for q in samples:
        base = follower.measure(q)
        for j in range(dof):
            shifted = q.copy()
            shifted[j] += step
            sensitivity[j] += abs(follower.measure(shifted) - base) / step
    return int(np.argmax(sensitivity)), False


def _grid(lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, list[int], list[float] | None]:
    """Points of the gridded joints (rows), the grid size per joint and its step [rad] (empty, None: Halton)."""
    full_turn = (upper - lower) >= 2.0 * np.pi - 1e-9
    if lower.size <= 2:
        side = int(round(GRID_LINES ** (1.0 / max(lower.size, 1))))
        axes = [np.linspace(a, b, side, endpoint=not turn) for a, b, turn in zip(lower, upper, full_turn)]
        mesh = np.meshgrid(*axes, indexing="ij")
        steps = [float(axis[1] - axis[0]) for axis in axes]
        return np.column_stack([m.ravel() for m in mesh]).reshape(-1, lower.size), [side] * lower.size, steps
    unit = 0.5 + halton_joint_angles(lower.size, GRID_LINES) / (2.0 * np.pi)
    return lower + (upper - lower) * unit, [], None


def _idle_joints(problem: Problem, joints: list[int]) -> list[int]:
    """Those of ``joints`` that neither the measure nor |p(q)| depends on (checked at 16 Halton samples)."""
    follower, mm, dof = problem.follower, problem.follower.mm, problem.robot.dof
    lower, upper = joint_box(problem.robot)
    samples = lower + (upper - lower) * (0.5 + halton_joint_angles(dof, 16) / (2.0 * np.pi))
    values = lambda q: np.array([follower.measure(q), np.linalg.norm(mm.end_effector_position(q))])
    idle = []
    for j in joints:
        change = 0.0
        for q in samples:
            here = values(q)
            moved = q.copy()
            moved[j] += 1.0  # [rad]
            change = max(change, float(np.max(np.abs(values(moved) - here) / (np.abs(here) + 1e-12))))
        if change < INVARIANCE_TOLERANCE:
            idle.append(j)
    return idle


def _roots_on_line(g, a: float, b: float, periodic: bool) -> list[float]:
    """Every root of g on [a, b] [rad] found by sign changes between LINE_SAMPLES samples, refined by brentq."""
    t = np.linspace(a, b, LINE_SAMPLES + 1)
    values = np.array([g(x) for x in (t[:-1] if periodic else t)])
    if periodic:
        values = np.append(values, values[0])
    roots = [float(x) for x, v in zip(t, values) if v == 0.0]
    for k in np.flatnonzero(values[:-1] * values[1:] < 0.0):
        roots.append(brentq(g, t[k], t[k + 1], xtol=1e-12, rtol=1e-12))
    return roots


def sample_locus(problem: Problem, level: float) -> tuple[np.ndarray, dict, str]:
    """Configurations [rad] (K×N) on {q : measure(q) = level}, the grid that found them, and how."""
    follower, dof = problem.follower, problem.robot.dof
    lower, upper = joint_box(problem.robot)
    line, closed_form = _line_joint(problem, level)
    others = [j for j in range(dof) if j != line]
    idle = _idle_joints(problem, others)
    others = [j for j in others if j not in idle]
    points, sizes, steps = _grid(lower[others], upper[others])
    periodic = upper[line] - lower[line] >= 2.0 * np.pi - 1e-9
    measure = follower.measure_object
    found = []
    if closed_form:  # the closed form at every grid point at once (one stacked evaluation of the measure)
        from ffsr_pin.follow.engine.rates import BatchModel

        grid_q = np.zeros((len(points), dof))
        grid_q[:, others] = points
        closed = measure.batched_margin_q3(
            follower.mm, grid_q[:, 0], grid_q[:, 1], level, BatchModel(follower.mm).terms
        )
    for n_point, point in enumerate(points):
        q = np.zeros(dof)  # an idle joint stays at 0
        q[others] = point

        def g(x: float) -> float:
            q[line] = x
            return follower.measure(q) - level

        if closed_form:
            roots = [x for x in closed[n_point] if lower[line] <= x <= upper[line]]
        else:
            roots = _roots_on_line(g, lower[line], upper[line], periodic)
        for x in roots:
            q[line] = x
            found.append(q.copy())
    grid = {
        "line_joint": line + 1,
        "grid_joints": [j + 1 for j in others],
        "idle_joints": [j + 1 for j in idle],
        "grid": sizes or f"{len(points)} Halton points",
        "grid_step_rad": steps,
        "line_samples": None if closed_form else LINE_SAMPLES,
    }
    how = (
        f"roots of {follower.measure_name} − {level:g} along joint {line + 1} "
        + (
            "in closed form (eq 34)"
            if closed_form
            else f"by sign changes between {LINE_SAMPLES} samples, refined by brentq"
        )
        + f", on {'a ' + ' × '.join(map(str, sizes)) + ' grid' if sizes else f'{len(points)} Halton points'} of joints "
        + ", ".join(str(j + 1) for j in others)
        + (
            f" (joint {', '.join(str(j + 1) for j in idle)} held at 0: the measure and |p| do not depend on it)"
            if idle
            else ""
        )
        + "; shell ends refined by SLSQP on the locus"
    )
    return np.array(found).reshape(-1, dof), grid, how


def _measure_scale(problem: Problem, level: float) -> float:
    """A typical |measure − level| over the joint box (64 Halton samples): the SLSQP constraint's unit."""
    lower, upper = joint_box(problem.robot)
    samples = lower + (upper - lower) * (0.5 + halton_joint_angles(problem.robot.dof, 64) / (2.0 * np.pi))
    return max(float(np.median([abs(problem.follower.measure(q) - level) for q in samples])), 1e-12)


def _refine_end(problem: Problem, q0: np.ndarray, level: float, sign: float, scale: float) -> float | None:
    """Local extreme of sign·|p(q)| [m] on the locus from q0 (SLSQP), or None when it leaves the locus."""
    follower, mm = problem.follower, problem.follower.mm
    lower, upper = joint_box(problem.robot)
    radius = lambda q: float(np.linalg.norm(mm.end_effector_position(np.asarray(q))))
    constraint = {"type": "eq", "fun": lambda q: (follower.measure(np.asarray(q)) - level) / scale}
    result = minimize(
        lambda q: -sign * radius(q),
        q0,
        method="SLSQP",
        bounds=list(zip(lower, upper)),
        constraints=[constraint],
        options={"ftol": 1e-12, "maxiter": 200},
    )
    if not np.all(np.isfinite(result.x)) or abs(follower.measure(result.x) - level) > 1e-7 * scale:
        return None
    return radius(result.x)


def shell_sides(problem: Problem, shells: list[list[float]], level: float) -> list[str]:
    """For each shell [r_min, r_max] [m] free of locus radii: ``outside`` (every configuration tried there has
    measure > ``level``), ``inside`` (every one has less) or ``both`` (the locus crosses it between grid lines).

    The configurations: the :data:`SIDE_PROBES` of :data:`SIDE_SAMPLES` Halton samples of nearest radius, each moved
    to a radius inside the shell (its middle, and a quarter from each end) by :func:`_to_radius`."""
    mm, measure = problem.follower.mm, problem.follower.measure
    lower, upper = joint_box(problem.robot)
    samples = lower + (upper - lower) * (0.5 + halton_joint_angles(problem.robot.dof, SIDE_SAMPLES) / (2.0 * np.pi))
    radius = lambda q: float(np.linalg.norm(mm.end_effector_position(q)))
    radii = np.array([radius(q) for q in samples])
    sides = []
    for a, b in shells:
        signs = set()
        for target in (a + 0.25 * (b - a), 0.5 * (a + b), b - 0.25 * (b - a)):
            for k in np.argsort(np.abs(radii - target))[:SIDE_PROBES]:
                q = _to_radius(radius, samples[k], target, lower, upper)
                if a < radius(q) < b:
                    signs.add(bool(measure(q) > level))
        sides.append("both" if len(signs) != 1 else ("outside" if signs.pop() else "inside"))
    return sides


def _to_radius(radius, q: np.ndarray, target: float, lower: np.ndarray, upper: np.ndarray, steps: int = 20):
    """``q`` [rad] moved to |p(q)| = ``target`` [m] by Newton's minimum-norm step on the one equation (its gradient
    by central differences), kept in the joint box [``lower``, ``upper``]."""
    q, h = np.array(q, dtype=float), 1e-6
    for _ in range(steps):
        error = radius(q) - target
        if abs(error) < 1e-10:
            break
        gradient = np.array([(radius(q + h * e) - radius(q - h * e)) / (2.0 * h) for e in np.eye(q.size)])
        if not gradient @ gradient > 0.0:
            break
        q = np.clip(q - error * gradient / (gradient @ gradient), lower, upper)
    return q


def spatial_workspace(problem: Problem) -> SpatialWorkspace:
    """Reach, PDW and PIW shells of the problem's spatial robot on a position task with h_CM = 0, and its path."""
    check_spatial_position_task(problem)
    follower, mm = problem.follower, problem.follower.mm
    level = locus_level(problem)
    reach = arm_reach(mm)
    total = [float(reach.inner), float(reach.outer)]
    locus, grid, method = sample_locus(problem, level)
    radii = np.array([np.linalg.norm(mm.end_effector_position(q)) for q in locus])
    merge_gap = MERGE_FRACTION * total[1]
    pdw = merge_intervals([[float(r), float(r)] for r in radii], tolerance=merge_gap)
    order = np.argsort(radii)
    gaps = np.diff(radii[order])
    inside = gaps[gaps <= merge_gap]
    resolution = {**grid, "radius_m": float(inside.max()) if inside.size else 0.0, "merge_gap_m": merge_gap}
    scale = _measure_scale(problem, level)
    for interval in pdw:
        for end, sign in ((0, -1.0), (1, 1.0)):
            k = int(np.argmin(np.abs(radii - interval[end])))
            refined = _refine_end(problem, locus[k], level, sign, scale)
            if refined is not None and abs(refined - interval[end]) <= merge_gap:
                interval[end] = min(interval[end], refined) if sign < 0 else max(interval[end], refined)
    pdw = [[max(a, total[0]), min(b, total[1])] for a, b in merge_intervals(pdw, tolerance=merge_gap)]
    piw, inside_margin = complement(total, pdw), None
    if level:  # a redundant arm: a shell off the locus is outside the margin throughout, or inside it throughout
        sides = shell_sides(problem, piw, level)
        inside_margin = [shell for shell, side in zip(piw, sides) if side == "inside"]
        pdw = merge_intervals(pdw + [shell for shell, side in zip(piw, sides) if side == "both"], tolerance=0.0)
        piw = [shell for shell, side in zip(piw, sides) if side == "outside"]
    path_radius = path_radius_range(problem.path)
    in_pdw = overlaps(pdw, path_radius)
    sigma = np.linspace(0.0, 1.0, PATH_SAMPLES)
    event = "meet the margin" if level else "meet a dynamic singularity"
    if inside_margin and overlaps(inside_margin, path_radius):
        statement = "the path has radii where every configuration is inside the margin: no start attitude is admissible"
    elif in_pdw:
        statement = (
            f"the path has radii in the PDW: whether it can {event} depends on the start attitude "
            "(see ffsr scan / ffsr plan)"
        )
    else:
        statement = f"the path stays in the PIW: it cannot {event} from any start attitude"
    if level:
        note = (
            f"redundant arm ({mm.dof} joints, {mm.task_rows}-row task): S has no sign change at a DS, so the "
            f"shells are those of the margin: the PDW holds the radii at which {follower.measure_name} can equal "
            f"|S0| = {level:g} (the margin can be met), the PIW those where every configuration is above it, "
            "inside_margin those where every configuration is below it"
        )
    else:
        note = (
            f"the PDW holds the radii |p(q)| of the configurations with {follower.measure_name} = 0 (a DS); a "
            "path that stays in the PIW keeps the sign of S from any start attitude"
        )
    return SpatialWorkspace(
        reach=total,
        pdw=pdw,
        piw=piw,
        inside_margin=inside_margin,
        path_radius=path_radius,
        path_in_pdw=in_pdw,
        measure=follower.measure_name,
        level=level,
        locus_points=int(len(locus)),
        resolution=resolution,
        method=method,
        note=note,
        statement=statement,
        path_sigma=sigma,
        path_radii=np.linalg.norm(problem.path.position(sigma), axis=1),
    )
