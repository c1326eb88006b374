"""What the subcommands share to read their arguments: argparse types within :mod:`ffsr_pin.bounds`' ranges,
the common flags (attitude, ``--json``, output files and ``--force``), the refusal of flags a run would ignore,
and the :class:`~ffsr_pin.problem.Problem` of the CONFIG argument.

Standard library only at the top: every subcommand's parser is built from these, and building a parser must
not load numpy or Pinocchio (see :mod:`ffsr_pin.cli.commands`).
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ffsr_pin import bounds
from ffsr_pin.bounds import Bounds
from ffsr_pin.errors import FfsrError
from ffsr_pin.quoting import quoted


def load_problem(args: argparse.Namespace, check_reach: bool = True, **kwargs):
    """The :class:`~ffsr_pin.problem.Problem` of the command's CONFIG argument; unless ``check_reach`` is
    False, a path that leaves the arm's reach at every attitude is refused, with one answer for every command."""
    from ffsr_pin.config import load_config
    from ffsr_pin.problem import Problem

    return Problem.from_config(load_config(args.config), check_reach=check_reach, **kwargs)


def _argument_type(bounds: Bounds, parse: Callable[[str], Any]) -> Callable[[str], Any]:
    """An argparse ``type``: the text parsed by ``parse``, within ``bounds`` (the API checks the same)."""

    def convert(text: str):
        try:
            value = parse(text)
        except ValueError:
            value = text
        try:
            return bounds.check(value, typed=text)
        except FfsrError as error:
            raise argparse.ArgumentTypeError(str(error)) from None

    return convert


def integer_in(low: int, high: int | None, what: str) -> Callable[[str], int]:
    """An argparse ``type``: an integer in [low, high] (``high`` None: no upper bound)."""
    return _argument_type(Bounds(low, high, what, integer=True), int)


def finite_float(low: float, high: float, what: str) -> Callable[[str], float]:
    """An argparse ``type``: a finite number in [low, high]."""
    return _argument_type(Bounds(low, high, what), float)


def bounded(bounds: Bounds) -> Callable[[str], int | float]:
    """An argparse ``type`` for one of :mod:`ffsr_pin.bounds`' ranges."""
    return _argument_type(bounds, int if bounds.integer else float)


ANGLE_DEG = bounded(bounds.ANGLE_DEG)
EULER_PARAMETER = bounded(bounds.EULER_PARAMETER)
JOINT_ANGLE_RAD = bounded(bounds.JOINT_ANGLE_RAD)
PORT = integer_in(0, 65535, "a TCP port; 0 picks a free one")


def workers_type(text: str) -> int:
    """``--workers``: 0 (every core) to the cores of this machine."""
    from ffsr_pin.processes import available_cores

    return integer_in(0, available_cores(), "0 uses every core; more processes than cores only cost memory")(text)


def output_file(text: str) -> Path:
    """An argparse ``type`` for an output file (``--plot``, ``--csv``, ``--html``, ``--db``): a non-empty name."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"must be a file name, got {quoted(text)}")
    if text.endswith(("/", os.sep)) and Path(text).name not in ("", ".."):
        # Path() would drop the separator, and a suffix would then name a file beside the folder
        raise argparse.ArgumentTypeError(f"must be a file name, not a folder, got {quoted(text)}")
    return Path(text)


def add_attitude_flags(parser: argparse.ArgumentParser) -> None:
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--theta0", type=ANGLE_DEG, metavar="DEG", help="initial base angle θ0 [deg] (planar systems)")
    group.add_argument(
        "--quat",
        type=EULER_PARAMETER,
        nargs=4,
        metavar=("E1", "E2", "E3", "N"),
        help="initial attitude, Euler parameters, scalar last",
    )


def add_json_flag(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of a table")


def add_output_flags(parser: argparse.ArgumentParser, **outputs: str) -> None:
    """``--NAME FILE`` for each output (``name=help``) and the ``--force`` that lets them overwrite a file."""
    for name, help_text in outputs.items():
        metavar = "FILE.png" if name == "plot" else f"FILE.{name}"
        parser.add_argument(f"--{name}", type=output_file, metavar=metavar, help=help_text)
    names = " / ".join(f"--{name}" for name in outputs)
    parser.add_argument("--force", action="store_true", help=f"overwrite an existing {names} file")


def refuse_unused(args: argparse.Namespace, unused: dict[str, bool], why: str) -> None:
    """Refuse flags that were given but that this run would ignore (``unused`` maps flag -> given?)."""
    given = [flag for flag, is_given in unused.items() if is_given]
    if given:
        from ffsr_pin.errors import InputValueError

        raise InputValueError(
            f"{', '.join(given)} {'is' if len(given) == 1 else 'are'} not used {why}; remove {'it' if len(given) == 1 else 'them'}"
        )
