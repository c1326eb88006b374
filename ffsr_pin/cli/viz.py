"""``ffsr viz``: the motion in meshcat, as a self-contained HTML page or in a live viewer (section V, Figs. 5–8)."""

from __future__ import annotations

import argparse
import signal
import sys
import time
from functools import partial
from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.bounds import PLAYBACK_S
from ffsr_pin.cli import (
    ANGLE_DEG,
    EULER_PARAMETER,
    PORT,
    add_attitude_flags,
    add_json_flag,
    bounded,
    emit,
    load_problem,
    output_file,
    refuse_unused,
)
from ffsr_pin.cli.output import destination, write_bytes
from ffsr_pin.errors import InputValueError

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem


def register(subparsers: argparse._SubParsersAction) -> None:
    viz = subparsers.add_parser("viz")
    viz.add_argument("config", metavar="CONFIG")
    add_attitude_flags(viz)
    compare = viz.add_mutually_exclusive_group()
    compare.add_argument(
        "--compare-theta0", type=ANGLE_DEG, metavar="DEG", help="also show the run from this θ0 [deg] (planar systems)"
    )
    compare.add_argument(
        "--compare-quat",
        type=EULER_PARAMETER,
        nargs=4,
        metavar=("E1", "E2", "E3", "N"),
        help="also show the run from this attitude",
    )
    viz.add_argument(
        "--layout", choices=("side-by-side", "sequence"), help="how two runs are shown (default side-by-side)"
    )
    viz.add_argument(
        "--playback",
        type=bounded(PLAYBACK_S),
        default=6.0,
        metavar="SECONDS",
        help="the motion plays in this many seconds (default 6)",
    )
    viz.add_argument("--html", type=output_file, metavar="FILE", help="write one self-contained HTML page")
    viz.add_argument("--force", action="store_true", help="overwrite an existing --html file")
    viz.add_argument("--serve", action="store_true", help="run the live viewer on 127.0.0.1 until Ctrl-C")
    viz.add_argument("--port", type=PORT, help="web port of the live viewer (default 7000; 0 = any free port)")
    add_json_flag(viz)
    viz.set_defaults(func=run_viz)


def _run(problem: Problem, theta0: float | None, quaternion: list[float] | None, label_prefix: str):
    from ffsr_pin.viz import Run

    attitude = problem.attitude(theta0, quaternion)
    result = problem.follower.follow(problem.start_joint_angles(attitude), attitude)
    label = f"θ0 = {theta0:g}°" if theta0 is not None else f"ε = {np.round(attitude, 4).tolist()}"
    return Run(f"{label_prefix}{label}", result)


def _table(payload: dict, dimension: int = 3) -> str:
    """The runs, each DS point in the task's ``dimension`` coordinates (x, y for a planar robot)."""
    lines = []
    for run in payload["scene"]["runs"]:
        outcome = (
            "reaches B"
            if run["reached"]
            else f"meets a DS at {np.round(run['singular_point'][:dimension], 4).tolist()} m"
        )
        lines.append(
            f"run         {run['label']}: {outcome}; motion {run['motion_s']:.4g} s plays in {run['plays_for_s']:.3g} s"
        )
    if payload.get("url"):
        lines.append(f"viewer      {payload['url']} (Ctrl-C to stop)")
    return "\n".join(lines)


def run_viz(args: argparse.Namespace) -> int:
    from ffsr_pin.processes import signal_handled
    from ffsr_pin.viz import LoopbackServer, build_scene, scene_html

    if not args.html and not args.serve:
        raise InputValueError(
            "ffsr viz needs --html FILE (a self-contained page) or --serve (the live viewer), or both"
        )
    compare = args.compare_theta0 is not None or args.compare_quat is not None
    refuse_unused(
        args,
        {
            "--port": args.port is not None and not args.serve,
            "--force": args.force and not args.html,
            "--layout": args.layout is not None and not compare,
        },
        "here (--port needs --serve, --force needs --html, --layout needs --compare-theta0 or --compare-quat)",
    )
    args.layout = args.layout or "side-by-side"
    args.port = 7000 if args.port is None else args.port
    html_path = destination(args.html, (".html", ".htm"), "--html", args.force)
    problem = load_problem(args, load_visuals=True)
    runs = [_run(problem, args.theta0, args.quat, "")]
    if args.compare_theta0 is not None or args.compare_quat is not None:
        runs.append(_run(problem, args.compare_theta0, args.compare_quat, "compare: "))
    payload: dict = {"config": str(args.config), "path": problem.path.to_json()}
    table = partial(_table, dimension=problem.robot.task_dimension)

    if args.html:
        html, info = scene_html(problem.robot, problem.path, runs, layout=args.layout, playback=args.playback)
        payload["html_bytes"] = write_bytes(html_path, html.encode("utf-8"), args.force, "--html")
        payload["html"] = str(html_path)
        payload["scene"] = info.to_json()
    if not args.serve:
        return emit(args, payload, table)

    # SIGINT, SIGTERM and SIGHUP arrive as KeyboardInterrupt (see processes.stop_on_signals), and the context
    # manager stops the server. Ctrl-C is how the viewer is meant to end (status 0); SIGTERM and SIGHUP stop
    # the command as they stop every other (143, 129), so they go on to main.
    with LoopbackServer(web_port=args.port) as server:
        info = build_scene(
            server.visualizer, problem.robot, problem.path, runs, layout=args.layout, playback=args.playback
        )
        payload.update(url=server.web_url, server_pid=server.pid, scene=info.to_json())
        emit(args, payload, table)
        sys.stdout.flush()
        try:
            while server.alive():
                time.sleep(0.2)
        except KeyboardInterrupt as interrupt:
            if getattr(interrupt, "signum", signal.SIGINT) != signal.SIGINT:
                raise
            signal_handled()  # the viewer's end: nothing left for the program to raise
            return 0
        from ffsr_pin.viz import ViewerError

        raise ViewerError(f"the meshcat server (pid {server.pid}) stopped unexpectedly")
