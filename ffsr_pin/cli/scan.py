"""``ffsr scan``: classify every initial attitude on a grid (θ0 for planar systems, SO(3) for spatial ones)."""

from __future__ import annotations

import argparse
from collections import Counter

import numpy as np

from ffsr_pin.bounds import SCAN_BYTES_PER_SAMPLE, SCAN_SAMPLES
from ffsr_pin.cli import (
    add_json_flag,
    bounded,
    check_sample_memory,
    emit,
    integer_in,
    output_file,
    refuse_unused,
    workers_type,
)
from ffsr_pin.cli.output import FIGURE_SUFFIXES, destination, write_figure


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("scan")
    parser.add_argument("config", metavar="CONFIG")
    parser.add_argument(
        "--samples", type=bounded(SCAN_SAMPLES), help="number of attitudes (default: scan.samples of the configuration)"
    )
    parser.add_argument(
        "--workers", type=workers_type, help="processes, at most the number of cores (default: every core)"
    )
    parser.add_argument("--yes", action="store_true", help="run a scan estimated to take longer than ten minutes")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    parser.add_argument(
        "--refine",
        type=integer_in(0, None, "a number of samples"),
        default=0,
        metavar="N",
        help="N more samples where neighbouring samples disagree (the boundary)",
    )
    parser.add_argument("--no-robustness", action="store_true", help="skip the robustness radius of the best sample")
    parser.add_argument(
        "--per-sample", action="store_true", help="classify with the per-sample follower instead of the batched engine"
    )
    parser.add_argument(
        "--plot",
        type=output_file,
        metavar="FILE.png",
        help="min |measure| against θ0 (planar) or the SO(3) samples as rotation vectors (spatial)",
    )
    parser.add_argument("--force", action="store_true", help="overwrite an existing --plot file")
    add_json_flag(parser)
    parser.set_defaults(func=run_scan)


