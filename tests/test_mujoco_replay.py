"""The torques of ``ffsr torques --csv`` replayed in another engine: MuJoCo, loaded from ``ffsr info --urdf``.

The UR5 on its spacecraft (``configs/ur5_spacecraft.yaml``) is exported to URDF and loaded by MuJoCo's own URDF
importer, with three changes that make it the free-floating system of eq (3): a free joint on the spacecraft
(MuJoCo's URDF import fixes the root link to the world), gravity off, and no contacts. The fixed joints are kept
as bodies (``fusestatic`` off), so the end-effector frame ``tool0`` is a MuJoCo body.

MuJoCo then integrates its own forward dynamics (RK4, 1 ms steps) under the CSV's joint torques ``tau*_Nm``,
interpolated in time by a cubic spline through the CSV's samples and held over each step at its midpoint. No
Pinocchio call happens in the replay: the initial state comes from the CSV alone (q, q̇, the attitude ``e1 e2 e3
n`` and ⁰ω0), and MuJoCo's own centre of mass and momentum place the base so that the system CM is at the origin
with zero linear momentum.

Conventions that differ between the two engines (both checked below):
- MuJoCo's free-joint quaternion is (w, x, y, z); the CSV's Euler parameters are (e1, e2, e3, n), scalar last.
- MuJoCo's free-joint velocity is [linear velocity of the body origin in the world frame; angular velocity in the
  body frame]; Pinocchio's free-flyer velocity is [linear; angular], both in the body frame. ⁰ω0 is in the base
  frame, so it is MuJoCo's angular part as it stands; the linear part is not in the CSV and follows from zero
  linear momentum, which MuJoCo computes (``mj_subtreeVel``).

Tolerances. The replay is open loop: nothing steers the end-effector back to the path, so any difference between
the torques applied and the ones that made the plan drifts as a double integral. The torques are known only on
the CSV's grid (801 samples over 20 s, 25 ms apart), splined between them as ``ffsr torques`` does for its own ABA
replay. Measured: from rest MuJoCo's end-effector drifts by 3.8 nm from the plan and its joints by 8.1 nrad (the
base attitude 0.5 nrad); from mid-motion 0.85 nm and 1.9 nrad. (Before the redundant arm's q̈ was taken one-sided
at the rest ends, the CSV's torques there were 1.5e-5 N m instead of 0, and both engines drifted by 1.1 µm.) The
bounds are about ten times the drift from rest: 50 nm for the end-effector (1e-7 of the 0.45 m path) and 100 nrad
for the joints and the base attitude. A convention error costs far more (measured): the quaternion in Pinocchio's order turns the
base by 180° (1.3 m off); ⁰ω0 taken as a world-frame rate gives 0.45 mm, 0.35 mrad and an angular momentum of
2e-3 N m s from mid-motion; a base left without the linear velocity of zero momentum moves the CM by 17 mm.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest
import yaml
from scipy.interpolate import CubicSpline

from ffsr_pin.cli import main
from ffsr_pin.config import load_config
from ffsr_pin.problem import Problem

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "configs" / "ur5_spacecraft.yaml"
STEP = 1e-3
"""MuJoCo's time step [s]: 25 RK4 steps per CSV interval."""
EE_TOLERANCE = 5e-8
"""[m] end-effector from the planned one (see the module docstring)."""
JOINT_TOLERANCE = 1e-7
"""[rad] joint angles from the planned ones (see the module docstring)."""


class Plan:
    """The columns of ``ffsr torques --csv`` (K samples, N joints)."""

    def __init__(self, path: Path, joints: list[str]):
        with path.open(newline="") as stream:
            rows = list(csv.reader(stream))
        header, values = rows[0], np.array(rows[1:], dtype=float)
        n = len(joints)

        def columns(names: list[str]) -> np.ndarray:
            return values[:, [header.index(name) for name in names]]

        self.joints = joints
        self.times = values[:, header.index("time_s")]
        self.q = columns([f"q{i + 1}_rad" for i in range(n)])
        self.qdot = columns([f"qdot{i + 1}_rad_s" for i in range(n)])
        self.quaternion = columns(["e1", "e2", "e3", "n"])
        self.omega0 = columns([f"omega0_{axis}_rad_s" for axis in "xyz"])
        self.tau = columns([f"tau{i + 1}_Nm" for i in range(n)])
        self.ee = columns([f"ee_{axis}_m" for axis in "xyz"])


