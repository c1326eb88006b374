"""The ``ffsr`` program itself (its console script and ``python -m ffsr_pin``).

:func:`ffsr_pin.cli.main` turns every way out of the program into one line on stderr, once its signal handlers
are in place. Before that (while Python loads the command: the standard library, the subcommands, about a
tenth of a second) and after it (while the interpreter exits), a stop signal would take its default action: the
process would end silently, killed by SIGTERM or SIGHUP, or with a KeyboardInterrupt traceback. So the first
thing :func:`main` does is to install :func:`stop_now` for SIGINT, SIGTERM and SIGHUP. In those phases there is
nothing to clean up (no child process, no temporary file, no output begun, or all of them already finished), so
it says the line of :mod:`ffsr_pin.cli.exits` and ends the process at once, with 128 + the signal; no exception
is raised into an import, where a library could turn it into an error of its own. A signal the program was
started with ignored (``nohup``'s SIGHUP, a background job's SIGINT) stays ignored here.

This module is what the console script imports first; it imports nothing at the top and nothing but the light
:mod:`ffsr_pin` package comes before it. Only a signal that arrives while the interpreter itself starts, before
any line of this module runs, still takes its default action.
"""

from __future__ import annotations


def stop_line(signum: int) -> str:
    """What ``ffsr`` says when a stop signal ends it: ``ffsr: interrupted`` for Ctrl-C, else ``ffsr: stopped by
    SIGTERM`` (or SIGHUP)."""
    import signal

    return "ffsr: interrupted" if signum == signal.SIGINT else f"ffsr: stopped by {signal.Signals(signum).name}"


def stop_now(signum: int, frame) -> None:
    """The handler outside :func:`ffsr_pin.cli.main`: what is buffered is flushed (complete output only: the
    command flushed its own before returning), the line is written straight to the file descriptor (a
    buffered stderr may be in the middle of a write), and the process ends with 128 + ``signum``."""
    import os
    import sys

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


def main() -> int:
    import signal

    for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        if signal.getsignal(signum) != signal.SIG_IGN:
            signal.signal(signum, stop_now)
    try:
        from ffsr_pin.cli import main as run

        return run()
    except KeyboardInterrupt:  # one raised by the code Python imports itself (an import hook), not by a signal
        import sys

        sys.stderr.write(stop_line(signal.SIGINT) + "\n")
        return 130
