"""Closed-form linear algebra over stacks of small matrices (…, n, n): determinant, adjugate and inverse of
each, with M adj(M) = det(M) I, expanded in closed form up to 3×3 (numpy's LAPACK calls above that).

What the batched engine (:mod:`ffsr_pin.follow.engine.rates`) and the measures' batched forms
(:meth:`ffsr_pin.model.measures.base.Measure.batched_value`) evaluate for K configurations at once; the
single-matrix forms are :mod:`ffsr_pin.model.linalg`.
"""

from __future__ import annotations

import numpy as np

# ``einsum``: the C function that ``np.einsum`` calls when it is not asked to ``optimize`` (its default), called
# directly: the same numbers, without the Python wrapper's dispatch (about 4 µs a call, as much as the sum itself on
# the batched engine's stacks of a few dozen rows, which make some twenty of them per step).
try:  # numpy >= 2
    from numpy._core.multiarray import c_einsum as einsum
except ImportError:  # pragma: no cover - numpy 1.x
    from numpy.core.multiarray import c_einsum as einsum  # type: ignore[no-redef]  # noqa: F401


def _adjugate_indices_3x3() -> np.ndarray:
    """Flat indices (4, 9) such that adj(M)[j, i] = M[i1, j1] M[i2, j2] − M[i1, j2] M[i2, j1] (i1 = i + 1 …, cyclic)."""
    out = np.empty((4, 9), dtype=int)
    for i in range(3):
        i1, i2 = (i + 1) % 3, (i + 2) % 3
        for j in range(3):
            j1, j2 = (j + 1) % 3, (j + 2) % 3
            out[:, 3 * j + i] = (3 * i1 + j1, 3 * i2 + j2, 3 * i1 + j2, 3 * i2 + j1)
    return out


_ADJUGATE_3X3 = _adjugate_indices_3x3()
_FACTOR_PAIRS = _ADJUGATE_3X3[[0, 2, 1, 3]].reshape(2, 18)
"""The same indices as two rows of factors, [a | c] over [b | d]: one gather gives (K, 2, 18), one product a·b and
c·d at once (each entry the same product as written out)."""
_FIRST_COFACTOR_PAIRS = _ADJUGATE_3X3[[0, 2, 1, 3]][:, [0, 3, 6]].reshape(2, 6)
"""The pairs of :data:`_FACTOR_PAIRS` for adj(M)[j, 0], j = 0, 1, 2, alone (what the determinant needs)."""


def _products(flat: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    """a·b − c·d (K, n) of the factor pairs ``pairs`` (2, 2n) gathered from the flat matrices (K, 9)."""
    gathered = flat.take(pairs, axis=1)  # (K, 2, 2n), row-major (a fancy index would lay it out K-fastest)
    products = gathered[:, 0] * gathered[:, 1]  # [a b | c d]
    n = pairs.shape[1] // 2
    return products[:, :n] - products[:, n:]


def _first_row_det(flat: np.ndarray, first_column: np.ndarray) -> np.ndarray:
    """det M = Σ_j M[0, j] adj(M)[j, 0], summed in the order of j (``first_column``: adj(M)[j, 0] (K, 3))."""
    first_row = flat[:, :3] * first_column
    return first_row[:, 0] + first_row[:, 1] + first_row[:, 2]


def det_and_adjugate(M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(det M, adj M) of each matrix of a stack (…, n, n), with M adj(M) = det(M) I; closed forms up to 3×3
    (det expanded along the first row)."""
    n = M.shape[-1]
    if n == 1:
        return M[..., 0, 0].copy(), np.ones_like(M)
    if n == 2:
        out = np.empty_like(M)
        out[..., 0, 0], out[..., 1, 1] = M[..., 1, 1], M[..., 0, 0]
        out[..., 0, 1], out[..., 1, 0] = -M[..., 0, 1], -M[..., 1, 0]
        return M[..., 0, 0] * M[..., 1, 1] - M[..., 0, 1] * M[..., 1, 0], out
    if n == 3:
        flat = M.reshape(-1, 9)
        adjugate = _products(flat, _FACTOR_PAIRS)
        det = _first_row_det(flat, adjugate[:, ::3])  # adj(M)[j, 0] at flat 0, 3, 6
        return det.reshape(M.shape[:-2]), adjugate.reshape(M.shape)
    det = np.linalg.det(M)
    return det, det[..., None, None] * np.linalg.inv(M)


def det_batch(M: np.ndarray) -> np.ndarray:
    """det of each matrix of a stack (…, n, n); closed forms up to 3×3 (for 3×3 the expansion along the first row
    of :func:`det_and_adjugate`, the same numbers, without the adjugate's other six entries)."""
    n = M.shape[-1]
    if n > 3:
        return np.linalg.det(M)
    if n < 3:
        return det_and_adjugate(M)[0]
    flat = M.reshape(-1, 9)
    return _first_row_det(flat, _products(flat, _FIRST_COFACTOR_PAIRS)).reshape(M.shape[:-2])


def inverse_batch(M: np.ndarray) -> np.ndarray:
    if M.shape[-1] > 3:
        return np.linalg.inv(M)
    det, adjugate = det_and_adjugate(M)
    return adjugate / det[..., None, None]
