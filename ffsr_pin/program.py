"""The ``ffsr`` program itself (its console script and ``python -m ffsr_pin``).

:func:`ffsr_pin.cli.main` turns every way out of the program into one line on stderr, once its signal handlers
are in place. Before that (while Python loads the command: the standard library, the subcommands) and after it
(while the interpreter exits), a stop signal would take its default action: the process would end silently,
killed by SIGTERM or SIGHUP, or with a KeyboardInterrupt traceback. So the first thing :func:`main` does is to
install :func:`ffsr_pin.stopping.stop_now`, which says the same line and ends the process with the same status.

This module is what the console script imports first; it imports nothing at the top and nothing but the light
:mod:`ffsr_pin` package comes before it. Only a signal that arrives while the interpreter itself starts, before
any line of this module runs, still takes its default action.

The console script and ``python -m ffsr_pin`` call :func:`run`, which leaves by :func:`leave`: once the command's
output is flushed and the ``atexit`` handlers have run, the process ends without the interpreter's teardown of
every module and object (numpy's, scipy's, Pinocchio's), which took 0.15-0.2 s of a one-second command. Where a
thread still runs, or a stream does not flush, the interpreter exits as usual. A library caller of :func:`main`
keeps its interpreter.

The program runs OpenBLAS (numpy's and scipy's BLAS) on one thread unless ``OPENBLAS_NUM_THREADS`` says otherwise:
its matrices are 3×3 to 6×6 (stacked by the engine) and the least-squares systems of a manoeuvre, too small for
threads, whose spinning only took 10-15 % more CPU (``ffsr plan``, ``scan``, ``reorient``) from the processes a
command runs on every core. It is set before numpy loads, which reads it then; a library user keeps their own.
"""

from __future__ import annotations

from typing import NoReturn


def run() -> NoReturn:
    """The ``ffsr`` program: :func:`main`, then :func:`leave` with its status."""
    leave(main())


def leave(status: int) -> NoReturn:
    """End the process with ``status`` as the interpreter's exit would, without its teardown: stdout and stderr
    flushed, the ``atexit`` handlers run (multiprocessing's, logging's, temporary folders' finalizers), C's stdio
    flushed (what a C or C++ library printed), then ``os._exit``. With another thread running (it would be joined),
    a stream that does not flush (the interpreter says why), or a tracer or profiler installed (``python -m cProfile``,
    coverage: their report is written at the usual exit), the usual ``sys.exit``."""
    import atexit
    import os
    import sys
    import threading

    if sys.gettrace() is not None or sys.getprofile() is not None:
        sys.exit(status)

    def flushed() -> bool:
        try:
            for stream in (sys.stdout, sys.stderr):
                if stream is not None:
                    stream.flush()
        except (OSError, ValueError):
            return False
        return True

    if threading.active_count() > 1 or not flushed():
        sys.exit(status)
    atexit._run_exitfuncs()  # what the interpreter's exit runs first (CPython's own function)
    if not flushed():
        sys.exit(status)
    try:
        import ctypes

        ctypes.CDLL(None).fflush(None)  # every C stdio stream (C++'s iostreams are synced with them)
    except (OSError, AttributeError):
        pass
    os._exit(status)


def main() -> int:
    from ffsr_pin.stopping import stop_at_once, stop_line

    stop_at_once()
    import os

    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy loads; the forked workers inherit it
    try:
        from ffsr_pin.cli import main as run

        return run()
    except KeyboardInterrupt as interrupt:  # outside cli.main's own handling: a signal while it says an error or
        # restores its handlers, or a KeyboardInterrupt raised by an import hook (SIGINT's)
        import signal
        import sys

        signum = getattr(interrupt, "signum", signal.SIGINT)
        sys.stderr.write(stop_line(signum) + "\n")
        return 128 + signum
