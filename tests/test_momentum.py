"""The momentum layer against other formulations (paper eqs 1, 2, 5, 7, 8, 12, 13 and Appendix A).

Each test compares the centroidal-map formulation with an independent one: the paper's closed forms,
Pinocchio's CRBA blocks, Pinocchio's frame velocities, or finite differences.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from ffsr_pin.model import attitude as att
from ffsr_pin.model.momentum import MomentumModel, singularity_measure, solve_rates

RNG = np.random.default_rng(7)

# Table I, only as test expectations (the library reads the URDF).
m0, m1, m2 = 400.0, 40.0, 30.0
I0, I1, I2 = 66.67, 3.33, 2.50
r0, l1, r1, l2, r2 = 0.5, 1.0, 1.0, 0.5, 0.5
M = m0 + m1 + m2


def appendix_a():
    """Appendix A's coefficients (A1)–(A6)."""
    return dict(
        a00=I0 + m0 * (m1 + m2) * r0**2 / M,
        a01=m0 * r0 * (l1 * (m1 + m2) + r1 * m2) / M,
        a02=m0 * m2 * r0 * l2 / M,
        a11=I1 + (m0 * m1 * l1**2 + m1 * m2 * r1**2 + m0 * m2 * (l1 + r1) ** 2) / M,
        a21=m2 * l2 * (m1 * r1 + m0 * (l1 + r1)) / M,
        a22=I2 + m2 * (m0 + m1) * l2**2 / M,
    )


def barycentric():
    a = r0 * m0 / M
    b = l1 * m0 / M + r1 * (m0 + m1) / M
    c = l2 * (m0 + m1) / M + r2
    return a, b, c


@pytest.fixture(scope="module")
def planar(example1):
    return MomentumModel(example1.robot)


@pytest.fixture(scope="module")
def spatial(example2):
    return MomentumModel(example2.robot)


def test_planar_S_is_eq_12_and_eq_13(planar):
    """det A equals eq (12) with the D_i of ref. [6] and eq (13) with Appendix A, over a grid of (q1, q2)."""
    A = appendix_a()
    a, b, c = barycentric()
    for q1 in np.linspace(-np.pi, np.pi, 13):
        for q2 in np.linspace(-np.pi, np.pi, 13):
            s1, c1, s2, c2, s12, c12 = np.sin(q1), np.cos(q1), np.sin(q2), np.cos(q2), np.sin(q1 + q2), np.cos(q1 + q2)
            D0 = A["a00"] + A["a01"] * c1 + A["a02"] * c12
            D1 = A["a11"] + A["a01"] * c1 + A["a21"] * c2
            D2 = A["a22"] + A["a02"] * c12 + A["a21"] * c2
            eq12 = a * b * D2 * s1 + b * c * D0 * s2 - a * c * D1 * s12
            k0 = (2 * a * b * A["a22"] - c * (a * A["a21"] + b * A["a02"])) * s1 / 2
            k1 = (
                -(a * b * A["a02"] + a * c * A["a01"] - 2 * b * c * A["a00"]) / 2
                + c * (-a * A["a11"] + b * A["a01"]) * c1
                + a * (b * A["a02"] - c * A["a01"]) * np.cos(2 * q1) / 2
            )
            k2 = a * (b * A["a21"] - c * A["a11"]) * s1 + a * (b * A["a02"] - c * A["a01"]) * np.sin(2 * q1) / 2
            eq13 = k0 + k1 * s2 + k2 * c2
            S = singularity_measure(planar, "augmented", np.array([q1, q2]))
            assert S == pytest.approx(eq12, abs=1e-9)
            assert S == pytest.approx(eq13, abs=1e-9)


def test_planar_S_max_and_min(planar):
    """Paper: S_max ≈ 150; an exact computation gives 149.26 (paper-facts.md), and S_min = −S_max."""
    from scipy.optimize import minimize

    def neg(q):
        return -singularity_measure(planar, "augmented", q)

    grid = [(a, b) for a in np.linspace(-np.pi, np.pi, 25) for b in np.linspace(-np.pi, np.pi, 25)]
    start = max(grid, key=lambda q: -neg(np.array(q)))
    best = minimize(neg, np.array(start), method="Nelder-Mead", options=dict(xatol=1e-10, fatol=1e-12))
    assert -best.fun == pytest.approx(149.26, abs=0.01)
    low = minimize(lambda q: -neg(q), -np.array(start), method="Nelder-Mead", options=dict(xatol=1e-10, fatol=1e-12))
    assert low.fun == pytest.approx(best.fun, abs=1e-6)


