"""Keep-in cone: a body axis within ``limit_deg`` of an inertial direction (an antenna towards the Earth)."""

from __future__ import annotations

from dataclasses import dataclass

from ffsr_pin.model.pointing.base import PointingConstraint, vector_text


@dataclass(frozen=True, eq=False)
class KeepIn(PointingConstraint):
    """margin = within_deg − angle(R0·a, d) [deg]: positive while the axis is inside the cone."""

    kind = "keep_in"

    def margin_from_angle(self, angle_deg):
        return self.limit_deg - angle_deg

    def describe(self) -> str:
        return f"{self.name}: body axis {vector_text(self.body_axis)} within {self.limit_deg:g}° of {vector_text(self.direction)}"
