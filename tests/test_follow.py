"""Path following, eqs (8)–(9), against the paper's two examples (numbers from paper-facts.md)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from ffsr_pin.errors import SingularStartError, UnreachableError
from ffsr_pin.model import attitude as att

PAPER_TANGENT_Q = np.array([0.1, 2.3, -2.9417])
PAPER_TANGENT_QUAT = [0.0697, -0.4808, -0.3066, -0.8186]
PAPER_INITIAL_QUAT = np.array([0.0431, -0.3657, -0.3598, -0.8573])


def _follow_from(problem, quat):
    quat = np.asarray(quat, dtype=float)
    return problem.follower.follow(problem.start_joint_angles(quat), quat)


def test_example1_theta0_150_meets_a_singularity_at_C(example1):
    result = _follow_from(example1, att.planar_quaternion(np.radians(150)))
    assert not result.reached and not result.admissible
    assert result.stop_reason == "singularity"
    # paper-facts.md: C ≈ (0.7251, 0.6374); the test demands 5 mm, the regularised integration gets ~1e-4 m.
    assert np.linalg.norm(result.singular_point[:2] - [0.7251, 0.6374]) < 5e-3
    assert abs(example1.follower.measure(result.end.joint_angles)) < 1e-6


def test_example1_theta0_10_is_admissible(example1):
    result = _follow_from(example1, att.planar_quaternion(np.radians(10)))
    assert result.reached and result.admissible
    assert result.min_abs_measure == pytest.approx(86, abs=1)
    assert result.end.ee[:2] == pytest.approx([-1.0, 1.5], abs=1e-8)


def test_example2_papers_random_attitude_meets_a_singularity(example2):
    """The paper prints C = (0.1576, 0.4546, 0.1885); its x is a typo.

    C must lie on AB. From A = (1, 0, 0) to B = (−0.5, 0.8, 0.3317), y = 0.4546 and z = 0.1885 are both
    0.5683 of the way, which puts x at 1 − 1.5 · 0.5683 = 0.1476, not 0.1576.
    """
    result = _follow_from(example2, [0.2, 0.5, 0.3, -0.7874])
    assert not result.reached and result.stop_reason == "singularity"
    assert np.linalg.norm(result.singular_point - [0.1477, 0.4546, 0.1885]) < 5e-3
    assert result.stop_fraction == pytest.approx(0.568, abs=1e-3)
    along_y, along_z = 0.4546 / 0.8, 0.1885 / 0.3317
    assert along_y == pytest.approx(along_z, abs=2e-4)
    assert 1 - 1.5 * along_y == pytest.approx(0.1476, abs=2e-4)
    assert abs(0.1576 - (1 - 1.5 * along_y)) > 9e-3


def test_example2_other_elbow_reaches_B(example2):
    quat = att.check_quaternion([0.2, 0.5, 0.3, -0.7874])
    other = next(
        s.joint_angles
        for s in example2.branches_at(quat)
        if np.allclose(s.joint_angles, [1.1266, -1.7939, 1.5631], atol=1e-3)
    )
    result = example2.follower.follow(other, quat)
    assert result.reached


def test_example2_back_from_the_papers_tangent_state(example2):
    """Integrating eqs (8)–(9) back from the paper's tangent state gives its initial attitude (to 1e-3)."""
    quat = att.check_quaternion(PAPER_TANGENT_QUAT)
    fraction = example2.follower.check_on_path(PAPER_TANGENT_Q, quat)
    assert fraction * example2.path.length == pytest.approx(0.654, abs=1e-3)
    result = example2.follower.follow(PAPER_TANGENT_Q, quat, start_fraction=fraction, to="start")
    assert result.reached
    sign = np.sign(result.end.quaternion @ PAPER_INITIAL_QUAT)
    assert np.max(np.abs(sign * result.end.quaternion - PAPER_INITIAL_QUAT)) < 1e-3
    assert result.end.joint_angles == pytest.approx([-0.9399, 1.4067, -2.2317], abs=2e-4)


