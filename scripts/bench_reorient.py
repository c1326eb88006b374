"""Time the arm-only reorientation (``ffsr reorient``) and how it grows with the turn angle.

    .venv/bin/python scripts/bench_reorient.py [--angles 10 30 60 120] [--samples 801]

For each paper example the target is the plan's recommended start (computed once, not timed). The first rows
time the paper's singular starts (Example 1 from θ0 = 150°, Example 2 from ε0 = [0.2, 0.5, 0.3], n0 = −0.7874);
the others start at the target turned by each angle (planar: about z; spatial: about a fixed oblique axis),
with the arm on the configured branch at the path start. Each row is one manoeuvre planned end to end (search,
accurate polish, the sampled trajectory with RNEA torques, and the follow of the path from its end); the ratio is
against the smallest angle of the same example, measured in this run. The last row is the UR5 spacecraft's 30°
turn about base z inside its antenna's keep-in cone (configs/ur5_spacecraft_pointing.yaml from its configured
start to the identity, default tolerance), with the smallest cone margin along the way.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from ffsr_pin.config import load_config
from ffsr_pin.manoeuvre.reorient import default_tolerance_deg, plan_reorientation, recommended_target
from ffsr_pin.model import attitude as att
from ffsr_pin.planners import plan
from ffsr_pin.problem import Problem

ROOT = Path(__file__).resolve().parents[1]
AXIS = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)


def turned(target: np.ndarray, degrees: float, planar: bool) -> np.ndarray:
    axis = np.array([0.0, 0.0, 1.0]) if planar else AXIS
    half = np.radians(degrees) / 2.0
    turn = np.concatenate([np.sin(half) * axis, [np.cos(half)]])
    R = att.rotation_matrix(target) @ att.rotation_matrix(turn)
    return att.quaternion_from_matrix(R)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--angles", type=float, nargs="+", default=[10.0, 30.0, 60.0, 120.0])
    parser.add_argument("--samples", type=int, default=801)
    args = parser.parse_args()
    print(
        f"{'config':<10}{'start':>22}{'turn [deg]':>12}{'time [s]':>10}{'ratio':>8}{'coeffs':>8}{'evals':>7}"
        f"{'error [deg]':>13}{'then admissible':>17}"
    )
    for name, paper_start in (
        ("example1", att.planar_quaternion(np.radians(150.0))),
        ("example2", att.check_quaternion([0.2, 0.5, 0.3, -0.7874])),
    ):
        problem = Problem.from_config(load_config(ROOT / "configs" / f"{name}.yaml"))
        target, radius = recommended_target(plan(problem).recommended, problem)
        tolerance = default_tolerance_deg(radius)
        planar = problem.robot.planar
        rows = [("paper's singular", paper_start)] + [
            (f"target turned {a:g}°", turned(target, a, planar)) for a in args.angles
        ]
        reference = None
        for label, start in rows:
            begin = time.perf_counter()
            result = plan_reorientation(problem, start, target, tolerance, samples=args.samples)
            elapsed = time.perf_counter() - begin
            if label != "paper's singular" and reference is None:
                reference = elapsed
            ratio = f"{elapsed / reference:>8.2f}" if reference is not None else f"{'':>8}"
            print(row(name, label, result, elapsed, ratio))
    problem = Problem.from_config(load_config(ROOT / "configs" / "ur5_spacecraft_pointing.yaml"))
    begin = time.perf_counter()
    result = plan_reorientation(
        problem,
        problem.attitude(None, None),
        np.array([0.0, 0.0, 0.0, 1.0]),
        default_tolerance_deg(None),
        samples=args.samples,
    )
    elapsed = time.perf_counter() - begin
    margin = min(p.min_margin_deg for p in result.pointing)
    print(row("ur5", "-30° about z, in cone", result, elapsed, f"{'':>8}") + f"   min cone margin {margin:.3f}°")


def row(name: str, label: str, result, elapsed: float, ratio: str) -> str:
    return (
        f"{name:<10}{label:>22}{result.turn_deg:>12.1f}{elapsed:>10.2f}{ratio}{result.coefficients:>8d}"
        f"{result.evaluations:>7d}{result.attitude_error_deg:>13.2e}{str(result.then.admissible):>17}"
    )


if __name__ == "__main__":
    main()
