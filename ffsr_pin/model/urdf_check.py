"""Strict reading of the numbers in a URDF, before Pinocchio sees it.

urdfdom, which Pinocchio uses, turns a number it cannot read into 0 (``<mass value="heavy"/>`` is a massless
body) and accepts ``inf`` and ``nan``. So every number the method depends on is read here first, and each
problem is an error that names the link or joint, the element and the attribute:

- ``<inertial>``: ``mass/@value`` finite and ≥ 0; ``inertia/@ixx … @izz`` finite, the matrix positive
  semi-definite; ``origin/@xyz, @rpy``;
- ``<joint>``: ``origin/@xyz, @rpy``, ``axis/@xyz`` (not zero), ``limit/@lower, @upper`` (lower ≤ upper),
  ``@effort, @velocity`` (≥ 0), ``dynamics/@damping, @friction``;
- a joint type or a tag the method does not support: ``floating`` and ``planar`` joints (the base is the only
  free body), ``mimic`` on a movable joint (a coupled joint is not an independent coordinate of eq (8)).

An inertia that breaks the triangle inequality (no rigid body has it, but the paper's Example 2 link 3 does) is
only a warning: the paper's numbers must load.

Numbers are read with urdfdom's own grammar (:data:`NUMBER`: an ASCII decimal, as C++'s ``istream >> double``
reads it), not Python's ``float()``, which also reads ``4_0``, ``٤٠`` or ``４０``, that urdfdom loads as 0. Each
number must lie within a physical range (:data:`MAX_MASS`, :data:`MAX_LENGTH`, :data:`MAX_INERTIA`,
:data:`MAX_ANGLE`, :data:`MAX_MAGNITUDE`). The joints must form a tree (no link the child of two joints, no
cycle). Character references (``&#52;``) are resolved by both lxml and urdfdom's TinyXML, so they read the same.
Then :func:`check_loaded` compares what Pinocchio loaded (each body's mass and inertia, each joint's placement)
with what was read here, so that nothing the check validated differs from what is used.
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass, field

import numpy as np

from ffsr_pin.errors import RobotError
from ffsr_pin.quoting import quoted

SUPPORTED_JOINTS = {"revolute", "continuous", "prismatic", "fixed"}
"""Joint types Pinocchio builds; the arm checks of robot.py then keep revolute ones only."""


NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
"""A number as urdfdom reads it (``std::istream >> double``, classic locale, to the end of the text): ASCII digits,
an optional sign, fraction and exponent. A single value may have leading blanks, not trailing ones; a vector is
split at spaces."""

# Physical ranges: a value outside is a typo or garbage, and would surface later as overflow or a reach error.
MAX_MASS = 1e9
"""Largest mass of a link [kg] (a large space station is 4e5 kg)."""
MAX_LENGTH = 1e4
"""Largest |coordinate| of an origin [m]."""
MAX_INERTIA = 1e15
"""Largest |component| of an inertia [kg m²] (a mass of MAX_MASS at a radius of 1e3 m)."""
MAX_ANGLE = 1e3
"""Largest |angle| of a roll-pitch-yaw or a joint limit [rad]."""
MAX_MAGNITUDE = 1e12
"""Largest |value| of a joint's effort, velocity, damping or friction."""

_RANGES = {
    "xyz": (MAX_LENGTH, " m"),
    "rpy": (MAX_ANGLE, " rad"),
    "value": (MAX_MASS, " kg"),
    "lower": (MAX_ANGLE, ""),
    "upper": (MAX_ANGLE, ""),
}


def warn_if_no_rigid_body(what: str, moments: np.ndarray, slack: float, stacklevel: int = 2) -> None:
    """Warn, and go on with them as given, when the principal ``moments`` [kg m²] of ``what`` break the triangle
    inequality I₁ + I₂ ≥ I₃ (which every rigid body's keep) by more than ``slack``; ``stacklevel`` as the caller's own
    ``warnings.warn`` would take it. A URDF's links, a configuration's base and target all say it this way."""
    a, b, c = np.sort(moments)
    if a + b < c - slack:
        warnings.warn(
            f"{what} has principal moments {np.round(moments, 6).tolist()} kg m², which break the triangle "
            f"inequality ({a:.4g} + {b:.4g} < {c:.4g}): no rigid body has them; used as given",
            UserWarning,
            stacklevel=stacklevel + 1,
        )