def test_planar_S_is_D_times_det_generalized_jacobian(planar):
    for _ in range(10):
        q = RNG.uniform(-np.pi, np.pi, 2)
        terms = planar.terms(q)
        assert np.linalg.det(terms.augmented) == pytest.approx(
            terms.D[0, 0] * np.linalg.det(terms.generalized_jacobian), rel=1e-10, abs=1e-10
        )


def test_spatial_measures_at_the_papers_tangent_configuration(spatial):
    """paper-facts.md: S_in = −4.996, det S = +0.00967, det A = +10783 at q = (0.1, 2.3, −2.9417)."""
    q = np.array([0.1, 2.3, -2.9417])
    assert singularity_measure(spatial, "in_plane", q) == pytest.approx(-4.996, abs=1e-3)
    assert singularity_measure(spatial, "generalized_jacobian", q) == pytest.approx(0.00967, abs=1e-5)
    assert singularity_measure(spatial, "augmented", q) == pytest.approx(10783, abs=1)


def test_det_A_factors_into_in_plane_and_out_of_plane_blocks(spatial):
    """det A = −S_in · S_out and det S = det A / det D, at random configurations."""
    from ffsr_pin.model.measures.in_plane import arm_plane_direction, in_plane_block

    for _ in range(10):
        q = RNG.uniform(-np.pi, np.pi, 3)
        terms = spatial.full_terms(q)
        z = np.array([0.0, 0.0, 1.0])
        u = arm_plane_direction(spatial, q[0])
        w = np.cross(z, u)
        # The out-of-plane block: rows (h·u, h·z, ṙE·w), columns (ω·u, ω·z, q̇1).
        out = np.array(
            [
                [u @ terms.D @ u, u @ terms.D @ z, u @ terms.Dq[:, 0]],
                [z @ terms.D @ u, z @ terms.D @ z, z @ terms.Dq[:, 0]],
                [w @ terms.J11 @ u, w @ terms.J11 @ z, w @ terms.J12[:, 0]],
            ]
        )
        det_A = np.linalg.det(terms.augmented)
        S_in = np.linalg.det(in_plane_block(spatial, q))
        assert det_A == pytest.approx(-S_in * np.linalg.det(out), rel=1e-8)
        assert np.linalg.det(terms.generalized_jacobian) == pytest.approx(det_A / np.linalg.det(terms.D), rel=1e-8)


def test_in_plane_measure_has_the_form_of_eq_34(spatial):
    """S_in = f0(q2) + f1(q2) s3 + f2(q2) c3, independent of q1."""
    for q2 in (-1.0, 0.4, 2.3):
        q3s = np.linspace(-np.pi, np.pi, 7)
        values = [singularity_measure(spatial, "in_plane", np.array([0.0, q2, q3])) for q3 in q3s]
        basis = np.column_stack([np.ones_like(q3s), np.sin(q3s), np.cos(q3s)])
        coeffs, residual, *_ = np.linalg.lstsq(basis, values, rcond=None)
        assert np.max(np.abs(basis @ coeffs - values)) < 1e-9
        assert singularity_measure(spatial, "in_plane", np.array([1.3, q2, 0.7])) == pytest.approx(
            singularity_measure(spatial, "in_plane", np.array([-2.0, q2, 0.7])), abs=1e-9
        )


@pytest.mark.parametrize("which", ["planar", "spatial"])
def test_D_is_symmetric_positive_definite(which, planar, spatial):
    mm = planar if which == "planar" else spatial
    for _ in range(10):
        D = mm.full_terms(RNG.uniform(-np.pi, np.pi, mm.dof)).D
        assert D == pytest.approx(D.T, abs=1e-12)
        assert np.linalg.eigvalsh(D).min() > 0


def _crba_generalized_jacobian(mm: MomentumModel, q_arm: np.ndarray) -> np.ndarray:
    """S from CRBA's blocks: zero total momentum M_bb [v0; ω0] + M_bq q̇ = 0, then J_E [v0; ω0; q̇]."""
    robot = mm.robot
    q = robot.pinocchio_configuration(q_arm, np.array([0, 0, 0, 1.0]))
    data = robot.model.createData()
    Mass = pin.crba(robot.model, data, q)
    Mass = np.triu(Mass) + np.triu(Mass, 1).T
    base = -np.linalg.solve(Mass[:6, :6], Mass[:6, 6:])
    pin.computeJointJacobians(robot.model, data, q)
    pin.updateFramePlacements(robot.model, data)
    J = pin.getFrameJacobian(robot.model, data, robot.ee_frame_id, pin.LOCAL_WORLD_ALIGNED)[:3]
    return J[:, :6] @ base + J[:, 6:]


