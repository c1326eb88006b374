"""6-D tasks (end-effector orientation held or interpolated) and damped least squares (reference [7]).

The robot is a 6R arm on a 300 kg base built directly in Pinocchio, so the test depends on no URDF.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from ffsr_pin.follow.accurate import PathFollower
from ffsr_pin.follow.ik.per_sample import select_branch, solve_ik
from ffsr_pin.model import attitude as att
from ffsr_pin.model.momentum import MomentumModel, solve_rates
from ffsr_pin.model.robot import FreeFloatingRobot
from ffsr_pin.paths import Line


def six_r_arm() -> FreeFloatingRobot:
    model = pin.Model()
    base = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root_joint")
    model.appendBodyToJoint(base, pin.Inertia(300.0, np.zeros(3), np.diag([40.0, 45.0, 50.0])), pin.SE3.Identity())
    axes = ["z", "y", "y", "x", "y", "x"]
    offsets = [[0, 0, 0.5], [0, 0, 0.2], [0.6, 0, 0], [0.5, 0, 0], [0.1, 0, 0], [0.1, 0, 0]]
    parent = base
    for k, (axis, offset) in enumerate(zip(axes, offsets)):
        joint_model = {"x": pin.JointModelRX, "y": pin.JointModelRY, "z": pin.JointModelRZ}[axis]()
        parent = model.addJoint(parent, joint_model, pin.SE3(np.eye(3), np.array(offset, float)), f"joint{k + 1}")
        length = 0.5 if k in (2, 3) else 0.1
        model.appendBodyToJoint(
            parent, pin.Inertia(8.0 - k, np.array([length / 2, 0, 0]), np.diag([0.02, 0.1, 0.1])), pin.SE3.Identity()
        )
    frame = model.addFrame(
        pin.Frame("tool", parent, 0, pin.SE3(np.eye(3), np.array([0.12, 0, 0])), pin.FrameType.OP_FRAME)
    )
    return FreeFloatingRobot(
        model=model,
        data=model.createData(),
        end_effector="tool",
        ee_frame_id=frame,
        planar=False,
        source="6R arm",
        joint_names=[f"joint{k + 1}" for k in range(6)],
    )


@pytest.fixture(scope="module")
def arm():
    return six_r_arm()


def _start(follower: PathFollower, quat: np.ndarray) -> np.ndarray:
    target = att.rotation_matrix(quat).T @ follower.path.start
    solutions, _ = solve_ik(follower.mm, target)
    return select_branch(solutions, [], "start").joint_angles


def test_six_by_n_generalized_jacobian_gives_pinocchios_twist(arm):
    """S (6×6) q̇ = [ṙ_E; ω_E] in the base frame, checked against Pinocchio's frame velocity under zero momentum."""
    mm = MomentumModel(arm, orientation_task=True)
    rng = np.random.default_rng(5)
    data = arm.model.createData()
    for _ in range(5):
        q_arm = rng.uniform(-2, 2, 6)
        quat = att.normalised(rng.normal(size=4))
        R0 = att.rotation_matrix(quat)
        v_E, w_E = rng.normal(size=3), rng.normal(size=3)
        terms = mm.terms(q_arm)
        assert terms.generalized_jacobian.shape == (6, 6)
        rates = solve_rates(mm, terms, R0, np.zeros(3), v_E, ee_angular_velocity=w_E)
        q = arm.pinocchio_configuration(q_arm, quat, arm.base_position_for_fixed_cm(q_arm, quat))
        v = np.concatenate([np.zeros(3), rates.omega, rates.qdot])
        Ag = pin.computeCentroidalMap(arm.model, data, q)
        v[:3] = -np.linalg.solve(Ag[:3, :3], Ag[:3, 3:] @ v[3:])
        pin.forwardKinematics(arm.model, data, q, v)
        twist = pin.getFrameVelocity(arm.model, data, arm.ee_frame_id, pin.LOCAL_WORLD_ALIGNED)
        assert twist.linear == pytest.approx(v_E, abs=1e-9)
        assert twist.angular == pytest.approx(w_E, abs=1e-9)
        assert np.array(pin.computeCentroidalMomentum(arm.model, data, q, v).angular) == pytest.approx(
            np.zeros(3), abs=1e-9
        )


def test_hold_keeps_the_end_effector_orientation(arm):
    path = Line([0.9, 0.3, 0.6], [0.8, -0.1, 0.75], 20.0)
    follower = PathFollower(arm, path, measure="generalized_jacobian", orientation="hold")
    quat = np.array([0.0, 0.0, 0.0, 1.0])
    result = follower.follow(_start(follower, quat), quat)
    assert result.reached
    assert result.extras["orientation_error_max"] < 1e-8
    assert result.path_error_max < 1e-8
    R_start = follower.ee_rotation_inertial(result.start.joint_angles, result.start.quaternion)
    R_end = follower.ee_rotation_inertial(result.end.joint_angles, result.end.quaternion)
    assert R_end == pytest.approx(R_start, abs=1e-8)
    # The base did turn: holding the tool's orientation is not holding the base's.
    assert att.same_attitude_distance(result.start.quaternion, result.end.quaternion) > 1e-3


def test_slerp_reaches_the_end_orientation(arm):
    path = Line([0.9, 0.3, 0.6], [0.8, -0.1, 0.75], 20.0)
    quat = np.array([0.0, 0.0, 0.0, 1.0])
    probe = PathFollower(arm, path, orientation="hold")
    q_start = _start(probe, quat)
    R_start = probe.ee_rotation_inertial(q_start, quat)
    R_goal = pin.exp3(np.array([0.0, 0.0, 0.3])) @ R_start
    follower = PathFollower(arm, path, measure="generalized_jacobian", orientation="slerp", end_rotation=R_goal)
    result = follower.follow(q_start, quat)
    assert result.reached
    assert follower.ee_rotation_inertial(result.end.joint_angles, result.end.quaternion) == pytest.approx(
        R_goal, abs=1e-8
    )
    assert result.extras["orientation_error_max"] < 1e-8


def test_damped_least_squares_passes_a_singularity_and_reports_the_deviation(example1):
    """Example 1 at θ0 = 150° stops at C with exact rates; with damping it reaches B off the path."""
    quat = att.planar_quaternion(np.radians(150))
    q_start = example1.start_joint_angles(quat)
    exact = example1.follower.follow(q_start, quat)
    assert exact.stop_reason == "singularity"
    damped = PathFollower(example1.robot, example1.path, measure="augmented", margin=5.0, damping=0.3)
    result = damped.follow(q_start, quat)
    assert result.stop_fraction == pytest.approx(1.0)
    assert result.path_error_max > 1e-3  # the end-effector left the line near C, and the report says so
    # Far from the DS the damped rates are close to the exact ones: the first stretch still tracks the line.
    early = result.fractions < 0.2
    ee = np.array([damped.ee_inertial(q, e) for q, e in zip(result.joint_angles[early], result.quaternions[early])])
    assert (
        np.max(np.linalg.norm(ee[:, :2] - example1.path.point(result.fractions[early]), axis=1))
        < 0.05 * result.path_error_max + 1e-3
    )
