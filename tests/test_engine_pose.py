"""The batched engine on 6-D (pose) tasks and with damped least squares, against the momentum layer and the
per-sample follower (the accurate reference)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from ffsr_pin.analysis.classify import classify, classify_chunk, scan_problem
from ffsr_pin.config import load_config
from ffsr_pin.follow.accurate import PathFollower
from ffsr_pin.follow.engine import BatchFollower, engine_for
from ffsr_pin.follow.engine.rates import BatchModel
from ffsr_pin.follow.ik.start import batch_start_joint_angles
from ffsr_pin.model import attitude as att
from ffsr_pin.model.momentum import MomentumModel, singularity_measure, solve_rates
from ffsr_pin.problem import Problem

TIGHT = dict(rtol=1e-10, atol=1e-12)
IK_SEEDS = 4
"""Starts of the IK at A in these tests: any solution is a start of a redundant arm's pose task."""


@pytest.fixture(scope="module")
def ur5_pose(root):
    return Problem.from_config(load_config(root / "configs" / "ur5_spacecraft_pose.yaml"))


def random_attitudes(count: int, seed: int) -> np.ndarray:
    quats = np.random.default_rng(seed).normal(size=(count, 4))
    return quats / np.linalg.norm(quats, axis=1)[:, None]


def starts(problem, quats: np.ndarray, bm: BatchModel) -> tuple[np.ndarray, np.ndarray]:
    """(joint angles, attitudes) of the attitudes with a start at A."""
    joints = batch_start_joint_angles(problem, quats, bm, seeds=IK_SEEDS)
    ok = [k for k, q in enumerate(joints) if q is not None]
    return np.array([joints[k] for k in ok]), quats[ok]


def assert_ends_alike(engine: BatchFollower, follower: PathFollower, joints: np.ndarray, quats: np.ndarray):
    """The engine's follow from each state ends as the per-sample follower's does (reason, joint angles, attitude)."""
    result = engine.follow(joints, quats)
    for k in range(len(quats)):
        reference = follower.follow(joints[k], quats[k])
        assert result.stop_reason[k] == reference.stop_reason
        np.testing.assert_allclose(result.end_joint_angles[k], reference.end.joint_angles, atol=1e-6)
        sign = np.sign(result.end_quaternions[k] @ reference.end.quaternion)
        np.testing.assert_allclose(sign * result.end_quaternions[k], reference.end.quaternion, atol=1e-7)
    return result


