"""The orientation of a 6-D task for K samples in lockstep: each sample's ω_E per unit σ, span by span.

A pose task's orientation profile is anchored at each integration's start orientation R_s = R0 ⁰R_E(q) (see
:mod:`ffsr_pin.paths.orientation`), so every sample of a batch has its own. Every profile there turns at a
constant rate between its breakpoints (``piecewise_constant`` in the registry of :mod:`ffsr_pin.paths.orientation`):
``hold`` (ω_E = 0), ``slerp`` (ω_E = log(R_b R_sᵀ) / (1 − σ_s), eq of :mod:`~ffsr_pin.paths.orientation.slerp`)
and ``waypoints`` (one slerp per segment between the path's waypoints). So each sample's ω_E is tabulated once per follow, one value per segment between the task's knots; the
engine's spans break at those knots (as the per-sample follower's do), so a span lies in one segment and its
midpoint names it. A task whose ω_E varies along a span may give the engine its batched form itself
(``batched_rates(start_rotations)``, an object with ``at(σ, rows)`` and ``varying = True``: a capture's moving
orientation, :mod:`ffsr_pin.paths.orientation.moving`); the engine then evaluates it at each stage's σ.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


def followed_by_engine(follower) -> bool:
    """Whether the engine can follow the follower's ω_E: a position task, a registered profile that is
    :attr:`~ffsr_pin.paths.orientation.base.OrientationProfile.piecewise_constant` (tabulated), or a task that gives
    its batched form (``batched_rates``)."""
    task = follower.orientation_task
    return task is None or task.kind.piecewise_constant or hasattr(task, "batched_rates")


def task_knots(follower) -> np.ndarray:
    """The fractions σ where a sample's ω_E may change: 0, 1 and the task's fractions (its waypoints')."""
    task = follower.orientation_task
    return np.array([0.0, 1.0]) if task is None else task.knots


@dataclass(frozen=True)
class OrientationRates:
    """ω_E per unit σ [rad] (inertial) of K samples: ``rates`` (K, G, 3) on the G segments between ``knots`` (G + 1,)."""

    knots: np.ndarray
    rates: np.ndarray

    def at(self, sigma: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """ω_E (M, 3) of the samples ``rows`` (M,) at fractions σ (M,) inside a segment (not on a knot)."""
        segment = np.clip(np.searchsorted(self.knots, sigma, side="right") - 1, 0, self.knots.size - 2)
        return self.rates[rows, segment]


def orientation_rates(
    follower, joint_angles: np.ndarray, quaternions: np.ndarray, start_fraction: np.ndarray, to: str
) -> OrientationRates | Any | None:
    """Each sample's ω_E, from its start state (joint angles (K, N), attitudes (K, 4), σ (K,)); None for a
    position task. ``follower``: the :class:`~ffsr_pin.follow.accurate.PathFollower` whose profiles these are."""
    task = follower.orientation_task
    if task is None:
        return None
    if hasattr(task, "batched_rates"):  # its own batched form, anchored at each sample's start orientation
        return task.batched_rates(
            np.array([follower.ee_rotation_inertial(*state) for state in zip(joint_angles, quaternions)])
        )
    knots = task_knots(follower)
    rates = np.zeros((quaternions.shape[0], knots.size - 1, 3))
    ahead = to == "end"
    for k, (q, quaternion, start) in enumerate(zip(joint_angles, quaternions, start_fraction)):
        profile = follower.orientation_profile(q, quaternion, float(start), to)
        for j in range(knots.size - 1):
            a, b = (max(knots[j], start), knots[j + 1]) if ahead else (knots[j], min(knots[j + 1], start))
            rates[k, j] = profile.angular_rate(0.5 * (a + b))
    return OrientationRates(knots, rates)
