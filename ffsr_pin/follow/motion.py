"""The independent variable of a follow and the end-effector's motion per unit of it (paper section III).

With zero angular momentum the integration runs in the path fraction σ (the configuration-space path depends on
the geometry only); with h_CM ≠ 0 it runs in time t [s] under the path's time law (eq 31, generalised). The
variable is p: σ, or t when timed. Along the path r_E = p(σ) the end-effector moves at

    ṙ_E = p′(σ) per unit σ,   or   ṙ_E = p′(σ(t)) σ̇(t) per second when timed,

and a 6-D task's end-effector turns at ω_E(σ) (:mod:`ffsr_pin.paths.orientation`) times the same factor. The
integration runs span by span between the path's rest fractions (and a 6-D task's orientation breakpoints),
where p′ may jump (a polyline's corners).

:class:`PathMotion` is a part of :class:`~ffsr_pin.follow.accurate.PathFollower`: it reads the follower's
``path``, ``timed``, ``robot`` and ``mm`` (whether the task has orientation rows), and its ``ee_inertial``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ffsr_pin.errors import UnreachableError
from ffsr_pin.follow.budgets import SPAN_NUDGE
from ffsr_pin.follow.results import State
from ffsr_pin.model import attitude as att
from ffsr_pin.paths.orientation import OrientationProfile


class PathMotion:
    """p ↔ σ, σ̇, and (ṙ_E, ω_E) per unit p inside a span; the spans of a follow; states on the path."""

    # Set or defined by the class this is a part of (PathFollower); declared here for the type checker.
    path: Any
    timed: Any
    mm: Any
    robot: Any
    ee_inertial: Callable[..., Any]

    def parameter(self, fraction: float) -> float:
        """p at a path fraction: σ itself, or the time t(σ) [s] of the time law when timed."""
        return float(self.path.time_law.time(fraction)) if self.timed else float(fraction)

    def fraction(self, p: float | np.ndarray) -> np.ndarray:
        """σ at p (the inverse of :meth:`parameter`)."""
        return self.path.time_law.fraction(p) if self.timed else np.clip(p, 0.0, 1.0)

    def per_second(self, p: float) -> float:
        """The factor that turns rates per unit p into rates per second: σ̇ at σ = p, or 1 when timed."""
        return 1.0 if self.timed else float(self.path.time_law.rate(self.path.time_law.time(p)))

    def ee_motion(
        self, p: float, span: tuple[float, float] = (0.0, 1.0), orientation: OrientationProfile | None = None
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """(ṙ_E, ω_E) per unit p: p′(σ) (and ω_E(σ)) per unit σ, times σ̇(t) under the time law when timed.

        p′ is evaluated just inside ``span`` (σ from–to), so a polyline's corner takes the current segment's.
        """
        velocity, angular = self._motion_values(p, span, orientation)
        return np.array(velocity), None if angular is None else np.array(angular)

    def task_velocity_in_base(
        self, p: float, unit: list[float], span: tuple[float, float], orientation: OrientationProfile | None
    ) -> np.ndarray:
        """The task's right-hand side in the base frame, R0ᵀ ṙ_E (and R0ᵀ ω_E for a pose task), on the task rows:
        what :meth:`~ffsr_pin.model.momentum.MomentumModel.task_velocity_in_base` gives from :meth:`ee_motion`,
        for unit Euler parameters ``unit`` (4 floats), computed on Python floats (:func:`~ffsr_pin.model.attitude.to_base`)."""
        velocity, angular = self._motion_values(p, span, orientation)
        values = att.to_base(unit, velocity)[self.mm.v_rows]
        if angular is not None:
            values += att.to_base(unit, angular)[self.mm.w_cols]
        return np.array(values)

    def _motion_values(
        self, p: float, span: tuple[float, float], orientation: OrientationProfile | None
    ) -> tuple[list[float], list[float] | None]:
        """:meth:`ee_motion` as lists of 3 floats (ω_E None for a position task)."""
        if self.timed:
            law = self.path.time_law
            sigma, rate = float(law.fraction(p)), float(law.rate(p))
        else:
            sigma, rate = float(p), 1.0
        lo, hi = span if span[0] <= span[1] else (span[1], span[0])
        nudge = SPAN_NUDGE if hi - lo > 4.0 * SPAN_NUDGE else 0.25 * (hi - lo)
        if sigma < lo + nudge:
            sigma = lo + nudge
        elif sigma > hi - nudge:
            sigma = hi - nudge
        tangent = self.path.tangent(sigma).tolist()
        velocity = [t * rate for t in tangent] + [0.0] * (3 - len(tangent))
        if not self.mm.orientation_task:
            return velocity, None
        angular = [0.0, 0.0, 0.0] if orientation is None else (orientation.angular_rate(sigma) * rate).tolist()
        return velocity, angular

    def spans(
        self, start_fraction: float, to: str, orientation: OrientationProfile | None = None
    ) -> list[tuple[float, float]]:
        """(σ from, σ to) of each span from ``start_fraction`` to the ``to`` end, broken at the rest fractions."""
        knots = np.asarray(self.path.rest_fractions, dtype=float)
        if orientation is not None:
            knots = np.union1d(knots, orientation.breakpoints)
        if to == "end":
            ahead = [float(k) for k in knots if k > start_fraction + 1e-12]
        else:
            ahead = [float(k) for k in knots[::-1] if k < start_fraction - 1e-12]
        ends = ahead or [1.0 if to == "end" else 0.0]
        starts = [float(start_fraction)] + ends[:-1]
        return list(zip(starts, ends))

    # -- states on the path ---------------------------------------------------------------------------------
    def state(self, joint_angles: np.ndarray, quaternion: np.ndarray, fraction: float) -> State:
        quaternion = att.normalised(np.asarray(quaternion, dtype=float))
        return State(
            joint_angles=np.array(joint_angles, dtype=float),
            quaternion=quaternion,
            ee=self.ee_inertial(np.asarray(joint_angles, dtype=float), quaternion),
            fraction=float(fraction),
            planar=self.robot.planar,
        )

    def check_on_path(self, joint_angles: np.ndarray, quaternion: np.ndarray, tolerance: float = 1e-3) -> float:
        """The fraction σ of the path point closest to the state's end-effector; an error if it is off the path."""
        ee = self.ee_inertial(joint_angles, quaternion)
        d = self.path.dimension
        fraction, distance = self.path.closest(ee[:d])
        if distance > tolerance:
            raise UnreachableError(
                f"the end-effector of this state is at {np.round(ee[:d], 4).tolist()}, {distance:.4g} m off the path "
                f"(closest path point at fraction {fraction:.4f}; tolerance {tolerance} m): give joint angles and "
                "attitude that put it on the path"
            )
        return float(np.clip(fraction, 0.0, 1.0))
