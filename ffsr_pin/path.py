"""Compatibility names: the straight line is :class:`ffsr_pin.paths.Line`; the time law lives in
:mod:`ffsr_pin.paths.timelaw`."""

from ffsr_pin.paths import Line as StraightPath
from ffsr_pin.paths import quintic_acceleration, quintic_fraction, quintic_rate, quintic_time

__all__ = ["StraightPath", "quintic_fraction", "quintic_rate", "quintic_acceleration", "quintic_time"]
