"""The forward-dynamics replay: ``pin.aba`` driven by a motion's joint torques, with no base wrench.

From the trajectory's initial state, ``pin.aba`` integrates the free-floating forward dynamics under the RNEA joint
torques, interpolated in time by cubic splines (one per phase of a timeline). The replayed end-effector is compared
with the path, and the linear and angular momentum with their values 0 and h_CM: an independent check of eq (3),
since nothing of the planned motion but its first state and its torques goes in.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from ffsr_pin.dynamics.state import TIME_INTEGRATION, Trajectory, ee_position
from ffsr_pin.errors import FfsrError
from ffsr_pin.model import attitude as att
from ffsr_pin.model.robot import ARM_Q, ARM_V
from ffsr_pin.paths import Path as EndEffectorPath

REPLAY_TOLERANCE = 1e-3
"""[m] The largest distance of the replayed end-effector from the path for which a run is admissible: a motion
whose own replay leaves the path by more does not fly (the path follower's own on-path tolerance, 1 mm)."""
REPLAY_EVALUATIONS = 100_000
"""ABA evaluations one phase of the replay may take (a replay takes 1,000–3,000): a replay whose step size
collapses is stopped there, with one line, instead of running on."""


@dataclass
class ReplayResult:
    """Forward dynamics (``pin.aba``) driven by the interpolated torques, sampled at the trajectory's times.

    ``max_path_error`` [m]: largest distance of the replayed end-effector from the segment A→B;
    ``max_tracking_error`` [m]: from the planned end-effector position at the same time;
    ``linear_momentum_drift`` [N s] and ``angular_momentum_drift`` [N m s]: largest |p − 0| and |h − h_CM|.
    """

    times: np.ndarray
    configurations: np.ndarray
    velocities: np.ndarray
    ee: np.ndarray
    max_path_error: float
    max_tracking_error: float
    final_joint_error: float
    linear_momentum_drift: float
    angular_momentum_drift: float


def path_distance(path: EndEffectorPath, points: np.ndarray) -> np.ndarray:
    """Distance [m] of each point (K×3) from the path (for a planar path, also off the start's plane)."""
    d = path.dimension
    distance = path.distance(points[:, :d])
    if d == 2:
        distance = np.hypot(distance, points[:, 2] - points[0, 2])
    return distance


def replay_holds(max_path_error: float) -> bool:
    """The replay stays within :data:`REPLAY_TOLERANCE` [m] of the path (a NaN error does not)."""
    return bool(max_path_error <= REPLAY_TOLERANCE)


class _ReplayTooLong(Exception):
    """Raised inside the replay's right-hand side once a phase has used :data:`REPLAY_EVALUATIONS`."""


def replay(
    model: pin.Model,
    robot,
    path,
    trajectory: Trajectory,
    torques: np.ndarray,
    h_cm: np.ndarray,
    on_path: np.ndarray | None = None,
    breaks: tuple[int, ...] = (),
) -> ReplayResult:
    """Integrate ``pin.aba`` from the trajectory's initial state under the joint torques (cubic splines in t).

    ``on_path``: a boolean mask of the samples at which the end-effector should be on ``path`` (default all);
    ``max_path_error`` [m] is measured there only (a manoeuvre before the path leaves it on purpose).
    ``breaks``: indices of samples where one phase ends and the next begins (a mission's join): each phase has its
    own spline and integration, since one spline through samples spaced 12.5 s apart then 0.0125 s apart overshoots
    the slow phase's torques a hundredfold next to the join.
    """
    data = model.createData()
    nq, nv = model.nq, model.nv
    tau = np.zeros(nv)
    times = trajectory.times

    calls = [0]

    def rhs(t: float, x: np.ndarray, spline: CubicSpline) -> np.ndarray:
        calls[0] += 1
        if calls[0] > REPLAY_EVALUATIONS:
            raise _ReplayTooLong()
        q, v = x[:nq].copy(), x[nq:]
        q[3:7] /= np.linalg.norm(q[3:7])
        tau[ARM_V] = spline(t)
        out = np.empty_like(x)
        out[:3] = att.rotation_matrix(q[3:7]) @ v[:3]
        out[3:7] = att.quaternion_rate(q[3:7], v[3:6])
        out[:nq][ARM_Q] = v[ARM_V]  # q̇ of the joints (x holds q then v)
        out[nq:] = pin.aba(model, data, q, v, tau)
        return out

    states = [np.concatenate([trajectory.configurations[0], trajectory.velocities[0]])[:, None]]
    edges = [0, *sorted(int(b) for b in breaks if 0 < b < times.size - 1), times.size - 1]
    for first, last in zip(edges[:-1], edges[1:]):
        piece = slice(first, last + 1)
        local = (
            times[piece] - times[first]
        )  # each phase in its own time: a short one after a long one keeps its resolution
        spline = CubicSpline(local, torques[piece], axis=0)
        calls[0] = 0
        try:
            sol = solve_ivp(rhs, (0.0, local[-1]), states[-1][:, -1], t_eval=local, args=(spline,), **TIME_INTEGRATION)
        except _ReplayTooLong:
            sol = None
        if sol is None or sol.status != 0:
            why = f"more than {REPLAY_EVALUATIONS} ABA evaluations" if sol is None else sol.message
            raise FfsrError(
                f"the forward-dynamics replay of the motion from t = {times[first]:.4g} s to {times[last]:.4g} s failed "
                f"({why}); give a duration nearer the path's"
            )
        states.append(sol.y[:, 1:])
    y = np.concatenate(states, axis=1)
    qs, vs = y[:nq].T.copy(), y[nq:].T.copy()
    qs[:, 3:7] /= np.linalg.norm(qs[:, 3:7], axis=1)[:, None]
    ee = np.array([ee_position(model, data, robot.ee_frame_id, q) for q in qs])
    linear_drift = angular_drift = 0.0
    for q, v in zip(qs, vs):
        momentum = pin.computeCentroidalMomentum(model, data, q, v)
        linear_drift = max(linear_drift, float(np.linalg.norm(momentum.linear)))
        angular_drift = max(angular_drift, float(np.linalg.norm(momentum.angular - h_cm)))
    return ReplayResult(
        times=times,
        configurations=qs,
        velocities=vs,
        ee=ee,
        max_path_error=float(np.max(path_distance(path, ee if on_path is None else ee[on_path]))),
        max_tracking_error=float(np.max(np.linalg.norm(ee - trajectory.ee, axis=1))),
        final_joint_error=float(np.max(np.abs(qs[-1, ARM_Q] - trajectory.configurations[-1, ARM_Q]))),
        linear_momentum_drift=linear_drift,
        angular_momentum_drift=angular_drift,
    )
