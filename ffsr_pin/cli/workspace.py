"""``ffsr workspace``: the PIW and PDW (paper Fig. 4a) as intervals of radius: annuli of a planar 2-dof robot,
shells about the CM of a spatial one."""

from __future__ import annotations

import argparse

from ffsr_pin.cli import add_json_flag, emit, load_problem, output_file, refuse_unused
from ffsr_pin.cli.output import FIGURE_SUFFIXES, destination, write_figure


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("workspace")
    parser.add_argument("config", metavar="CONFIG")
    parser.add_argument(
        "--plot",
        type=output_file,
        metavar="FILE.png",
        help="draw the annuli (planar) or the radial profile of the shells (spatial) and the path into this PNG",
    )
    parser.add_argument("--force", action="store_true", help="overwrite an existing --plot file")
    add_json_flag(parser)
    parser.set_defaults(func=run_workspace)


def run_workspace(args: argparse.Namespace) -> int:
    refuse_unused(args, {"--force": args.force and args.plot is None}, "without --plot")
    plot = destination(args.plot, FIGURE_SUFFIXES, "--plot", args.force)
    problem = load_problem(args)
    if problem.robot.planar:
        from ffsr_pin.analysis.workspace import planar_workspace as compute
        from ffsr_pin.plots.planar import workspace_figure
    else:
        from ffsr_pin.analysis.workspace_spatial import spatial_workspace as compute
        from ffsr_pin.plots.spatial import workspace_figure
    workspace = compute(problem)
    payload = {**workspace.to_json(), "path": problem.path.to_json()}
    if plot is not None:
        payload["plot"] = str(write_figure(plot, workspace_figure(problem, workspace), args.force))
    return emit(args, payload, lambda _payload: workspace.table())