@pytest.mark.parametrize("which", ["planar", "spatial"])
def test_generalized_jacobian_matches_crba_blocks(which, planar, spatial):
    mm = planar if which == "planar" else spatial
    for _ in range(10):
        q = RNG.uniform(-np.pi, np.pi, mm.dof)
        S_full = mm.full_terms(q)
        S = S_full.J12 - S_full.J11 @ np.linalg.solve(S_full.D, S_full.Dq)
        assert S == pytest.approx(_crba_generalized_jacobian(mm, q), abs=1e-10)


@pytest.mark.parametrize("which", ["planar", "spatial"])
def test_S_qdot_is_pinocchios_end_effector_velocity_under_zero_momentum(which, planar, spatial):
    """Rates of eq (8) with h = 0, put into Pinocchio: the end-effector velocity is ṙ_E and the CM stays still."""
    mm = planar if which == "planar" else spatial
    robot = mm.robot
    data = robot.model.createData()
    for _ in range(5):
        q_arm = RNG.uniform(-np.pi, np.pi, mm.dof)
        quat = att.planar_quaternion(RNG.uniform(0, 6)) if robot.planar else att.normalised(RNG.normal(size=4))
        R0 = att.rotation_matrix(quat)
        ee_velocity = RNG.normal(size=mm.robot.task_dimension)
        terms = mm.terms(q_arm)
        rates = solve_rates(mm, terms, R0, np.zeros(3), ee_velocity)
        q = robot.pinocchio_configuration(q_arm, quat, robot.base_position_for_fixed_cm(q_arm, quat))
        v = np.concatenate([np.zeros(3), rates.omega, rates.qdot])
        Ag = pin.computeCentroidalMap(robot.model, data, q)
        v[:3] = -np.linalg.solve(Ag[:3, :3], Ag[:3, 3:] @ v[3:])
        pin.forwardKinematics(robot.model, data, q, v)
        pin.updateFramePlacements(robot.model, data)
        ee_v = pin.getFrameVelocity(robot.model, data, robot.ee_frame_id, pin.LOCAL_WORLD_ALIGNED).linear
        momentum = pin.computeCentroidalMomentum(robot.model, data, q, v)
        assert ee_v[: ee_velocity.size] == pytest.approx(ee_velocity, abs=1e-10)
        assert np.array(momentum.linear) == pytest.approx(np.zeros(3), abs=1e-9)
        assert np.array(momentum.angular) == pytest.approx(np.zeros(3), abs=1e-9)
        assert pin.centerOfMass(robot.model, data, q) == pytest.approx(np.zeros(3), abs=1e-12)


def test_rates_honour_non_zero_momentum(spatial):
    """Eq (8) with h_CM ≠ 0: Pinocchio's angular momentum of the resulting motion is h_CM."""
    robot = spatial.robot
    data = robot.model.createData()
    q_arm = np.array([0.3, -0.7, 1.1])
    quat = att.normalised(np.array([0.1, -0.3, 0.2, 0.9]))
    h_cm = np.array([0.5, -1.0, 2.0])
    rates = solve_rates(spatial, spatial.terms(q_arm), att.rotation_matrix(quat), h_cm, np.array([0.1, 0.2, -0.1]))
    q = robot.pinocchio_configuration(q_arm, quat, robot.base_position_for_fixed_cm(q_arm, quat))
    v = np.concatenate([np.zeros(3), rates.omega, rates.qdot])
    Ag = pin.computeCentroidalMap(robot.model, data, q)
    v[:3] = -np.linalg.solve(Ag[:3, :3], Ag[:3, 3:] @ v[3:])
    assert np.array(pin.computeCentroidalMomentum(robot.model, data, q, v).angular) == pytest.approx(h_cm, abs=1e-9)


