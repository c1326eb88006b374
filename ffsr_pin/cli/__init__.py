"""The ``ffsr`` command. Each subcommand lives in a module of this package that defines ``register``.

A user error (:class:`~ffsr_pin.errors.FfsrError`) prints one line, ``ffsr: error: ...``, and exits with
status 2; ``--json`` prints one JSON object on stdout.
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import pkgutil
import sys
import warnings
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..errors import FfsrError, ConfigError


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        value = float(value)
        return value if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def emit(args: argparse.Namespace, payload: dict, table: Callable[[dict], str]) -> int:
    """Print ``payload`` as JSON with --json, else as the readable ``table``."""
    if getattr(args, "json", False):
        print(json.dumps(_jsonable(payload), indent=2))
    else:
        print(table(payload))
    return 0


def load_problem(args: argparse.Namespace, **kwargs):
    """The :class:`~ffsr_pin.problem.Problem` of the command's CONFIG argument."""
    from ..config import load_config
    from ..problem import Problem

    return Problem.from_config(load_config(args.config), **kwargs)


def add_attitude_flags(parser: argparse.ArgumentParser) -> None:
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--theta0", type=float, metavar="DEG", help="initial base angle θ0 [deg] (planar systems)")
    group.add_argument("--quat", type=float, nargs=4, metavar=("E1", "E2", "E3", "N"), help="initial attitude, Euler parameters, scalar last")


def add_json_flag(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of a table")


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("allow_abbrev", False)  # `torques --q` must not silently mean --quat
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> None:  # argparse's usage errors also exit with status 2, on one line
        command = f"ffsr {self.prog.split()[-1]}" if " " in self.prog else "ffsr"
        self.exit(2, f"ffsr: error: {message} (see {command} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__

    parser = _Parser(prog="ffsr", description="Path planning for free-floating space robots avoiding dynamic singularities.")
    parser.add_argument("--version", action="version", version=f"ffsr_pin {__version__}")
    subparsers = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for module_info in sorted(pkgutil.iter_modules([str(Path(__file__).parent)]), key=lambda m: m.name):
        module = importlib.import_module(f"{__name__}.{module_info.name}")
        if hasattr(module, "register"):
            module.register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    warnings.filterwarnings("ignore", category=DeprecationWarning)
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", UserWarning)
            status = args.func(args)
        for warning in caught:
            if issubclass(warning.category, UserWarning):
                print(f"ffsr: warning: {warning.message}", file=sys.stderr)
        return int(status or 0)
    except FfsrError as error:
        print(f"ffsr: error: {error}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. `ffsr ... | head`: the reader left; not an error of ours
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print("ffsr: interrupted", file=sys.stderr)
        return 130
    except (FileNotFoundError, IsADirectoryError, PermissionError) as error:
        print(f"ffsr: error: {error.strerror}: {error.filename}", file=sys.stderr)
        return 2


__all__ = ["main", "emit", "load_problem", "add_attitude_flags", "add_json_flag", "ConfigError"]
