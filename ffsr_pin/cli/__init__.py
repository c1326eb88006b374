"""The ``ffsr`` command. Each subcommand lives in a module of this package that defines ``register``.

Every way out of the program goes through :func:`main`, which turns it into one line on stderr and a status:

=========================================  ======  ====================================================
what                                       status  line
=========================================  ======  ====================================================
success                                    0       (none)
a user error (:class:`~ffsr_pin.errors.FfsrError`, a bad flag)  2  ``ffsr: error: ...``
a file that cannot be read or written for permission  2  ``ffsr: error: ...: permission denied``
the environment fails: a full disk, a file-size limit, no memory  1  ``ffsr: error: ... (disk full?)``
Ctrl-C (SIGINT), SIGHUP, SIGTERM           130, 129, 143  ``ffsr: interrupted`` ...
anything else (a bug)                      1       ``ffsr: internal error: ...``
=========================================  ======  ====================================================

This module imports only the standard library at the top, so that the signal handlers and the catch-all are
in place before numpy and Pinocchio load (a Ctrl-C in the first half second is still one line). ``--json``
prints one JSON object on stdout.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import json
import math
import os
import pkgutil
import re
import signal
import sys
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ffsr_pin import bounds
from ffsr_pin.bounds import Bounds, check_sample_memory
from ffsr_pin.errors import ConfigError, FfsrError
from ffsr_pin.quoting import printable_strings, quoted, shortened


def _jsonable(value: Any) -> Any:
    import numpy as np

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
        print(table(printable_strings(payload)))  # a name's NUL, ESC, newline or bidi override as its escape
    return 0


def load_problem(args: argparse.Namespace, check_reach: bool = True, **kwargs):
    """The :class:`~ffsr_pin.problem.Problem` of the command's CONFIG argument; unless ``check_reach`` is
    False, a path that leaves the arm's reach at every attitude is refused, with one answer for every command."""
    from ffsr_pin.config import load_config
    from ffsr_pin.problem import Problem

    return Problem.from_config(load_config(args.config), check_reach=check_reach, **kwargs)


# -- arguments ----------------------------------------------------------------------------------------------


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
PORT = integer_in(0, 65535, "a TCP port; 0 picks a free one")


def workers_type(text: str) -> int:
    """``--workers``: 0 (every core) to the cores of this machine."""
    from ffsr_pin.processes import available_cores

    return integer_in(0, available_cores(), "0 uses every core; more processes than cores only cost memory")(text)


_memory_for_results = bounds.memory_for_results


def output_file(text: str) -> Path:
    """An argparse ``type`` for an output file (``--plot``, ``--csv``, ``--html``, ``--db``): a non-empty name."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"must be a file name, got {quoted(text)}")
    if text.endswith(("/", os.sep)) and Path(text).name not in (
        "",
        "..",
    ):  # Path() would drop the separator, and a suffix would name a file beside it
        raise argparse.ArgumentTypeError(f"must be a file name, not a folder, got {quoted(text)}")
    return Path(text)


def add_attitude_flags(parser: argparse.ArgumentParser) -> None:
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--theta0", type=ANGLE_DEG, metavar="DEG", help="initial base angle θ0 [deg] (planar systems)")
    group.add_argument(
        "--quat",
        type=float,
        nargs=4,
        metavar=("E1", "E2", "E3", "N"),
        help="initial attitude, Euler parameters, scalar last",
    )


def add_json_flag(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of a table")


def add_output_flags(parser: argparse.ArgumentParser, **outputs: str) -> None:
    """``--NAME FILE`` for each output (``name=help``) and the ``--force`` that lets them overwrite a file."""
    for name, help_text in outputs.items():
        parser.add_argument(f"--{name}", type=output_file, metavar="FILE", help=help_text)
    names = " / ".join(f"--{name}" for name in outputs)
    parser.add_argument("--force", action="store_true", help=f"overwrite an existing {names} file")


OPTION_FLAGS = {
    "attitude": "set it with --theta0 DEG or --quat E1 E2 E3 N",
    "samples": "see --samples",
    "port": "see --port",
    "to": "see --to",
    "q": "see --q",
}
"""How the CLI names the input an error's ``option`` points at (library messages name no flag)."""


