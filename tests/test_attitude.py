"""Euler parameters, R0 and eq (9), against Pinocchio's quaternion and exponential map."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import solve_ivp

from ffsr_pin.errors import InputValueError
from ffsr_pin.model import attitude as att

RNG = np.random.default_rng(3)


def test_rotation_matrix_is_the_papers_formula():
    """R0 = (n² − εᵀε) I + 2 εεᵀ + 2 n [ε×] (paper-facts.md), written out here independently."""
    for _ in range(20):
        quat = att.normalised(RNG.normal(size=4))
        eps, n = quat[:3], quat[3]
        formula = (n * n - eps @ eps) * np.eye(3) + 2 * np.outer(eps, eps) + 2 * n * att.skew(eps)
        assert att.rotation_matrix(quat) == pytest.approx(formula, abs=1e-12)


def test_rotation_matrix_is_pinocchios():
    for _ in range(20):
        quat = att.normalised(RNG.normal(size=4))
        expected = pin.Quaternion(quat[3], quat[0], quat[1], quat[2]).toRotationMatrix()
        assert att.rotation_matrix(quat) == pytest.approx(expected, abs=1e-12)
        assert att.rotation_matrix(-quat) == pytest.approx(expected, abs=1e-12)


def test_quaternion_from_matrix_round_trip():
    for _ in range(20):
        quat = att.normalised(RNG.normal(size=4))
        back = att.quaternion_from_matrix(att.rotation_matrix(quat))
        assert att.same_attitude_distance(back, quat) < 1e-7


def test_eq_9_integrates_to_pinocchios_exponential_map():
    """A constant body rate ω for time T turns the base by R0 exp3(ω T) (ω in the base frame)."""
    for _ in range(5):
        quat0 = att.normalised(RNG.normal(size=4))
        omega = RNG.normal(size=3)
        sol = solve_ivp(lambda t, y: att.quaternion_rate(y, omega), (0, 1.3), quat0, rtol=1e-12, atol=1e-14)
        R_end = att.rotation_matrix(sol.y[:, -1])
        assert R_end == pytest.approx(att.rotation_matrix(quat0) @ pin.exp3(omega * 1.3), abs=1e-9)
        assert np.linalg.norm(sol.y[:, -1]) == pytest.approx(1.0, abs=1e-10)


def test_eq_9_matches_pinocchios_free_flyer_integration():
    model = pin.Model()
    model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "base")
    quat0 = att.normalised(RNG.normal(size=4))
    omega = np.array([0.3, -0.2, 0.5])
    q0 = np.concatenate([np.zeros(3), quat0])
    dt = 1e-6
    q1 = pin.integrate(model, q0, np.concatenate([np.zeros(3), omega * dt]))
    assert (q1[3:] - quat0) / dt == pytest.approx(att.quaternion_rate(quat0, omega), abs=1e-6)


def test_planar_angle_round_trip():
    for theta in (0.0, 0.3, 2.5, 4.0, 6.1):
        assert att.planar_angle(att.planar_quaternion(theta)) == pytest.approx(theta)
    assert att.rotation_matrix(att.planar_quaternion(0.7))[:2, :2] == pytest.approx(
        np.array([[np.cos(0.7), -np.sin(0.7)], [np.sin(0.7), np.cos(0.7)]])
    )


def test_check_quaternion_normalises_printed_values_and_refuses_others():
    printed = att.check_quaternion([0.2, 0.5, 0.3, -0.7874])  # the paper's four digits: norm 0.99999...
    assert np.linalg.norm(printed) == pytest.approx(1.0, abs=1e-15)
    with pytest.raises(InputValueError, match="norm"):
        att.check_quaternion([0.2, 0.5, 0.3, 0.7])
    with pytest.raises(InputValueError, match="NaN"):
        att.check_quaternion([0.0, 0.0, np.nan, 1.0])
    with pytest.raises(InputValueError, match="4 entries"):
        att.check_quaternion([0.0, 0.0, 1.0])


def test_xyz_euler_angles_rebuild_the_rotation():
    for _ in range(10):
        quat = att.normalised(RNG.normal(size=4))
        a, b, c = att.xyz_euler_angles(quat)
        Rx = pin.utils.rotate("x", a)
        Ry = pin.utils.rotate("y", b)
        Rz = pin.utils.rotate("z", c)
        assert Rx @ Ry @ Rz == pytest.approx(att.rotation_matrix(quat), abs=1e-10)


def test_attitude_distance_normalises_printed_quaternions():
    """The paper's printed quaternions have norms like 1.00008: a 0.5° difference must not read as 0."""
    printed = np.array([0.0697, -0.4808, -0.3066, -0.8186])
    assert np.linalg.norm(printed) > 1.00005
    turned = att.quaternion_from_matrix(
        att.rotation_matrix(att.normalised(printed)) @ pin.exp3(np.radians(0.5) * np.array([0.6, 0.0, 0.8]))
    )
    assert att.same_attitude_distance(printed, turned) == pytest.approx(np.radians(0.5), rel=1e-6)
    assert att.same_attitude_distance(printed, -printed) < 1e-6


def test_the_right_hand_sides_float_forms_are_the_matrix_forms_bit_for_bit():
    """unit_values, to_base and quaternion_rate_values (the follower's per-evaluation forms, on Python floats)
    give exactly q/|q|, R0ᵀ v with Pinocchio's R0, and eq (9) by the explicit matrix [[n I + eps×], [−epsᵀ]] / 2."""
    rng = np.random.default_rng(3)
    for _ in range(2000):
        q = rng.normal(size=4) * (1.0 + 1e-9 * rng.normal())
        v, omega = rng.normal(size=3), rng.normal(size=3)
        unit = q / np.sqrt(q @ q)
        assert att.unit_values(q) == unit.tolist()
        assert att.to_base(att.unit_values(q), v.tolist()) == (pin.Quaternion(unit).toRotationMatrix().T @ v).tolist()
        eps, n = q[:3], q[3]
        E = np.vstack([n * np.eye(3) + att.skew(eps), -eps])
        np.testing.assert_allclose(
            att.quaternion_rate_values(q.tolist(), omega.tolist()), 0.5 * E @ omega, rtol=1e-14, atol=1e-15
        )
