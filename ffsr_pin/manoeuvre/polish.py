"""The polish of a manoeuvre that meets the tolerance: Gauss–Newton steps at the accurate tolerances.

The search's least squares run on the fixed-step integrator (:mod:`~ffsr_pin.manoeuvre.batched_attitude`); the
reported attitude comes from the accurate one (:func:`~ffsr_pin.manoeuvre.attitude.integrate_attitude`). The polish
closes the gap: minimum-norm Gauss–Newton steps c ← c − J⁺ e with e from the accurate integrator and J the exact
Jacobian of the fixed-step one (:mod:`~ffsr_pin.manoeuvre.sensitivity`), holding the active limits to first order.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.manoeuvre.candidates import LIMIT_BUFFER, POINTING_BUFFER_DEG, Candidates
from ffsr_pin.manoeuvre.sensitivity import Gradients

if TYPE_CHECKING:
    from ffsr_pin.manoeuvre.search import Search

POLISH_GOAL = 1e-9
"""Attitude error [rad] the polish aims at, at the accurate tolerances."""
POLISH_RCOND = 1e-6
"""Relative cut-off of the singular values in the polish's pseudo-inverse."""
POLISH_MAX_STEP = 0.5
"""[rad] The largest change of a coefficient in one polish step (a polish starts within the tolerance)."""
POLISH_HALVINGS = 3
"""Halvings of a polish step that leaves a limit or does not lower the error."""
POLISH_ITERATIONS = 4
"""Gauss–Newton steps of the polish at most."""


def active_rows(found: Candidates, gradients: Gradients) -> np.ndarray:
    """The exact gradients (rows × unknowns) of the pointing margins [deg] and joint-limit gaps [rad] within their
    buffers at the candidate (row 0 of ``found``), each at its worst sample."""
    rows = []
    for cone in range(found.margins.shape[-1]):
        k = int(np.argmin(found.margins[0, :, cone]))
        if found.margins[0, k, cone] < POINTING_BUFFER_DEG:
            rows.append(gradients.margins[k, cone])
    for joint in np.flatnonzero(found.gap[0] > -LIMIT_BUFFER):
        rows.append(gradients.gap[joint])
    return np.array(rows).reshape(-1, gradients.error.shape[1])


def polish(search: Search, c: np.ndarray, duration: float, err: float) -> tuple[np.ndarray, float, float]:
    """Gauss–Newton minimum-norm steps, c ← c − J⁺ e, without the regulariser, until the attitude error at the
    accurate tolerances is about :data:`POLISH_GOAL`: e by the accurate integrator, J the exact derivative of the
    fixed-step one (:meth:`Search.gradients`; the two integrators differ by far less than a step). A cone margin or joint angle within its
    buffer of its limit is held where it is to first order (its gradient row, right-hand side 0, joins J). A step that leaves the joint limits or
    the cones, or does not lower the error, is halved up to :data:`POLISH_HALVINGS` times, then ends it, keeping
    the last good c."""
    c = c.ravel().copy()
    count = c.size // search.q_from.size
    for _ in range(POLISH_ITERATIONS):
        if err <= POLISH_GOAL:
            break
        e0 = search.attitude_residual(c, duration)
        found, grad = search.gradients(c, duration)
        J = grad.error
        held = active_rows(found, grad)
        # rcond: a held margin that only the end attitude sets (a cone near the target) is collinear with J; its
        # tiny singular value would give a step of 1e7 rad, whose integration alone takes half a minute
        step = np.linalg.pinv(np.vstack([J, held]), rcond=POLISH_RCOND) @ np.concatenate([e0, np.zeros(held.shape[0])])
        largest = float(np.max(np.abs(step)))
        if largest > POLISH_MAX_STEP:
            step *= POLISH_MAX_STEP / largest
        for _ in range(POLISH_HALVINGS + 1):
            trial = c - step
            trial_err, trial_excess = search.error(trial, duration)
            if trial_excess == 0.0 and trial_err < err:
                break
            step = 0.5 * step
        else:
            break
        c, err = trial, trial_err
    search.say(f"polished at the accurate tolerances: attitude error {np.degrees(err):.3g}°")
    return c.reshape(search.q_from.size, count), err, 0.0
