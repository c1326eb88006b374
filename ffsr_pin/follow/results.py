"""What a follow along the path returns: the states at its ends, its pointing margins and the result itself.

:class:`FollowResult` is the per-sample follower's outcome (:mod:`ffsr_pin.follow.accurate`), whose
:meth:`~FollowResult.to_json` is the JSON of ``ffsr follow``; the batched engine's is
:class:`~ffsr_pin.follow.engine.result.BatchResult`, with the same meanings per sample.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ffsr_pin.follow.stop import StopReason
from ffsr_pin.model import attitude as att
from ffsr_pin.paths.orientation import OrientationProfile


@dataclass
class State:
    """A system state on the path: joint angles [rad], attitude [e1, e2, e3, n], end-effector [m]."""

    joint_angles: np.ndarray
    quaternion: np.ndarray
    ee: np.ndarray
    fraction: float
    planar: bool

    @property
    def theta0(self) -> float:
        return att.planar_angle(self.quaternion)

    def to_json(self) -> dict:
        out = {
            "q": [float(x) for x in self.joint_angles],
            "quaternion": [float(x) for x in self.quaternion],
            "ee": [float(x) for x in (self.ee[:2] if self.planar else self.ee)],
            "fraction": float(self.fraction),
        }
        if self.planar:
            out["theta0_deg"] = float(np.degrees(self.theta0))
        return out


@dataclass
class PointingMargin:
    """One pointing constraint along a motion: its smallest margin [deg] and the path fraction where it is."""

    name: str
    min_margin_deg: float
    fraction_at_min: float

    def to_json(self) -> dict:
        return {"name": self.name, "min_margin_deg": self.min_margin_deg, "fraction_at_min": self.fraction_at_min}


@dataclass
class FollowResult:
    """Outcome of one integration along the path (see :meth:`PathFollower.follow`).

    ``reached``: got to the target end without meeting a DS (or leaving a pointing cone). ``admissible``:
    reached, with min |measure| ≥ |margin|, no change of sign, and every pointing margin ≥ 0 all the way. ``singular_point`` [m]: end-effector position where the
    measure reaches 0, or None. ``stop_fraction``: where the integration stopped (fraction from A to B).
    Arrays (one row per integrator step): ``fractions``, ``times`` [s] (time law applied), ``joint_angles``,
    ``quaternions``, ``measures``.
    """

    measure: str
    margin: float
    reached: bool
    admissible: bool
    min_abs_measure: float
    singular_point: np.ndarray | None
    stop_fraction: float
    stop_reason: StopReason
    start: State
    end: State
    fractions: np.ndarray
    times: np.ndarray
    joint_angles: np.ndarray
    quaternions: np.ndarray
    measures: np.ndarray
    momentum_drift: float = 0.0
    quaternion_norm_drift: float = 0.0
    path_error_max: float = 0.0
    sign_changed: bool = False
    joint_limit_violation: float = 0.0
    extras: dict = field(default_factory=dict)
    orientation: OrientationProfile | None = field(default=None, repr=False)
    """The 6-D task's orientation profile of this integration (None for a position task); not in the JSON."""
    pointing: list[PointingMargin] = field(default_factory=list)
    """Each pointing constraint's smallest margin along the motion (empty without constraints)."""
    pointing_stop: dict | None = None
    """Where a pointing constraint stopped the motion (stop reason ``pointing``): its ``name``, the path
    ``fraction``, the end-effector point ``ee`` [m], ``angle_deg`` and ``limit_deg``; None otherwise."""
    pointing_margins: np.ndarray | None = field(default=None, repr=False)
    """Margins [deg] (one row per sample, one column per constraint) along the motion; not in the JSON."""

    def to_json(self) -> dict:
        planar = self.start.planar
        return {
            "measure": self.measure,
            "margin": self.margin,
            "reached": self.reached,
            "admissible": self.admissible,
            "min_abs_measure": self.min_abs_measure,
            "singular_point": None
            if self.singular_point is None
            else [float(x) for x in (self.singular_point[:2] if planar else self.singular_point)],
            "stop_fraction": self.stop_fraction,
            "stop_reason": self.stop_reason,
            "start": self.start.to_json(),
            "end": self.end.to_json(),
            "momentum_drift": self.momentum_drift,
            "quaternion_norm_drift": self.quaternion_norm_drift,
            "path_error_max": self.path_error_max,
            "joint_limit_violation": self.joint_limit_violation,
            "steps": int(self.fractions.size),
            "pointing": [p.to_json() for p in self.pointing],
            "pointing_stop": self.pointing_stop,
            **self.extras,
        }


def pointing_summary(constraints, margins: np.ndarray, fractions: np.ndarray) -> list[PointingMargin]:
    """Each constraint's smallest margin [deg] over the samples (rows of ``margins``) and its path fraction."""
    out = []
    for c, constraint in enumerate(constraints):
        k = int(np.argmin(margins[:, c]))
        out.append(PointingMargin(constraint.name, float(margins[k, c]), float(fractions[k])))
    return out
