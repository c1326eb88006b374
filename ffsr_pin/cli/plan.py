"""``ffsr plan``: the paper's method; section IV for planar systems, section V for spatial ones."""

from __future__ import annotations

import argparse

from . import add_json_flag, emit, load_problem


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("plan", help="the paper's method: tangencies and admissible initial attitudes")
    parser.add_argument("config", metavar="CONFIG")
    add_json_flag(parser)
    parser.set_defaults(func=run_plan)


def run_plan(args: argparse.Namespace) -> int:
    problem = load_problem(args)
    if problem.robot.planar:
        from ..planar import plan_planar

        result = plan_planar(problem)
    else:
        from ..spatial import plan_spatial

        result = plan_spatial(problem)
    return emit(args, result.to_json(), lambda _payload: result.table())
