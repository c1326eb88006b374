"""``ffsr examples DIR``: the example configurations and the paper's robots, written into a folder of your own.

The package ships the checkout's ``configs/`` and ``robots/`` as data (``ffsr_pin/examples/``), so an installed
wheel has them too. In the checkout the two folders sit side by side and a configuration names its robot
``../robots/NAME.urdf``; in DIR the configurations sit at the top and the robots in ``DIR/robots/``, so each
configuration is written with ``robots/NAME.urdf`` instead (a robot from example-robot-data needs nothing). Then
``ffsr plan DIR/example1.yaml`` works from any folder, and ``configuration: example2.yaml`` of the campaign file
still names its neighbour.

A DIR that exists and holds anything is refused unless ``--force``, which replaces the example files of the same
names and leaves every other file alone. Each file is written atomically (:mod:`ffsr_pin.cli.output`).
"""

from __future__ import annotations

import argparse
import re
from importlib.resources import files
from pathlib import Path
from typing import TYPE_CHECKING

from ffsr_pin.cli import add_json_flag, emit
from ffsr_pin.cli.output import write_bytes
from ffsr_pin.errors import FfsrError, InputValueError
from ffsr_pin.quoting import quoted, shortened

if TYPE_CHECKING:
    from importlib.abc import Traversable

ROBOTS = "robots"
"""The sub-folder of DIR that holds the URDFs."""

_ROBOT_REFERENCE = re.compile(rb"""^(\s*urdf:\s*["']?)\.\./robots/""", re.MULTILINE)


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "examples", help="write the example configurations and robots into a folder, to run them from anywhere"
    )
    parser.add_argument("folder", metavar="DIR", type=_folder, help="a new or empty folder")
    parser.add_argument("--force", action="store_true", help="write into a folder that is not empty")
    add_json_flag(parser)
    parser.set_defaults(func=run_examples)


def _folder(text: str) -> Path:
    """An argparse ``type`` for DIR: a non-empty name."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"must be a folder name, got {quoted(text)}")
    return Path(text)


def example_files() -> tuple[list[Traversable], list[Traversable]]:
    """The shipped configurations (``*.yaml``) and robots (``*.urdf``), each sorted by name."""
    shipped = files("ffsr_pin").joinpath("examples")

    def listed(folder: str, suffix: str) -> list[Traversable]:
        entry = shipped.joinpath(folder)
        found = [f for f in entry.iterdir() if f.name.endswith(suffix)] if entry.is_dir() else []
        return sorted(found, key=lambda f: f.name)

    configurations, robots = listed("configs", ".yaml"), listed(ROBOTS, ".urdf")
    if not configurations or not robots:
        raise FfsrError(f"this installation of ffsr_pin has no example files in {shipped}; reinstall the package")
    return configurations, robots


def relocated(configuration: bytes) -> bytes:
    """A configuration's text with ``urdf: ../robots/NAME`` as ``urdf: robots/NAME`` (DIR's layout)."""
    return _ROBOT_REFERENCE.sub(rb"\1robots/", configuration)


def _prepare(folder: Path, force: bool) -> None:
    """Refuse a DIR that cannot take the examples, and make DIR and DIR/robots."""
    name = shortened(str(folder))
    if folder.exists() and not folder.is_dir():
        raise InputValueError(f"DIR {name} is a file; give a new or empty folder")
    if folder.is_dir():
        if not force and any(folder.iterdir()):
            raise InputValueError(
                f"DIR {name} is not empty; give a new or empty folder, or add --force to replace its example files"
            )
    elif not folder.parent.is_dir():
        raise InputValueError(f"DIR {name}: the folder {shortened(str(folder.parent))} does not exist; create it first")
    folder.mkdir(exist_ok=True)
    robots = folder / ROBOTS
    if robots.exists() and not robots.is_dir():
        raise InputValueError(f"{shortened(str(robots))} is a file; remove it, or give another DIR")
    robots.mkdir(exist_ok=True)


def write_examples(folder: Path, force: bool = False) -> dict:
    """Write every example configuration into ``folder`` and every robot into ``folder/robots``."""
    configurations, robots = example_files()
    _prepare(folder, force)
    for configuration in configurations:
        write_bytes(folder / configuration.name, relocated(configuration.read_bytes()), force, "DIR")
    for robot in robots:
        write_bytes(folder / ROBOTS / robot.name, robot.read_bytes(), force, "DIR")
    return {
        "folder": str(folder),
        "configurations": [c.name for c in configurations],
        "robots": [f"{ROBOTS}/{r.name}" for r in robots],
        "next": f"ffsr plan {folder / 'example1.yaml'}",
    }


def _table(payload: dict) -> str:
    return "\n".join(
        [
            f"wrote {len(payload['configurations'])} configurations and {len(payload['robots'])} robots "
            f"into {payload['folder']}",
            f"try: {payload['next']}",
        ]
    )


def run_examples(args: argparse.Namespace) -> int:
    return emit(args, write_examples(args.folder, args.force), _table)
