"""The stack after the grasp: the target rigidly fixed on the end-effector, and the rotation it keeps.

Once the grasp has closed, the chaser and the target are one free-floating system, the *stack* (Virgili-Llop &
Romano, Front. Robot. AI 6:14, 2019): :func:`locked_stack` adds the target's inertia to the body of the
end-effector's joint (``appendBodyToJoint``), which is what a URDF fixed joint does when Pinocchio loads it. The
stack is again a :class:`~ffsr_pin.model.robot.FreeFloatingRobot` with the robot's joints and end-effector, so every
tool of the toolkit (measures, torques, followers) applies to it.

No external force acts on the stack, so its linear momentum p and its angular momentum h about its CM stay what
the contact left (:func:`stack_momentum`). The stack carries the target's momentum, so h ≠ 0 for the rest of the
mission: Nanos & Papadopoulos (Front. Robot. AI, 2017) show that this limits the workspace, a regime the toolkit's
follower already handles (``momentum:``). With the joints at rest the stack is one rigid body and turns at

    ω = I_locked(q)⁻¹ h                                                              [rad/s, inertial]

with I_locked the 3×3 inertia of all bodies about the stack CM (:func:`locked_inertia`, summed body by body here;
the tests compare it with Pinocchio's CCRBA and with the base rate the braking ends with).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin

from ffsr_pin.capture.stack import grasp_placement, nominal_attachment, target_inertia
from ffsr_pin.capture.target import TargetSpec
from ffsr_pin.model.robot import FreeFloatingRobot


def locked_stack(robot: FreeFloatingRobot, spec: TargetSpec, attachment: pin.SE3 | None = None) -> FreeFloatingRobot:
    """The stack after the grasp: the robot with the target's body fixed at ``attachment`` = ᴱM_T (default: the
    grasp frame on the end-effector frame, :func:`nominal_attachment`) on the end-effector's joint.

    Its frames ``<name>`` and ``<name>_grasp`` are added; joints, end-effector and planarity are the robot's.
    """
    attachment = nominal_attachment(spec) if attachment is None else attachment
    model = pin.Model(robot.model)
    ee = model.frames[robot.ee_frame_id]
    joint = ee.parentJoint
    placement = ee.placement * attachment  # ʲM_T, the target in its carrying joint's frame
    model.appendBodyToJoint(joint, target_inertia(spec), placement)
    body = model.addBodyFrame(spec.name, joint, placement, robot.ee_frame_id)
    model.addFrame(
        pin.Frame(f"{spec.name}_grasp", joint, body, placement * grasp_placement(spec), pin.FrameType.OP_FRAME)
    )
    model.gravity = pin.Motion.Zero()
    return replace(
        robot,
        model=model,
        data=model.createData(),
        ee_frame_id=model.getFrameId(robot.end_effector),
        source=f"{robot.source} with {spec.name} fixed at the end-effector",
        visual_model=None,
        collision_model=None,
    )


@dataclass(frozen=True)
class StackMomentum:
    """The stack's momentum, which nothing changes after the grasp: ``linear`` p [N s] and ``angular`` h about the
    stack CM [N m s], both in the inertial frame."""

    linear: np.ndarray
    angular: np.ndarray


def stack_momentum(model: pin.Model, q: np.ndarray, v: np.ndarray) -> StackMomentum:
    """p and h_G of a free-floating model at (q, v) (Pinocchio's centroidal momentum)."""
    momentum = pin.computeCentroidalMomentum(model, model.createData(), q, v)
    return StackMomentum(momentum.linear.copy(), momentum.angular.copy())


def locked_inertia(model: pin.Model, q: np.ndarray) -> np.ndarray:
    """I_locked [kg m²]: the 3×3 inertia of every body about the system CM, inertial axes (parallel-axis sums)."""
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    bodies = [data.oMi[i].act(model.inertias[i]) for i in range(1, model.njoints)]
    mass = sum(body.mass for body in bodies)
    centre = sum(body.mass * body.lever for body in bodies) / mass
    total = np.zeros((3, 3))
    for body in bodies:
        r = body.lever - centre
        total += body.inertia + body.mass * (r @ r * np.eye(3) - np.outer(r, r))
    return total


def locked_angular_velocity(model: pin.Model, q: np.ndarray, momentum: StackMomentum) -> np.ndarray:
    """ω = I_locked(q)⁻¹ h [rad/s], inertial: how the stack turns with its joints locked at q."""
    return np.linalg.solve(locked_inertia(model, q), momentum.angular)


def frame_poses(model: pin.Model, frame: int, configurations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(positions K×3 [m], quaternions K×4 [e1 e2 e3 n]) of the frame ``frame`` at each configuration, inertial: the
    target's pose on the stack (its frame ``<name>``), which the end-effector carries."""
    from ffsr_pin.model import attitude as att

    data = model.createData()
    positions, quaternions = [], []
    for q in configurations:
        pin.framesForwardKinematics(model, data, q)
        positions.append(data.oMf[frame].translation.copy())
        quaternions.append(att.quaternion_from_matrix(data.oMf[frame].rotation))
    return np.array(positions).reshape(-1, 3), np.array(quaternions).reshape(-1, 4)


__all__ = [
    "StackMomentum",
    "frame_poses",
    "locked_angular_velocity",
    "locked_inertia",
    "locked_stack",
    "stack_momentum",
]
