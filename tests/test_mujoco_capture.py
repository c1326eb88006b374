"""The braking after a grasp replayed in MuJoCo, from the stack URDF that ``ffsr info --urdf F --with-target`` writes.

The stack (the target fixed at the grasp, :mod:`ffsr_pin.capture.urdf`) is loaded by MuJoCo's URDF importer as
tests/test_mujoco_replay.py loads the robot alone (a free joint on the base, gravity and contacts off, fixed links
kept as bodies). The braking is planned on :func:`ffsr_pin.capture.locked.locked_stack` from a state where the stack
carries momentum (as after a capture: p ≠ 0, h ≠ 0), and MuJoCo integrates its own dynamics under the braking's joint
torques, splined in time and held over each RK4 step (at most 1 ms, a whole number of them per braking sample, so
that MuJoCo's clock meets the samples: a step that straddles a sample costs half a step of motion, 5e-5 m here) at
its midpoint. Bound: 0.1 mm on the end-effector (the
issue's); measured: 0.7 nm (Example 1's stack) and 1.2 nm (the UR5's).
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from scipy.interpolate import CubicSpline

from ffsr_pin.capture.braking import brake
from ffsr_pin.capture.locked import locked_stack
from ffsr_pin.cli import main
from ffsr_pin.config import load_config
from ffsr_pin.model import attitude as att
from ffsr_pin.model.robot import ARM_Q, ARM_V
from ffsr_pin.problem import Problem
from tests.test_mujoco_replay import STEP, Engine

ROOT = Path(__file__).resolve().parent.parent
EE_TOLERANCE = 1e-4
"""[m] MuJoCo's end-effector from the planned braking (the issue's 0.1 mm)."""


@pytest.fixture(scope="module", params=["example1_capture", "ur5_capture"])
def exported(request, tmp_path_factory):
    config_path = ROOT / "configs" / f"{request.param}.yaml"
    urdf = tmp_path_factory.mktemp("stack") / "stack.urdf"
    assert main(["info", str(config_path), "--urdf", str(urdf), "--with-target"]) == 0
    config = load_config(config_path)
    robot = Problem.from_config(config, check_reach=False).robot
    stack = locked_stack(robot, config.target)
    rng = np.random.default_rng(11)
    q0 = robot.pinocchio_configuration(rng.uniform(-1.0, 1.0, robot.dof), att.normalised(rng.normal(size=4)))
    v0 = rng.normal(size=robot.model.nv) * 0.05
    if robot.planar:
        q0[3:7] = att.planar_quaternion(0.3)
        v0[[2, 3, 4]] = 0.0
    braking = brake(stack, q0, v0, max_torque=5.0, measure="augmented" if robot.planar else "manipulability")
    base = _root_link(urdf)
    joints = list(robot.model.names)[2:]
    engine = Engine(urdf, joints, base=base, end_effector=robot.end_effector)
    return stack, braking, engine, urdf


def _root_link(urdf: Path) -> str:
    from lxml import etree

    root = etree.parse(str(urdf)).getroot()
    children = {joint.find("child").get("link") for joint in root.findall("joint")}
    return next(link.get("name") for link in root.findall("link") if link.get("name") not in children)


def test_pinocchio_reads_the_stack_urdf_as_the_locked_stack(exported):
    stack, braking, _, urdf = exported
    model = pin.buildModelFromUrdf(str(urdf), root_joint=pin.JointModelFreeFlyer())
    q = braking.configurations[len(braking.times) // 2]
    mine, theirs = stack.model.createData(), model.createData()
    M1, M2 = pin.crba(stack.model, mine, q), pin.crba(model, theirs, q)
    assert np.allclose(M1, M2, atol=1e-10 * np.abs(M1).max())
    name = f"{stack.model.frames[-1].name}"  # the grasp frame, last added
    pin.framesForwardKinematics(stack.model, mine, q)
    pin.framesForwardKinematics(model, theirs, q)
    assert np.allclose(
        mine.oMf[stack.model.getFrameId(name)].homogeneous, theirs.oMf[model.getFrameId(name)].homogeneous
    )


def test_mujoco_replays_the_braking_torques_within_a_tenth_of_a_millimetre(exported):
    stack, braking, engine, _ = exported
    m, d = engine.model, engine.data
    q0, v0 = braking.configurations[0], braking.velocities[0]
    d.qpos[:] = 0.0
    d.qvel[:] = 0.0
    d.qpos[0:3] = q0[0:3]
    e1, e2, e3, n = q0[3:7]
    d.qpos[3:7] = [n, e1, e2, e3]  # MuJoCo: scalar first
    d.qpos[engine.qpos] = q0[ARM_Q]
    d.qvel[0:3] = att.rotation_matrix(q0[3:7]) @ v0[0:3]  # MuJoCo: the base's linear velocity in the world frame
    d.qvel[3:6] = v0[3:6]  # both: the base's angular velocity in its own frame
    d.qvel[engine.dof] = v0[ARM_V]
    mujoco.mj_forward(m, d)
    assert np.linalg.norm(engine.ee() - braking.ee[0]) < 1e-12
    torque = CubicSpline(braking.times, braking.torques, axis=0)
    interval = braking.times[1] - braking.times[0]
    step = interval / np.ceil(interval / STEP)  # a whole number of steps per sample: MuJoCo's time meets the plan's
    m.opt.timestep = step
    worst = 0.0
    for k, t in enumerate(braking.times[1:], start=1):
        while d.time < t - step / 2:
            d.qfrc_applied[engine.dof] = torque(d.time + step / 2)
            mujoco.mj_step(m, d)
        mujoco.mj_forward(m, d)
        worst = max(worst, float(np.linalg.norm(engine.ee() - braking.ee[k])))
    print(f"MuJoCo replay of a {braking.duration:.3g} s braking: end-effector within {worst:.3g} m")
    assert worst <= EE_TOLERANCE
    assert np.abs(d.qvel[engine.dof]).max() < 1e-4  # at rest
