"""Deterministic, near-uniform grids of attitudes on SO(3), for scans of initial base attitudes.

The grid is the *super-Fibonacci spiral* of M. Alexa, "Super-Fibonacci Spirals: Fast, Low-Discrepancy
Sampling of SO(3)", CVPR 2022. Sample i (s = i + ½) of n is the unit quaternion

    r = √(s/n),  R = √(1 − s/n),  α = 2π s / φ,  β = 2π s / ψ
    q_i = (r sin α, r cos α, R sin β, R cos β)

with φ = √2 and ψ ≈ 1.5337511687 the real root of ψ⁴ = ψ + 4. The points are spread with uniform (Haar)
density over S³, so their rotations are spread uniformly over SO(3). Each attitude is returned as Euler
parameters ``[e1, e2, e3, n]`` (scalar last) with n ≥ 0, the representative of {q, −q}.
"""

from __future__ import annotations

import numpy as np

PHI = np.sqrt(2.0)
PSI = 1.533751168755204288118041
"""The real root of ψ⁴ = ψ + 4 (Alexa 2022, eq 12)."""


def so3_grid(n: int) -> np.ndarray:
    """n attitudes [e1, e2, e3, n] (n×4, unit norm, scalar part ≥ 0) on a super-Fibonacci spiral."""
    if n < 1:
        raise ValueError(f"so3_grid needs a positive number of samples, got {n}")
    s = np.arange(n) + 0.5
    r = np.sqrt(s / n)
    R = np.sqrt(1.0 - s / n)
    alpha = 2.0 * np.pi * s / PHI
    beta = 2.0 * np.pi * s / PSI
    q = np.column_stack([r * np.sin(alpha), r * np.cos(alpha), R * np.sin(beta), R * np.cos(beta)])
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q[q[:, 3] < 0] *= -1.0
    return q


def rotation_vectors(quaternions: np.ndarray) -> np.ndarray:
    """Rotation vectors θ·axis [rad] (K×3, |θ| ≤ π) of attitudes [e1, e2, e3, n] (K×4)."""
    q = np.array(quaternions, dtype=float, ndmin=2)
    q[q[:, 3] < 0] *= -1.0
    sin_half = np.linalg.norm(q[:, :3], axis=1)
    angle = 2.0 * np.arctan2(sin_half, q[:, 3])
    scale = np.where(sin_half > 1e-12, angle / np.maximum(sin_half, 1e-300), 2.0)
    return q[:, :3] * scale[:, None]


def quaternion_from_rotation_vector(vector: np.ndarray) -> np.ndarray:
    """Euler parameters [e1, e2, e3, n] of the rotation by |v| [rad] about v/|v|."""
    vector = np.asarray(vector, dtype=float)
    angle = float(np.linalg.norm(vector))
    if angle < 1e-12:
        return np.array([0.5 * vector[0], 0.5 * vector[1], 0.5 * vector[2], 1.0]) / np.sqrt(1.0 + 0.25 * angle**2)
    axis = vector / angle
    return np.concatenate([np.sin(angle / 2.0) * axis, [np.cos(angle / 2.0)]])


def quaternion_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a⊗b of [e1, e2, e3, n] quaternions: R(a⊗b) = R(a) R(b)."""
    ea, na, eb, nb = a[:3], a[3], b[:3], b[3]
    return np.concatenate([na * eb + nb * ea + np.cross(ea, eb), [na * nb - ea @ eb]])


def nearest_neighbour_angles(quaternions: np.ndarray) -> np.ndarray:
    """For each attitude, the rotation angle [rad] to its nearest other attitude (q ≡ −q)."""
    q = np.asarray(quaternions, dtype=float)
    dots = np.abs(q @ q.T)
    np.fill_diagonal(dots, -1.0)
    return 2.0 * np.arccos(np.clip(dots.max(axis=1), -1.0, 1.0))
