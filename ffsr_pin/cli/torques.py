"""``ffsr torques``: joint torques along the motion (eq 3) and their forward-dynamics replay."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ffsr_pin.bounds import TORQUE_BYTES_PER_SAMPLE, TORQUE_SAMPLES
from ffsr_pin.cli import (
    add_attitude_flags,
    add_json_flag,
    bounded,
    check_sample_memory,
    emit,
    load_problem,
    output_file,
    refuse_unused,
)
from ffsr_pin.cli.output import FIGURE_SUFFIXES, destination, write_figure, write_text


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("torques")
    parser.add_argument("config", metavar="CONFIG")
    add_attitude_flags(parser)
    parser.add_argument(
        "--samples",
        type=bounded(TORQUE_SAMPLES),
        help="time samples of the trajectory (default: dynamics.DEFAULT_SAMPLES, 801)",
    )
    parser.add_argument(
        "--plot",
        type=output_file,
        metavar="FILE.png",
        help="draw Fig. 7-style angles and rates and Fig. 10(f)-style torques",
    )
    parser.add_argument(
        "--csv",
        type=output_file,
        metavar="FILE.csv",
        help="write the trajectory: time, q, q̇, q̈, quaternion, ω0, τ, end-effector",
    )
    parser.add_argument("--force", action="store_true", help="overwrite existing --plot / --csv files")
    parser.add_argument(
        "--no-trajectory", action="store_true", help="leave the sampled trajectory out of the --json output"
    )
    add_json_flag(parser)
    parser.set_defaults(func=run_torques)


def _table(payload: dict) -> str:
    def vector(values, digits: int = 4) -> str:
        return "[" + ", ".join(f"{x:.{digits}g}" for x in values) + "]"

    lines = [
        f"motion      {payload['duration']:g} s quintic law, {payload['samples']} samples, h_CM = {vector(payload['momentum'])} N m s",
        f"path        admissible {payload['admissible']}, min |measure| {payload['min_abs_measure']:.4f}, "
        f"planned path error {payload['path_error_max']:.2e} m",
        f"max |tau|   {vector(payload['max_abs_torque'])} N m (per joint)",
        f"checks      base wrench max {payload['base_wrench_max']:.2e} (N, N m); RNEA vs H qdd + c_h "
        f"{payload['reduced_form_difference']:.2e} N m",
    ]
    if payload.get("replay_max_error") is not None and payload["replay_max_error"] > payload["replay_tolerance"]:
        lines.append(
            f"verdict     NOT ADMISSIBLE: the replay leaves the path by {payload['replay_max_error']:.3g} m "
            f"> {payload['replay_tolerance']:g} m, so this motion does not fly as planned"
        )
    if payload.get("replay_max_error") is not None:
        lines += [
            f"replay      end-effector off the path by at most {payload['replay_max_error']:.2e} m "
            f"(off the planned point {payload['replay_max_tracking_error']:.2e} m)",
            f"momentum    linear drift {payload['replay_linear_momentum_drift']:.2e} N s (scale {payload['linear_momentum_scale']:.3g}), "
            f"angular drift {payload['replay_angular_momentum_drift']:.2e} N m s (scale {payload['angular_momentum_scale']:.3g})",
        ]
    return "\n".join(lines)


def run_torques(args: argparse.Namespace) -> int:
    from ffsr_pin.dynamics import joint_torques

    refuse_unused(
        args,
        {
            "--force": args.force and args.plot is None and args.csv is None,
            "--no-trajectory": args.no_trajectory and not args.json,
        },
        "here (--force needs --plot or --csv; --no-trajectory needs --json)",
    )
    from ffsr_pin.dynamics import DEFAULT_SAMPLES

    args.samples = DEFAULT_SAMPLES if args.samples is None else args.samples  # imported here: a usage error stays quick
    check_sample_memory(args.samples, TORQUE_BYTES_PER_SAMPLE, "--samples")
    plot_path = destination(args.plot, FIGURE_SUFFIXES, "--plot", args.force)
    csv_path = destination(args.csv, (".csv",), "--csv", args.force)
    problem = load_problem(args)
    quaternion = problem.attitude(args.theta0, args.quat)
    joint_angles = problem.start_joint_angles(quaternion)
    result = joint_torques(problem.follower, joint_angles, quaternion, samples=args.samples)
    payload = {**result.to_json(trajectory=not args.no_trajectory), "path": problem.path.to_json()}
    if csv_path is not None:
        write_text(csv_path, result.write_csv, args.force, "--csv")
        payload["csv"] = str(csv_path)
    if plot_path is not None:
        from ffsr_pin.plots import plain
        from ffsr_pin.plots.dynamics import torque_figure

        where = (
            f"θ0 = {np.degrees(result.follow.start.theta0):.1f}°"
            if result.planar
            else f"quaternion {np.round(quaternion, 4).tolist()}"
        )
        figure = torque_figure(result, title=f"{plain(Path(args.config).name)}, {where}, t_fin = {result.duration:g} s")
        write_figure(plot_path, figure, args.force, dpi=110)
        payload["plot"] = str(plot_path)
    return emit(args, payload, _table)
