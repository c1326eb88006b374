"""Exception hierarchy. Every message names the bad file, key or value and says how to fix it.

Every exception carries a ``reason`` code (a class attribute), which is what programs branch on: the scan
classifies an attitude it cannot follow by ``error.reason`` (``out_of_reach``, ``no_branch``,
``ambiguous_branch``, ``singular_start``, ``stalled``), never by class name.

Library messages name no command-line flag. Where the fix is an input the user gives on the command line,
the error names that input in ``option`` (``"attitude"``, ``"samples"``, ``"port"``, ...) and
the CLI adds its flag to the message (see :func:`ffsr_pin.cli.describe_error`). The CLI turns any
:class:`FfsrError` into a one-line message on stderr and exit status 2.
"""

from __future__ import annotations


class FfsrError(Exception):
    """Base class of every user-facing error of ffsr_pin.

    Args:
        message: what is wrong and how to fix it, in library terms.
        option: the user input that fixes it (``"attitude"``, ``"samples"``, ...), or None.
    """

    reason = "error"

    def __init__(self, message: str = "", *, option: str | None = None) -> None:
        super().__init__(message)
        self.option = option


class ConfigError(FfsrError):
    """A configuration file is missing, malformed, or has a bad key or value."""

    reason = "config"


class RobotError(FfsrError):
    """A URDF cannot be loaded or describes a robot the toolkit cannot use."""

    reason = "robot"


class FrameNotFound(RobotError):
    """The end-effector frame does not exist in the model."""

    reason = "frame_not_found"

    def __init__(self, name: str, available: list[str], source: str) -> None:
        self.name = name
        self.available = available
        super().__init__(
            f"{source}: no frame named {name!r}; frames that exist: {', '.join(available)}. "
            "Set robot.end_effector to one of them."
        )


class MeasureError(FfsrError):
    """A singularity measure is unknown, or does not apply to this robot."""

    reason = "measure"


class UnreachableError(FfsrError):
    """A path point lies outside what the arm can reach with the CM fixed, or a state is off the path."""

    reason = "unreachable"


class OutOfReachError(UnreachableError):
    """No joint angles put the end-effector at the point (with the CM fixed, at this attitude)."""

    reason = "out_of_reach"


class BranchNotFound(UnreachableError):
    """The point is reachable, but not on the inverse-kinematics branch the configuration names."""

    reason = "no_branch"


class AmbiguousBranch(FfsrError):
    """More than one inverse-kinematics solution meets the configured branch conditions."""

    reason = "ambiguous_branch"


class SingularStartError(FfsrError):
    """The motion would start at (or numerically at) a dynamic singularity."""

    reason = "singular_start"


class IntegrationStalled(FfsrError):
    """The integration made no progress along the path (it creeps towards a singularity)."""

    reason = "stalled"


class IntegrationOutOfBudget(IntegrationStalled):
    """The integration ran out of its evaluation budget while still advancing: the path has too many or too
    tight spans for it, which says nothing about a singularity."""

    reason = "budget"


class DynamicSingularityError(FfsrError):
    """The motion meets a dynamic singularity where a quantity (the torques) would be unbounded."""

    reason = "singularity"


class InputValueError(FfsrError):
    """A numeric input is NaN, infinite, of the wrong size, or otherwise unusable."""

    reason = "input"


class ViewerError(FfsrError):
    """The meshcat viewer cannot start, or a scene cannot be written."""

    reason = "viewer"


class StraightLineRequired(FfsrError):
    """A method of the paper that holds on straight paths only (sections IV and V) was given another path."""

    reason = "straight_line_required"


class ManoeuvreNotFound(FfsrError):
    """No arm-only manoeuvre meets the target within the limits (:mod:`ffsr_pin.manoeuvre.reorient`)."""

    reason = "no_manoeuvre"


class MissionPathStops(FfsrError):
    """The path from the reoriented state does not reach its end (a DS or a pointing limit on the way;
    :mod:`ffsr_pin.manoeuvre.mission`)."""

    reason = "path_stops"


class CampaignError(FfsrError):
    """A campaign file, its database, or its cluster cannot be used as asked.

    ``reason`` says why, for callers that add advice (the CLI names its flags): ``axis``, ``case``,
    ``too_many_tasks``, ``db_exists``, ``db_other``, ``db_changed``, ``db_invalid``, ``scheduler``.
    """

    reason = "campaign"

    def __init__(self, message: str, reason: str = "campaign") -> None:
        super().__init__(message)
        self.reason = reason
