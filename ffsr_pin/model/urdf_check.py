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
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from ffsr_pin.errors import RobotError
from ffsr_pin.quoting import quoted

SUPPORTED_JOINTS = {"revolute", "continuous", "prismatic", "fixed"}
"""Joint types Pinocchio builds; the arm checks of robot.py then keep revolute ones only."""


def _numbers(element, attribute: str, count: int, where: str, source: str, default: str | None = None) -> list[float] | None:
    text = element.get(attribute, default) if element is not None else default
    if text is None:
        return None
    parts = text.split()
    try:
        values = [float(part) for part in parts]
    except ValueError:
        values = []
    if len(values) != count or not all(math.isfinite(v) for v in values):
        expected = "a finite number" if count == 1 else f"{count} finite numbers"
        raise RobotError(f"{source}: {where} {attribute}={quoted(text)} must be {expected}")
    return values


def check_urdf(root, source: str) -> None:
    """Check the ``<robot>`` element ``root`` (an lxml or ElementTree element); raise RobotError on the first problem."""
    moved_by = {child.get("link"): joint.get("name") for joint in root.findall("joint") for child in joint.findall("child")}
    for link in root.findall("link"):
        name = quoted(link.get("name", "?"))
        inertial = link.find("inertial")
        if inertial is None:
            continue
        joint = moved_by.get(link.get("name"))
        where = f"link {name}{f' (body of joint {quoted(joint)})' if joint else ''} <inertial>"
        _numbers(inertial.find("origin"), "xyz", 3, f"{where} <origin>", source)
        _numbers(inertial.find("origin"), "rpy", 3, f"{where} <origin>", source)
        mass_element = inertial.find("mass")
        if mass_element is None:
            raise RobotError(f"{source}: {where} has no <mass value=...>; give the link's mass [kg]")
        (mass,) = _numbers(mass_element, "value", 1, f"{where} <mass>", source, default="")
        if mass < 0:
            raise RobotError(f"{source}: {where} has mass {mass:g} kg; a mass must be ≥ 0")
        inertia_element = inertial.find("inertia")
        keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
        if inertia_element is None:
            continue
        ixx, ixy, ixz, iyy, iyz, izz = (_numbers(inertia_element, key, 1, f"{where} <inertia>", source, default="0")[0] for key in keys)
        inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        moments = np.linalg.eigvalsh(inertia)
        scale = max(1.0, float(np.abs(moments).max()))
        if moments.min() < -1e-9 * scale:
            raise RobotError(
                f"{source}: {where} <inertia> is not positive semi-definite (principal moments "
                f"{np.round(moments, 6).tolist()} kg m²); check the signs of ixx … izz"
            )
        a, b, c = np.sort(moments)
        if a + b < c - 1e-9 * scale:
            warnings.warn(
                f"{source}: {where} <inertia> has principal moments {np.round(moments, 6).tolist()} kg m², which break "
                f"the triangle inequality ({a:.4g} + {b:.4g} < {c:.4g}): no rigid body has them; used as given",
                UserWarning, stacklevel=2,
            )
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
        _numbers(joint.find("origin"), "xyz", 3, f"{where} <origin>", source)
        _numbers(joint.find("origin"), "rpy", 3, f"{where} <origin>", source)
        axis = _numbers(joint.find("axis"), "xyz", 3, f"{where} <axis>", source)
        if axis is not None and kind != "fixed" and np.linalg.norm(axis) < 1e-12:
            raise RobotError(f"{source}: {where} <axis> xyz={quoted(joint.find('axis').get('xyz'))} is zero; give the joint's direction")
        limit = joint.find("limit")
        if limit is not None:
            values = {key: _numbers(limit, key, 1, f"{where} <limit>", source) for key in ("lower", "upper", "effort", "velocity")}
            lower, upper = values["lower"], values["upper"]
            if lower is not None and upper is not None and lower[0] > upper[0]:
                raise RobotError(f"{source}: {where} <limit> lower={lower[0]:g} is above upper={upper[0]:g}")
            for key in ("effort", "velocity"):
                if values[key] is not None and values[key][0] < 0:
                    raise RobotError(f"{source}: {where} <limit> {key}={values[key][0]:g} is negative")
        dynamics = joint.find("dynamics")
        for key in ("damping", "friction"):
            _numbers(dynamics, key, 1, f"{where} <dynamics>", source)


def check_urdf_file(path, source: str) -> None:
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
    check_urdf(root, source)


def check_urdf_text(text: str, source: str) -> None:
    """:func:`check_urdf` on URDF XML text (what a campaign's worker receives instead of a file)."""
    from lxml import etree

    parser = etree.XMLParser(resolve_entities=False, no_network=True, huge_tree=False, remove_comments=True)
    try:
        root = etree.fromstring(text.encode(), parser)
    except etree.XMLSyntaxError as error:
        raise RobotError(f"{source}: not a valid URDF (XML: {quoted(str(error))})") from None
    check_urdf(root, source)
