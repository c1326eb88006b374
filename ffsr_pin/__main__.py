"""``python -m ffsr_pin``: the ``ffsr`` command (see :mod:`ffsr_pin.cli`)."""

import sys

try:
    from .cli import main
except KeyboardInterrupt:  # Ctrl-C while Python loads the command
    sys.stderr.write("ffsr: interrupted\n")
    sys.exit(130)

sys.exit(main())
