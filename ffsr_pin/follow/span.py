"""One span of a follow: scipy's ``solve_ivp`` from a state to the span's end, sampled along its dense output.

The follower (:mod:`ffsr_pin.follow.accurate`) integrates span by span between the path's rest fractions; each
span's samples are every integrator step's ends plus ``substeps`` − 1 interior points of its dense output (so that
min |measure| is not missed between steps), cut at the first event that ended it, or at an event that fell through
zero inside a step (:mod:`ffsr_pin.follow.interior`).
"""

from __future__ import annotations

import numpy as np

from ffsr_pin.errors import FfsrError
from ffsr_pin.follow.interior import stop_at_interior_fall


def integrate_span(
    rhs, events, y0: np.ndarray, p_target: float, max_steps_hint: float, tolerances: dict, substeps: int
) -> tuple[np.ndarray, int | None]:
    """One span: the samples (columns of (p, q, ε, n)) and the index of the event that ended it (None: none)."""
    # λ needed is about |Δp| where the path is clear; give room for the slow-down near a DS.
    from scipy.integrate import solve_ivp  # here, not at the top: a command that builds no follow (info) skips scipy

    span = abs(p_target - y0[0])
    if span == 0.0:
        return y0[:, None], 0  # already at the target end
    sol = solve_ivp(rhs, (0.0, span * max_steps_hint), y0, events=events, dense_output=True, **tolerances)
    if sol.status == -1:
        raise FfsrError(
            f"the integration failed ({sol.message}); check that the path is within reach and that momentum "
            "and path.duration are sensible"
        )
    fired = [(ev[0], i) for i, ev in enumerate(sol.t_events) if ev.size]
    status_event = min(fired)[1] if fired else None  # the earliest event ended the integration
    lam_end = sol.t_events[status_event][0] if status_event is not None else sol.t[-1]
    knots = np.append(sol.t[sol.t < lam_end], lam_end)
    lam = np.concatenate(
        [np.linspace(a, b, substeps, endpoint=False) for a, b in zip(knots[:-1], knots[1:])] + [[lam_end]]
    )
    sol_y = sol.sol(lam)
    if status_event is not None:
        sol_y[:, -1] = sol.y_events[status_event][0]
    return stop_at_interior_fall(events, sol.sol, lam, sol_y, status_event)
