"""``ffsr capture``: meet a tumbling target's grasp point clear of DS, grasp it, brake, and say what the stack does.

See :mod:`ffsr_pin.intercept.plan` (the window, the best (T, attitude), the approach) and the capture package for the
contact and the braking. A window in which no T works is a verdict, not an error: status 0, with each T's reason.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ffsr_pin.bounds import CAPTURE_ATTITUDES, CAPTURE_SAMPLES, TORQUE_BYTES_PER_SAMPLE
from ffsr_pin.cli import (
    ANGLE_DEG,
    OPTION_FLAGS,
    add_attitude_flags,
    add_json_flag,
    bounded,
    check_sample_memory,
    emit,
    finite_float,
    load_problem,
    output_file,
    refuse_unused,
)
from ffsr_pin.cli.output import FIGURE_SUFFIXES, destination, render_figure, write_bytes

OPTION_FLAGS.setdefault("from", "set it with --from-theta0 DEG or --from-quat E1 E2 E3 N")

QUATERNION_ENTRY = finite_float(-1e6, 1e6, "an Euler parameter")
"""An entry of ``--from-quat``: a finite number, echoed as typed when it is not (``1e400``, not ``inf``)."""

OBJECTIVE_WORDS = {
    "margin": "the largest min |measure| along the approach",
    "base_rate": "the smallest peak base rate along the approach",
    "impulse": "the smallest jump of the base's angular velocity at the grasp (Ma, Flores-Abad & Pham)",
}


def register(subparsers: argparse._SubParsersAction) -> None:
    from ffsr_pin.bounds import positive

    parser = subparsers.add_parser(
        "capture",
        help="capture a tumbling target: the window of capture times, the approach, the contact and the braking",
        description="Scan the capture times of capture.window with the initial attitudes (batched engine), choose the "
        "best (T, attitude) by capture.objective, follow the approach that meets the grasp point with zero relative "
        "velocity (Aghili 2012), then the contact impulse and the braking of the stack. Not modelled: self-collision, "
        "contact of the arm with either spacecraft body.",
    )
    parser.add_argument("config", metavar="CONFIG")
    add_attitude_flags(parser)
    start = parser.add_mutually_exclusive_group()
    start.add_argument(
        "--from-theta0", type=ANGLE_DEG, metavar="DEG", help="current base angle θ0 [deg]: reorient first (planar)"
    )
    start.add_argument(
        "--from-quat",
        type=QUATERNION_ENTRY,
        nargs=4,
        metavar=("E1", "E2", "E3", "N"),
        help="current attitude: reorient first",
    )
    parser.add_argument(
        "--attitudes",
        type=bounded(CAPTURE_ATTITUDES),
        default=32,
        metavar="N",
        help="initial attitudes of the grid scanned with each T (default 32)",
    )
    parser.add_argument(
        "--max-rate",
        type=bounded(positive("a joint-rate bound in rad/s")),
        metavar="RAD_S",
        help="bound on every |q̇_i| [rad/s] along the approach (default: each joint's URDF <limit velocity>)",
    )
    parser.add_argument(
        "--max-torque",
        type=bounded(positive("a joint-torque bound in N m")),
        metavar="NM",
        help="bound on every |τ_i| [N m] along the approach (default: each joint's URDF <limit effort>); the braking is "
        "then the shortest within it (else capture.braking_s)",
    )
    parser.add_argument("--samples", type=bounded(CAPTURE_SAMPLES), help="time samples of the approach (801)")
    parser.add_argument("--per-sample", action="store_true", help="classify with the per-sample follower")
    parser.add_argument(
        "--csv", type=output_file, metavar="FILE.csv", help="the timeline: approach, contact, braking (and berthing)"
    )
    parser.add_argument("--plot", type=output_file, metavar="FILE.png", help="the window against T, and the timeline")
    parser.add_argument("--html", type=output_file, metavar="FILE.html", help="a meshcat animation with the target")
    parser.add_argument("--force", action="store_true", help="overwrite existing --csv / --plot / --html files")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    parser.add_argument("--yes", action="store_true", help="run a window estimated to take longer than ten minutes")
    add_json_flag(parser)
    parser.set_defaults(func=run_capture)


def _attitude(row: dict) -> str:
    return (
        f"θ0 = {row['theta0_deg']:.2f}°"
        if "theta0_deg" in row
        else f"quaternion {np.round(row['quaternion'], 4).tolist()}"
    )


def _vector(values, digits: int = 4) -> str:
    return "[" + ", ".join(f"{x:.{digits}g}" for x in values) + "]"


def _table(payload: dict) -> str:
    window = payload["window"]
    good = sum(r["admissible"] for r in window)
    objective = payload["objective"]
    lines = [
        f"window      {len(window)} capture times, {good} admissible; objective {objective}: {OBJECTIVE_WORDS[objective]}"
    ]
    if payload["capture_time"] is None:
        lines.append(f"result      NO CAPTURE: {payload['approach']['stop_reason']}")
    else:
        a, c = payload["approach"], payload["contact"]
        if "reorient" in payload:
            r = payload["reorient"]
            lines.append(
                f"reorient    arm only, {r['turn_deg']:.1f}° in {r['duration']:.4g} s to {_attitude(r['end'])} "
                f"({r['attitude_error_deg']:.3g}° from the window's choice); the window scanned again from there"
            )
        lines += [
            f"capture     T = {payload['capture_time']:.4g} s, grasp at {payload['grasp_time']:.4g} s, {_attitude(payload['attitude'])}",
            f"approach    from t = {a['start_time']:.4g} s, min |measure| {a['min_abs_measure']:.4f} ({a['stop_reason']}), "
            f"base rate ≤ {a['base_rate_deg_s']:.3g} deg/s, |q̇| ≤ {a['max_joint_rate']:.3g} rad/s, max |τ| {_vector(a['max_abs_torque'])} N m",
            *[f"pointing    {p['name']}: smallest margin {p['min_margin_deg']:.3f}°" for p in a["pointing"]],
            f"contact     relative velocity {_vector(c['relative_velocity'], 3)} ({', '.join(c['rows'])}), "
            f"impulse {_vector(c['impulse'], 4)} (N s, N m s)",
            f"momentum    before {_vector(c['momentum_before']['angular'])}, after {_vector(c['momentum_after']['angular'])} N m s",
        ]
        if payload.get("replay_max_error") is not None:
            phases = (
                "approach, impulse, braking and berthing" if payload.get("berth") else "approach, impulse and braking"
            )
            lines.append(f"replay      ABA of {phases}: end-effector within {payload['replay_max_error']:.2e} m")
            if payload.get("replay_holds") is False:
                lines.append(
                    f"verdict     NOT AS PLANNED: the replay leaves the plan by more than {payload['replay_tolerance']:g} m "
                    "(a long braking or berthing drifts open-loop; give a shorter capture.braking_s or a torque limit)"
                )
        if payload.get("after"):
            after = payload["after"]
            lines += [
                f"braking     {after['braking_duration']:.4g} s, max |τ| {_vector(after['max_abs_torque'])} N m"
                + ("" if after["within_torque_limit"] else f", NOT within the torque limit: {after.get('reason')}")
                if after["braking_duration"] is not None
                else f"braking     NONE within the torque limit: {after.get('reason')}",
                f"after       base {_vector(after['base_angular_velocity_deg_s'])} deg/s, "
                f"stack keeps {_vector(after['stack_angular_velocity_deg_s'])} deg/s (I_locked⁻¹ h)",
                *[
                    f"pointing    {p['name']} along the braking: smallest margin {p['min_margin_deg']:.3f}°"
                    for p in after.get("pointing", [])
                ],
            ]
        if payload.get("berth"):
            b = payload["berth"]
            lines.append(
                f"berth       {b['duration']:.4g} s along capture.berth.path (base frame), min |measure| "
                f"{b['min_abs_measure']:.4f} ({b['stop_reason']}), max |τ| {_vector(b['max_abs_torque'])} N m"
            )
            lines += [
                f"pointing    {p['name']} along the berthing: smallest margin {p['min_margin_deg']:.3f}°"
                for p in b.get("pointing", [])
            ]
    if payload.get("limits"):
        from ffsr_pin.cli.limits import describe_limits

        lines.append(f"limits      {describe_limits(payload['limits'])}")
    lines.append(f"{'T [s]':>9}  {'admissible':>10}  {'min |measure|':>13}  {'base rate [deg/s]':>17}  reason")
    step = max(1, len(window) // 32)
    for r in window[::step]:
        measure = "—" if r["min_abs_measure"] is None else f"{r['min_abs_measure']:.4f}"
        rate = "—" if r["base_rate"] is None else f"{r['base_rate']:.3f}"
        lines.append(f"{r['T']:>9.4g}  {str(r['admissible']):>10}  {measure:>13}  {rate:>17}  {r['reason'] or ''}")
    if step > 1:
        lines.append(f"(one in {step} of the {len(window)} capture times; --json lists them all)")
    for key in ("csv", "plot", "html"):
        if key in payload:
            lines.append(f"{key:<12}{payload[key]}")
    return "\n".join(lines)


def _progress(enabled: bool):
    from ffsr_pin.progress import progress_bar

    bar = progress_bar(enabled, desc="capture window", unit="pair")

    def update(done: int, total: int) -> None:
        bar.total = total
        bar.n = done
        bar.refresh()

    return bar, update


def run_capture(args: argparse.Namespace) -> int:

    given = args.csv is not None or args.plot is not None or args.html is not None
    refuse_unused(args, {"--force": args.force and not given}, "here (--force needs --csv, --plot or --html)")
    reorienting = args.from_theta0 is not None or args.from_quat is not None
    refuse_unused(
        args,
        {"--theta0": args.theta0 is not None and reorienting, "--quat": args.quat is not None and reorienting},
        "with --from-theta0 / --from-quat (the window chooses the attitude to reorient to)",
    )
    samples = 801 if args.samples is None else args.samples
    check_sample_memory(samples, 2 * TORQUE_BYTES_PER_SAMPLE, "--samples")
    paths = {
        "csv": destination(args.csv, (".csv",), "--csv", args.force),
        "plot": destination(args.plot, FIGURE_SUFFIXES, "--plot", args.force),
        "html": destination(args.html, (".html", ".htm"), "--html", args.force),
    }
    problem = load_problem(args, load_visuals=paths["html"] is not None)
    from ffsr_pin.intercept.run import run_capture

    quaternion = None
    if args.theta0 is not None or args.quat is not None:
        quaternion = problem.attitude(args.theta0, args.quat)
    reorient = None
    if reorienting:
        from ffsr_pin.errors import FfsrError, InputValueError

        try:  # the start attitude, checked before the window is timed and scanned
            problem.attitude(args.from_theta0, args.from_quat)
        except FfsrError as error:
            raise InputValueError(f"the start attitude: {error}", option="from") from None
        reorient = {"from_theta0_deg": args.from_theta0, "from_quaternion": args.from_quat}
    if not args.yes:
        refuse_long_window(problem, args.attitudes, quaternion is not None, args.max_rate, not args.per_sample)
    bar, update = _progress(not args.no_progress)
    try:
        run = run_capture(
            problem,
            quaternion=quaternion,
            attitudes=args.attitudes,
            max_rate=args.max_rate,
            max_torque=args.max_torque,
            samples=samples,
            engine=not args.per_sample,
            reorient=reorient,
            progress=update,
        )
    finally:
        bar.close()
    payload = run.payload
    write_outputs(args, run.plan, payload, paths, run.timeline)
    return emit(args, payload, _table)


def refuse_long_window(problem, attitudes: int, one_attitude: bool, max_rate=None, engine: bool = True) -> None:
    """An InputValueError when the window's pairs (``capture.samples`` × the attitudes) would take longer than ten
    minutes, timed now on a probe of them (:func:`~ffsr_pin.intercept.plan.window_estimate`); ``--yes`` runs it."""
    from ffsr_pin.cli.scan import refuse_long_run
    from ffsr_pin.intercept.plan import window_estimate

    seconds, per_pair, pairs = window_estimate(problem, attitudes, one_attitude, max_rate, engine)
    refuse_long_run(
        seconds,
        per_pair,
        1,
        f"{problem.config.source}: the capture window of {pairs} (T, attitude) pairs",
        "give fewer capture.samples or --attitudes",
    )


def write_outputs(args, plan, payload: dict, paths: dict, timeline=None) -> None:
    """Write ``--csv`` (the timeline), ``--plot`` and ``--html`` atomically, naming each file in ``payload``. All are
    rendered in memory first, then written one after the other: a Ctrl-C during the seconds of the rendering leaves
    none of them, rather than the CSV without the figure and the page."""
    import io

    rendered: list[tuple[str, Path, bytes, str]] = []
    if paths["csv"] is not None and timeline is not None:
        text = io.StringIO(newline="")
        timeline.write_csv(text)
        rendered.append(("csv", paths["csv"], text.getvalue().encode("utf-8"), "--csv"))
    if paths["plot"] is not None:
        from ffsr_pin.plots import plain
        from ffsr_pin.plots.capture import capture_figure

        figure = capture_figure(payload, timeline, title=plain(Path(args.config).name))
        rendered.append(("plot", paths["plot"], render_figure(paths["plot"], figure, dpi=110), "--plot"))
    if paths["html"] is not None and timeline is not None:
        from ffsr_pin.intercept.scene import capture_scene_html

        html, info = capture_scene_html(plan, timeline)
        rendered.append(("html", paths["html"], html.encode("utf-8"), "--html"))
        payload["scene"] = info
    skipped = [f"--{key} {path}" for key in ("csv", "html") if (path := paths[key]) is not None and timeline is None]
    if skipped:
        import sys

        from ffsr_pin.quoting import printable

        print(
            f"ffsr: warning: no (T, attitude) works, so there is no timeline: {printable(' and '.join(skipped))} "
            "not written",
            file=sys.stderr,
        )
    for key, path, data, flag in rendered:
        size = write_bytes(path, data, args.force, flag)
        payload[key] = str(path)
        if key == "html":
            payload["html_bytes"] = size
