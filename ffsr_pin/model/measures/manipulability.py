"""``manipulability``: √det(S Sᵀ) ≥ 0 (Yoshikawa's measure of the generalized Jacobian), for arms that are not
square. Its square is the follower's regulariser r = det(S Sᵀ) of a wide S, so both vanish together."""

from __future__ import annotations

import numpy as np

from ffsr_pin.model.batched_linalg import det_batch
from ffsr_pin.model.measures.base import Measure


class Manipulability(Measure):
    name = "manipulability"
    description = "sqrt(det(S S^T)) of the generalized Jacobian (any number of joints)"

    def value(self, mm, joint_angles: np.ndarray, terms=None) -> float:
        S = (terms or mm.terms(joint_angles)).generalized_jacobian
        return float(np.sqrt(max(np.linalg.det(S @ S.T), 0.0)))

    def batched_value(self, mm, terms) -> np.ndarray:
        S = terms.S
        return np.sqrt(np.maximum(det_batch(S @ np.swapaxes(S, 1, 2)), 0.0))
