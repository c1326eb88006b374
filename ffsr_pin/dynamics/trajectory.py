"""Eqs (8)–(9) integrated in time under the path's time law, and the full free-floating state on a time grid.

With h_CM = 0 the follower's rates are per unit σ and are scaled by σ̇(t); with h_CM ≠ 0 they are per second (the
follower is then timed, and the configuration-space path depends on the timing). The time integration runs span by
span between the path's rest fractions (a polyline's corners), where p′ may jump and the motion is at rest. The
accelerations come from the constraints' derivatives (:func:`~ffsr_pin.dynamics.state.constrained_acceleration`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ffsr_pin.dynamics.state import (
    DEFAULT_SAMPLES,
    TIME_INTEGRATION,
    Trajectory,
    constrained_acceleration,
    ee_position,
    space_model,
)
from ffsr_pin.errors import FfsrError, InputValueError
from ffsr_pin.follow.accurate import PathFollower
from ffsr_pin.model import attitude as att
from ffsr_pin.model.robot import ARM_V, base_linear_velocity
from ffsr_pin.paths import Path as EndEffectorPath
from ffsr_pin.paths.orientation import OrientationProfile


def time_span(path: EndEffectorPath, t: float) -> tuple[float, float]:
    """(σ from, σ to) of the span between rest fractions that time t [s] lies in."""
    law = path.time_law
    k = _span_index(path, t)
    return float(law.rest_fractions[k]), float(law.rest_fractions[k + 1])


def _span_index(path: EndEffectorPath, t: float) -> int:
    law = path.time_law
    return int(np.clip(np.searchsorted(law.knot_times, t, side="right") - 1, 0, law.knot_times.size - 2))


def rates_in_time(
    follower: PathFollower,
    t: float,
    joint_angles: np.ndarray,
    quaternion: np.ndarray,
    span: tuple[float, float] | None = None,
    orientation: OrientationProfile | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """(q̇ [rad/s], ⁰ω0 [rad/s]) of eq (8) at time t under the path's time law.

    With h_CM = 0 the follower's rates are per unit σ and are scaled by σ̇(t); with h_CM ≠ 0 they are per second.
    ``span`` (default: the one t lies in) picks the side of a polyline's corner.
    """
    span = time_span(follower.path, t) if span is None else span
    if follower.timed:
        return follower.rates(t, joint_angles, quaternion, span, orientation)
    law = follower.path.time_law
    qdot, omega = follower.rates(float(law.fraction(t)), joint_angles, quaternion, span, orientation)
    rate = float(law.rate(t))
    return qdot * rate, omega * rate


def rate_derivative(
    follower: PathFollower,
    t: float,
    joint_angles: np.ndarray,
    quaternion: np.ndarray,
    orientation: OrientationProfile | None = None,
) -> np.ndarray:
    """q̈ [rad/s²]: d/dt of the eq-(8) joint rates along the motion, by a directional difference of the smooth
    rate function, with one Richardson step. Used for redundant arms.

    The difference is central (error ∝ δ⁴ after the Richardson step) inside a span between rest points, and
    one-sided within 2δ of the span's ends (error ∝ δ³): the time law is clipped at its rest points, so a central
    difference across one would see the rates stop on one side and give q̈ ≠ 0 where the arm is at rest.
    """
    n = joint_angles.size
    span = time_span(follower.path, t)
    qdot, omega = rates_in_time(follower, t, joint_angles, quaternion, span, orientation)
    ydot = np.concatenate([qdot, att.quaternion_rate(quaternion, omega)])
    y = np.concatenate([joint_angles, quaternion])

    def rate(step: float) -> np.ndarray:  # q̇ at t + step along the tangent of the motion
        stepped_q, stepped_quaternion = np.split(y + step * ydot, [n])
        return rates_in_time(follower, t + step, stepped_q, stepped_quaternion, span, orientation)[0]

    delta = 1e-3 * follower.path.duration
    start, end = time_span_times(follower.path, t)
    if t - delta >= start and t + delta <= end:

        def difference(d: float) -> np.ndarray:
            return (rate(d) - rate(-d)) / (2.0 * d)
    else:
        side = 1.0 if t - start <= end - t else -1.0  # forward at a span's start, backward at its end

        def difference(d: float) -> np.ndarray:
            return side * (-3.0 * qdot + 4.0 * rate(side * d) - rate(2.0 * side * d)) / (2.0 * d)

    return (4.0 * difference(delta / 2.0) - difference(delta)) / 3.0


def time_span_times(path: EndEffectorPath, t: float) -> tuple[float, float]:
    """(start, end) [s] of the span between rest points that time t [s] lies in (see :func:`time_span`)."""
    k = _span_index(path, t)
    return float(path.time_law.knot_times[k]), float(path.time_law.knot_times[k + 1])


@dataclass
class PathState:
    """The free-floating state at one time of a followed path: ``joint_rates`` q̇ [rad/s] and
    ``base_angular_velocity`` ⁰ω0 [rad/s] (eq 8), the Pinocchio ``configuration`` (nq), ``velocity`` and
    ``acceleration`` (nv; free-flyer entries in the base frame)."""

    joint_rates: np.ndarray
    base_angular_velocity: np.ndarray
    configuration: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray

    @property
    def joint_accelerations(self) -> np.ndarray:
        """q̈ [rad/s²]."""
        return self.acceleration[ARM_V].copy()


def path_state(
    follower: PathFollower,
    t: float,
    joint_angles: np.ndarray,
    quaternion: np.ndarray,
    orientation: OrientationProfile | None = None,
    model=None,
    data=None,
) -> PathState:
    """The state at time t [s] of the path followed through (q, attitude): rates of eq (8) under the time law, the
    base position for the CM at the origin, the base linear velocity for zero linear momentum, and the accelerations
    of :func:`constrained_acceleration` (for a redundant arm, q̈ from :func:`rate_derivative`). ``model``, ``data``:
    the gravity-free model (:func:`space_model`) and its data, made when not given."""
    robot = follower.robot
    path = follower.path
    if model is None:
        model = space_model(robot.model)
    data = model.createData() if data is None else data
    joint_angles = np.asarray(joint_angles, dtype=float)
    quaternion = att.normalised(np.asarray(quaternion, dtype=float))
    qdot, omega = rates_in_time(follower, t, joint_angles, quaternion, orientation=orientation)
    q = robot.pinocchio_configuration(
        joint_angles, quaternion, robot.base_position_for_fixed_cm(joint_angles, quaternion)
    )
    v = np.concatenate([np.zeros(3), omega, qdot])
    v[:3] = base_linear_velocity(model, data, q, v)
    ee_rows = [0, 1] if robot.planar else [0, 1, 2]
    ee_acceleration = np.zeros(3)
    ee_acceleration[: path.dimension] = path.acceleration(t)  # r̈_E = p″ σ̇² + p′ σ̈
    redundant = len(ee_rows) + 6 != model.nv
    qddot = rate_derivative(follower, t, joint_angles, quaternion, orientation) if redundant else None
    a = constrained_acceleration(model, data, robot.ee_frame_id, q, v, ee_acceleration, ee_rows, qddot)
    return PathState(qdot, omega, q, v, a)


def plan_trajectory(
    follower: PathFollower,
    joint_angles: np.ndarray,
    quaternion: np.ndarray,
    samples: int = DEFAULT_SAMPLES,
    orientation: OrientationProfile | None = None,
) -> Trajectory:
    """Integrate eqs (8)–(9) in time under the path's time law and build the full free-floating state on a grid.

    The integration runs span by span between the rest fractions' times. ``orientation``: a 6-D task's profile
    (``FollowResult.orientation``; by default anchored at this start state).

    The base position puts the CM at the origin, the base linear velocity gives zero linear momentum, and the
    accelerations come from :func:`constrained_acceleration` (for a redundant arm, q̈ from
    :func:`rate_derivative` and the base's from momentum conservation).
    """
    if samples < 3:
        raise InputValueError(f"the trajectory needs at least 3 time samples, got {samples}", option="samples")
    robot = follower.robot
    model = space_model(robot.model)
    data = model.createData()
    path = follower.path
    law = path.time_law
    n, duration = robot.dof, path.duration
    times = np.linspace(0.0, duration, samples)
    if orientation is None:
        orientation = follower.orientation_profile(np.asarray(joint_angles, dtype=float), quaternion, 0.0)
    span = (0.0, 1.0)

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        quat = att.normalised(y[n:])
        qdot, omega = rates_in_time(follower, t, y[:n], quat, span, orientation)
        return np.concatenate([qdot, att.quaternion_rate(quat, omega)])

    y = np.concatenate([np.asarray(joint_angles, dtype=float), att.normalised(np.asarray(quaternion, dtype=float))])
    columns = []
    knot_times = law.knot_times
    for k in range(knot_times.size - 1):  # ``rhs`` reads the current span
        span = (float(law.rest_fractions[k]), float(law.rest_fractions[k + 1]))
        t0, t1 = float(knot_times[k]), float(knot_times[k + 1])
        inside = times[(times >= t0) & ((times < t1) | (k == knot_times.size - 2))]
        sol = solve_ivp(rhs, (t0, t1), y, dense_output=True, **TIME_INTEGRATION)
        if sol.status != 0:
            raise FfsrError(f"time integration of eqs (8)-(9) failed: {sol.message}")
        if inside.size:
            columns.append(sol.sol(inside))
        y = sol.y[:, -1]
    states = np.concatenate(columns, axis=1)

    K = samples
    qs, quats = states[:n].T.copy(), states[n:].T.copy()
    quats /= np.linalg.norm(quats, axis=1)[:, None]
    qdots, omegas = np.empty((K, n)), np.empty((K, 3))
    configurations, velocities, accelerations = (
        np.empty((K, model.nq)),
        np.empty((K, model.nv)),
        np.empty((K, model.nv)),
    )
    ee = np.empty((K, 3))
    for k, t in enumerate(times):
        state = path_state(follower, t, qs[k], quats[k], orientation, model, data)
        qdots[k], omegas[k] = state.joint_rates, state.base_angular_velocity
        configurations[k], velocities[k], accelerations[k] = state.configuration, state.velocity, state.acceleration
        ee[k] = ee_position(model, data, robot.ee_frame_id, state.configuration)
    return Trajectory(
        times=times,
        fractions=law.fraction(times),
        joint_angles=qs,
        joint_rates=qdots,
        joint_accelerations=accelerations[:, ARM_V].copy(),
        quaternions=quats,
        base_angular_velocity=omegas,
        ee=ee,
        configurations=configurations,
        velocities=velocities,
        accelerations=accelerations,
    )
