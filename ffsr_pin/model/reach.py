"""The reach of an arm with the system CM fixed, and the check that a path stays inside it.

With the CM fixed at the inertial origin the end-effector lies at r_E = R0 p(q), so its distance from the CM
is |p(q)| whatever the base attitude: the arm reaches the shell (annulus for a planar system) of radii

    ρ_min = min_q |p(q)|  …  ρ_max = max_q |p(q)|     [m]

(q within the URDF's joint limits). A path point outside that shell is out of reach at every attitude. The
radii are found by bounded truncated Newton (TNC) from the best of a spread of joint-space samples (a Halton sequence).
The samples' own smallest and largest distances bound a shell inside it (:func:`sampled_reach`): a path inside that
one is in reach without the optimisation, which only a path near the reach's boundary needs
(:func:`check_path_in_arm_reach`).

A path is checked between its points, not at samples only: each straight segment in closed form (the nearest
point of a segment to the CM is the projection of the origin, clipped to the segment; the farthest is an end),
and a curve (arc, spline) span by span, with intervals refined until the distance along each provably stays in
the shell or a point outside is found (:func:`_curve_extremes`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ffsr_pin.errors import OutOfReachError
from ffsr_pin.model.momentum import MomentumModel
from ffsr_pin.model.robot import ARM_Q
from ffsr_pin.paths import Line, Path, Polyline

REACH_SAMPLES = 512
"""Joint-space samples (a Halton sequence) from which the radius optimisations start."""
REACH_POLISHED = 3
"""The best samples of each of the two optimisations that are polished by truncated Newton."""
SPAN_POINTS = 32
"""Points of each span of a curve (between its defining points) at which the check starts (then refines)."""
MAX_INTERVALS = 50_000
"""Most intervals refined in one round (bounded memory and time; the ones nearest to leaving the shell)."""
REFINE_ROUNDS = 40
"""Rounds of refinement of a curve's intervals (each splits an unsettled interval into 8: widths of 8⁻⁴⁰)."""
TOLERANCE = 1e-6
"""[m] a point this close to the reach's boundary counts as inside."""


def halton_joint_angles(dof: int, count: int) -> np.ndarray:
    """Deterministic joint angles spread over (−π, π]^N (a Halton sequence): the reach's samples and the IK's starts."""
    primes = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29][:dof]
    points = np.empty((count, dof))
    for j, base in enumerate(primes):
        for i in range(count):
            f, r, k = 1.0, 0.0, i + 1
            while k > 0:
                f /= base
                r += f * (k % base)
                k //= base
            points[i, j] = r
    return (points - 0.5) * 2.0 * np.pi


@dataclass(frozen=True)
class Reach:
    """ρ_min, ρ_max [m]: the end-effector's distances from the CM that the arm can take."""

    inner: float
    outer: float

    def excess(self, radius: np.ndarray) -> np.ndarray:
        """How far [m] each radius lies outside [ρ_min, ρ_max] (0 inside)."""
        radius = np.asarray(radius, dtype=float)
        return np.maximum(np.maximum(self.inner - radius, radius - self.outer), 0.0)


