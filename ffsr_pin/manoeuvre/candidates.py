"""What the reorientation search keeps of the candidates it integrates in one batch, and how it pads a start."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

COEFFICIENT_BOUND = 4.0 * np.pi
"""Largest |c_k| [rad] the search accepts without a penalty (beyond it, weighted as a joint-limit excursion)."""
LIMIT_BUFFER = 0.01
"""The search penalises the joint angles closer than this [rad] to their limits and accepts a run inside them,
so that its optimum does not sit on a limit (as :data:`POINTING_BUFFER_DEG` for the cones)."""
POINTING_BUFFER_DEG = 0.5
"""The search penalises a cone's margin below this [deg] and accepts a run whose margins are all ≥ 0 (the
penalty's optimum lies a little inside the buffer); the accurate integration, which differs from the fast one by
far less, then still keeps every margin ≥ 0 between the samples."""


@dataclass
class Candidates:
    """What the search needs of P candidates integrated by the fixed-step scheme: ``errors`` (P × 3, or × 1 planar)
    [rad], each joint's largest ``gap`` beyond its limits (P × N) [rad], negative inside, pointing ``margins``
    (P × steps + 1 × cones) [deg], and the planar end angle ``theta`` (P) [rad] counted continuously from the
    start's (None for a spatial system)."""

    errors: np.ndarray
    gap: np.ndarray
    margins: np.ndarray
    theta: np.ndarray | None

    @property
    def excess(self) -> np.ndarray:
        """Each joint's largest excursion beyond its limits (P × N) [rad], 0 inside."""
        return np.maximum(0.0, self.gap)

    def met(self, row: int, good_enough: float) -> bool:
        """Candidate ``row`` ends within ``good_enough`` [rad] inside the joint limits with every margin ≥ 0."""
        inside = not self.margins.shape[-1] or float(np.min(self.margins[row])) >= 0.0
        return bool(np.linalg.norm(self.errors[row]) <= good_enough and not np.any(self.excess[row]) and inside)


def padded(c: np.ndarray, count: int) -> np.ndarray:
    """Coefficients (N × K') padded with zeros to K = ``count`` per joint, flattened."""
    out = np.zeros((c.shape[0], count))
    out[:, : c.shape[1]] = c
    return out.ravel()
