"""The singularity-measure interface and its registry.

A measure is a scalar of the configuration that vanishes at a dynamic singularity (DS). Each measure is one
object, in one file of this package, registered in :data:`REGISTRY` (``measures/__init__.py``):

- :meth:`Measure.value` — the scalar itself, on the measure's own scale (what the margin S0 is compared with);
- :meth:`Measure.batched_value` — the same for a stack of K configurations (what the batched engine of
  :mod:`ffsr_pin.follow.engine` asks for); by default :meth:`value` row by row, overridden by a measure whose
  formula vectorises over the stacked terms;
- :meth:`Measure.applies_to` — raises :class:`~ffsr_pin.errors.MeasureError`, saying which measure to use
  instead, when the measure is not defined for a robot;
- :meth:`Measure.singular_event` — the smooth scalar whose zero the follower stops at as the DS, and
  :meth:`Measure.batched_singular_event` its batched form;
- :meth:`Measure.margin_q3` — optionally, a closed form of the margin surface S(q1, q2, q3) = S0 (section V),
  and :meth:`Measure.batched_margin_q3` the same over a stack of (q1, q2).

Adding a measure is one file with a :class:`Measure` subclass (``value()`` is enough) plus one line of the
registry; both followers and every command then take it from the registry.

The DS event. Eq (8) is solved with S's adjugate, so the follower's regulariser is r = det S (det(S Sᵀ) for a
wide S, see :func:`ffsr_pin.model.linalg.regularised_inverse`); where r = 0 the end-effector cannot advance along
the path (dσ/dλ = 0). That is the physical DS whatever the measure, so the default event is r. Each measure
says in its docstring why its zeros coincide with r's (det A = det D · det S with D > 0; the manipulability is
√r; the in-plane S of Example 2 is a factor of det S on the paper's arm): reporting a DS where r ≠ 0 would
stop a motion that could continue.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ffsr_pin.errors import MeasureError


class Measure(ABC):
    """One singularity measure (see the module docstring)."""

    name: str = ""
    """The name used in ``singularity.measure``."""
    description: str = ""
    """One line: what the scalar is, with the paper's equation."""

    @abstractmethod
    def value(self, mm, joint_angles: np.ndarray, terms=None) -> float:
        """The measure at ``joint_angles`` [rad]; ``terms`` (:class:`MomentumTerms`) when already computed."""

    def batched_value(self, mm, terms) -> np.ndarray:
        """The measure at each of K configurations (K,): ``terms`` is the engine's stack of momentum terms
        (:class:`~ffsr_pin.follow.engine.rates.BatchTerms`: ``joint_angles`` (K, N), ``S``, ``D``, ``augmented``,
        ...). By default :meth:`value` at each row, from the momentum model's own terms (one Pinocchio pass per
        row); a measure overrides it with its formula over the stacked terms."""
        return np.array([self.value(mm, q) for q in terms.joint_angles], dtype=float).reshape(-1)

    def batched_singular_event(self, mm, terms, damping: float = 0.0) -> np.ndarray:
        """:meth:`singular_event` at each of K configurations (K,) (``terms`` as in :meth:`batched_value`).

        The default event, r of eq (8), is the engine's regulariser, computed once per stack; a measure that
        overrides :meth:`singular_event` gets it row by row unless it overrides this too."""
        if type(self).singular_event is Measure.singular_event:
            return terms.regulariser_value(damping)
        return np.array([self.singular_event(mm.terms(q), damping) for q in terms.joint_angles], dtype=float)

    def applies_to(self, mm) -> None:
        """Raise :class:`MeasureError` when this measure is not defined for ``mm``'s robot and task."""
        return None

    def singular_event(self, terms, damping: float = 0.0) -> float:
        """The scalar whose zero is the DS the follower stops at: r of eq (8) (see the module docstring)."""
        from ffsr_pin.model.linalg import regularised_inverse

        return regularised_inverse(terms.generalized_jacobian, damping)[0]

    def margin_q3(self, mm, q1: float, q2: float, margin: float) -> list[float] | None:
        """Every q3 ∈ (−π, π] [rad] with value(q1, q2, q3) = margin in closed form, or None (solve numerically)."""
        return None

    def batched_margin_q3(self, mm, q1: np.ndarray, q2: np.ndarray, margin: float, terms) -> list:
        """:meth:`margin_q3` at each (q1, q2) of two stacks (K,): K lists of roots [rad] (or None). ``terms``
        maps joint angles (M, N) to their stacked terms (the engine's ``BatchModel.terms``), for a measure whose
        closed form is evaluated on a stack; by default each is solved on its own."""
        return [self.margin_q3(mm, float(a), float(b), margin) for a, b in zip(q1, q2)]


def square_or_refuse(matrix: np.ndarray, measure: str, what: str, dof: int) -> None:
    """A MeasureError unless ``matrix`` is square (the determinant measures need it)."""
    if matrix.shape[0] != matrix.shape[1]:
        raise MeasureError(
            f"the {measure} measure needs a square {what}; this arm has {dof} joints for a {matrix.shape[0]}-row task: "
            "use manipulability"
        )
