"""A campaign file -> its cases: one base configuration and the axes it sweeps.

A campaign asks one question many times: which initial attitudes are admissible (section IV/V), for every
combination of path, margin S0, momentum h_CM, robot and number of attitudes. The file (YAML; paths are
relative to it)::

    description: Example 2 under momentum     # optional
    configuration: example2.yaml               # the base configuration
    chunk: 256                                 # attitudes per task (default 256)
    samples: 512                               # attitudes per case (default: the configuration's scan.samples)
    axes:                                      # the cases are the Cartesian product of the axes
      path:                                    # each entry replaces the whole path: section (optional name:)
        - {name: A-B, start: [1.0, 0.0, 0.0], end: [-0.5, 0.8, 0.3317], duration: 200.0}
      singularity.margin: [-5.0, -10.0]        # S0, on the measure's scale
      momentum: [[0, 0, 0], [0, 0, 0.5]]       # h_CM [N m s]
      robot: [other.yaml, ../robots/x.urdf]    # a configuration (its robot:, base:, arm:, initial:,
                                               # singularity:, redundancy:) or a URDF
      samples: [64, 256]
      redundancy.start: [max_measure, first]   # also redundancy.null_space, redundancy.gain (a redundant arm)
      pointing:                                # each entry replaces the pointing: list (the base's cones)
        - []                                   # none
        - [{name: antenna, body_axis: [0, 0, 1], toward: [0, 0, 1], within_deg: 60}]
        - {name: wide, cones: [{name: antenna, body_axis: [0, 0, 1], toward: [0, 0, 1], within_deg: 80}]}
      target:                                  # a capture campaign (see below): each entry replaces these keys
        - {name: slow, angular_velocity_deg_s: [0, 0, 1.0]}    # of the target: section (name: labels the case)
    # or, instead of axes:, an explicit list:
    cases:
      - {name: slow, path: {...}, momentum: [0, 0, 0.1]}

A campaign that sweeps ``target`` is a capture campaign: its base configuration has ``target:`` and ``capture:``
sections, and each case runs the capture window (``ffsr capture``: every capture time with ``samples`` initial
attitudes, default :data:`CAPTURE_SAMPLES`, as one task) instead of a scan; the other axes combine with it as usual.

Each :class:`Case` is self-contained: the whole configuration mapping, the robot's URDF text (composed in
memory for a mounted arm) and every parameter, so a worker on another machine needs no file of the client.
Its ``key`` is a hash of what decides its samples (not of file locations), which lets a database be resumed.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import os
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ffsr_pin.config import Config, load_config, parse_config, read_yaml
from ffsr_pin.errors import CampaignError, FfsrError
from ffsr_pin.files import NOT_FOUND, file_problem
from ffsr_pin.model.robot import EXAMPLE_ROBOT_DATA_PREFIX

REDUNDANCY_AXES = ("redundancy.start", "redundancy.null_space", "redundancy.gain")
"""The keys of ``redundancy:`` (config/redundancy.py) a campaign may sweep, each on its own axis."""
AXES = ("path", "singularity.margin", "momentum", "robot", "samples", "pointing") + REDUNDANCY_AXES + ("target",)
"""The keys a campaign may sweep."""
CAPTURE_SAMPLES = 32
"""Initial attitudes per capture time in a capture campaign's case, unless ``samples`` says (``ffsr capture``'s)."""
CAMPAIGN_KEYS = {"description", "configuration", "chunk", "samples", "axes", "cases"}
DEFAULT_CHUNK = 256
"""Attitudes per task: a few seconds of work, large against Dask's per-task overhead (~1 ms)."""
ROBOT_SECTIONS = ("robot", "base", "arm", "initial", "singularity", "redundancy")
"""What a ``robot`` entry that is a configuration brings along: the inverse-kinematics branch and the measure
(with its margin) belong to the robot. A swept ``singularity.margin`` is applied after it."""


