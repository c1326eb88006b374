"""Property tests over random free-floating serial chains (hypothesis).

Each example is a spacecraft base (random mass, inertia and CM) carrying 2 to 7 revolute joints with random
axes (RX, RY, RZ or unaligned), offsets, masses and positive-definite inertias, built directly as a Pinocchio
model with a free-flyer root. One formulation is checked against another, in the spirit of SPART's tests:

- ⁰D (eq 1) is symmetric positive definite;
- the generalized Jacobian S (eq 7) from the centroidal map equals the one from CRBA's blocks;
- S q̇ is the end-effector velocity that Pinocchio gives for a zero-momentum motion (and the same from finite
  differences of that motion);
- the kinematic Jacobian matches finite differences;
- following a short path conserves the momentum.

The CRBA route, derived independently of ffsr_pin.model.momentum: with the base at the identity attitude, the first
six rows of the mass matrix M = crba(q) are the system's spatial momentum at the base origin, in the base frame:
[p; L_O] = M_b [v0; ω0; q̇] (M_b = M[:6]). Zero momentum (h_CM = 0 and a fixed CM) makes it vanish, so
[v0; ω0] = −M_bb⁻¹ M_bq q̇, and the end-effector velocity (the CM being still) is
ṙ_E = J_E,b [v0; ω0] + J_E,q q̇ = (J_E,q − J_E,b M_bb⁻¹ M_bq) q̇, i.e. S = J_E,q − J_E,b M_bb⁻¹ M_bq.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from ffsr_pin.follow.accurate import PathFollower
from ffsr_pin.model.momentum import MomentumModel, singularity_measure
from ffsr_pin.model.robot import FreeFloatingRobot, is_planar
from ffsr_pin.paths import Line

PROPERTY_SETTINGS = dict(deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])


# -- random chains ---------------------------------------------------------------------------------------------


def _rotation(rng: np.random.Generator, planar: bool) -> np.ndarray:
    if planar:
        return pin.exp3(np.array([0.0, 0.0, rng.uniform(-np.pi, np.pi)]))
    quat = rng.normal(size=4)
    return pin.Quaternion(*(quat / np.linalg.norm(quat))).matrix()


def _body(
    rng: np.random.Generator, mass_range: tuple[float, float], size_range: tuple[float, float], planar: bool
) -> pin.Inertia:
    """A rigid box of random mass [kg] and sides [m], rotated, with its CM at a random lever [m]."""
    mass = rng.uniform(*mass_range)
    x, y, z = rng.uniform(*size_range, size=3)
    principal = mass / 12.0 * np.diag([y * y + z * z, x * x + z * z, x * x + y * y])
    R = _rotation(rng, planar)
    lever = rng.uniform(-0.3, 0.3, size=3)
    if planar:
        lever[2] = 0.0  # every CM in the motion plane, so the system really is planar
    return pin.Inertia(mass, lever, R @ principal @ R.T)


def _placement(rng: np.random.Generator, reach: float, planar: bool) -> pin.SE3:
    translation = rng.uniform(-reach, reach, size=3)
    if planar:
        translation[2] = 0.0
    return pin.SE3(_rotation(rng, planar), translation)


def random_chain(kinds: list[str], seed: int, planar: bool) -> FreeFloatingRobot:
    """A free-floating chain with joints of the given kinds ('RX', 'RY', 'RZ', 'U' for an unaligned axis)."""
    rng = np.random.default_rng(seed)
    model = pin.Model()
    base = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root_joint")
    model.appendBodyToJoint(base, _body(rng, (20.0, 300.0), (0.5, 2.0), planar), pin.SE3.Identity())
    parent = base
    for k, kind in enumerate(kinds):
        if planar:
            joint = pin.JointModelRZ()
        elif kind == "U":
            axis = rng.normal(size=3)
            joint = pin.JointModelRevoluteUnaligned(axis / np.linalg.norm(axis))
        else:
            joint = getattr(pin, f"JointModel{kind}")()
        placement = _placement(rng, 1.0 if k == 0 else 0.6, planar)
        parent = model.addJoint(parent, joint, placement, f"joint{k + 1}")
        model.appendBodyToJoint(parent, _body(rng, (0.5, 15.0), (0.05, 0.6), planar), pin.SE3.Identity())
        model.addJointFrame(parent)
    ee = model.addFrame(pin.Frame("ee", parent, _placement(rng, 0.4, planar), pin.FrameType.OP_FRAME))
    return FreeFloatingRobot(
        model=model,
        data=model.createData(),
        end_effector="ee",
        ee_frame_id=ee,
        planar=planar,
        source="random chain",
        joint_names=[f"joint{k + 1}" for k in range(len(kinds))],
    )


@st.composite
def chains(draw, min_dof: int = 2, max_dof: int = 7):
    """(robot, joint angles [rad], seed) for a random chain; some 2- and 3-joint chains are planar."""
    dof = draw(st.integers(min_dof, max_dof))
    kinds = draw(st.lists(st.sampled_from(["RX", "RY", "RZ", "U"]), min_size=dof, max_size=dof))
    planar = dof <= 3 and draw(st.booleans())
    seed = draw(st.integers(0, 2**32 - 1))
    robot = random_chain(kinds, seed, planar)
    joint_angles = np.random.default_rng(seed + 1).uniform(-np.pi, np.pi, dof)
    return robot, joint_angles, seed


def crba_generalized_jacobian(robot: FreeFloatingRobot, joint_angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """S = J_E,q − J_E,b M_bb⁻¹ M_bq and the base-rate map −M_bb⁻¹ M_bq, at the identity attitude (module doc)."""
    model, data = robot.model, model_data(robot)
    q = robot.pinocchio_configuration(joint_angles, IDENTITY, np.array([0.3, -0.7, 1.1]))
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T  # crba fills the upper triangle
    base_map = -np.linalg.solve(M[:6, :6], M[:6, 6:])
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    J = pin.getFrameJacobian(model, data, robot.ee_frame_id, pin.LOCAL_WORLD_ALIGNED)[:3]
    return J[:, 6:] + J[:, :6] @ base_map, base_map


def model_data(robot: FreeFloatingRobot) -> pin.Data:
    return robot.model.createData()


def zero_momentum_velocity(robot: FreeFloatingRobot, q: np.ndarray, qdot: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Pinocchio's v for joint rates and base angular velocity (body frame), with the CM held still."""
    data = model_data(robot)
    J_com = pin.jacobianCenterOfMass(robot.model, data, q)  # ċ = J_com v (world frame)
    rest = np.concatenate([omega, qdot])
    v0 = -np.linalg.solve(J_com[:, :3], J_com[:, 3:] @ rest)
    return np.concatenate([v0, rest])


