"""Boundary refinement of a scan, and the admissible fraction with its confidence interval.

After the base grid, the extra samples go where neighbouring samples disagree (one admissible, one not): at
the midpoint of each such pair (on SO(3): the normalised sum of the two quaternions, sign-aligned; in θ0:
the mid angle), widest pairs first, round after round until the budget is spent. The boundary of the
admissible set is then located to about the spacing of the last round's pairs.

The admissible fraction of the base grid (near-uniform over the attitudes) comes with a Wilson score
interval at 95 %. With refinement, every sample (base and refined) stands for the attitudes nearer to it than
to any other (its Voronoi cell), and the fraction is re-estimated as the measure of the admissible samples'
cells: exactly on the circle of θ0 (half the gaps to the two neighbours), by ``VORONOI_POINTS`` seeded
uniform attitudes on SO(3) (each counted for its nearest sample; Monte Carlo error about 0.2 %). The refined
samples crowd the boundary from both sides, so a plain mean over them, or over the base cells they fall in,
leans towards one half there.
"""

from __future__ import annotations

import numpy as np

VORONOI_POINTS = 65536
"""Uniform attitudes that measure the samples' Voronoi cells on SO(3) (fixed seed: the same estimate each run)."""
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
    from ffsr_pin.model import attitude as att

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
    """The admissible fraction's Wilson interval and, with refinement, the Voronoi-weighted estimate (module doc)."""
    total = len(samples)
    admissible = sum(bool(s.admissible) for s in samples)
    out = {"admissible_fraction_ci95": list(wilson_interval(admissible, total))}
    if refined and samples:
        every = samples + refined
        ok = np.array([bool(s.admissible) for s in every])
        if samples[0].theta0_deg is not None:
            theta = np.mod(np.radians(_angles_deg(every)), 2 * np.pi)
            order = np.argsort(theta)
            gaps = np.diff(np.r_[theta[order], theta[order[0]] + 2 * np.pi])  # gap to the next angle
            cells = 0.5 * (gaps + np.roll(gaps, 1))
            fraction = float(cells @ ok[order]) / (2 * np.pi)
        else:
            fraction = _voronoi_fraction(np.array([s.quaternion for s in every]), ok)
        out["refined_samples"] = len(refined)
        out["refined_admissible_fraction"] = fraction
    return out


def _voronoi_fraction(quaternions: np.ndarray, admissible: np.ndarray, chunk: int = 2048) -> float:
    """The share of ``VORONOI_POINTS`` uniform attitudes whose nearest sample (largest |q·p|) is admissible."""
    points = np.random.default_rng(0).normal(size=(VORONOI_POINTS, 4))
    points /= np.linalg.norm(points, axis=1)[:, None]
    hits = 0
    for start in range(0, VORONOI_POINTS, chunk):
        nearest = np.argmax(np.abs(points[start : start + chunk] @ quaternions.T), axis=1)
        hits += int(np.count_nonzero(admissible[nearest]))
    return hits / VORONOI_POINTS
