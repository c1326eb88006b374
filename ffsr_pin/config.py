"""YAML configuration -> validated dataclasses. Every error names the file and the key.

A configuration (paths are relative to the file)::

    robot:
      urdf: ../robots/planar_2dof.urdf   # or example-robot-data:NAME
      end_effector: ee
      planar: null                       # optional: true / false; detected from the joint axes when absent
    path:
      start: [2.0, 0.0]                  # [m], inertial frame, origin at the CM (2 or 3 coordinates)
      end: [-1.0, 1.5]
      duration: 10.0                     # [s], quintic rest-to-rest time law (eq 31)
      orientation: free                  # free | hold | slerp (then end_rpy: [r, p, y] [rad] at B)
                                         # | waypoints (then rpy: one [r, p, y] per point after the start)
    # or any path type (ffsr_pin.paths.PATH_TYPES), through points:
    #   type: polyline                   # line (default) | polyline | arc | spline
    #   points: [[1.9, 0.3], [0.4, 0.6], [-0.6, 1.6]]
    momentum: [0.0, 0.0, 0.0]            # h_CM [N m s], inertial frame
    singularity:
      measure: augmented                 # augmented | generalized_jacobian | in_plane | manipulability
      margin: 5.0                        # S0 on that measure's scale
      damping: 0.0                       # optional λ of damped least squares (ref. [7])
    initial:
      theta0_deg: 10                     # planar; spatial: quaternion: [e1, e2, e3, n]
      branch: ["q2 > 0"]                 # conditions that pick the inverse-kinematics branch
    scan:
      samples: 720                       # θ0 samples (planar) or SO(3) samples (spatial) of `ffsr scan`
      workers: 0                         # processes; 0: every core
    plan:                                # optional settings of `ffsr plan`
      q1: [0.1]                          # spatial tangency search: the (q1, q2) grid [rad]
      q2: [2.3]
      samples: 128                       # SO(3) samples of the most-robust-start search
      starts: 2                          # best samples refined by Nelder–Mead
      evaluations: 60                    # Nelder–Mead evaluations per start
      edge_samples: 180                  # planar: coarse θ0 grid (2° apart) that brackets the edges

A mounted arm replaces ``robot.urdf`` by ``base:`` and ``arm:`` (see :mod:`ffsr_pin.model.mount`); they are parsed
here too, into :class:`BaseSpec` and :class:`ArmSpec`. Unknown keys are refused in every section.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ffsr_pin.errors import ConfigError, FfsrError
from ffsr_pin.processes import check_workers
from ffsr_pin.model.momentum import MEASURES
from ffsr_pin.quoting import quoted, shortened

# Sane ranges: a value outside is a typo or garbage, and would overflow the quintic law or the integrator.
MAX_MAGNITUDE = 1e12
"""Largest |value| of any number in a configuration."""
MAX_COORDINATE = 1e3
"""Largest |coordinate| of a path point [m]."""
DURATION_RANGE = (1e-3, 1e9)
"""Shortest and longest path duration [s]."""
MAX_MOMENTUM = 1e9
"""Largest |h_CM| component [N m s]."""
MAX_ANGLE = 1e3
"""Largest |angle| of a roll-pitch-yaw or a joint angle [rad]."""
MAX_FILE_BYTES = 1_000_000
"""Largest configuration file [bytes]."""
MAX_NODES = 100_000
"""Largest number of YAML values after aliases are expanded (a billion-laughs file has 10^9)."""

KNOWN_KEYS = {
    "": {"robot", "path", "momentum", "singularity", "initial", "scan", "plan", "description", "base", "arm"},
    "robot": {"urdf", "end_effector", "planar"},
    "path": {"type", "points", "start", "end", "duration", "orientation", "end_rpy", "rpy"},
    "singularity": {"measure", "margin", "damping"},
    "initial": {"theta0_deg", "quaternion", "branch", "q"},
    "scan": {"samples", "workers"},
    "plan": {"q1", "q2", "samples", "starts", "evaluations", "edge_samples"},
    "base": {"name", "mass", "inertia", "com", "size", "mount"},
    "base.mount": {"xyz", "rpy"},
    "arm": {"urdf", "root_link", "end_effector", "locked_joints"},
}


@dataclass
class RobotConfig:
    urdf: str
    end_effector: str
    planar: bool | None = None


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


@dataclass
class SingularityConfig:
    measure: str = "generalized_jacobian"
    margin: float = 0.0
    damping: float = 0.0  # λ of damped least squares (reference [7]); 0: exact rates, stop at a DS


@dataclass
class InitialConfig:
    theta0_deg: float | None = None
    quaternion: list[float] | None = None
    branch: list[str] = field(default_factory=list)
    q: list[float] | None = None


@dataclass
class ScanConfig:
    samples: int = 360
    workers: int = 0  # 0: all cores


@dataclass
class PlanConfig:
    """Settings of ``ffsr plan``; q1/q2 None: the spatial planner's default grid."""

    q1: list[float] | None = None  # [rad]
    q2: list[float] | None = None  # [rad]
    samples: int = 128
    starts: int = 2
    evaluations: int = 60
    edge_samples: int = 180


