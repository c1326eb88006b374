"""Forward-dynamics replay (``pin.aba``) on a model with any number of free-flyers: the stack, or chaser and target.

The planned torques are applied open loop, interpolated in time by a cubic spline through the plan's samples
(as ``ffsr torques`` replays), from the plan's first state; nothing steers the motion back. What the replay ends
where the plan does is the check that the torques make the motion (eq 3). The configuration's time derivative is
taken joint by joint: a free-flyer's position moves at R v (its velocity is in its own frame) and its quaternion by
eq (9) (:func:`ffsr_pin.model.attitude.quaternion_rate`); a revolute joint's angle at its rate.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from ffsr_pin.analysis.dynamics import TIME_INTEGRATION
from ffsr_pin.errors import FfsrError
from ffsr_pin.model import attitude as att


def free_flyers(model: pin.Model) -> list[tuple[int, int]]:
    """(idx_q, idx_v) of every free-flyer joint of ``model``."""
    return [
        (model.idx_qs[j], model.idx_vs[j])
        for j in range(1, model.njoints)
        if model.joints[j].shortname() == "JointModelFreeFlyer"
    ]


def configuration_rate(model: pin.Model, q: np.ndarray, v: np.ndarray, flyers: list[tuple[int, int]]) -> np.ndarray:
    """dq/dt (nq) of the coordinates q at velocity v; every joint but the ``flyers`` has nq = nv = 1."""
    rate = np.empty(model.nq)
    mask = np.ones(model.nq, dtype=bool)
    for iq, iv in flyers:
        quaternion = q[iq + 3 : iq + 7]
        rate[iq : iq + 3] = att.rotation_matrix(quaternion) @ v[iv : iv + 3]
        rate[iq + 3 : iq + 7] = att.quaternion_rate(quaternion, v[iv + 3 : iv + 6])
        mask[iq : iq + 7] = False
    free_v = np.ones(model.nv, dtype=bool)
    for _, iv in flyers:
        free_v[iv : iv + 6] = False
    rate[mask] = v[free_v]
    return rate


def aba_replay(
    model: pin.Model,
    q0: np.ndarray,
    v0: np.ndarray,
    times: np.ndarray,
    torques: np.ndarray,
    actuated: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Integrate ``pin.aba`` from (q0, v0) under ``torques`` (K × len(actuated), on the velocity indices
    ``actuated``) splined in ``times`` (K); returns the configurations (K×nq) and velocities (K×nv) at ``times``."""
    data = model.createData()
    flyers = free_flyers(model)
    nq = model.nq
    spline = CubicSpline(times - times[0], torques, axis=0)
    tau = np.zeros(model.nv)

    def rhs(t: float, x: np.ndarray) -> np.ndarray:
        q, v = x[:nq].copy(), x[nq:]
        for iq, _ in flyers:
            q[iq + 3 : iq + 7] /= np.linalg.norm(q[iq + 3 : iq + 7])
        tau[actuated] = spline(t)
        return np.concatenate([configuration_rate(model, q, v, flyers), pin.aba(model, data, q, v, tau)])

    local = times - times[0]
    solution = solve_ivp(rhs, (0.0, local[-1]), np.concatenate([q0, v0]), t_eval=local, **TIME_INTEGRATION)
    if solution.status != 0:
        raise FfsrError(f"the forward-dynamics replay failed ({solution.message})")
    qs, vs = solution.y[:nq].T.copy(), solution.y[nq:].T.copy()
    for iq, _ in flyers:
        qs[:, iq + 3 : iq + 7] /= np.linalg.norm(qs[:, iq + 3 : iq + 7], axis=1)[:, None]
    return qs, vs


__all__ = ["aba_replay", "configuration_rate", "free_flyers"]
