"""``ffsr plan``: the paper's method; section IV for planar systems, section V for spatial ones."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.cli import add_json_flag, emit, load_problem, output_file, refuse_unused
from ffsr_pin.cli.output import FIGURE_SUFFIXES, destination, write_figure
from ffsr_pin.errors import InputValueError
from ffsr_pin.quoting import printable

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("plan")
    parser.add_argument("config", metavar="CONFIG")
    parser.add_argument(
        "--plot",
        type=output_file,
        metavar="FILE.png",
        help="planar systems: Fig. 4b, the S = 0 and S = ±S0 curves with the configuration curves of the band's edges",
    )
    parser.add_argument("--force", action="store_true", help="overwrite an existing --plot file")
    parser.add_argument("--yes", action="store_true", help="run a plan estimated to take longer than ten minutes")
    add_json_flag(parser)
    parser.set_defaults(func=run_plan)


def _refuse_long_plan(problem: Problem) -> None:
    """Refuse a plan estimated (:func:`ffsr_pin.config.settings.plan_follows` follows, one or a few of them timed now)
    to take longer than ten minutes, unless --yes (as ``ffsr scan``): for every plan, since what one follow costs
    has no bound known in advance (pointing cones, path spans). A spatial plan's follows (the SO(3) scan, the
    pattern search, section V's integrations) are the batched engine's, so its chunks are timed, which needs no
    scipy (the plan's process then imports none: :mod:`ffsr_pin.planners.beside`).

    The plan calls it (:func:`ffsr_pin.planners.plan`'s ``first``) once its other processes have started, before its
    own work: they go on meanwhile (the probe ran alone before, one core left idle), and a refusal stops them. The probe is timed in CPU seconds of its own thread, which the processes beside it do not
    lengthen."""
    import time

    from ffsr_pin.cli.scan import LONG_SCAN_S, refuse_long_run, seconds_per_sample
    from ffsr_pin.config.settings import plan_follows
    from ffsr_pin.processes import pool_size

    config = problem.config
    planar = problem.robot.planar
    if planar:  # the spatial planner's module (and what it imports) only for a spatial plan
        grid_points = 0
    else:
        from ffsr_pin.planners.spatial import plan_grid

        grid_points = len(plan_grid(problem))
    parallel, serial = plan_follows(config.plan, planar, grid_points)
    follows = max(1.0, parallel / pool_size(config.scan.workers) + serial)
    per_sample = seconds_per_sample(  # a spatial plan's follows are the batched engine's (section V's too)
        problem,
        config.plan.edge_samples,
        enough=LONG_SCAN_S / 10.0 / follows,
        clock=time.thread_time,
        engine=not planar,
    )
    keys = (
        "plan.edge_samples" if planar else "plan.samples, plan.starts × plan.evaluations or the plan.q1 × plan.q2 grid"
    )
    refuse_long_run(
        per_sample * follows,
        per_sample,
        config.scan.workers,
        f"{config.source}: this plan ({parallel + serial} follows)",
        f"lower {keys}",
    )


def run_plan(args: argparse.Namespace) -> int:
    refuse_unused(args, {"--force": args.force and args.plot is None}, "without --plot")
    plot = destination(args.plot, FIGURE_SUFFIXES, "--plot", args.force)
    problem = load_problem(args)
    from ffsr_pin.planners import plan

    if plot is not None and not problem.robot.planar:
        raise InputValueError(
            "--plot draws Fig. 4b of a planar system; for a spatial one use scripts/reproduce_example2.py"
        )
    result = plan(problem, first=None if args.yes else lambda: _refuse_long_plan(problem))
    if plot is not None:
        write_figure(plot, _planar_figure(problem, result), args.force)
    payload = {**result.to_json(), "path": problem.path.to_json()}
    # the plan writes its own table: a cone's name in it gets its control and bidi characters escaped, line by line
    return emit(args, payload, lambda _payload: "\n".join(printable(line) for line in result.table().split("\n")))


def _planar_figure(problem: Problem, plan):
    """Fig. 4b with one run just outside each edge of the band and one inside it."""
    from ffsr_pin.planners.planar import singularity_function
    from ffsr_pin.plots.planar import singularity_curves_figure

    runs = {}
    for lo, hi in plan.inadmissible_deg[:1]:
        width = (hi - lo) % 360.0
        for label, theta0 in (
            ("admissible, below the band", lo - 5.0),
            ("inside the band", lo + width / 2),
            ("admissible, above the band", hi + 5.0),
        ):
            theta0 = float(np.mod(theta0, 360.0))
            runs[f"θ0 = {theta0:.1f}° ({label})"] = problem.follow_from_attitude(problem.attitude(theta0))
    return singularity_curves_figure(problem, singularity_function(problem), runs)
