"""``python -m ffsr_pin``: the ``ffsr`` command (see :mod:`ffsr_pin.program`)."""

from ffsr_pin.program import run

run()
