"""``ffsr workspace``: the PIW and PDW of a planar 2-dof robot (paper Fig. 4a) as intervals of radius."""

from __future__ import annotations

import argparse
import sys

from . import add_json_flag, emit, load_problem


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("workspace", help="PIW / PDW: end-effector radii where a DS can or cannot occur")
    parser.add_argument("config", metavar="CONFIG")
    parser.add_argument("--plot", metavar="FILE.png", help="draw the annuli and the path into this PNG")
    add_json_flag(parser)
    parser.set_defaults(func=run_workspace)


def run_workspace(args: argparse.Namespace) -> int:
    from ..workspace import planar_workspace

    problem = load_problem(args)
    workspace = planar_workspace(problem)
    payload = {**workspace.to_json(), "path": problem.path.to_json()}
    if args.plot:
        from ..plots import save
        from ..plots.planar import workspace_figure

        payload["plot"] = str(save(workspace_figure(problem, workspace), args.plot))
        print(f"wrote {payload['plot']}", file=sys.stderr)
    return emit(args, payload, lambda _payload: workspace.table())
