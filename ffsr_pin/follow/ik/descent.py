"""Damped Gauss–Newton descents on p(q) = target (eq 28) for K targets at once, S seeds each, in lockstep.

Each seed runs the backtracking iteration of :mod:`.per_sample` (a step of
:func:`~ffsr_pin.follow.ik.per_sample.gauss_newton_steps` is taken only if it lowers |p(q) − target|, else halved).
A seed drops out once it has converged (|p(q) − target| < ``POSITION_TOLERANCE``), stalled at a local minimum of
the residual, or met a solution its target already has; all of a target's seeds drop out once it has ``bound``
distinct regular roots (:func:`~ffsr_pin.follow.ik.per_sample.isolated_solution_bound`), unless one of its roots
is singular (then every seed runs). The seeds are any (K, S, N) array: the same Halton starts for every target
(:mod:`.batched`'s exhaustive search) or each target's own (:mod:`.seed_table`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ffsr_pin.follow.engine.rates import BatchModel
from ffsr_pin.follow.ik.per_sample import (
    DISTINCT_ANGLE,
    DUPLICATE_ANGLE,
    DUPLICATE_RESIDUAL,
    ITERATIONS,
    POSITION_TOLERANCE,
    STALLED_STEP,
    gauss_newton_steps,
    regular_roots,
    wrap_angles,
)


@dataclass
class Descent:
    """The end of K × S descents, row k·S + s for seed s of target k.

    ``joint_angles`` (K·S, N) [rad], ``residual`` (K·S,) [m], ``jacobian`` (K·S, d, N) at the joint angles;
    ``roots`` (K, B) the rows of each target's distinct regular roots (the first ``root_count`` of them; B the
    bound, 0 without one); ``singular_root`` (K,): a target with a root where J is singular (its count of
    roots is not reliable). ``seeds`` is S.
    """

    joint_angles: np.ndarray
    residual: np.ndarray
    jacobian: np.ndarray
    roots: np.ndarray
    root_count: np.ndarray
    singular_root: np.ndarray
    seeds: int

    def complete(self, bound: int | None) -> np.ndarray:
        """(K,) whether a target has all ``bound`` of its isolated solutions: no other seed can add one."""
        if bound is None:
            return np.zeros(self.root_count.size, dtype=bool)
        return (self.root_count >= bound) & ~self.singular_root


def _add_distinct_roots(
    attitudes: np.ndarray, rows: np.ndarray, Q: np.ndarray, roots: np.ndarray, count: np.ndarray
) -> None:
    """Record each root row ``rows`` (M,) of target ``attitudes`` (M,), sorted, in ``roots`` (K, B) unless that
    target has it already (ik.DISTINCT_ANGLE, wrapped) or has B; ``count`` (K,) counts them. Roots of the same
    target are taken one per round, so two found at once are compared with each other too."""
    occurrence = np.arange(attitudes.size) - np.searchsorted(attitudes, attitudes, side="left")
    slots = np.arange(roots.shape[1])
    for rank in range(int(occurrence.max()) + 1 if attitudes.size else 0):
        pick = occurrence == rank
        k, r = attitudes[pick], rows[pick]
        gap = np.abs(wrap_angles(Q[r][:, None, :] - Q[roots[k]]))
        seen = np.any(np.all(gap < DISTINCT_ANGLE, axis=2) & (slots[None] < count[k][:, None]), axis=1)
        new = ~seen & (count[k] < roots.shape[1])
        roots[k[new], count[k[new]]] = r[new]
        count[k[new]] += 1


def descend(bm: BatchModel, targets: np.ndarray, seeds: np.ndarray, dims: list[int], bound: int | None) -> Descent:
    """Descend from ``seeds`` (K, S, N) [rad] onto ``targets`` (K, d) [m] (base frame, relative to the CM; the
    coordinates ``dims`` of p(q)); see the module docstring."""
    K, S, n = seeds.shape
    Q = seeds.reshape(K * S, n).copy()  # target-major: row k*S + s
    T = np.repeat(targets, S, axis=0)
    X, J = bm.positions_and_jacobians(Q)
    error = T - X[:, dims]
    norm = np.sqrt(np.einsum("ki,ki->k", error, error))
    J = J[:, dims]
    step = gauss_newton_steps(J, error, norm)
    found = np.zeros((K, S, n))  # converged seeds, per attitude (where ``has_found``)
    has_found = np.zeros((K, S), dtype=bool)
    roots, root_count = np.zeros((K, bound or 0), dtype=int), np.zeros(K, dtype=int)
    unbounded = np.zeros(K, dtype=bool)  # attitudes with a singular root: every start runs (see ik.regular_roots)
    active = np.arange(K * S)
    for iteration in range(ITERATIONS + 1):
        converged = norm[active] < POSITION_TOLERANCE
        found[active[converged] // S, active[converged] % S] = Q[active[converged]]
        has_found[active[converged] // S, active[converged] % S] = True
        moving = ~converged & (np.sqrt(np.einsum("ki,ki->k", step[active], step[active])) >= STALLED_STEP)
        if bound is not None and np.any(converged):
            c = active[converged]
            regular = regular_roots(J[c])
            unbounded[c[~regular] // S] = True
            _add_distinct_roots(c[regular] // S, c[regular], Q, roots, root_count)
            moving &= (root_count[active // S] < bound) | unbounded[active // S]  # else: it has all its solutions
        # A seed converging onto a solution its attitude already has stops early (as in ik.solve_ik).
        close = moving & (norm[active] < DUPLICATE_RESIDUAL)
        if np.any(close):
            c = active[close]
            gap = np.abs(wrap_angles(Q[c][:, None, :] - found[c // S]))
            duplicate = np.any(np.all(gap < DUPLICATE_ANGLE, axis=2) & has_found[c // S], axis=1)
            moving[np.flatnonzero(close)[duplicate]] = False
        active = active[moving]
        if active.size == 0 or iteration == ITERATIONS:
            break
        trial = Q[active] + step[active]  # backtracking: a step is taken only if it lowers the residual
        X, J_trial = bm.positions_and_jacobians(trial)
        trial_error = T[active] - X[:, dims]
        trial_norm = np.sqrt(np.einsum("ki,ki->k", trial_error, trial_error))
        better = trial_norm < norm[active]
        a = active[better]
        Q[a], error[a], norm[a], J[a] = trial[better], trial_error[better], trial_norm[better], J_trial[better][:, dims]
        step[a] = gauss_newton_steps(J[a], error[a], norm[a])
        step[active[~better]] *= 0.5
    return Descent(Q, norm, J, roots, root_count, unbounded, S)
