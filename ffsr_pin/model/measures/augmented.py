"""``augmented``: det A, A = [[D, Dq], [J11, J12]] of eq (5); for a planar 2-dof system the paper's S(q1, q2)
of eq (12).

Its zeros are the DS: by the Schur complement det A = det D · det S with D the (positive definite) inertia
of the base about the CM, so det A and det S (the follower's event) vanish together.
"""

from __future__ import annotations

import numpy as np

from ffsr_pin.model.batched_linalg import det_batch
from ffsr_pin.model.linalg import det_small
from ffsr_pin.model.measures.base import Measure, square_or_refuse


class Augmented(Measure):
    name = "augmented"
    description = "det A of eq (5) (planar: the paper's S(q1, q2), eq 12)"

    def value(self, mm, joint_angles: np.ndarray, terms=None) -> float:
        terms = terms or mm.terms(joint_angles)
        A = terms.augmented
        square_or_refuse(A, self.name, "A", mm.dof)
        return float(np.linalg.det(A)) if A.shape[0] > 3 else det_small(A)

    def batched_value(self, mm, terms) -> np.ndarray:
        return det_batch(terms.augmented)

    def applies_to(self, mm) -> None:
        self.value(mm, np.zeros(mm.dof))
