"""Keep-out cone: a body axis beyond ``limit_deg`` of an inertial direction (a star tracker away from the Sun)."""

from __future__ import annotations

from dataclasses import dataclass

from ffsr_pin.model.pointing.base import PointingConstraint, vector_text


@dataclass(frozen=True, eq=False)
class KeepOut(PointingConstraint):
    """margin = angle(R0·a, d) − beyond_deg [deg]: positive while the axis is outside the cone."""

    kind = "keep_out"

    def margin_from_angle(self, angle_deg):
        return angle_deg - self.limit_deg

    def describe(self) -> str:
        return f"{self.name}: body axis {vector_text(self.body_axis)} beyond {self.limit_deg:g}° of {vector_text(self.direction)}"
