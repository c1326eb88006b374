"""``robot:``, or a mounted arm's ``base:`` and ``arm:`` (composed by :mod:`ffsr_pin.model.mount`).

``robot.urdf`` names a whole free-floating robot (relative to the configuration's folder, or
``example-robot-data:NAME``); ``arm:`` with ``base:`` mounts a fixed-base arm on a spacecraft body of the
given mass [kg] and inertia [kg m²].
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ffsr_pin.config.inertia import inertia_matrix
from ffsr_pin.config.values import check_keys, require_number, section
from ffsr_pin.errors import ConfigError
from ffsr_pin.model.mount import ArmSpec, BaseSpec
from ffsr_pin.quoting import quoted

KNOWN = {
    "robot": {"urdf", "end_effector", "planar"},
    "base": {"name", "mass", "inertia", "com", "size", "mount"},
    "base.mount": {"xyz", "rpy"},
    "arm": {"urdf", "root_link", "end_effector", "locked_joints"},
}


@dataclass
class RobotConfig:
    urdf: str
    end_effector: str
    planar: bool | None = None


def parse_robot(data: dict, source: str) -> RobotConfig:
    """The ``robot:`` section (only ``end_effector`` and ``planar`` when an ``arm:`` is mounted)."""
    robot = section(data, "robot", source, KNOWN["robot"], required="arm" not in data)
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
    return RobotConfig(urdf=urdf, end_effector=end_effector, planar=planar)


def _array(value: Any, where: str, size: int) -> np.ndarray:
    if not isinstance(value, (list, tuple)) or len(value) != size:
        raise ConfigError(f"{where} must be a list of {size} numbers, got {quoted(value)}")
    return np.array([require_number(v, f"{where}[{i}]") for i, v in enumerate(value)])


def _mapping(data: dict, key: str, source: str, where: str) -> dict:
    section = data.get(key)
    if not isinstance(section, dict):
        raise ConfigError(f"{source}: '{where}' must be a mapping of keys, got {quoted(section)}")
    check_keys(section, KNOWN[where], source, where)
    return section


def parse_mount(data: dict, source: str, folder: Path) -> tuple[BaseSpec | None, ArmSpec | None]:
    """The ``base:`` and ``arm:`` sections of a mounted arm, or (None, None); every error names the file and key."""
    if "arm" not in data:
        if "base" in data:
            raise ConfigError(
                f"{source}: base: describes the spacecraft an arm: is mounted on; add an arm: section or remove base:"
            )
        return None, None
    robot = data.get("robot")
    if isinstance(robot, dict) and "urdf" in robot:
        raise ConfigError(
            f"{source}: give either robot.urdf (a whole free-floating robot) or arm: with base:, not both"
        )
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
        raise ConfigError(
            f"{source}: arm.locked_joints must be a list of joint names or a mapping name: value, got {quoted(locked)}"
        )
    locked = {n: require_number(v, f"{source}: arm.locked_joints.{n}") for n, v in locked.items()}
    return (
        BaseSpec(name=name, mass=mass, inertia=inertia, com=com, size=size, mount_xyz=xyz, mount_rpy=rpy),
        ArmSpec(urdf=arm["urdf"], end_effector=arm["end_effector"], root_link=root_link, locked_joints=locked),
    )
