"""The least joint travel of a planar reorientation at zero momentum (ffsr_pin.manoeuvre.least_travel).

The holonomy by Gauss–Legendre quadrature over Pinocchio's centroidal map is checked against the manoeuvre's
accurate integrator of eq (9) along the same rest-to-rest moves, and its gradient against central differences of
itself. The least-travel path of Example 1 from 150° to the recommended start, seeded with the staircase of
``scripts/travel_lower_bound.py --step 0.2 --bin 0.005 --path`` (its corners below), is checked by that integrator
and against the path's start state at the attitude it reaches; its travel is what the economy's tests compare with.
"""

from __future__ import annotations

import numpy as np
import pytest

import ffsr_pin
from ffsr_pin.manoeuvre.least_travel import (
    Connection,
    end_state_at,
    holonomy,
    least_travel,
    resampled,
    sequence_end_attitude,
)
from ffsr_pin.model import attitude as att

THETA_FROM, THETA_TARGET = np.radians(150.0), np.radians(355.703107464)
STAIRCASE = np.array(
    [
        [-3.082, 1.115],
        [-2.482, 1.115],
        [-2.482, 3.142],
        [-4.082, 3.142],
        [-4.082, 3.344],
        [-4.282, 3.344],
        [-4.282, 5.574],
        [-4.082, 5.574],
        [-4.082, 6.385],
        [-1.082, 6.385],
        [-1.082, 6.993],
        [-0.882, 6.993],
        [-0.882, 7.398],
        [-0.482, 7.398],
        [-0.482, 8.411],
    ]
)
"""The grid search's staircase (0.2-rad grid) for Example 1 from 150°: q1, q2 unwrapped [rad] at its corners."""
LEAST_TRAVEL_RAD = 13.909
"""The travel of the least-travel path found from that staircase within 1° of the target (13.974 at the target
exactly); :func:`test_the_least_travel_path_reaches_the_target` pins it to 1e-3 rad."""


@pytest.fixture(scope="module")
def problem(root):
    return ffsr_pin.load(root / "configs/example1.yaml").problem


@pytest.fixture(scope="module")
def q_from(problem):
    return problem.start_joint_angles(att.planar_quaternion(THETA_FROM))


def test_the_holonomy_is_the_accurate_integrators_turn(problem, q_from):
    side = np.linspace(0.0, 1.2, 5)  # a closed square of 0.3-rad moves: the cycle turns the base
    square = np.vstack(
        [
            np.c_[side, 0.0 * side],
            np.c_[1.2 + 0.0 * side[1:], side[1:]],
            np.c_[side[::-1][1:], 1.2 + 0.0 * side[1:]],
            np.c_[0.0 * side[1:], side[::-1][1:]],
        ]
    )
    corners = q_from + square
    angle, _ = holonomy(Connection(problem), q_from, np.diff(corners, axis=0))
    turned = sequence_end_attitude(problem, corners, THETA_FROM) - THETA_FROM
    assert abs(angle) > 0.1  # -0.158 rad
    assert angle == pytest.approx(turned, abs=1e-9)


def test_the_holonomys_gradient_is_its_central_difference(problem, q_from):
    connection = Connection(problem)
    steps = np.random.default_rng(4).normal(scale=0.2, size=(8, 2))
    _, gradient = holonomy(connection, q_from, steps)
    numeric = np.zeros_like(steps)
    for k in range(steps.shape[0]):
        for j in range(2):
            plus, minus = steps.copy(), steps.copy()
            plus[k, j] += 1e-5
            minus[k, j] -= 1e-5
            numeric[k, j] = (holonomy(connection, q_from, plus)[0] - holonomy(connection, q_from, minus)[0]) / 2e-5
    np.testing.assert_allclose(gradient, numeric, atol=1e-7)


def test_the_least_travel_path_reaches_the_target(problem, q_from):
    seed = resampled(STAIRCASE, 30)  # 30 steps give the 60 and 120 steps' 13.9090 rad, in half the time
    seed[0] = q_from
    tolerance = np.radians(1.0)
    found = least_travel(problem, q_from, seed, THETA_FROM, THETA_TARGET, tolerance)
    assert found.converged, found.message
    assert found.corners[-1] == pytest.approx(found.end_q, abs=1e-9)
    reached = sequence_end_attitude(problem, found.corners, THETA_FROM)
    # within the quadrature's error on 30 steps of about 0.46 rad (4e-13 rad on 60 steps)
    assert reached - THETA_FROM == pytest.approx(found.turn, abs=1e-7)
    assert abs(found.turn - (THETA_TARGET - 2.0 * np.pi - THETA_FROM)) <= tolerance + 1e-9
    # the end is the path's start state at the attitude reached, joint 2 one turn on (the same configuration)
    unwound = end_state_at(problem, reached, np.zeros(2))
    np.testing.assert_array_equal(np.rint((found.end_q - unwound) / (2.0 * np.pi)), [0.0, 1.0])
    np.testing.assert_allclose(found.end_q, unwound + [0.0, 2.0 * np.pi], atol=1e-6)
    assert found.travel == pytest.approx(LEAST_TRAVEL_RAD, abs=1e-3)


def test_a_spatial_robot_and_a_momentum_are_refused(root, tmp_path):
    spatial = ffsr_pin.load(root / "configs/example2.yaml").problem
    with pytest.raises(ValueError, match="planar"):
        Connection(spatial)
    text = (root / "configs/example1.yaml").read_text().replace("../robots/", f"{root}/robots/")
    text = text.replace("momentum: [0.0, 0.0, 0.0]", "momentum: [0.0, 0.0, 0.5]")
    assert "0.5]" in text and str(root) in text
    (tmp_path / "spinning.yaml").write_text(text)
    with pytest.raises(ValueError, match="zero momentum"):
        Connection(ffsr_pin.load(tmp_path / "spinning.yaml").problem)
