"""Batched splines and polylines (paths/batched.py) against the single-path classes (scipy's CubicSpline)."""

import numpy as np
import pytest

from ffsr_pin.paths import Polyline, Spline
from ffsr_pin.paths.batched import BatchedPolylines, BatchedSplines, SharedPath


def _random_points(count: int, waypoints: int, dimension: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.normal(size=(count, waypoints, dimension))


@pytest.mark.parametrize("kind, single", [(BatchedSplines, Spline), (BatchedPolylines, Polyline)])
@pytest.mark.parametrize("waypoints, dimension", [(2, 2), (3, 2), (5, 3)])
def test_batched_paths_equal_their_single_paths(kind, single, waypoints, dimension):
    points = _random_points(6, waypoints, dimension)
    batch = kind(points, 7.0)
    rng = np.random.default_rng(1)
    sigma = rng.uniform(0.0, 1.0, 200)
    rows = rng.integers(0, 6, 200)
    for b in range(6):
        path = single(points[b], 7.0)
        mine = rows == b
        s = sigma[mine]
        np.testing.assert_allclose(batch.position(s, rows[mine]), path.position(s), atol=1e-12)
        np.testing.assert_allclose(batch.tangent(s, rows[mine]), path.tangent(s), atol=1e-10)
        np.testing.assert_allclose(batch.second_derivative(s, rows[mine]), path.second_derivative(s), atol=1e-9)
        np.testing.assert_allclose(batch.lengths()[b], path.length, rtol=1e-6)
        assert batch.path(b).describe()["points"] == path.describe()["points"]
        t = np.linspace(0.0, 7.0, 23)
        r = np.full(t.size, b)
        np.testing.assert_allclose(batch.fraction(t, r), path.time_law.fraction(t), atol=1e-12)
        np.testing.assert_allclose(batch.rate(t, r), path.time_law.rate(t), atol=1e-12)
        np.testing.assert_allclose(batch.time(s, rows[mine]), path.time_law.time(s), atol=1e-9)
    np.testing.assert_allclose(batch.samples(5)[:, [0, -1]], points[:, [0, -1]], atol=1e-12)


def test_spline_interpolates_and_has_natural_ends():
    points = _random_points(4, 4, 3, seed=3)
    batch = BatchedSplines(points, 1.0)
    for b in range(4):
        rows = np.full(4, b)
        np.testing.assert_allclose(batch.position(batch.waypoint_fractions[b], rows), points[b], atol=1e-12)
        np.testing.assert_allclose(batch.second_derivative(np.array([0.0, 1.0]), rows[:2]), 0.0, atol=1e-9)


def test_shared_path_is_the_path_for_every_row():
    path = Polyline([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]], 4.0)
    shared = SharedPath(path)
    sigma = np.array([0.1, 0.5, 0.9])
    np.testing.assert_allclose(shared.tangent(sigma, np.zeros(3, dtype=int)), path.tangent(sigma))
    assert shared.knots(np.arange(2)).shape == (2, 3)


def test_coinciding_waypoints_are_refused():
    from ffsr_pin.errors import InputValueError

    with pytest.raises(InputValueError, match="coincide"):
        BatchedSplines(np.zeros((1, 3, 2)), 1.0)


def test_engine_follows_each_sample_on_its_own_polyline_with_momentum(example1):
    """h_CM ≠ 0 (the engine integrates in time, through each sample's own rest points): the batched engine on 6
    polylines ends where the per-sample follower ends on each, at the same attitude."""
    from ffsr_pin.follow.accurate import PathFollower
    from ffsr_pin.follow.engine.integrator import BatchFollower
    from ffsr_pin.model import attitude as att

    robot = example1.robot
    h_cm = np.array([0.0, 0.0, 2.0])  # [N m s] about the normal of the plane
    A, B = example1.path.start, example1.path.end
    rng = np.random.default_rng(5)
    points = np.concatenate(
        [
            np.tile(A, (6, 1, 1)),
            A + np.outer([0.5], B - A) + rng.normal(scale=0.25, size=(6, 1, 2)),
            np.tile(B, (6, 1, 1)),
        ],
        axis=1,
    )
    quaternion = att.planar_quaternion(np.radians(10.0))
    q0 = example1.start_joint_angles(quaternion)

    def follower(path):
        return PathFollower(
            robot, path, measure="augmented", margin=5.0, h_cm=h_cm, tolerances=dict(rtol=1e-9, atol=1e-11)
        )

    engine = BatchFollower(follower(example1.path), tolerances=dict(rtol=1e-9, atol=1e-11))
    batch = engine.follow(np.tile(q0, (6, 1)), np.tile(quaternion, (6, 1)), paths=BatchedPolylines(points, 10.0))
    for b in range(6):
        single = follower(Polyline(points[b], 10.0)).follow(q0, quaternion)
        assert bool(batch.reached[b]) == single.reached
        if single.reached:
            np.testing.assert_allclose(batch.end_joint_angles[b], single.end.joint_angles, atol=1e-5)
            assert att.same_attitude_distance(batch.end_quaternions[b], single.end.quaternion) < 1e-5
    assert batch.reached.any()
    assert np.ptp(batch.end_quaternions[batch.reached], axis=0).max() > 1e-3  # the paths differ, and so do the ends
