"""The reach of an arm with the system CM fixed, and the check that a path stays inside it.

With the CM fixed at the inertial origin the end-effector lies at r_E = R0 p(q), so its distance from the CM
is |p(q)| whatever the base attitude: the arm reaches the shell (annulus for a planar system) of radii

    ρ_min = min_q |p(q)|  …  ρ_max = max_q |p(q)|     [m]

(q within the URDF's joint limits). A path point outside that shell is out of reach at every attitude. The
radii are found by bounded truncated Newton (TNC) from the best of a spread of joint-space samples (a Halton sequence).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from ffsr_pin.errors import OutOfReachError
from ffsr_pin.model.momentum import MomentumModel
from ffsr_pin.paths import Path
from ffsr_pin.model.robot import ARM_Q

REACH_SAMPLES = 512
"""Joint-space samples (a Halton sequence) from which the radius optimisations start."""
REACH_POLISHED = 3
"""The best samples of each of the two optimisations that are polished by truncated Newton."""
CHECK_POINTS = 2001
"""Points at which a path is checked against the reach between its defining points."""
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


def arm_reach(mm: MomentumModel) -> Reach:
    """[ρ_min, ρ_max] of |p(q)| over the joint limits (in the motion plane for a planar system)."""
    robot = mm.robot
    dims = [0, 1] if robot.planar else [0, 1, 2]
    lower = np.maximum(robot.model.lowerPositionLimit[ARM_Q], -np.pi)
    upper = np.minimum(robot.model.upperPositionLimit[ARM_Q], np.pi)
    samples = lower + (upper - lower) * (0.5 + halton_joint_angles(robot.dof, REACH_SAMPLES) / (2.0 * np.pi))
    radii_sampled = np.array([np.linalg.norm(mm.end_effector_position(q)[dims]) for q in samples])

    def squared(q: np.ndarray, sign: float) -> tuple[float, np.ndarray]:
        p, J = mm.end_effector_position_and_jacobian(q)
        p, J = p[dims], J[dims]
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


def check_path_in_reach(path: Path, reach: Reach, names: list[str]) -> None:
    """Refuse a path whose defining points, or the curve between them, leave the reach.

    ``names``: how the defining points are called in the message (e.g. ``path.points[1]``), one per
    :attr:`Path.waypoint_fractions`.
    """
    fractions = np.asarray(path.waypoint_fractions, dtype=float)
    for name, point in zip(names, path.position(fractions)):
        check_point_in_reach(point, reach, name)
    sigma = np.linspace(0.0, 1.0, CHECK_POINTS)
    along = path.position(sigma)
    excess = reach.excess(np.linalg.norm(along, axis=1))
    if np.any(excess > TOLERANCE):
        k = int(np.argmax(excess))
        segment = int(np.clip(np.searchsorted(fractions, sigma[k], side="right") - 1, 0, len(names) - 2))
        r = float(np.linalg.norm(along[k]))
        raise OutOfReachError(
            f"the {path.kind} leaves the arm's reach between {names[segment]} and {names[segment + 1]}: at fraction "
            f"{sigma[k]:.3f}, point {np.round(along[k], 4).tolist()} lies {r:.4g} m from the CM, {excess[k]:.4g} m "
            f"outside the reach of {reach.inner:.4g}…{reach.outer:.4g} m; move the points or add one there"
        )
