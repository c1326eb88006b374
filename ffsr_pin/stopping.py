"""How a stop signal ends ``ffsr`` where no clean-up is needed: while the program loads its modules, before
:func:`ffsr_pin.cli.main` has its handlers (:func:`ffsr_pin.processes.stop_on_signals`), and after it restored them.

In those phases there is nothing to clean up (no child process, no temporary file, no output begun, or all of them
finished), so :func:`stop_now` says the line of :mod:`ffsr_pin.cli.exits` and ends the process at once with 128 +
the signal; no exception is raised into an import, where a library could turn it into an error of its own.
Standard library only, so that :mod:`ffsr_pin.program` installs it before anything heavy is imported.
"""

from __future__ import annotations

import os
import signal
import sys

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def stop_line(signum: int) -> str:
    """What ``ffsr`` says when a stop signal ends it: ``ffsr: interrupted`` for Ctrl-C, else ``ffsr: stopped by
    SIGTERM`` (or SIGHUP)."""
    return "ffsr: interrupted" if signum == signal.SIGINT else f"ffsr: stopped by {signal.Signals(signum).name}"


def stop_now(signum: int, frame) -> None:
    """The handler: what is buffered is flushed (complete output only: a command flushes its own before it
    returns), the line is written straight to the file descriptor (a buffered stderr may be in the middle of a
    write), and the process ends with 128 + ``signum``."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError, RuntimeError):  # RuntimeError: a reentrant call into the stream's buffer
            pass
    try:
        os.write(2, (stop_line(signum) + "\n").encode())
    except OSError:
        pass
    os._exit(128 + signum)


def stop_at_once() -> None:
    """Install :func:`stop_now` for SIGINT, SIGTERM and SIGHUP, except where the program was started with the
    signal ignored (``nohup``'s SIGHUP, a background job's SIGINT): it stays ignored."""
    for signum in STOP_SIGNALS:
        if signal.getsignal(signum) != signal.SIG_IGN:
            signal.signal(signum, stop_now)
