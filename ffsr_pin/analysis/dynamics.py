"""Joint torques along a followed motion (paper eq 3) and their forward-dynamics replay.

Once eqs (8)–(9) have given the joint angles q(t) and the attitude (ε, n)(t) under the path's time law (eq 31),
eq (3) gives the torques that make the motion happen:

    H(q) q̈ + c_h(ε, n, q, q̇, h_CM) = τ                                                      (3)

Here they are computed twice, on Pinocchio's free-floating model (free-flyer root, gravity off):

1. **Inverse dynamics (RNEA)** of the full N + 6 system with the base motion that momentum conservation
   imposes. Its six base components are the wrench the free-floating base would need; it must be ≈ 0.
2. **The reduced form of eq (3).** With the CRBA blocks M = [[M_bb, M_bq], [M_qb, M_qq]] and the
   nonlinear effects c = [c_b; c_q] (Coriolis and centrifugal terms of the full state, in which the base
   velocity follows from q̇ and h_CM), a zero base wrench gives

       H = M_qq − M_qb M_bb⁻¹ M_bq,     c_h = c_q − M_qb M_bb⁻¹ c_b.

The trajectory's accelerations are not differences of samples. The velocity is fixed by the constraints of
the motion, the momentum (eq 1, with the CM fixed) and the end-effector velocity (eq 2) along the path:

    A_g(q) v = [0; h_CM],     J_E(q) v = ṙ_E(t) = p′(σ) σ̇(t)

(A_g the centroidal momentum map, about the CM with inertial axes; J_E the end-effector's linear Jacobian).
Their time derivatives give the accelerations exactly, which are the analytic derivatives of the eq-(8) rates:

    A_g a + Ȧ_g v = 0,     J_E a + J̇_E v = r̈_E(t) = p″(σ) σ̇² + p′(σ) σ̈     (``Path.acceleration``).

The time integration runs span by span between the path's rest fractions (a polyline's corners), where p′
may jump and the motion is at rest.

**Replay.** From the same initial state, ``pin.aba`` integrates the free-floating forward dynamics under the
RNEA joint torques, interpolated in time by cubic splines, and with no base wrench. The replayed end-effector
is compared with the path, and the linear and angular momentum with their values 0 and h_CM.

Non-zero angular momentum h_CM (the configuration's ``momentum``) is honoured throughout: the follower then
integrates in time, and the configuration-space path depends on the timing.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TextIO

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from ffsr_pin.errors import DynamicSingularityError, FfsrError, InputValueError
from ffsr_pin.follow.accurate import FollowResult, PathFollower
from ffsr_pin.model import attitude as att
from ffsr_pin.model.robot import ARM_Q, ARM_V, BASE_V
from ffsr_pin.paths import Path as EndEffectorPath
from ffsr_pin.paths.orientation import OrientationProfile

TIME_INTEGRATION = dict(method="DOP853", rtol=1e-12, atol=1e-13)
"""Tolerances of the time integration of eqs (8)–(9) on the torque grid and of the replay."""

REPLAY_EVALUATIONS = 100_000
"""ABA evaluations one phase of the replay may take (a replay takes 1,000–3,000): a replay whose step size
collapses is stopped there, with one line, instead of running on."""
DEFAULT_SAMPLES = 801
"""Time samples of the trajectory (and knots of the torque splines) when none is asked for."""


@dataclass
class Trajectory:
    """The planned motion on a time grid (K samples), for Pinocchio's free-floating model.

    ``times`` [s], ``fractions`` σ(t); ``joint_angles`` q [rad], ``joint_rates`` q̇ [rad/s],
    ``joint_accelerations`` q̈ [rad/s²] (K×N); ``quaternions`` [e1, e2, e3, n] (K×4); ``base_angular_velocity``
    ⁰ω0 [rad/s] in the base frame (K×3); ``ee`` [m], the end-effector relative to the CM (K×3, inertial).
    ``configurations`` (K×nq), ``velocities`` and ``accelerations`` (K×nv) are the full Pinocchio state
    (free-flyer velocities in the base frame: v[0:3] linear, v[3:6] angular).
    """

    times: np.ndarray
    fractions: np.ndarray
    joint_angles: np.ndarray
    joint_rates: np.ndarray
    joint_accelerations: np.ndarray
    quaternions: np.ndarray
    base_angular_velocity: np.ndarray
    ee: np.ndarray
    configurations: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray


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


@dataclass
class TorqueResult:
    """Joint torques of eq (3) along a followed motion, their checks, and the replay.

    ``torques`` τ [N m] (K×N, from RNEA); ``base_wrench`` (K×6, [N] and [N m], the base components of RNEA);
    ``reduced_torques`` from H q̈ + c_h. Momentum scales: ``linear_momentum_scale`` [N s] is the largest sum
    over the bodies of m_i |v_i| along the motion, ``angular_momentum_scale`` [N m s] the largest sum of the
    bodies' |h_i| about the CM (at least |h_CM|): the size of the terms that must cancel.
    """

    trajectory: Trajectory
    torques: np.ndarray
    base_wrench: np.ndarray
    reduced_torques: np.ndarray
    h_cm: np.ndarray
    duration: float
    follow: FollowResult
    linear_momentum_scale: float
    angular_momentum_scale: float
    planned_linear_momentum_drift: float
    planned_angular_momentum_drift: float
    path_error_max: float = 0.0
    replay: ReplayResult | None = None
    planar: bool = False
    joint_names: list[str] = field(default_factory=list)

    @property
    def max_abs_torque(self) -> np.ndarray:
        """Largest |τ_i| [N m] of each joint over the motion."""
        return np.max(np.abs(self.torques), axis=0)

    @property
    def base_wrench_max(self) -> float:
        """Largest |component| of the base force [N] or moment [N m] that RNEA asks of the free base."""
        return float(np.max(np.abs(self.base_wrench)))

    @property
    def reduced_form_difference(self) -> float:
        """Largest |τ_RNEA − (H q̈ + c_h)| [N m]."""
        return float(np.max(np.abs(self.torques - self.reduced_torques)))

    def to_json(self, trajectory: bool = True) -> dict:
        tr = self.trajectory
        out = {
            "duration": self.duration,
            "samples": int(tr.times.size),
            "momentum": [float(x) for x in self.h_cm],
            "admissible": self.follow.admissible,
            "min_abs_measure": self.follow.min_abs_measure,
            "max_abs_torque": [float(x) for x in self.max_abs_torque],
            "base_wrench_max": self.base_wrench_max,
            "reduced_form_difference": self.reduced_form_difference,
            "linear_momentum_scale": self.linear_momentum_scale,
            "angular_momentum_scale": self.angular_momentum_scale,
            "planned_linear_momentum_drift": self.planned_linear_momentum_drift,
            "planned_angular_momentum_drift": self.planned_angular_momentum_drift,
            "path_error_max": self.path_error_max,
        }
        if self.replay is not None:
            out.update(
                replay_max_error=self.replay.max_path_error,
                replay_max_tracking_error=self.replay.max_tracking_error,
                replay_final_joint_error=self.replay.final_joint_error,
                replay_linear_momentum_drift=self.replay.linear_momentum_drift,
                replay_angular_momentum_drift=self.replay.angular_momentum_drift,
            )
        else:
            out["replay_max_error"] = None
        out["start"] = self.follow.start.to_json()
        out["end"] = self.follow.end.to_json()
        if trajectory:
            out["trajectory"] = {
                "time": tr.times.tolist(),
                "q": tr.joint_angles.tolist(),
                "qdot": tr.joint_rates.tolist(),
                "qddot": tr.joint_accelerations.tolist(),
                "quaternion": tr.quaternions.tolist(),
                "omega0": tr.base_angular_velocity.tolist(),
                "tau": self.torques.tolist(),
                "ee": tr.ee.tolist(),
            }
        return out

    def write_csv(self, stream: TextIO, extra: dict[str, Sequence] | None = None) -> None:
        """The whole trajectory as CSV on a text stream: time, q, q̇, q̈, quaternion, ⁰ω0, τ, end-effector
        position, one row per sample (the CLI gives the stream of an atomically written file); ``extra``: more
        columns (name → one value per sample, written as text), appended on the right.
        """
        tr = self.trajectory
        n = tr.joint_angles.shape[1]
        header = (
            ["time_s"]
            + [f"q{i + 1}_rad" for i in range(n)]
            + [f"qdot{i + 1}_rad_s" for i in range(n)]
            + [f"qddot{i + 1}_rad_s2" for i in range(n)]
            + ["e1", "e2", "e3", "n"]
            + ["omega0_x_rad_s", "omega0_y_rad_s", "omega0_z_rad_s"]
            + [f"tau{i + 1}_Nm" for i in range(n)]
            + ["ee_x_m", "ee_y_m", "ee_z_m"]
        )
        extra = extra or {}
        header += list(extra)
        rows = np.column_stack(
            [
                tr.times,
                tr.joint_angles,
                tr.joint_rates,
                tr.joint_accelerations,
                tr.quaternions,
                tr.base_angular_velocity,
                self.torques,
                tr.ee,
            ]
        )
        writer = csv.writer(stream)
        writer.writerow(header)
        for k, row in enumerate(rows):
            writer.writerow([repr(float(x)) for x in row] + [str(column[k]) for column in extra.values()])


# -- the free-floating model ------------------------------------------------------------------------------------


def space_model(model: pin.Model) -> pin.Model:
    """A copy of the model with gravity off (no external forces act on a free-floating system)."""
    copy = pin.Model(model)
    copy.gravity = pin.Motion.Zero()
    return copy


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


def _base_linear_velocity(model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """v0 [m/s] (base frame) from zero linear momentum, given the angular and joint entries of v."""
    Ag = pin.computeCentroidalMap(model, data, q)
    return -np.linalg.solve(Ag[:3, :3], Ag[:3, 3:] @ v[3:])


def constrained_acceleration(
    model: pin.Model,
    data: pin.Data,
    ee_frame_id: int,
    q: np.ndarray,
    v: np.ndarray,
    ee_acceleration: np.ndarray,
    ee_rows: list[int],
    joint_accelerations: np.ndarray | None = None,
) -> np.ndarray:
    """a = dv/dt from A_g a + Ȧ_g v = 0 (momentum conserved) and J_E a + J̇_E v = r̈_E (path followed).

    When the task rows and momentum rows do not fix a (a redundant arm, whose rates are the minimum-norm solution
    of eq 8), give ``joint_accelerations`` q̈; the base part then follows from momentum conservation alone.
    """
    nv = model.nv
    pin.computeCentroidalMapTimeVariation(model, data, q, v)
    Ag, dAg = data.Ag.copy(), data.dAg.copy()
    if joint_accelerations is not None:
        a = np.empty(nv)
        a[ARM_V] = joint_accelerations
        a[BASE_V] = np.linalg.solve(Ag[:, BASE_V], -dAg @ v - Ag[:, ARM_V] @ joint_accelerations)
        return a
    pin.forwardKinematics(model, data, q, v, np.zeros(nv))
    pin.updateFramePlacements(model, data)
    J = pin.computeFrameJacobian(model, data, q, ee_frame_id, pin.LOCAL_WORLD_ALIGNED)[:3]
    drift = pin.getFrameClassicalAcceleration(model, data, ee_frame_id, pin.LOCAL_WORLD_ALIGNED).linear
    lhs = np.vstack([Ag, J[ee_rows]])
    rhs = np.concatenate([-dAg @ v, (ee_acceleration - drift)[ee_rows]])
    return np.linalg.solve(lhs, rhs)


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


def _ee_position(model: pin.Model, data: pin.Data, ee_frame_id: int, q: np.ndarray) -> np.ndarray:
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacement(model, data, ee_frame_id)
    return data.oMf[ee_frame_id].translation.copy()


def body_momentum_sums(model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray) -> tuple[float, float]:
    """(Σ m_i |v_i| [N s], Σ |h_i| [N m s]): the bodies' linear momenta and angular momenta about the origin."""
    pin.forwardKinematics(model, data, q, v)
    linear = angular = 0.0
    for i in range(1, model.njoints):
        momentum = data.oMi[i].act(model.inertias[i] * data.v[i])
        linear += float(np.linalg.norm(momentum.linear))
        angular += float(np.linalg.norm(momentum.angular))
    return linear, angular


