"""``ffsr mission``: the whole timeline, the arm-only reorientation of the base then the path, as one trajectory.

See :mod:`ffsr_pin.manoeuvre.mission`. The flags of the manoeuvre are ``ffsr reorient``'s; the outputs are
``ffsr torques``' (CSV with a ``phase`` column, figure with the join marked) and ``ffsr viz``'s HTML page.
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from ffsr_pin.cli import add_json_flag, add_output_flags, check_sample_memory, emit, load_problem, refuse_unused
from ffsr_pin.cli.output import FIGURE_SUFFIXES, destination, write_bytes
from ffsr_pin.cli.reorient import (
    add_reorient_flags,
    attitude_text,
    print_progress,
    reorient_arguments,
    vector_text,
    write_timeline,
)

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "mission",
        description="Plan `ffsr reorient`'s arm-only manoeuvre from the given state, then follow the path from the state it "
        "reaches: joint torques (eq 3, RNEA) over both phases and one forward-dynamics (ABA) replay of the whole timeline. "
        "Not modelled: self-collision, contact of the arm with the spacecraft body.",
    )
    add_reorient_flags(parser, start_required=True)
    add_output_flags(
        parser,
        csv="write the timeline: the columns of `ffsr torques --csv` plus `phase`",
        plot="joint angles, base attitude, rates and torques against time, the join marked",
        html="a self-contained meshcat page: the reorientation, then the path",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress lines on stderr")
    add_json_flag(parser)
    parser.set_defaults(func=run_mission)


def _table(payload: dict) -> str:
    from ffsr_pin.cli.limits import describe_limits

    reorient, path = payload["reorient"], payload["path"]
    verdict = "ADMISSIBLE" if payload["admissible"] else "NOT ADMISSIBLE"
    if payload["replay_max_error"] > payload["replay_tolerance"]:
        verdict += (
            f" (the replay leaves the path by {payload['replay_max_error']:.3g} m > {payload['replay_tolerance']:g} m)"
        )
    if payload.get("path_over_limits"):
        verdict += f" ({payload['path_over_limits']})"
    lines = [
        f"result      {verdict}: {payload['duration']:.6g} s in all, the path from t = {payload['join_time']:.6g} s",
        f"reorient    {attitude_text(reorient['from'])} → {attitude_text(reorient['end'])} ({reorient['turn_deg']:.2f}° turn, "
        f"{reorient['attitude_error_deg']:.3g}° from the target) in {reorient['duration']:.6g} s",
        *[
            f"pointing    {p['name']}: smallest margin {p['min_margin_deg']:.3f}° in the reorientation"
            for p in reorient.get("pointing", [])
        ],
        f"path        min |measure| {path['min_abs_measure']:.4f} ({path['measure']}, margin {path['margin']:g}), "
        f"stopped at fraction {path['stop_fraction']:.4f} ({path['stop_reason']})",
        *[
            f"pointing    {p['name']}: smallest margin {p['min_margin_deg']:.3f}° along the path"
            for p in path.get("pointing", [])
        ],
        f"max |τ|     {vector_text(payload['max_abs_torque'], 3)} N m (per joint, both phases)",
        *(
            [f"limits      {describe_limits(reorient['limits'])}, both phases"]
            if "rate_source" in reorient["limits"]
            else []
        ),
        f"replay      ABA of the whole timeline: end-effector within {payload['replay_max_error']:.3g} m of the path, "
        f"momentum drift {payload['momentum_drift']:.2e} N m s (scale {payload['momentum_scale']:.3g})",
        f"join        jumps |Δq| {payload['join_jumps']['q_rad']:.2g} rad, |Δq̇| {payload['join_jumps']['qdot_rad_s']:.2g} rad/s, "
        f"|Δτ| {payload['join_jumps']['tau_Nm']:.2g} N m",
        "not modelled: self-collision, contact of the arm with the spacecraft body",
    ]
    for key in ("plot", "csv", "html"):
        if key in payload:
            lines.append(f"{key:<12}{payload[key]}")
    return "\n".join(lines)


def run_mission(args: argparse.Namespace) -> int:
    from ffsr_pin.cli.torques import TORQUE_BYTES_PER_SAMPLE
    from ffsr_pin.dynamics import DEFAULT_SAMPLES

    refuse_unused(
        args,
        {"--force": args.force and args.plot is None and args.csv is None and args.html is None},
        "here (--force needs --plot, --csv or --html)",
    )
    samples = DEFAULT_SAMPLES if args.samples is None else args.samples
    check_sample_memory(samples, 2 * TORQUE_BYTES_PER_SAMPLE, "--samples")  # two phases of samples each
    plot_path = destination(args.plot, FIGURE_SUFFIXES, "--plot", args.force)
    csv_path = destination(args.csv, (".csv",), "--csv", args.force)
    html_path = destination(args.html, (".html", ".htm"), "--html", args.force)
    problem = load_problem(args, load_visuals=html_path is not None)
    from ffsr_pin.manoeuvre.mission import mission_problem

    result = mission_problem(
        problem,
        samples=samples,
        progress=None if args.no_progress else print_progress,
        **reorient_arguments(args, problem),
    )
    payload = result.to_json()
    write_timeline(args, payload, result, csv_path, plot_path, _figure)
    if html_path is not None:
        html, info = mission_scene(problem, result)
        payload["html_bytes"] = write_bytes(html_path, html.encode("utf-8"), args.force, "--html")
        payload["html"] = str(html_path)
        payload["scene"] = info.to_json()
    return emit(args, payload, _table)


def _figure(result, name: str):
    """The mission's figure (matplotlib is imported only when a --plot is asked for)."""
    from ffsr_pin.plots.dynamics import mission_figure

    return mission_figure(result, name)


def mission_scene(problem: Problem, result, playback: float = 8.0):
    """``ffsr viz``'s self-contained page of the two phases in sequence, with a phase marker that changes at the join."""
    from ffsr_pin.viz import Motion, Run, scene_html

    reorient = result.reorient
    motion = Motion(
        times=reorient.trajectory.times,
        joint_angles=reorient.trajectory.joint_angles,
        quaternions=reorient.trajectory.quaternions,
    )
    runs = [Run("reorientation (arm only)", motion), Run("path", result.path.follow)]
    return scene_html(problem.robot, problem.path, runs, layout="sequence", playback=playback, phase_markers=True)