@dataclass(frozen=True, eq=False)
class Case:
    """One cell of a campaign: a whole configuration, its robot's URDF text, and its attitudes.

    Picklable and equal (and hashed) by ``key``, so a worker can cache the model it builds from it.
    """

    index: int
    name: str
    values: dict[str, Any]
    config_data: dict[str, Any]
    urdf_text: str
    end_effector: str
    planar: bool
    samples: int
    key: str
    capture: bool = False
    """The case runs the capture window (one task) rather than a scan of ``samples`` attitudes in chunks."""

    def __hash__(self) -> int:
        return hash(self.key)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Case) and other.key == self.key

    def config(self) -> Config:
        """The case's configuration, parsed from its mapping alone (no file is read)."""
        return parse_config(copy.deepcopy(self.config_data), f"case {self.name!r}", Path("."))

    def attitudes(self) -> np.ndarray:
        """The initial attitudes [e1, e2, e3, n] (samples×4): a θ0 grid if planar, a super-Fibonacci SO(3) grid if not."""
        from ffsr_pin.analysis.scan import theta0_grid
        from ffsr_pin.model import attitude as att
        from ffsr_pin.model.so3 import so3_grid

        if self.planar:
            return np.array([att.planar_quaternion(np.radians(t)) for t in theta0_grid(self.samples)])
        return so3_grid(self.samples)

    def params(self) -> dict[str, Any]:
        """What the database keeps of the case (JSON): the swept values and the whole configuration."""
        return {
            "values": self.values,
            "samples": self.samples,
            "planar": self.planar,
            "capture": self.capture,
            "configuration": self.config_data,
        }


@dataclass
class Campaign:
    """A parsed campaign file: its text and hash, the chunk size, the swept axes, and the cases."""

    source: str
    text: str
    hash: str
    chunk: int
    axes: list[str]
    cases: list[Case] = field(default_factory=list)

    def chunks(self, case: Case) -> int:
        """A case's tasks: its attitudes in chunks, or one for a capture case (its whole window)."""
        return 1 if case.capture else math.ceil(case.samples / self.chunk)

    @property
    def tasks(self) -> int:
        return sum(self.chunks(case) for case in self.cases)


@dataclass(frozen=True)
class CampaignSize:
    """How big a campaign is, counted from its axes' lengths before any case is built."""

    cases: int
    tasks: int
    samples: int
    """The largest number of attitudes of one case."""
    chunk: int


def shown(path: str | bytes | os.PathLike) -> str:
    """A file name as text that can be printed and stored: bytes that are not UTF-8 appear as ``\\xNN``."""
    return os.fsencode(path).decode("utf-8", "backslashreplace")


def _pointing_cones(value: Any, source: str) -> list:
    """A ``pointing`` axis entry's cones: a list of them (as under pointing:), none (null, []), or a mapping
    ``{name: label, cones: [...]}``."""
    if value is None:
        return []
    if isinstance(value, dict):
        unknown = sorted(set(value) - {"name", "cones"}, key=str)
        if unknown or not isinstance(value.get("cones", []), list):
            raise CampaignError(
                f"{source}: a pointing entry is a list of cones or a mapping {{name, cones: [...]}}, got {value!r}",
                "axis",
            )
        return value.get("cones") or []
    if isinstance(value, list):
        return value
    raise CampaignError(
        f"{source}: a pointing entry is a list of cones (as under pointing:) or null, got {value!r}", "axis"
    )


def _label(axis: str, value: Any, position: int) -> str:
    if axis == "pointing" and not isinstance(value, dict):
        names = [
            str(c.get("name", f"pointing {i + 1}")) if isinstance(c, dict) else "?" for i, c in enumerate(value or [])
        ]
        return "+".join(names) or "none"
    if isinstance(value, dict):
        return str(value.get("name", f"#{position}"))
    if isinstance(value, str) and axis == "robot":
        return Path(value).stem if not value.startswith(EXAMPLE_ROBOT_DATA_PREFIX) else value
    if isinstance(value, list):
        return "[" + ", ".join(f"{v:g}" if isinstance(v, (int, float)) else str(v) for v in value) + "]"
    return f"{value:g}" if isinstance(value, (int, float)) and not isinstance(value, bool) else str(value)


def _absolute(spec: str, folder: Path) -> str:
    """A URDF reference made independent of the folder it was written in."""
    if spec.startswith(EXAMPLE_ROBOT_DATA_PREFIX) or Path(spec).is_absolute():
        return spec
    return str((folder / spec).resolve())


