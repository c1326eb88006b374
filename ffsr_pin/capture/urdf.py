"""The stack as a URDF: the robot's URDF with the target as a link fixed at the grasp (``ffsr info --with-target``).

The target becomes a link ``<name>`` with its mass and inertia about its origin (its CM), joined to the
end-effector's link by a fixed joint ``<name>_fixed`` at ᴱM_T (by default the grasp frame on the end-effector
frame, :func:`ffsr_pin.capture.stack.nominal_attachment`); a massless link ``<name>_grasp`` marks the grasp frame.
Its visual is the configuration's mesh, or a box with the target's principal moments. Loaded by Pinocchio with a
free-flyer root, the file gives :func:`ffsr_pin.capture.locked.locked_stack`'s model (a fixed joint adds its
child's inertia to the parent joint's body), and MuJoCo replays the braking on it (tests/test_mujoco_capture.py).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ffsr_pin.capture.stack import grasp_placement, nominal_attachment
from ffsr_pin.capture.target import TargetSpec
from ffsr_pin.errors import RobotError


def _origin(parent, placement: pin.SE3) -> None:
    from lxml import etree

    rpy = pin.rpy.matrixToRpy(placement.rotation)
    etree.SubElement(
        parent,
        "origin",
        xyz=" ".join(repr(float(x)) for x in placement.translation),
        rpy=" ".join(repr(float(x)) for x in rpy),
    )


def _visual(link, spec: TargetSpec) -> None:
    from lxml import etree

    visual = etree.SubElement(link, "visual")
    moments, axes = np.linalg.eigh(spec.inertia)
    if np.linalg.det(axes) < 0:
        axes[:, 2] *= -1.0
    _origin(visual, pin.SE3(np.eye(3), np.zeros(3)) if spec.visual is not None else pin.SE3(axes, np.zeros(3)))
    geometry = etree.SubElement(visual, "geometry")
    if spec.visual is not None:
        etree.SubElement(geometry, "mesh", filename=str(spec.visual))
    else:
        etree.SubElement(geometry, "box", size=" ".join(f"{x:.6g}" for x in spec.box_size()))
    material = etree.SubElement(visual, "material", name=f"{spec.name}_silver")
    etree.SubElement(material, "color", rgba="0.75 0.75 0.78 1.0")


def with_target(text: str, spec: TargetSpec, end_effector: str, attachment: pin.SE3 | None = None) -> str:
    """The URDF ``text`` with the target fixed at ``attachment`` = ᴱM_T on the link ``end_effector`` (or the child
    link of a joint of that name)."""
    from lxml import etree

    root = etree.fromstring(text.encode("utf-8"))
    links = {link.get("name") for link in root.findall("link")}
    joints = {joint.get("name"): joint for joint in root.findall("joint")}
    if end_effector in links:
        parent = end_effector
    elif end_effector in joints and joints[end_effector].find("child") is not None:
        parent = joints[end_effector].find("child").get("link")
    else:
        raise RobotError(f"the end-effector {end_effector!r} is no link of the URDF; the target cannot be fixed on it")
    taken = {spec.name, f"{spec.name}_grasp"} & links | {f"{spec.name}_fixed", f"{spec.name}_grasp_fixed"} & set(joints)
    if taken:
        raise RobotError(f"the URDF already has {sorted(taken)[0]!r}; give the target another name (target.name)")
    attachment = nominal_attachment(spec) if attachment is None else attachment

    link = etree.SubElement(root, "link", name=spec.name)
    inertial = etree.SubElement(link, "inertial")
    _origin(inertial, pin.SE3.Identity())
    etree.SubElement(inertial, "mass", value=repr(float(spec.mass)))
    I = spec.inertia
    etree.SubElement(
        inertial,
        "inertia",
        **{
            key: repr(float(I[i, j]))
            for key, (i, j) in {
                "ixx": (0, 0),
                "ixy": (0, 1),
                "ixz": (0, 2),
                "iyy": (1, 1),
                "iyz": (1, 2),
                "izz": (2, 2),
            }.items()
        },
    )
    _visual(link, spec)
    etree.SubElement(root, "link", name=f"{spec.name}_grasp")
    for name, parent_link, child, placement in (
        (f"{spec.name}_fixed", parent, spec.name, attachment),
        (f"{spec.name}_grasp_fixed", spec.name, f"{spec.name}_grasp", grasp_placement(spec)),
    ):
        joint = etree.SubElement(root, "joint", name=name, type="fixed")
        _origin(joint, placement)
        etree.SubElement(joint, "parent", link=parent_link)
        etree.SubElement(joint, "child", link=child)
    return etree.tostring(root, encoding="unicode")


__all__ = ["with_target"]