@dataclass
class BaseSpec:
    """The spacecraft base: mass [kg], inertia [kg m²] about its CM, CM offset and visual box [m], mount pose."""

    name: str
    mass: float
    inertia: np.ndarray
    com: np.ndarray
    size: np.ndarray | None
    mount_xyz: np.ndarray
    mount_rpy: np.ndarray


@dataclass
class ArmSpec:
    """A fixed-base arm URDF to mount on the base (see :mod:`ffsr_pin.model.mount`)."""

    urdf: str
    end_effector: str
    root_link: str | None = None
    locked_joints: dict[str, float] = field(default_factory=dict)


@dataclass
class Config:
    """A whole configuration; ``folder`` is where relative paths start; ``raw`` keeps the parsed YAML."""

    robot: RobotConfig
    path: PathConfig
    momentum: list[float]
    singularity: SingularityConfig
    initial: InitialConfig
    scan: ScanConfig
    source: str
    folder: Path
    raw: dict[str, Any] = field(default_factory=dict)
    plan: PlanConfig = field(default_factory=PlanConfig)
    base: BaseSpec | None = None
    arm: ArmSpec | None = None


def require_number(value: Any, where: str, magnitude: float = MAX_MAGNITUDE, unit: str = "") -> float:
    """A finite number (not a bool) of at most ``magnitude`` in size, or a ConfigError naming ``where``.

    YAML 1.1 (PyYAML) reads ``1e-3`` or ``1.0e3`` (an exponent without a sign) as a string; such strings are
    accepted as the numbers they spell.
    """
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            raise ConfigError(f"{where} must be a number, got {quoted(value)}") from None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{where} must be a number, got {quoted(value)}")
    if isinstance(value, int) and abs(value) > magnitude:
        raise ConfigError(f"{where} is {quoted(value)}; it must lie within ±{magnitude:g}{unit}")
    if not math.isfinite(value):
        raise ConfigError(f"{where} is {value}; it must be a finite number")
    if abs(value) > magnitude:
        raise ConfigError(f"{where} is {value:g}; it must lie within ±{magnitude:g}{unit}")
    return float(value)


def _vector(value: Any, where: str, sizes: tuple[int, ...], magnitude: float = MAX_MAGNITUDE, unit: str = "") -> list[float]:
    if not isinstance(value, (list, tuple)):
        raise ConfigError(f"{where} must be a list of {' or '.join(map(str, sizes))} numbers, got {quoted(value)}")
    if len(value) not in sizes:
        raise ConfigError(f"{where} must have {' or '.join(map(str, sizes))} entries, got {len(value)}")
    return [require_number(v, f"{where}[{i}]", magnitude, unit) for i, v in enumerate(value)]


def _section(data: dict, key: str, source: str, required: bool = True) -> dict:
    section = data.get(key)
    if section is None:
        if required:
            raise ConfigError(f"{source}: missing section '{key}:'")
        return {}
    if not isinstance(section, dict):
        raise ConfigError(f"{source}: '{key}' must be a mapping of keys, got {quoted(section)}")
    unknown = set(section) - KNOWN_KEYS[key]
    if unknown:
        raise ConfigError(
            f"{source}: unknown key {key}.{shortened(str(sorted(unknown, key=str)[0]))}; known keys of '{key}': {', '.join(sorted(KNOWN_KEYS[key]))}"
        )
    return section