def _numbers(
    element,
    attribute: str,
    count: int,
    where: str,
    source: str,
    default: str | None = None,
    magnitude: float | None = None,
    unit: str = "",
) -> list[float] | None:
    text = element.get(attribute, default) if element is not None else default
    if text is None:
        return None
    parts = [part for part in text.split(" ") if part] if count > 1 else [text.lstrip(" ")] if text.strip(" ") else []
    values = [float(part) for part in parts if NUMBER.fullmatch(part)]
    if len(parts) != count or len(values) != count or not all(math.isfinite(v) for v in values):
        expected = "a finite number" if count == 1 else f"{count} finite numbers separated by spaces"
        raise RobotError(
            f"{source}: {where} {attribute}={quoted(text)} must be {expected}, written with ASCII digits as urdfdom "
            "reads them (e.g. 1.5e-3; no '_', other scripts' digits or trailing blanks)"
        )
    if magnitude is None:
        magnitude, unit = _RANGES.get(attribute, (MAX_MAGNITUDE, ""))
    for value in values:
        if abs(value) > magnitude:
            raise RobotError(
                f"{source}: {where} {attribute}={quoted(text)} is out of range: each value must lie within "
                f"±{magnitude:g}{unit}; check the units and the number"
            )
    return values


@dataclass
class UrdfNumbers:
    """What the check read: each link's inertial (mass [kg], centre [m], rpy [rad], inertia [kg m²] in the inertial
    frame) and each joint's (parent link, child link, type, origin xyz [m], rpy [rad])."""

    inertials: dict[str, tuple[float, list[float], list[float], np.ndarray]] = field(default_factory=dict)
    joints: dict[str, tuple[str, str, str, list[float], list[float]]] = field(default_factory=dict)
    root: str = ""


