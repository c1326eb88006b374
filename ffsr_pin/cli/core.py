"""``ffsr info`` and ``ffsr follow`` (paper sections II–III)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.cli import (
    JOINT_ANGLE_RAD,
    add_attitude_flags,
    add_json_flag,
    emit,
    load_problem,
    output_file,
    refuse_unused,
)
from ffsr_pin.cli.output import FIGURE_SUFFIXES, destination, write_figure
from ffsr_pin.errors import InputValueError

if TYPE_CHECKING:
    from ffsr_pin.follow.results import FollowResult
    from ffsr_pin.problem import Problem


def register(subparsers: argparse._SubParsersAction) -> None:
    info = subparsers.add_parser("info")
    info.add_argument("config", metavar="CONFIG|URDF", help="a configuration file, a URDF, or example-robot-data:NAME")
    info.add_argument("--end-effector", help="end-effector frame when a URDF is given (default: the last frame)")
    info.add_argument(
        "--urdf",
        type=output_file,
        metavar="FILE.urdf",
        help="write the configuration's robot (an arm composed on its base too) as one URDF, mesh paths absolute",
    )
    info.add_argument(
        "--with-target",
        action="store_true",
        help="with --urdf: the stack after a capture, the configuration's target: fixed at the grasp",
    )
    info.add_argument("--force", action="store_true", help="overwrite an existing --urdf file")
    add_json_flag(info)
    info.set_defaults(func=run_info)

    follow = subparsers.add_parser("follow")
    follow.add_argument("config", metavar="CONFIG")
    add_attitude_flags(follow)
    follow.add_argument(
        "--q",
        type=JOINT_ANGLE_RAD,
        nargs="+",
        metavar="Q",
        help="start joint angles [rad]; the state must lie on the path",
    )
    follow.add_argument(
        "--to",
        choices=("end", "start"),
        default="end",
        help="integrate to the path's end (default) or back to its start",
    )
    follow.add_argument(
        "--through-pointing",
        action="store_true",
        help="go on past a pointing limit (pointing:) instead of stopping there: the smallest margins then say by how much the motion breaks each cone",
    )
    follow.add_argument(
        "--plot",
        type=output_file,
        metavar="FILE.png",
        help="angles and rates against time (Fig. 7 planar, Fig. 10(a)-(e) spatial)",
    )
    follow.add_argument("--force", action="store_true", help="overwrite an existing --plot file")
    add_json_flag(follow)
    follow.set_defaults(func=run_follow)


# -- info ---------------------------------------------------------------------------------------------------


def _info_table(payload: dict) -> str:
    lines = [
        f"robot       {payload['source']}",
        f"joints      {payload['dof']} ({', '.join(payload['joints'])})",
        f"system      {'planar (base xy-plane)' if payload['planar'] else 'spatial'}",
        f"total mass  {payload['total_mass']:.4g} kg",
        f"end-effector frame  {payload['end_effector']}",
        f"engine pass {'compiled loop' if payload['engine_pass']['compiled'] else 'Python loop'} ({payload['engine_pass']['reason']})",
        f"manoeuvre ∂h/∂q  {'compiled loop' if payload['momentum_derivatives']['compiled'] else 'Python loop'} ({payload['momentum_derivatives']['reason']})",
        "",
        f"{'body of joint':<22}{'type':<22}{'mass [kg]':>10}   CM in joint frame [m]",
    ]
    for body in payload["bodies"]:
        com = ", ".join(f"{x:.3f}" for x in body["com"])
        lines.append(f"{body['joint']:<22}{body['type']:<22}{body['mass']:>10.4g}   [{com}]")
    return "\n".join(lines)


def run_info(args: argparse.Namespace) -> int:
    from ffsr_pin.model.robot import EXAMPLE_ROBOT_DATA_PREFIX, load_robot

    spec = args.config
    refuse_unused(
        args,
        {"--force": args.force and args.urdf is None, "--with-target": args.with_target and args.urdf is None},
        "without --urdf",
    )
    if spec.startswith(EXAMPLE_ROBOT_DATA_PREFIX) or spec.lower().endswith(".urdf"):
        refuse_unused(args, {"--urdf": args.urdf is not None}, "with a URDF (it is one already); give a configuration")
        robot = (
            load_robot(spec, args.end_effector or "__probe__", load_visuals=False)
            if args.end_effector
            else _load_with_last_frame(spec)
        )
    else:
        refuse_unused(
            args,
            {"--end-effector": args.end_effector is not None},
            "with a configuration (it names robot.end_effector)",
        )
        target = destination(args.urdf, (".urdf",), "--urdf", args.force)
        problem = load_problem(args, check_reach=False)  # a model summary needs no path
        robot = problem.robot
        payload = _summary(robot)
        if target is not None:
            stack = robot if args.with_target else None
            payload["urdf"] = str(_export_urdf(problem.config, target, args.force, stack))
        return emit(args, payload, _info_table)
    return emit(args, _summary(robot), _info_table)


def _summary(robot) -> dict:
    """The model summary, and the paths of the batched engine's Pinocchio pass (:mod:`ffsr_pin.model.pinocchio_pass`)
    and of the manoeuvre's ∂h/∂q (:mod:`ffsr_pin.model.momentum_derivatives`)."""
    from ffsr_pin.model import momentum_derivatives
    from ffsr_pin.model.pinocchio_pass import path_for
    from ffsr_pin.model.robot import robot_summary

    path = path_for(robot.model, robot.ee_frame_id)
    derivatives = momentum_derivatives.path_for(robot.model)
    return {
        **robot_summary(robot),
        "engine_pass": {"compiled": path.compiled, "reason": path.reason},
        "momentum_derivatives": {"compiled": derivatives.compiled, "reason": derivatives.reason},
    }


