"""``ffsr search``: a path from A to B admissible from a given start (or from a searched one), by CMA-ES over
the free waypoints of a spline or polyline (see :mod:`ffsr_pin.planners.search`)."""

from __future__ import annotations

import argparse
import copy
import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin import bounds
from ffsr_pin.cli import (
    ANGLE_DEG,
    EULER_PARAMETER,
    add_json_flag,
    add_output_flags,
    bounded,
    emit,
    load_problem,
    refuse_unused,
    workers_type,
)
from ffsr_pin.cli.output import FIGURE_SUFFIXES, destination, write_figure, write_text
from ffsr_pin.planners.search import (
    DEFAULT_CLEARANCE,
    DEFAULT_EVALUATIONS,
    DEFAULT_LENGTH_RATIO,
    DEFAULT_POPULATION,
    DEFAULT_WAYPOINTS,
)
from ffsr_pin.quoting import printable

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem

YAML_SUFFIXES = (".yaml", ".yml")


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("search")
    parser.add_argument("config", metavar="CONFIG")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--theta0", type=ANGLE_DEG, metavar="DEG", help="start base angle θ0 [deg] (planar systems)")
    group.add_argument(
        "--quat",
        type=EULER_PARAMETER,
        nargs=4,
        metavar=("E1", "E2", "E3", "N"),
        help="start attitude, Euler parameters, scalar last",
    )
    group.add_argument(
        "--any-attitude", action="store_true", help="search the start attitude too (and report its robustness radius)"
    )
    parser.add_argument(
        "--type", choices=("spline", "polyline"), default="spline", help="the candidate paths (default: spline)"
    )
    parser.add_argument(
        "--waypoints",
        type=bounded(bounds.SEARCH_WAYPOINTS),
        default=DEFAULT_WAYPOINTS,
        metavar="K",
        help=f"free interior waypoints between A and B (default {DEFAULT_WAYPOINTS})",
    )
    parser.add_argument(
        "--evaluations",
        type=bounded(bounds.SEARCH_EVALUATIONS),
        default=DEFAULT_EVALUATIONS,
        metavar="N",
        help=f"candidate paths to follow at most (default {DEFAULT_EVALUATIONS})",
    )
    parser.add_argument(
        "--population",
        type=bounded(bounds.SEARCH_POPULATION),
        default=DEFAULT_POPULATION,
        metavar="P",
        help=f"CMA-ES candidates per generation (default {DEFAULT_POPULATION})",
    )
    parser.add_argument(
        "--max-length-ratio",
        type=bounded(bounds.SEARCH_LENGTH_RATIO),
        default=DEFAULT_LENGTH_RATIO,
        metavar="R",
        help=f"longest path, in lengths of the line AB (default {DEFAULT_LENGTH_RATIO:g})",
    )
    parser.add_argument(
        "--clearance",
        type=bounded(bounds.SEARCH_CLEARANCE),
        default=DEFAULT_CLEARANCE,
        metavar="M",
        help=f"distance [m] to keep between the end-effector and the body's box (default {DEFAULT_CLEARANCE:g})",
    )
    parser.add_argument("--seed", type=bounded(bounds.SEED), default=1, help="CMA-ES's seed (a run repeats)")
    parser.add_argument(
        "--workers",
        type=workers_type,
        help="processes that follow each generation (default: scan.workers of the configuration, 0: every core)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    add_output_flags(
        parser,
        yaml="write the configuration with the found path (and start) here",
        plot="draw the line, the found path and the DS locus",
    )
    add_json_flag(parser)
    parser.set_defaults(func=run_search)


REJECTED = {
    "too_long": "longer than --max-length-ratio allows",
    "keep_out": "closer to the body than --clearance",
    "inside_margin": "reached B inside the margin",
    "singularity": "meets a DS",
}
"""How the table words why the answer is not admissible."""


def _number(value, spec: str = ".4g") -> str:
    """A number of the table; JSON's null (nothing followed: None, or NaN before the JSON) as "none"."""
    return "none" if value is None or not np.isfinite(value) else format(value, spec)


