"""``pointing:``: the base's pointing limits, a list of keep-in and keep-out cones (:mod:`ffsr_pin.model.pointing`)::

    pointing:
      - name: antenna
        body_axis: [0, 0, 1]        # in the base frame
        toward: [0, 0, 1]           # inertial direction
        within_deg: 40              # keep-in cone [deg]
      - name: star tracker
        body_axis: [1, 0, 0]
        away_from: [0.6, 0.8, 0]
        beyond_deg: 30              # keep-out cone [deg]

Each entry is a keep-in cone (``toward`` with ``within_deg``) or a keep-out one (``away_from`` with
``beyond_deg``); the vectors are normalised, a zero vector is refused, the angle lies in (0°, 180°). A planar
robot's vectors lie in its plane (2 entries, or 3 with z = 0: checked when the robot is known, by
:func:`check_planar`). Unknown keys are refused, and names must differ.
"""

from __future__ import annotations

from typing import Any

from ffsr_pin.config.values import check_keys, require_number, vector
from ffsr_pin.errors import ConfigError
from ffsr_pin.model.pointing import KeepIn, KeepOut, PointingConstraint, unit
from ffsr_pin.quoting import quoted

KNOWN = {"name", "body_axis", "toward", "within_deg", "away_from", "beyond_deg"}
CONES = {"toward": ("within_deg", KeepIn), "away_from": ("beyond_deg", KeepOut)}


def _direction(entry: dict, key: str, where: str) -> Any:
    values = vector(entry.get(key), f"{where}.{key}", (2, 3))
    try:
        return unit(values, f"{where}.{key}")
    except ValueError as error:
        raise ConfigError(str(error)) from None


def parse_constraint(entry: Any, where: str, default_name: str) -> PointingConstraint:
    """One entry of ``pointing:``; ``where`` names it in errors (``file: pointing[0]``)."""
    if not isinstance(entry, dict):
        raise ConfigError(
            f"{where} must be a mapping with body_axis and toward/within_deg or away_from/beyond_deg, got {quoted(entry)}"
        )
    check_keys(entry, KNOWN, where)
    name = entry.get("name", default_name)
    if not isinstance(name, str) or not name.strip():
        raise ConfigError(f"{where}.name must be a non-empty text, got {quoted(name)}")
    if "body_axis" not in entry:
        raise ConfigError(f"{where}: missing body_axis, the base-frame axis the cone applies to")
    cones = [key for key in CONES if key in entry]
    if len(cones) != 1:
        raise ConfigError(
            f"{where}: give either toward with within_deg (keep-in) or away_from with beyond_deg (keep-out)"
        )
    direction_key = cones[0]
    angle_key, kind = CONES[direction_key]
    other_angle = next(a for a, _ in CONES.values() if a != angle_key)
    if other_angle in entry:
        raise ConfigError(f"{where}.{other_angle} does not go with {direction_key}; use {angle_key}")
    if angle_key not in entry:
        raise ConfigError(f"{where}: {direction_key} needs {angle_key}, the cone's half-angle [deg]")
    angle = require_number(entry[angle_key], f"{where}.{angle_key}")
    if not 0.0 < angle < 180.0:
        raise ConfigError(f"{where}.{angle_key} is {angle:g}; it must lie strictly between 0 and 180 [deg]")
    return kind(
        name=name.strip(),
        body_axis=_direction(entry, "body_axis", where),
        direction=_direction(entry, direction_key, where),
        limit_deg=angle,
    )


def parse_pointing(data: dict, source: str) -> tuple[PointingConstraint, ...]:
    """The optional ``pointing:`` list (empty when absent)."""
    entries = data.get("pointing")
    if entries is None:
        return ()
    if not isinstance(entries, list):
        raise ConfigError(
            f"{source}: pointing must be a list of cones (name, body_axis, toward/within_deg or away_from/beyond_deg), got {quoted(entries)}"
        )
    constraints = tuple(
        parse_constraint(e, f"{source}: pointing[{i}]", f"pointing {i + 1}") for i, e in enumerate(entries)
    )
    names = [c.name for c in constraints]
    for i, name in enumerate(names):
        if name in names[:i]:
            raise ConfigError(f"{source}: pointing[{i}].name {quoted(name)} is used twice; give each cone its own name")
    return constraints


def check_planar(constraints: tuple[PointingConstraint, ...], source: str) -> None:
    """A planar base turns about z only: its cones' vectors must lie in the xy-plane."""
    for i, c in enumerate(constraints):
        for key, v in (("body_axis", c.body_axis), ("toward" if c.kind == "keep_in" else "away_from", c.direction)):
            if abs(v[2]) > 1e-12:
                raise ConfigError(
                    f"{source}: pointing[{i}].{key} has a z component but the robot is planar: give a direction in the xy-plane"
                )
