"""``ffsr reorient``: an arm-only manoeuvre that turns the free-floating base to an admissible start of the path.

Tortopidis & Papadopoulos 2007 (reference [5] of the paper); see :mod:`ffsr_pin.manoeuvre.reorient`. Not
modelled: self-collision, contact of the arm with the spacecraft body.

Speed: to the default target of a spatial robot, the manoeuvre is searched while the target's verdict (its accurate
follow and the shells that set the default tolerance) is computed in a forked child, on the core the search leaves
(:func:`reorient_to_default_target`); the search is kept only when the verdict sets the target and tolerance it
assumed, so the answer is the one computed one after the other. The manoeuvre's modules (scipy.integrate with them)
are loaded while the target's pool scans the attitudes, which do not need them.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from ffsr_pin.bounds import positive
from ffsr_pin.cli import (
    ANGLE_DEG,
    EULER_PARAMETER,
    JOINT_ANGLE_RAD,
    OPTION_FLAGS,
    add_json_flag,
    add_output_flags,
    bounded,
    check_sample_memory,
    emit,
    integer_in,
    load_problem,
    refuse_unused,
)
from ffsr_pin.cli.output import FIGURE_SUFFIXES, destination, write_figure, write_text

if TYPE_CHECKING:
    from ffsr_pin.manoeuvre.result import ReorientResult
    from ffsr_pin.problem import Problem

OPTION_FLAGS.setdefault("from_q", "see --from-q")
OPTION_FLAGS.setdefault("tolerance", "see --tolerance-deg")
OPTION_FLAGS.setdefault("target", "set it with --to-theta0 DEG or --to-quat E1 E2 E3 N")
OPTION_FLAGS.setdefault("from", "set it with --from-theta0 DEG or --from-quat E1 E2 E3 N")
OPTION_FLAGS.setdefault("limits", "see --max-rate, --max-torque and --duration")
OPTION_FLAGS.setdefault("objective", "see --objective")


def add_reorient_flags(parser: argparse.ArgumentParser, start_required: bool = False) -> None:
    """CONFIG and the manoeuvre's flags (start, target, tolerance, limits, duration, samples), shared with ``ffsr mission``
    (``start_required``: one of --from-theta0 / --from-quat must be given)."""
    parser.add_argument("config", metavar="CONFIG")
    start = parser.add_mutually_exclusive_group(required=start_required)
    start.add_argument(
        "--from-theta0",
        type=ANGLE_DEG,
        metavar="DEG",
        help="current base angle θ0 [deg] (planar; default: the configuration's initial)",
    )
    start.add_argument(
        "--from-quat",
        type=EULER_PARAMETER,
        nargs=4,
        metavar=("E1", "E2", "E3", "N"),
        help="current attitude, Euler parameters, scalar last",
    )
    parser.add_argument(
        "--from-q",
        type=JOINT_ANGLE_RAD,
        nargs="+",
        metavar="Q",
        help="current joint angles [rad] (default: the configured branch at the path start)",
    )
    target = parser.add_mutually_exclusive_group()
    target.add_argument(
        "--to-theta0",
        type=ANGLE_DEG,
        metavar="DEG",
        help="target base angle θ0 [deg] (default: the plan's recommended start)",
    )
    target.add_argument(
        "--to-quat",
        type=EULER_PARAMETER,
        nargs=4,
        metavar=("E1", "E2", "E3", "N"),
        help="target attitude (default: the plan's recommended start)",
    )
    parser.add_argument(
        "--tolerance-deg",
        type=bounded(positive("an attitude tolerance in degrees")),
        metavar="D",
        help="how close the end attitude must come to the target [deg] (default: a tenth of the recommended start's robustness radius, at most 1)",
    )
    parser.add_argument(
        "--max-rate",
        type=bounded(positive("a joint-rate bound in rad/s")),
        metavar="RAD_S",
        help="bound on every |q̇_i| [rad/s], in place of the URDF's <limit velocity>; sets the duration",
    )
    parser.add_argument(
        "--max-torque",
        type=bounded(positive("a joint-torque bound in N m")),
        metavar="NM",
        help="bound on every |τ_i| [N m], in place of the URDF's <limit effort>; sets the duration",
    )
    parser.add_argument(
        "--duration",
        type=bounded(positive("a duration in seconds")),
        metavar="S",
        help="manoeuvre duration [s] (default: the shortest within the flags' limits, else the path's duration, lengthened where a URDF limit needs it)",
    )
    parser.add_argument(
        "--samples",
        type=integer_in(3, None, "a number of time samples"),
        help="time samples of the trajectory (default 801)",
    )
    parser.add_argument(
        "--objective",
        choices=("travel", "torque"),
        help="among the manoeuvres that reach the target, the one of least joint travel Σ∫|q̇| dt (travel, the default) "
        "or of least Σ∫τ² dt (torque)",
    )


def flag_arguments(args: argparse.Namespace) -> dict:
    """The keyword arguments of :func:`~ffsr_pin.manoeuvre.reorient.reorient_problem` that :func:`add_reorient_flags`'
    flags give (all but the default target)."""
    return dict(
        from_theta0_deg=args.from_theta0,
        from_quaternion=args.from_quat,
        from_q=args.from_q,
        to_theta0_deg=args.to_theta0,
        to_quaternion=args.to_quat,
        tolerance_deg=args.tolerance_deg,
        max_rate=args.max_rate,
        max_torque=args.max_torque,
        duration=args.duration,
        objective=args.objective,
    )


def to_default_target(args: argparse.Namespace) -> bool:
    """Neither ``--to-theta0`` nor ``--to-quat``: the manoeuvre turns the base to the plan's recommended start."""
    return args.to_theta0 is None and args.to_quat is None


