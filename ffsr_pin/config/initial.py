"""The start state: ``initial:`` (the base attitude at A and the inverse-kinematics branch) and ``momentum:``
(the system's angular momentum h_CM [N m s], inertial frame).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ffsr_pin.config.values import MAX_ANGLE, MAX_MOMENTUM, require_number, section, vector
from ffsr_pin.errors import ConfigError

KNOWN = {"theta0_deg", "quaternion", "branch", "q"}


@dataclass
class InitialConfig:
    theta0_deg: float | None = None
    quaternion: list[float] | None = None
    branch: list[str] = field(default_factory=list)
    q: list[float] | None = None


def parse_initial(data: dict, source: str) -> InitialConfig:
    """The optional ``initial:`` section: θ0 [deg] or a quaternion, the branch conditions, joint angles [rad]."""
    initial = section(data, "initial", source, KNOWN, required=False)
    theta0 = initial.get("theta0_deg")
    theta0 = None if theta0 is None else require_number(theta0, f"{source}: initial.theta0_deg")
    quaternion = initial.get("quaternion")
    quaternion = None if quaternion is None else vector(quaternion, f"{source}: initial.quaternion", (4,))
    branch = initial.get("branch", [])
    if isinstance(branch, str):
        branch = [branch]
    if not isinstance(branch, list) or not all(isinstance(b, str) for b in branch):
        raise ConfigError(f"{source}: initial.branch must be a condition like 'q2 > 0' or a list of them")
    q = initial.get("q")
    q = None if q is None else vector(q, f"{source}: initial.q", tuple(range(1, 13)), MAX_ANGLE, " rad")
    return InitialConfig(theta0_deg=theta0, quaternion=quaternion, branch=branch, q=q)


def parse_momentum(data: dict, source: str) -> list[float]:
    """``momentum:``, h_CM [N m s] (zero when absent)."""
    return vector(data.get("momentum", [0.0, 0.0, 0.0]), f"{source}: momentum", (3,), MAX_MOMENTUM, " N m s")