class Engine:
    """The exported URDF as a free-floating MuJoCo model (free joint on the spacecraft, gravity and contacts off)."""

    def __init__(self, urdf: Path, joints: list[str], base: str, end_effector: str):
        spec = mujoco.MjSpec.from_file(str(urdf))
        spec.compiler.fusestatic = False  # keep the fixed-joint links (the end-effector frame) as bodies
        spec.body(base).add_freejoint()
        spec.option.gravity = [0.0, 0.0, 0.0]
        spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
        spec.option.timestep = STEP
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.qpos = [int(self.model.joint(name).qposadr[0]) for name in joints]
        self.dof = [int(self.model.joint(name).dofadr[0]) for name in joints]
        self.base = self.model.body(base).id
        self.tool = self.model.body(end_effector).id

    def set_state(self, plan: Plan, k: int) -> None:
        """The CSV's state at sample k, with the system CM at the origin and zero linear momentum."""
        m, d = self.model, self.data
        d.qpos[:] = 0.0
        d.qvel[:] = 0.0
        e1, e2, e3, n = plan.quaternion[k]
        d.qpos[3:7] = [n, e1, e2, e3]  # MuJoCo: scalar first
        d.qpos[self.qpos] = plan.q[k]
        d.qvel[3:6] = plan.omega0[k]  # both engines: base angular velocity in the base frame
        d.qvel[self.dof] = plan.qdot[k]
        mujoco.mj_forward(m, d)
        d.qpos[0:3] = -d.subtree_com[0]  # a translation moves the CM by as much
        mujoco.mj_forward(m, d)
        mujoco.mj_subtreeVel(m, d)
        d.qvel[0:3] = -d.subtree_linvel[0]  # MuJoCo: base linear velocity in the world frame; shifts the CM's
        mujoco.mj_forward(m, d)
        mujoco.mj_subtreeVel(m, d)
        d.time = plan.times[k]

    def ee(self) -> np.ndarray:
        """The end-effector [m] in MuJoCo's world frame: the inertial frame, whose origin ``set_state`` put at the
        system CM (with zero linear momentum it stays there)."""
        return self.data.xpos[self.tool].copy()

    def momentum(self) -> tuple[np.ndarray, np.ndarray]:
        """(linear [N s], angular about the CM [N m s]) of the whole system (after ``mj_subtreeVel``)."""
        mass = float(self.model.body_subtreemass[0])
        return mass * self.data.subtree_linvel[0], self.data.subtree_angmom[0].copy()


@pytest.fixture(scope="module")
def exported(tmp_path_factory) -> tuple[Plan, Engine, Problem]:
    folder = tmp_path_factory.mktemp("mujoco")
    assert main(["info", str(CONFIG), "--urdf", str(folder / "ur5.urdf")]) == 0
    assert main(["torques", str(CONFIG), "--csv", str(folder / "ur5.csv")]) == 0
    problem = Problem.from_config(load_config(CONFIG), check_reach=False)
    joints = list(problem.robot.model.names)[2:]  # the CSV's joint order: Pinocchio's, after the root joint
    engine = Engine(
        folder / "ur5.urdf",
        joints,
        base="spacecraft",
        end_effector=problem.robot.model.frames[problem.robot.ee_frame_id].name,
    )
    return Plan(folder / "ur5.csv", joints), engine, problem


def world_inertia(mass: float, com: np.ndarray, rotation: np.ndarray, principal: np.ndarray) -> np.ndarray:
    """The 3×3 inertia [kg m²] about the world origin of a body with CM ``com`` and principal axes ``rotation``."""
    about_com = rotation @ np.diag(principal) @ rotation.T
    return about_com + mass * (com @ com * np.eye(3) - np.outer(com, com))


