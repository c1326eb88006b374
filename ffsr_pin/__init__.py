"""ffsr_pin: path planning for free-floating space robots that avoids dynamic singularities.

Implements Nanos & Papadopoulos, "On Cartesian Motions with Singularities Avoidance for Free-floating Space
Robots", on Pinocchio models loaded from URDF.
"""

from .config import Config, load_config
from .errors import FfsrError
from .follow import FollowResult, PathFollower
from .momentum import MomentumModel, MomentumTerms, singularity_measure, solve_rates
from .path import StraightPath
from .problem import Problem
from .robot import FreeFloatingRobot, load_robot

__all__ = [
    "Config", "FfsrError", "FollowResult", "FreeFloatingRobot", "MomentumModel", "MomentumTerms", "PathFollower",
    "Problem", "StraightPath", "load_config", "load_robot", "singularity_measure", "solve_rates",
]
__version__ = "0.1.0"
