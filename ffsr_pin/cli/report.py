"""``ffsr report``: one self-contained HTML page per study, for readers who will not run the CLI."""

from __future__ import annotations

import argparse
import shlex
import sys
import time

from ffsr_pin.bounds import CAPTURE_ATTITUDES, SCAN_SAMPLES
from ffsr_pin.cli import (
    ANGLE_DEG,
    OPTION_FLAGS,
    add_json_flag,
    bounded,
    check_sample_memory,
    emit,
    output_file,
    refuse_unused,
    workers_type,
)
from ffsr_pin.cli.capture import QUATERNION_ENTRY
from ffsr_pin.cli.output import destination, write_bytes

OPTION_FLAGS.setdefault("mission_start", "set it with --from-theta0 DEG or --from-quat E1 E2 E3 N")

SIZE_WARNING = 5_000_000
"""[bytes] A page above this is hard to send by e-mail; the CLI warns."""


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("report")
    parser.add_argument("config", metavar="CONFIG")
    parser.add_argument("--html", required=True, type=output_file, metavar="FILE.html", help="the page to write")
    parser.add_argument(
        "--samples",
        type=bounded(SCAN_SAMPLES),
        help="attitudes of the scan (default: scan.samples of the configuration)",
    )
    parser.add_argument(
        "--workers",
        type=workers_type,
        help="processes of the scan, at most the number of cores (default: scan.workers, 0 = every core)",
    )
    parser.add_argument("--yes", action="store_true", help="run a scan estimated to take longer than ten minutes")
    parser.add_argument("--force", action="store_true", help="overwrite an existing --html file")
    parser.add_argument(
        "--no-animation",
        action="store_true",
        help="leave the meshcat animation (and the robot's meshes) out of the page",
    )
    start = parser.add_mutually_exclusive_group()
    start.add_argument(
        "--from-theta0",
        type=ANGLE_DEG,
        metavar="DEG",
        help="add the mission from this base angle θ0 [deg]: the reorientation to the recommended start, then the path",
    )
    start.add_argument(
        "--from-quat",
        type=QUATERNION_ENTRY,
        nargs=4,
        metavar=("E1", "E2", "E3", "N"),
        help="add the mission from this attitude (Euler parameters, scalar last)",
    )
    parser.add_argument(
        "--attitudes",
        type=bounded(CAPTURE_ATTITUDES),
        metavar="N",
        help="with target: and capture: sections, the initial attitudes scanned with each capture time (default 32)",
    )
    add_json_flag(parser)
    parser.set_defaults(func=run_report)


def _table(payload: dict) -> str:
    return (
        f"report      {payload['html']} ({payload['html_bytes'] / 1e6:.2f} MB, self-contained), "
        f"{payload['seconds']:.1f} s\nverdict     admissible fraction {payload['admissible_fraction']:.3f} "
        f"of {payload['samples']} samples; recommended min |measure| {payload['recommended_min_abs_measure']:.4g}"
    )


def _robustness_method(study) -> dict | None:
    """How the recommended start's ``robustness_deg`` was found (the plan's or the scan's ``robustness_method``)."""
    if study.recommended.robustness_deg is None:
        return None
    method = (study.plan_json.get("recommended") or {}).get("robustness_method")
    return method if method is not None else study.scan.to_json().get("robustness_method")


def _refuse_long_capture(config, attitudes: int | None) -> None:
    """The capture section's window, timed as ``ffsr capture`` times its own (only when it has more pairs than a
    probe: the problem is built for it)."""
    from ffsr_pin.cli.capture import refuse_long_window
    from ffsr_pin.config.capture import parse_capture
    from ffsr_pin.intercept.plan import PROBE_PAIRS
    from ffsr_pin.problem import Problem
    from ffsr_pin.report.capture import DEFAULT_ATTITUDES

    attitudes = DEFAULT_ATTITUDES if attitudes is None else attitudes
    if parse_capture(config.raw, config.source).samples * attitudes > PROBE_PAIRS:
        refuse_long_window(Problem.from_config(config), attitudes, False)


def run_report(args: argparse.Namespace) -> int:
    from ffsr_pin.cli.scan import SCAN_BYTES_PER_SAMPLE, refuse_long_scan
    from ffsr_pin.config import load_config
    from ffsr_pin.report import report_html, run_study

    started = time.perf_counter()
    html_path = destination(args.html, (".html", ".htm"), "--html", args.force)
    config = load_config(args.config)
    samples = args.samples if args.samples is not None else config.scan.samples
    flag = "--samples" if args.samples is not None else f"{config.source}: scan.samples"
    check_sample_memory(samples, SCAN_BYTES_PER_SAMPLE, flag)
    from ffsr_pin.report.capture import wants_capture

    refuse_unused(
        args,
        {"--attitudes": args.attitudes is not None and not wants_capture(config)},
        f"here ({config.source} has no target: and capture: sections to capture)",
    )
    if wants_capture(config):  # a bad capture: key is refused before the scan is timed
        from ffsr_pin.config.capture import parse_capture

        parse_capture(config.raw, config.source)
    workers = args.workers if args.workers is not None else config.scan.workers
    if not args.yes:
        refuse_long_scan(config, samples, workers, flag)
        if wants_capture(config):
            _refuse_long_capture(config, args.attitudes)
    study = run_study(
        args.config,
        samples=samples,
        workers=workers,
        animation=not args.no_animation,
        mission_from=(args.from_theta0, args.from_quat)
        if args.from_theta0 is not None or args.from_quat is not None
        else None,
        capture_attitudes=args.attitudes,
    )
    command = (
        "ffsr " + " ".join(shlex.quote(a) for a in sys.argv[1:])
        if sys.argv[1:2] == ["report"]
        else f"ffsr report {args.config} --html {args.html}"
    )
    data = report_html(study, command).encode("utf-8")
    write_bytes(html_path, data, args.force, "--html")
    if len(data) > SIZE_WARNING:
        hint = "; --no-animation leaves the robot's meshes out" if study.animation_html is not None else ""
        print(
            f"ffsr: warning: {html_path} is {len(data) / 1e6:.1f} MB, more than {SIZE_WARNING / 1e6:g} MB{hint}",
            file=sys.stderr,
        )
    payload = {
        "html": str(html_path),
        "html_bytes": len(data),
        "seconds": time.perf_counter() - started,
        "samples": len(study.scan.samples),
        "admissible_fraction": study.admissible_fraction,
        "admissible_fraction_interval": list(study.fraction_interval),
        "recommended_quaternion": study.recommended.quaternion,
        "recommended_min_abs_measure": study.recommended_run.min_abs_measure,
        "robustness_deg": study.recommended.robustness_deg,
        "robustness_method": _robustness_method(study),
        "recommended_pointing": [p.to_json() for p in study.recommended_run.pointing],
        "steps_seconds": study.seconds,
    }
    if study.mission is not None:
        payload["mission"] = {k: v for k, v in study.mission.to_json().items() if k not in ("reorient", "path")}
    elif study.mission_error is not None:
        payload["mission_error"] = study.mission_error
    if study.capture is not None:
        from ffsr_pin.report.capture import capture_json

        payload["capture"] = capture_json(study.capture)
    return emit(args, payload, _table)