@pytest.mark.parametrize("damping", [0.0, 0.05])
def test_pose_rates_and_measures_equal_the_momentum_layer(ur5_pose, damping):
    """Eq (8) of the 6×6 S with ω_E, undamped and damped, and det S, batched, against momentum.solve_rates."""
    mm = ur5_pose.follower.mm
    assert mm.orientation_task and mm.task_rows == 6
    bm = BatchModel(mm, damping)
    rng = np.random.default_rng(3)
    K = 16
    joints = rng.uniform(-np.pi, np.pi, (K, mm.dof))
    quats = random_attitudes(K, 4)
    h_cm = np.array([0.3, -0.2, 0.5])
    velocity, angular = rng.normal(size=(K, 3)), rng.normal(size=(K, 3))
    terms = bm.terms(joints)
    r, r_qdot, r_omega = bm.scaled_rates(terms, quats, h_cm, velocity, angular)
    measures = {m: bm.measure(m, terms) for m in ("generalized_jacobian", "augmented")}
    for k in range(K):
        reference = solve_rates(
            mm, mm.terms(joints[k]), att.rotation_matrix(quats[k]), h_cm, velocity[k], damping, angular[k]
        )
        np.testing.assert_allclose(r_qdot[k] / r[k], reference.qdot, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(r_omega[k] / r[k], reference.omega, rtol=1e-9, atol=1e-9)
        for m, values in measures.items():
            assert values[k] == pytest.approx(singularity_measure(mm, m, joints[k]), rel=1e-9, abs=1e-12)
    if damping:
        np.testing.assert_array_equal(r, 1.0)


def test_planar_pose_rows_equal_the_momentum_layer(example1):
    """A planar pose task stacks one angular row (x, y and the angle): the batched J11 and J12 equal the momentum
    layer's (Example 1's 2 joints are too few to follow such a task, but its rows are defined)."""
    mm = MomentumModel(example1.robot, orientation_task=True)
    bm = BatchModel(mm)
    joints = np.random.default_rng(1).uniform(-np.pi, np.pi, (8, 2))
    terms = bm.terms(joints)
    for k in range(8):
        reference = mm.terms(joints[k])
        np.testing.assert_allclose(terms.J11[k], reference.J11, atol=1e-12)
        np.testing.assert_allclose(terms.J12[k], reference.J12, atol=1e-12)


def test_slerp_ends_where_the_accurate_follower_ends(ur5_pose):
    """A slerp of the end-effector to another orientation at B (each sample's ω_E from its own start), followed
    with tight tolerances: the same end states as the per-sample follower, and the end orientation reached."""
    base = ur5_pose.follower
    follower = PathFollower(
        base.robot,
        base.path,
        base.measure_name,
        base.margin,
        orientation="slerp",
        end_rotation=pin.rpy.rpyToMatrix(0.3, -0.2, 0.5),
    )
    engine = BatchFollower(follower, tolerances=TIGHT)
    joints, quats = starts(ur5_pose, random_attitudes(24, 6), engine.bm)
    joints, quats = joints[:4], quats[:4]
    result = assert_ends_alike(engine, follower, joints, quats)
    for k in np.flatnonzero(result.reached):
        end = follower.ee_rotation_inertial(result.end_joint_angles[k], result.end_quaternions[k])
        assert np.linalg.norm(pin.log3(end @ follower.end_rotation.T)) < 1e-6


def test_waypoint_orientations_on_a_spline_end_where_the_accurate_follower_ends(ur5_pose):
    """One orientation per waypoint of a spline (ω_E jumps at its middle waypoint, which is no rest point): the
    engine breaks its spans there too, and ends where the per-sample follower ends."""
    from ffsr_pin.paths.spline import Spline

    base = ur5_pose.follower
    a, b = base.path.start, base.path.end
    path = Spline([a, 0.5 * (a + b) + np.array([0.02, 0.05, 0.03]), b], base.path.duration)
    rotations = [pin.rpy.rpyToMatrix(0.2, 0.1, -0.3), pin.rpy.rpyToMatrix(-0.1, 0.25, 0.2)]
    follower = PathFollower(
        base.robot, path, base.measure_name, base.margin, orientation="waypoints", waypoint_rotations=rotations
    )
    engine = BatchFollower(follower, tolerances=TIGHT)
    _, first_end, _ = engine._span(np.zeros(1), 1.0, np.zeros(1, dtype=int))
    assert first_end[0] == path.waypoint_fractions[1] < 1.0  # the first span ends at the middle waypoint
    joints, quats = starts(ur5_pose, random_attitudes(24, 9), engine.bm)
    joints, quats = joints[:3], quats[:3]
    assert_ends_alike(engine, follower, joints, quats)


def test_128_ur5_pose_attitudes_are_classified_like_the_accurate_follower(ur5_pose):
    """The engine (the scan's tolerances) against the per-sample follower with the same tolerances; where they
    disagree the accurate follower (ACCURATE tolerances, not stopped at the margin) decides. ≥ 99.5 % of the
    attitudes with a start agree with it, and a disagreement lies within 1 % of S0 of its min |measure|.

    (Among 512 such attitudes one is where the per-sample follower with the scan's tolerances meets a DS at the
    very end of the path, which the accurate one does not: there the engine agrees with the accurate one.)"""
    scan = scan_problem(ur5_pose)
    engine = engine_for(scan)
    assert engine is not None
    joints, quats = starts(scan, random_attitudes(128, 1), engine.bm)
    assert len(quats) >= 30
    batched = engine.follow(joints, quats, stop_at_margin=True)
    S0 = abs(scan.follower.margin)
    disagree = 0
    for k in range(len(quats)):
        if scan.follower.follow(joints[k], quats[k], stop_at_margin=True).admissible == batched.admissible[k]:
            continue
        accurate = ur5_pose.follower.follow(joints[k], quats[k])
        if accurate.admissible != batched.admissible[k]:
            disagree += 1
            assert abs(accurate.min_abs_measure - S0) < 0.01 * S0
    assert disagree <= 0.005 * len(quats)
    assert 0 < batched.admissible.sum() < len(quats)


def test_damped_least_squares_is_batched_and_classifies_like_the_follower(example1):
    """With singularity.damping the engine applies (it fell back to the per-sample follower before): it passes the
    DS without stopping, as the follower does, and classifies the same."""
    config = dataclasses.replace(
        example1.config, singularity=dataclasses.replace(example1.config.singularity, damping=0.3)
    )
    problem = Problem.from_config(config)
    assert engine_for(problem) is not None
    quats = np.array([att.planar_quaternion(np.radians(t)) for t in (10.0, 150.0, 200.0, 300.0)])
    samples = classify_chunk(problem, quats, stop_at_margin=False)
    for quat, sample in zip(quats, samples):
        reference = classify(problem, quat, stop_at_margin=False)
        assert sample.admissible == reference.admissible and sample.stop_reason == reference.stop_reason
        assert sample.min_abs_measure == pytest.approx(reference.min_abs_measure, rel=1e-4)
    assert samples[1].reached  # θ0 = 150° meets the DS at C without damping; damped, it passes
