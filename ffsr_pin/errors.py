"""Exception hierarchy. Every message names the bad file, key or value and says how to fix it.

The CLI turns any :class:`FfsrError` into a one-line message on stderr and exit status 2.
"""

from __future__ import annotations


class FfsrError(Exception):
    """Base class of every user-facing error of ffsr_pin."""


class ConfigError(FfsrError):
    """A configuration file is missing, malformed, or has a bad key or value."""


class RobotError(FfsrError):
    """A URDF cannot be loaded or describes a robot the toolkit cannot use."""


class FrameNotFound(RobotError):
    """The end-effector frame does not exist in the model."""

    def __init__(self, name: str, available: list[str], source: str) -> None:
        self.name = name
        self.available = available
        super().__init__(
            f"{source}: no frame named {name!r}; frames that exist: {', '.join(available)}. "
            "Set robot.end_effector to one of them."
        )


class UnreachableError(FfsrError):
    """A path point lies outside what the arm can reach with the CM fixed."""


class OutOfReachError(UnreachableError):
    """No joint angles put the end-effector at the point (with the CM fixed, at this attitude)."""


class BranchNotFound(UnreachableError):
    """The point is reachable, but not on the inverse-kinematics branch the configuration names."""


class SingularStartError(FfsrError):
    """The motion would start at (or numerically at) a dynamic singularity."""


class InputValueError(FfsrError):
    """A numeric input is NaN, infinite, of the wrong size, or otherwise unusable."""


class StraightLineRequired(FfsrError):
    """A method of the paper that holds on straight paths only (sections IV and V) was given another path."""


class CampaignError(FfsrError):
    """A campaign file, its database, or its cluster cannot be used as asked.

    ``reason`` says why, for callers that add advice (the CLI names its flags): ``axis``, ``case``,
    ``too_many_tasks``, ``db_exists``, ``db_other``, ``db_changed``, ``db_invalid``, ``scheduler``.
    """

    def __init__(self, message: str, reason: str = "campaign") -> None:
        super().__init__(message)
        self.reason = reason
