"""Boundary refinement of a scan, and the admissible fraction with its confidence interval.

After the base grid, the extra samples go where neighbouring samples disagree (one admissible, one not): at
the midpoint of each such pair (on SO(3): the normalised sum of the two quaternions, sign-aligned; in θ0:
the mid angle), widest pairs first, round after round until the budget is spent. The boundary of the
admissible set is then located to about the spacing of the last round's pairs.

The admissible fraction of the base grid (near-uniform over the attitudes) comes with a Wilson score
interval at 95 %; with refinement, each refined sample is given to the cell of its nearest base sample and
the fraction is re-estimated as the mean over the equal cells of their mean admissibility (a stratified
estimate: the refined samples resolve the cells that straddle the boundary).
"""

from __future__ import annotations

import numpy as np

NEIGHBOURS = 6
"""Nearest neighbours per sample (spatial) among which disagreeing pairs are looked for."""
Z95 = 1.959963984540054


def wilson_interval(admissible: int, total: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (95 % by default)."""
    if total == 0:
        return 0.0, 1.0
    p = admissible / total
    centre = (p + z * z / (2 * total)) / (1 + z * z / total)
    half = z * np.sqrt(p * (1 - p) / total + z * z / (4 * total * total)) / (1 + z * z / total)
    return float(max(0.0, centre - half)), float(min(1.0, centre + half))


def _angles_deg(samples) -> np.ndarray:
    return np.array([s.theta0_deg for s in samples], dtype=float)


def _disagreeing_pairs(samples, planar: bool) -> tuple[np.ndarray, np.ndarray]:
    """Midpoints (P, 4) of neighbouring samples that disagree, and the pairs' widths [rad], widest first."""
    from . import attitude as att

    ok = np.array([s.admissible for s in samples])
    Q = np.array([s.quaternion for s in samples])
    if planar:
        theta = np.radians(_angles_deg(samples))
        order = np.argsort(theta)
        a, b = order, np.roll(order, -1)
        width = np.mod(theta[b] - theta[a], 2 * np.pi)
        keep = ok[a] != ok[b]
        mids = theta[a][keep] + 0.5 * width[keep]
        points = np.array([att.planar_quaternion(t) for t in mids]).reshape(-1, 4)
        widths = width[keep]
    else:
        k = min(NEIGHBOURS, len(samples) - 1)
        pairs = set()
        for start in range(0, len(samples), 512):
            dots = np.abs(Q[start : start + 512] @ Q.T)
            for i, row in enumerate(dots, start):
                row[i] = -1.0
                for j in np.argpartition(-row, k)[:k]:
                    if ok[i] != ok[j]:
                        pairs.add((min(i, j), int(max(i, j))))
        if not pairs:
            return np.empty((0, 4)), np.empty(0)
        i, j = np.array(sorted(pairs)).T
        sign = np.where(np.einsum("ki,ki->k", Q[i], Q[j]) < 0, -1.0, 1.0)
        points = Q[i] + sign[:, None] * Q[j]
        points /= np.linalg.norm(points, axis=1)[:, None]
        widths = 2.0 * np.arccos(np.clip(np.abs(np.einsum("ki,ki->k", Q[i], Q[j])), -1.0, 1.0))
    order = np.argsort(-widths, kind="stable")
    return points[order], widths[order]


def refine_boundary(classifier, samples: list, budget: int, planar: bool, bar=None) -> list:
    """``budget`` more samples where neighbours disagree; returns them (classified by ``classifier``)."""
    refined: list = []
    while budget > 0:
        points, widths = _disagreeing_pairs(samples + refined, planar)
        keep = widths > 1e-9
        points = points[keep][:budget]
        if not len(points):
            break
        new = classifier(points, bar)
        refined += new
        budget -= len(new)
    return refined


def fraction_estimate(samples: list, refined: list) -> dict:
    """The admissible fraction's Wilson interval and, with refinement, the stratified estimate (module doc)."""
    total = len(samples)
    admissible = sum(bool(s.admissible) for s in samples)
    out = {"admissible_fraction_ci95": list(wilson_interval(admissible, total))}
    if refined and samples:
        planar = samples[0].theta0_deg is not None
        if planar:
            base, extra = np.radians(_angles_deg(samples)), np.radians(_angles_deg(refined))
            gap = np.abs(np.angle(np.exp(1j * (extra[:, None] - base[None, :]))))
            cell = np.argmin(gap, axis=1)
        else:
            base = np.array([s.quaternion for s in samples])
            cell = np.argmax(np.abs(np.array([s.quaternion for s in refined]) @ base.T), axis=1)
        hits = np.array([float(s.admissible) for s in samples])
        counts = np.ones(total)
        np.add.at(hits, cell, [float(s.admissible) for s in refined])
        np.add.at(counts, cell, 1.0)
        out["refined_samples"] = len(refined)
        out["refined_admissible_fraction"] = float(np.mean(hits / counts))
    return out
