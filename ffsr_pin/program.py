"""The ``ffsr`` program itself (its console script and ``python -m ffsr_pin``).

:func:`ffsr_pin.cli.main` turns every way out of the program into one line on stderr, once its signal handlers
are in place. This module is what the console script imports first; it imports nothing at the top and nothing
but the light :mod:`ffsr_pin` package comes before it, so a Ctrl-C while Python still loads the command (the
standard library, the subcommands) is the same ``ffsr: interrupted`` and status 130, not a traceback.
"""

from __future__ import annotations


def main() -> int:
    try:
        from ffsr_pin.cli import main as run

        return run()
    except KeyboardInterrupt:  # only before cli.main has its handlers: it catches every later one itself
        import sys

        sys.stderr.write("ffsr: interrupted\n")
        return 130
