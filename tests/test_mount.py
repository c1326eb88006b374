"""An arm from a URDF mounted on a spacecraft base (ffsr_pin.model.mount)."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml

from ffsr_pin.config import inertia_matrix, load_config
from ffsr_pin.config.mount import composed_text, robot_from_config
from ffsr_pin.errors import ConfigError, RobotError
from ffsr_pin.model.mount import GENERATED_MARKER
from ffsr_pin.model.robot import resolve_urdf, robot_from_urdf_text
from ffsr_pin.problem import Problem

REPO = Path(__file__).resolve().parents[1]
CONFIGS = {"ur5": REPO / "configs" / "ur5_spacecraft.yaml", "panda": REPO / "configs" / "panda_spacecraft.yaml"}


def sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def write_config(folder: Path, data: dict, name: str = "arm.yaml") -> Path:
    path = folder / name
    path.write_text(yaml.safe_dump(data))
    return path


def base_section(**overrides) -> dict:
    base = {"mass": 100.0, "inertia": [10.0, 12.0, 14.0], "mount": {"xyz": [0.1, -0.2, 0.5], "rpy": [0.3, -0.2, 0.7]}}
    base.update(overrides)
    return base


# A small user arm: a continuous joint, a revolute joint, a relative mesh path, hung from a massless world link.
USER_ARM = """<?xml version="1.0"?>
<robot name="user_arm">
  <link name="world"/>
  <joint name="world_joint" type="fixed"><parent link="world"/><child link="plate"/></joint>
  <link name="plate">
    <inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><mesh filename="meshes/plate.stl"/></geometry></visual>
  </link>
  <joint name="turn" type="continuous">
    <parent link="plate"/><child link="upper"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
  </joint>
  <link name="upper">
    <inertial><origin xyz="0.2 0 0"/><mass value="2.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/><origin xyz="0.4 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
  </joint>
  <link name="fore">
    <inertial><origin xyz="0.15 0 0"/><mass value="1.0"/><inertia ixx="0.005" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="tip_joint" type="fixed"><parent link="fore"/><child link="tip"/><origin xyz="0.3 0 0"/></joint>
  <link name="tip"/>
