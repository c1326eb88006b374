"""The batched engine's outcome of K integrations, one entry per sample."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ffsr_pin.follow.stop import StopReason


@dataclass
class BatchResult:
    """The outcome of each of K integrations (see :class:`~ffsr_pin.follow.results.FollowResult` for the meanings).

    ``end_*`` is where each stopped; ``singular_point`` [m] (K, 3) is NaN where no DS was met.
    """

    measure: str
    margin: float
    reached: np.ndarray
    admissible: np.ndarray
    min_abs_measure: np.ndarray
    sign_changed: np.ndarray
    stop_fraction: np.ndarray
    stop_reason: list[StopReason]
    start_measure: np.ndarray
    end_joint_angles: np.ndarray
    end_quaternions: np.ndarray
    singular_point: np.ndarray
    joint_limit_violation: np.ndarray
    steps: np.ndarray
    pointing_min_deg: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    """(K, C): each pointing constraint's smallest margin [deg] along each motion (up to where it stopped)."""
    pointing_stop: list = field(default_factory=list)
    """The name of the pointing constraint that stopped each motion (stop reason ``pointing``), else None."""