def joint_box(robot) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) [rad] of the joints: the URDF's limits cut to one turn, [−π, π] (a revolute joint's
    configurations repeat after a turn)."""
    lower = np.maximum(robot.model.lowerPositionLimit[ARM_Q], -np.pi)
    upper = np.minimum(robot.model.upperPositionLimit[ARM_Q], np.pi)
    return lower, upper


def _sampled_radii(mm: MomentumModel, centre: np.ndarray | None):
    """The Halton samples of the joint box, |p(q) − centre| at each, and what the polishing needs with them."""
    robot = mm.robot
    dims = [0, 1] if robot.planar else [0, 1, 2]
    centre = np.zeros(len(dims)) if centre is None else np.asarray(centre, dtype=float)[dims]
    lower, upper = joint_box(robot)
    samples = lower + (upper - lower) * (0.5 + halton_joint_angles(robot.dof, REACH_SAMPLES) / (2.0 * np.pi))
    radii = np.array([np.linalg.norm(mm.end_effector_position(q)[dims] - centre) for q in samples])
    return samples, radii, dims, centre, (lower, upper)


def sampled_reach(mm: MomentumModel) -> Reach:
    """The smallest and largest |p(q)| [m] over the Halton samples of the joint box: a shell inside the reach
    (each is a distance the arm takes, and the distances over the connected box form one interval), so a path
    inside it is inside the reach without an optimisation (and without importing scipy.optimize)."""
    radii = _sampled_radii(mm, None)[1]
    return Reach(inner=float(np.min(radii)), outer=float(np.max(radii)))


def arm_reach(mm: MomentumModel, centre: np.ndarray | None = None) -> Reach:
    """[ρ_min, ρ_max] of |p(q) − centre| over the joint limits (in the motion plane for a planar system);
    ``centre`` [m] (base frame, relative to the CM) is the CM itself by default."""
    from scipy.optimize import minimize  # here: a command that checks no reach (info) does not load scipy

    samples, radii_sampled, dims, centre, (lower, upper) = _sampled_radii(mm, centre)

    def squared(q: np.ndarray, sign: float) -> tuple[float, np.ndarray]:
        p, J = mm.end_effector_position_and_jacobian(q)
        p, J = p[dims] - centre, J[dims]
        return sign * float(p @ p), sign * 2.0 * (p @ J)

    radii = {}
    for sign in (1.0, -1.0):
        order = np.argsort(sign * radii_sampled)[:REACH_POLISHED]
        best = float(np.min(sign * radii_sampled[order] ** 2))
        for q0 in samples[order]:
            fit = minimize(squared, q0, args=(sign,), jac=True, method="TNC", bounds=list(zip(lower, upper)))
            best = min(best, float(fit.fun))
        radii[sign] = np.sqrt(max(sign * best, 0.0))
    return Reach(inner=float(radii[1.0]), outer=float(radii[-1.0]))


def check_path_in_arm_reach(path: Path, mm: MomentumModel, names: list[str]) -> None:
    """:func:`check_path_in_reach` against the arm's reach: first against :func:`sampled_reach`, a shell inside it,
    which settles a path well inside (the usual case) without the optimisation; a path that leaves that shell is
    checked against :func:`arm_reach`, whose radii the refusal names."""
    try:
        check_path_in_reach(path, sampled_reach(mm), names, unsettled_warns=False)
    except OutOfReachError:  # outside the sampled shell, or not settled against it
        check_path_in_reach(path, arm_reach(mm), names)


def check_point_in_reach(point: np.ndarray, reach: Reach, name: str) -> None:
    """Refuse a point [m] that no attitude brings within reach (``name``: how the message calls it)."""
    point = np.asarray(point, dtype=float)
    r = float(np.linalg.norm(point))
    e = float(reach.excess(r))
    if e > TOLERANCE:
        side = "beyond" if r > reach.outer else "closer to the CM than"
        raise OutOfReachError(
            f"{name} {np.round(point, 4).tolist()} is out of reach by {e:.4g} m: it lies {r:.4g} m from the CM, "
            f"{side} the arm's reach of {reach.inner:.4g}…{reach.outer:.4g} m (with the CM fixed); move it"
        )


def check_path_in_reach(path: Path, reach: Reach, names: list[str], unsettled_warns: bool = True) -> None:
    """Refuse a path whose defining points, or the curve between them, leave the reach.

    ``names``: how the defining points are called in the message (e.g. ``path.points[1]``), one per
    :attr:`Path.waypoint_fractions`. A curve inside at every point checked but not settled everywhere
    (:func:`_curve_extremes`): a UserWarning that says so when ``unsettled_warns``, else an
    :class:`~ffsr_pin.errors.OutOfReachError` (for a caller that checks again against a larger reach).
    """
    fractions = np.asarray(path.waypoint_fractions, dtype=float)
    for name, point in zip(names, path.position(fractions)):
        check_point_in_reach(point, reach, name)
    knots = np.union1d(path.rest_fractions, fractions)
    if isinstance(path, (Line, Polyline)):
        sigma = _segment_extremes(path, knots, reach)
    else:
        try:
            sigma = _curve_extremes(path, knots, reach)
        except _Unsettled as unsettled:
            if not unsettled_warns:
                raise
            warnings.warn(str(unsettled), UserWarning, stacklevel=2)
            return
    if sigma is None:
        return
    point = path.position(sigma)
    r = float(np.linalg.norm(point))
    excess = float(reach.excess(r))
    segment = int(np.clip(np.searchsorted(fractions, sigma, side="right") - 1, 0, len(names) - 2))
    raise OutOfReachError(
        f"the {path.kind} leaves the arm's reach between {names[segment]} and {names[segment + 1]}: at fraction "
        f"{sigma:.6g}, point {np.round(point, 4).tolist()} lies {r:.4g} m from the CM, {excess:.4g} m "
        f"outside the reach of {reach.inner:.4g}…{reach.outer:.4g} m; move the points or add one there"
    )


def _segment_extremes(path: Path, knots: np.ndarray, reach: Reach) -> float | None:
    """Straight segments between ``knots``: the fraction of the worst point outside the reach, or None.

    On the segment a + τ d (τ ∈ [0, 1]) the distance to the CM is smallest at τ* = clip(−a·d / d·d, 0, 1) and
    largest at an end."""
    ends = path.position(knots)
    a, d = ends[:-1], ends[1:] - ends[:-1]
    tau = np.clip(-np.einsum("ij,ij->i", a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0.0, 1.0)
    nearest = np.linalg.norm(a + tau[:, None] * d, axis=1)
    farthest = np.linalg.norm(ends, axis=1)
    inner = reach.inner - nearest
    k_in = int(np.argmax(inner))
    k_out = int(np.argmax(farthest - reach.outer))
    if inner[k_in] > TOLERANCE and inner[k_in] >= farthest[k_out] - reach.outer:
        return float(knots[k_in] + tau[k_in] * (knots[k_in + 1] - knots[k_in]))
    if farthest[k_out] - reach.outer > TOLERANCE:
        return float(knots[k_out])
    return None


def _curve_extremes(path: Path, knots: np.ndarray, reach: Reach) -> float | None:
    """A curve: the fraction of a point outside the reach, or None when it provably stays inside.

    Each span between ``knots`` starts with SPAN_POINTS points. On an interval of width h between two points the
    distance to the CM differs from the nearer end's by at most half the interval's arc length, bounded by
    h · 1.5 · (the largest speed |p′| at its ends and middle). An interval whose bound leaves the shell is split
    into 8 and looked at again, until a point is outside or every interval is settled.

    A curve that runs along the shell, closer to it than the bound can settle, may leave intervals unsettled: more
    than :data:`MAX_INTERVALS` in a round (only the nearest to leaving are refined) or after
    :data:`REFINE_ROUNDS`. Every point checked then lies inside, but not every stretch between them is proven to:
    :class:`_Unsettled` says so (:func:`check_path_in_reach` turns it into a UserWarning)."""
    unit = np.linspace(0.0, 1.0, SPAN_POINTS)
    a, b = knots[:-1], knots[1:]
    points = (a[:, None] + (b - a)[:, None] * unit[None, :]).ravel()
    lo, hi = points[:-1], points[1:]
    keep = hi > lo
    lo, hi = lo[keep], hi[keep]
    left_unsettled = False
    for _ in range(REFINE_ROUNDS):
        if lo.size == 0:
            break
        mid = 0.5 * (lo + hi)
        sigma = np.concatenate([lo, mid, hi])
        radius = np.linalg.norm(path.position(sigma), axis=1)
        excess = reach.excess(radius)
        if np.any(excess > TOLERANCE):
            return float(sigma[int(np.argmax(excess))])
        n = lo.size
        r_lo, r_mid, r_hi = radius[:n], radius[n : 2 * n], radius[2 * n :]
        speed = np.max(np.linalg.norm(path.tangent(sigma), axis=1).reshape(3, n), axis=0)
        slack = 0.75 * (hi - lo) * speed  # half of the interval's arc length, with a margin
        overshoot = np.maximum(
            reach.inner - TOLERANCE - (np.minimum(np.minimum(r_lo, r_hi), r_mid) - slack),
            np.maximum(np.maximum(r_lo, r_hi), r_mid) + slack - (reach.outer + TOLERANCE),
        )
        unsettled = np.flatnonzero(overshoot > 0.0)
        if unsettled.size > MAX_INTERVALS:  # a curve that runs along the shell: look closer where it comes nearest
            unsettled = unsettled[np.argsort(-overshoot[unsettled])[:MAX_INTERVALS]]
            left_unsettled = True
        lo, hi = lo[unsettled], hi[unsettled]
        if lo.size:
            parts = np.linspace(0.0, 1.0, 9)
            edges = lo[:, None] + (hi - lo)[:, None] * parts[None, :]
            lo, hi = edges[:, :-1].ravel(), edges[:, 1:].ravel()
            keep = hi > lo
            lo, hi = lo[keep], hi[keep]
    if left_unsettled or lo.size:
        raise _Unsettled(
            f"the {path.kind} runs along the arm's reach ({reach.inner:.4g}…{reach.outer:.4g} m from the CM) closer "
            "than its check can settle: every point checked lies inside, but not every stretch between them is "
            "proven to; the follow stops where the path leaves the reach"
        )
    return None


class _Unsettled(OutOfReachError):
    """A curve that the check could not settle (:func:`_curve_extremes`): inside at every point checked."""
