"""``capture:``, the settings of ``ffsr capture`` (issue 29: meet the target's grasp point at a chosen time)::

    capture:
      window: [4.0, 12.0]        # [T_min, T_max] [s]: the capture times T that are scanned
      samples: 64                # values of T, evenly spread over the window (ends included)
      objective: margin          # margin | base_rate | impulse: how the best (T, attitude) is chosen
      track_s: 0.0               # [s] the end-effector tracks the grasp point this long after T, then grasps
      task: position             # position (the grasp point) | pose (also the grasp frame's orientation);
                                 # default: pose when path.orientation is not free, else position
      start: path                # path: the approach starts at path.start; posture: where initial.q puts it
      grasp: weld                # weld: the grasp closes rigidly (6-D, 3-D in the plane); point: linear rows first
      braking_s: 5.0             # [s] the braking's duration when no torque limit asks for the shortest within it
      berth:                     # optional: after the braking, a path in the chaser's BASE frame (a berthing)
        path: {start: braking, end: [1.0, 0.4], duration: 20.0}   # any path: section, points [m] in the base frame

The section is read from the configuration's parsed YAML (``Config.raw``) when a capture is asked for, so the other
commands never look at it. A window with T_min ≤ 0 or T_min ≥ T_max is refused, in one line naming the key.

``capture.berth.path`` is read as a ``path:`` section is (:func:`ffsr_pin.config.path.parse_path`: a line by
``start``/``end``, or ``type`` and ``points``, and ``duration``), but its points are the end-effector's position
*relative to the chaser's base, in the base frame* ⁰(r_E − r_0): a path fixed on the chaser, carried along as the
stack drifts and turns (what a berthing fixture on the base is). Only position tasks (``orientation: free``).
Its start (``start``, or the first of ``points``) may be ``braking``: the berthing then begins wherever the braking
leaves the end-effector, which moves with the chosen T, attitude and torque limit; a start given as a point must lie
within 1 mm of it.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from ffsr_pin.config.path import PathConfig, parse_path
from ffsr_pin.config.values import DURATION_RANGE, check_keys, positive_int, require_number, section, vector
from ffsr_pin.errors import ConfigError
from ffsr_pin.quoting import quoted, shortened

KNOWN = {"window", "samples", "objective", "track_s", "task", "start", "grasp", "braking_s", "berth"}
BERTH_KNOWN = {"path"}
OBJECTIVES = ("margin", "base_rate", "impulse")
"""``margin``: the largest min |measure| along the approach; ``base_rate``: the smallest peak base angular rate
along it; ``impulse``: the least angular impulse the contact passes to the base, the jump of its angular velocity
(Ma, Flores-Abad & Pham: the least impulse passed on)."""
TASKS = ("position", "pose")
STARTS = ("path", "posture")
GRASPS = ("weld", "point")
MAX_SAMPLES = 4096
"""Most values of T in one window."""
MAX_TIME_S = 1000.0
"""[s] the longest time of the section: T_max, ``track_s``, ``braking_s`` and the berthing's duration. The capture's
integrations grow with the time they cover (a 1000-s braking takes 20 s here, a 10^4-s one more than 200 s, and
its ABA replay leaves the plan by metres), so longer is refused before anything is computed."""


@dataclass(frozen=True)
class CaptureConfig:
    """The parsed ``capture:`` section (module doc); times in seconds."""

    window: tuple[float, float]
    samples: int = 64
    objective: str = "margin"
    track_s: float = 0.0
    task: str = "position"
    start: str = "path"
    grasp: str = "weld"
    braking_s: float = 5.0
    berth: PathConfig | None = None
    """The berthing path after the braking (``capture.berth.path``, base frame), or None."""
    berth_from_braking: bool = False
    """The berthing path's start is ``braking``: wherever the braking leaves the end-effector (its first point as
    parsed is a stand-in)."""


def written(value) -> str:
    """A number of the YAML as the user wrote it: the text PyYAML left a string (``1e-3``, ``-1e400``) as it is, a
    parsed number by its shortest repr (``-1.23456789``, not ``:g``'s ``-1.23457``)."""
    return shortened(value) if isinstance(value, str) else quoted(value)


def _at_most(value: float, text: str, where: str) -> None:
    if value > MAX_TIME_S:
        raise ConfigError(
            f"{where} is {text} s; a capture's times are at most {MAX_TIME_S:g} s (its integrations grow with them): "
            "give a shorter one"
        )


def _choice(value, where: str, choices: tuple[str, ...]) -> str:
    if value not in choices:
        raise ConfigError(f"{where} {quoted(value)} is unknown; choose one of {', '.join(choices)}")
    return value


def default_task(data: dict) -> str:
    """``pose`` when the configuration's path is a pose task (``path.orientation`` other than free), else ``position``."""
    raw = data.get("path")
    path = raw if isinstance(raw, dict) else {}
    return "position" if path.get("orientation", "free") == "free" else "pose"


def parse_capture(data: dict, source: str) -> CaptureConfig:
    """The ``capture:`` section of a configuration (a parsed YAML mapping); one ConfigError per bad key."""
    if data.get("capture") is None:
        raise ConfigError(
            f"{source}: missing section 'capture:'; `ffsr capture` needs at least capture.window: [T_min, T_max] [s]"
        )
    capture = section(data, "capture", source, KNOWN)
    if "window" not in capture:
        raise ConfigError(f"{source}: missing capture.window: [T_min, T_max], the capture times to scan [s]")
    low, high = vector(capture["window"], f"{source}: capture.window", (2,), DURATION_RANGE[1], " s")
    written_low, written_high = (written(x) for x in capture["window"])
    if low < DURATION_RANGE[0]:
        raise ConfigError(
            f"{source}: capture.window starts at T_min = {written_low} s; the approach needs time: give T_min ≥ "
            f"{DURATION_RANGE[0]:g} s, the shortest path duration"
        )
    if low >= high:
        raise ConfigError(f"{source}: capture.window [{written_low}, {written_high}] s is empty: give T_min < T_max")
    _at_most(high, written_high, f"{source}: capture.window's T_max")
    samples = positive_int(capture, "samples", 64, f"{source}: capture.samples")
    if samples > MAX_SAMPLES:
        raise ConfigError(f"{source}: capture.samples is {samples}; at most {MAX_SAMPLES} values of T are scanned")
    track = require_number(capture.get("track_s", 0.0), f"{source}: capture.track_s", DURATION_RANGE[1], " s")
    if track < 0.0:
        raise ConfigError(f"{source}: capture.track_s must be 0 or more seconds, got {written(capture.get('track_s'))}")
    _at_most(track, written(capture.get("track_s")), f"{source}: capture.track_s")
    braking = require_number(capture.get("braking_s", 5.0), f"{source}: capture.braking_s", DURATION_RANGE[1], " s")
    if braking <= 0.0:
        raise ConfigError(
            f"{source}: capture.braking_s must be a positive number of seconds, got {written(capture.get('braking_s'))}"
        )
    _at_most(braking, written(capture.get("braking_s")), f"{source}: capture.braking_s")
    return CaptureConfig(
        window=(low, high),
        samples=samples,
        objective=_choice(capture.get("objective", "margin"), f"{source}: capture.objective", OBJECTIVES),
        track_s=track,
        task=_choice(capture.get("task", default_task(data)), f"{source}: capture.task", TASKS),
        start=_choice(capture.get("start", "path"), f"{source}: capture.start", STARTS),
        grasp=_choice(capture.get("grasp", "weld"), f"{source}: capture.grasp", GRASPS),
        braking_s=braking,
        berth=parse_berth(capture, source),
        berth_from_braking=berth_starts_at_braking(capture),
    )


def berth_starts_at_braking(capture: dict) -> bool:
    """Whether ``capture.berth.path`` starts with ``braking`` (its ``start``, or its first point): the berthing then
    begins wherever the braking leaves the end-effector, which depends on the chosen T and attitude."""
    berth = capture.get("berth")
    path = berth.get("path") if isinstance(berth, dict) else None
    if not isinstance(path, dict):
        return False
    points = path.get("points")
    first = points[0] if isinstance(points, list) and points else path.get("start")
    return first == "braking"


def _stand_in(following) -> list[float]:
    """A point one metre beside ``following`` (the point after ``braking``), for the path's checks; any point when
    ``following`` is not a list of finite numbers, so that its own check names it (``end``, ``points[1]``), not the
    stand-in's key."""
    try:
        numbers = [float(x) for x in following]
        if (
            len(numbers) in (2, 3)
            and all(math.isfinite(x) for x in numbers)
            and not any(isinstance(x, bool) for x in following)
        ):
            return [x + (1.0 if k == 0 else 0.0) for k, x in enumerate(numbers)]
    except (TypeError, ValueError):
        pass
    size = len(following) if isinstance(following, list) and len(following) in (2, 3) else 2
    return [0.0] * size


def parse_berth(capture: dict, source: str) -> PathConfig | None:
    """``capture.berth`` (module doc), or None when absent: its ``path`` is a ``path:`` section, whose messages
    name ``capture.berth.path``."""
    if capture.get("berth") is None:
        return None
    berth = capture["berth"]
    if not isinstance(berth, dict):
        raise ConfigError(f"{source}: capture.berth must be a mapping with path:, got {quoted(berth)}")
    check_keys(berth, BERTH_KNOWN, source, "capture.berth")
    if berth.get("path") is None:
        raise ConfigError(
            f"{source}: capture.berth needs path:, the end-effector's path in the chaser's base frame "
            "(start/end or type/points [m], duration [s])"
        )
    section = berth["path"]
    if berth_starts_at_braking(capture):  # a stand-in start, one metre beside the next point, for the checks
        section = dict(section)
        key, points = ("start", None) if "points" not in section else ("points", list(section["points"]))
        following = section.get("end") if points is None else (points[1] if len(points) > 1 else None)
        stand_in = _stand_in(following)
        if points is None:
            section[key] = stand_in
        else:
            section[key] = [stand_in, *points[1:]]
    try:
        path = parse_path({"path": section}, source)
    except ConfigError as error:  # parse_path names the keys path.*: they are capture.berth.path.* here
        raise ConfigError(re.sub(r"(?<![\w.])path([.:'])", r"capture.berth.path\1", str(error))) from None
    raw_path = berth["path"] if isinstance(berth["path"], dict) else {}
    _at_most(path.duration, written(raw_path.get("duration", path.duration)), f"{source}: capture.berth.path.duration")
    if path.orientation != "free":
        raise ConfigError(
            f"{source}: capture.berth.path.orientation is {path.orientation}; a berthing path is a position task "
            "in the base frame: remove it (free)"
        )
    return path
