"""Section V, step 2's screen: the tangency condition (eq 36) around one circle of base attitudes, in one batch.

At fixed joint angles q the attitudes that put R0 p(q) on the path's line at a point x (eqs 28–29) are one circle,
R0 = Rot(x̂, ψ) R_min (:func:`ffsr_pin.planners.spatial.tangent_attitudes`). The method brackets the roots of
cos(∇S, q̇) in ψ on a grid over the whole circle; this module evaluates that grid at once.
"""

from __future__ import annotations

import numpy as np

from ffsr_pin.follow.engine.rates import BatchModel


def circle_model(follower) -> BatchModel | None:
    """The stacked eq (8) of :func:`circle_cosines`, or None where the engine's rates are not the follower's (a
    null-space climb, a pose task): the grid is then evaluated point by point."""
    if follower.climb is not None or follower.mm.orientation_task:
        return None
    return BatchModel(follower.mm, follower.damping)


def circle_cosines(follower, batch, joint_angles, gradient, parameter, axis, base, psis) -> np.ndarray:
    """cos(∇S, q̇) at the attitudes Rot(x̂, ψ) R_min of the circle for each ψ of ``psis``, at the fixed q: eq (8)
    stacked over the attitudes as the batched engine stacks it (:class:`~ffsr_pin.follow.engine.rates.BatchModel`,
    checked against the follower's rates by the engine's tests), in place of a follower call per ψ. Only the
    signs of neighbouring values and their jumps are read off it (the brackets): Brent's method refines each root
    on the follower's own :func:`~ffsr_pin.planners.spatial.tangent_attitudes` cosine, and round-off does not change a sign that is not 0 to
    the last digit. With q̇ = r·q̇ / r, the cosine is sign(r) ∇S · (r·q̇) / (|∇S| |r·q̇|)."""
    half = 0.5 * np.asarray(psis, dtype=float)
    e_a, n_a = np.sin(half)[:, None] * axis, np.cos(half)  # exp(ψ x̂ / 2) ⊗ R_min, each ψ
    e_b, n_b = base[:3], base[3]
    quaternions = np.column_stack([n_a[:, None] * e_b + n_b * e_a + np.cross(e_a, e_b), n_a * n_b - e_a @ e_b])
    count = quaternions.shape[0]
    terms = batch.terms(np.tile(joint_angles, (count, 1)))
    velocity = np.tile(follower.ee_motion(parameter)[0], (count, 1))
    r, r_qdot, _ = batch.scaled_rates(terms, quaternions, follower.h_cm, velocity)
    return np.sign(r) * (r_qdot @ gradient) / (np.linalg.norm(gradient) * np.linalg.norm(r_qdot, axis=1))
