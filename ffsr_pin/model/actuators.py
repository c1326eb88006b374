"""The actuator limits a motion is judged against: every |q̇_i| and |τ_i|, joint by joint.

A robot's URDF declares what its actuators can do (``<limit velocity="…" effort="…"/>`` on each joint, Pinocchio's
``model.velocityLimit`` and ``model.effortLimit``). A motion is bounded by each joint's own declared limits when no
``max_rate`` / ``max_torque`` is given (the commands' flags); a flag replaces the URDF's bound on every joint by its
one number. A joint without a declared limit (Pinocchio's default, the largest double; or a zero or negative value)
is not bounded, and the JSON's ``limits`` says so, so that no verdict claims more than was checked.

- ``ffsr capture``: T is the target's clock, not a duration the planner may stretch. A window that starts a few
  milliseconds from now asks for an approach in milliseconds, with joint rates of thousands of rad/s and torques of
  10⁸ N m: not flyable, whatever its DS margin, so the limits judge the window.
- ``ffsr reorient`` and ``ffsr mission``: with a flag, T is the shortest duration that meets it; without one, the
  URDF's limits only lengthen the default T (:meth:`ActuatorLimits.duration_for`: rates scale as 1/T and, from
  rest to rest without momentum, torques as 1/T²), and a duration given that breaks them is refused.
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

    @property
    def bounded(self) -> bool:
        return self.rate_bounded or self.torque_bounded

    def torque_exceeded(self, max_abs_torque: np.ndarray) -> bool:
        """Whether a motion's peak |τ_i| (n,) exceeds the bound of any joint (with a 1e-6 relative slack); a peak
        that is not a number exceeds a bound."""
        return _exceeded(max_abs_torque, self.torque)

    def rate_exceeded(self, max_abs_rate: np.ndarray) -> bool:
        """Whether a motion's peak |q̇_i| (n,) exceeds the bound of any joint (as :meth:`torque_exceeded`)."""
        return _exceeded(max_abs_rate, self.rate)

    def within(self, max_abs_rate: np.ndarray, max_abs_torque: np.ndarray, slack: float = 1.0) -> bool:
        """Whether the peaks (n,) each) are at most ``slack`` times every joint's bounds."""
        return bool(
            np.all(np.asarray(max_abs_rate, dtype=float) <= slack * self.rate)
            and np.all(np.asarray(max_abs_torque, dtype=float) <= slack * self.torque)
        )

    def duration_for(self, duration: float, max_abs_rate: np.ndarray, max_abs_torque: np.ndarray) -> float:
        """The shortest duration [s] at which a motion of ``duration`` [s] with these peaks (n,) each) meets every
        bound, the same path in joint space retimed: rates scale as 1/T, torques from rest to rest without
        momentum as 1/T² (max over the bounded joints of T·|q̇_i|/rate_i and T·√(|τ_i|/torque_i)); 0 when
        nothing is bounded; inf when a peak is not finite (no duration meets it)."""
        if not (np.all(np.isfinite(max_abs_rate)) and np.all(np.isfinite(max_abs_torque))):
            return float("inf")
        rate_ratio = np.asarray(max_abs_rate, dtype=float) / self.rate
        torque_ratio = np.asarray(max_abs_torque, dtype=float) / self.torque
        return float(duration * max(0.0, np.max(rate_ratio), np.sqrt(np.max(torque_ratio))))

    def worst(self, max_abs_rate: np.ndarray, max_abs_torque: np.ndarray) -> tuple[str, int, float, float]:
        """(``"rate"`` or ``"torque"``, the joint's index, its peak, its bound) of the joint furthest over its bound
        (relative to it): what a refusal names."""
        rate, torque = _ratios(max_abs_rate, self.rate), _ratios(max_abs_torque, self.torque)
        if np.max(rate) >= np.max(torque):
            j = int(np.argmax(rate))
            return "rate", j, float(max_abs_rate[j]), float(self.rate[j])
        j = int(np.argmax(torque))
        return "torque", j, float(max_abs_torque[j]), float(self.torque[j])

    @classmethod
    def from_json(cls, data: dict) -> ActuatorLimits:
        """The limits :meth:`to_json` gave (None: not bounded)."""

        def bounds(values: list) -> np.ndarray:
            return np.array([np.inf if x is None else float(x) for x in values])

        return cls(
            bounds(data["max_joint_rate"]), bounds(data["max_joint_torque"]), data["rate_source"], data["torque_source"]
        )

    def breach(self, max_abs_rate: np.ndarray, max_abs_torque: np.ndarray, names: list[str]) -> str:
        """What breaks a bound (the joint furthest over, its peak and bound, and where the bound comes from), or ""
        when every peak (n,) each) is within (with a 1e-6 relative slack)."""
        if not (self.rate_exceeded(max_abs_rate) or self.torque_exceeded(max_abs_torque)):
            return ""
        kind, joint, peak, bound = self.worst(max_abs_rate, max_abs_torque)
        symbol, unit = ("|q̇|", "rad/s") if kind == "rate" else ("|τ|", "N m")
        source = self.rate_source if kind == "rate" else self.torque_source
        whose = (
            f"its URDF <limit {'velocity' if kind == 'rate' else 'effort'}>" if source == "urdf" else f"the max {kind}"
        )
        name = names[joint] if joint < len(names) else f"joint {joint + 1}"
        return f"{symbol} of {name} up to {peak:.4g} {unit} > {bound:g} {unit} ({whose})"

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


def _ratios(peaks: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """Each peak over its bound: 0 where nothing bounds the joint, inf for a bounded joint's peak that is NaN."""
    peaks = np.asarray(peaks, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.where(np.isfinite(bounds), peaks / bounds, 0.0)
    return np.where(np.isnan(ratio), np.inf, ratio)


def _exceeded(peaks: np.ndarray, bounds: np.ndarray) -> bool:
    return bool(np.any(_ratios(peaks, bounds) > 1.0 + 1e-6))
