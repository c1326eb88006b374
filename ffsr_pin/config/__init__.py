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
    pointing:                            # optional: the base's pointing limits (see config/pointing.py)
      - {name: antenna, body_axis: [0, 0, 1], toward: [0, 0, 1], within_deg: 40}
    redundancy:                          # optional, redundant arms only (see config/redundancy.py)
      start: max_measure                 # max_measure | nearest | first
      null_space: climb                  # climb | none
    target:                              # optional: the body a capture grasps (see config/target.py)

A mounted arm replaces ``robot.urdf`` by ``base:`` and ``arm:`` (see :mod:`ffsr_pin.model.mount`); they are parsed
here too, into :class:`BaseSpec` and :class:`ArmSpec`. Unknown keys are refused in every section.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ffsr_pin.config.initial import InitialConfig, parse_initial, parse_momentum
from ffsr_pin.config.path import PathConfig, parse_path
from ffsr_pin.config.pointing import parse_pointing
from ffsr_pin.config.redundancy import RedundancyConfig, parse_redundancy
from ffsr_pin.config.robot import ArmSpec, BaseSpec, RobotConfig, inertia_matrix, parse_mount, parse_robot
from ffsr_pin.config.settings import PlanConfig, ScanConfig, parse_plan, parse_scan
from ffsr_pin.config.singularity import SingularityConfig, parse_singularity
from ffsr_pin.config.target import check_planar_target, parse_target
from ffsr_pin.config.yaml_file import read_yaml
from ffsr_pin.errors import ConfigError
from ffsr_pin.files import NOT_FOUND, file_problem
from ffsr_pin.quoting import quoted

TOP_LEVEL_KEYS = {
    "robot",
    "path",
    "momentum",
    "singularity",
    "initial",
    "scan",
    "plan",
    "description",
    "base",
    "arm",
    "pointing",
    "redundancy",
    "target",
    "capture",
}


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
    pointing: tuple = ()
    """The base's pointing limits (:class:`~ffsr_pin.model.pointing.PointingConstraint` s), from ``pointing:``."""
    redundancy: RedundancyConfig = field(default_factory=RedundancyConfig)
    """How a redundant arm uses its self-motion (``redundancy:``; no effect on a square arm)."""
    target: Any = None
    """The body a capture grasps (a :class:`~ffsr_pin.capture.target.TargetSpec`, from ``target:``), or None."""


def load_config(path: str | Path) -> Config:
    """Read and validate a YAML configuration file."""
    path = Path(path)
    source = str(path)
    problem = file_problem(path)
    if problem == NOT_FOUND:
        raise ConfigError(f"configuration file not found: {source}")
    if problem is not None:
        raise ConfigError(f"{source} {problem}; give a configuration file (YAML), such as configs/example1.yaml")
    data = read_yaml(path)
    if not isinstance(data, dict):
        if path.suffix.lower() == ".urdf":
            raise ConfigError(
                f"{source} is a URDF; this command needs a configuration YAML that names it under robot.urdf (only `ffsr info` takes a URDF)"
            )
        raise ConfigError(
            f"{source}: a configuration is a mapping with robot:, path:, ... at the top, got {type(data).__name__}"
        )
    return parse_config(data, source, path.resolve().parent)


def parse_config(data: dict, source: str, folder: Path) -> Config:
    """Validate a parsed configuration (a mapping, as YAML gives it); ``folder`` is where relative paths start."""
    if not isinstance(data, dict):
        raise ConfigError(
            f"{source}: a configuration is a mapping with robot:, path:, ... at the top, got {type(data).__name__}"
        )
    unknown = set(data) - TOP_LEVEL_KEYS
    if unknown:
        raise ConfigError(
            f"{source}: unknown top-level key {quoted(sorted(unknown, key=str)[0])}; known keys: {', '.join(sorted(TOP_LEVEL_KEYS))}"
        )
    robot = parse_robot(data, source)
    path = parse_path(data, source)
    momentum = parse_momentum(data, source)
    singularity = parse_singularity(data, source)
    initial = parse_initial(data, source)
    scan = parse_scan(data, source)
    base, arm = parse_mount(data, source, folder)
    target = parse_target(data, source, folder)
    if target is not None and robot.planar:
        check_planar_target(target, source)
    return Config(
        robot=robot,
        path=path,
        momentum=momentum,
        singularity=singularity,
        initial=initial,
        scan=scan,
        source=source,
        folder=folder,
        raw=data,
        plan=parse_plan(data, source),
        base=base,
        arm=arm,
        pointing=parse_pointing(data, source),
        redundancy=parse_redundancy(data, source),
        target=target,
    )


__all__ = [
    "ArmSpec",
    "BaseSpec",
    "Config",
    "InitialConfig",
    "PathConfig",
    "PlanConfig",
    "RedundancyConfig",
    "RobotConfig",
    "ScanConfig",
    "SingularityConfig",
    "inertia_matrix",
    "load_config",
    "parse_config",
    "read_yaml",
]
