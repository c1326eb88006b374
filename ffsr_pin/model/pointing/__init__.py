"""Pointing constraints of the spacecraft base, one class per file (see :mod:`.base`).

- :class:`~.keep_in.KeepIn`: a body axis within a cone about an inertial direction (an antenna);
- :class:`~.keep_out.KeepOut`: a body axis out of a cone about an inertial direction (a star tracker).

Every command honours them: an initial attitude is admissible only if every margin stays ≥ 0 along the whole
motion. :func:`margins_deg` evaluates a list of them on a batch of attitudes.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ffsr_pin.model.pointing.base import PointingConstraint, angles_deg, unit
from ffsr_pin.model.pointing.keep_in import KeepIn
from ffsr_pin.model.pointing.keep_out import KeepOut

POINTING_KINDS = {"keep_in": KeepIn, "keep_out": KeepOut}


def margins_deg(constraints: Sequence[PointingConstraint], rotations: np.ndarray) -> np.ndarray:
    """Margins [deg] of each constraint at each attitude: (..., C) for rotations (..., 3, 3)."""
    rotations = np.asarray(rotations, dtype=float)
    if not constraints:
        return np.zeros(rotations.shape[:-2] + (0,))
    return np.stack([np.asarray(c.margin_deg(rotations), dtype=float) for c in constraints], axis=-1)


__all__ = ["KeepIn", "KeepOut", "POINTING_KINDS", "PointingConstraint", "angles_deg", "margins_deg", "unit"]
