"""Closed-form linear algebra for the tiny (1×1 … 3×3) matrices of the momentum layer.

numpy's per-call overhead (≈ 20 µs for a 3×3 solve) is ten times a Pinocchio call, so determinants,
adjugates and inverses of these matrices are written out.
"""

from __future__ import annotations

import numpy as np


def cofactors3(matrix: np.ndarray) -> np.ndarray:
    """The cofactor matrix C of a 3×3 matrix M: adj(M) = Cᵀ and det(M) = M[0] · C[0].

    C_ij = M[i+1, j+1] M[i+2, j+2] − M[i+1, j+2] M[i+2, j+1] (indices mod 3), each written out on Python floats.
    """
    (a, b, c), (d, e, f), (g, h, i) = matrix.tolist()
    return np.array(
        [
            [e * i - f * h, f * g - d * i, d * h - e * g],
            [h * c - i * b, i * a - g * c, g * b - h * a],
            [b * f - c * e, c * d - a * f, a * e - b * d],
        ]
    )


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b for 3-vectors (np.cross costs ≈ 30 µs a call in numpy 2)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def det_small(matrix: np.ndarray) -> float:
    """det M, written out up to 3×3 (on Python floats: the same products, without numpy's per-element overhead)."""
    n = matrix.shape[0]
    if n == 1:
        return float(matrix[0, 0])
    if n == 2:
        (a, b), (c, d) = matrix.tolist()
        return a * d - b * c
    if n == 3:
        (a0, b0, c0), (a1, b1, c1), (a2, b2, c2) = matrix.tolist()  # columns (a, b, c), rows 0-2
        return a0 * (b1 * c2 - b2 * c1) - b0 * (a1 * c2 - a2 * c1) + c0 * (a1 * b2 - a2 * b1)
    return float(np.linalg.det(matrix))


def adjugate(matrix: np.ndarray) -> np.ndarray:
    """adj(M), with M adj(M) = det(M) I; closed forms up to 3×3."""
    n = matrix.shape[0]
    if n == 1:
        return np.ones((1, 1))
    if n == 2:
        (a, b), (c, d) = matrix.tolist()
        return np.array([[d, -b], [-c, a]])
    if n == 3:
        return cofactors3(matrix).T
    return np.linalg.det(matrix) * np.linalg.inv(matrix)


def inverse_small(matrix: np.ndarray) -> np.ndarray:
    if matrix.shape[0] == 1:
        return 1.0 / matrix  # adj / det = [[1 / m]], in one numpy call
    if matrix.shape[0] == 3:
        C = cofactors3(matrix)
        return C.T / float(matrix[0] @ C[0])
    if matrix.shape[0] > 3:
        return np.linalg.inv(matrix)
    return adjugate(matrix) / det_small(matrix)


def solve_small(matrix: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """x of M x = rhs for a well-conditioned M (eq (1)'s ⁰D, the system's inertia about the base: symmetric positive
    definite): 1×1 by a division, 3×3 by x = adj(M) rhs / det M with :func:`cofactors3`'s cofactors, here on Python
    floats throughout (the cofactors' array and its products cost 6 µs more than these floats, and eq (9)'s
    right-hand side solves one with ⁰D at every evaluation); any other size, or a singular 3×3 (numpy's LinAlgError
    then), by numpy's LU."""
    if matrix.shape == (1, 1):
        return rhs / matrix[0, 0]
    if matrix.shape != (3, 3):
        return np.linalg.solve(matrix, rhs)
    (a, b, c), (d, e, f), (g, h, i) = matrix.tolist()
    x, y, z = rhs.tolist()
    c00, c01, c02 = e * i - f * h, f * g - d * i, d * h - e * g  # row 0 of the cofactors (column 0 of adj M)
    det = a * c00 + b * c01 + c * c02
    if det == 0.0:
        return np.linalg.solve(matrix, rhs)
    return np.array(
        [
            (c00 * x + (h * c - i * b) * y + (b * f - c * e) * z) / det,
            (c01 * x + (i * a - g * c) * y + (c * d - a * f) * z) / det,
            (c02 * x + (g * b - h * a) * y + (a * e - b * d) * z) / det,
        ]
    )


def regularised_inverse(S: np.ndarray, damping: float = 0.0) -> tuple[float, np.ndarray]:
    """(r, r·S⁺): the regulariser r and r times the inverse used by eq (8), smooth through a DS.

    A square S gives r = det S and adj S; a wide S (a redundant arm) r = det(S Sᵀ) and Sᵀ adj(S Sᵀ), its
    minimum-norm inverse times r; ``damping`` λ > 0 gives r = 1 and the damped least squares
    Sᵀ (S Sᵀ + λ² I)⁻¹ of reference [7].
    """
    if damping > 0.0:
        return 1.0, S.T @ inverse_small(S @ S.T + damping**2 * np.eye(S.shape[0]))
    if S.shape[0] == S.shape[1]:
        return det_small(S), adjugate(S)
    SSt = S @ S.T
    return det_small(SSt), S.T @ adjugate(SSt)
