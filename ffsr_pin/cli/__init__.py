"""The ``ffsr`` command. Each subcommand lives in a module of this package that defines ``register``, listed
in :mod:`ffsr_pin.cli.commands` and imported only when its command runs.

Every way out of the program goes through :func:`main`, which turns it into one line on stderr and a status
(the table is in :mod:`ffsr_pin.cli.exits`). This package imports only the standard library at the top, so
that the signal handlers and the catch-all are in place before numpy and Pinocchio load (a Ctrl-C in the
first half second is still one line). ``--json`` prints one JSON object on stdout.

The subcommands' shared helpers are re-exported here: :mod:`~ffsr_pin.cli.arguments` (argparse types, common
flags, the CONFIG's problem) and :mod:`~ffsr_pin.cli.printing` (the JSON or the table).
"""

from __future__ import annotations

import os
import signal
import sys
import warnings

from ffsr_pin import bounds
from ffsr_pin.bounds import check_sample_memory
from ffsr_pin.cli.arguments import (
    ANGLE_DEG,
    EULER_PARAMETER,
    JOINT_ANGLE_RAD,
    PORT,
    add_attitude_flags,
    add_json_flag,
    add_output_flags,
    bounded,
    finite_float,
    integer_in,
    load_problem,
    output_file,
    refuse_unused,
    workers_type,
)
from ffsr_pin.cli.commands import build_parser, subcommand_parser
from ffsr_pin.cli.exits import (
    OPTION_FLAGS,
    describe_error,
    interrupted,
    os_error,
    say,
    silence_stdout,
    tolerant_streams,
)
from ffsr_pin.cli.printing import emit
from ffsr_pin.errors import ConfigError, FfsrError
from ffsr_pin.quoting import shortened

_memory_for_results = bounds.memory_for_results


def main(argv: list[str] | None = None) -> int:
    """Run ``ffsr`` with ``argv`` (None: the command line, as the program; then an interrupt ends the process)."""
    from ffsr_pin.processes import received_signal, stop_on_signals

    tolerant_streams()
    try:
        restore = stop_on_signals()
    except ValueError:  # not the main thread (main() called from a library thread): signals stay as they are
        restore = lambda: None  # noqa: E731
    try:
        return _run(argv)
    except FfsrError as error:
        signum = received_signal()
        if signum is not None:  # the error came of the interrupt (a library's handling of it): the signal's status
            return interrupted(signum, argv)
        say(f"ffsr: error: {shortened(' '.join(describe_error(error).split()), 1000)}")
        return 2
    except SystemExit:  # argparse's --help, --version and usage errors: their output must reach its reader too
        try:
            sys.stdout.flush()
        except BrokenPipeError:
            silence_stdout()
        except OSError as error:
            silence_stdout()
            error.filename = "<stdout>"
            return os_error(error)
        raise
    except KeyboardInterrupt as interrupt:
        return interrupted(getattr(interrupt, "signum", signal.SIGINT), argv)
    except BrokenPipeError:  # e.g. `ffsr ... | head`: the reader left; not an error of ours
        silence_stdout()
        return 0
    except OSError as error:
        silence_stdout()
        return os_error(error)
    except MemoryError:
        say("ffsr: error: out of memory; lower the number of samples, or raise the memory limit (ulimit -v)")
        return 1
    except RecursionError:
        say("ffsr: error: an input is nested too deeply")
        return 2
    except Exception as error:  # a bug: still one line, no traceback (FFSR_TRACEBACK=1 shows it)
        signum = received_signal()
        if signum is not None:  # a library made the interrupt an error of its own
            return interrupted(signum, argv)
        if os.environ.get("FFSR_TRACEBACK"):
            raise
        text = " ".join(str(error).split())  # one line, whatever the library's message (mathtext's has several)
        say(
            f"ffsr: internal error: {type(error).__name__}: {shortened(text)} (please report it; FFSR_TRACEBACK=1 shows where)"
        )
        return 1
    finally:
        restore()


def _run(argv: list[str] | None) -> int:
    from ffsr_pin.processes import raise_if_interrupted

    warnings.filterwarnings("ignore", category=DeprecationWarning)
    parser = build_parser()
    args, extras = parser.parse_known_args(argv)
    if extras:  # said by the subcommand's parser, so the message points at its --help
        subcommand_parser(parser, args.command).error(f"unrecognized arguments: {' '.join(extras)}")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UserWarning)
        status = args.func(args)
    raise_if_interrupted()  # a signal whose exception Python swallowed (see processes.stop_on_signals)
    messages = [str(w.message) for w in caught if issubclass(w.category, UserWarning)]
    for message in dict.fromkeys(messages):  # once each: a model built twice warns twice
        say(f"ffsr: warning: {shortened(message, 1000)}")
    try:
        sys.stdout.flush()  # a full disk behind stdout shows here, while we can still say so
    except OSError as error:
        if not isinstance(error, BrokenPipeError):
            error.filename = "<stdout>"
        raise
    return int(status or 0)


__all__ = [
    "main",
    "build_parser",
    "describe_error",
    "OPTION_FLAGS",
    "emit",
    "load_problem",
    "check_sample_memory",
    "add_attitude_flags",
    "add_json_flag",
    "add_output_flags",
    "bounded",
    "integer_in",
    "finite_float",
    "output_file",
    "refuse_unused",
    "PORT",
    "ANGLE_DEG",
    "EULER_PARAMETER",
    "JOINT_ANGLE_RAD",
    "workers_type",
    "ConfigError",
]
