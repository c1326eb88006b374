"""Seeds of the inverse kinematics at A from a table over the base-frame target sphere (square arms, h_CM = 0).

With the CM fixed at the inertial origin, the start point A is reached where p(q) = t with t = R0ᵀ A in the base
frame (eq 28), and |t| = |A| whatever the attitude R0: every attitude's target lies on the sphere of radius |A|
(on the circle of that radius in the base plane, for a planar system). So the solutions over that sphere are
tabulated once per problem, on fixed grids of directions (a Fibonacci sphere; equally spaced angles on the circle),
coarse to fine (``LEVELS``): the coarsest by the exhaustive multi-start search of :mod:`.batched`, each finer one
seeded from the one before it, exactly as an attitude is seeded from the finest.

An attitude's seeds are the roots at its nearest grid point t_g, each moved by one predictor step with the
Jacobian J stored there, q + J⁻¹ (t − t_g) (the Euler predictor of a predictor–corrector continuation; Allgower &
Georg, *Numerical Continuation Methods*, Springer 1990, ch. 2), then corrected by the damped Gauss–Newton
descent (:func:`~.descent.descend`). Where the descent ends with all B isolated solutions of the arm
(:func:`~.per_sample.isolated_solution_bound`: 2 for a planar 2R chain, 4 for a spatial 3R one) and none is singular,
no other start can add one: the attitude's solutions, and so its branch, are the exhaustive search's. Otherwise
(a grid point or attitude near the edge of reach, where roots merge) it is inconclusive and goes to that search.

Deterministic: the grids, and so each attitude's seeds, depend on the problem only, not on the batch it is in.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ffsr_pin.follow.engine.rates import BatchModel
from ffsr_pin.follow.ik.descent import Descent, descend
from ffsr_pin.model.reach import halton_joint_angles

LEVELS = {2: (16, 256), 3: (32, 512)}
"""Grid points of each level of the table, per task dimension (2: the circle, 3: the sphere)."""
NEAREST_CHUNK = 1024
"""Targets whose nearest grid point is found in one array operation (a (chunk, G, d) array of differences)."""
PREDICTOR_LIMIT = 0.5
"""[rad] A predictor step longer than this (a root near a singular J) is not taken: the seed is the root itself."""


def grid_directions(size: int, dimension: int) -> np.ndarray:
    """``size`` unit vectors (size, dimension): equally spaced angles on the circle, or a Fibonacci sphere."""
    i = np.arange(size) + 0.5
    if dimension == 2:
        angle = 2.0 * np.pi * i / size
        return np.column_stack([np.cos(angle), np.sin(angle)])
    z = 1.0 - 2.0 * i / size
    azimuth = np.pi * (3.0 - np.sqrt(5.0)) * i  # the golden angle
    ring = np.sqrt(1.0 - z * z)
    return np.column_stack([ring * np.cos(azimuth), ring * np.sin(azimuth), z])


@dataclass(frozen=True)
class SeedTable:
    """The roots of p(q) = t at the grid targets ``points`` (G, d) [m]: ``roots`` (G, B, N) [rad] and their
    Jacobians ∂p/∂q ``jacobians`` (G, B, d, N), where ``complete`` (G,) (all B found, none singular)."""

    points: np.ndarray
    roots: np.ndarray
    jacobians: np.ndarray
    complete: np.ndarray

    @property
    def bound(self) -> int:
        return self.roots.shape[1]

    def nearest(self, targets: np.ndarray) -> np.ndarray:
        """The index (K,) of each target's nearest grid point, by its squared distance to every one of them (at most
        512 points: the exhaustive comparison is a few array operations a chunk, and needs no k-d tree). A target
        that is not finite has no nearest point: ValueError (its squared distances would all be NaN, whose argmin
        is index 0, a wrong seed given silently)."""
        if not np.all(np.isfinite(targets)):
            raise ValueError(f"the IK seed table has no nearest grid point of a target that is not finite: {targets}")
        nearest = np.empty(targets.shape[0], dtype=np.intp)
        for start in range(0, targets.shape[0], NEAREST_CHUNK):
            chunk = targets[start : start + NEAREST_CHUNK]
            gap = chunk[:, None, :] - self.points[None, :, :]
            nearest[start : start + NEAREST_CHUNK] = np.argmin(np.einsum("kgd,kgd->kg", gap, gap), axis=1)
        return nearest

    def seeds(self, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(seeds (K, B, N) [rad], usable (K,)): the predicted roots of each target's nearest grid point, and
        whether that point has all B (the others are left to the exhaustive search)."""
        nearest = self.nearest(targets)
        roots, J = self.roots[nearest], self.jacobians[nearest]
        gap = np.broadcast_to((targets - self.points[nearest])[:, None, :, None], J.shape[:3] + (1,))
        usable = self.complete[nearest]
        step = np.zeros_like(roots)
        if np.any(usable):
            step[usable] = np.linalg.solve(J[usable], gap[usable])[..., 0]
        step[np.linalg.norm(step, axis=2) > PREDICTOR_LIMIT] = 0.0
        return roots + step, usable

    def search(
        self, bm: BatchModel, targets: np.ndarray, dims: list[int]
    ) -> tuple[np.ndarray, np.ndarray, Descent | None]:
        """Descend from each target's seeds: (conclusive (K,), usable (K,), the descent of the usable targets in
        their order, or None when none is). Conclusive: the descent found all B solutions, none singular."""
        seeds, usable = self.seeds(targets)
        conclusive = np.zeros(targets.shape[0], dtype=bool)
        if not np.any(usable):
            return conclusive, usable, None
        descent = descend(bm, targets[usable], seeds[usable], dims, self.bound)
        conclusive[usable] = descent.complete(self.bound)
        return conclusive, usable, descent