def _robot_sections(entry: Any, base: dict, folder: Path, source: str) -> dict[str, Any]:
    """The robot, base, arm and initial sections a ``robot`` axis entry puts in place of the base's."""
    if isinstance(entry, str) and Path(entry).suffix.lower() in (".yaml", ".yml"):
        path = (folder / entry).resolve()
        other = load_config(path)  # checks the file; its relative paths are relative to it
        sections = {key: copy.deepcopy(other.raw[key]) for key in ROBOT_SECTIONS if key in other.raw}
        return _absolute_robot(sections, other.folder)
    if isinstance(entry, str):
        robot = dict(base.get("robot") or {})
        robot["urdf"] = _absolute(entry, folder)
        robot.pop("planar", None)
        sections = {"robot": robot}
        if "initial" in base:
            sections["initial"] = copy.deepcopy(base["initial"])
        return sections
    if isinstance(entry, dict):
        sections = {"robot": dict(entry)}
        if "initial" in base:
            sections["initial"] = copy.deepcopy(base["initial"])
        return _absolute_robot(sections, folder)
    raise CampaignError(
        f"{source}: a robot entry is a configuration file, a URDF or a robot: mapping, got {entry!r}", "axis"
    )


def _absolute_robot(sections: dict, folder: Path) -> dict:
    for section in ("robot", "arm"):
        if isinstance(sections.get(section), dict) and isinstance(sections[section].get("urdf"), str):
            sections[section]["urdf"] = _absolute(sections[section]["urdf"], folder)
    return sections


def _apply(base: dict, values: dict[str, Any], base_folder: Path, campaign_folder: Path, source: str) -> dict:
    """The base configuration mapping with a case's axis values put in."""
    data = _absolute_robot(copy.deepcopy(base), base_folder)
    for axis, value in sorted(values.items(), key=lambda item: item[0] != "robot"):  # the robot first
        if axis == "path":
            if not isinstance(value, dict):
                raise CampaignError(
                    f"{source}: a path entry is a mapping like the path: section, got {value!r}", "axis"
                )
            data["path"] = {k: copy.deepcopy(v) for k, v in value.items() if k != "name"}
        elif axis == "singularity.margin":
            data["singularity"] = dict(data.get("singularity") or {}, margin=value)
        elif axis == "momentum":
            data["momentum"] = value
        elif axis in REDUNDANCY_AXES:
            data["redundancy"] = dict(data.get("redundancy") or {}, **{axis.split(".", 1)[1]: value})
        elif axis == "robot":
            for key in ROBOT_SECTIONS:
                data.pop(key, None)
            data.update(_robot_sections(value, base, campaign_folder, source))
        elif axis == "samples":
            data["scan"] = dict(data.get("scan") or {}, samples=value)
        elif axis == "target":
            if not isinstance(value, dict) or not isinstance(data.get("target"), dict):
                raise CampaignError(
                    f"{source}: a target entry is a mapping of target: keys to replace "
                    f"(such as {{angular_velocity_deg_s: [0, 0, 2]}}) on a configuration with a target: section, "
                    f"got {value!r}",
                    "axis",
                )
            data["target"] = dict(data["target"], **{k: copy.deepcopy(v) for k, v in value.items() if k != "name"})
        elif axis == "pointing":
            cones = _pointing_cones(value, source)
            if cones:
                data["pointing"] = copy.deepcopy(cones)
            else:
                data.pop("pointing", None)
    return data


