"""``target:``, the body a capture grasps (issue 29; parsed into :class:`ffsr_pin.capture.target.TargetSpec`)::

    target:
      name: client
      mass: 400.0                          # kg
      inertia: [120, 0, 0, 100, 0, 80]     # about its CM, body frame: ixx ixy ixz iyy iyz izz [kg m²]
      visual: client.stl                   # optional, for meshcat (default: a box of the same inertia)
      position: [2.6, 0.4, 0.1]            # CM at t = 0, inertial frame [m] (2 entries: z = 0)
      quaternion: [0, 0, 0, 1]             # attitude at t = 0 (e1 e2 e3 n)
      velocity: [0, 0, 0]                  # CM velocity [m/s]
      angular_velocity_deg_s: [0.5, 1.0, 4.0]   # body rates at t = 0 [deg/s]
      grasp: {position: [0, 0, -0.6], rpy: [0, 0, 0]}   # grasp frame in the target's body frame

``mass``, ``inertia`` and ``position`` are required; the rest default to rest, identity and the CM. The inertia
may also be given as [ixx, iyy, izz] or a 3×3 matrix. A mass ≤ 0 or an inertia that is not positive definite is
refused; one that breaks the triangle inequality warns, as a URDF's does (:mod:`ffsr_pin.model.urdf_check`).
For a planar robot the target must move in the plane and spin about z only (:func:`check_planar_target`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ffsr_pin.capture.target import TargetSpec, planar_problem
from ffsr_pin.config.inertia import inertia_matrix
from ffsr_pin.config.values import MAX_ANGLE, MAX_COORDINATE, require_number, section, vector
from ffsr_pin.errors import ConfigError, InputValueError
from ffsr_pin.model import attitude as att

KNOWN = {
    "name",
    "mass",
    "inertia",
    "visual",
    "position",
    "quaternion",
    "velocity",
    "angular_velocity_deg_s",
    "grasp",
}
GRASP_KEYS = {"position", "rpy"}
MAX_SPEED = 1e3
"""Largest |component| of the target's CM velocity [m/s]."""
MAX_RATE_DEG_S = 1e4
"""Largest |body rate| [deg/s]."""


def _point(value, where: str, magnitude: float, unit: str) -> np.ndarray:
    """2 or 3 coordinates (2: z = 0)."""
    entries = vector(value, where, (2, 3), magnitude, unit)
    return np.array(entries + [0.0] * (3 - len(entries)))


def parse_target(data: dict, source: str, folder: Path) -> TargetSpec | None:
    """The optional ``target:`` section, or None; every error names the file and the key."""
    if data.get("target") is None:
        return None
    target = section(data, "target", source, KNOWN)
    for key in ("mass", "inertia", "position"):
        if key not in target:
            raise ConfigError(f"{source}: missing target.{key}")
    name = target.get("name", "target")
    if not isinstance(name, str) or not name.isidentifier():
        raise ConfigError(
            f"{source}: target.name must be a name of letters, digits and underscores, such as client; got {name!r}"
        )
    mass = require_number(target["mass"], f"{source}: target.mass", unit=" kg")
    if mass <= 0.0:
        raise ConfigError(f"{source}: target.mass must be positive [kg], got {mass:g}")
    inertia = inertia_matrix(target["inertia"], f"{source}: target.inertia")
    position = _point(target["position"], f"{source}: target.position", MAX_COORDINATE, " m")
    velocity = _point(target.get("velocity", [0.0, 0.0, 0.0]), f"{source}: target.velocity", MAX_SPEED, " m/s")
    entries = vector(target.get("quaternion", [0.0, 0.0, 0.0, 1.0]), f"{source}: target.quaternion", (4,))
    try:
        quaternion = att.check_quaternion(entries, f"{source}: target.quaternion")
    except InputValueError as error:  # re-raised as a configuration error: it names the key
        raise ConfigError(str(error)) from None
    rates = vector(
        target.get("angular_velocity_deg_s", [0.0, 0.0, 0.0]),
        f"{source}: target.angular_velocity_deg_s",
        (3,),
        MAX_RATE_DEG_S,
        " deg/s",
    )
    grasp = target.get("grasp") or {}
    if not isinstance(grasp, dict):
        raise ConfigError(f"{source}: target.grasp must be a mapping {{position: [x, y, z], rpy: [r, p, y]}}")
    unknown = sorted(set(grasp) - GRASP_KEYS, key=str)
    if unknown:
        raise ConfigError(
            f"{source}: unknown key target.grasp.{unknown[0]}; known keys of 'target.grasp': {', '.join(sorted(GRASP_KEYS))}"
        )
    grasp_position = _point(
        grasp.get("position", [0.0, 0.0, 0.0]), f"{source}: target.grasp.position", MAX_COORDINATE, " m"
    )
    rpy = vector(grasp.get("rpy", [0.0, 0.0, 0.0]), f"{source}: target.grasp.rpy", (3,), MAX_ANGLE, " rad")
    import pinocchio as pin

    visual = target.get("visual")
    if visual is not None:
        if not isinstance(visual, str) or not visual:
            raise ConfigError(f"{source}: target.visual must be a mesh file name, got {visual!r}")
        visual_path = (folder / visual).resolve()
        if not visual_path.is_file():
            raise ConfigError(f"{source}: target.visual {visual!r} is not a file (looked for {visual_path})")
        visual = visual_path
    return TargetSpec(
        name=name,
        mass=mass,
        inertia=inertia,
        position=position,
        quaternion=quaternion,
        velocity=velocity,
        angular_velocity=np.radians(rates),
        grasp_position=grasp_position,
        grasp_rotation=pin.rpy.rpyToMatrix(*rpy),
        visual=visual,
    )


def check_planar_target(spec: TargetSpec, source: str) -> None:
    """A planar robot's target moves in its plane (z = 0) and spins about z only: a ConfigError names the first key
    that leaves the plane, and how to fix it (:func:`ffsr_pin.capture.target.planar_problem`)."""
    problem = planar_problem(spec)
    if problem is not None:
        raise ConfigError(f"{source}: {problem}")