def describe_error(error: FfsrError) -> str:
    """The one-line message of a library error, with the command-line flag that fixes it, if any."""
    message = str(error)
    hint = OPTION_FLAGS.get(getattr(error, "option", None) or "")
    return f"{message} ({hint})" if hint else message


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("allow_abbrev", False)  # `torques --q` must not silently mean --quat
        super().__init__(*args, **kwargs)

    def _print_message(self, message: str, file=None) -> None:  # argparse ignores a failed write (--help > /dev/full)
        if message:
            (file or sys.stderr).write(message)

    def error(self, message: str) -> None:  # argparse's usage errors also exit with status 2, on one line
        command = f"ffsr {self.prog.split()[-1]}" if " " in self.prog else "ffsr"
        message = re.sub(r"\S{200,}", lambda m: shortened(m.group(0)), message)  # echoed values, cut
        message = re.sub(r"^argument ([^:]+): must ", r"\1 must ", message)  # our types' messages read as a sentence
        self.exit(2, f"ffsr: error: {shortened(message, 400)} (see {command} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    from ffsr_pin import __version__

    parser = _Parser(
        prog="ffsr", description="Path planning for free-floating space robots avoiding dynamic singularities."
    )
    parser.add_argument("--version", action="version", version=f"ffsr_pin {__version__}")
    subparsers = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for module_info in sorted(pkgutil.iter_modules([str(Path(__file__).parent)]), key=lambda m: m.name):
        module = importlib.import_module(f"{__name__}.{module_info.name}")
        if hasattr(module, "register"):
            module.register(subparsers)
    return parser


def refuse_unused(args: argparse.Namespace, unused: dict[str, bool], why: str) -> None:
    """Refuse flags that were given but that this run would ignore (``unused`` maps flag -> given?)."""
    given = [flag for flag, is_given in unused.items() if is_given]
    if given:
        from ffsr_pin.errors import InputValueError

        raise InputValueError(
            f"{', '.join(given)} {'is' if len(given) == 1 else 'are'} not used {why}; remove {'it' if len(given) == 1 else 'them'}"
        )


# -- the one way out ----------------------------------------------------------------------------------------

_HINTS = {
    errno.ENOSPC: "disk full?",
    errno.EFBIG: "file-size limit (ulimit -f)?",
    errno.EDQUOT: "disk quota exceeded?",
    errno.EROFS: "read-only file system",
    errno.EPIPE: "the reader of the output has gone",
}


def _say(line: str) -> None:
    try:
        sys.stderr.write(line + "\n")
        sys.stderr.flush()
    except (OSError, ValueError):
        pass


def _silence_stdout() -> None:
    """After stdout failed: what is left in its buffer goes nowhere, so Python's exit does not fail again."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


def _os_error(error: OSError) -> int:
    where = "the standard output" if error.filename in (None, "<stdout>") else str(error.filename)
    reason = error.strerror or type(error).__name__
    if error.errno in (errno.EACCES, errno.EPERM):
        _say(f"ffsr: error: {shortened(where)}: permission denied; check the file's and its folder's permissions")
        return 2
    if error.errno in (errno.ENOENT, errno.EISDIR, errno.ENOTDIR):
        _say(f"ffsr: error: {shortened(where)}: {reason.lower()}")
        return 2
    hint = _HINTS.get(error.errno)
    hint = None if hint == reason.lower() else hint  # "Read-only file system" needs no "(read-only file system)"
    _say(f"ffsr: error: cannot write {shortened(where)}: {reason}{f' ({hint})' if hint else ''}")
    return 1


def _end_now(status: int) -> None:
    """Exit with ``status`` at once, after flushing the output. An interrupt that lands in code an extension
    runs while it is imported (Pinocchio's boost.python) leaves CPython's "unhandled KeyboardInterrupt" flag
    set even though we handled it, and the interpreter would then kill itself with SIGINT at exit. Every
    clean-up (workers, temporary files) has already run in ``finally`` blocks."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(status)


def _tolerant_streams() -> None:
    """Let stdout and stderr print any text in any encoding: a character the terminal's encoding lacks (θ0, ±,
    ≥ on ``PYTHONIOENCODING=ascii`` or a C locale) is written as its escape, ``\\u03b8``, instead of failing the
    command after its work is done."""
    for stream in (sys.stdout, sys.stderr):
        if getattr(stream, "errors", None) == "strict" and hasattr(stream, "reconfigure"):
            try:
                stream.reconfigure(errors="backslashreplace")
            except (OSError, ValueError):
                pass


def main(argv: list[str] | None = None) -> int:
    """Run ``ffsr`` with ``argv`` (None: the command line, as the program; then an interrupt ends the process)."""
    from ffsr_pin.processes import received_signal, stop_on_signals

    _tolerant_streams()
    try:
        restore = stop_on_signals()
    except ValueError:  # not the main thread (main() called from a library thread): signals stay as they are
        restore = lambda: None  # noqa: E731
    try:
        return _run(argv)
    except FfsrError as error:
        _say(f"ffsr: error: {shortened(' '.join(describe_error(error).split()), 1000)}")
        return 2
    except SystemExit:  # argparse's --help, --version and usage errors: their output must reach its reader too
        try:
            sys.stdout.flush()
        except BrokenPipeError:
            _silence_stdout()
        except OSError as error:
            _silence_stdout()
            error.filename = "<stdout>"
            return _os_error(error)
        raise
    except KeyboardInterrupt as interrupt:
        return _interrupted(getattr(interrupt, "signum", signal.SIGINT), argv)
    except BrokenPipeError:  # e.g. `ffsr ... | head`: the reader left; not an error of ours
        _silence_stdout()
        return 0
    except OSError as error:
        _silence_stdout()
        return _os_error(error)
    except MemoryError:
        _say("ffsr: error: out of memory; lower the number of samples, or raise the memory limit (ulimit -v)")
        return 1
    except RecursionError:
        _say("ffsr: error: an input is nested too deeply")
        return 2
    except Exception as error:  # a bug: still one line, no traceback (FFSR_TRACEBACK=1 shows it)
        signum = received_signal()
        if signum is not None:  # a library made the interrupt an error of its own
            return _interrupted(signum, argv)
        if os.environ.get("FFSR_TRACEBACK"):
            raise
        text = " ".join(str(error).split())  # one line, whatever the library's message (mathtext's has several)
        _say(
            f"ffsr: internal error: {type(error).__name__}: {shortened(text)} (please report it; FFSR_TRACEBACK=1 shows where)"
        )
        return 1
    finally:
        restore()


def _interrupted(signum: int, argv: list[str] | None) -> int:
    _say("ffsr: interrupted" if signum == signal.SIGINT else f"ffsr: stopped by {signal.Signals(signum).name}")
    if argv is None:  # the program itself: end now (see _end_now)
        _end_now(128 + signum)
    return 128 + signum


def _run(argv: list[str] | None) -> int:
    from ffsr_pin.processes import raise_if_interrupted

    warnings.filterwarnings("ignore", category=DeprecationWarning)
    parser = build_parser()
    args, extras = parser.parse_known_args(argv)
    if extras:  # said by the subcommand's parser, so the message points at its --help
        subcommand = parser._subparsers._group_actions[0].choices[args.command]
        subcommand.error(f"unrecognized arguments: {' '.join(extras)}")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UserWarning)
        status = args.func(args)
    raise_if_interrupted()  # a signal whose exception Python swallowed (see processes.stop_on_signals)
    messages = [str(w.message) for w in caught if issubclass(w.category, UserWarning)]
    for message in dict.fromkeys(messages):  # once each: a model built twice warns twice
        _say(f"ffsr: warning: {shortened(message, 1000)}")
    try:
        sys.stdout.flush()  # a full disk behind stdout shows here, while we can still say so
    except OSError as error:
        if not isinstance(error, BrokenPipeError):
            error.filename = "<stdout>"
        raise
    return int(status or 0)


__all__ = [
    "main",
    "describe_error",
    "emit",
    "load_problem",
    "check_sample_memory",
    "add_attitude_flags",
    "add_json_flag",
    "add_output_flags",
    "integer_in",
    "finite_float",
    "output_file",
    "refuse_unused",
    "PORT",
    "ANGLE_DEG",
    "workers_type",
    "ConfigError",
]