def _table(payload: dict) -> str:
    path, base, start = payload["path"], payload["baseline"], payload["start"]
    where = (
        f"θ0 = {start['theta0_deg']:.2f}°"
        if "theta0_deg" in start
        else f"quaternion {np.round(start['quaternion'], 4).tolist()}"
    )
    verdict = (
        "admissible"
        if payload["admissible"]
        else f"not admissible ({REJECTED.get(payload['rejected'], payload['rejected'])})"
    )
    lines = [
        f"start {where}, q = {np.round(np.array(start['q'], dtype=float), 4).tolist()}",
        f"the configured {base['type']} from it: {'admissible' if base['admissible'] else 'not admissible'} ({base['stop_reason']}), "
        f"min |{payload['measure']}| {_number(base['min_abs_measure'])}",
        f"found {path['type']}: {verdict}, min |{payload['measure']}| {_number(payload['min_abs_measure'])}, "
        f"margin {_number(payload['margin'], '+.4g')} (over |S0| = {abs(payload['measure_margin']):g})",
        f"  length {path['length']:.4g} m = {payload['length_ratio']:.3f} × |AB| = {payload['line_length']:.4g} m",
        "  points " + ", ".join(str(np.round(p, 4).tolist()) for p in path["points"]),
    ]
    if payload.get("clearance_m") is not None:
        lines.append(
            f"  closest to the body's box: {payload['clearance_m']:.4g} m (clearance asked {payload['settings']['clearance']:g} m)"
        )
    if "pointing_margin_deg" in payload:
        lines.append(f"  smallest pointing margin {payload['pointing_margin_deg']:.3g}°")
    if "robustness_deg" in payload:
        lines.append(f"  robustness radius of the start on this path: {payload['robustness_deg']:.2f}°")
    generations = payload["generations"]
    lines.append(
        f"{payload['evaluations']} candidate paths in {generations} generation{'' if generations == 1 else 's'} "
        f"({payload['stopped']}), {payload['seconds']:.1f} s"
    )
    return "\n".join(lines)


def searched_config(config, result, folder: Path) -> dict:
    """The configuration with the found path (``path:``) and start (``initial:``), as a mapping to write into
    ``folder``: every other key as the user wrote it, file names rebased onto that folder."""
    raw = copy.deepcopy(config.raw)
    for section in ("robot", "arm"):
        entry = raw.get(section)
        urdf = entry.get("urdf") if isinstance(entry, dict) else None
        if isinstance(urdf, str) and not urdf.startswith("example-robot-data:") and not os.path.isabs(urdf):
            entry["urdf"] = os.path.relpath((config.folder / urdf).resolve(), folder.resolve())
    path = result.path
    raw["path"] = {
        "type": path.kind,
        "points": [[float(v) for v in p] for p in path.describe()["points"]],
        "duration": float(path.duration),
    }
    initial = {k: v for k, v in (raw.get("initial") or {}).items() if k not in ("theta0_deg", "quaternion")}
    start = result.start_json()
    if "theta0_deg" in start:
        initial = {"theta0_deg": round(start["theta0_deg"], 10), **initial}
    else:
        initial = {"quaternion": [float(v) for v in start["quaternion"]], **initial}
    raw["initial"] = initial
    return raw


def run_search(args: argparse.Namespace) -> int:
    import yaml

    from ffsr_pin.planners.search import SearchSettings, search_path

    refuse_unused(args, {"--force": args.force and args.yaml is None and args.plot is None}, "without --yaml or --plot")
    yaml_file = destination(args.yaml, YAML_SUFFIXES, "--yaml", args.force)
    plot = destination(args.plot, FIGURE_SUFFIXES, "--plot", args.force)
    problem = load_problem(args)
    workers = args.workers if args.workers is not None else problem.config.scan.workers
    settings = SearchSettings(
        kind=args.type,
        waypoints=args.waypoints,
        evaluations=args.evaluations,
        max_length_ratio=args.max_length_ratio,
        clearance=args.clearance,
        population=args.population,
        seed=args.seed,
        workers=workers,
        any_attitude=args.any_attitude,
    )
    quaternion = problem.attitude(args.theta0, args.quat)
    result = search_path(problem, quaternion, settings, progress=not args.no_progress)
    payload = result.to_json()
    if yaml_file is not None:
        text = yaml.safe_dump(
            searched_config(problem.config, result, yaml_file.parent),
            sort_keys=False,
            allow_unicode=True,
            default_flow_style=None,
        )
        header = f"# {printable(Path(problem.config.source).name)} with the path found by `ffsr search` (admissible: {str(result.admissible).lower()})\n"
        write_text(yaml_file, lambda stream: stream.write(header + text), args.force, "--yaml")
        payload["yaml"] = str(yaml_file)
    if plot is not None:
        payload["plot"] = str(write_figure(plot, _figure(problem, result), args.force))
    return emit(args, payload, _table)


def _figure(problem: Problem, result):
    """The search's figure over the robot's workspace (and, planar, the base's box)."""
    from ffsr_pin.plots.search import search_figure

    if not problem.robot.planar:
        from ffsr_pin.analysis.workspace_spatial import spatial_workspace

        return search_figure(problem, result, spatial_workspace(problem))
    from ffsr_pin.analysis.workspace import planar_workspace
    from ffsr_pin.planners.keepout import body_box
    from ffsr_pin.problem import robot_urdf_text

    box = body_box(problem.config, problem.robot, robot_urdf_text(problem.config))
    return search_figure(problem, result, planar_workspace(problem), box)