# -- properties ----------------------------------------------------------------------------------------------


@settings(max_examples=100, **PROPERTY_SETTINGS)
@given(chains())
def test_D_is_symmetric_positive_definite(chain) -> None:
    robot, joint_angles, _ = chain
    D = MomentumModel(robot).full_terms(joint_angles).D
    assert np.allclose(D, D.T, rtol=0.0, atol=1e-10 * np.abs(D).max())
    assert np.linalg.eigvalsh(0.5 * (D + D.T)).min() > 0.0


@settings(max_examples=100, **PROPERTY_SETTINGS)
@given(chains())
def test_generalized_jacobian_from_centroidal_map_equals_crba_blocks(chain) -> None:
    robot, joint_angles, _ = chain
    mm = MomentumModel(robot)
    terms = mm.full_terms(joint_angles)
    S_crba, base_map = crba_generalized_jacobian(robot, joint_angles)
    scale = max(1.0, np.abs(S_crba).max())
    np.testing.assert_allclose(terms.generalized_jacobian, S_crba, rtol=0.0, atol=1e-9 * scale)
    # The base angular rates of a zero-momentum motion: −D⁻¹ Dq (eq 1 with h = 0) against CRBA's rows.
    np.testing.assert_allclose(
        -np.linalg.solve(terms.D, terms.Dq), base_map[3:6], rtol=0.0, atol=1e-9 * max(1.0, np.abs(base_map).max())
    )
    assert robot.planar == is_planar(robot.model, robot.data, robot.dof)
    if robot.planar:  # the planar slices (section IV) are the in-plane rows of the spatial S
        sliced = mm.terms(joint_angles).generalized_jacobian
        np.testing.assert_allclose(sliced, S_crba[:2], rtol=0.0, atol=1e-9 * scale)


@settings(max_examples=100, **PROPERTY_SETTINGS)
@given(chains(), st.integers(0, 2**32 - 1))
def test_S_qdot_is_the_end_effector_velocity_under_zero_momentum(chain, seed: int) -> None:
    robot, joint_angles, _ = chain
    rng = np.random.default_rng(seed)
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    qdot = rng.uniform(-1.0, 1.0, robot.dof)
    terms = MomentumModel(robot).full_terms(joint_angles)
    omega = -np.linalg.solve(terms.D, terms.Dq @ qdot)  # eq (1) with h_CM = 0, base frame
    R0 = pin.Quaternion(quat[3], *quat[:3]).matrix()

    model, data = robot.model, model_data(robot)
    q = robot.pinocchio_configuration(joint_angles, quat, robot.base_position_for_fixed_cm(joint_angles, quat))
    v = zero_momentum_velocity(robot, q, qdot, omega)
    momentum = pin.computeCentroidalMomentum(model, data, q, v)
    scale = max(1.0, float(np.abs(terms.D).max()))
    assert np.linalg.norm(momentum.linear) < 1e-9 * robot.total_mass
    assert np.linalg.norm(momentum.angular) < 1e-9 * scale  # eq (1): zero angular momentum
    pin.forwardKinematics(model, data, q, v)
    pin.updateFramePlacements(model, data)
    ee_velocity = pin.getFrameVelocity(model, data, robot.ee_frame_id, pin.LOCAL_WORLD_ALIGNED).linear
    pin.centerOfMass(model, data, q, v)
    cm_velocity = data.vcom[0]
    np.testing.assert_allclose(
        ee_velocity - cm_velocity,
        R0 @ terms.generalized_jacobian @ qdot,
        rtol=0.0,
        atol=1e-9 * max(1.0, np.abs(ee_velocity).max()),
    )