def test_example2_from_the_papers_initial_attitude_is_singularity_free(example2):
    """The paper's start reaches B without a DS and stays at S_in ≈ S0 = −5 or below.

    Its tangency is approximate (paper-facts.md): the largest S_in is −4.988, 0.2 % inside the margin, so
    the strict `admissible` flag is False while the motion itself is free of singularities.
    """
    result = _follow_from(example2, PAPER_INITIAL_QUAT)
    assert result.reached and not result.sign_changed
    assert np.all(result.measures < 0)
    assert result.min_abs_measure == pytest.approx(4.975, abs=1e-3)  # paper-facts.md: S_in peaks at −4.975
    assert np.max(np.abs(result.measures)) == pytest.approx(67.3, abs=0.1)


@pytest.mark.parametrize("case", ["example1", "example2"])
def test_momentum_and_path_are_kept_along_the_integration(case, example1, example2):
    problem = example1 if case == "example1" else example2
    quat = att.planar_quaternion(np.radians(10)) if case == "example1" else PAPER_INITIAL_QUAT
    result = _follow_from(problem, quat)
    assert result.path_error_max < 1e-6
    assert result.quaternion_norm_drift < 1e-9
    # Scale of the angular momentum: what the arm alone would carry, |Dq q̇|, at the start.
    terms = problem.follower.mm.terms(result.start.joint_angles)
    qdot, _ = problem.follower.rates(0.0, result.start.joint_angles, result.start.quaternion)
    scale = np.linalg.norm(terms.Dq @ qdot)
    assert result.momentum_drift < 1e-9 * scale


def test_momentum_from_the_integrated_trajectory_itself(example2):
    """Differentiate the integrated (q, quaternion) numerically and ask Pinocchio for the momentum: ≈ 0."""
    follower = example2.follower
    quat0 = att.check_quaternion(PAPER_INITIAL_QUAT)
    q0 = example2.start_joint_angles(quat0)
    robot = example2.robot
    data = robot.model.createData()
    h = 1e-5
    worst, scale = 0.0, 0.0
    for fraction in (0.2, 0.5, 0.8):
        # Two short integrations from the same start give the states at fraction ± h.
        plus = _state_at(follower, q0, quat0, fraction + h)
        minus = _state_at(follower, q0, quat0, fraction - h)
        q_mid, quat_mid = (plus[0] + minus[0]) / 2, att.normalised((plus[1] + minus[1]) / 2)
        qdot = (plus[0] - minus[0]) / (2 * h)
        quat_dot = (plus[1] - minus[1]) / (2 * h)
        eps, n = quat_mid[:3], quat_mid[3]
        omega = 2 * (n * quat_dot[:3] - quat_dot[3] * eps - np.cross(eps, quat_dot[:3]))  # inverse of eq (9)
        q = robot.pinocchio_configuration(q_mid, quat_mid, robot.base_position_for_fixed_cm(q_mid, quat_mid))
        v = np.concatenate([np.zeros(3), omega, qdot])
        Ag = pin.computeCentroidalMap(robot.model, data, q)
        v[:3] = -np.linalg.solve(Ag[:3, :3], Ag[:3, 3:] @ v[3:])
        worst = max(worst, np.linalg.norm(pin.computeCentroidalMomentum(robot.model, data, q, v).angular))
        scale = max(scale, np.linalg.norm(Ag[3:, 6:] @ qdot))
    assert worst < 1e-5 * scale


def _state_at(follower, q0, quat0, fraction):
    """(q, quaternion) at a fraction, by integrating from A and stopping there."""
    from ffsr_pin.paths import Line

    short = Line(follower.path.start, follower.path.point(fraction), follower.path.duration)
    original = follower.path
    follower.path = short
    try:
        result = follower.follow(q0, quat0)
    finally:
        follower.path = original
    assert result.reached
    return result.end.joint_angles, result.end.quaternion


