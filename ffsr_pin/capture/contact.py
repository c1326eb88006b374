"""Contact as an impulse: the grasp closes in an instant, and momentum is exchanged, not created.

Flores-Abad, Ma, Pham & Ulrich (Prog. Aerosp. Sci. 68, 2014) review capture modelled as an impact: over an
infinitesimal time the contact impulse λ changes the velocities of both bodies, not their configuration, and

    M(q) (v⁺ − v⁻) = Jᵀ λ,     J v⁺ = 0                                               (impact)

with M the mass matrix of the chaser–target model (:func:`ffsr_pin.capture.stack.two_body_model`) and J the
constraint Jacobian: the difference of the end-effector's and the grasp frame's velocities, both taken at the
grasp point with world-aligned axes (``LOCAL_WORLD_ALIGNED``). Rows kept:

- ``weld``, the rigid grasp: all six (linear, angular); for a planar robot the three in-plane rows (vx, vy, ωz);
- ``point``, a point grasp: the three linear rows (two for a planar robot).

Pinocchio's ``impulseDynamics(model, data, q, v⁻, J, 0, 0)`` solves it (restitution 0, no damping) and gives v⁺
and λ. Since J is the difference of two velocities *at one point*, Jᵀ λ is a wrench and its opposite applied at
the same point: the total linear and angular momentum cannot change. (Evaluated at the two frame origins, a
residual offset r between them would create a moment r × λ.) The tests check this against Pinocchio's centroidal
momentum of each body computed in its own model.

Why not the ``RigidConstraintModel`` form of ``impulseDynamics``: in Pinocchio 4.1 its right-hand side is the
velocity of the constraint's first frame only (``impulse-dynamics.hxx`` reads ``data.ov[joint1_id]``), so it
makes J v⁺ = −(velocity of the second frame before): right against a fixed environment, wrong between two moving
bodies (a target at rest left the velocities unchanged). tests/test_contact.py records this.

Momenta are reported about the inertial origin (the chaser's CM at t = 0), with inertial axes: the linear
momentum p [N s] and the angular momentum h_O = h_G + c × p [N m s] (h_G about the system CM c).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ffsr_pin.capture.stack import TwoBodyModel
from ffsr_pin.model import attitude as att

CONSTRAINTS = ("weld", "point")
"""The grasps: a rigid 6-D constraint (3-D in the plane) or a point (3 linear rows, 2 in the plane)."""


def constraint_rows(kind: str, planar: bool) -> list[int]:
    """Rows of a twist [vx vy vz ωx ωy ωz] that the grasp ``kind`` constrains."""
    if kind not in CONSTRAINTS:
        raise ValueError(f"a grasp is one of {', '.join(CONSTRAINTS)}, got {kind!r}")
    if planar:
        return [0, 1, 5] if kind == "weld" else [0, 1]
    return [0, 1, 2, 3, 4, 5] if kind == "weld" else [0, 1, 2]


def momentum_about_origin(
    model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(p [N s], h_O [N m s]): Pinocchio's centroidal momentum moved to the inertial origin, inertial axes."""
    momentum = pin.computeCentroidalMomentum(model, data, q, v)
    linear = momentum.linear.copy()
    return linear, momentum.angular + np.cross(data.com[0], linear)


def grasp_jacobian(two: TwoBodyModel, data: pin.Data, q: np.ndarray) -> tuple[np.ndarray, float]:
    """(J, offset): the 6×nv Jacobian of the end-effector's twist minus the grasp frame's, both at the grasp point,
    world-aligned axes; ``offset`` [m] is the distance between the two frames' origins."""
    model = two.model
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    J_ee = pin.getFrameJacobian(model, data, two.ee_frame, pin.LOCAL_WORLD_ALIGNED)
    J_grasp = pin.getFrameJacobian(model, data, two.grasp_frame, pin.LOCAL_WORLD_ALIGNED)
    lever = data.oMf[two.grasp_frame].translation - data.oMf[two.ee_frame].translation
    J_ee = J_ee.copy()
    J_ee[:3] -= att.skew(lever) @ J_ee[3:]  # v at the grasp point: v_E + ω_E × lever
    return J_ee - J_grasp, float(np.linalg.norm(lever))


@dataclass(frozen=True)
class ContactResult:
    """One impact of the grasp (see the module docstring).

    Attributes:
        kind: ``weld`` or ``point``; rows: the constrained rows of [vx vy vz ωx ωy ωz].
        relative_velocity: end-effector minus grasp frame before the impact, those rows [m/s, rad/s].
        relative_velocity_after: the same after it (≈ 0).
        impulse: λ on the end-effector at the grasp point, world-aligned [N s, N m s] (the target receives −λ).
        momentum_before, momentum_after: (p [N s], h_O [N m s]) of chaser plus target, inertial frame.
        offset: distance [m] between the end-effector and the grasp frame's origins at contact.
        base_angular_velocity_jump: the change of the chaser base's angular velocity [rad/s], inertial frame (the
            angular impulse the base receives, which Ma and Flores-Abad choose the capture to keep small).
        v_before, v_after: the two-body model's velocities.
    """

    kind: str
    rows: list[int]
    relative_velocity: np.ndarray
    relative_velocity_after: np.ndarray
    impulse: np.ndarray
    momentum_before: tuple[np.ndarray, np.ndarray]
    momentum_after: tuple[np.ndarray, np.ndarray]
    offset: float
    base_angular_velocity_jump: np.ndarray
    v_before: np.ndarray
    v_after: np.ndarray

    def to_json(self) -> dict:
        def momentum(pair: tuple[np.ndarray, np.ndarray]) -> dict:
            return {"linear": [float(x) for x in pair[0]], "angular": [float(x) for x in pair[1]]}

        return {
            "grasp": self.kind,
            "rows": [["vx", "vy", "vz", "wx", "wy", "wz"][r] for r in self.rows],
            "relative_velocity": [float(x) for x in self.relative_velocity],
            "impulse": [float(x) for x in self.impulse],
            "momentum_before": momentum(self.momentum_before),
            "momentum_after": momentum(self.momentum_after),
            "offset_m": self.offset,
            "base_angular_velocity_jump_deg_s": [float(x) for x in np.degrees(self.base_angular_velocity_jump)],
        }


def impact(two: TwoBodyModel, q: np.ndarray, v_before: np.ndarray, kind: str = "weld") -> ContactResult:
    """The grasp's impulse at configuration ``q`` with velocities ``v_before`` of the two-body model."""
    model = two.model
    data = model.createData()
    rows = constraint_rows(kind, two.chaser.planar)
    J_full, offset = grasp_jacobian(two, data, q)
    J = np.ascontiguousarray(J_full[rows])
    before = momentum_about_origin(model, data, q, v_before)
    v_after = pin.impulseDynamics(model, data, q, v_before, J, 0.0, 0.0).copy()
    impulse = data.impulse_c.copy()
    after = momentum_about_origin(model, data, q, v_after)
    return ContactResult(
        kind=kind,
        rows=rows,
        relative_velocity=J @ v_before,
        relative_velocity_after=J @ v_after,
        impulse=impulse,
        momentum_before=before,
        momentum_after=after,
        offset=offset,
        base_angular_velocity_jump=att.rotation_matrix(q[3:7]) @ (v_after[3:6] - np.asarray(v_before)[3:6]),
        v_before=np.asarray(v_before, dtype=float).copy(),
        v_after=v_after,
    )


__all__ = ["CONSTRAINTS", "ContactResult", "constraint_rows", "grasp_jacobian", "impact", "momentum_about_origin"]