def _tabulate(
    bm: BatchModel,
    points: np.ndarray,
    dims: list[int],
    bound: int,
    exhaustive_seeds: np.ndarray,
    coarser: SeedTable | None,
) -> SeedTable:
    """The table at ``points``: seeded from ``coarser`` where it is conclusive, by the exhaustive search elsewhere."""
    G, n = points.shape[0], exhaustive_seeds.shape[1]
    roots, jacobians = np.zeros((G, bound, n)), np.zeros((G, bound, len(dims), n))
    complete = np.zeros(G, dtype=bool)

    def record(which: np.ndarray, descent: Descent) -> None:
        done = descent.complete(bound)
        rows = descent.roots[done]  # (M, B) row indices, all B filled where complete
        roots[which[done]] = descent.joint_angles[rows]
        jacobians[which[done]] = descent.jacobian[rows]
        complete[which[done]] = True

    todo = np.arange(G)
    if coarser is not None:
        conclusive, usable, descent = coarser.search(bm, points, dims)
        if descent is not None:
            record(np.flatnonzero(usable), descent)
        todo = np.flatnonzero(~conclusive)
    if todo.size:
        starts = np.broadcast_to(exhaustive_seeds, (todo.size,) + exhaustive_seeds.shape)
        record(todo, descend(bm, points[todo], starts, dims, bound))
    return SeedTable(points, roots, jacobians, complete)


def build_seed_table(bm: BatchModel, radius: float, dims: list[int], bound: int, exhaustive_starts: int) -> SeedTable:
    """The table over the sphere (circle) of ``radius`` [m], level by level (``LEVELS``); the coarsest is searched
    from ``exhaustive_starts`` Halton seeds, as the exhaustive search is."""
    exhaustive_seeds = halton_joint_angles(bm.dof, exhaustive_starts)
    table = None
    for size in LEVELS[len(dims)]:
        table = _tabulate(bm, radius * grid_directions(size, len(dims)), dims, bound, exhaustive_seeds, table)
    return table
