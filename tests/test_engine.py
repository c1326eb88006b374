"""The batched engine against the per-sample references: eq (8), the IK branch, events and classifications."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ffsr_pin.analysis.classify import classify, classify_chunk, scan_problem
from ffsr_pin.config import load_config
from ffsr_pin.follow.engine import BatchFollower
from ffsr_pin.follow.engine.rates import BatchModel
from ffsr_pin.follow.ik.start import batch_start_joint_angles
from ffsr_pin.model import attitude as att
from ffsr_pin.model.momentum import singularity_measure, solve_rates
from ffsr_pin.model.so3 import so3_grid
from ffsr_pin.problem import Problem

EPS0 = [0.2, 0.5, 0.3, -0.7874]  # the paper's random attitude of Example 2 (singular at C)
PAPER_INITIAL = [0.0431, -0.3657, -0.3598, -0.8573]
TIGHT = dict(rtol=1e-10, atol=1e-12)


@pytest.fixture(scope="module")
def config2(root):
    return load_config(root / "configs" / "example2.yaml")


@pytest.fixture(scope="module")
def scan2(config2):
    return scan_problem(config2)


def _random_attitudes(rng, count: int, planar: bool) -> np.ndarray:
    if planar:
        return np.array([att.planar_quaternion(t) for t in rng.uniform(0, 2 * np.pi, count)])
    quats = rng.normal(size=(count, 4))
    return quats / np.linalg.norm(quats, axis=1)[:, None]


@pytest.mark.parametrize("name", ["example1", "example2"])
def test_batched_rates_and_measures_equal_the_momentum_layer(name, request):
    """Eq (8) and every measure, batched, against momentum.solve_rates at random states (1e-10)."""
    problem = request.getfixturevalue(name)
    mm = problem.follower.mm
    bm = BatchModel(mm)
    rng = np.random.default_rng(11)
    K = 64
    joints = rng.uniform(-np.pi, np.pi, (K, mm.dof))
    quats = _random_attitudes(rng, K, mm.robot.planar)
    h_cm = np.array([0.0, 0.0, 0.7]) if mm.robot.planar else np.array([0.3, -0.2, 0.5])
    velocity = rng.normal(size=(K, 3))
    if mm.robot.planar:
        velocity[:, 2] = 0.0
    terms = bm.terms(joints)
    with_positions = bm.terms(joints, positions=True)
    assert terms.ee is None
    for name in ("D", "Dq", "J11", "J12"):  # the position's Pinocchio call changes none of the other terms
        np.testing.assert_array_equal(getattr(with_positions, name), getattr(terms, name))
    r, r_qdot, r_omega = bm.scaled_rates(terms, quats, h_cm, velocity)
    measures = ["augmented", "generalized_jacobian"] + ([] if mm.robot.planar else ["in_plane"])
    batched = {m: bm.measure(m, terms) for m in measures}
    for k in range(K):
        reference = solve_rates(mm, mm.terms(joints[k]), att.rotation_matrix(quats[k]), h_cm, velocity[k])
        np.testing.assert_allclose(r_qdot[k] / r[k], reference.qdot, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(r_omega[k] / r[k], reference.omega, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(with_positions.ee[k], mm.terms(joints[k]).ee, rtol=1e-12, atol=1e-12)
        for m in measures:
            assert batched[m][k] == pytest.approx(singularity_measure(mm, m, joints[k]), rel=1e-10, abs=1e-10)


@pytest.mark.parametrize("name", ["example1", "example2"])
def test_the_pass_jacobians_move_the_end_effector_with_the_base_one_for_one(name, request):
    """At the pass's base pose (origin, identity attitude) ∂v_E/∂v0 is exactly I: what BatchModel.terms adds its
    eq (2) term in v0 by, instead of multiplying by that block (rates.py's module doc)."""
    bm = BatchModel(request.getfixturevalue(name).follower.mm)
    joints = np.random.default_rng(3).uniform(-np.pi, np.pi, (32, bm.dof))
    _, J, _ = bm._pinocchio_pass(joints, positions=False)
    np.testing.assert_array_equal(J[:, :3, :3], np.broadcast_to(np.eye(3), (32, 3, 3)))


def test_wide_S_rates_are_the_minimum_norm_solution(root):
    """A 7-joint arm (3×7 S): the batched rates equal the per-sample minimum-norm ones."""
    problem = Problem.from_config(load_config(root / "configs" / "panda_spacecraft.yaml"))
    mm = problem.follower.mm
    bm = BatchModel(mm)
    rng = np.random.default_rng(5)
    joints = rng.uniform(-1.5, 1.5, (16, mm.dof))
    quats = _random_attitudes(rng, 16, False)
    velocity = rng.normal(size=(16, 3))
    terms = bm.terms(joints)
    r, r_qdot, _ = bm.scaled_rates(terms, quats, np.zeros(3), velocity)
    manipulability = bm.measure("manipulability", terms)
    for k in range(16):
        reference = solve_rates(mm, mm.terms(joints[k]), att.rotation_matrix(quats[k]), np.zeros(3), velocity[k])
        np.testing.assert_allclose(r_qdot[k] / r[k], reference.qdot, rtol=1e-9, atol=1e-10)
        assert manipulability[k] == pytest.approx(singularity_measure(mm, "manipulability", joints[k]), rel=1e-10)


@pytest.mark.parametrize("name", ["example1", "example2"])
def test_batched_ik_finds_the_configured_branch(name, request):
    problem = request.getfixturevalue(name)
    rng = np.random.default_rng(2)
    quats = _random_attitudes(rng, 24, problem.robot.planar)
    batched = batch_start_joint_angles(problem, quats)
    found = 0
    for quaternion, q in zip(quats, batched):
        try:
            expected = problem.start_joint_angles(quaternion)
        except Exception:  # no branch at this attitude: the batched search must not invent one
            assert q is None
            continue
        if q is not None:
            found += 1
            np.testing.assert_allclose(q, expected, atol=1e-8)
    assert found >= 20


@pytest.mark.parametrize(
    "name, attitude",
    [("example1", att.planar_quaternion(np.radians(150.0))), ("example2", att.check_quaternion(EPS0))],
)
def test_singular_point_is_located_like_the_follower(name, attitude, request):
    """θ0 = 150° (Example 1) and the paper's eps0 (Example 2) meet a DS: the same point within 1e-6 m."""
    problem = request.getfixturevalue(name)
    q0 = problem.start_joint_angles(attitude)
    reference = problem.follower.follow(q0, attitude)
    assert reference.stop_reason == "singularity"
    result = BatchFollower(problem.follower, tolerances=TIGHT).follow(q0[None], attitude[None])
    assert result.stop_reason == ["singularity"] and not result.reached[0]
    d = reference.singular_point.size
    assert np.linalg.norm(result.singular_point[0, :d] - reference.singular_point) < 1e-6
    assert result.stop_fraction[0] == pytest.approx(reference.stop_fraction, abs=1e-6)
    assert result.min_abs_measure[0] == 0.0


def test_pointing_stop_is_located_like_the_follower(example1):
    """A keep-in cone that θ0 = 10° leaves along Example 1's path: the same stop, cone and end attitude."""
    from ffsr_pin.model.pointing import KeepIn

    cone = KeepIn("antenna", np.array([1.0, 0.0, 0.0]), np.array([np.sqrt(0.5), -np.sqrt(0.5), 0.0]), 100.0)
    problem = example1.variant(None, pointing=(cone,))
    attitude = att.planar_quaternion(np.radians(10.0))
    q0 = problem.start_joint_angles(attitude)
    reference = problem.follower.follow(q0, attitude)
    assert reference.stop_reason == "pointing"
    result = BatchFollower(problem.follower, tolerances=TIGHT).follow(q0[None], attitude[None])
    assert result.stop_reason == ["pointing"] and result.pointing_stop == ["antenna"] and not result.admissible[0]
    assert result.stop_fraction[0] == pytest.approx(reference.stop_fraction, abs=1e-6)
    assert att.same_attitude_distance(result.end_quaternions[0], reference.end.quaternion) < 1e-7
    assert result.pointing_min_deg[0, 0] == reference.pointing[0].min_margin_deg == 0.0


def test_timed_integration_with_momentum_matches_the_follower(root, example1):
    """h_CM ≠ 0: the integration runs in time through path.time_law; its end state is the follower's."""
    config = dataclasses.replace(example1.config, momentum=[0.0, 0.0, 2.0])
    problem = Problem.from_config(config)
    assert problem.follower.timed
    attitude = att.planar_quaternion(np.radians(10.0))
    q0 = problem.start_joint_angles(attitude)
    reference = problem.follower.follow(q0, attitude)
    result = BatchFollower(problem.follower, tolerances=TIGHT).follow(q0[None], attitude[None])
    assert result.stop_reason[0] == reference.stop_reason
    np.testing.assert_allclose(result.end_joint_angles[0], reference.end.joint_angles, atol=1e-7)
    assert att.same_attitude_distance(result.end_quaternions[0], reference.end.quaternion) < 1e-7
    assert result.min_abs_measure[0] == pytest.approx(reference.min_abs_measure, rel=1e-4)


def test_backwards_from_a_mid_path_state(example2):
    """to='start' from a fraction inside the path (the spatial plan integrates tangent states back to A)."""
    attitude = att.check_quaternion(PAPER_INITIAL)
    q0 = example2.start_joint_angles(attitude)
    forward = example2.follower.follow(q0, attitude)
    k = len(forward.fractions) // 2
    state = (forward.joint_angles[k], forward.quaternions[k], forward.fractions[k])
    reference = example2.follower.follow(*state[:2], start_fraction=state[2], to="start")
    result = BatchFollower(example2.follower, tolerances=TIGHT).follow(
        state[0][None], state[1][None], state[2], to="start"
    )
    assert result.reached[0] and reference.reached
    np.testing.assert_allclose(result.end_joint_angles[0], reference.end.joint_angles, atol=1e-7)
    np.testing.assert_allclose(result.end_joint_angles[0], q0, atol=1e-6)


def test_paper_attitudes_are_classified(scan2):
    singular, inside = classify_chunk(
        scan2, np.array([att.check_quaternion(EPS0), att.check_quaternion(PAPER_INITIAL)])
    )
    assert not singular.admissible and singular.stop_reason == "margin" and singular.stop_fraction < 0.568
    assert not inside.admissible and inside.stop_reason == "margin"
    (reaching,) = classify_chunk(scan2, att.check_quaternion(PAPER_INITIAL)[None], stop_at_margin=False)
    assert reaching.reached and not reaching.admissible  # the paper's start reaches B (just inside the margin: -4.975)
    assert reaching.min_abs_measure == pytest.approx(4.975, abs=2e-3)


def test_batched_and_per_sample_classify_256_of_the_4096_samples_alike(example2, scan2):
    """≥ 99.5 % of a random 256 of the 4096 Example-2 samples agree (at most one disagreement); a disagreement lies
    within 1 % of S0. (512 samples: ``scripts/check_agreement.py configs/example2.yaml --samples 512``.)

    The reference for the 256 is the per-sample follower with the scan's tolerances (DOP853, rtol 1e-6, 12
    substeps): the accurate tolerances take ~0.1–0.2 s per sample, too long for 256 in a test; a random 48 of
    them are also followed with the accurate tolerances.
    """
    quats = so3_grid(4096)
    chosen = np.random.default_rng(0).choice(4096, 256, replace=False)
    batched = classify_chunk(scan2, quats[chosen])
    S0 = abs(scan2.follower.margin)

    def compare(reference, samples) -> int:
        """Disagreements; each must be a near miss: followed to B without stopping at the margin (a sample
        stopped there has min |measure| = S0 by construction), the accurate follower's min |measure| is within 1 %
        of S0."""
        disagree = 0
        for a, b in zip(samples, reference):
            if a.admissible != b.admissible:
                disagree += 1
                through = classify(example2, a.quaternion, stop_at_margin=False)
                assert abs(through.min_abs_measure - S0) < 0.01 * S0, (a, b, through)
        return disagree

    per_sample = [classify(scan2, q) for q in quats[chosen]]
    assert compare(per_sample, batched) <= 0.005 * 256
    assert sum(s.admissible for s in batched) > 150  # both classes are represented (300 of 512 before)
    few = np.random.default_rng(1).choice(256, 48, replace=False)
    accurate = [classify(example2, quats[chosen][k]) for k in few]
    assert compare(accurate, [batched[k] for k in few]) == 0
    both = [(batched[k], b) for k, b in zip(few, accurate) if b.reached and batched[k].reached]
    assert max(abs(a.min_abs_measure - b.min_abs_measure) for a, b in both) < 0.01 * S0


def test_rest_fractions_stop_and_restart_the_integration(example2):
    """On a polyline p′ jumps at the waypoint, where the motion is at rest: the engine stops and restarts there,
    and ends where the accurate follower ends, with h_CM = 0 (σ domain) and ≠ 0 (time domain)."""
    from ffsr_pin.follow.accurate import PathFollower
    from ffsr_pin.paths.polyline import Polyline

    robot, f = example2.robot, example2.follower
    a, b = f.path.start, f.path.end
    m = 0.5 * (a + b) + np.array([0.05, -0.05, 0.08])
    path = Polyline([a, m, b], 200.0)
    assert path.rest_fractions.size == 3
    attitude = att.check_quaternion(PAPER_INITIAL)
    q0 = example2.start_joint_angles(attitude)
    for h_cm in (None, np.array([0.0, 0.0, 0.05])):
        follower = PathFollower(robot, path, f.measure_name, f.margin, h_cm)
        reference = follower.follow(q0, attitude)
        result = BatchFollower(follower, tolerances=TIGHT).follow(q0[None], attitude[None])
        assert result.stop_reason == [reference.stop_reason] == ["reached"]
        np.testing.assert_allclose(result.end_joint_angles[0], reference.end.joint_angles, atol=1e-7)
        assert att.same_attitude_distance(result.end_quaternions[0], reference.end.quaternion) < 1e-7
        # min |S| is sampled (8 points per step in the follower, 3 and a parabola's vertex in the engine): 1e-3.
        assert result.min_abs_measure[0] == pytest.approx(reference.min_abs_measure, rel=1e-3)


def test_a_refilled_window_classifies_as_the_whole_lockstep(scan2):
    """The continuous batch (a window of 16 refilled from the queue as samples finish) against all 96 samples in
    one lockstep: each sample's integration is its own, and every stacked operation gives a row the same numbers
    whatever its place in the stack, so every outcome is the same to the bit."""
    from ffsr_pin.follow.engine import engine_for
    from ffsr_pin.follow.ik.start import start_states

    quats = so3_grid(4096)[np.random.default_rng(3).choice(4096, 96, replace=False)]
    joints, _ = start_states(scan2, quats)
    ok = [k for k, q in enumerate(joints) if q is not None]
    Q, E = np.array([joints[k] for k in ok]), quats[ok]
    engine = engine_for(scan2)
    window = engine.window
    try:
        engine.window = 16
        refilled = engine.follow(Q, E, stop_at_margin=True)
        engine.window = len(ok)
        lockstep = engine.follow(Q, E, stop_at_margin=True)
    finally:
        engine.window = window
    assert refilled.stop_reason == lockstep.stop_reason
    assert len(set(lockstep.stop_reason)) > 1  # more than one way to end: the samples finish at different steps
    np.testing.assert_array_equal(refilled.admissible, lockstep.admissible)
    np.testing.assert_array_equal(refilled.steps, lockstep.steps)
    np.testing.assert_array_equal(refilled.min_abs_measure, lockstep.min_abs_measure)
    np.testing.assert_array_equal(refilled.stop_fraction, lockstep.stop_fraction)
    np.testing.assert_array_equal(refilled.end_quaternions, lockstep.end_quaternions)
    np.testing.assert_array_equal(refilled.end_joint_angles, lockstep.end_joint_angles)