def _path_points(path: dict, source: str) -> tuple[list[list[float]], str]:
    """(points, type) of the ``path:`` section: ``start``/``end`` (a line) or ``type`` with ``points``.

    The geometric checks (enough points, no repeated consecutive points, an arc's points not collinear) are
    the path class's own, run when the problem builds it.
    """
    from ffsr_pin.paths import PATH_TYPES

    kind = path.get("type", "line")
    if kind not in PATH_TYPES:
        raise ConfigError(f"{source}: path.type {quoted(kind)} is unknown; choose one of {', '.join(PATH_TYPES)}")
    if "points" in path:
        if "start" in path or "end" in path:
            raise ConfigError(f"{source}: give either path.points or path.start / path.end, not both")
        raw = path["points"]
        if not isinstance(raw, list):
            raise ConfigError(f"{source}: path.points must be a list of points, each of 2 or 3 coordinates [m], got {quoted(raw)}")
        points = [_vector(p, f"{source}: path.points[{k}]", (2, 3), MAX_COORDINATE, " m") for k, p in enumerate(raw)]
        sizes = {len(p) for p in points}
        if len(sizes) > 1:
            raise ConfigError(f"{source}: path.points mixes points of {' and '.join(map(str, sorted(sizes)))} coordinates; give all 2 or all 3")
        return points, kind
    if kind != "line":
        raise ConfigError(f"{source}: path.type {kind} needs path.points (a list of points [m])")
    for key in ("start", "end"):
        if key not in path:
            raise ConfigError(f"{source}: missing path.{key} (a list of 2 or 3 coordinates [m])")
    start = _vector(path["start"], f"{source}: path.start", (2, 3), MAX_COORDINATE, " m")
    end = _vector(path["end"], f"{source}: path.end", (2, 3), MAX_COORDINATE, " m")
    if len(start) != len(end):
        raise ConfigError(f"{source}: path.start has {len(start)} coordinates but path.end has {len(end)}")
    if math.dist(start, end) < 1e-9:
        raise ConfigError(f"{source}: path.start {start} and path.end {end} coincide: the path has zero length")
    return [start, end], kind
def _positive_int(section: dict, key: str, default: int, where: str, minimum: int = 1) -> int:
    value = section.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        kind = "a positive integer" if minimum == 1 else f"an integer ≥ {minimum}"
        raise ConfigError(f"{where} must be {kind}, got {quoted(value)}")
    return value


def load_config(path: str | Path) -> Config:
    """Read and validate a YAML configuration file."""
    path = Path(path)
    source = str(path)
    if not path.is_file():
        if path.is_dir():
            raise ConfigError(f"{source} is a folder; give a configuration file (YAML), such as configs/example1.yaml")
        raise ConfigError(f"configuration file not found: {source}")
    data = read_yaml(path)
    if not isinstance(data, dict):
        if path.suffix.lower() == ".urdf":
            raise ConfigError(f"{source} is a URDF; this command needs a configuration YAML that names it under robot.urdf (only `ffsr info` takes a URDF)")
        raise ConfigError(f"{source}: a configuration is a mapping with robot:, path:, ... at the top, got {type(data).__name__}")
    return parse_config(data, source, path.resolve().parent)


