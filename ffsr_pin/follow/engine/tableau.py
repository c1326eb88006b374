"""The Dormand–Prince 5(4) embedded Runge–Kutta pair with its fourth-order dense output (Dormand & Prince,
"A family of embedded Runge–Kutta formulae", J. Comput. Appl. Math. 6, 1980; the coefficients of scipy's
``RK45``), and the step-size control constants the batched engine uses.

    stages k_s = f(y + h Σ_j A[s][j] k_j),   y_new = y + h Σ_s B[s] k_s,   error = h Σ_s E[s] k_s (7 stages, FSAL)
    y(λ + θ h) = y + h Σ_j (Σ_s k_s P[s, j]) θ^(j+1),   θ ∈ [0, 1]
"""

from __future__ import annotations

import numpy as np

from ffsr_pin.model.batched_linalg import einsum

C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0])
A = [
    [],
    [1 / 5],
    [3 / 40, 9 / 40],
    [44 / 45, -56 / 15, 32 / 9],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
]
STAGE_WEIGHTS = [np.array(row) for row in A]
"""A's rows as arrays (each stage's weights of the stages before it)."""
B = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
E = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
P = np.array(
    [
        [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
        [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
        [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
        [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
        [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
    ]
)
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0
"""Step-size control: the safety factor and the bounds of a step's growth per step."""


def dense(y: np.ndarray, h: np.ndarray, coefficients: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """The dense output y(λ_old + θ h) for each sample (θ (M,)), from the coefficients Σ_s k_s P[s, j] (M, D, 4)."""
    powers = theta[:, None] ** np.arange(1, 5)
    return y + h[:, None] * einsum("mdj,mj->md", coefficients, powers)
