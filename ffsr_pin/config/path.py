"""``path:``: the end-effector's path (any type of :data:`ffsr_pin.paths.PATH_TYPES`), its duration and the
orientation of a 6-D task. Points [m] are in the inertial frame, origin at the system CM.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ffsr_pin.config.values import DURATION_RANGE, MAX_ANGLE, MAX_COORDINATE, require_number, section, vector
from ffsr_pin.errors import ConfigError
from ffsr_pin.paths.orientation import orientation_modes
from ffsr_pin.quoting import quoted

KNOWN = {"type", "points", "start", "end", "duration", "orientation", "end_rpy", "rpy"}


@dataclass
class PathConfig:
    """``type`` names a class of :data:`ffsr_pin.paths.PATH_TYPES`; ``points`` [m] define it (a line: A, B)."""

    points: list[list[float]]
    type: str = "line"
    duration: float = 10.0
    orientation: str = "free"  # free: position task; hold / slerp / waypoints: 6-D task (orientation too)
    end_rpy: list[float] | None = None  # [rad] the end-effector's orientation at B, for slerp
    rpy: list[list[float]] | None = None  # [rad] one orientation per point after the start, for waypoints

    @property
    def start(self) -> list[float]:
        return self.points[0]

    @property
    def end(self) -> list[float]:
        return self.points[-1]

    def point_names(self) -> list[str]:
        """How each defining point is called in messages: ``path.start``/``path.end`` or ``path.points[k]``."""
        if self.type == "line" and len(self.points) == 2:
            return ["path.start", "path.end"]
        return [f"path.points[{k}]" for k in range(len(self.points))]


def _path_points(path: dict, source: str) -> tuple[list[list[float]], str]:
    """(points, type) of the ``path:`` section: ``start``/``end`` (a line) or ``type`` with ``points``.

    The geometric checks (enough points, no repeated consecutive points, an arc's points not collinear) are
    the path class's own, run when the problem builds it.
    """
    from ffsr_pin.paths import PATH_TYPES

    kind = path.get("type", "line")
    if not isinstance(kind, str) or kind not in PATH_TYPES:
        raise ConfigError(f"{source}: path.type {quoted(kind)} is unknown; choose one of {', '.join(PATH_TYPES)}")
    if "points" in path:
        if "start" in path or "end" in path:
            raise ConfigError(f"{source}: give either path.points or path.start / path.end, not both")
        raw = path["points"]
        if not isinstance(raw, list):
            raise ConfigError(
                f"{source}: path.points must be a list of points, each of 2 or 3 coordinates [m], got {quoted(raw)}"
            )
        points = [vector(p, f"{source}: path.points[{k}]", (2, 3), MAX_COORDINATE, " m") for k, p in enumerate(raw)]
        sizes = {len(p) for p in points}
        if len(sizes) > 1:
            raise ConfigError(
                f"{source}: path.points mixes points of {' and '.join(map(str, sorted(sizes)))} coordinates; give all 2 or all 3"
            )
        return points, kind
    if kind != "line":
        raise ConfigError(f"{source}: path.type {kind} needs path.points (a list of points [m])")
    for key in ("start", "end"):
        if key not in path:
            raise ConfigError(f"{source}: missing path.{key} (a list of 2 or 3 coordinates [m])")
    start = vector(path["start"], f"{source}: path.start", (2, 3), MAX_COORDINATE, " m")
    end = vector(path["end"], f"{source}: path.end", (2, 3), MAX_COORDINATE, " m")
    if len(start) != len(end):
        raise ConfigError(f"{source}: path.start has {len(start)} coordinates but path.end has {len(end)}")
    if math.dist(start, end) < 1e-9:
        raise ConfigError(f"{source}: path.start {start} and path.end {end} coincide: the path has zero length")
    return [start, end], kind


def parse_path(data: dict, source: str) -> PathConfig:
    """The ``path:`` section: its points and type, duration [s] and orientation mode."""
    path = section(data, "path", source, KNOWN)
    points, kind = _path_points(path, source)
    duration = require_number(path.get("duration", 10.0), f"{source}: path.duration", DURATION_RANGE[1], " s")
    if not DURATION_RANGE[0] <= duration <= DURATION_RANGE[1]:
        raise ConfigError(
            f"{source}: path.duration must be positive, from {DURATION_RANGE[0]:g} to {DURATION_RANGE[1]:g} [s], got {duration:g}"
        )
    orientation = path.get("orientation", "free")
    modes = orientation_modes()  # the registry of ffsr_pin.paths.orientation
    if orientation not in modes:
        raise ConfigError(
            f"{source}: path.orientation {quoted(orientation)} is unknown; choose {', '.join(modes[:-1])} or {modes[-1]}"
        )
    end_rpy = path.get("end_rpy")
    end_rpy = None if end_rpy is None else vector(end_rpy, f"{source}: path.end_rpy", (3,), MAX_ANGLE, " rad")
    if orientation == "slerp" and end_rpy is None:
        raise ConfigError(
            f"{source}: path.orientation slerp needs path.end_rpy, the end-effector's roll-pitch-yaw at B [rad]"
        )
    rpy = path.get("rpy")
    if rpy is not None:
        if not isinstance(rpy, list):
            raise ConfigError(f"{source}: path.rpy must be a list of [r, p, y] [rad], one per point after the start")
        rpy = [vector(v, f"{source}: path.rpy[{k}]", (3,), MAX_ANGLE, " rad") for k, v in enumerate(rpy)]
    for key, value, mode in (("end_rpy", end_rpy, "slerp"), ("rpy", rpy, "waypoints")):
        if value is not None and orientation != mode:
            raise ConfigError(
                f"{source}: path.{key} is used only by path.orientation {mode}, and the orientation is {orientation}; "
                f"remove path.{key}, or set path.orientation: {mode}"
            )
    if orientation == "waypoints" and (rpy is None or len(rpy) != len(points) - 1):
        raise ConfigError(
            f"{source}: path.orientation waypoints needs path.rpy with one [r, p, y] [rad] per point after the start "
            f"({len(points) - 1}), got {0 if rpy is None else len(rpy)}"
        )
    return PathConfig(points=points, type=kind, duration=duration, orientation=orientation, end_rpy=end_rpy, rpy=rpy)
