"""The paper's robots as URDF: Tables I and II, Fig. 3b's barycentric lengths, planar detection, loading errors."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

from ffsr_pin.errors import FrameNotFound, RobotError
from ffsr_pin.model.robot import load_robot


def _bodies(robot):
    return {robot.model.names[j]: robot.model.inertias[j] for j in range(1, robot.model.njoints)}


def test_planar_robot_has_table_I(root):
    robot = load_robot(root / "robots" / "planar_2dof.urdf", "ee")
    bodies = _bodies(robot)
    assert robot.planar and robot.dof == 2
    assert [bodies[n].mass for n in ("root_joint", "joint1", "joint2")] == [400.0, 40.0, 30.0]
    assert [bodies[n].inertia[2, 2] for n in ("root_joint", "joint1", "joint2")] == pytest.approx([66.67, 3.33, 2.50])
    # l_i: joint -> CM along the link; joint placements give l_i + r_i.
    assert bodies["joint1"].lever == pytest.approx([1.0, 0, 0])
    assert bodies["joint2"].lever == pytest.approx([0.5, 0, 0])
    placements = robot.model.jointPlacements
    assert placements[2].translation == pytest.approx([0.5, 0, 0])  # r0
    assert placements[3].translation == pytest.approx([2.0, 0, 0])  # l1 + r1
    ee = robot.model.frames[robot.ee_frame_id].placement.translation
    assert ee == pytest.approx([1.0, 0, 0])  # l2 + r2


def test_barycentric_lengths_of_fig_3b(root):
    """a = r0 m0/M, b = l1 m0/M + r1 (m0+m1)/M, c = l2 (m0+m1)/M + r2, from the loaded model's numbers."""
    robot = load_robot(root / "robots" / "planar_2dof.urdf", "ee")
    m = [robot.model.inertias[j].mass for j in (1, 2, 3)]
    M = sum(m)
    r0 = robot.model.jointPlacements[2].translation[0]
    l1 = robot.model.inertias[2].lever[0]
    r1 = robot.model.jointPlacements[3].translation[0] - l1
    l2 = robot.model.inertias[3].lever[0]
    r2 = robot.model.frames[robot.ee_frame_id].placement.translation[0] - l2
    a, b, c = r0 * m[0] / M, l1 * m[0] / M + r1 * (m[0] + m[1]) / M, l2 * (m[0] + m[1]) / M + r2
    assert (a, b, c) == pytest.approx((0.42553, 1.78723, 0.96809), abs=1e-5)
    assert M == 470.0
    # Reach: at q2 = 0 the end-effector is a + b + c from the CM; check against the model's kinematics.
    from ffsr_pin.model.momentum import MomentumModel

    mm = MomentumModel(robot)
    assert np.linalg.norm(mm.end_effector_position(np.zeros(2))) == pytest.approx(a + b + c, abs=1e-9)
    assert a + b + c == pytest.approx(3.181, abs=1e-3)


def test_spatial_robot_has_table_II_and_joint_conventions(root):
    robot = load_robot(root / "robots" / "spatial_3dof.urdf", "ee")
    bodies = _bodies(robot)
    assert not robot.planar and robot.dof == 3
    assert [bodies[n].mass for n in ("root_joint", "joint1", "joint2", "joint3")] == [400.0, 0.0, 40.0, 30.0]
    assert np.diag(bodies["root_joint"].inertia) == pytest.approx([66.67] * 3)
    # Link frames: x along the link, y the joint axis. Table II's Izz (about the joint axis) is iyy here.
    assert np.diag(bodies["joint2"].inertia) == pytest.approx([0.001, 2.5, 2.5])
    assert np.diag(bodies["joint3"].inertia) == pytest.approx([0.001, 1.7, 7.5])
    assert robot.model.jointPlacements[2].translation == pytest.approx([0, 0, 0.5])  # r0
    # Positive q2 lifts the arm towards +z; all zeros stretch it along base +x.
    from ffsr_pin.model.measures.in_plane import joint_one_position
    from ffsr_pin.model.momentum import MomentumModel

    mm = MomentumModel(robot)
    reach0 = mm.end_effector_position(np.zeros(3)) - joint_one_position(mm, np.zeros(3))
    assert reach0 == pytest.approx([2.0, 0, 0])
    lifted = mm.end_effector_position(np.array([0, 0.3, 0])) - joint_one_position(mm, np.array([0, 0.3, 0]))
    assert lifted[2] == pytest.approx(2.0 * np.sin(0.3))
    turned = mm.end_effector_position(np.array([0.4, 0, 0])) - joint_one_position(mm, np.array([0.4, 0, 0]))
    assert turned == pytest.approx([2 * np.cos(0.4), 2 * np.sin(0.4), 0])


def test_generator_reproduces_committed_urdfs(root, tmp_path):
    """The URDFs are generated from the tables in scripts/make_paper_robots.py: they must not drift apart."""
    subprocess.run(
        [sys.executable, str(root / "scripts" / "make_paper_robots.py"), str(tmp_path)], check=True, capture_output=True
    )
    for name in ("planar_2dof.urdf", "spatial_3dof.urdf"):
        assert (tmp_path / name).read_text() == (root / "robots" / name).read_text()


def test_missing_frame_lists_frames(root):
    with pytest.raises(FrameNotFound) as error:
        load_robot(root / "robots" / "planar_2dof.urdf", "gripper")
    assert "gripper" in str(error.value) and "link2" in str(error.value) and "ee" in str(error.value)


def test_missing_and_malformed_urdf(tmp_path):
    with pytest.raises(RobotError, match="not found"):
        load_robot(tmp_path / "nope.urdf", "ee")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'>")
    with pytest.raises(RobotError, match="not a valid URDF"):
        load_robot(bad, "ee")


def test_planar_flag_refused_on_spatial_robot(root):
    with pytest.raises(RobotError, match="planar"):
        load_robot(root / "robots" / "spatial_3dof.urdf", "ee", planar=True)


def test_example_robot_data_short_name():
    robot = load_robot("example-robot-data:ur5", "tool0", load_visuals=False)
    assert robot.dof == 6 and not robot.planar
    assert isinstance(robot.model, pin.Model)


def test_free_flyer_index_helpers_match_pinocchio(example2):
    """q = [position, quaternion, joints], v = [linear, angular, joint rates]: the named slices cut them right."""
    import pinocchio as pin

    from ffsr_pin.model.robot import ARM_Q, ARM_V, BASE_QUATERNION, BASE_V, arm_dof

    model = example2.robot.model
    assert arm_dof(model) == example2.robot.dof == model.nq - 7
    q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    np.testing.assert_allclose(np.linalg.norm(q[BASE_QUATERNION]), 1.0)
    assert q[ARM_Q].size == model.joints[2].nq * arm_dof(model)
    assert np.zeros(model.nv)[BASE_V].size == model.joints[1].nv == 6 and np.zeros(model.nv)[ARM_V].size == arm_dof(
        model
    )