def test_mujoco_reads_the_export_with_pinocchios_masses_inertias_and_joints(exported, capsys):
    """Before any replay: MuJoCo's bodies, grouped by the joint that moves them, carry the masses, CMs and inertias
    of Pinocchio's joint bodies, and its joint axes pass where Pinocchio's do, in the plan's mid-motion configuration."""
    plan, engine, problem = exported
    m, d = engine.model, engine.data
    engine.set_state(plan, len(plan.times) // 2)
    model = problem.robot.model
    pin_data = model.createData()
    q = np.concatenate([d.qpos[0:3], d.qpos[[4, 5, 6, 3]], d.qpos[engine.qpos]])
    pin.forwardKinematics(model, pin_data, q)
    pin.computeJointJacobians(model, pin_data, q)
    moving = {engine.base: 1, **{int(m.jnt_bodyid[m.joint(name).id]): model.getJointId(name) for name in plan.joints}}
    assert len(moving) == model.njoints - 1
    for body, joint in moving.items():
        group = [b for b in range(1, m.nbody) if _moved_by(m, b) == body]
        mass = sum(m.body_mass[b] for b in group)
        com = sum(m.body_mass[b] * d.xipos[b] for b in group) / mass
        inertia = sum(
            world_inertia(m.body_mass[b], d.xipos[b], d.ximat[b].reshape(3, 3), m.body_inertia[b]) for b in group
        )
        theirs = pin_data.oMi[joint].act(model.inertias[joint])
        assert abs(mass - theirs.mass) <= 1e-12 * theirs.mass, model.names[joint]
        assert np.allclose(com, theirs.lever, atol=1e-12), model.names[joint]
        expected = world_inertia(theirs.mass, theirs.lever, np.eye(3), np.zeros(3)) + theirs.inertia
        assert np.allclose(inertia, expected, atol=1e-10), model.names[joint]
    for name in plan.joints:
        j = m.joint(name).id
        column = pin_data.J[:, model.idx_vs[model.getJointId(name)]]  # world frame: [v at the origin; ω]
        assert np.allclose(d.xaxis[j], column[3:], atol=1e-12) and np.allclose(
            np.cross(d.xanchor[j], d.xaxis[j]), column[:3], atol=1e-12
        ), name
    assert abs(m.body_subtreemass[0] - pin.computeTotalMass(model)) <= 1e-12 * m.body_subtreemass[0]
    assert np.allclose(m.dof_damping, 0) and np.allclose(m.dof_armature, 0) and np.allclose(m.dof_frictionloss, 0)


def _moved_by(m: mujoco.MjModel, body: int) -> int:
    """The nearest body at or above ``body`` that has a joint."""
    while body and m.body_jntnum[body] == 0:
        body = int(m.body_parentid[body])
    return body


def test_every_csv_state_has_the_zero_momentum_and_end_effector_mujoco_computes(exported, capsys):
    """Each CSV row, set in MuJoCo with the zero-linear-momentum base, has zero angular momentum about the CM (the
    configuration's h_CM) and its end-effector where the CSV says: the CSV's ⁰ω0 is the base-frame rate and its
    quaternion the base attitude, in MuJoCo's own kinematics."""
    plan, engine, _ = exported
    worst_h = worst_ee = scale = 0.0
    for k in range(0, len(plan.times), 8):
        engine.set_state(plan, k)
        _, angular = engine.momentum()
        worst_h = max(worst_h, float(np.linalg.norm(angular)))
        worst_ee = max(worst_ee, float(np.linalg.norm(engine.ee() - plan.ee[k])))
        # the base's own angular momentum, which the arm's must cancel [N m s]
        scale = max(scale, float(np.linalg.norm(engine.model.body_inertia[engine.base] * plan.omega0[k])))
    assert worst_ee <= 1e-12
    assert scale > 0.01 and worst_h <= 1e-12 * scale


@dataclass
class Replay:
    """MuJoCo's motion at the CSV's times from a start sample on: end-effector [m] (K×3, world frame), joint angles
    [rad] (K×N), base quaternions (e1, e2, e3, n) (K×4); the largest |h| [N m s] and CM offset [m] along it."""

    ee: np.ndarray
    q: np.ndarray
    quaternion: np.ndarray
    angular_momentum: float
    cm_offset: float


def replay(plan: Plan, engine: Engine, start: int) -> Replay:
    """MuJoCo under the CSV's torques from sample ``start`` to the end (no Pinocchio call)."""
    m, d = engine.model, engine.data
    engine.set_state(plan, start)
    torque = CubicSpline(plan.times, plan.tau, axis=0)
    ee, q, quaternion, worst_h, worst_cm = (
        [engine.ee()],
        [d.qpos[engine.qpos].copy()],
        [d.qpos[[4, 5, 6, 3]].copy()],
        0.0,
        0.0,
    )
    for t in plan.times[start + 1 :]:
        while d.time < t - STEP / 2:
            d.qfrc_applied[engine.dof] = torque(d.time + STEP / 2)  # held over the step at its midpoint
            mujoco.mj_step(m, d)
        mujoco.mj_forward(m, d)  # positions and CM of the state reached (mj_step leaves those of the step's start)
        mujoco.mj_subtreeVel(m, d)
        worst_h = max(worst_h, float(np.linalg.norm(engine.momentum()[1])))
        worst_cm = max(worst_cm, float(np.linalg.norm(d.subtree_com[0])))
        ee.append(engine.ee())
        q.append(d.qpos[engine.qpos].copy())
        quaternion.append(d.qpos[[4, 5, 6, 3]].copy())
    return Replay(np.array(ee), np.array(q), np.array(quaternion), worst_h, worst_cm)


def attitude_angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Geodesic angle [rad] between unit quaternions (rows; q and −q are one attitude): |a − b| = 2 sin(θ/4)."""
    chord = np.minimum(np.linalg.norm(a - b, axis=1), np.linalg.norm(a + b, axis=1))
    return 4.0 * np.arcsin(np.clip(chord / 2.0, 0.0, 1.0))


def segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    s = np.clip((points - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
    return np.linalg.norm(points - (a + s[:, None] * (b - a)), axis=1)


@pytest.mark.parametrize("start", ["rest", "fastest"])
def test_mujoco_replays_the_csv_torques_along_the_planned_path(exported, start, capsys):
    """From rest at A, and from the sample where the joints move fastest (so the base's velocity conventions
    matter), MuJoCo's end-effector follows the planned one and the straight path, and its joints and base attitude
    the planned ones, within the tolerances of the module docstring; MuJoCo's momentum stays zero."""
    plan, engine, _ = exported
    k0 = 0 if start == "rest" else int(np.argmax(np.linalg.norm(plan.qdot, axis=1)))
    assert start == "rest" or np.linalg.norm(plan.qdot[k0]) > 0.01
    motion = replay(plan, engine, k0)
    path = yaml.safe_load(CONFIG.read_text())["path"]
    off_path = segment_distance(motion.ee, np.array(path["start"]), np.array(path["end"]))
    assert np.max(np.linalg.norm(motion.ee - plan.ee[k0:], axis=1)) <= EE_TOLERANCE
    assert np.max(off_path) <= EE_TOLERANCE
    assert np.max(np.abs(motion.q - plan.q[k0:])) <= JOINT_TOLERANCE
    assert np.max(attitude_angle(motion.quaternion, plan.quaternion[k0:])) <= JOINT_TOLERANCE
    assert motion.angular_momentum <= 1e-10 and motion.cm_offset <= 1e-9


@pytest.mark.filterwarnings("ignore:.*triangle inequality")
def test_mujoco_refuses_example2_whose_link3_has_moments_no_rigid_body_has(tmp_path, capsys):
    """The README's word: Example 2 (the paper's Table II) is not replayed in MuJoCo, which checks that principal
    moments obey the triangle inequality; the paper's link 3 has [0.001, 1.7, 7.5] kg m²."""
    assert main(["info", str(ROOT / "configs" / "example2.yaml"), "--urdf", str(tmp_path / "example2.urdf")]) == 0
    with pytest.raises(ValueError, match=r"A \+ B >= C[\s\S]*link3"):
        mujoco.MjSpec.from_file(str(tmp_path / "example2.urdf")).compile()