</robot>
"""


@pytest.fixture()
def user_arm(tmp_path: Path) -> Path:
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "plate.stl").write_text("solid plate\nendsolid plate\n")
    path = tmp_path / "user_arm.urdf"
    path.write_text(USER_ARM)
    return path


def user_config(tmp_path: Path, **arm) -> Path:
    data = {
        "base": base_section(),
        "arm": {"urdf": "user_arm.urdf", "end_effector": "tip", **arm},
        "path": {"start": [0.3, 0.1, 0.7], "end": [0.2, -0.1, 0.7]},
        "singularity": {"measure": "manipulability", "margin": 0.0},
    }
    return write_config(tmp_path, data)


# -- composition ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_composition_keeps_the_arm_masses_and_joint_space_inertia(name: str) -> None:
    config = load_config(CONFIGS[name])
    robot = robot_from_config(config)
    arm_path, _ = resolve_urdf(config.raw["arm"]["urdf"])
    arm = pin.buildModelFromUrdf(str(arm_path))  # the arm alone, fixed base
    arm_mass = sum(inertia.mass for inertia in arm.inertias)
    assert robot.total_mass == pytest.approx(config.raw["base"]["mass"] + arm_mass, rel=1e-12)

    # The joint-space block of the free-floating mass matrix is the fixed-base arm's mass matrix (CRBA).
    rng = np.random.default_rng(3)
    for _ in range(3):
        q_arm = rng.uniform(-np.pi, np.pi, robot.dof)
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        q = robot.pinocchio_configuration(q_arm, quat, rng.normal(size=3))
        M = pin.crba(robot.model, robot.data, q)
        q_fixed = pin.neutral(arm)
        q_fixed[: robot.dof] = q_arm  # Panda: the fingers (the last 2 coordinates) stay at 0, as locked
        M_arm = pin.crba(arm, arm.createData(), q_fixed)
        np.testing.assert_allclose(M[6:, 6:], M_arm[: robot.dof, : robot.dof], atol=1e-12)


def test_the_base_has_the_configured_inertia_and_the_arm_sits_at_the_mount_pose(tmp_path: Path, user_arm: Path) -> None:
    config = load_config(user_config(tmp_path))
    robot = robot_from_config(config)
    model, data = robot.model, robot.data
    base = model.inertias[1]
    # The massless 'world' is skipped: the base body is the spacecraft plus the arm's plate (fixed to it).
    assert not model.existFrame("world")
    assert base.mass == pytest.approx(100.0 + 0.5)
    mount = pin.SE3(pin.rpy.rpyToMatrix(0.3, -0.2, 0.7), np.array([0.1, -0.2, 0.5]))
    plate_inertia = pin.Inertia(0.5, np.zeros(3), 0.01 * np.eye(3))
    expected = pin.Inertia(100.0, np.zeros(3), np.diag([10.0, 12.0, 14.0])) + mount.act(plate_inertia)
    np.testing.assert_allclose(base.matrix(), expected.matrix(), atol=1e-12)
    q = robot.pinocchio_configuration(np.zeros(robot.dof), np.array([0.0, 0.0, 0.0, 1.0]))
    pin.framesForwardKinematics(model, data, q)
    plate = data.oMf[model.getFrameId("plate")]
    np.testing.assert_allclose(plate.homogeneous, mount.homogeneous, atol=1e-12)


def test_user_files_are_not_modified_and_continuous_joints_become_revolute(tmp_path: Path, user_arm: Path) -> None:
    before = sha256(user_arm)
    config_path = user_config(tmp_path)
    config_before = sha256(config_path)
    files_before = sorted(p.name for p in tmp_path.iterdir())
    robot = robot_from_config(load_config(config_path))
    assert sha256(user_arm) == before and sha256(config_path) == config_before
    assert robot.dof == 2 and robot.joint_names == ["turn", "elbow"]
    assert [robot.model.joints[i].nq for i in range(2, robot.model.njoints)] == [1, 1]
    assert sorted(p.name for p in tmp_path.iterdir()) == files_before  # nothing written next to the configuration
    text, _ = composed_text(load_config(config_path))
    assert GENERATED_MARKER in text
    assert 'type="continuous"' not in text
    assert str((tmp_path / "meshes" / "plate.stl").resolve()) in text  # the relative mesh still resolves
    # The model built from the text is the one a campaign's worker builds from it.
    again = robot_from_urdf_text(text, "tip", source="text")
    assert again.model.nq == robot.model.nq and again.total_mass == pytest.approx(robot.total_mass, rel=1e-15)


def test_example_robot_data_file_is_not_modified_and_meshes_resolve(tmp_path: Path) -> None:
    urdf, _ = resolve_urdf("example-robot-data:ur5")
    before = sha256(urdf)
    data = yaml.safe_load(CONFIGS["ur5"].read_text())
    robot = robot_from_config(load_config(write_config(tmp_path, data)), load_visuals=True)
    assert sha256(urdf) == before
    assert robot.visual_model is not None and robot.visual_model.ngeoms >= 8  # 7 arm meshes and the base box
    meshes = [g.meshPath for g in robot.visual_model.geometryObjects if g.meshPath.endswith(".dae")]
    assert len(meshes) == 7 and all(Path(mesh).is_file() for mesh in meshes)


def test_loading_the_mounted_configs_writes_nothing() -> None:
    folders = {path.parent for path in CONFIGS.values()} | {REPO / "robots"}
    before = {folder: sorted(p.name for p in folder.iterdir()) for folder in folders}
    for path in CONFIGS.values():
        robot_from_config(load_config(path))
    assert {folder: sorted(p.name for p in folder.iterdir()) for folder in folders} == before


def test_the_retired_composed_urdf_key_is_refused(tmp_path: Path, user_arm: Path) -> None:
    with pytest.raises(ConfigError, match="arm.composed_urdf is no longer used"):
        robot_from_config(load_config(user_config(tmp_path, composed_urdf="mine.urdf")))
    assert not (tmp_path / "mine.urdf").exists()


def test_locked_joints_and_bad_arm_keys(tmp_path: Path, user_arm: Path) -> None:
    locked = robot_from_config(load_config(user_config(tmp_path, locked_joints={"elbow": 0.5})))
    assert locked.dof == 1
    with pytest.raises(ConfigError, match="arm.locked_joints names 'knee'"):
        robot_from_config(load_config(user_config(tmp_path, locked_joints=["knee"])))
    with pytest.raises(ConfigError, match="arm.root_link 'nowhere'.*links: world, plate"):
        robot_from_config(load_config(user_config(tmp_path, root_link="nowhere")))
    with pytest.raises(ConfigError, match="unknown key arm.colour"):
        robot_from_config(load_config(user_config(tmp_path, colour="red")))
    with pytest.raises(RobotError, match="arm.end_effector 'hand'.*frames that exist:.*tip"):
        robot_from_config(load_config(user_config(tmp_path, end_effector="hand")))


def test_inertia_input_forms() -> None:
    np.testing.assert_array_equal(inertia_matrix([1.0, 2.0, 2.5], "i"), np.diag([1.0, 2.0, 2.5]))
    full = [[2.0, 0.1, 0.0], [0.1, 2.0, 0.0], [0.0, 0.0, 3.0]]
    np.testing.assert_array_equal(inertia_matrix(full, "i"), np.array(full))
    with pytest.raises(ConfigError, match="not positive definite"):
        inertia_matrix([1.0, -2.0, 2.5], "base.inertia")
    with pytest.warns(UserWarning, match=r"base.inertia .*triangle inequality \(1 \+ 1 < 5\).*used as given"):
        np.testing.assert_array_equal(inertia_matrix([1.0, 1.0, 5.0], "base.inertia"), np.diag([1.0, 1.0, 5.0]))
    six = inertia_matrix([2.0, 0.5, 0.0, 2.0, 0.0, 3.0], "i")  # the URDF's ixx ixy ixz iyy iyz izz, as targets take
    np.testing.assert_array_equal(six, [[2.0, 0.5, 0.0], [0.5, 2.0, 0.0], [0.0, 0.0, 3.0]])
    with pytest.raises(ConfigError, match="not symmetric"):
        inertia_matrix([[2.0, 0.5, 0.0], [0.1, 2.0, 0.0], [0.0, 0.0, 3.0]], "base.inertia")


# -- following a path ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name, dof", [("ur5", 6), ("panda", 7)])
def test_follow_on_the_mounted_arms(name: str, dof: int) -> None:
    problem = Problem.from_config(load_config(CONFIGS[name]))
    assert problem.robot.dof == dof and not problem.robot.planar
    S = problem.follower.mm.terms(problem.start_joint_angles(problem.attitude())).generalized_jacobian
    assert S.shape == (3, dof)
    result = problem.follow_from_attitude(problem.attitude())
    assert result.stop_reason in ("reached", "singularity")
    assert result.reached  # these tasks are chosen inside the reach and clear of a DS
    assert result.admissible and result.min_abs_measure >= problem.config.singularity.margin
    assert result.momentum_drift < 1e-10
    assert result.path_error_max < 1e-8
    np.testing.assert_allclose(result.end.ee, problem.path.end, atol=1e-8)


def test_six_d_task_holds_the_orientation_on_the_ur5() -> None:
    problem = Problem.from_config(load_config(REPO / "configs" / "ur5_spacecraft_pose.yaml"))
    joint_angles = problem.start_joint_angles(problem.attitude())
    assert problem.follower.mm.terms(joint_angles).generalized_jacobian.shape == (6, 6)
    result = problem.follow_from_attitude(problem.attitude())
    assert result.reached and result.admissible
    assert result.momentum_drift < 1e-10 and result.path_error_max < 1e-8
    assert result.extras["orientation_error_max"] < 1e-8
