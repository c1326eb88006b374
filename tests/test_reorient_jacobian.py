"""The reorientation search's exact Jacobian (ffsr_pin.manoeuvre.sensitivity) against finite differences.

The variational equation of eq (9), discretised as the search's fixed-step RK4 is, must give the derivative of
what that integrator computes: central differences of :class:`BatchedAttitude` (a smooth function of the
coefficients, its fixed step has no step-selection noise) agree with it to their own truncation error, with zero
momentum (the linear scheme) and with h_CM ≠ 0 (the attitude-dependent one, renormalised each step), planar and
spatial; so do the pointing margins along the motion and the search's whole residual.
"""

from __future__ import annotations

import numpy as np
import pytest
import yaml

import ffsr_pin
from ffsr_pin.follow.engine.rates import rotation_matrices
from ffsr_pin.manoeuvre.batched_attitude import BatchedAttitude
from ffsr_pin.manoeuvre.sensitivity import VariationalAttitude, margin_gradients, rate_maps
from ffsr_pin.model.pointing import margins_deg

STEP = 1e-6
"""Central-difference step [rad]: truncation ~1e-12 relative, rounding ~1e-10."""


def _problem(root, config: str, momentum):
    raw = yaml.safe_load((root / config).read_text())
    raw["momentum"] = momentum
    return ffsr_pin.load(raw, folder=root / "configs").problem


def _central(function, c: np.ndarray) -> np.ndarray:
    """∂function/∂c by central differences, the unknowns last."""
    columns = []
    for p in range(c.size):
        up, down = c.copy(), c.copy()
        up[p] += STEP
        down[p] -= STEP
        columns.append((function(up) - function(down)) / (2.0 * STEP))
    return np.stack(columns, axis=-1)


@pytest.mark.parametrize(
    "config, momentum",
    [
        ("configs/example1.yaml", [0.0, 0.0, 0.0]),
        ("configs/example1.yaml", [0.0, 0.0, 5.0]),
        ("configs/ur5_spacecraft_pointing.yaml", [0.0, 0.0, 0.0]),
        ("configs/example2.yaml", [0.3, -0.2, 1.0]),
    ],
)
def test_the_variational_equation_matches_finite_differences(root, config, momentum):
    problem = _problem(root, config, momentum)
    robot, cones = problem.robot, problem.follower.pointing
    start = problem.attitude()
    q_from = problem.start_joint_angles(start)
    count = 3
    batch = BatchedAttitude(robot, q_from, q_from + 0.3, count, 8.0, start, np.asarray(momentum, dtype=float))
    c = np.random.default_rng(11).normal(scale=0.7, size=q_from.size * count)
    found = VariationalAttitude(batch).solve(c)
    reference = batch.solve(c[None])
    np.testing.assert_allclose(found.quaternions, reference.quaternions[0], atol=1e-14)
    np.testing.assert_allclose(found.joint_angles, reference.joint_angles[0], atol=1e-14)

    def quaternions(x: np.ndarray) -> np.ndarray:
        return batch.solve(x[None]).quaternions[0]

    differences = _central(quaternions, c)  # (M + 1, 4, P)
    exact = rate_maps(found.quaternions) @ found.rotations  # dŷ = G(ŷ) δθ
    scale = np.max(np.abs(differences))
    assert scale > 1e-3  # the coefficients do turn the base
    assert np.max(np.abs(exact - differences)) < 1e-7 * max(scale, 1.0)
    if cones:

        def margins(x: np.ndarray) -> np.ndarray:
            return margins_deg(cones, rotation_matrices(quaternions(x)))

        differences = _central(margins, c)
        assert np.max(np.abs(margin_gradients(cones, found) - differences)) < 1e-6 * np.max(np.abs(differences))


@pytest.mark.parametrize("config", ["configs/example1.yaml", "configs/ur5_spacecraft_pointing.yaml"])
def test_the_search_residual_jacobian_matches_finite_differences(root, config):
    # the whole residual: attitude error, joint-limit and cone penalties (active here), coefficient bound, regulariser
    from ffsr_pin.manoeuvre.search import Search
    from ffsr_pin.manoeuvre.trajectory import EndState

    problem = _problem(root, config, [0.0, 0.0, 0.0])
    follower = problem.follower
    start = np.array([0.0, 0.0, np.sin(np.radians(-34.8) / 2), np.cos(np.radians(-34.8) / 2)])  # UR5: 0.2° inside
    q_from = problem.start_joint_angles(start)
    target = np.array([0.0, 0.0, np.sin(0.3), np.cos(0.3)])
    search = Search(follower, q_from, EndState.at_rest(q_from + 0.2), start, target, np.zeros(3), 1e-3, None)
    c = np.random.default_rng(5).normal(scale=1.5, size=q_from.size * 2)
    c[-1] = 14.0  # beyond the coefficient bound (4π): its penalty is active
    rows, jacobian = search.residual_jacobian(c, 10.0, 1e-3)
    np.testing.assert_allclose(rows, search.residual_rows(c, 10.0, 1e-3)[0][0], atol=1e-14)
    differences = _central(lambda x: search.residual_rows(x, 10.0, 1e-3)[0][0], c)
    errors = 1 if problem.robot.planar else 3
    limits = differences[errors : rows.size - 2 * c.size]  # the joint-limit and cone rows
    assert np.any(limits != 0.0) or not follower.pointing  # UR5: a cone or a joint limit is active, and checked
    assert np.max(np.abs(jacobian - differences)) < 1e-6 * np.max(np.abs(differences))


@pytest.mark.parametrize("steps", [1, 2, 7, 100])
def test_the_doubling_scan_is_the_step_by_step_recurrence(steps):
    # S_{k+1} = M_k S_k + F_k and the products M_k ⋯ M_0, against the loop they replace (RK4 step matrices of a
    # rotation: near the identity, as in eq (9)'s linear scheme)
    from ffsr_pin.manoeuvre.sensitivity import affine_prefix

    rng = np.random.default_rng(steps)
    M = np.eye(4) + 0.05 * rng.normal(size=(steps, 4, 4))
    F = rng.normal(size=(steps, 4, 6))
    S, product = np.zeros((4, 6)), np.eye(4)
    expected_S, expected_products = [], []
    for k in range(steps):
        S, product = M[k] @ S + F[k], M[k] @ product
        expected_S.append(S)
        expected_products.append(product)
    products, sums = affine_prefix(M, F)
    np.testing.assert_allclose(sums, expected_S, rtol=0, atol=1e-13 * np.abs(expected_S).max())
    np.testing.assert_allclose(products, expected_products, rtol=0, atol=1e-13)
    assert affine_prefix(M)[1] is None and np.array_equal(affine_prefix(M)[0], products)
