"""The length limit as a repair: a candidate longer than the limit is shrunk toward the line onto it.

A candidate's waypoints W_k (k = 1 … K, between A and B) deviate from the line's own, L_k = A + k/(K + 1) (B − A).
The path through A, L_k + s (W_k − L_k), B is the line at s = 0 (length |AB|, within any limit ≥ 1 |AB|) and the
candidate at s = 1; when the candidate is longer than ``max_length_ratio`` |AB|, the repair takes the largest s
(the root of its length's excess over the limit by the Illinois method, regula falsi with the retained end's value
halved: M. Dowell and P. Jarratt, BIT 11, 1971; at most :data:`ITERATIONS` steps) at which the path is within the limit, so every path that is followed is
too, and the answer needs no length check to be admissible.

This is the repair of infeasible candidates by projection onto the feasible set: "Baldwinian", the repaired path
is scored and CMA-ES is told that score for its own, unrepaired sample (N. Hansen, A. S. P. Niederberger,
L. Guzzella, P. Koumoutsakos, "A method for handling uncertainty in evolutionary optimization with an application
to feedback control of combustion", IEEE Trans. Evol. Comput. 13(1), 2009, whose boundary handling adds a
penalty on the squared distance of the repair; here :data:`~ffsr_pin.planners.search.run.REPAIR_WEIGHT`). The optimum of the
search lies on the limit (a path further from the line keeps |S| higher), where a penalty on the excess length
(the search's earlier means) makes a ridge that CMA-ES climbs slowly: on Example 2's paper start the best score
reached 10.9 in 11–15 generations with the repair and in 21–27 without it (seeds 1–3, 24 candidates a
generation), and the search stopped after 15, 16, 28 and 16 generations at min |S_in| 59.2–60.3 (seeds 1–4)
where it stopped after 26, 20, 29 and 6 at 49.7–60.2.
"""

from __future__ import annotations

import numpy as np

from ffsr_pin.paths.batched import BATCHED_TYPES

MIN_CHORD = 1e-6
"""[m] consecutive waypoints closer than this make no path to measure (the batched paths refuse below 1e-9)."""
TOLERANCE = 1e-9
"""The repaired path's length lies between one and two of this fraction below the limit: below it by far more than
the single path's own quadrature (:attr:`~ffsr_pin.paths.base.Path.length`) differs from the batched one (1e-15)."""
ITERATIONS = 60
"""Illinois steps at most (about 6 to 10 reach :data:`TOLERANCE`)."""


def fit_length(kind: str, points: np.ndarray, duration: float, limit: float) -> tuple[np.ndarray, np.ndarray]:
    """The waypoints (B, K + 2, d) [m] of ``kind`` paths, those of paths longer than ``limit`` [m] shrunk toward
    the line from the first to the last (see the module docstring), and each path's s (1: unchanged)."""
    points = np.array(points, dtype=float)
    B, m, _ = points.shape
    shrink = np.ones(B)
    over = np.flatnonzero(_lengths(kind, points, duration) > limit)
    if not over.size:
        return points, shrink
    fractions = np.linspace(0.0, 1.0, m)[None, :, None]
    line = points[over, :1] + fractions * (points[over, -1:] - points[over, :1])
    deviation = points[over] - line
    target = limit * (1.0 - TOLERANCE)  # below the limit by more than two quadratures of one length differ
    lo = _root(
        lambda s, rows: _lengths(kind, line[rows] + s[:, None, None] * deviation[rows], duration), over.size, target
    )
    points[over] = line + lo[:, None, None] * deviation
    shrink[over] = lo
    return points, shrink


def _lengths(kind: str, points: np.ndarray, duration: float) -> np.ndarray:
    """The length [m] of each path (B,); NaN for one with coinciding consecutive waypoints (no path: the scorer's
    lowest tier), or with waypoints that are not finite."""
    chords = np.linalg.norm(np.diff(points, axis=1), axis=2)
    valid = np.all(np.isfinite(chords), axis=1) & (np.nan_to_num(chords, nan=0.0).min(axis=1) >= MIN_CHORD)
    out = np.full(len(points), np.nan)
    if valid.any():
        out[valid] = BATCHED_TYPES[kind](points[valid], duration).lengths()
    return out


def _root(length, count: int, limit: float) -> np.ndarray:
    """For each of ``count`` rows, the s in [0, 1] with length(s) at most ``limit`` and within :data:`TOLERANCE`
    of it, where length(0) < limit < length(1) (``length(s, rows)``: the lengths of those rows' paths at s)."""
    everyone = np.arange(count)
    a, b = np.zeros(count), np.ones(count)
    fa = length(a, everyone) - limit
    fb = length(b, everyone) - limit
    side = np.zeros(count, dtype=int)  # the end the last step replaced: -1 a, +1 b
    active = everyone[~(fa >= -TOLERANCE * limit)]
    for _ in range(ITERATIONS):
        if not active.size:
            break
        c = b[active] - fb[active] * (b[active] - a[active]) / (fb[active] - fa[active])
        c = np.where(np.isfinite(c) & (c > a[active]) & (c < b[active]), c, 0.5 * (a[active] + b[active]))
        fc = length(c, active) - limit
        beyond = ~(fc <= 0.0)  # a NaN length counts as beyond: s stays where the length is known
        on_b, on_a = active[beyond], active[~beyond]
        b[on_b], fb[on_b] = c[beyond], fc[beyond]
        fa[on_b[side[on_b] == 1]] *= 0.5
        a[on_a], fa[on_a] = c[~beyond], fc[~beyond]
        fb[on_a[side[on_a] == -1]] *= 0.5
        side[on_b], side[on_a] = 1, -1
        active = active[~((fa[active] >= -TOLERANCE * limit) | (b[active] - a[active] < 1e-15))]
    return a
