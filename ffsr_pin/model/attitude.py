"""Spacecraft attitude as Euler parameters (paper section III, eq 9).

The Euler parameters are stored as ``[e1, e2, e3, n]``: vector part ``eps`` first, scalar ``n`` last. This is
exactly Pinocchio's free-flyer ``q[3:7] = (x, y, z, w)``. ``R0`` maps base-frame vectors to the inertial frame.
``q`` and ``-q`` describe one attitude.
"""

from __future__ import annotations

import math

import numpy as np

from ffsr_pin.errors import InputValueError

UNIT_TOLERANCE = 1e-3
"""A quaternion whose norm differs from 1 by more than this is refused; closer ones are normalised."""


def skew(v: np.ndarray) -> np.ndarray:
    """The cross-product matrix [v×], so that skew(v) @ w = v × w."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def check_quaternion(quaternion, what: str = "quaternion") -> np.ndarray:
    """Validate Euler parameters [e1, e2, e3, n] and return them normalised.

    A norm within ``UNIT_TOLERANCE`` of 1 (such as a value printed with four digits) is normalised silently;
    anything further from unit length is refused, because it most likely is a typo or the wrong order.
    """
    quaternion = np.asarray(quaternion, dtype=float).reshape(-1)
    if quaternion.shape != (4,):
        raise InputValueError(f"{what} must have 4 entries [e1, e2, e3, n], got {quaternion.size}")
    if not np.all(np.isfinite(quaternion)):
        raise InputValueError(f"{what} {quaternion.tolist()} contains NaN or infinity")
    norm = float(np.linalg.norm(quaternion))
    if abs(norm - 1.0) > UNIT_TOLERANCE:
        raise InputValueError(
            f"{what} {quaternion.tolist()} has norm {norm:.6g}, not 1: give unit Euler parameters "
            "[e1, e2, e3, n] with the scalar part n last"
        )
    return quaternion / norm


def rotation_matrix(quaternion: np.ndarray) -> np.ndarray:
    """R0(eps, n) = (n² − epsᵀeps) I + 2 eps epsᵀ + 2 n [eps×] for unit Euler parameters: base frame -> inertial
    frame. Evaluated by Pinocchio's (Eigen's) quaternion, whose coefficient order is the same (x, y, z, w);
    the formula itself is checked against this in tests/test_attitude.py."""
    import pinocchio as pin

    return pin.Quaternion(np.asarray(quaternion, dtype=float)).toRotationMatrix()


def quaternion_from_matrix(R: np.ndarray) -> np.ndarray:
    """Euler parameters [e1, e2, e3, n] of a rotation matrix, with n ≥ 0."""
    import pinocchio as pin

    coeffs = pin.Quaternion(np.asarray(R, dtype=float)).coeffs()  # (x, y, z, w)
    coeffs = np.array(coeffs, dtype=float)
    return coeffs if coeffs[3] >= 0 else -coeffs


def unit_values(quaternion: np.ndarray | list[float]) -> list[float]:
    """The Euler parameters divided by their norm, as four Python floats: the same numbers as
    ``quaternion / np.sqrt(quaternion @ quaternion)`` (the squares summed in order, a correctly rounded root), without
    the numpy calls (the follower's right-hand side normalises its state at every evaluation)."""
    e1, e2, e3, n = quaternion.tolist() if isinstance(quaternion, np.ndarray) else quaternion
    norm = math.sqrt(e1 * e1 + e2 * e2 + e3 * e3 + n * n)
    return [e1 / norm, e2 / norm, e3 / norm, n / norm]


def to_base(unit: list[float], vector: list[float]) -> list[float]:
    """R0ᵀ v: an inertial vector (3 floats) in the base frame, for unit Euler parameters ``unit`` (4 floats).

    R0's entries are Eigen's ``toRotationMatrix`` formula (what :func:`rotation_matrix` returns, bit for bit) and
    each dot product is summed in order, as numpy's ``R0.T @ v`` does for a 3-vector: the same numbers in Python
    floats, with no matrix built.
    """
    x, y, z, w = unit
    tx, ty, tz = 2.0 * x, 2.0 * y, 2.0 * z
    twx, twy, twz = tx * w, ty * w, tz * w
    txx, txy, txz = tx * x, ty * x, tz * x
    tyy, tyz, tzz = ty * y, tz * y, tz * z
    v0, v1, v2 = vector
    return [
        (1.0 - (tyy + tzz)) * v0 + (txy + twz) * v1 + (txz - twy) * v2,
        (txy - twz) * v0 + (1.0 - (txx + tzz)) * v1 + (tyz + twx) * v2,
        (txz + twy) * v0 + (tyz - twx) * v1 + (1.0 - (txx + tyy)) * v2,
    ]


def quaternion_rate_values(quaternion: list[float], omega_base: list[float]) -> list[float]:
    """Eq (9) on Python floats (4 and 3 of them): what :func:`quaternion_rate` computes, without numpy's
    per-element overhead (the follower's right-hand side calls it at every evaluation)."""
    e1, e2, e3, n = quaternion
    w1, w2, w3 = omega_base
    return [
        0.5 * (e2 * w3 - e3 * w2 + n * w1),
        0.5 * (e3 * w1 - e1 * w3 + n * w2),
        0.5 * (e1 * w2 - e2 * w1 + n * w3),
        0.5 * -(e1 * w1 + e2 * w2 + e3 * w3),
    ]


def quaternion_rate(quaternion: np.ndarray, omega_base: np.ndarray) -> np.ndarray:
    """Eq (9): eps_dot = ½ [eps× + n I] ⁰ω0,  n_dot = −½ epsᵀ ⁰ω0; ⁰ω0 [rad/s] in the base frame."""
    return np.array(quaternion_rate_values(np.asarray(quaternion).tolist(), np.asarray(omega_base).tolist()))


def planar_quaternion(theta0: float) -> np.ndarray:
    """Attitude of a planar base turned by θ0 [rad] about the inertial z axis."""
    return np.array([0.0, 0.0, np.sin(theta0 / 2.0), np.cos(theta0 / 2.0)])


def planar_angle(quaternion: np.ndarray) -> float:
    """θ0 [rad] in [0, 2π) of an attitude that turns about z only."""
    angle = 2.0 * np.arctan2(quaternion[2], quaternion[3])
    return float(np.mod(angle, 2.0 * np.pi))


def same_attitude_distance(q1: np.ndarray, q2: np.ndarray) -> float:
    """Rotation angle [rad] between two attitudes, treating q and −q as one (inputs normalised first)."""
    dot = min(1.0, abs(float(np.dot(q1, q2)) / float(np.linalg.norm(q1) * np.linalg.norm(q2))))
    return 2.0 * float(np.arccos(dot))


def xyz_euler_angles(quaternion: np.ndarray) -> np.ndarray:
    """x-y-z Euler angles [rad] (R0 = Rx(a) Ry(b) Rz(c)), as in the paper's Fig. 10(c)."""
    R = rotation_matrix(quaternion)
    b = np.arcsin(np.clip(R[0, 2], -1.0, 1.0))
    a = np.arctan2(-R[1, 2], R[2, 2])
    c = np.arctan2(-R[0, 1], R[0, 0])
    return np.array([a, b, c])


def normalised(quaternion: np.ndarray) -> np.ndarray:
    return quaternion / np.linalg.norm(quaternion)
