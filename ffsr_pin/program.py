"""The ``ffsr`` program itself (its console script and ``python -m ffsr_pin``).

:func:`ffsr_pin.cli.main` turns every way out of the program into one line on stderr, once its signal handlers
are in place. This module is what the console script imports first; it imports nothing at the top and nothing
but the light :mod:`ffsr_pin` package comes before it, so a Ctrl-C while Python still loads the command (the
standard library, the subcommands) is the same ``ffsr: interrupted`` and status 130, not a traceback.

The program runs OpenBLAS (numpy's and scipy's BLAS) on one thread unless ``OPENBLAS_NUM_THREADS`` says otherwise:
its matrices are 3×3 to 6×6 (stacked by the engine) and the least-squares systems of a manoeuvre, too small for
threads, whose spinning only took 10-15 % more CPU (``ffsr plan``, ``scan``, ``reorient``) from the processes a
command runs on every core. It is set before numpy loads, which reads it then; a library user keeps their own.
"""

from __future__ import annotations


def main() -> int:
    import os

    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy loads; the forked workers inherit it
    try:
        from ffsr_pin.cli import main as run

        return run()
    except KeyboardInterrupt:  # only before cli.main has its handlers: it catches every later one itself
        import sys

        sys.stderr.write("ffsr: interrupted\n")
        return 130
