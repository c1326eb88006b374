"""The state of one batched follow: K integrations in lockstep, one row per sample.

As crocoddyl keeps what a model computes in a Data object beside the model, the batched follower
(:class:`~.integrator.BatchFollower`, the model: robot, path, measure, tolerances) keeps what one
:meth:`~.integrator.BatchFollower.follow` integrates in a :class:`FollowState`, which the step loop, the acceptance
of steps (:mod:`.acceptance`) and the result read and write. A :class:`Step` is the accepted trial steps of some
samples.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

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
    deferred: list = field(default_factory=list)
    """Sampled steps (:class:`Step`) of samples that stop at an event located at the follow's end (see
    :mod:`.acceptance`); their ``reason`` is :data:`DEFERRED` until then."""


DEFERRED = -1
"""``reason`` of a sample that stops at an event of its last step whose root is located at the follow's end."""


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
    # Filled by the acceptance's sampling (each (M, ...)): the dense output's coefficients (M, D, 4); at the s + 1
    # samples of the step the event values (M, s + 1, E), measure, joint-limit excess and pointing margins; in its s
    # intervals the events that fire (M, s, E), whether any does, or a joint limit stops it; whether any stop (M,).
    coefficients: np.ndarray | None = None
    values: np.ndarray | None = None
    measures: np.ndarray | None = None
    excess: np.ndarray | None = None
    margins: np.ndarray | None = None
    fires: np.ndarray | None = None
    interval_fires: np.ndarray | None = None
    stop_interval: np.ndarray | None = None
    has_stop: np.ndarray | None = None

    def take(self, index: np.ndarray) -> Step:
        """The samples ``index`` (positions in this step) of the step."""
        return Step(**{f.name: None if (v := getattr(self, f.name)) is None else v[index] for f in fields(self)})

    @staticmethod
    def concatenate(steps: list[Step]) -> Step:
        """The samples of several steps as one (their rows in order)."""
        return Step(**{f.name: np.concatenate([getattr(s, f.name) for s in steps]) for f in fields(Step)})
