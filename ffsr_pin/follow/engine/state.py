"""The state of one batched follow: K integrations in lockstep, one row per sample.

As crocoddyl keeps what a model computes in a Data object beside the model, the batched follower
(:class:`~.integrator.BatchFollower`, the model: robot, path, measure, tolerances) keeps what one
:meth:`~.integrator.BatchFollower.follow` integrates in a :class:`FollowState`, which the step loop, the acceptance
of steps (:mod:`.acceptance`) and the result read and write. A :class:`Step` is the accepted trial steps of some
samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

EVENTS = 3
"""Events before the pointing ones: reached, singular, margin; pointing constraint c is event EVENTS + c."""


@dataclass
class FollowState:
    """Every sample's state y = (p, q, ε, n) and its running statistics (arrays of K rows).

    ``reason``: each sample's :class:`~ffsr_pin.follow.stop.StopReason` code (0: running); ``F0`` the first stage
    at ``Y`` (FSAL) and ``g0`` the event values (K, EVENTS + C) there; ``h`` the next step; ``r0`` r of eq (8) at
    the start, ``scale`` = direction / r0; ``sign`` the start measure's; [``lo``, ``hi``] the current span of p and
    ``target`` its end; ``min_abs`` min |measure| so far, ``m_prev`` the measure at ``Y``; ``limit`` the largest
    joint-limit excess [rad]; ``pointing_min`` (K, C) the smallest pointing margins [deg]; ``stopped_by`` the
    pointing constraint that stopped a sample (−1: none).
    """

    Y: np.ndarray
    F0: np.ndarray
    g0: np.ndarray
    h: np.ndarray
    steps: np.ndarray
    reason: np.ndarray
    r0: np.ndarray
    scale: np.ndarray
    sign: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    target: np.ndarray
    start_measure: np.ndarray
    min_abs: np.ndarray
    m_prev: np.ndarray
    sign_changed: np.ndarray
    limit: np.ndarray
    pointing_min: np.ndarray
    stopped_by: np.ndarray
    direction: float
    """+1 towards the path's end, −1 back to its start."""
    p_final: np.ndarray
    """p at the target end, per sample."""
    use_margin: bool
    """The margin (and a joint limit) stops a sample."""
    stop_at_pointing: bool
    """A pointing limit stops a sample."""


@dataclass
class Step:
    """The accepted trial steps of the samples ``rows`` (M,): states ``y`` before and ``y_new`` after (M, D), step
    sizes ``h`` (M,), the seven stages (M, 7, D), and the measure (M,) and event values (M, E) at ``y_new`` (from the
    last stage's terms, FSAL)."""

    rows: np.ndarray
    y: np.ndarray
    y_new: np.ndarray
    h: np.ndarray
    stages: np.ndarray
    measure_end: np.ndarray
    events_end: np.ndarray