def _intervals_table(payload: dict) -> str:
    lines = [
        f"samples {payload['samples']}, admissible fraction {payload['admissible_fraction']:.3f} "
        f"(measure {payload['measure']}, margin {payload['margin']:g})"
    ]
    lo, hi = payload["admissible_fraction_ci95"]
    lines.append(f"95 % interval of the admissible fraction: [{lo:.3f}, {hi:.3f}]")
    if "refined_samples" in payload:
        lines.append(
            f"{payload['refined_samples']} boundary samples: refined admissible fraction {payload['refined_admissible_fraction']:.3f}"
        )
    if "robustness_deg" in payload:
        centre = payload["robustness_centre"]
        where = (
            f"theta0 {centre['theta0_deg']:.2f} deg"
            if "theta0_deg" in centre
            else f"quaternion {[round(x, 4) for x in centre['quaternion']]}"
        )
        lines.append(
            f"robustness radius of the best sample ({where}): {payload['robustness_deg']:.2f} deg "
            f"(sampled, not certified: {payload['robustness_directions']} directions per shell, {payload['robustness_shells']} shells)"
        )
    results = payload["results"]
    reasons = Counter(r["stop_reason"] for r in results if not r["admissible"])
    if reasons:
        lines.append(
            "why the others are not: " + ", ".join(f"{REASON_WORDS.get(k, k)} {n}" for k, n in reasons.most_common())
        )
    if results and "theta0_deg" in results[0]:
        lines.append(f"{'theta0 [deg]':>12}  {'admissible':>10}  {'min |measure|':>13}  {'stop at':>7}  reason")
        step = max(1, len(results) // 36)
        for r in results[::step]:
            lines.append(
                f"{r['theta0_deg']:>12.2f}  {str(r['admissible']):>10}  {r['min_abs_measure']:>13.4f}  {r['stop_fraction']:>7.3f}  {r['stop_reason']}"
            )
        if step > 1:
            lines.append(f"(one in {step} of the {len(results)} samples; --json lists them all)")
        lines.append("(min |measure| is |S0| where a run was stopped as soon as it reached the margin)")
    else:
        best = sorted((r for r in results if r["admissible"]), key=lambda r: -r["min_abs_measure"])[:10]
        lines.append(
            f"the {len(best)} admissible initial attitudes of largest min |measure|:"
            if best
            else "no sampled attitude is admissible"
        )
        for r in best:
            lines.append(f"  {[round(x, 4) for x in r['quaternion']]}  min |measure| {r['min_abs_measure']:.4f}")
    return "\n".join(lines)


REASON_WORDS = {
    "margin": "met the margin",
    "singularity": "met a DS",
    "joint_limit": "left the joint limits",
    "out_of_reach": "path start out of reach",
    "no_branch": "no start on the branch",
    "ambiguous_branch": "several starts on the branch",
    "reached": "reached B but not admissible",
    "stalled": "integration stalled",
    "singular_start": "singular at the start",
    "pointing": "left a pointing cone",
    "budget": "out of integration steps (too many path spans?)",
}
"""How the scan's table words each stop reason of an inadmissible sample."""


LONG_SCAN_S = 600.0
"""A scan estimated to last longer than this [s] runs only with --yes."""
PROBES = 4
"""Attitudes timed for the estimate, at most: one when it already shows the run to be far shorter than LONG_SCAN_S."""
ENGINE_PROBES = (16, 64)
"""The chunks of attitudes timed for the estimate of a scan by the batched engine (the second only when the first
does not already show the run far shorter than LONG_SCAN_S)."""


def refuse_long_scan(source, samples: int, workers: int, flag: str, engine: bool = True) -> None:
    """Time a sample or a few here and refuse the scan when it would take longer than LONG_SCAN_S.

    Done for every scan, whatever its size: what one attitude costs has no bound known in advance (2,000 pointing
    cones made 20,001 samples a 4.55 h scan), and one probe costs one sample of the scan. ``source``: the
    configuration, or its problem already built (then the robot is not loaded again)."""
    from ffsr_pin.processes import pool_size

    pool = pool_size(workers)
    per_sample = seconds_per_sample(source, samples, enough=LONG_SCAN_S / 10.0 * pool / samples, engine=engine)
    refuse_long_run(
        per_sample * samples / pool, per_sample, workers, f"{flag} {samples}: this scan", "give fewer samples"
    )


def seconds_per_sample(
    source, samples: int = 360, enough: float | None = None, engine: bool = False, clock=None
) -> float:
    """The time [s] one attitude's classification takes on this machine, measured now on a few of them (the
    θ0 grid of ``samples`` for a planar system, an SO(3) grid for a spatial one) of ``source``, a configuration
    or a problem built from one. ``enough`` [s]: when the first attitude takes less, it alone is the measure.
    ``engine``: as the batched engine classifies them, in the chunks of :data:`ENGINE_PROBES` (the per-sample
    follower is many times slower per attitude, and would call an engine scan of 20,000 samples long).
    ``clock``: what is read (default ``time.perf_counter``; ``time.thread_time`` where the probes run beside
    the run's own processes, whose share of the cores is not the probes' cost)."""
    import time

    clock = clock or time.perf_counter
    from ffsr_pin.analysis.classify import classify, classify_chunk, scan_problem
    from ffsr_pin.analysis.scan import theta0_grid
    from ffsr_pin.model import attitude as att
    from ffsr_pin.model.so3 import so3_grid

    problem = scan_problem(source)
    if engine:  # a chunk, then (unless that already shows the run short) a larger one: the engine's cost per
        for size in ENGINE_PROBES:  # attitude falls with the chunk's size, and its first call builds its tables
            probes = (
                np.array([att.planar_quaternion(np.radians(t)) for t in theta0_grid(size)])
                if problem.robot.planar
                else so3_grid(size)
            )
            started = clock()
            classify_chunk(problem, probes)
            per_sample = (clock() - started) / size
            if enough is not None and per_sample < enough:
                break
        return per_sample
    probes = (
        [att.planar_quaternion(np.radians(t)) for t in theta0_grid(samples)[:: max(1, samples // PROBES)][:PROBES]]
        if problem.robot.planar
        else list(so3_grid(16 * PROBES)[::16])
    )
    import scipy.integrate  # noqa: F401  # the accurate follower's solve_ivp, loaded before the clock: not a follow's cost

    started = clock()
    for count, quaternion in enumerate(probes, start=1):
        classify(problem, quaternion)
        if count == 1 and enough is not None and clock() - started < enough:
            break
    return (clock() - started) / count


def refuse_long_run(estimate: float, per_sample: float, workers: int, what: str, fewer: str) -> None:
    """An InputValueError when ``estimate`` [s] exceeds LONG_SCAN_S: ``{what} would take about …; add --yes to run
    it, or {fewer}``."""
    from ffsr_pin.errors import InputValueError
    from ffsr_pin.processes import pool_size

    if estimate > LONG_SCAN_S:
        raise InputValueError(
            f"{what} would take about {_duration(estimate)} on {pool_size(workers)} processes "
            f"({per_sample * 1e3:.0f} ms per sample, measured now); add --yes to run it, or {fewer}"
        )


def _duration(seconds: float) -> str:
    for unit, size in (("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= size:
            return f"{seconds / size:.3g} {unit}"
    return f"{seconds:.3g} s"


def run_scan(args: argparse.Namespace) -> int:
    from ffsr_pin.analysis.scan import scan_grid
    from ffsr_pin.config import load_config
    from ffsr_pin.problem import Problem

    config = load_config(args.config)
    refuse_unused(args, {"--force": args.force and args.plot is None}, "without --plot")
    samples = args.samples if args.samples is not None else config.scan.samples
    flag = "--samples" if args.samples is not None else f"{config.source}: scan.samples"
    check_sample_memory(samples, SCAN_BYTES_PER_SAMPLE, flag)
    plot = destination(args.plot, FIGURE_SUFFIXES, "--plot", args.force)
    workers = args.workers if args.workers is not None else config.scan.workers
    problem = Problem.from_config(config)
    if not args.yes:
        refuse_long_scan(problem, samples, workers, flag, engine=not args.per_sample)
    options = dict(engine=not args.per_sample, refine=args.refine, robustness=not args.no_robustness)
    result = scan_grid(problem, samples, workers, progress=not args.no_progress, planar=problem.robot.planar, **options)
    if plot is not None:
        if problem.robot.planar:
            from ffsr_pin.plots.planar import scan_figure
        else:
            from ffsr_pin.plots.spatial import scan_figure
        write_figure(plot, scan_figure(result), args.force)
    return emit(args, {**result.to_json(), "path": problem.path.to_json()}, _intervals_table)
