"""The keep-out volume around the spacecraft body: a box in the base frame, grown by a clearance [m].

The body is the base link's box: ``base.size`` of a mounted arm, or the base link's geometry in the URDF (its
``<collision>``, else its ``<visual>``: a box as it is; a sphere or a cylinder by its bounding box), centred
where that geometry is placed in the base frame. The end-effector keeps out of the set of points closer than
the clearance c to the box,

    d(q) = | max(|x_E(q) − b| − h, 0) | ≥ c,        x_E(q) = the end-effector in the base frame [m],

b the box's centre and h its half sizes. d depends on the joint angles only (not on the attitude): it is checked
on every configuration that the batched follower samples along a motion (:class:`KeepOutFollower`), and on the
per-sample follower's trajectory (:func:`trajectory_clearance`).
"""

from __future__ import annotations

import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ffsr_pin.follow.engine.integrator import BatchFollower
from ffsr_pin.model.robot import ARM_Q


@dataclass(frozen=True)
class BodyBox:
    """The body's box in the base frame: centre [m] (3,), half sizes [m] (3,), and where it comes from."""

    centre: np.ndarray
    half: np.ndarray
    source: str

    @property
    def radius(self) -> float:
        """[m] the box's bounding radius about the base frame's origin."""
        return float(np.linalg.norm(np.abs(self.centre) + self.half))

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Distance [m] of base-frame points (…, 3) from the box (0 inside)."""
        return np.linalg.norm(np.maximum(np.abs(points - self.centre) - self.half, 0.0), axis=-1)


def _geometry_box(link: ElementTree.Element) -> tuple[np.ndarray, np.ndarray] | None:
    for tag in ("collision", "visual"):
        for element in link.findall(tag):
            geometry = element.find("geometry")
            if geometry is None:
                continue
            origin = element.find("origin")
            centre = np.array(
                [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
            )
            box, sphere, cylinder = geometry.find("box"), geometry.find("sphere"), geometry.find("cylinder")
            if box is not None:
                half = 0.5 * np.array([float(v) for v in box.get("size").split()])
            elif sphere is not None:
                half = np.full(3, float(sphere.get("radius")))
            elif cylinder is not None:  # any orientation: the cube bounding its bounding sphere
                half = np.full(3, float(np.hypot(float(cylinder.get("radius")), 0.5 * float(cylinder.get("length")))))
            else:
                continue
            return centre, half
    return None


def body_box(config, robot, urdf_text: str) -> BodyBox | None:
    """The base body's box: ``base.size`` of a mounted arm, else the URDF base link's geometry; None if neither
    gives one (a mesh only)."""
    if config.base is not None and config.base.size is not None:
        return BodyBox(np.zeros(3), 0.5 * np.asarray(config.base.size, dtype=float), "base.size")
    root = ElementTree.fromstring(urdf_text)
    children = {joint.find("child").get("link") for joint in root.findall("joint") if joint.find("child") is not None}
    base = next((link for link in root.findall("link") if link.get("name") not in children), None)
    found = None if base is None else _geometry_box(base)
    if found is None:
        return None
    return BodyBox(found[0], found[1], f"the geometry of link {base.get('name')!r} in {robot.source}")


class EndEffectorInBase:
    """x_E(q) [m]: the end-effector in the base frame, for a batch of joint angles (…, N) (Pinocchio's
    forward kinematics with the base at the identity)."""

    def __init__(self, robot) -> None:
        self.model = robot.model
        self.data = self.model.createData()
        self.frame = robot.ee_frame_id
        self.q = pin.neutral(self.model)

    def __call__(self, joint_angles: np.ndarray) -> np.ndarray:
        flat = np.asarray(joint_angles, dtype=float).reshape(-1, joint_angles.shape[-1])
        out = np.empty((flat.shape[0], 3))
        q = self.q.copy()
        for k, angles in enumerate(flat):
            q[ARM_Q] = angles
            pin.forwardKinematics(self.model, self.data, q)
            out[k] = pin.updateFramePlacement(self.model, self.data, self.frame).translation
        return out.reshape(joint_angles.shape[:-1] + (3,))


class KeepOut:
    """How far [m] each configuration's end-effector lies inside the keep-out volume (0 outside)."""

    def __init__(self, robot, box: BodyBox, clearance: float) -> None:
        self.box, self.clearance = box, float(clearance)
        self.ee = EndEffectorInBase(robot)

    def penetration(self, joint_angles: np.ndarray) -> np.ndarray:
        return np.maximum(self.clearance - self.box.distance(self.ee(joint_angles)), 0.0)


class KeepOutFollower(BatchFollower):
    """The batched follower, with the keep-out volume as one more configuration limit: a configuration whose
    end-effector lies inside it counts as outside the joint limits (``joint_limit_violation`` [m or rad], the
    larger of the two excesses), so that motion is not admissible."""

    def __init__(self, follower, keep_out: KeepOut | None, **options) -> None:
        super().__init__(follower, **options)
        self.keep_out = keep_out

    def _limit_excess(self, Q: np.ndarray) -> np.ndarray:
        excess = super()._limit_excess(Q)
        if self.keep_out is None:
            return excess
        return np.maximum(excess, self.keep_out.penetration(Q))


def trajectory_clearance(keep_out: KeepOut, joint_angles: np.ndarray) -> float:
    """The smallest distance [m] of the end-effector from the body's box along a trajectory of joint angles (T, N)."""
    return float(np.min(keep_out.box.distance(keep_out.ee(np.asarray(joint_angles, dtype=float)))))
