"""The ``ffsr`` program itself (its console script and ``python -m ffsr_pin``).

:func:`ffsr_pin.cli.main` turns every way out of the program into one line on stderr, once its signal handlers
are in place. Before that (while Python loads the command: the standard library, the subcommands) and after it
(while the interpreter exits), a stop signal would take its default action: the process would end silently,
killed by SIGTERM or SIGHUP, or with a KeyboardInterrupt traceback. So the first thing :func:`main` does is to
install :func:`ffsr_pin.stopping.stop_now`, which says the same line and ends the process with the same status.

This module is what the console script imports first; it imports nothing at the top and nothing but the light
:mod:`ffsr_pin` package comes before it. Only a signal that arrives while the interpreter itself starts, before
any line of this module runs, still takes its default action.

The console script and ``python -m ffsr_pin`` call :func:`run`, which leaves by :func:`leave`: once other threads
have ended, the ``atexit`` handlers have run and the command's output is flushed, the process ends without the
interpreter's teardown of every module and object (numpy's, scipy's, Pinocchio's), which took 0.15-0.2 s of a
one-second command (the last ``atexit`` handler, registered first, ends it). Where a stream does not flush, or a
tracer or profiler runs, the interpreter exits as usual. A library caller of :func:`main` keeps its interpreter.

The program runs OpenBLAS (numpy's and scipy's BLAS) on one thread unless ``OPENBLAS_NUM_THREADS`` says otherwise:
its matrices are 3×3 to 6×6 (stacked by the engine) and the least-squares systems of a manoeuvre, too small for
threads, whose spinning only took 10-15 % more CPU (``ffsr plan``, ``scan``, ``reorient``) from the processes a
command runs on every core. It is set before numpy loads, which reads it then; a library user keeps their own.
"""

from __future__ import annotations

from typing import NoReturn


def run() -> NoReturn:
    """The ``ffsr`` program: :func:`main`, then :func:`leave` with its status."""
    exit_without_teardown()
    leave(main())


_LEAVING: list[int] = []
"""The status :func:`leave` gave, for :func:`_end_now` (empty: the interpreter's usual exit)."""


def exit_without_teardown() -> None:
    """Make :func:`leave` end the process without the interpreter's teardown: registers :func:`_end_now` with
    ``atexit`` now, first of this process's handlers, so that it runs after every handler registered later (they
    run last in, first out), multiprocessing's, logging's and temporary folders' included."""
    import atexit

    atexit.unregister(_end_now)
    atexit.register(_end_now)


def _flushed() -> bool:
    import sys

    try:
        for stream in (sys.stdout, sys.stderr):
            if stream is not None:
                stream.flush()
    except (OSError, ValueError):
        return False
    return True


def _end_now() -> None:
    """The last ``atexit`` handler after :func:`leave`: stdout and stderr flushed, C's stdio flushed (what a C or C++
    library printed), then ``os._exit`` with the command's status. A stream that does not flush (the interpreter
    then says why), or a tracer or profiler installed (``python -m cProfile``, coverage: their reports are written
    later in the exit), and the interpreter's exit goes on as usual."""
    import os
    import sys

    if not _LEAVING or sys.gettrace() is not None or sys.getprofile() is not None or not _flushed():
        return
    try:
        import ctypes

        ctypes.CDLL(None).fflush(None)  # every C stdio stream (C++'s iostreams are synced with them)
    except (OSError, AttributeError):
        pass
    os._exit(_LEAVING[-1])


def leave(status: int) -> NoReturn:
    """End the process with ``status`` as the interpreter's exit would: other threads joined, the ``atexit``
    handlers run, the output flushed; after :func:`exit_without_teardown` (the program's :func:`run`), without the
    teardown of every module and object that follows them (:func:`_end_now`). ``sys.exit`` either way: only public
    functions of the interpreter."""
    import sys

    _LEAVING.append(int(status))
    sys.exit(status)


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
