"""Deprecated: the former home of the dynamics (eq 3 and the ABA replay), now the package :mod:`ffsr_pin.dynamics`.

Version 0.1.0 documented ``ffsr_pin.analysis.dynamics`` (``joint_torques``, ``TorqueResult`` ...), so importing it
goes on working, with a DeprecationWarning; it will be removed in the next minor version. Import
:mod:`ffsr_pin.dynamics` instead: nothing in ffsr_pin, its scripts or its tests imports this module.
"""

import warnings

from ffsr_pin.dynamics import *  # noqa: F403
from ffsr_pin.dynamics import __all__  # noqa: F401

warnings.warn(
    "ffsr_pin.analysis.dynamics is deprecated and will be removed; import ffsr_pin.dynamics instead",
    DeprecationWarning,
    stacklevel=2,
)
