"""``python -m ffsr_pin``: the ``ffsr`` command (see :mod:`ffsr_pin.program`)."""

import sys

from ffsr_pin.program import main

sys.exit(main())
