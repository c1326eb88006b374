"""The former home of the dynamics (eq 3 and the ABA replay), now the package :mod:`ffsr_pin.dynamics`.

Kept so that ``from ffsr_pin.analysis.dynamics import joint_torques`` goes on working; new code imports
:mod:`ffsr_pin.dynamics`.
"""

from ffsr_pin.dynamics import *  # noqa: F403
from ffsr_pin.dynamics import __all__  # noqa: F401