# -- the planned trajectory -------------------------------------------------------------------------------------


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

    ee_rows = [0, 1] if robot.planar else [0, 1, 2]
    redundant = len(ee_rows) + 6 != model.nv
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
        qdots[k], omegas[k] = rates_in_time(follower, t, qs[k], quats[k], orientation=orientation)
        q = robot.pinocchio_configuration(qs[k], quats[k], robot.base_position_for_fixed_cm(qs[k], quats[k]))
        v = np.concatenate([np.zeros(3), omegas[k], qdots[k]])
        v[:3] = _base_linear_velocity(model, data, q, v)
        ee_acceleration = np.zeros(3)
        ee_acceleration[: path.dimension] = path.acceleration(t)  # r̈_E = p″ σ̇² + p′ σ̈
        qddot = rate_derivative(follower, t, qs[k], quats[k], orientation) if redundant else None
        accelerations[k] = constrained_acceleration(
            model, data, robot.ee_frame_id, q, v, ee_acceleration, ee_rows, qddot
        )
        configurations[k], velocities[k] = q, v
        ee[k] = _ee_position(model, data, robot.ee_frame_id, q)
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


# -- eq (3) -------------------------------------------------------------------------------------------------------


def inverse_dynamics(model: pin.Model, trajectory: Trajectory) -> np.ndarray:
    """RNEA on the free-floating model: the generalized forces (K×nv); [:, :6] is the base wrench."""
    data = model.createData()
    return np.array(
        [
            pin.rnea(model, data, q, v, a).copy()
            for q, v, a in zip(trajectory.configurations, trajectory.velocities, trajectory.accelerations)
        ]
    )


