"""``python -m ffsr_pin``: the ``ffsr`` command (see :mod:`ffsr_pin.program`)."""

import sys

from .program import main

sys.exit(main())
