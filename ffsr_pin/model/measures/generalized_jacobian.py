"""``generalized_jacobian``: det S, the generalized Jacobian of eqs (6)–(7); it is the follower's event itself."""

from __future__ import annotations

import numpy as np

from ffsr_pin.model.batched_linalg import det_batch
from ffsr_pin.model.linalg import det_small
from ffsr_pin.model.measures.base import Measure, square_or_refuse


class GeneralizedJacobian(Measure):
    name = "generalized_jacobian"
    description = "det S of eqs (6)-(7)"

    def value(self, mm, joint_angles: np.ndarray, terms=None) -> float:
        S = (terms or mm.terms(joint_angles)).generalized_jacobian
        square_or_refuse(S, self.name, "S", mm.dof)
        return det_small(S)

    def batched_value(self, mm, terms) -> np.ndarray:
        return det_batch(terms.S)

    def applies_to(self, mm) -> None:
        self.value(mm, np.zeros(mm.dof))