def _check_tree(root, source: str) -> str:
    """The root link's name; a RobotError when the joints do not form a tree over the links."""
    parent_of: dict[str, tuple[str, str]] = {}
    for joint in root.findall("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if parent is None or child is None or not parent.get("link") or not child.get("link"):
            raise RobotError(
                f"{source}: joint {quoted(joint.get('name', '?'))} needs <parent link=...> and <child link=...>"
            )
        name, child_link = joint.get("name", "?"), child.get("link")
        if child_link in parent_of:
            raise RobotError(
                f"{source}: the joints do not form a tree: link {quoted(child_link)} is the child of both joint "
                f"{quoted(parent_of[child_link][1])} and joint {quoted(name)}; a link may hang from one joint only"
            )
        parent_of[child_link] = (parent.get("link"), name)
    links = [link.get("name", "?") for link in root.findall("link")]
    settled: set[str] = set()  # links whose chain of parents is known to end at a root (each link walked once)
    for link in links:
        chain, on_chain, current = [], set(), link
        while current not in settled:
            if current in on_chain:
                loop = chain[chain.index(current) :] + [current]
                raise RobotError(
                    f"{source}: the joints do not form a tree: link {quoted(current)} is its own ancestor "
                    f"({' <- '.join(quoted(x) for x in loop[:8])}{' <- …' if len(loop) > 8 else ''}); break the loop"
                )
            chain.append(current)
            on_chain.add(current)
            if current not in parent_of:
                break
            current = parent_of[current][0]
        settled.update(chain)
    roots = [link for link in links if link not in parent_of]
    if len(roots) != 1:
        found = ", ".join(quoted(r) for r in roots[:5]) or "none"
        raise RobotError(
            f"{source}: the joints do not form a tree with one root link (roots: {found}); connect the links"
        )
    return roots[0]


def check_urdf(root, source: str) -> UrdfNumbers:
    """Check the ``<robot>`` element ``root`` (an lxml or ElementTree element); raise RobotError on the first problem.

    Returns the numbers read, for :func:`check_loaded`."""
    read = UrdfNumbers()
    moved_by = {
        child.get("link"): joint.get("name") for joint in root.findall("joint") for child in joint.findall("child")
    }
    for link in root.findall("link"):
        name = quoted(link.get("name", "?"))
        inertial = link.find("inertial")
        if inertial is None:
            continue
        joint = moved_by.get(link.get("name"))
        where = f"link {name}{f' (body of joint {quoted(joint)})' if joint else ''} <inertial>"
        centre = _numbers(inertial.find("origin"), "xyz", 3, f"{where} <origin>", source) or [0.0] * 3
        rpy = _numbers(inertial.find("origin"), "rpy", 3, f"{where} <origin>", source) or [0.0] * 3
        mass_element = inertial.find("mass")
        if mass_element is None:
            raise RobotError(f"{source}: {where} has no <mass value=...>; give the link's mass [kg]")
        (mass,) = _numbers(mass_element, "value", 1, f"{where} <mass>", source, default="")
        if mass < 0:
            raise RobotError(f"{source}: {where} has mass {mass:g} kg; a mass must be ≥ 0")
        inertia_element = inertial.find("inertia")
        keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
        if inertia_element is None:
            read.inertials[link.get("name")] = (mass, centre, rpy, np.zeros((3, 3)))
            continue
        ixx, ixy, ixz, iyy, iyz, izz = (
            _numbers(
                inertia_element, key, 1, f"{where} <inertia>", source, default="0", magnitude=MAX_INERTIA, unit=" kg m²"
            )[0]
            for key in keys
        )
        inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        read.inertials[link.get("name")] = (mass, centre, rpy, inertia)
        moments = np.linalg.eigvalsh(inertia)
        scale = max(1.0, float(np.abs(moments).max()))
        if moments.min() < -1e-9 * scale:
            raise RobotError(
                f"{source}: {where} <inertia> is not positive semi-definite (principal moments "
                f"{np.round(moments, 6).tolist()} kg m²); check the signs of ixx … izz"
            )
        warn_if_no_rigid_body(f"{source}: {where} <inertia>", moments, 1e-9 * scale, stacklevel=2)
    read.root = _check_tree(root, source)
    for joint in root.findall("joint"):  # direct children: <transmission> has <joint> elements too
        name = quoted(joint.get("name", "?"))
        kind = joint.get("type", "")
        where = f"joint {name}"
        if kind not in SUPPORTED_JOINTS:
            raise RobotError(
                f"{source}: {where} has type {quoted(kind)}; supported types are {', '.join(sorted(SUPPORTED_JOINTS))} "
                "(the spacecraft base is the only free body)"
            )
        if kind != "fixed" and joint.find("mimic") is not None:
            raise RobotError(
                f"{source}: {where} has a <mimic> tag; coupled joints are not supported: make it fixed "
                "(or lock it, arm.locked_joints), or drop the tag"
            )
        xyz = _numbers(joint.find("origin"), "xyz", 3, f"{where} <origin>", source) or [0.0] * 3
        rpy = _numbers(joint.find("origin"), "rpy", 3, f"{where} <origin>", source) or [0.0] * 3
        read.joints[joint.get("name", "?")] = (
            joint.find("parent").get("link"),
            joint.find("child").get("link"),
            kind,
            xyz,
            rpy,
        )
        axis = _numbers(joint.find("axis"), "xyz", 3, f"{where} <axis>", source)
        if axis is not None and kind != "fixed" and np.linalg.norm(axis) < 1e-12:
            raise RobotError(
                f"{source}: {where} <axis> xyz={quoted(joint.find('axis').get('xyz'))} is zero; give the joint's direction"
            )
        limit = joint.find("limit")
        if limit is not None:
            values = {
                key: _numbers(limit, key, 1, f"{where} <limit>", source)
                for key in ("lower", "upper", "effort", "velocity")
            }
            lower, upper = values["lower"], values["upper"]
            if lower is not None and upper is not None and lower[0] > upper[0]:
                raise RobotError(f"{source}: {where} <limit> lower={lower[0]:g} is above upper={upper[0]:g}")
            for key in ("effort", "velocity"):
                if values[key] is not None and values[key][0] < 0:
                    raise RobotError(f"{source}: {where} <limit> {key}={values[key][0]:g} is negative")
        dynamics = joint.find("dynamics")
        for key in ("damping", "friction"):
            _numbers(dynamics, key, 1, f"{where} <dynamics>", source)
    return read


def check_loaded(read: UrdfNumbers, model, source: str) -> None:
    """Refuse any difference between what Pinocchio loaded into ``model`` (a free-flyer model built from the same
    URDF) and what :func:`check_urdf` read: each body's mass and inertia (its link's and those of the links fixed
    to it) and each joint's placement, naming the link or joint."""
    import pinocchio as pin

    frames = {frame.name: frame for frame in model.frames if frame.type == pin.FrameType.BODY}
    joint_ids = {model.names[j]: j for j in range(model.njoints)}

    def placement(xyz, rpy) -> pin.SE3:
        return pin.SE3(pin.rpy.rpyToMatrix(*rpy), np.array(xyz, dtype=float))

    def close(a: np.ndarray, b: np.ndarray, scale: float) -> bool:
        return bool(np.all(np.abs(np.asarray(a) - np.asarray(b)) <= 1e-9 * max(1.0, scale)))

    for name, (parent, child, kind, xyz, rpy) in read.joints.items():
        if parent not in frames or child not in frames:
            continue  # a link Pinocchio does not keep as a body frame: nothing to compare
        expected = frames[parent].placement * placement(xyz, rpy)
        if kind != "fixed" and name in joint_ids:
            loaded = model.jointPlacements[joint_ids[name]]
        else:
            loaded = frames[child].placement
        if not (
            close(loaded.translation, expected.translation, float(np.abs(expected.translation).max()))
            and close(loaded.rotation, expected.rotation, 1.0)
        ):
            raise RobotError(
                f"{source}: joint {quoted(name)} was loaded by Pinocchio at {np.round(loaded.translation, 6).tolist()} m, "
                f"not at the origin read from the file ({np.round(expected.translation, 6).tolist()} m); write its "
                "<origin> with plain ASCII numbers separated by spaces"
            )
    expected_bodies = [pin.Inertia.Zero() for _ in range(model.njoints)]
    for link, (mass, centre, rpy, inertia) in read.inertials.items():
        if link not in frames:
            continue
        R = pin.rpy.rpyToMatrix(*rpy)
        own = pin.Inertia(mass, np.array(centre, dtype=float), R @ inertia @ R.T)
        expected_bodies[frames[link].parentJoint] += frames[link].placement.act(own)
    for j in range(1, model.njoints):
        loaded, expected = model.inertias[j], expected_bodies[j]
        scale = max(abs(expected.mass), float(np.abs(expected.inertia).max()), abs(loaded.mass))
        if not (
            close(loaded.mass, expected.mass, scale)
            and close(loaded.inertia, expected.inertia, scale)
            and close(loaded.lever * loaded.mass, expected.lever * expected.mass, scale)
        ):
            links = [name for name, frame in frames.items() if frame.parentJoint == j]
            raise RobotError(
                f"{source}: the body of joint {quoted(model.names[j])} (link {', '.join(quoted(x) for x in links)}) was "
                f"loaded by Pinocchio with mass {loaded.mass:.6g} kg, not the {expected.mass:.6g} kg read from the file "
                "(or with another inertia); write its <inertial> numbers in plain ASCII, without trailing blanks"
            )


def check_urdf_file(path, source: str) -> UrdfNumbers:
    """Parse the URDF file at ``path`` (without entities or network access) and :func:`check_urdf` it."""
    from lxml import etree

    parser = etree.XMLParser(resolve_entities=False, no_network=True, huge_tree=False, remove_comments=True)
    try:
        tree = etree.parse(str(path), parser)
    except PermissionError:
        raise RobotError(f"{source}: permission denied; make the file readable (chmod u+r)") from None
    except OSError as error:
        if "ermission" in str(error):
            raise RobotError(f"{source}: permission denied; make the file readable (chmod u+r)") from None
        raise RobotError(f"{source}: cannot read it ({quoted(str(error))})") from None
    except etree.XMLSyntaxError as error:
        raise RobotError(f"{source}: not a valid URDF (XML: {quoted(str(error))})") from None
    root = tree.getroot()
    if root.tag != "robot":
        raise RobotError(f"{source}: not a URDF: the top element is <{quoted(root.tag)}>, not <robot>")
    return check_urdf(root, source)


def check_urdf_text(text: str, source: str) -> UrdfNumbers:
    """:func:`check_urdf` on URDF XML text (what a campaign's worker receives instead of a file)."""
    from lxml import etree

    parser = etree.XMLParser(resolve_entities=False, no_network=True, huge_tree=False, remove_comments=True)
    try:
        root = etree.fromstring(text.encode(), parser)
    except etree.XMLSyntaxError as error:
        raise RobotError(f"{source}: not a valid URDF (XML: {quoted(str(error))})") from None
    return check_urdf(root, source)