@settings(max_examples=60, **PROPERTY_SETTINGS)
@given(chains(), st.integers(0, 2**32 - 1))
def test_jacobians_against_finite_differences(chain, seed: int) -> None:
    robot, joint_angles, _ = chain
    rng = np.random.default_rng(seed)
    mm = MomentumModel(robot)
    h = 1e-6
    # The kinematic Jacobian ∂p/∂q (base held still, CM-relative) used by inverse kinematics.
    J = mm.end_effector_jacobian(joint_angles)
    for k in range(robot.dof):
        step = np.zeros(robot.dof)
        step[k] = h
        fd = (mm.end_effector_position(joint_angles + step) - mm.end_effector_position(joint_angles - step)) / (2 * h)
        np.testing.assert_allclose(J[:, k], fd, rtol=0.0, atol=1e-7)
    # S q̇ as the rate of the inertial end-effector position along a zero-momentum motion:
    # r_E(t) = R0 exp(ω0 t) p(q + q̇ t), with ω0 = −D⁻¹ Dq q̇ (the CM stays at the origin).
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    R0 = pin.Quaternion(quat[3], *quat[:3]).matrix()
    qdot = rng.uniform(-1.0, 1.0, robot.dof)
    terms = mm.full_terms(joint_angles)
    omega = -np.linalg.solve(terms.D, terms.Dq @ qdot)

    def ee(t: float) -> np.ndarray:
        return R0 @ pin.exp3(omega * t) @ mm.end_effector_position(joint_angles + qdot * t)

    fd = (ee(h) - ee(-h)) / (2 * h)
    np.testing.assert_allclose(
        R0 @ terms.generalized_jacobian @ qdot, fd, rtol=0.0, atol=1e-7 * max(1.0, np.abs(fd).max())
    )


@settings(max_examples=60, **PROPERTY_SETTINGS)
@given(chains(), st.integers(0, 2**32 - 1))
def test_follow_conserves_momentum(chain, seed: int) -> None:
    robot, joint_angles, _ = chain
    rng = np.random.default_rng(seed)
    dims = 2 if robot.planar else 3
    assume(robot.planar or robot.dof >= 3)  # a spatial 2-joint arm cannot follow a 3-D line
    mm = MomentumModel(robot)
    measure = "generalized_jacobian" if robot.dof == dims else "manipulability"
    S = mm.terms(joint_angles).generalized_jacobian
    conditioning = np.linalg.svd(S, compute_uv=False)
    assume(conditioning[-1] > 1e-2 * conditioning[0])  # a start well clear of a DS
    start = mm.end_effector_position(joint_angles)[:dims]  # identity attitude: base frame = inertial axes
    direction = rng.normal(size=dims)
    end = start + 0.05 * direction / np.linalg.norm(direction)  # a 5 cm path
    follower = PathFollower(robot, Line(start, end, 10.0), measure=measure)
    result = follower.follow(joint_angles, IDENTITY, max_steps_hint=100.0)
    assert result.stop_reason in ("reached", "singularity", "stalled")
    assert result.path_error_max < 1e-8
    assert result.momentum_drift < 1e-10 * max(1.0, float(np.abs(mm.full_terms(joint_angles).D).max()))
    # Independently of the core's own check: rates of eq (8) at the integrated states give zero momentum.
    model, data = robot.model, model_data(robot)
    for k in np.linspace(0, len(result.fractions) - 2, 4).astype(int):
        q_arm, quat = result.joint_angles[k], result.quaternions[k]
        qdot, omega = follower.rates(result.fractions[k], q_arm, quat)
        q = robot.pinocchio_configuration(q_arm, quat, robot.base_position_for_fixed_cm(q_arm, quat))
        v = zero_momentum_velocity(robot, q, qdot, omega)
        h = pin.computeCentroidalMomentum(model, data, q, v).angular
        assert np.linalg.norm(h) < 1e-8 * max(1.0, float(np.abs(mm.full_terms(q_arm).D).max())) * max(
            1.0, np.abs(qdot).max()
        )
        assert abs(singularity_measure(mm, measure, q_arm)) > 0.0
    if result.reached:
        np.testing.assert_allclose(result.end.ee[:dims], end, atol=1e-8)
