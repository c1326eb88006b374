"""Reproduce Example 1 of the paper (section IV): the plan, the workspace and Figs. 4a, 4b, 5, 6 and 7.

    python scripts/reproduce_example1.py OUTPUT_DIR [--config configs/example1.yaml]

Prints the section IV plan (tangent configurations, band of inadmissible θ0) and the PIW/PDW, and writes
fig4a_workspace.png, fig4b_singularity_curves.png, fig5_snapshots_150.png, fig6_snapshots_10.png and
fig7_time_histories.png into OUTPUT_DIR. The singular run starts at θ0 = 150°, the admissible one at 10°.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("output_dir", type=Path)
    parser.add_argument("--config", default=str(ROOT / "configs" / "example1.yaml"))
    parser.add_argument("--singular-theta0", type=float, default=150.0, help="θ0 [deg] of the singular run (Fig. 5)")
    parser.add_argument("--admissible-theta0", type=float, default=10.0, help="θ0 [deg] of the admissible run (Fig. 6)")
    args = parser.parse_args(argv)

    from ffsr_pin.analysis.workspace import planar_workspace
    from ffsr_pin.config import load_config
    from ffsr_pin.planners.planar import plan_planar, singularity_function
    from ffsr_pin.plots import planar as figs
    from ffsr_pin.plots import save
    from ffsr_pin.problem import Problem

    problem = Problem.from_config(load_config(args.config))
    plan = plan_planar(problem)
    print(plan.table())
    workspace = planar_workspace(problem)
    print()
    print(workspace.table())

    singular = problem.follow_from_attitude(problem.attitude(args.singular_theta0))
    admissible = problem.follow_from_attitude(problem.attitude(args.admissible_theta0))
    print()
    for theta0, run in ((args.singular_theta0, singular), (args.admissible_theta0, admissible)):
        where = "none" if run.singular_point is None else np.round(run.singular_point[:2], 4).tolist()
        print(
            f"theta0 = {theta0:g} deg: reached {run.reached}, admissible {run.admissible}, "
            f"min |S| {run.min_abs_measure:.3f}, DS at {where}"
        )

    out = args.output_dir
    written = [
        save(figs.workspace_figure(problem, workspace), out / "fig4a_workspace.png"),
        save(
            figs.singularity_curves_figure(
                problem,
                singularity_function(problem),
                {
                    f"θ0 = {args.admissible_theta0:g}° (admissible)": admissible,
                    f"θ0 = {args.singular_theta0:g}° (singular)": singular,
                },
            ),
            out / "fig4b_singularity_curves.png",
        ),
        save(
            figs.snapshots_figure(problem, singular, title=f"Fig. 5: θ0 = {args.singular_theta0:g}° at A, DS at C"),
            out / "fig5_snapshots_150.png",
        ),
        save(
            figs.snapshots_figure(problem, admissible, title=f"Fig. 6: θ0 = {args.admissible_theta0:g}° at A"),
            out / "fig6_snapshots_10.png",
        ),
        save(
            figs.time_histories_figure(
                problem,
                admissible,
                title=f"Fig. 7 (a): θ0 = {args.admissible_theta0:g}°, quintic law, t_fin = {problem.path.duration:g} s",
            ),
            out / "fig7_time_histories.png",
        ),
    ]
    print()
    for path in written:
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
