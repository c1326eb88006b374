"""The grasp's impulse (ffsr_pin.capture.contact) on the chaser–target model (ffsr_pin.capture.stack)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from ffsr_pin.capture.contact import grasp_jacobian, impact
from ffsr_pin.capture.stack import target_model, two_body_model
from ffsr_pin.capture.target import TargetSpec, TargetState
from ffsr_pin.config import load_config
from ffsr_pin.dynamics import body_momentum_sums
from ffsr_pin.model import attitude as att
from ffsr_pin.model.robot import load_robot
from ffsr_pin.problem import Problem

ROOT = Path(__file__).resolve().parent.parent


def planar_robot():
    return load_robot(ROOT / "robots" / "planar_2dof.urdf", "ee", load_visuals=False)


def ur5_robot():
    return Problem.from_config(load_config(ROOT / "configs" / "ur5_spacecraft.yaml"), check_reach=False).robot


def make_spec(planar: bool) -> TargetSpec:
    inertia = (
        np.diag([120.0, 100.0, 80.0])
        if planar
        else np.array([[120.0, 3.0, -2.0], [3.0, 100.0, 1.0], [-2.0, 1.0, 80.0]])
    )
    return TargetSpec(
        name="client",
        mass=400.0,
        inertia=inertia,
        position=np.zeros(3),
        quaternion=np.array([0.0, 0.0, 0.0, 1.0]),
        velocity=np.zeros(3),
        angular_velocity=np.zeros(3),
        grasp_position=np.array([0.6, 0.0, 0.0]) if planar else np.array([0.0, 0.0, -0.6]),
        grasp_rotation=np.eye(3) if planar else pin.rpy.rpyToMatrix(0.3, -0.2, 0.1),
    )


def meeting_state(robot, spec, seed: int, offset: float = 0.0):
    """A chaser state with random rates, and the target placed with its grasp frame on the end-effector frame
    (turned by a random rotation for a spatial robot) and moving at random."""
    rng = np.random.default_rng(seed)
    two = two_body_model(robot, spec)
    n = robot.dof
    quaternion = att.planar_quaternion(0.4) if robot.planar else att.normalised(rng.normal(size=4))
    chaser_q = robot.pinocchio_configuration(rng.uniform(-1.5, 1.5, n), quaternion, rng.normal(size=3) * 0.1)
    if robot.planar:
        chaser_q[2] = 0.0
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, chaser_q)
    oMe = data.oMf[robot.ee_frame_id]
    turn = np.eye(3) if robot.planar else pin.exp3(rng.normal(size=3) * 0.3)
    oMg = pin.SE3(oMe.rotation @ turn, oMe.translation + offset * np.array([1.0, 0.0, 0.0]))
    oMt = oMg * pin.SE3(spec.grasp_rotation, spec.grasp_position).inverse()
    chaser_v = rng.normal(size=robot.model.nv) * 0.05
    target_v = rng.normal(size=3) * 0.05
    target_w = rng.normal(size=3) * 0.05
    if robot.planar:
        chaser_v[[2, 3, 4]] = 0.0
        target_v[2] = 0.0
        target_w[:2] = 0.0
    state = TargetState(oMt.translation, target_v, att.quaternion_from_matrix(oMt.rotation), target_w)
    return two, two.configuration(chaser_q, state), two.velocity(chaser_v, state)


def separate_momenta(two, q, v):
    """Linear and angular momentum about the origin of each body in its own model (chaser; target), summed."""
    total_p, total_h = np.zeros(3), np.zeros(3)
    for model, qs, vs in (
        (two.chaser.model, q[two.chaser_q], v[two.chaser_v]),
        (target_model(two.spec), q[two.target_q], v[two.target_v]),
    ):
        data = model.createData()
        momentum = pin.computeCentroidalMomentum(model, data, qs, vs)
        total_p += momentum.linear
        total_h += momentum.angular + np.cross(data.com[0], momentum.linear)
    return total_p, total_h


@pytest.mark.parametrize("planar, kind", [(True, "weld"), (True, "point"), (False, "weld"), (False, "point")])
@pytest.mark.parametrize("offset", [0.0, 1e-6])
def test_contact_conserves_momentum_of_the_bodies_computed_separately(planar, kind, offset):
    robot = planar_robot() if planar else ur5_robot()
    spec = make_spec(planar)
    two, q, v = meeting_state(robot, spec, seed=3, offset=offset)
    contact = impact(two, q, v, kind)
    assert np.abs(contact.relative_velocity).max() > 1e-3  # a real impact
    scale_p, scale_h = body_momentum_sums(two.model, two.model.createData(), q, v)
    for pair, velocity in ((contact.momentum_before, v), (contact.momentum_after, contact.v_after)):
        p, h = separate_momenta(two, q, velocity)
        assert np.linalg.norm(pair[0] - p) <= 1e-12 * scale_p
        assert np.linalg.norm(pair[1] - h) <= 1e-12 * scale_h
    before_p, before_h = separate_momenta(two, q, v)
    after_p, after_h = separate_momenta(two, q, contact.v_after)
    assert np.linalg.norm(after_p - before_p) <= 1e-9 * scale_p
    assert np.linalg.norm(after_h - before_h) <= 1e-9 * scale_h
    assert np.abs(contact.relative_velocity_after).max() < 1e-12 * np.abs(contact.relative_velocity).max() + 1e-14
    assert abs(contact.offset - offset) < 1e-12
    assert (
        len(contact.impulse)
        == len(contact.rows)
        == {(True, "weld"): 3, (True, "point"): 2}.get((planar, kind), 6 if kind == "weld" else 3)
    )


def test_the_impulse_is_what_the_chaser_receives_at_the_grasp_point():
    robot = ur5_robot()
    spec = make_spec(False)
    two, q, v = meeting_state(robot, spec, seed=5)
    contact = impact(two, q, v, "weld")
    data = robot.model.createData()
    chaser_q = q[two.chaser_q]

    def chaser_momentum(velocity):
        m = pin.computeCentroidalMomentum(robot.model, data, chaser_q, velocity[two.chaser_v])
        return m.linear.copy(), m.angular + np.cross(data.com[0], m.linear)

    (p0, h0), (p1, h1) = chaser_momentum(v), chaser_momentum(contact.v_after)
    point = two.model.createData()
    pin.framesForwardKinematics(two.model, point, q)
    grasp = point.oMf[two.grasp_frame].translation
    force, moment = contact.impulse[:3], contact.impulse[3:]
    assert np.allclose(p1 - p0, force, atol=1e-10)
    assert np.allclose(h1 - h0, moment + np.cross(grasp, force), atol=1e-10)
    R0 = att.rotation_matrix(chaser_q[3:7])
    jump = R0 @ (contact.v_after[3:6] - v[3:6])
    assert np.allclose(contact.base_angular_velocity_jump, jump) and np.linalg.norm(jump) > 1e-6


def test_rigid_constraint_form_ignores_the_second_bodys_velocity():
    """Why contact.py uses the Jacobian form: Pinocchio's RigidConstraintModel impulseDynamics drives the relative
    velocity to minus the second frame's velocity before the impact (its right-hand side is the first frame's
    velocity only), not to zero."""
    robot = planar_robot()
    spec = make_spec(True)
    two, q, v = meeting_state(robot, spec, seed=7)
    model = two.model
    ee, grasp = model.frames[two.ee_frame], model.frames[two.grasp_frame]
    constraint = pin.RigidConstraintModel(
        pin.ContactType.CONTACT_6D,
        model,
        ee.parentJoint,
        ee.placement,
        grasp.parentJoint,
        grasp.placement,
        pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
    )
    models, datas = [constraint], [constraint.createData()]
    data = model.createData()
    pin.initConstraintDynamics(model, data, models, datas)
    after = pin.impulseDynamics(model, data, q, v, models, datas, 0.0, pin.ProximalSettings(1e-12, 0.0, 100)).copy()
    J, _ = grasp_jacobian(two, model.createData(), q)
    J_grasp = pin.getFrameJacobian(model, _frames(model, q), two.grasp_frame, pin.LOCAL_WORLD_ALIGNED)
    assert np.abs(J @ after + J_grasp @ v).max() < 1e-10
    assert np.abs(J @ after).max() > 1e-3


def _frames(model, q):
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    return data