def reduced_dynamics(
    model: pin.Model, q: np.ndarray, v: np.ndarray, data: pin.Data | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """H(q) and c_h of eq (3) from the CRBA blocks and the nonlinear effects of the full state (q, v)."""
    data = data or model.createData()
    M = pin.crba(model, data, q).copy()
    M = np.triu(M) + np.triu(M, 1).T
    c = pin.nonLinearEffects(model, data, q, v).copy()
    M_bb, M_bq, M_qb, M_qq = M[BASE_V, BASE_V], M[BASE_V, ARM_V], M[ARM_V, BASE_V], M[ARM_V, ARM_V]
    H = M_qq - M_qb @ np.linalg.solve(M_bb, M_bq)
    c_h = c[ARM_V] - M_qb @ np.linalg.solve(M_bb, c[BASE_V])
    return H, c_h


def reduced_torques(model: pin.Model, trajectory: Trajectory) -> np.ndarray:
    """τ = H q̈ + c_h (eq 3) at every sample (K×N)."""
    data = model.createData()
    out = []
    for q, v, qddot in zip(trajectory.configurations, trajectory.velocities, trajectory.joint_accelerations):
        H, c_h = reduced_dynamics(model, q, v, data)
        out.append(H @ qddot + c_h)
    return np.array(out)


# -- the replay ---------------------------------------------------------------------------------------------------


def path_distance(path: EndEffectorPath, points: np.ndarray) -> np.ndarray:
    """Distance [m] of each point (K×3) from the path (for a planar path, also off the start's plane)."""
    d = path.dimension
    distance = path.distance(points[:, :d])
    if d == 2:
        distance = np.hypot(distance, points[:, 2] - points[0, 2])
    return distance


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
    ee = np.array([_ee_position(model, data, robot.ee_frame_id, q) for q in qs])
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


def momentum_checks(model: pin.Model, trajectory: Trajectory, h_cm: np.ndarray) -> tuple[float, float, float, float]:
    """(linear scale [N s], angular scale [N m s], planned linear drift [N s], planned angular drift [N m s]) over the
    trajectory's samples: the scales are the largest :func:`body_momentum_sums` (the angular one at least |h_CM|),
    the drifts the largest |p − 0| and |h − h_CM| of Pinocchio's centroidal momentum."""
    data = model.createData()
    linear_scale = angular_scale = planned_linear = planned_angular = 0.0
    for q, v in zip(trajectory.configurations, trajectory.velocities):
        lin, ang = body_momentum_sums(model, data, q, v)
        linear_scale, angular_scale = max(linear_scale, lin), max(angular_scale, ang)
        momentum = pin.computeCentroidalMomentum(model, data, q, v)
        planned_linear = max(planned_linear, float(np.linalg.norm(momentum.linear)))
        planned_angular = max(planned_angular, float(np.linalg.norm(momentum.angular - h_cm)))
    return linear_scale, max(angular_scale, float(np.linalg.norm(h_cm))), planned_linear, planned_angular


# -- everything together ------------------------------------------------------------------------------------------


def check_no_singularity(follow: FollowResult) -> None:
    """Torques are unbounded at a DS: refuse a motion that meets one, saying where."""
    if follow.reached:
        return
    where = (
        ""
        if follow.singular_point is None
        else f" at {np.round(follow.singular_point[: 2 if follow.start.planar else 3], 4).tolist()} m"
    )
    raise DynamicSingularityError(
        f"the motion meets a dynamic singularity{where}, {follow.stop_fraction:.3f} of the way along the path "
        f"(stopped: {follow.stop_reason}): the joint torques are unbounded there. Choose an admissible initial attitude "
        "(see ffsr plan / ffsr scan)",
        option="attitude",
    )


def joint_torques(
    follower: PathFollower,
    joint_angles: np.ndarray,
    quaternion: np.ndarray,
    samples: int = DEFAULT_SAMPLES,
    with_replay: bool = True,
) -> TorqueResult:
    """Follow the path from (q, attitude) at A, then the torques of eq (3) by RNEA and by H q̈ + c_h, and the replay.

    Raises :class:`DynamicSingularityError` when the motion meets a DS.
    """
    follow = follower.follow(joint_angles, quaternion)
    check_no_singularity(follow)
    robot = follower.robot
    model = space_model(robot.model)
    trajectory = plan_trajectory(
        follower, follow.start.joint_angles, follow.start.quaternion, samples, follow.orientation
    )
    generalized = inverse_dynamics(model, trajectory)
    h_cm = follower.h_cm.copy()
    linear_scale, angular_scale, planned_linear, planned_angular = momentum_checks(model, trajectory, h_cm)
    result = TorqueResult(
        trajectory=trajectory,
        torques=generalized[:, ARM_V].copy(),
        base_wrench=generalized[:, :6].copy(),
        reduced_torques=reduced_torques(model, trajectory),
        h_cm=h_cm,
        duration=follower.path.duration,
        follow=follow,
        linear_momentum_scale=linear_scale,
        angular_momentum_scale=angular_scale,
        planned_linear_momentum_drift=planned_linear,
        planned_angular_momentum_drift=planned_angular,
        path_error_max=float(np.max(path_distance(follower.path, trajectory.ee))),
        planar=robot.planar,
        joint_names=list(robot.joint_names),
    )
    if with_replay:
        result.replay = replay(model, robot, follower.path, trajectory, result.torques, h_cm)
    return result
