"""S(q1, q2) of a planar 2-dof free-floating robot in the form of eq (12), and its level curves (eq 14).

The singularity function of eq (12) is ``S(q1, q2) = det A``, the determinant of the planar 3×3 matrix A of
eq (5). For a planar two-link arm it has the form

    S(q1, q2) = k0(q1) + k1(q1) sin q2 + k2(q1) cos q2                                    (12)–(13)

Here the k_i are *not* taken from the paper's formulas for Table I: they are fitted from Pinocchio's det A at a
grid of (q1, q2), as Fourier series in q1 (exact, since det A is a trigonometric polynomial), and the fit is
checked against det A at other configurations. The level curves S = S* (eq 14) are
``q2 = asin((S* − k0)/R) − φ`` and ``π − asin((S* − k0)/R) − φ`` with ``R cos φ = k1``, ``R sin φ = k2``; the two
branches meet where |S* − k0| = R, and are traced here as closed loops in (q1, q2) (see :func:`level_set_loops`).

Both the tangency method of section IV (:mod:`ffsr_pin.planners.planar`) and the planar workspaces of Fig. 4a
(:mod:`ffsr_pin.analysis.workspace`) use them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ffsr_pin.errors import FfsrError
from ffsr_pin.model.robot import FreeFloatingRobot

FIT_Q1_SAMPLES = 24
"""q1 samples of the fit of the k_i (resolves harmonics of q1 up to order 11)."""
FIT_Q2_SAMPLES = 8
"""q2 samples per q1 of the fit; harmonics 2 and 3 of q2 are fitted too and must vanish (eq 12's form)."""
FIT_TOLERANCE = 1e-8
"""Largest fit error allowed, relative to max |S|."""


# -- eqs (12)–(14): the singularity function and its level curves ---------------------------------------------
@dataclass(frozen=True)
class SingularityFunction:
    """S(q1, q2) = k0(q1) + k1(q1) s2 + k2(q1) c2 (eqs 12–13), the k_i as Fourier series in q1.

    ``cos_coeffs`` and ``sin_coeffs`` have shape (3, H + 1): k_i(q1) = Σ_h cos_coeffs[i, h] cos(h q1) +
    sin_coeffs[i, h] sin(h q1).
    """

    cos_coeffs: np.ndarray
    sin_coeffs: np.ndarray
    fit_error: float

    @classmethod
    def fit(
        cls, measure: Callable[[np.ndarray], float], q1_samples: int = FIT_Q1_SAMPLES, q2_samples: int = FIT_Q2_SAMPLES
    ) -> SingularityFunction:
        """Fit the k_i of eq (13) from the measure ``measure(q)`` (det A) of a planar 2-dof robot."""
        q1 = 2.0 * np.pi * np.arange(q1_samples) / q1_samples
        q2 = 2.0 * np.pi * np.arange(q2_samples) / q2_samples
        values = np.array([[measure(np.array([a, b])) for b in q2] for a in q1])
        basis = np.column_stack(
            [np.ones_like(q2), np.sin(q2), np.cos(q2), np.sin(2 * q2), np.cos(2 * q2), np.sin(3 * q2), np.cos(3 * q2)]
        )
        coeffs = np.linalg.lstsq(basis, values.T, rcond=None)[0]  # (7, q1_samples)
        scale = max(float(np.max(np.abs(values))), 1e-300)
        higher = float(np.max(np.abs(coeffs[3:]))) / scale
        if higher > FIT_TOLERANCE:
            raise FfsrError(
                f"the singularity measure is not of the form k0(q1) + k1(q1) sin q2 + k2(q1) cos q2 of eq (12) "
                f"(harmonics of q2 above 1 reach {higher:.2g} of max |S|); section IV needs measure: augmented (det A)"
            )
        k = coeffs[:3]  # (3, q1_samples): k_i at the q1 samples
        spectrum = np.fft.rfft(k, axis=1) / q1_samples
        harmonics = q1_samples // 2 - 1
        cos_coeffs = 2.0 * spectrum.real[:, : harmonics + 1]
        sin_coeffs = -2.0 * spectrum.imag[:, : harmonics + 1]
        cos_coeffs[:, 0] /= 2.0
        sin_coeffs[:, 0] = 0.0
        function = cls(cos_coeffs=cos_coeffs, sin_coeffs=sin_coeffs, fit_error=0.0)
        # Check the fit where it was not fitted.
        rng = np.random.default_rng(0)
        checks = rng.uniform(-np.pi, np.pi, size=(16, 2))
        error = max(abs(function(a, b) - measure(np.array([a, b]))) for a, b in checks) / scale
        if error > FIT_TOLERANCE:
            raise FfsrError(
                f"the fit of eq (13)'s k_i to det A misses by {error:.2g} of max |S|: this robot's S(q1, q2) is not "
                "a low-order trigonometric polynomial; section IV needs a planar 2-dof arm with revolute joints"
            )
        return cls(cos_coeffs=cos_coeffs, sin_coeffs=sin_coeffs, fit_error=float(error))

    def _harmonics(self, q1: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        h = np.arange(self.cos_coeffs.shape[1])
        angle = np.multiply.outer(np.asarray(q1, dtype=float), h)
        return h, np.cos(angle), np.sin(angle)

    def k(self, q1: np.ndarray | float) -> np.ndarray:
        """(k0, k1, k2) at q1 (eq 13); shape (3,) + shape of q1."""
        _, c, s = self._harmonics(q1)
        return np.moveaxis(c @ self.cos_coeffs.T + s @ self.sin_coeffs.T, -1, 0)

    def dk(self, q1: np.ndarray | float) -> np.ndarray:
        """d(k0, k1, k2)/dq1."""
        h, c, s = self._harmonics(q1)
        return np.moveaxis(-s @ (self.cos_coeffs * h).T + c @ (self.sin_coeffs * h).T, -1, 0)

    def __call__(self, q1, q2):
        k0, k1, k2 = self.k(q1)
        return k0 + k1 * np.sin(q2) + k2 * np.cos(q2)

    def gradient(self, q1, q2) -> tuple[np.ndarray, np.ndarray]:
        """(∂S/∂q1, ∂S/∂q2); the margin curve's slope of eq (21) is −∂S/∂q1 / ∂S/∂q2."""
        k0, k1, k2 = self.k(q1)
        d0, d1, d2 = self.dk(q1)
        s2, c2 = np.sin(q2), np.cos(q2)
        return d0 + d1 * s2 + d2 * c2, k1 * c2 - k2 * s2

    def margin_slope(self, q1, q2):
        """λ2 of eq (21)."""
        dS1, dS2 = self.gradient(q1, q2)
        return -dS1 / dS2

    def amplitude(self, q1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(k0, R, φ) with k1 s2 + k2 c2 = R sin(q2 + φ) (eq 14c, with the quadrant of atan2)."""
        k0, k1, k2 = self.k(q1)
        return k0, np.hypot(k1, k2), np.arctan2(k2, k1)

    def margin_q2(self, q1, level: float, clip: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """The two branches of eq (14) for S* = ``level``; NaN where S = S* has no solution at this q1
        (``clip``: take the fold's value there instead, for points known to lie on the curve up to round-off)."""
        k0, R, phi = self.amplitude(q1)
        with np.errstate(invalid="ignore", divide="ignore"):
            u = (level - k0) / R
        a = np.arcsin(np.clip(u, -1.0, 1.0))
        if not clip:
            a = np.where(np.abs(u) <= 1.0, a, np.nan)
        return a - phi, np.pi - a - phi

    def extremes(self) -> tuple[float, float]:
        """(S_min, S_max) over the torus: the extremes over q1 of k0 ∓ R."""
        from scipy.optimize import minimize_scalar

        q1 = np.linspace(-np.pi, np.pi, 2001)
        step = q1[1] - q1[0]
        found = []
        for sign in (-1.0, 1.0):
            envelope = lambda x: -sign * (self.amplitude(x)[0] + sign * self.amplitude(x)[1])
            best = q1[int(np.argmin(envelope(q1)))]
            result = minimize_scalar(
                envelope, bounds=(best - step, best + step), method="bounded", options={"xatol": 1e-12}
            )
            found.append(float(-sign * result.fun))
        return found[0], found[1]


@dataclass
class LevelLoop:
    """One closed curve of S = S* in (q1, q2), parametrised by s ∈ [0, span].

    Where eq (14) has solutions only on q1 ∈ [qa, qb], branch (14a) runs from qa to qb for s ∈ [0, 1] and
    branch (14b) back for s ∈ [1, 2], with q1 = qa + (qb − qa)(1 − cos πs)/2, which keeps the curve smooth
    through the folds at qa and qb. Where eq (14) has solutions for every q1, each branch is its own loop
    around the torus, q1 = q1_0 + 2π s, s ∈ [0, 1].
    """

    function: SingularityFunction
    level: float
    qa: float
    qb: float
    branch: int | None  # None: a folded loop of both branches; 0 / 1: branch (14a) / (14b) around the torus

    @property
    def span(self) -> float:
        return 2.0 if self.branch is None else 1.0

    def point(self, s: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        s = np.asarray(s, dtype=float)
        if self.branch is None:
            first = s <= 1.0
            t = np.where(first, s, s - 1.0)
            w = (1.0 - np.cos(np.pi * t)) / 2.0
            q1 = np.where(first, self.qa + (self.qb - self.qa) * w, self.qb - (self.qb - self.qa) * w)
            a, b = self.function.margin_q2(q1, self.level, clip=True)  # the folds are met up to round-off
            q2 = np.where(first, a, b)
        else:
            q1 = self.qa + 2.0 * np.pi * s
            q2 = self.function.margin_q2(q1, self.level)[self.branch]
        return q1, q2


def level_set_loops(function: SingularityFunction, level: float, grid: int = 4096) -> list[LevelLoop]:
    """The closed curves of S(q1, q2) = ``level`` (eq 14; eq 20 for the margin S0, the singularity curves for 0)."""
    q1 = np.linspace(-np.pi, np.pi, grid, endpoint=False)
    k0, R, _ = function.amplitude(q1)
    excess = np.abs(level - k0) - R  # ≤ 0 where eq (14) has solutions
    inside = excess <= 0.0
    if inside.all():
        return [LevelLoop(function, level, -np.pi, np.pi, branch) for branch in (0, 1)]
    if not inside.any():
        return []

    def edge(i: int) -> float:  # the fold between samples i and i + 1 (cyclic)
        x0, x1 = q1[i], q1[i] + 2.0 * np.pi / grid
        g = lambda x: abs(level - function.amplitude(x)[0]) - function.amplitude(x)[1]
        return float(brentq(g, x0, x1, xtol=1e-14))

    start = int(np.argmin(inside))  # an outside sample: runs of inside samples start after it
    order = (start + np.arange(grid)) % grid
    loops, run_start = [], None
    for j, i in enumerate(order):
        prev = order[j - 1]
        if inside[i] and not inside[prev]:
            run_start = edge(prev)
        if not inside[i] and inside[prev] and run_start is not None:
            qb = edge(prev)
            if qb < run_start:
                qb += 2.0 * np.pi
            loops.append(LevelLoop(function, level, run_start, qb, None))
            run_start = None
    if run_start is not None:  # the run wraps to the first outside sample
        qb = edge(order[-1])
        loops.append(LevelLoop(function, level, run_start, qb + (2.0 * np.pi if qb < run_start else 0.0), None))
    return loops


def fit_singularity_function(robot: FreeFloatingRobot, measure: Callable[[np.ndarray], float]) -> SingularityFunction:
    """Eq (13)'s k_i for a planar 2-dof robot, fitted from its measure ``measure(q)`` (det A)."""
    if not robot.planar or robot.dof != 2:
        kind = "planar" if robot.planar else "spatial"
        raise FfsrError(
            f"{robot.source}: section IV applies to planar robots with 2 joints; this one is {kind} with "
            f"{robot.dof} joints (use the spatial planner, or ffsr scan)"
        )
    return SingularityFunction.fit(measure)
