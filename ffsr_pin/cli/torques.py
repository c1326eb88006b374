"""``ffsr torques``: joint torques along the motion (eq 3) and their forward-dynamics replay."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from . import add_attitude_flags, add_json_flag, emit, load_problem
from ..errors import InputValueError


def register(subparsers: argparse._SubParsersAction) -> None:
    from ..dynamics import DEFAULT_SAMPLES

    parser = subparsers.add_parser("torques", help="joint torques along the motion (eq 3) and their forward-dynamics replay")
    parser.add_argument("config", metavar="CONFIG")
    add_attitude_flags(parser)
    parser.add_argument("--samples", type=int, default=DEFAULT_SAMPLES, help=f"time samples of the trajectory (default {DEFAULT_SAMPLES})")
    parser.add_argument("--plot", metavar="FILE.png", help="draw Fig. 7-style angles and rates and Fig. 10(f)-style torques")
    parser.add_argument("--csv", metavar="FILE.csv", help="write the trajectory: time, q, q̇, q̈, quaternion, ω0, τ, end-effector")
    parser.add_argument("--force", action="store_true", help="overwrite existing --plot / --csv files")
    parser.add_argument("--no-trajectory", action="store_true", help="leave the sampled trajectory out of the --json output")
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
    if payload.get("replay_max_error") is not None:
        lines += [
            f"replay      end-effector off the path by at most {payload['replay_max_error']:.2e} m "
            f"(off the planned point {payload['replay_max_tracking_error']:.2e} m)",
            f"momentum    linear drift {payload['replay_linear_momentum_drift']:.2e} N s (scale {payload['linear_momentum_scale']:.3g}), "
            f"angular drift {payload['replay_angular_momentum_drift']:.2e} N m s (scale {payload['angular_momentum_scale']:.3g})",
        ]
    for key in ("plot", "csv"):
        if key in payload:
            lines.append(f"{key:<12}{payload[key]}")
    return "\n".join(lines)


def _check_output(path: str | None, force: bool, suffix: str) -> Path | None:
    if path is None:
        return None
    out = Path(path)
    if out.exists() and not force:
        raise InputValueError(f"{out} exists; choose another file name or pass --force to overwrite it")
    if not out.parent.is_dir():
        raise InputValueError(f"cannot write {out}: folder {out.parent} does not exist")
    if out.suffix.lower() != suffix:
        raise InputValueError(f"{out}: give a file name ending in {suffix}")
    return out


def run_torques(args: argparse.Namespace) -> int:
    from ..dynamics import joint_torques

    if args.samples < 3:
        raise InputValueError(f"--samples must be at least 3, got {args.samples}")
    plot_path = _check_output(args.plot, args.force, ".png")
    csv_path = _check_output(args.csv, args.force, ".csv")
    problem = load_problem(args)
    quaternion = problem.attitude(args.theta0, args.quat)
    joint_angles = problem.start_joint_angles(quaternion)
    result = joint_torques(problem.follower, joint_angles, quaternion, samples=args.samples)
    payload = {**result.to_json(trajectory=not args.no_trajectory), "path": problem.path.to_json()}
    if csv_path is not None:
        result.write_csv(csv_path, force=args.force)
        payload["csv"] = str(csv_path)
    if plot_path is not None:
        from ..plots.dynamics import save_torque_figure

        where = f"θ0 = {np.degrees(result.follow.start.theta0):.1f}°" if result.planar else f"quaternion {np.round(quaternion, 4).tolist()}"
        save_torque_figure(result, plot_path, title=f"{Path(args.config).name}, {where}, t_fin = {result.duration:g} s")
        payload["plot"] = str(plot_path)
    return emit(args, payload, _table)
