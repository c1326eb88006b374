"""Candidate paths per second of ``ffsr search``: the batched engine (each sample on its own path, one batch per
generation) against the per-sample follower (one ``PathFollower`` per candidate), measured in one run.

    python scripts/bench_search.py [--candidates N]

For Examples 1 and 2, from the starts whose line meets a DS (θ0 = 150°; the paper's eps0), N random splines
through two free waypoints around the line (in the reach) are scored the way the search scores them: followed
from the start to B with the scan's tolerances, without stopping at the margin, then judged admissible, no longer
than twice the line, and clear of the body's box. Both sides follow the same
candidates on one core; the ratio is the claim (the machine is shared: no absolute numbers).
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ffsr_pin.config import load_config  # noqa: E402
from ffsr_pin.model import attitude as att  # noqa: E402
from ffsr_pin.paths import Spline  # noqa: E402
from ffsr_pin.paths.batched import BatchedSplines  # noqa: E402
from ffsr_pin.planners.keepout import KeepOut, trajectory_clearance  # noqa: E402
from ffsr_pin.planners.search import CandidateScorer, SearchSettings, decode, make_spec  # noqa: E402
from ffsr_pin.problem import Problem, build_follower  # noqa: E402

CASES = {
    "example1": att.planar_quaternion(np.radians(150.0)),
    "example2": np.array([0.2, 0.5, 0.3, -0.7874]) / np.linalg.norm([0.2, 0.5, 0.3, -0.7874]),
}


def candidates(spec, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` decision vectors around the line (two waypoints), each curve inside the reach."""
    K, d = spec.settings.waypoints, spec.start.size
    x0 = (spec.start + np.outer(np.arange(1, K + 1) / (K + 1), spec.end - spec.start)).ravel()
    kept = []
    while sum(len(k) for k in kept) < count:
        X = x0 + rng.normal(scale=0.3 * spec.line_length, size=(4 * count, K * d))
        points, _ = decode(spec, X)
        radii = np.linalg.norm(BatchedSplines(points, 1.0).samples(64), axis=2)
        kept.append(X[np.all((radii > spec.reach.inner + 1e-2) & (radii < spec.reach.outer - 1e-2), axis=1)])
    return np.concatenate(kept)[:count]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--candidates", type=int, default=96)
    args = parser.parse_args()
    warnings.simplefilter("ignore", UserWarning)
    rng = np.random.default_rng(3)
    for name, quaternion in CASES.items():
        problem = Problem.from_config(load_config(ROOT / "configs" / f"{name}.yaml"))
        spec = make_spec(problem, SearchSettings(), quaternion)
        scorer = CandidateScorer(spec)
        X = candidates(spec, args.candidates, rng)
        scorer(X[:4])  # warm up
        started = time.perf_counter()
        batched = scorer(X)
        t_batched = time.perf_counter() - started
        follower = scorer.problem.follower
        options = dict(substeps=follower.substeps, diagnostics=False)
        tolerances = dict(scorer.problem.spec.tolerances)
        points, _ = decode(spec, X)
        keep_out = KeepOut(problem.robot, spec.box, spec.settings.clearance)
        started = time.perf_counter()
        per_sample = []
        for p in points:  # as the search judges a candidate: admissible, short enough, clear of the body
            path = Spline(p, spec.config.path.duration)
            single = build_follower(problem.config, problem.robot, path, tolerances, options)
            result = single.follow(spec.joint_angles, quaternion)
            per_sample.append(
                result.admissible
                and path.length <= spec.settings.max_length_ratio * spec.line_length
                and trajectory_clearance(keep_out, result.joint_angles) >= spec.settings.clearance
            )
        t_single = time.perf_counter() - started
        agree = np.mean(np.array(per_sample) == batched.admissible)
        print(
            f"{name}: {len(X)} candidate paths, {int(batched.admissible.sum())} admissible; "
            f"batched {len(X) / t_batched:.1f} paths/s, per-sample {len(X) / t_single:.1f} paths/s: "
            f"{t_single / t_batched:.1f}x (classifications agree on {100 * agree:.1f} %)"
        )


if __name__ == "__main__":
    main()