def _export_urdf(config, target: Path, force: bool, with_target_on=None) -> Path:
    """Write the configuration's robot as one self-contained URDF (:mod:`ffsr_pin.model.export`); with
    ``with_target_on`` (the robot), the stack: its ``target:`` fixed at the grasp (:mod:`ffsr_pin.capture.urdf`)."""
    from ffsr_pin.cli.output import write_bytes
    from ffsr_pin.model.export import self_contained_urdf
    from ffsr_pin.model.robot import resolve_urdf

    if config.arm is not None:
        from ffsr_pin.config.mount import composed_text

        text, package_dirs = composed_text(config)
        urdf_dir = config.folder
    else:
        path, package_dirs = resolve_urdf(config.robot.urdf, config.folder)
        text, urdf_dir = path.read_text(), path.parent
    if with_target_on is not None:
        from ffsr_pin.capture.urdf import with_target

        if config.target is None:
            raise InputValueError(
                f"{config.source} has no target: section; --with-target fixes that target at the grasp"
            )
        text = with_target(text, config.target, with_target_on.end_effector)
    write_bytes(target, self_contained_urdf(text, urdf_dir, package_dirs).encode("utf-8"), force, "--urdf")
    return target


def _load_with_last_frame(spec: str):
    from ffsr_pin.errors import FrameNotFound
    from ffsr_pin.model.robot import load_robot

    try:
        return load_robot(spec, "__no_such_frame__", load_visuals=False)
    except FrameNotFound as missing:
        return load_robot(spec, missing.available[-1], load_visuals=False, relative_to=Path.cwd())


# -- follow -------------------------------------------------------------------------------------------------


