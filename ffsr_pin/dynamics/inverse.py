"""Eq (3), the joint torques of a planned motion, computed twice on Pinocchio's free-floating model (gravity off):

    H(q) q̈ + c_h(ε, n, q, q̇, h_CM) = τ                                                      (3)

1. **Inverse dynamics (RNEA)** of the full N + 6 system with the base motion that momentum conservation
   imposes. Its six base components are the wrench the free-floating base would need; it must be ≈ 0.
2. **The reduced form of eq (3).** With the CRBA blocks M = [[M_bb, M_bq], [M_qb, M_qq]] and the
   nonlinear effects c = [c_b; c_q] (Coriolis and centrifugal terms of the full state, in which the base
   velocity follows from q̇ and h_CM), a zero base wrench gives

       H = M_qq − M_qb M_bb⁻¹ M_bq,     c_h = c_q − M_qb M_bb⁻¹ c_b.

Also the momentum checks of a sampled motion: the bodies' momentum scales and Pinocchio's centroidal momentum.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ffsr_pin.dynamics.state import Trajectory, body_momentum_sums
from ffsr_pin.model.robot import ARM_V, BASE_V


def inverse_dynamics(model: pin.Model, trajectory: Trajectory) -> np.ndarray:
    """RNEA on the free-floating model: the generalized forces (K×nv); [:, :6] is the base wrench."""
    return generalized_forces(model, trajectory.configurations, trajectory.velocities, trajectory.accelerations)


def generalized_forces(
    model: pin.Model, configurations: np.ndarray, velocities: np.ndarray, accelerations: np.ndarray
) -> np.ndarray:
    """RNEA at each row of (configurations (K, nq), velocities (K, nv), accelerations (K, nv)): (K, nv)."""
    data = model.createData()
    return np.array(
        [pin.rnea(model, data, q, v, a).copy() for q, v, a in zip(configurations, velocities, accelerations)]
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
