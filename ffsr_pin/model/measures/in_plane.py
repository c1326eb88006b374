"""``in_plane``: the paper's S of Example 2 (eq 34), for an azimuth–elevation–elevation arm.

The measure owns its geometry. z is joint 1's axis (fixed in the base), u the horizontal direction of the
arm's plane (where the arm reaches at q2 = q3 = 0, turned by q1 about z) and w = z × u, normal to that plane.
S is the determinant of the in-plane 3×3 block of A: rows (h·w, ṙ_E·u, ṙ_E·z), columns (ω0·w, q̇2, q̇3). In q3
it has the form f0(q2) + f1(q2) sin q3 + f2(q2) cos q3, so the margin surface S = S0 has a closed form.

The DS event stays det S (the default, see :mod:`ffsr_pin.model.measures.base`): on the paper's arm the in-plane
block is the part of S that can lose rank (joint 1's column decouples), so S and det S vanish together
(checked in tests/test_measures.py).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ffsr_pin.errors import MeasureError
from ffsr_pin.model.batched_linalg import det_batch, einsum
from ffsr_pin.model.linalg import cross3, det_small
from ffsr_pin.model.measures.base import Measure


def joint_one_position(mm, joint_angles: np.ndarray) -> np.ndarray:
    """Position [m] of the first manipulator joint relative to the CM, in the base frame."""
    q = mm.robot.pinocchio_configuration(np.asarray(joint_angles, dtype=float), np.array([0.0, 0.0, 0.0, 1.0]))
    pin.forwardKinematics(mm.model, mm.data, q)
    com = pin.centerOfMass(mm.model, mm.data, q, False)
    return mm.data.oMi[2].translation - com


def arm_plane_geometry(mm) -> tuple[np.ndarray, np.ndarray]:
    """(z, u0): joint 1's axis and the arm's horizontal reach direction at q = 0, checked once per momentum model
    (kept on it as ``_in_plane_geometry``).

    The measure needs an azimuth–elevation–elevation arm: joint 2 normal to joint 1, joint 3 parallel to
    joint 2, checked at several configurations.
    """
    robot = mm.robot
    geometry = getattr(mm, "_in_plane_geometry", None)
    if geometry is None:
        if robot.planar or mm.dof != 3:
            raise MeasureError(
                "the in_plane measure applies to spatial 3-dof arms only; use augmented or generalized_jacobian"
            )
        rng = np.random.default_rng(1)
        for joint_angles in [np.zeros(3)] + [rng.uniform(-np.pi, np.pi, 3) for _ in range(3)]:
            axes = robot.joint_axes_in_base(joint_angles)
            if abs(axes[0] @ axes[1]) > 1e-6 or np.linalg.norm(np.cross(axes[1], axes[2])) > 1e-6:
                raise MeasureError(
                    "the in_plane measure needs joint 2 normal to joint 1 and joint 3 parallel to joint 2 "
                    "(an azimuth-elevation-elevation arm); use augmented or generalized_jacobian"
                )
        z = robot.joint_axes_in_base(np.zeros(3))[0]
        reach = mm.end_effector_position(np.zeros(3)) - joint_one_position(mm, np.zeros(3))
        horizontal = reach - (reach @ z) * z
        geometry = mm._in_plane_geometry = (z, horizontal / np.linalg.norm(horizontal))
    return geometry


def arm_plane_direction(mm, azimuth: float) -> np.ndarray:
    """u: the horizontal unit vector (⟂ joint 1's axis) along which the arm reaches when q2 = q3 = 0.

    Joint 1 turns everything after it about z, so u is u0 turned by q1 about z (Rodrigues' formula).
    """
    z, u0 = arm_plane_geometry(mm)
    return np.cos(azimuth) * u0 + np.sin(azimuth) * cross3(z, u0) + (1.0 - np.cos(azimuth)) * (z @ u0) * z


def in_plane_block(mm, joint_angles: np.ndarray, terms=None) -> np.ndarray:
    """The in-plane 3×3 block of A (see the module docstring)."""
    z, _ = arm_plane_geometry(mm)
    terms = terms if terms is not None and terms.D.shape == (3, 3) else mm.full_terms(joint_angles)
    u = arm_plane_direction(mm, joint_angles[0])
    w = cross3(z, u)
    return np.array(
        [
            [w @ terms.D @ w, w @ terms.Dq[:, 1], w @ terms.Dq[:, 2]],
            [u @ terms.J11 @ w, u @ terms.J12[:, 1], u @ terms.J12[:, 2]],
            [z @ terms.J11 @ w, z @ terms.J12[:, 1], z @ terms.J12[:, 2]],
        ]
    )


def arm_plane_frame(mm) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
    """z, u0 (:func:`arm_plane_geometry`), z × u0, z × (z × u0) and z · u0, computed once per momentum model (kept
    on it as ``_in_plane_frame``): what :func:`in_plane_blocks` turns by q1 at every configuration of a stack."""
    frame = getattr(mm, "_in_plane_frame", None)
    if frame is None:
        z, u0 = arm_plane_geometry(mm)
        zu = np.cross(z, u0)
        frame = mm._in_plane_frame = (z, u0, zu, np.cross(z, zu), z @ u0)
    return frame


def in_plane_blocks(mm, terms) -> np.ndarray:
    """The in-plane 3×3 block of A at each configuration of a stack (K, 3, 3) (see :func:`in_plane_block`);
    ``terms``: the engine's stacked terms, whose ``full_*`` keep the spatial 3-row blocks."""
    z, u0, zu, zzu, z_u0 = arm_plane_frame(mm)
    a = terms.joint_angles[:, 0]
    cos, sin = np.cos(a)[:, None], np.sin(a)[:, None]
    u = cos * u0 + sin * zu + ((1.0 - cos) * z_u0) * z  # u0 turned by q1 about z (Rodrigues)
    w = cos * zu + sin * zzu  # z × u
    D, Dq, J11, J12 = terms.full_D, terms.full_Dq, terms.full_J11, terms.full_J12
    # Two-operand einsums only: a three-operand one over these strided blocks sums a row differently by its place
    # in the stack (numpy's vector loop and its tail), so a sample's measure would depend on its batch.
    J11_w = einsum("kij,kj->ki", J11, w)
    B = np.empty((a.size, 3, 3))
    B[:, 0, 0] = einsum("ki,ki->k", w, einsum("kij,kj->ki", D, w))
    B[:, 0, 1:] = einsum("ki,kij->kj", w, Dq[:, :, 1:3])
    B[:, 1, 0] = einsum("ki,ki->k", u, J11_w)
    B[:, 1, 1:] = einsum("ki,kij->kj", u, J12[:, :, 1:3])
    B[:, 2, 0] = einsum("i,ki->k", z, J11_w)
    B[:, 2, 1:] = einsum("i,kij->kj", z, J12[:, :, 1:3])
    return B


def coefficients(measure: Measure, mm, q1: float, q2: float) -> tuple[float, float, float]:
    """f0(q2), f1(q2), f2(q2) of eq (34), from S at q3 = 0, π/2 and π."""
    S = [measure.value(mm, np.array([q1, q2, q3])) for q3 in (0.0, 0.5 * np.pi, np.pi)]
    return 0.5 * (S[0] + S[2]), S[1] - 0.5 * (S[0] + S[2]), 0.5 * (S[0] - S[2])


class InPlane(Measure):
    name = "in_plane"
    description = "the paper's S of Example 2 (eq 34), azimuth-elevation-elevation arms"

    def value(self, mm, joint_angles: np.ndarray, terms=None) -> float:
        return det_small(in_plane_block(mm, np.asarray(joint_angles, dtype=float), terms))

    def batched_value(self, mm, terms) -> np.ndarray:
        return det_batch(in_plane_blocks(mm, terms))

    def applies_to(self, mm) -> None:
        arm_plane_geometry(mm)

    def margin_q3(self, mm, q1: float, q2: float, margin: float) -> list[float] | None:
        """Eq (34) solved in closed form: f1 s3 + f2 c3 = ρ cos(q3 − φ) = S0 − f0."""
        f0, f1, f2 = coefficients(self, mm, q1, q2)
        rho, phase = np.hypot(f1, f2), np.arctan2(f1, f2)
        if rho == 0.0 or abs(margin - f0) > rho:
            return []
        spread = float(np.arccos((margin - f0) / rho))
        return sorted({float(np.angle(np.exp(1j * (phase + k * spread)))) for k in (1.0, -1.0)})

    def batched_margin_q3(self, mm, q1: np.ndarray, q2: np.ndarray, margin: float, terms) -> list:
        """:meth:`margin_q3` over stacks of (q1, q2) (K,), with S at q3 = 0, π/2, π from one stacked evaluation."""
        q1, q2 = np.asarray(q1, dtype=float), np.asarray(q2, dtype=float)
        Q = np.column_stack([np.repeat(q1, 3), np.repeat(q2, 3), np.tile([0.0, 0.5 * np.pi, np.pi], q1.size)])
        S = self.batched_value(mm, terms(Q)).reshape(-1, 3)
        f0, f1, f2 = 0.5 * (S[:, 0] + S[:, 2]), S[:, 1] - 0.5 * (S[:, 0] + S[:, 2]), 0.5 * (S[:, 0] - S[:, 2])
        rho, phase = np.hypot(f1, f2), np.arctan2(f1, f2)
        met = (rho != 0.0) & (np.abs(margin - f0) <= rho)
        spread = np.arccos(np.where(met, (margin - f0) / np.where(met, rho, 1.0), 1.0))
        roots = np.angle(np.exp(1j * (phase[:, None] + np.array([1.0, -1.0]) * spread[:, None])))
        return [sorted({float(x) for x in pair}) if ok else [] for pair, ok in zip(roots, met)]
