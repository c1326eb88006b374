"""The search's constrained approach (ffsr_pin.manoeuvre.approach, SLSQP): from c = 0 it reaches the goal inside the
limits, which the accurate integrator confirms, and the constraints it hands SLSQP have the Jacobians of central
differences of the same constraints."""

from __future__ import annotations

import numpy as np
import pytest

import ffsr_pin
from ffsr_pin.manoeuvre.approach import GAP_BUFFER, MARGIN_BUFFER_DEG, Constrained, approach
from ffsr_pin.manoeuvre.join import path_start_state
from ffsr_pin.manoeuvre.search import REGULARISER, Search

TARGET = np.array([0.0, 0.0, 0.0, 1.0])  # the UR5's 30° turn about base z inside its antenna cone


@pytest.fixture(scope="module")
def ur5(root):
    problem = ffsr_pin.load(root / "configs/ur5_spacecraft_pointing.yaml").problem
    start = problem.attitude()
    follower = problem.follower
    search = Search(
        follower,
        problem.start_joint_angles(start),
        path_start_state(problem, TARGET),
        start,
        TARGET,
        np.zeros(3),
        np.radians(1.0),
        None,
    )
    return search, float(problem.path.duration)


def test_the_approach_reaches_the_goal_inside_the_cone(ur5):
    # from the search's ranked starts (c = 0 and the two best screened loops), as the search tries them
    search, duration = ur5
    goal = np.radians(5.0)
    starts = search.ranked([np.zeros(search.q_from.size * 2)], 2, duration, np.random.default_rng(20070201))
    assert min(np.linalg.norm(search.evaluate(c0, duration).errors[0]) for c0 in starts) > goal  # none does alone
    runs = [approach(search, c0, duration, goal, REGULARISER) for c0 in starts]
    reached = [c for c in runs if Constrained(search, duration).within(c, goal)]
    assert reached
    for c in reached:
        err, excess = search.error(c.reshape(search.q_from.size, -1), duration)  # the accurate integrator's word
        assert err <= goal * 1.001 and excess == 0.0


def test_the_constraints_jacobian_is_the_central_difference_of_the_constraints(ur5):
    search, duration = ur5
    constrained = Constrained(search, duration)
    c = np.random.default_rng(7).normal(scale=0.3, size=search.q_from.size * 2)
    jacobian = constrained.limits_jacobian(c)
    values = constrained.limits(c)
    found = constrained(c)[0]
    assert values.size == found.gap.shape[1] + found.margins[0].size
    np.testing.assert_allclose(values[: found.gap.shape[1]], -found.gap[0] - GAP_BUFFER)
    np.testing.assert_allclose(values[found.gap.shape[1] :], found.margins[0].ravel() - MARGIN_BUFFER_DEG)
    h = 1e-6
    for p in range(c.size):
        up, down = c.copy(), c.copy()
        up[p] += h
        down[p] -= h
        column = (constrained.limits(up) - constrained.limits(down)) / (2.0 * h)
        smooth = np.abs(column - jacobian[:, p]) < 1e-4 * (1.0 + np.abs(column))
        # a joint's largest gap switches its sample under the step (a kink): those rows only
        assert np.mean(smooth) > 0.95
