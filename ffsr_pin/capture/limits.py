"""The actuator limits a capture is judged against: every |q̇_i| and |τ_i| of the approach.

The capture time T is the target's clock, not a duration the planner may stretch: a window that starts a few
milliseconds from now asks for an approach in milliseconds, with joint rates of thousands of rad/s and torques of
10⁸ N m. Such an approach is not flyable, whatever its DS margin. So, as a robot's URDF declares what its actuators
can do (``<limit velocity="…" effort="…"/>`` on each joint, Pinocchio's ``model.velocityLimit`` and
``model.effortLimit``), ``ffsr capture`` bounds every joint by its own declared limits when no ``max_rate`` /
``max_torque`` is given (the command's flags); one replaces the URDF's bound on every joint by its one number, as ``reorient``'s
flags do. A joint without a declared limit (Pinocchio's default, the largest double; or a zero or negative
value) is not bounded, and the JSON's ``limits`` says so, so that no verdict claims more than was checked.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ffsr_pin.model.robot import ARM_V

UNDECLARED = 1e300
"""A URDF limit at or above this (Pinocchio's default is the largest double) bounds nothing."""


def declared(values: np.ndarray) -> np.ndarray:
    """The URDF's limits with the undeclared ones (not finite, ≤ 0 or ≥ :data:`UNDECLARED`) as +inf."""
    values = np.asarray(values, dtype=float)
    return np.where(np.isfinite(values) & (values > 0.0) & (values < UNDECLARED), values, np.inf)


@dataclass(frozen=True)
class ActuatorLimits:
    """Per joint: ``rate`` [rad/s] and ``torque`` [N m] (+inf: not bounded); ``rate_source`` and ``torque_source``
    say where each comes from: ``"flag"`` (the caller's ``max_rate`` / ``max_torque``), ``"urdf"`` or ``"none"``."""

    rate: np.ndarray
    torque: np.ndarray
    rate_source: str
    torque_source: str

    @property
    def rate_bounded(self) -> bool:
        return bool(np.isfinite(self.rate).any())

    @property
    def torque_bounded(self) -> bool:
        return bool(np.isfinite(self.torque).any())

    def torque_exceeded(self, max_abs_torque: np.ndarray) -> bool:
        """Whether a motion's peak |τ_i| (n,) exceeds the bound of any joint (with a 1e-6 relative slack)."""
        return bool(np.any(np.asarray(max_abs_torque, dtype=float) > self.torque * (1.0 + 1e-6)))

    def to_json(self) -> dict:
        def listed(values: np.ndarray) -> list[float | None]:
            return [float(x) if np.isfinite(x) else None for x in values]

        return {
            "max_joint_rate": listed(self.rate),
            "max_joint_torque": listed(self.torque),
            "rate_source": self.rate_source,
            "torque_source": self.torque_source,
        }


def actuator_limits(model, max_rate: float | None = None, max_torque: float | None = None) -> ActuatorLimits:
    """The limits of the arm joints of Pinocchio ``model``: ``max_rate`` [rad/s] and ``max_torque`` [N m] on every
    joint where given, else each joint's URDF ``<limit velocity effort>`` (module doc)."""

    def bound(flag: float | None, urdf: np.ndarray) -> tuple[np.ndarray, str]:
        if flag is not None:
            return np.full(urdf.shape, float(flag)), "flag"
        values = declared(urdf)
        return values, "urdf" if np.isfinite(values).any() else "none"

    rate, rate_source = bound(max_rate, np.asarray(model.velocityLimit, dtype=float)[ARM_V])
    torque, torque_source = bound(max_torque, np.asarray(model.effortLimit, dtype=float)[ARM_V])
    return ActuatorLimits(rate, torque, rate_source, torque_source)
