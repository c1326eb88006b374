"""The chaser and the target in Pinocchio before the grasp: one model with two free-flyers.

Before contact (the chaser–target system at impact, as Flores-Abad et al., Prog. Aerosp. Sci. 68, 2014, review it)
the robot's own model (its free-flyer base and arm) and the target, a single rigid body on a second free-flyer,
are one Pinocchio model: :func:`two_body_model` appends the target to the universe (``pin.appendModel``), so the
configuration is ``q = [q_chaser (7 + N), r_T (3), quaternion_T (4)]`` and the velocity ``v = [v_chaser (6 + N),
ᵀv_T (3), ᵀω_T (3)]``, the target's twist in its body frame (its origin is its CM). Its frames are
``<name>`` (the body) and ``<name>_grasp`` (the grasp frame).

After the grasp the target is part of the chaser: see :mod:`ffsr_pin.capture.locked`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ffsr_pin.capture.target import TargetSpec, TargetState
from ffsr_pin.model import attitude as att
from ffsr_pin.model.robot import FreeFloatingRobot


def target_inertia(spec: TargetSpec) -> pin.Inertia:
    """The target's spatial inertia about its body origin (its CM)."""
    return pin.Inertia(spec.mass, np.zeros(3), np.asarray(spec.inertia, dtype=float))


def grasp_placement(spec: TargetSpec) -> pin.SE3:
    """ᵀM_G: the grasp frame in the target's body frame."""
    return pin.SE3(np.asarray(spec.grasp_rotation, dtype=float), np.asarray(spec.grasp_position, dtype=float))


def nominal_attachment(spec: TargetSpec) -> pin.SE3:
    """ᴱM_T when the grasp frame coincides with the end-effector frame (a pose-task grasp): (ᵀM_G)⁻¹."""
    return grasp_placement(spec).inverse()


@dataclass(frozen=True)
class TwoBodyModel:
    """The chaser and the free target in one Pinocchio model (see the module docstring).

    Attributes:
        model: nq = chaser nq + 7, nv = chaser nv + 6; gravity off.
        chaser: the robot the chaser part came from.
        spec: the target.
        ee_frame, grasp_frame, target_frame: frame indices in ``model``.
        target_q, target_v: the target's slices of q and v.
    """

    model: pin.Model
    chaser: FreeFloatingRobot
    spec: TargetSpec
    ee_frame: int
    grasp_frame: int
    target_frame: int
    target_q: slice
    target_v: slice

    @property
    def chaser_q(self) -> slice:
        return slice(0, self.chaser.model.nq)

    @property
    def chaser_v(self) -> slice:
        return slice(0, self.chaser.model.nv)

    def configuration(self, chaser_q: np.ndarray, target: TargetState) -> np.ndarray:
        """q from the chaser's Pinocchio configuration and the target's state at one instant."""
        q = np.empty(self.model.nq)
        q[self.chaser_q] = chaser_q
        q[self.target_q] = np.concatenate([target.position, att.normalised(target.quaternion)])
        return q

    def velocity(self, chaser_v: np.ndarray, target: TargetState) -> np.ndarray:
        """v from the chaser's Pinocchio velocity and the target's state: [Rᵀ ṙ_T, ᵀω_T] for the target."""
        v = np.empty(self.model.nv)
        v[self.chaser_v] = chaser_v
        R = att.rotation_matrix(target.quaternion)
        v[self.target_v] = np.concatenate([R.T @ target.velocity, target.angular_velocity])
        return v

    def attachment(self, q: np.ndarray) -> pin.SE3:
        """ᴱM_T at configuration q: the target's body frame seen from the end-effector frame (what the grasp fixes)."""
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, q)
        return data.oMf[self.ee_frame].inverse() * data.oMf[self.target_frame]


def target_model(spec: TargetSpec) -> pin.Model:
    """The target alone as a free-flying Pinocchio model (nq = 7, nv = 6, gravity off), with its body and grasp
    frames."""
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), f"{spec.name}_root_joint")
    model.appendBodyToJoint(joint, target_inertia(spec), pin.SE3.Identity())
    body = model.addBodyFrame(spec.name, joint, pin.SE3.Identity(), 0)
    model.addFrame(pin.Frame(f"{spec.name}_grasp", joint, body, grasp_placement(spec), pin.FrameType.OP_FRAME))
    model.gravity = pin.Motion.Zero()
    return model


def two_body_model(robot: FreeFloatingRobot, spec: TargetSpec) -> TwoBodyModel:
    """The chaser ``robot`` and the target on a second free-flyer, both children of the universe."""
    names = {frame.name for frame in robot.model.frames}
    taken = {spec.name, f"{spec.name}_grasp", f"{spec.name}_root_joint"} & names
    if taken:
        from ffsr_pin.errors import ConfigError

        raise ConfigError(
            f"target.name {spec.name!r} gives a frame {sorted(taken)[0]!r} that the robot already has; rename the target"
        )
    model = pin.appendModel(robot.model, target_model(spec), 0, pin.SE3.Identity())
    model.gravity = pin.Motion.Zero()
    joint = model.getJointId(f"{spec.name}_root_joint")
    iq, iv = model.idx_qs[joint], model.idx_vs[joint]
    return TwoBodyModel(
        model=model,
        chaser=robot,
        spec=spec,
        ee_frame=model.getFrameId(robot.end_effector),
        grasp_frame=model.getFrameId(f"{spec.name}_grasp"),
        target_frame=model.getFrameId(spec.name),
        target_q=slice(iq, iq + 7),
        target_v=slice(iv, iv + 6),
    )


__all__ = [
    "TwoBodyModel",
    "grasp_placement",
    "nominal_attachment",
    "target_inertia",
    "target_model",
    "two_body_model",
]