def reorient_arguments(args: argparse.Namespace, problem: Problem) -> dict:
    """:func:`flag_arguments` and, without ``--to-theta0`` or ``--to-quat``, the plan's recommended start (the default
    target)."""
    recommended = None
    if to_default_target(args):
        from ffsr_pin.planners.default_target import recommended_start

        recommended = recommended_start(problem)
    return dict(recommended=recommended, **flag_arguments(args))


class _Superseded(Exception):
    """Stops a manoeuvre searched towards a target ahead of its verdict once the verdict sets another one."""


class HeldProgress:
    """The progress lines of a manoeuvre searched ahead of its target's verdict
    (:class:`~ffsr_pin.planners.default_target.StartAhead`): held until the verdict is in, then printed if the
    search is kept (``holds(final)``), else dropped, and the search stopped at its next line (:class:`_Superseded`)."""

    def __init__(self, progress: Callable[[str], None] | None, ahead, holds: Callable[[object], bool]) -> None:
        self.progress, self.ahead, self.holds = progress, ahead, holds
        self.lines: list[str] = []
        self.kept: bool | None = None

    def settle(self) -> bool:
        """Whether the search is kept (waiting for the verdict if it is not in yet); its lines are printed if so."""
        if self.kept is None:
            self.kept = bool(self.holds(self.ahead.result()))
            if self.kept:
                for line in self.lines:
                    self(line)
            self.lines = []
        return self.kept

    def __call__(self, line: str) -> None:
        if self.kept is None and self.ahead.ready() and not self.settle():
            raise _Superseded
        if self.kept is None:
            self.lines.append(line)
        elif self.kept and self.progress is not None:
            self.progress(line)


def _import_the_manoeuvre() -> None:
    """The manoeuvre's modules (and scipy.integrate, scipy.optimize and scipy.special with them: about 0.5 s), loaded
    in a thread while the default target's pool scans the attitudes and its pattern search waits on the pool."""
    import ffsr_pin.manoeuvre.reorient  # noqa: F401


