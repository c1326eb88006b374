"""The subcommands of ``ffsr``, and its parser, which loads a subcommand's module only when that command runs.

:data:`COMMANDS` names each subcommand, the module of this package that registers it (its ``register``
function adds the command's parser and sets ``func``) and the line ``ffsr --help`` shows for it. The parser
lists every command from this table alone; the module of a command, and whatever that module imports (numpy,
Pinocchio, scipy, cma, Dask, matplotlib), loads when that command is parsed: ``ffsr info`` does not pay for
the search's or the campaign's imports, and ``ffsr --help`` imports none of them.

A new subcommand is one entry here plus its module's ``register`` (``tests/test_cli_commands.py`` checks that
the two agree). A module of this package that is neither in the table nor in :data:`HELPERS` is imported at once
and registered as argparse would, so a command whose entry is missing still works (without the lazy import).
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import re
import sys
from typing import NamedTuple, NoReturn

from ffsr_pin.quoting import shortened


class Command(NamedTuple):
    module: str
    """the module of :mod:`ffsr_pin.cli` whose ``register`` adds the command"""
    help: str
    """its line in ``ffsr --help``"""


COMMANDS: dict[str, Command] = {
    "campaign": Command(
        "campaign",
        "many scans (paths × margins × momenta × robots) on Dask, results and each case's robustness radius in SQLite",
    ),
    "capture": Command(
        "capture", "capture a tumbling target: the window of capture times, the approach, the grasp, the braking"
    ),
    "examples": Command("examples", "write the example configurations and robots into a folder"),
    "info": Command("core", "model summary: bodies, masses, joints, end-effector, planar?"),
    "follow": Command("core", "integrate eqs (8)-(9) along the path and report any DS"),
    "mission": Command(
        "mission",
        "the reorientation of the base (ffsr reorient) then the path from the state it reaches, as one trajectory",
    ),
    "plan": Command("plan", "the paper's method: tangencies and admissible initial attitudes"),
    "reorient": Command(
        "reorient", "arm-only manoeuvre that turns the base to an admissible start of the path (ref. [5])"
    ),
    "report": Command(
        "report", "one self-contained HTML page: robot, verdict, recommended start, motion, torques, animation"
    ),
    "scan": Command("scan", "every initial attitude on a grid: admissible or not"),
    "search": Command("search", "search a path from A to B that is admissible from a start"),
    "torques": Command("torques", "joint torques along the motion (eq 3) and their forward-dynamics replay"),
    "viz": Command("viz", "meshcat scene and animation of the motion (HTML page or live viewer)"),
    "workspace": Command("workspace", "PIW / PDW: end-effector radii where a DS can or cannot occur"),
}


HELPERS = frozenset({"arguments", "commands", "exits", "limits", "output", "printing"})
"""The modules of this package that register no command."""


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("allow_abbrev", False)  # `torques --q` must not silently mean --quat
        super().__init__(*args, **kwargs)

    def _print_message(self, message: str, file=None) -> None:  # argparse ignores a failed write (--help > /dev/full)
        if message:
            (file or sys.stderr).write(message)

    def error(self, message: str) -> NoReturn:  # argparse's usage errors also exit with status 2, on one line
        command = f"ffsr {self.prog.split()[-1]}" if " " in self.prog else "ffsr"
        message = re.sub(r"\S{200,}", lambda m: shortened(m.group(0)), message)  # echoed values, cut
        message = re.sub(r"^argument ([^:]+): must ", r"\1 must ", message)  # our types' messages read as a sentence
        self.exit(2, f"ffsr: error: {shortened(message, 400)} (see {command} --help)\n")


class _LazyCommands(argparse._SubParsersAction):
    """argparse's subcommands, each a placeholder parser until it is chosen: then its module is imported and
    its ``register`` replaces the placeholders of that module's commands by their real parsers."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._placeholders: set[str] = set()
        for name, command in COMMANDS.items():
            super().add_parser(name, help=command.help)
            self._placeholders.add(name)
        listed = HELPERS | {command.module for command in COMMANDS.values()}
        for module in pkgutil.iter_modules(importlib.import_module(__package__).__path__):
            if module.name not in listed:  # not in the table (yet): registered now, as argparse would
                getattr(importlib.import_module(f"{__package__}.{module.name}"), "register", lambda _: None)(self)

    def add_parser(self, name: str, **kwargs) -> argparse.ArgumentParser:
        """The real parser of ``name`` in its placeholder's place (its ``--help`` line is the table's)."""
        if name not in self._placeholders:
            if name in self._name_parser_map:
                raise ValueError(f"ffsr {name} is registered twice")
            return super().add_parser(name, **kwargs)  # a command missing from the table
        kwargs.pop("help", None)  # the listing shows the table's line
        kwargs.setdefault("prog", f"{self._prog_prefix} {name}")
        kwargs.pop("help", None)  # the --help line is the table's (COMMANDS)
        parser = self._parser_class(**kwargs)
        self._name_parser_map[name] = parser  # same key: the order of the choices stays the table's
        self._placeholders.discard(name)
        return parser

    def load(self, name: str) -> None:
        """Import the module of command ``name`` and register its commands."""
        if name in self._placeholders:
            importlib.import_module(f"{__package__}.{COMMANDS[name].module}").register(self)

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        self.load(values[0])
        super().__call__(parser, namespace, values, option_string)


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``ffsr``: every command listed, none of their modules imported yet."""
    from ffsr_pin import __version__

    parser = _Parser(
        prog="ffsr", description="Path planning for free-floating space robots avoiding dynamic singularities."
    )
    parser.add_argument("--version", action="version", version=f"ffsr_pin {__version__}")
    parser.add_subparsers(dest="command", required=True, parser_class=_Parser, action=_LazyCommands)
    return parser


def subcommand_parser(parser: argparse.ArgumentParser, name: str) -> argparse.ArgumentParser:
    """The (real) parser of subcommand ``name`` of the parser :func:`build_parser` made."""
    commands = next(a for a in parser._actions if isinstance(a, _LazyCommands))
    commands.load(name)
    return commands.choices[name]
