"""A pointing constraint of the spacecraft base: a body axis against an inertial direction.

A real base has pointing limits that hold for the whole motion (the base turns while the arm follows the
path): an antenna must keep within a cone about the Earth direction (:class:`~.keep_in.KeepIn`), a star tracker
must stay out of a cone about the Sun (:class:`~.keep_out.KeepOut`). Each constraint is one number per
attitude, :meth:`PointingConstraint.margin_deg`, positive inside the allowed set and negative outside, so the
followers treat it like the singularity margin: sampled along the motion, an event where it falls through 0.

R0 maps base-frame vectors to the inertial frame (see :mod:`ffsr_pin.model.attitude`), so the body axis a
points along R0·a in the inertial frame, and the angle that matters is angle(R0·a, d) [deg].
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np


def unit(vector, what: str = "vector") -> np.ndarray:
    """``vector`` as a unit 3-vector (2 entries: in the xy-plane); a ValueError for a zero or non-finite one."""
    v = np.zeros(3)
    given = np.asarray(vector, dtype=float).ravel()
    if given.size not in (2, 3):
        raise ValueError(f"{what} must have 2 or 3 entries, got {given.size}")
    v[: given.size] = given
    norm = float(np.linalg.norm(v))
    if not np.isfinite(norm) or norm == 0.0:
        raise ValueError(f"{what} is {given.tolist()}; give a non-zero direction")
    return v / norm


def angles_deg(rotations: np.ndarray, body_axis: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """angle(R0·a, d) [deg] for one rotation (3, 3) or a batch (..., 3, 3), by atan2 (accurate near 0° and 180°)."""
    axis = np.einsum("...ij,j->...i", np.asarray(rotations, dtype=float), body_axis)
    cosine = axis @ direction
    sine = np.linalg.norm(np.cross(axis, direction), axis=-1)
    return np.degrees(np.arctan2(sine, cosine))


@dataclass(frozen=True)
class PointingConstraint(ABC):
    """A body axis ``body_axis`` (base frame, unit) measured against an inertial ``direction`` (unit).

    Subclasses give :meth:`margin_deg` from the angle and a ``limit_deg`` ∈ (0°, 180°).
    """

    name: str
    body_axis: np.ndarray
    direction: np.ndarray
    limit_deg: float

    kind = "pointing"
    """``keep_in`` or ``keep_out``, for reports and JSON."""

    def angle_deg(self, R0: np.ndarray) -> np.ndarray | float:
        """angle(R0·a, d) [deg], for one R0 (3, 3) (a float) or a batch (..., 3, 3)."""
        out = angles_deg(R0, self.body_axis, self.direction)
        return float(out) if np.ndim(out) == 0 else out

    def margin_deg(self, R0: np.ndarray) -> np.ndarray | float:
        """How far [deg] the attitude R0 (3, 3), or each of a batch (..., 3, 3), is inside the allowed set
        (negative: outside, by that much)."""
        return self.margin_from_angle(self.angle_deg(R0))

    @abstractmethod
    def margin_from_angle(self, angle_deg):
        """The margin [deg] for an angle [deg] between R0·a and d."""

    @abstractmethod
    def describe(self) -> str:
        """One line: what must hold, e.g. ``antenna: z within 40° of [0, 0, 1]``."""

    def theta0_interval_deg(self) -> list[float] | None:
        """For a planar base (a and d in the xy-plane): the θ0 [deg] where the constraint holds at one instant,
        as ``[from, to]`` counter-clockwise in [0, 360) (from > to wraps through 0) — the allowed interval of a
        keep-in cone, the complement of a keep-out one. None when a or d leaves the plane."""
        if abs(self.body_axis[2]) > 1e-12 or abs(self.direction[2]) > 1e-12:
            return None
        centre = np.degrees(
            np.arctan2(self.direction[1], self.direction[0]) - np.arctan2(self.body_axis[1], self.body_axis[0])
        )
        if self.kind == "keep_in":
            lo, hi = centre - self.limit_deg, centre + self.limit_deg
        else:
            lo, hi = centre + self.limit_deg, centre + 360.0 - self.limit_deg
        return [float(lo % 360.0), float(hi % 360.0)]

    def to_json(self) -> dict:
        return {
            "name": self.name,
            "kind": self.kind,
            "body_axis": [float(x) for x in self.body_axis],
            "direction": [float(x) for x in self.direction],
            "limit_deg": float(self.limit_deg),
        }

    def __eq__(self, other: object) -> bool:  # arrays: compare by value
        return (
            type(other) is type(self)
            and other.name == self.name
            and np.array_equal(other.body_axis, self.body_axis)
            and np.array_equal(other.direction, self.direction)
            and other.limit_deg == self.limit_deg
        )

    def __hash__(self) -> int:
        return hash((type(self).__name__, self.name, tuple(self.body_axis), tuple(self.direction), self.limit_deg))


def vector_text(v: np.ndarray) -> str:
    return "[" + ", ".join(f"{x:.4g}" for x in v) + "]"
