"""Benchmarks, printed as ratios measured in one run (machines are shared and noisy: no absolute claims).

    python scripts/bench.py [--quick]

Core: µs per singularity-measure evaluation and per rate evaluation (eq 8) for both paper robots, each as a
ratio to one bare ``pin.computeCentroidalMap`` call timed in the same run. The planner benchmarks
(scripts/bench_planar.py, scripts/bench_spatial.py, scripts/bench_dynamics.py) run after it when present.
"""

from __future__ import annotations

import runpy
import sys
import timeit
from pathlib import Path

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ffsr_pin.config import load_config  # noqa: E402
from ffsr_pin.problem import Problem  # noqa: E402


def best_of(fn, number: int, repeat: int = 5) -> float:
    """Best per-call time [µs] over ``repeat`` rounds of ``number`` calls."""
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number * 1e6


def core_ratios(config_name: str, measure_names: list[str]) -> None:
    problem = Problem.from_config(load_config(ROOT / "configs" / config_name))
    robot, follower = problem.robot, problem.follower
    rng = np.random.default_rng(0)
    q_arm = rng.uniform(-np.pi, np.pi, robot.dof)
    quat = problem.attitude()
    q = robot.pinocchio_configuration(q_arm, quat)
    data = robot.model.createData()
    bare = best_of(lambda: pin.computeCentroidalMap(robot.model, data, q), 20000)
    print(f"\n{config_name} ({robot.dof} joints, {'planar' if robot.planar else 'spatial'})")
    print(f"  pin.computeCentroidalMap            {bare:8.2f} µs   (ratio 1)")
    terms = best_of(lambda: follower.mm.terms(q_arm), 5000)
    print(f"  momentum terms D, Dq, J11, J12      {terms:8.2f} µs   ratio {terms / bare:6.1f}")
    for name in measure_names:
        t = best_of(lambda: follower.mm.measure(name, q_arm), 3000)
        print(f"  measure {name:<27} {t:8.2f} µs   ratio {t / bare:6.1f}")
    def rates_uncached():
        follower._cache_key = None  # the follower caches the terms of the last configuration
        return follower.rates(0.0, q_arm, quat)

    t = best_of(rates_uncached, 3000)
    print(f"  rates of eq (8)                     {t:8.2f} µs   ratio {t / bare:6.1f}")


def main() -> int:
    print("ffsr_pin benchmarks (ratios are to one bare computeCentroidalMap call in the same run)")
    core_ratios("example1.yaml", ["augmented", "generalized_jacobian"])
    core_ratios("example2.yaml", ["augmented", "generalized_jacobian", "in_plane"])
    if "--quick" in sys.argv:
        return 0
    for script in ("bench_planar.py", "bench_spatial.py", "bench_dynamics.py"):
        path = ROOT / "scripts" / script
        if path.exists():
            print(f"\n== {script}")
            sys.stdout.flush()
            runpy.run_path(str(path), run_name="__main__")
    return 0


if __name__ == "__main__":
    sys.exit(main())
