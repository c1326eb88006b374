"""Terminal events that fall through zero and back inside one integrator step.

scipy's ``solve_ivp`` looks for an event's sign change between its steps' ends only, so an event function that dips
below zero and comes back within one step (the measure dipping under the margin |S0| between two accepted steps) is
not seen, and the integration goes on. The follower samples every step at a few points of its dense output anyway
(for min |measure|). :func:`first_interior_fall` evaluates an event marked ``between_steps`` at those samples and,
at its first fall below zero (:func:`stop_at_interior_fall`), locates the root on the dense output with Brent's method (``scipy.optimize.brentq``),
between the last sample above zero and the first below, as the batched engine does at its own samples.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

Event = Callable[[float, np.ndarray], float]


def first_interior_fall(
    event: Event, dense: Callable[[float], np.ndarray], lam: np.ndarray, ys: np.ndarray
) -> tuple[float, np.ndarray] | None:
    """The first (λ, y) at which ``event`` falls through zero among the samples ``ys`` (columns) at ``lam``.

    None when it stays at or above zero at every sample, or is below zero already at the first (the caller's
    start check owns that case).
    """
    values = np.array([event(float(t), y) for t, y in zip(lam, ys.T)])
    below = np.flatnonzero(values < 0.0)
    if below.size == 0 or below[0] == 0:
        return None
    k = int(below[0])
    from scipy.optimize import brentq  # here, not at the top: a command that builds no follow (info) skips scipy

    root = float(brentq(lambda t: event(t, dense(t)), lam[k - 1], lam[k], xtol=1e-14 * max(1.0, abs(lam[k]))))
    return root, dense(root)


def stop_at_interior_fall(
    events: list[Event], dense: Callable[[float], np.ndarray], lam: np.ndarray, ys: np.ndarray, status: int | None
) -> tuple[np.ndarray, int | None]:
    """The samples ``ys`` cut at the first interior fall of an event marked ``between_steps``, and the index of the
    event that ended them (``status`` when none fell inside a step)."""
    for index, event in enumerate(events):
        if not getattr(event, "between_steps", False):
            continue
        fall = first_interior_fall(event, dense, lam, ys)
        if fall is not None:
            keep = lam < fall[0]
            lam, ys, status = (
                np.append(lam[keep], fall[0]),
                np.concatenate([ys[:, keep], fall[1][:, None]], axis=1),
                index,
            )
    return ys, status