def _key(data: dict, urdf_text: str, samples: int, capture: bool = False) -> str:
    """A hash of what decides a case's samples: the configuration (without file locations), URDF text, samples,
    and whether it is a capture (a scan of the same configuration is another case)."""
    stripped = copy.deepcopy(data)
    for section in ("robot", "arm"):
        if isinstance(stripped.get(section), dict):
            stripped[section].pop("urdf", None)
    stripped.pop("description", None)
    what = {
        "configuration": stripped,
        "urdf_sha256": hashlib.sha256(urdf_text.encode()).hexdigest(),
        "samples": samples,
    }
    if capture:  # only then: a scan case keeps the key it had before captures existed
        what["capture"] = True
    blob = json.dumps(what, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()


def _positive_int(value: Any, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise CampaignError(f"{where} must be a positive integer, got {value!r}", "axis")
    return value


def _entries(data: dict, source: str) -> tuple[list[str], dict[str, list] | list[dict]]:
    """The swept axes, and either the axes' value lists (a product) or the explicit cases, checked but not built."""
    if "axes" in data and "cases" in data:
        raise CampaignError(
            f"{source}: give axes: (a Cartesian product) or cases: (an explicit list), not both", "axis"
        )
    if "cases" in data:
        entries = data["cases"]
        if not isinstance(entries, list) or not entries:
            raise CampaignError(f"{source}: cases: must be a non-empty list of mappings of {', '.join(AXES)}", "axis")
        axes: list[str] = []
        for i, entry in enumerate(entries):
            if not isinstance(entry, dict):
                raise CampaignError(
                    f"{source}: cases[{i}] must be a mapping of {', '.join(AXES)}, got {entry!r}", "axis"
                )
            unknown = sorted(set(entry) - set(AXES) - {"name"})
            if unknown:
                raise CampaignError(
                    f"{source}: cases[{i}]: unknown axis key {unknown[0]!r}; known axes: {', '.join(AXES)}", "axis"
                )
            axes += [k for k in entry if k != "name" and k not in axes]
        return [a for a in AXES if a in axes], entries
    axes = data.get("axes", {}) or {}
    if not isinstance(axes, dict):
        raise CampaignError(f"{source}: axes: must be a mapping of axis key to a list of values, got {axes!r}", "axis")
    for axis, values in axes.items():
        if axis not in AXES:
            raise CampaignError(f"{source}: unknown axis key {axis!r}; known axes: {', '.join(AXES)}", "axis")
        if not isinstance(values, list):
            raise CampaignError(f"{source}: axes.{axis} must be a list of values, got {values!r}", "axis")
        if not values:
            raise CampaignError(f"{source}: axes.{axis} is empty; give at least one value or remove the axis", "axis")
    names = [a for a in AXES if a in axes]
    return names, {a: axes[a] for a in names}


def _size(
    entries: dict[str, list] | list[dict], chunk: int, default_samples: int, source: str, capture: bool = False
) -> CampaignSize:
    """Cases, tasks and the largest case, from the axes' lengths (a product) or the explicit list: nothing is built.
    A capture case is one task."""
    if isinstance(entries, list):
        samples = [
            _positive_int(e.get("samples", default_samples), f"{source}: cases[{i}].samples")
            for i, e in enumerate(entries)
        ]
        counts = [1] * len(samples)
    else:
        samples = [
            _positive_int(n, f"{source}: axes.samples[{i}]")
            for i, n in enumerate(entries.get("samples", [default_samples]))
        ]
        counts = [math.prod(len(values) for axis, values in entries.items() if axis != "samples")] * len(samples)
    tasks = sum(c * (1 if capture else math.ceil(n / chunk)) for c, n in zip(counts, samples))
    return CampaignSize(sum(counts), tasks, max(samples), chunk)


def _combinations(entries: dict[str, list] | list[dict]):
    """Each case's (explicit name or None, {axis: value}), one at a time."""
    if isinstance(entries, list):
        for entry in entries:
            name = entry.get("name")
            yield None if name is None else str(name), {k: v for k, v in entry.items() if k != "name"}
        return
    names = list(entries)
    for combo in itertools.product(*(list(enumerate(entries[a])) for a in names)):
        yield None, {a: v for a, (_, v) in zip(names, combo)}


def _case_name(values: dict, positions: dict[str, int]) -> str:
    return ", ".join(f"{a}={_label(a, v, positions.get(a, 0))}" for a, v in values.items()) or "base"


def load_campaign(path: str | Path, check: Callable[[CampaignSize], None] | None = None) -> Campaign:
    """Read a campaign file and build every case, each checked as a configuration; errors name the case.

    The file is read as a configuration is (:func:`~ffsr_pin.config.read_yaml`: UTF-8, bounded, no key given
    twice). ``check`` sees the campaign's :class:`CampaignSize` before any case is built, and may refuse it."""
    path = Path(os.fsdecode(path))
    source = shown(path)
    problem = file_problem(path)
    if problem is not None:
        raise CampaignError(
            f"campaign file not found: {source}"
            if problem == NOT_FOUND
            else f"{source} {problem}; give a campaign file (YAML)",
            "axis",
        )
    data = read_yaml(path)
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError:
        raise CampaignError(f"{source} changed while it was read; run the command again", "axis") from None
    if not isinstance(data, dict):
        raise CampaignError(f"{source}: a campaign is a mapping with configuration: and axes: (or cases:)", "axis")
    unknown = sorted(set(data) - CAMPAIGN_KEYS)
    if unknown:
        raise CampaignError(
            f"{source}: unknown key {unknown[0]!r}; known keys: {', '.join(sorted(CAMPAIGN_KEYS))}", "axis"
        )
    if not isinstance(data.get("configuration"), str):
        raise CampaignError(
            f"{source}: configuration: must name the base configuration file (relative to the campaign)", "axis"
        )
    folder = path.resolve().parent
    chunk = _positive_int(data.get("chunk", DEFAULT_CHUNK), f"{source}: chunk")
    axes, entries = _entries(data, source)
    base_config = load_config(folder / data["configuration"])
    capture = "target" in axes
    if capture and (base_config.target is None or not isinstance(base_config.raw.get("capture"), dict)):
        raise CampaignError(
            f"{source}: a target axis runs captures; its configuration {data['configuration']} needs target: and "
            "capture: sections (see configs/*_capture.yaml)",
            "axis",
        )
    default = CAPTURE_SAMPLES if capture else base_config.scan.samples
    default_samples = _positive_int(data.get("samples", default), f"{source}: samples")
    if check is not None:
        check(_size(entries, chunk, default_samples, source, capture))
    combos = _combinations(entries)
    campaign = Campaign(
        source=source, text=text, hash=hashlib.sha256(text.encode()).hexdigest(), chunk=chunk, axes=axes
    )
    robots: dict[str, str] = {}  # URDF text per distinct robot
    for index, (name, values) in enumerate(combos):
        name = name or _case_name(values, {a: _position(data, a, v) for a, v in values.items()})
        samples = _positive_int(values.get("samples", default_samples), f"{source}: case {name!r}: samples")
        try:
            case_data = _apply(base_config.raw, values, base_config.folder, folder, source)
            case_data.setdefault("scan", {})
            if isinstance(case_data["scan"], dict):
                case_data["scan"] = dict(case_data["scan"], samples=samples)
            case = _build_case(index, name, values, case_data, samples, base_config.folder, robots, capture)
        except CampaignError:
            raise
        except FfsrError as error:  # a configuration error names the case already (its source is the case)
            message = str(error).removeprefix(f"case {name!r}: ")
            raise CampaignError(f"{source}: case {name!r}: {message}", "case") from None
        campaign.cases.append(case)
    keys = {}
    for case in campaign.cases:
        if case.key in keys:
            raise CampaignError(
                f"{source}: cases {keys[case.key]!r} and {case.name!r} are the same; remove one", "case"
            )
        keys[case.key] = case.name
    return campaign


def _position(data: dict, axis: str, value: Any) -> int:
    entries = (data.get("axes") or {}).get(axis, [])
    for i, entry in enumerate(entries):
        if entry == value:
            return i
    return 0


def _build_case(
    index: int, name: str, values: dict, case_data: dict, samples: int, folder: Path, robots: dict, capture: bool
) -> Case:
    """Check the case as a configuration (robot, path, branch; a capture case's target and window too), and make it
    self-contained."""
    from ffsr_pin.problem import Problem, robot_end_effector, robot_urdf_text

    config = parse_config(copy.deepcopy(case_data), f"case {name!r}", folder)
    robot_key = json.dumps({k: case_data.get(k) for k in ("robot", "base", "arm")}, sort_keys=True, default=str)
    seen = robot_key in robots
    if not seen:  # read or compose each distinct robot once
        robots[robot_key] = robot_urdf_text(config)
    urdf_text = robots[robot_key]
    # The checks a worker would meet: the model, the path's dimension and reach, the branch conditions, initial.q.
    with warnings.catch_warnings():
        if seen:  # the model's warnings (such as Table II's inertia) were shown with the robot's first case
            warnings.filterwarnings("ignore", category=UserWarning, module=r"ffsr_pin\.model\.urdf_check")
        problem = Problem.from_config(config, urdf_text=urdf_text)
    if capture:  # the target, the capture: settings and the window's reach, as ffsr capture checks them
        from ffsr_pin.intercept.plan import capture_setup

        capture_setup(problem)
    robot = problem.robot
    return Case(
        index=index,
        name=name,
        values=values,
        config_data=case_data,
        urdf_text=urdf_text,
        end_effector=robot_end_effector(config),
        planar=robot.planar,
        samples=samples,
        key=_key(case_data, urdf_text, samples, capture),
        capture=capture,
    )
