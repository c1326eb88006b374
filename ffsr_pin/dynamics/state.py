"""The free-floating state of a planned motion: the sampled trajectory, and the base motion that the constraints fix.

The velocity of the free-floating system is fixed by the constraints of the motion, the momentum (eq 1, with the CM
fixed) and the end-effector velocity (eq 2) along the path:

    A_g(q) v = [0; h_CM],     J_E(q) v = ṙ_E(t) = p′(σ) σ̇(t)

(A_g the centroidal momentum map, about the CM with inertial axes; J_E the end-effector's linear Jacobian).
Their time derivatives give the accelerations exactly, which are the analytic derivatives of the eq-(8) rates:

    A_g a + Ȧ_g v = 0,     J_E a + J̇_E v = r̈_E(t) = p″(σ) σ̇² + p′(σ) σ̈     (``Path.acceleration``).

The model is Pinocchio's free-flyer model with gravity off (:func:`space_model`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ffsr_pin.model.robot import ARM_V, BASE_V

TIME_INTEGRATION = dict(method="DOP853", rtol=1e-12, atol=1e-13)
"""Tolerances of the time integration of eqs (8)–(9) on the torque grid and of the replay."""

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


def space_model(model: pin.Model) -> pin.Model:
    """A copy of the model with gravity off (no external forces act on a free-floating system)."""
    copy = pin.Model(model)
    copy.gravity = pin.Motion.Zero()
    return copy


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


def ee_position(model: pin.Model, data: pin.Data, ee_frame_id: int, q: np.ndarray) -> np.ndarray:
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