@pytest.mark.parametrize("which", ["planar", "spatial"])
def test_end_effector_jacobian_against_finite_differences(which, planar, spatial):
    mm = planar if which == "planar" else spatial
    q = RNG.uniform(-np.pi, np.pi, mm.dof)
    J = mm.end_effector_jacobian(q)
    eps = 1e-6
    numeric = np.column_stack(
        [
            (mm.end_effector_position(q + eps * e) - mm.end_effector_position(q - eps * e)) / (2 * eps)
            for e in np.eye(mm.dof)
        ]
    )
    assert J == pytest.approx(numeric, abs=1e-8)
    # ⁰J12 (from the centroidal map, the base translating to keep the CM still) is the derivative of the
    # end-effector position relative to the CM: the same finite differences.
    assert mm.full_terms(q).J12 == pytest.approx(numeric, abs=1e-8)


def test_J11_is_the_derivative_of_the_end_effector_under_base_rotation(spatial):
    """⁰J11 ω: the end-effector velocity relative to the CM when only the base turns (ω × r_E, with the CM fixed)."""
    q = RNG.uniform(-np.pi, np.pi, 3)
    terms = spatial.full_terms(q)
    assert terms.J11 == pytest.approx(-att.skew(terms.ee), abs=1e-10)


def test_unknown_measure_is_refused(spatial):
    from ffsr_pin.errors import FfsrError

    with pytest.raises(FfsrError, match="unknown singularity measure"):
        singularity_measure(spatial, "det", np.zeros(3))


@pytest.mark.parametrize("robot_name", ["planar", "spatial"])
@pytest.mark.parametrize("orientation_task", [False, True])
def test_task_terms_are_the_full_terms_sliced_bit_for_bit(robot_name, orientation_task, request):
    """terms() reads the task rows off Pinocchio's Jacobian past its identity blocks: the same numbers as
    full_terms() sliced to the task rows, with the orientation rows [I, Jw12] stacked under J11, J12 (module doc)."""
    robot = request.getfixturevalue(robot_name).robot
    mm = MomentumModel(robot, orientation_task=orientation_task)
    h, w, v = mm.h_rows, mm.w_cols, mm.v_rows
    for _ in range(20):
        q = RNG.uniform(-np.pi, np.pi, mm.dof)
        full = mm.full_terms(q)
        J11, J12 = full.J11[v, w], full.J12[v]
        if orientation_task:
            J11, J12 = np.vstack([J11, np.eye(J11.shape[1])]), np.vstack([J12, full.Jw12[w]])
        for positions in (True, False):
            terms = mm.terms(q, positions=positions)
            mm.terms(q + 1.0)  # a later pass must not change terms already returned
            for name, expected in (("D", full.D[h, w]), ("Dq", full.Dq[h]), ("J11", J11), ("J12", J12)):
                np.testing.assert_array_equal(getattr(terms, name), expected, err_msg=name)
            if positions:
                np.testing.assert_array_equal(terms.ee, full.ee)
                np.testing.assert_array_equal(terms.ee_rotation, full.ee_rotation)
            else:
                assert np.all(np.isnan(terms.ee)) and terms.ee_rotation is None


def test_rates_in_the_base_frame_are_solve_rates(spatial):
    """scaled_rates_in_base (what the follower's right-hand side calls) against eq (8) solved with the
    rotation matrix and an independent dense solve of A [ω0; q̇] = [R0ᵀ h; R0ᵀ ṙ_E] (eq 5), with and without h."""
    from ffsr_pin.model.momentum import scaled_rates_in_base

    for h_cm in (np.zeros(3), np.array([0.3, -1.2, 0.7])):
        q = RNG.uniform(-np.pi, np.pi, 3)
        quat = RNG.normal(size=4)
        quat /= np.linalg.norm(quat)
        velocity = RNG.normal(size=3)
        terms = spatial.terms(q)
        unit = att.unit_values(quat)
        base_h = np.array(att.to_base(unit, h_cm.tolist())) if np.any(h_cm) else None
        r, r_qdot, r_omega = scaled_rates_in_base(terms, np.array(att.to_base(unit, velocity.tolist())), base_h)
        R0 = att.rotation_matrix(quat)
        solved = np.linalg.solve(terms.augmented, np.concatenate([R0.T @ h_cm, R0.T @ velocity]))
        np.testing.assert_allclose(r_omega / r, solved[:3], rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(r_qdot / r, solved[3:], rtol=1e-9, atol=1e-12)
        rates = solve_rates(spatial, terms, R0, h_cm, velocity)
        np.testing.assert_allclose(rates.qdot, solved[3:], rtol=1e-9, atol=1e-12)