def test_state_off_the_path_is_refused_with_the_distance(example2):
    quat = att.check_quaternion(PAPER_TANGENT_QUAT)
    with pytest.raises(UnreachableError, match="m off the path"):
        example2.follower.check_on_path(np.array([0.3, 2.3, -2.9417]), quat)
    # The paper's four-digit state lies 7e-5 m off its line: accepted.
    assert example2.path.distance_to_line(example2.follower.ee_inertial(PAPER_TANGENT_Q, quat)) < 1e-4


def test_singular_start_is_refused(example1):
    with pytest.raises(SingularStartError, match="already at a dynamic singularity"):
        example1.follower.follow(np.array([0.0, 0.0]), att.planar_quaternion(0.0))


def test_spatial_follow_with_angular_momentum(example2):
    """h_CM ≠ 0 on the spatial robot (the timed integration): the rates of eq (8) give Pinocchio's momentum
    h_CM at generic attitudes, and the whole motion keeps it."""
    from ffsr_pin.follow.accurate import PathFollower

    h_cm = np.array([0.02, -0.01, 0.03])
    follower = PathFollower(example2.robot, example2.path, "in_plane", -5.0, h_cm=h_cm)
    assert follower.timed
    robot = example2.robot
    data = robot.model.createData()
    rng = np.random.default_rng(11)
    for _ in range(4):
        q_arm = rng.uniform(-np.pi, np.pi, 3)
        quat = att.normalised(rng.normal(size=4))
        qdot, omega = follower.rates(60.0, q_arm, quat)
        q = robot.pinocchio_configuration(q_arm, quat, robot.base_position_for_fixed_cm(q_arm, quat))
        v = np.concatenate([np.zeros(3), omega, qdot])
        Ag = pin.computeCentroidalMap(robot.model, data, q)
        v[:3] = -np.linalg.solve(Ag[:3, :3], Ag[:3, 3:] @ v[3:])
        assert np.array(pin.computeCentroidalMomentum(robot.model, data, q, v).angular) == pytest.approx(
            h_cm, abs=1e-12
        )
        pin.forwardKinematics(robot.model, data, q, v)
        ee_v = pin.getFrameVelocity(robot.model, data, robot.ee_frame_id, pin.LOCAL_WORLD_ALIGNED).linear
        assert ee_v == pytest.approx(example2.path.velocity(60.0), abs=1e-12)
    quat0 = att.check_quaternion(PAPER_INITIAL_QUAT)
    result = follower.follow(example2.start_joint_angles(quat0), quat0)
    assert result.momentum_drift < 1e-9 * np.linalg.norm(h_cm)
    assert result.path_error_max < 1e-6


def test_momentum_drift_check_can_fail(example1, monkeypatch):
    """The drift diagnostic is live: rates that break momentum conservation are reported."""
    result = _follow_from(example1, att.planar_quaternion(np.radians(10)))
    follower = example1.follower
    honest = follower.momentum_drift(result)
    original = follower.scaled_rates

    def biased(p, q, quat, *args, **kwargs):
        r, r_qdot, r_omega = original(p, q, quat, *args, **kwargs)
        return r, r_qdot, r_omega * 1.01  # 1 % too much base rotation

    monkeypatch.setattr(follower, "scaled_rates", biased)
    assert follower.momentum_drift(result) > 1e3 * max(honest, 1e-15)


def test_a_change_of_sign_makes_a_run_inadmissible(example1, monkeypatch):
    """The bookkeeping of `sign_changed`: a measure that changes sign along the path (here one that is not
    the regulariser, so nothing stops the run) must make the run inadmissible even though it reached B."""
    follower = example1.follower
    quat = att.planar_quaternion(np.radians(10))
    q0 = example1.start_joint_angles(quat)
    reference = follower.follow(q0, quat)
    assert reference.admissible and not reference.sign_changed
    true_measure = follower.measure
    monkeypatch.setattr(
        follower, "measure", lambda q: true_measure(q) - 0.5 * (reference.measures[0] + reference.measures.min())
    )
    changed = follower.follow(q0, quat)
    assert changed.reached and changed.sign_changed and not changed.admissible
