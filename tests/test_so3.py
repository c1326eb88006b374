"""The super-Fibonacci SO(3) grid: unit, deterministic, and more uniform than random attitudes."""

from __future__ import annotations

import numpy as np
import pytest

from ffsr_pin.model import attitude as att
from ffsr_pin.model.so3 import (
    nearest_neighbour_angles,
    quaternion_from_rotation_vector,
    quaternion_product,
    rotation_vectors,
    so3_grid,
)


def _random_attitudes(n: int, seed: int = 0) -> np.ndarray:
    q = np.random.default_rng(seed).normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _covering_angle(grid: np.ndarray, probes: np.ndarray) -> float:
    """Largest rotation angle [rad] from a probe attitude to its nearest grid attitude."""
    return float(2.0 * np.arccos(np.clip(np.abs(probes @ grid.T).max(axis=1), -1.0, 1.0)).max())


def test_grid_is_unit_deterministic_and_scalar_positive():
    grid = so3_grid(500)
    assert grid.shape == (500, 4)
    np.testing.assert_allclose(np.linalg.norm(grid, axis=1), 1.0, atol=1e-14)
    assert np.all(grid[:, 3] >= 0.0)
    np.testing.assert_array_equal(grid, so3_grid(500))
    with pytest.raises(ValueError):
        so3_grid(0)


@pytest.mark.parametrize("n", [256, 1024])
def test_grid_spacing_beats_random(n):
    grid, random = so3_grid(n), _random_attitudes(n)
    nn_grid, nn_random = nearest_neighbour_angles(grid), nearest_neighbour_angles(random)
    # No two grid attitudes nearly coincide (also up to q ≡ −q), unlike random ones.
    assert nn_grid.min() > 3.0 * nn_random.min()
    assert nn_grid.min() > 0.7 * np.median(nn_grid)
    probes = _random_attitudes(20000, seed=1)
    assert _covering_angle(grid, probes) < 0.8 * _covering_angle(random, probes)


def test_grid_moments_match_haar_measure():
    """Under the Haar measure E[R] = 0 and E[q qᵀ] = I/4."""
    grid = so3_grid(2048)
    mean_R = np.mean([att.rotation_matrix(q) for q in grid], axis=0)
    assert np.abs(mean_R).max() < 5e-3
    np.testing.assert_allclose(grid.T @ grid / len(grid), np.eye(4) / 4.0, atol=2e-3)
    # Rotation angles follow the Haar density (1 − cos θ)/π: mean θ = π/2 + 2/π.
    angles = np.linalg.norm(rotation_vectors(grid), axis=1)
    assert abs(angles.mean() - (np.pi / 2 + 2 / np.pi)) < 5e-3


def test_rotation_vector_round_trip_and_product():
    grid = so3_grid(64)
    back = np.array([quaternion_from_rotation_vector(v) for v in rotation_vectors(grid)])
    assert max(att.same_attitude_distance(a, b) for a, b in zip(grid, back)) < 1e-7
    a, b = grid[5], grid[17]
    np.testing.assert_allclose(
        att.rotation_matrix(quaternion_product(a, b)), att.rotation_matrix(a) @ att.rotation_matrix(b), atol=1e-12
    )
    np.testing.assert_allclose(quaternion_from_rotation_vector(np.zeros(3)), [0, 0, 0, 1])