def _follow_table(payload: dict) -> str:
    def state(s: dict) -> str:
        extra = f", θ0 = {s['theta0_deg']:.3f}°" if "theta0_deg" in s else ""
        return f"q = {np.round(s['q'], 4).tolist()}, quaternion = {np.round(s['quaternion'], 4).tolist()}{extra}, ee = {np.round(s['ee'], 4).tolist()}"

    stop = payload.get("pointing_stop")
    if payload["admissible"]:
        verdict = "ADMISSIBLE"
    elif stop is not None:
        verdict = f"POINTING LIMIT ({stop['name']})"
    elif payload["reached"]:
        broken = [p["name"] for p in payload.get("pointing", []) if p["min_margin_deg"] < 0.0]
        verdict = (
            f"reached, but outside the pointing limit of {', '.join(broken)}"
            if broken
            else "reached, but inside the margin"
        )
    else:
        verdict = "DYNAMIC SINGULARITY"
    lines = [
        f"result      {verdict}",
        f"measure     {payload['measure']}, margin S0 = {payload['margin']:g}, min |measure| = {payload['min_abs_measure']:.4f}",
        f"stopped at  fraction {payload['stop_fraction']:.4f} of the path ({payload['stop_reason']})",
    ]
    if payload["singular_point"] is not None:
        lines.append(f"singular at {np.round(payload['singular_point'], 4).tolist()} m")
    if stop is not None:
        lines.append(
            f"pointing    {stop['name']} leaves its cone at fraction {stop['fraction']:.4f}, ee = {np.round(stop['ee'], 4).tolist()} m "
            f"(axis {stop['angle_deg']:.2f}° from its direction, limit {stop['limit_deg']:g}°)"
        )
    for p in payload.get("pointing", []):
        lines.append(
            f"pointing    {p['name']}: smallest margin {p['min_margin_deg']:.3f}° at fraction {p['fraction_at_min']:.4f}"
        )
    if payload.get("joint_limit_violation", 0.0) > 0.0:
        lines.append(f"joint limits exceeded by up to {payload['joint_limit_violation']:.4f} rad: not admissible")
    lines += [
        f"start       {state(payload['start'])}",
        f"end         {state(payload['end'])}",
        f"checks      momentum drift {payload['momentum_drift']:.2e} N m s, path error {payload['path_error_max']:.2e} m, "
        f"|quaternion| drift {payload['quaternion_norm_drift']:.2e}",
    ]
    return "\n".join(lines)


def run_follow(args: argparse.Namespace) -> int:
    refuse_unused(args, {"--force": args.force and args.plot is None}, "without --plot")
    plot = destination(args.plot, FIGURE_SUFFIXES, "--plot", args.force)
    problem = load_problem(args)
    refuse_unused(
        args,
        {"--through-pointing": args.through_pointing and not problem.follower.pointing},
        "without pointing: limits in the configuration",
    )
    quaternion = problem.attitude(args.theta0, args.quat)
    if args.q is not None:
        joint_angles = np.array(args.q, dtype=float)
        if joint_angles.size != problem.robot.dof or not np.all(np.isfinite(joint_angles)):
            raise InputValueError(f"--q needs {problem.robot.dof} finite joint angles [rad], got {args.q}")
        fraction = problem.follower.check_on_path(joint_angles, quaternion)
    else:
        fraction = 0.0 if args.to == "end" else 1.0
        joint_angles = problem.start_joint_angles(quaternion, fraction)
    result = problem.follower.follow(
        joint_angles, quaternion, start_fraction=fraction, to=args.to, stop_at_pointing=not args.through_pointing
    )
    if plot is not None:
        write_figure(plot, _follow_figure(problem, result), args.force)
    return emit(args, {**result.to_json(), "path": problem.path.to_json()}, _follow_table)


def _follow_figure(problem: Problem, result: FollowResult):
    """Fig. 7 (planar) or Fig. 10(a)–(e) (spatial) of the run; a singular run is drawn up to just before the
    DS, where the rates are unbounded."""
    import dataclasses

    if result.singular_point is not None and len(result.fractions) > 2:
        cut = slice(0, -1)
        result = dataclasses.replace(
            result,
            fractions=result.fractions[cut],
            times=result.times[cut],
            joint_angles=result.joint_angles[cut],
            quaternions=result.quaternions[cut],
            measures=result.measures[cut],
        )
    if problem.robot.planar:
        from ffsr_pin.plots.planar import time_histories_figure

        return time_histories_figure(problem, result)
    else:
        from ffsr_pin.plots.spatial import motion_figure

        return motion_figure(problem, result, title="angles, rates and the measure along the motion")
