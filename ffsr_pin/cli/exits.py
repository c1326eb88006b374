"""How ``ffsr`` ends: every way out of the program is one line on stderr and a status.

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

:func:`ffsr_pin.cli.main` maps each exception to its row; the lines are written here. Standard library only.
"""

from __future__ import annotations

import errno
import os
import sys

from ffsr_pin.errors import FfsrError
from ffsr_pin.quoting import shortened
from ffsr_pin.stopping import stop_line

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


_HINTS = {
    errno.ENOSPC: "disk full?",
    errno.EFBIG: "file-size limit (ulimit -f)?",
    errno.EDQUOT: "disk quota exceeded?",
    errno.EROFS: "read-only file system",
    errno.EPIPE: "the reader of the output has gone",
}


def say(line: str) -> None:
    """Write one line on stderr, whatever state stderr is in."""
    try:
        sys.stderr.write(line + "\n")
        sys.stderr.flush()
    except (OSError, ValueError):
        pass


def silence_stdout() -> None:
    """After stdout failed: what is left in its buffer goes nowhere, so Python's exit does not fail again."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


def os_error(error: OSError) -> int:
    """Say what an OSError means for the user; its status (2 for a file the user named, 1 for the environment)."""
    where = "the standard output" if error.filename in (None, "<stdout>") else str(error.filename)
    reason = error.strerror or type(error).__name__
    if error.errno in (errno.EACCES, errno.EPERM):
        say(f"ffsr: error: {shortened(where)}: permission denied; check the file's and its folder's permissions")
        return 2
    if error.errno in (errno.ENOENT, errno.EISDIR, errno.ENOTDIR):
        say(f"ffsr: error: {shortened(where)}: {reason.lower()}")
        return 2
    hint = _HINTS.get(error.errno) if error.errno is not None else None
    hint = None if hint == reason.lower() else hint  # "Read-only file system" needs no "(read-only file system)"
    say(f"ffsr: error: cannot write {shortened(where)}: {reason}{f' ({hint})' if hint else ''}")
    return 1


def end_now(status: int) -> None:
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


def interrupted(signum: int, argv: list[str] | None) -> int:
    """Say that a stop signal ended the command; its status, 128 + the signal (the program itself ends now)."""
    say(stop_line(signum))
    if argv is None:  # the program itself: end now (see end_now)
        end_now(128 + signum)
    return 128 + signum


def tolerant_streams() -> None:
    """Let stdout and stderr print any text in any encoding: a character the terminal's encoding lacks (θ0, ±,
    ≥ on ``PYTHONIOENCODING=ascii`` or a C locale) is written as its escape, ``\\u03b8``, instead of failing the
    command after its work is done."""
    for stream in (sys.stdout, sys.stderr):
        if getattr(stream, "errors", None) == "strict" and hasattr(stream, "reconfigure"):
            try:
                stream.reconfigure(errors="backslashreplace")
            except (OSError, ValueError):
                pass
