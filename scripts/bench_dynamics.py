"""Time the torque pipeline (eq 3 + replay) and show how its checks converge with the number of samples.

    .venv/bin/python scripts/bench_dynamics.py [--samples 201 401 801 1601]

For each paper example (Example 1 from θ0 = 10°, t_fin = 10 s; Example 2 from the paper's attitude,
t_fin = 200 s) it prints the wall time, max |τ|, the base wrench, and the replay's path error and momentum drift.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from ffsr_pin.config import load_config
from ffsr_pin.dynamics import joint_torques
from ffsr_pin.problem import Problem

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, nargs="+", default=[201, 401, 801, 1601])
    args = parser.parse_args()
    print(
        f"{'config':<14}{'samples':>8}{'time [s]':>10}{'max |tau| [N m]':>18}{'base wrench':>13}"
        f"{'replay err [m]':>16}{'dp/scale':>10}{'dh/scale':>10}"
    )
    for name in ("example1", "example2"):
        problem = Problem.from_config(load_config(ROOT / "configs" / f"{name}.yaml"))
        quaternion = problem.attitude()
        joint_angles = problem.start_joint_angles(quaternion)
        for samples in args.samples:
            start = time.perf_counter()
            result = joint_torques(problem.follower, joint_angles, quaternion, samples=samples)
            elapsed = time.perf_counter() - start
            replay = result.replay
            print(
                f"{name:<14}{samples:>8}{elapsed:>10.2f}{np.max(result.max_abs_torque):>18.5g}{result.base_wrench_max:>13.1e}"
                f"{replay.max_path_error:>16.2e}{replay.linear_momentum_drift / result.linear_momentum_scale:>10.1e}"
                f"{replay.angular_momentum_drift / result.angular_momentum_scale:>10.1e}"
            )


if __name__ == "__main__":
    main()
