"""Reproduce the paper's Example 2 (section V) and write its figures into OUTPUT_DIR.

    .venv/bin/python scripts/reproduce_example2.py OUTPUT_DIR [--samples 1024]

- fig8_singular_snapshots.png: from eps0 = [0.2, 0.5, 0.3], n0 = −0.7874 the arm meets S = 0 at C.
- fig9_admissible_snapshots.png: from the initial attitude that the planner finds at (q1, q2) = (0.1, 2.3).
- fig10_motion.png: Fig. 10(a)–(e) of that admissible run, quintic law, t_fin = 200 s.
- recommended_motion.png / recommended_snapshots.png: the most robust start found over SO(3).
- so3_scan.png: the SO(3) scan of initial attitudes coloured by min |S|.
- summary.json: the numbers behind the figures.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from ffsr_pin.analysis.scan import scan_attitudes
from ffsr_pin.config import load_config
from ffsr_pin.model import attitude as att
from ffsr_pin.model.so3 import so3_grid
from ffsr_pin.planners.spatial import plan_spatial
from ffsr_pin.plots.spatial import motion_figure, scan_figure, snapshots_figure
from ffsr_pin.problem import Problem

ROOT = Path(__file__).resolve().parents[1]
RANDOM_ATTITUDE = [0.2, 0.5, 0.3, -0.7874]  # the paper's eps0, n0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("output", type=Path)
    parser.add_argument("--samples", type=int, default=1024, help="SO(3) scan samples")
    args = parser.parse_args()
    out = args.output
    out.mkdir(parents=True, exist_ok=True)
    config = load_config(ROOT / "configs" / "example2.yaml")
    problem = Problem.from_config(config)
    summary: dict = {}

    singular = problem.follow_from_attitude(att.check_quaternion(RANDOM_ATTITUDE))
    summary["singular_run"] = {
        "singular_point": singular.singular_point.tolist(),
        "stop_fraction": singular.stop_fraction,
    }
    snapshots_figure(
        problem,
        singular,
        out / "fig8_singular_snapshots.png",
        "Fig. 8: from eps0 = [0.2, 0.5, 0.3], n0 = −0.7874 the arm meets S = 0 at C",
    )

    started = time.perf_counter()
    plan = plan_spatial(problem)
    summary["plan_seconds"] = time.perf_counter() - started
    summary["plan"] = plan.to_json()
    print(plan.table())
    paper = att.normalised(np.array([0.0697, -0.4808, -0.3066, -0.8186]))
    chosen = min(plan.solutions, key=lambda s: att.same_attitude_distance(s.tangent.quaternion, paper))
    admissible = problem.follower.follow(chosen.initial_q, chosen.initial_quaternion)
    summary["admissible_run"] = {
        "initial_quaternion": chosen.initial_quaternion.tolist(),
        "min_abs_measure": admissible.min_abs_measure,
    }
    snapshots_figure(
        problem,
        admissible,
        out / "fig9_admissible_snapshots.png",
        "Fig. 9: from the planned initial attitude the path A → B is free of DS",
    )
    motion_figure(
        problem, admissible, out / "fig10_motion.png", "Fig. 10(a)–(e): admissible run, quintic law, t_fin = 200 s"
    )

    robust = problem.follow_from_attitude(plan.recommendation.initial_quaternion)
    snapshots_figure(
        problem, robust, out / "recommended_snapshots.png", f"most robust start: min |S| = {robust.min_abs_measure:.1f}"
    )
    motion_figure(
        problem,
        robust,
        out / "recommended_motion.png",
        f"most robust start over SO(3): min |S| = {robust.min_abs_measure:.1f}",
    )

    started = time.perf_counter()
    scan = scan_attitudes(config, so3_grid(args.samples), progress=True)
    summary["scan"] = {
        "samples": args.samples,
        "seconds": time.perf_counter() - started,
        "admissible_fraction": scan.admissible_fraction,
    }
    boundary = [s.initial_quaternion for s in plan.solutions if s.initial_quaternion is not None]
    scan_figure(scan, out / "so3_scan.png", "Example 2", boundary=np.array(boundary) if boundary else None)
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    print(json.dumps({k: v for k, v in summary.items() if k != "plan"}, indent=2))


if __name__ == "__main__":
    main()