class _ConfigLoader(yaml.SafeLoader):
    """PyYAML's safe loader, stricter: a key given twice in one mapping is an error (PyYAML keeps the last)."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen: dict = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.get(key)
                except TypeError:  # an unhashable key: PyYAML refuses it itself
                    continue
                if first is not None:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"key {quoted(key)} appears twice (first at line {first}); merge the two into one", key_node.start_mark
                    )
                seen[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep)


def _expanded_size(node, sizes: dict) -> int:
    """Values in ``node`` once every alias is expanded (memoised on the shared nodes: no expansion happens)."""
    known = sizes.get(id(node))
    if known is not None:
        return known
    sizes[id(node)] = MAX_NODES + 1  # a node that contains itself
    if isinstance(node, yaml.MappingNode):
        size = 1 + sum(_expanded_size(k, sizes) + _expanded_size(v, sizes) for k, v in node.value)
    elif isinstance(node, yaml.SequenceNode):
        size = 1 + sum(_expanded_size(v, sizes) for v in node.value)
    else:
        size = 1
    sizes[id(node)] = size
    return size


def read_yaml(path: Path) -> Any:
    """The YAML document of ``path``, safely: no Python tags, no repeated key, a bounded file and expansion."""
    source = str(path)
    try:
        with path.open("rb") as stream:
            raw = stream.read(MAX_FILE_BYTES + 1)
    except PermissionError:
        raise ConfigError(f"{source}: permission denied; make the file readable (chmod u+r)") from None
    except OSError as error:
        raise ConfigError(f"{source}: cannot read it ({error.strerror})") from None
    if len(raw) > MAX_FILE_BYTES:
        raise ConfigError(f"{source} is larger than {MAX_FILE_BYTES // 1000} kB; a configuration is a short YAML file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError(f"{source}: not a text file (not UTF-8)") from None
    loader = _ConfigLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        if _expanded_size(node, {}) > MAX_NODES:
            raise ConfigError(
                f"{source}: its aliases (*name) expand to more than {MAX_NODES:,} values; a configuration "
                "is small: write the values out, or use fewer aliases"
            )
        return loader.construct_document(node)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ConfigError(f"{source}: not valid YAML{where} ({shortened(str(getattr(error, 'problem', None) or error), 300)})") from None
    except RecursionError:
        raise ConfigError(f"{source}: nested too deeply to be a configuration") from None
    finally:
        loader.dispose()


def parse_config(data: dict, source: str, folder: Path) -> Config:
    """Validate a parsed configuration (a mapping, as YAML gives it); ``folder`` is where relative paths start."""
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: a configuration is a mapping with robot:, path:, ... at the top, got {type(data).__name__}")
    unknown = set(data) - KNOWN_KEYS[""]
    if unknown:
        raise ConfigError(f"{source}: unknown top-level key {quoted(sorted(unknown, key=str)[0])}; known keys: {', '.join(sorted(KNOWN_KEYS['']))}")
    robot = _section(data, "robot", source, required="arm" not in data)
    if "arm" in data:
        urdf, end_effector = "", str(robot.get("end_effector", ""))
    else:
        for key in ("urdf", "end_effector"):
            if not isinstance(robot.get(key), str) or not robot.get(key):
                raise ConfigError(f"{source}: robot.{key} must be given as a string")
        urdf, end_effector = robot["urdf"], robot["end_effector"]
    planar = robot.get("planar")
    if planar is not None and not isinstance(planar, bool):
        raise ConfigError(f"{source}: robot.planar must be true or false, got {quoted(planar)}")

    path = _section(data, "path", source)
    points, kind = _path_points(path, source)
    duration = require_number(path.get("duration", 10.0), f"{source}: path.duration", DURATION_RANGE[1], " s")
    if not DURATION_RANGE[0] <= duration <= DURATION_RANGE[1]:
        raise ConfigError(
            f"{source}: path.duration must be positive, from {DURATION_RANGE[0]:g} to {DURATION_RANGE[1]:g} [s], got {duration:g}"
        )
    orientation = path.get("orientation", "free")
    if orientation not in ("free", "hold", "slerp", "waypoints"):
        raise ConfigError(f"{source}: path.orientation {quoted(orientation)} is unknown; choose free, hold, slerp or waypoints")
    end_rpy = path.get("end_rpy")
    end_rpy = None if end_rpy is None else _vector(end_rpy, f"{source}: path.end_rpy", (3,), MAX_ANGLE, " rad")
    if orientation == "slerp" and end_rpy is None:
        raise ConfigError(f"{source}: path.orientation slerp needs path.end_rpy, the end-effector's roll-pitch-yaw at B [rad]")
    rpy = path.get("rpy")
    if rpy is not None:
        if not isinstance(rpy, list):
            raise ConfigError(f"{source}: path.rpy must be a list of [r, p, y] [rad], one per point after the start")
        rpy = [_vector(v, f"{source}: path.rpy[{k}]", (3,), MAX_ANGLE, " rad") for k, v in enumerate(rpy)]
    if orientation == "waypoints" and (rpy is None or len(rpy) != len(points) - 1):
        raise ConfigError(
            f"{source}: path.orientation waypoints needs path.rpy with one [r, p, y] [rad] per point after the start "
            f"({len(points) - 1}), got {0 if rpy is None else len(rpy)}"
        )

    momentum = _vector(data.get("momentum", [0.0, 0.0, 0.0]), f"{source}: momentum", (3,), MAX_MOMENTUM, " N m s")

    singularity = _section(data, "singularity", source, required=False)
    measure = singularity.get("measure", "generalized_jacobian")
    if not isinstance(measure, str) or measure not in MEASURES:
        raise ConfigError(f"{source}: singularity.measure {quoted(measure)} is unknown; choose one of {', '.join(MEASURES)}")
    margin = require_number(singularity.get("margin", 0.0), f"{source}: singularity.margin")
    damping = require_number(singularity.get("damping", 0.0), f"{source}: singularity.damping")
    if damping < 0:
        raise ConfigError(f"{source}: singularity.damping must be ≥ 0, got {damping}")

    initial = _section(data, "initial", source, required=False)
    theta0 = initial.get("theta0_deg")
    theta0 = None if theta0 is None else require_number(theta0, f"{source}: initial.theta0_deg")
    quaternion = initial.get("quaternion")
    quaternion = None if quaternion is None else _vector(quaternion, f"{source}: initial.quaternion", (4,))
    branch = initial.get("branch", [])
    if isinstance(branch, str):
        branch = [branch]
    if not isinstance(branch, list) or not all(isinstance(b, str) for b in branch):
        raise ConfigError(f"{source}: initial.branch must be a condition like 'q2 > 0' or a list of them")
    q = initial.get("q")
    q = None if q is None else _vector(q, f"{source}: initial.q", tuple(range(1, 13)), MAX_ANGLE, " rad")

    scan = _section(data, "scan", source, required=False)
    samples = _positive_int(scan, "samples", 360, f"{source}: scan.samples")
    workers = scan.get("workers", 0)
    try:
        workers = check_workers(workers, f"{source}: scan.workers")
    except FfsrError as error:
        raise ConfigError(str(error)) from None
    base, arm = parse_mount(data, source, folder)

    return Config(
        robot=RobotConfig(urdf=urdf, end_effector=end_effector, planar=planar),
        path=PathConfig(points=points, type=kind, duration=duration, orientation=orientation, end_rpy=end_rpy, rpy=rpy),
        momentum=momentum,
        singularity=SingularityConfig(measure=measure, margin=margin, damping=damping),
        initial=InitialConfig(theta0_deg=theta0, quaternion=quaternion, branch=branch, q=q),
        scan=ScanConfig(samples=samples, workers=workers),
        source=source,
        folder=folder,
        raw=data,
        plan=parse_plan(data, source),
        base=base,
        arm=arm,
    )


# -- plan: ------------------------------------------------------------------------------------------------------
def parse_plan(data: dict, source: str) -> PlanConfig:
    """The optional ``plan:`` section (see the module docstring)."""
    plan = _section(data, "plan", source, required=False)
    angles = {}
    for key in ("q1", "q2"):
        value = plan.get(key)
        if value is None:
            angles[key] = None
            continue
        values = value if isinstance(value, list) else [value]
        if not values:
            raise ConfigError(f"{source}: plan.{key} must hold at least one angle [rad], got {quoted(value)}")
        angles[key] = [require_number(v, f"{source}: plan.{key}") for v in values]
    return PlanConfig(
        q1=angles["q1"],
        q2=angles["q2"],
        samples=_positive_int(plan, "samples", 128, f"{source}: plan.samples"),
        starts=_positive_int(plan, "starts", 2, f"{source}: plan.starts"),
        evaluations=_positive_int(plan, "evaluations", 60, f"{source}: plan.evaluations"),
        edge_samples=_positive_int(plan, "edge_samples", 180, f"{source}: plan.edge_samples", minimum=8),
    )


# -- base: and arm: of a mounted arm (composed by ffsr_pin.model.mount) --------------------------------------------------
def _array(value: Any, where: str, size: int) -> np.ndarray:
    if not isinstance(value, (list, tuple)) or len(value) != size:
        raise ConfigError(f"{where} must be a list of {size} numbers, got {quoted(value)}")
    return np.array([require_number(v, f"{where}[{i}]") for i, v in enumerate(value)])


def inertia_matrix(value: Any, where: str) -> np.ndarray:
    """[ixx, iyy, izz] or a 3×3 matrix [kg m²] -> a symmetric positive-definite matrix that a body can have."""
    if isinstance(value, (list, tuple)) and len(value) == 3 and all(isinstance(row, (list, tuple)) for row in value):
        matrix = np.array([_array(row, f"{where}[{i}]", 3) for i, row in enumerate(value)])
    elif isinstance(value, (list, tuple)) and len(value) == 3:
        matrix = np.diag(_array(value, where, 3))
    else:
        raise ConfigError(f"{where} must be [ixx, iyy, izz] or a 3×3 matrix [kg m²], got {quoted(value)}")
    if not np.allclose(matrix, matrix.T, rtol=0.0, atol=1e-12 * max(1.0, np.abs(matrix).max())):
        raise ConfigError(f"{where} {matrix.tolist()} is not symmetric")
    moments = np.linalg.eigvalsh(matrix)
    if moments.min() <= 0.0:
        raise ConfigError(
            f"{where} is not positive definite (principal moments {np.round(moments, 6).tolist()} kg m²); "
            "every principal moment of a rigid body is positive"
        )
    if moments[2] > moments[0] + moments[1] + 1e-12 * moments[2]:
        raise ConfigError(
            f"{where} has principal moments {np.round(moments, 6).tolist()} kg m², which break the triangle "
            "inequality (the largest must not exceed the sum of the other two): no rigid body has them"
        )
    return matrix


def _mapping(data: dict, key: str, source: str, where: str) -> dict:
    section = data.get(key)
    if not isinstance(section, dict):
        raise ConfigError(f"{source}: '{where}' must be a mapping of keys, got {quoted(section)}")
    known = KNOWN_KEYS[where]
    unknown = sorted(set(section) - known)
    if unknown:
        raise ConfigError(f"{source}: unknown key {where}.{unknown[0]}; known keys of '{where}': {', '.join(sorted(known))}")
    return section


def parse_mount(data: dict, source: str, folder: Path) -> tuple[BaseSpec | None, ArmSpec | None]:
    """The ``base:`` and ``arm:`` sections of a mounted arm, or (None, None); every error names the file and key."""
    if "arm" not in data:
        if "base" in data:
            raise ConfigError(f"{source}: base: describes the spacecraft an arm: is mounted on; add an arm: section or remove base:")
        return None, None
    robot = data.get("robot")
    if isinstance(robot, dict) and "urdf" in robot:
        raise ConfigError(f"{source}: give either robot.urdf (a whole free-floating robot) or arm: with base:, not both")
    if "base" not in data:
        raise ConfigError(f"{source}: an arm: needs a base: section (mass, inertia, mount) for the spacecraft")
    base = _mapping(data, "base", source, "base")
    if isinstance(data.get("arm"), dict) and "composed_urdf" in data["arm"]:
        raise ConfigError(
            f"{source}: arm.composed_urdf is no longer used: the composed model is built in memory and no file is "
            "written; remove the key"
        )
    arm = _mapping(data, "arm", source, "arm")

    for key in ("mass", "inertia"):
        if key not in base:
            raise ConfigError(f"{source}: missing base.{key}")
    mass = require_number(base["mass"], f"{source}: base.mass")
    if mass <= 0.0:
        raise ConfigError(f"{source}: base.mass must be positive [kg], got {mass:g}")
    inertia = inertia_matrix(base["inertia"], f"{source}: base.inertia")
    com = _array(base.get("com", [0.0, 0.0, 0.0]), f"{source}: base.com", 3)
    size = None
    if base.get("size") is not None:
        size = _array(base["size"], f"{source}: base.size", 3)
        if np.any(size <= 0.0):
            raise ConfigError(f"{source}: base.size must be 3 positive lengths [m], got {size.tolist()}")
    mount = _mapping(base, "mount", source, "base.mount") if "mount" in base else {}
    xyz = _array(mount.get("xyz", [0.0, 0.0, 0.0]), f"{source}: base.mount.xyz", 3)
    rpy = _array(mount.get("rpy", [0.0, 0.0, 0.0]), f"{source}: base.mount.rpy", 3)
    name = base.get("name", "spacecraft")
    if not isinstance(name, str) or not name:
        raise ConfigError(f"{source}: base.name must be a non-empty string, got {quoted(name)}")

    for key in ("urdf", "end_effector"):
        if not isinstance(arm.get(key), str) or not arm.get(key):
            raise ConfigError(f"{source}: arm.{key} must be given as a string, got {arm.get(key)!r}")
    root_link = arm.get("root_link")
    if root_link is not None and (not isinstance(root_link, str) or not root_link):
        raise ConfigError(f"{source}: arm.root_link must be a link name, got {root_link!r}")
    locked = arm.get("locked_joints", {}) or {}
    if isinstance(locked, list) and all(isinstance(n, str) for n in locked):
        locked = {n: 0.0 for n in locked}
    if not isinstance(locked, dict) or not all(isinstance(n, str) for n in locked):
        raise ConfigError(f"{source}: arm.locked_joints must be a list of joint names or a mapping name: value, got {quoted(locked)}")
    locked = {n: require_number(v, f"{source}: arm.locked_joints.{n}") for n, v in locked.items()}
    return (
        BaseSpec(name=name, mass=mass, inertia=inertia, com=com, size=size, mount_xyz=xyz, mount_rpy=rpy),
        ArmSpec(urdf=arm["urdf"], end_effector=arm["end_effector"], root_link=root_link, locked_joints=locked),
    )
