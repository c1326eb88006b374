"""Generate the paper's two robots as URDF from Tables I and II (the single source of their numbers).

Usage:  python scripts/make_paper_robots.py [OUTPUT_DIR]      (default: robots/)

Conventions (see shared/paper-facts.md):
- Every link lies along its local x axis: its CM sits at l_i from its joint, the next joint (or the
  end-effector) at l_i + r_i.
- Planar robot (Table I): all joints turn about the base z axis; joint 1 is at r0 along base x.
- Spatial robot (Table II): joint 1 turns about base z at r0 = [0, 0, 0.5] m; body 1 is massless and of zero
  length; joints 2 and 3 turn about the link frame's -y axis, so that positive q2 lifts link 2 towards +z.
  Table II's inertias are given with x along the link and z along the joint axis; in the URDF link frames the
  joint axis is y, so Table II's I_zz goes to iyy and I_yy to izz.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import yourdfpy

# Table I: body -> (l_i [m], r_i [m], m_i [kg], I_i [kg m^2] about z)
TABLE_I = {
    0: dict(l=0.5, r=0.5, m=400.0, I=66.67),
    1: dict(l=1.0, r=1.0, m=40.0, I=3.33),
    2: dict(l=0.5, r=0.5, m=30.0, I=2.50),
}
# Table II: body -> (l_i, r_i, m_i, (Ixx, Iyy, Izz) with x along the link, z along the joint axis)
TABLE_II = {
    0: dict(l=None, r=(0.0, 0.0, 0.5), m=400.0, I=(66.67, 66.67, 66.67)),
    1: dict(l=0.0, r=0.0, m=0.0, I=(0.0, 0.0, 0.0)),
    2: dict(l=0.5, r=0.5, m=40.0, I=(0.001, 2.5, 2.5)),
    3: dict(l=0.5, r=0.5, m=30.0, I=(0.001, 7.5, 1.7)),
}

LINK_RADIUS = 0.05  # [m] visual only


def _origin(xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)) -> np.ndarray:
    T = np.eye(4)
    cr, sr = np.cos(rpy[0]), np.sin(rpy[0])
    cp, sp = np.cos(rpy[1]), np.sin(rpy[1])
    cy, sy = np.cos(rpy[2]), np.sin(rpy[2])
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    T[:3, :3] = Rz @ Ry @ Rx
    T[:3, 3] = xyz
    return T


def _material(name: str, rgba) -> yourdfpy.Material:
    return yourdfpy.Material(name=name, color=yourdfpy.Color(rgba=np.array(rgba, dtype=float)))


def _inertial(mass: float, com_x: float, diag) -> yourdfpy.Inertial:
    return yourdfpy.Inertial(origin=_origin((com_x, 0.0, 0.0)), mass=mass, inertia=np.diag(diag).astype(float))


def _rod_visual(length: float, material: yourdfpy.Material) -> yourdfpy.Visual:
    cylinder = yourdfpy.Cylinder(radius=LINK_RADIUS, length=length)
    return yourdfpy.Visual(
        origin=_origin((length / 2, 0.0, 0.0), (0.0, np.pi / 2, 0.0)),
        geometry=yourdfpy.Geometry(cylinder=cylinder),
        material=material,
    )


def _base_link(mass: float, inertia_diag, size, material) -> yourdfpy.Link:
    box = yourdfpy.Box(size=np.array(size, dtype=float))
    return yourdfpy.Link(
        name="base",
        inertial=yourdfpy.Inertial(origin=_origin(), mass=mass, inertia=np.diag(inertia_diag).astype(float)),
        visuals=[yourdfpy.Visual(origin=_origin(), geometry=yourdfpy.Geometry(box=box), material=material)],
    )


def _ee_link(material) -> yourdfpy.Link:
    sphere = yourdfpy.Sphere(radius=0.06)
    return yourdfpy.Link(
        name="ee", visuals=[yourdfpy.Visual(geometry=yourdfpy.Geometry(sphere=sphere), material=material)]
    )


def _revolute(name, parent, child, xyz, axis) -> yourdfpy.Joint:
    # "revolute" with wide limits rather than "continuous": Pinocchio gives a continuous joint two
    # configuration coordinates (cos, sin), and the paper's joint angles are plain angles.
    limit = yourdfpy.Limit(effort=1000.0, velocity=100.0, lower=-100.0, upper=100.0)
    return yourdfpy.Joint(
        name=name,
        type="revolute",
        parent=parent,
        child=child,
        origin=_origin(xyz),
        axis=np.array(axis, dtype=float),
        limit=limit,
    )


def planar_2dof() -> yourdfpy.URDF:
    """Table I: a 2-dof planar arm on a base that turns about z. Ixx = Iyy = Izz/2 (thin plates)."""
    gold, blue, red = (
        _material("gold", (0.85, 0.65, 0.2, 1)),
        _material("blue", (0.2, 0.4, 0.8, 1)),
        _material("red", (0.8, 0.2, 0.2, 1)),
    )
    b0, b1, b2 = TABLE_I[0], TABLE_I[1], TABLE_I[2]
    plate = lambda I: (I / 2, I / 2, I)  # noqa: E731  planar body: only Izz matters
    side = 2 * b0["r"]
    links = [
        _base_link(b0["m"], plate(b0["I"]), (side, side, 0.2), gold),
        yourdfpy.Link(
            name="link1",
            inertial=_inertial(b1["m"], b1["l"], plate(b1["I"])),
            visuals=[_rod_visual(b1["l"] + b1["r"], blue)],
        ),
        yourdfpy.Link(
            name="link2",
            inertial=_inertial(b2["m"], b2["l"], plate(b2["I"])),
            visuals=[_rod_visual(b2["l"] + b2["r"], blue)],
        ),
        _ee_link(red),
    ]
    joints = [
        _revolute("joint1", "base", "link1", (b0["r"], 0, 0), (0, 0, 1)),
        _revolute("joint2", "link1", "link2", (b1["l"] + b1["r"], 0, 0), (0, 0, 1)),
        yourdfpy.Joint(
            name="ee_joint", type="fixed", parent="link2", child="ee", origin=_origin((b2["l"] + b2["r"], 0, 0))
        ),
    ]
    return yourdfpy.URDF(
        robot=yourdfpy.Robot(name="planar_2dof", links=links, joints=joints, materials=[gold, blue, red])
    )


def spatial_3dof() -> yourdfpy.URDF:
    """Table II: a 3-dof arm (azimuth joint, then two parallel elevation joints) on a spatial base."""
    gold, blue, red = (
        _material("gold", (0.85, 0.65, 0.2, 1)),
        _material("blue", (0.2, 0.4, 0.8, 1)),
        _material("red", (0.8, 0.2, 0.2, 1)),
    )
    b0, b2, b3 = TABLE_II[0], TABLE_II[2], TABLE_II[3]

    def link_frame_inertia(I):  # (along link, third axis, joint axis) -> URDF (x, y = joint axis, z)
        return (I[0], I[2], I[1])

    links = [
        _base_link(b0["m"], b0["I"], (1.0, 1.0, 1.0), gold),
        yourdfpy.Link(name="link1"),  # massless, zero length (Table II body 1)
        yourdfpy.Link(
            name="link2",
            inertial=_inertial(b2["m"], b2["l"], link_frame_inertia(b2["I"])),
            visuals=[_rod_visual(b2["l"] + b2["r"], blue)],
        ),
        yourdfpy.Link(
            name="link3",
            inertial=_inertial(b3["m"], b3["l"], link_frame_inertia(b3["I"])),
            visuals=[_rod_visual(b3["l"] + b3["r"], blue)],
        ),
        _ee_link(red),
    ]
    joints = [
        _revolute("joint1", "base", "link1", b0["r"], (0, 0, 1)),
        _revolute("joint2", "link1", "link2", (0, 0, 0), (0, -1, 0)),
        _revolute("joint3", "link2", "link3", (b2["l"] + b2["r"], 0, 0), (0, -1, 0)),
        yourdfpy.Joint(
            name="ee_joint", type="fixed", parent="link3", child="ee", origin=_origin((b3["l"] + b3["r"], 0, 0))
        ),
    ]
    return yourdfpy.URDF(
        robot=yourdfpy.Robot(name="spatial_3dof", links=links, joints=joints, materials=[gold, blue, red])
    )


def main(argv: list[str]) -> int:
    out = Path(argv[1]) if len(argv) > 1 else Path(__file__).resolve().parents[1] / "robots"
    out.mkdir(parents=True, exist_ok=True)
    for name, build in (("planar_2dof", planar_2dof), ("spatial_3dof", spatial_3dof)):
        path = out / f"{name}.urdf"
        build().write_xml_file(str(path))
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
