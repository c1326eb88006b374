"""``ffsr scan``: classify every initial attitude on a grid (θ0 for planar systems, SO(3) for spatial ones)."""

from __future__ import annotations

import argparse

import numpy as np
from pathlib import Path

from . import add_json_flag, emit
from ..config import load_config


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("scan", help="every initial attitude on a grid: admissible or not")
    parser.add_argument("config", metavar="CONFIG")
    parser.add_argument("--samples", type=int, help="number of attitudes (default: scan.samples of the configuration)")
    parser.add_argument("--workers", type=int, help="processes (default: every core)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    parser.add_argument("--plot", type=Path, metavar="FILE.png", help="min |measure| against θ0 (planar) or the SO(3) samples as rotation vectors (spatial)")
    parser.add_argument("--force", action="store_true", help="overwrite an existing --plot file")
    add_json_flag(parser)
    parser.set_defaults(func=run_scan)


def _intervals_table(payload: dict) -> str:
    lines = [
        f"samples {payload['samples']}, admissible fraction {payload['admissible_fraction']:.3f} "
        f"(measure {payload['measure']}, margin {payload['margin']:g})"
    ]
    results = payload["results"]
    if results and "theta0_deg" in results[0]:
        lines.append(f"{'theta0 [deg]':>12}  {'admissible':>10}  {'min |measure|':>13}  {'stop at':>7}  reason")
        step = max(1, len(results) // 36)
        for r in results[::step]:
            lines.append(
                f"{r['theta0_deg']:>12.2f}  {str(r['admissible']):>10}  {r['min_abs_measure']:>13.4f}  {r['stop_fraction']:>7.3f}  {r['stop_reason']}"
            )
        lines.append("(min |measure| is |S0| where a run was stopped as soon as it reached the margin)")
    else:
        best = sorted(results, key=lambda r: -r["min_abs_measure"] if r["min_abs_measure"] == r["min_abs_measure"] else np.inf)[:10]
        lines.append("the 10 most robust initial attitudes:")
        for r in best:
            lines.append(f"  {[round(x, 4) for x in r['quaternion']]}  min |measure| {r['min_abs_measure']:.4f}  admissible {r['admissible']}")
    return "\n".join(lines)


def run_scan(args: argparse.Namespace) -> int:
    from ..errors import InputValueError
    from ..problem import Problem
    from ..scan import scan_attitudes, scan_theta0

    config = load_config(args.config)
    samples = args.samples if args.samples is not None else config.scan.samples
    if samples < 1:
        raise InputValueError(f"--samples must be a positive integer, got {samples}")
    if args.plot is not None and args.plot.exists() and not args.force:
        raise InputValueError(f"{args.plot} exists; choose another file or add --force to overwrite it")
    workers = args.workers if args.workers is not None else config.scan.workers
    problem = Problem.from_config(config)
    if problem.robot.planar:
        result = scan_theta0(config, samples, workers, progress=not args.no_progress)
    else:
        from ..so3 import so3_grid  # spatial grid (issue 4)

        result = scan_attitudes(config, so3_grid(samples), workers, progress=not args.no_progress)
    if args.plot is not None:
        from ..plots import save

        if problem.robot.planar:
            from ..plots.planar import scan_figure

            save(scan_figure(result), args.plot)
        else:
            from ..plots.spatial import scan_figure

            scan_figure(result, args.plot)
    return emit(args, {**result.to_json(), "path": problem.path.to_json()}, _intervals_table)