def reorient_to_default_target(
    problem: Problem, options: dict, samples: int | None, progress: Callable[[str], None] | None
) -> ReorientResult:
    """:func:`~ffsr_pin.manoeuvre.reorient.reorient_problem` to the plan's recommended start, the manoeuvre's search
    overlapped with the target's verdict: :class:`~ffsr_pin.planners.default_target.StartAhead` gives the attitude
    once the robust start's pattern search has found it and judges it in a forked child (its accurate follow and
    the shells that set the default tolerance, about 0.25 s for Example 2) while this process searches the
    manoeuvre to it. Kept when the verdict sets the same target and tolerance
    (:func:`~ffsr_pin.manoeuvre.reorient.same_target`): the manoeuvre (or the error) is then the one computed after
    the verdict; otherwise it is searched again after the verdict, as it was before."""
    from ffsr_pin.errors import FfsrError
    from ffsr_pin.planners.default_target import StartAhead

    with StartAhead(problem, meanwhile=_import_the_manoeuvre) as ahead:
        from ffsr_pin.manoeuvre.reorient import reorient_problem, same_target

        guess = ahead.guess
        if guess is not None:
            held = HeldProgress(
                progress, ahead, lambda final: same_target(problem, guess, final, options["tolerance_deg"])
            )
            try:
                result = reorient_problem(problem, samples=samples, progress=held, recommended=guess, **options)
            except _Superseded:
                pass
            except FfsrError:
                if held.settle():
                    raise
            else:
                if held.settle():
                    return result
        final = ahead.result()
    return reorient_problem(problem, samples=samples, progress=progress, recommended=final, **options)


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "reorient",
        description="Plan an arm-only manoeuvre (Tortopidis & Papadopoulos 2007) from the current state to the path's start state "
        "(at rest when h_CM = 0), on the configured branch, at the plan's recommended attitude (or --to-theta0 / --to-quat). Not modelled: self-collision, "
        "contact of the arm with the spacecraft body.",
    )
    add_reorient_flags(parser)
    add_output_flags(
        parser,
        csv="write the trajectory with the columns of `ffsr torques --csv`",
        plot="joint angles, base attitude, rates and torques against time",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress lines on stderr")
    add_json_flag(parser)
    parser.set_defaults(func=run_reorient)


def vector_text(values, digits: int = 4) -> str:
    """A vector as ``[x, y, ...]`` with ``digits`` decimals (the manoeuvres' tables)."""
    return "[" + ", ".join(f"{x:.{digits}f}" for x in values) + "]"


def attitude_text(state: dict) -> str:
    """A state's attitude in a table: θ0 [deg] when planar, else its quaternion."""
    return (
        f"θ0 = {state['theta0_deg']:.4f}°"
        if "theta0_deg" in state
        else f"quaternion {vector_text(state['quaternion'])}"
    )


def _lengthened(limits: dict) -> str:
    return " (lengthened to meet the URDF's limits)" if limits.get("duration_from") == "urdf" else ""


def _table(payload: dict) -> str:
    from ffsr_pin.cli.limits import describe_limits

    then = payload["then"]
    verdict = (
        "ADMISSIBLE" if then["admissible"] else ("REACHED, INSIDE THE MARGIN" if then["reached"] else "NOT ADMISSIBLE")
    )
    lines = [
        f"from        {attitude_text(payload['from'])}, q = {vector_text(payload['from']['q'])} rad",
        f"target      {attitude_text(payload['target'])}, tolerance {payload['target']['tolerance_deg']:g}° (a turn of {payload['turn_deg']:.2f}°)",
        f"end         {attitude_text(payload['end'])}, q = {vector_text(payload['end']['q'])} rad, ee = {vector_text(payload['end']['ee'])} m",
        f"error       {payload['attitude_error_deg']:.3g}° from the target",
        f"manoeuvre   {payload['duration']:.6g} s{_lengthened(payload['limits'])}, {payload['coefficients']} coefficients ({payload['coefficients_per_joint']} per joint), "
        f"max |q̇| {vector_text(payload['max_abs_joint_rate'])} rad/s, max |τ| {vector_text(payload['max_abs_torque'], 3)} N m",
        f"limits      {describe_limits(payload['limits'])}",
        f"checks      joint-limit violation {payload['joint_limit_violation']:.3g} rad, momentum drift {payload['momentum_drift']:.2e} N m s, "
        f"base wrench {payload['base_wrench_max']:.2e} (N, N m)",
        *[
            f"pointing    {p['name']}: smallest margin {p['min_margin_deg']:.3f}° at {p['fraction_at_min']:.4f} of the manoeuvre"
            for p in payload.get("pointing", [])
        ],
        f"then        {verdict}: min |measure| {then['min_abs_measure']:.4f} ({then['measure']}, margin {then['margin']:g}), "
        f"stopped at fraction {then['stop_fraction']:.4f} ({then['stop_reason']})",
        "not modelled: self-collision, contact of the arm with the spacecraft body",
    ]
    for key in ("plot", "csv"):
        if key in payload:
            lines.append(f"{key:<12}{payload[key]}")
    return "\n".join(lines)


def print_progress(line: str) -> None:
    """A manoeuvre search's progress line on stderr."""
    sys.stderr.write(f"ffsr reorient: {line}\n")
    sys.stderr.flush()


def run_reorient(args: argparse.Namespace) -> int:
    from ffsr_pin.bounds import TORQUE_BYTES_PER_SAMPLE

    refuse_unused(
        args, {"--force": args.force and args.plot is None and args.csv is None}, "here (--force needs --plot or --csv)"
    )
    samples = args.samples  # None: the manoeuvre's default (801, which fits; its module loads scipy.integrate)
    if samples is not None:
        check_sample_memory(samples, TORQUE_BYTES_PER_SAMPLE, "--samples")
    plot_path = destination(args.plot, FIGURE_SUFFIXES, "--plot", args.force)
    csv_path = destination(args.csv, (".csv",), "--csv", args.force)
    problem = load_problem(args)
    progress = None if args.no_progress else print_progress
    if to_default_target(args):
        result = reorient_to_default_target(problem, flag_arguments(args), samples, progress)
    else:
        from ffsr_pin.manoeuvre.reorient import reorient_problem

        result = reorient_problem(problem, samples=samples, progress=progress, recommended=None, **flag_arguments(args))
    payload = {**result.to_json(), "path": problem.path.to_json()}
    write_timeline(args, payload, result, csv_path, plot_path, reorient_figure)
    return emit(args, payload, _table)


def write_timeline(
    args: argparse.Namespace, payload: dict, result, csv_path: Path | None, plot_path: Path | None, figure
) -> None:
    """Write a manoeuvre's ``--csv`` (``result.write_csv``) and ``--plot`` (``figure(result, config name)``)
    atomically, naming each file written in ``payload`` (reorient and mission alike)."""
    if csv_path is not None:
        write_text(csv_path, result.write_csv, args.force, "--csv")
        payload["csv"] = str(csv_path)
    if plot_path is not None:
        from ffsr_pin.plots import plain

        write_figure(plot_path, figure(result, plain(Path(args.config).name)), args.force, dpi=110)  # drawn as written
        payload["plot"] = str(plot_path)


def reorient_figure(result, name: str):
    """``ffsr torques``' figure of the manoeuvre (attitude and joint angles, rates, torques); for a spatial base
    also the angle to the target."""
    from ffsr_pin.model import attitude as att
    from ffsr_pin.plots.dynamics import torque_figure

    where = "θ0" if result.planar else "attitude"
    figure = torque_figure(
        result,
        title=f"{name}: arm-only reorientation, {where} turned {result.turn_deg:.1f}° in {result.duration:.4g} s",
    )
    if not result.planar:
        angle = [att.same_attitude_distance(q, result.target_quaternion) for q in result.trajectory.quaternions]
        axis = figure.axes[0]
        axis.plot(result.trajectory.times, angle, "k:", label="angle to target")
        axis.legend(loc="best", fontsize=8, ncol=2)
    return figure
