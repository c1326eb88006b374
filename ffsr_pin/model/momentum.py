"""Momentum conservation, the generalized Jacobian and the rates of eq (8) (paper sections II–III).

Everything here is expressed in the base frame (the paper's superscript 0) and does not depend on the base
attitude, so it is evaluated with the base at the identity attitude: there the base frame and the inertial
axes coincide. With zero linear momentum the CM is fixed; the base's linear velocity is eliminated from
Pinocchio's centroidal momentum map ``A_g`` (rows [linear; angular], about the CM):

    M ċ = A_g,lin [v0; ω0; q̇] = 0  ⇒  v0 = −A_g,lin,v⁻¹ (A_g,lin,ω ω0 + A_g,lin,q q̇)

Then
    ⁰D  = A_g,ang,ω          ⁰D_q  = A_g,ang,q                        (eq 1)
    ⁰J11 = J_E,ω − J_E,v A_g,lin,v⁻¹ A_g,lin,ω   (likewise ⁰J12 with q)   (eq 2)
where J_E is the end-effector's linear frame Jacobian (LOCAL_WORLD_ALIGNED). A (eq 5) stacks them; the
generalized Jacobian is S = ⁰J12 − ⁰J11 ⁰D⁻¹ ⁰D_q (eq 7).

For a planar system the toolkit keeps the z row of the angular momentum, the ω_z column and the x, y rows
of the end-effector velocity: A is then the paper's 3×3 matrix of Example 1, and det A its S(q1, q2) (eq 12).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pinocchio as pin

from ffsr_pin.model.linalg import inverse_small, regularised_inverse
from ffsr_pin.model.measures import REGISTRY, get_measure
from ffsr_pin.model.robot import ARM_Q, ARM_V, BASE_ANGULAR_V, FreeFloatingRobot

MEASURES = tuple(REGISTRY)
"""Names of the singularity measures (the registry of :mod:`ffsr_pin.model.measures`)."""

IDENTITY_QUATERNION = np.array([0.0, 0.0, 0.0, 1.0])

NO_POSITION = np.full(3, np.nan)
"""The ``ee`` of terms computed without positions (:meth:`MomentumModel.terms`): NaN, so that a misuse shows."""
NO_POSITION.flags.writeable = False


@dataclass(frozen=True)
class MomentumTerms:
    """The matrices of eqs (1), (2), (5) and (7) at one configuration, in the base frame.

    ``D`` (k×k), ``Dq`` (k×N), ``J11`` (m×k), ``J12`` (m×N) with k = 3, m = 3 for a spatial system and
    k = 1, m = 2 for a planar one. ``ee`` [m] is the end-effector position relative to the CM, in the base
    frame (3 entries always). ``Jw12`` (3×N) maps q̇ to the end-effector's angular velocity relative to the
    base and ``ee_rotation`` is its orientation, both in the base frame.

    For a *pose* task (end-effector orientation held or interpolated too) the rows of the end-effector's
    angular velocity ω_E = ω0 + Jw12 q̇ are stacked under J11 and J12, so m = 6 (3 in the plane) and S is
    the 6×N generalized Jacobian of position and orientation.
    """

    D: np.ndarray
    Dq: np.ndarray
    J11: np.ndarray
    J12: np.ndarray
    ee: np.ndarray
    Jw12: np.ndarray | None = None
    ee_rotation: np.ndarray | None = None

    @property
    def augmented(self) -> np.ndarray:
        """A of eq (5): [[D, Dq], [J11, J12]] (filled by slices: np.block took 0.2 ms of each measure's value)."""
        k, top = self.D.shape
        A = np.empty((k + self.J11.shape[0], top + self.Dq.shape[1]))
        A[:k, :top], A[:k, top:], A[k:, :top], A[k:, top:] = self.D, self.Dq, self.J11, self.J12
        return A

    @cached_property
    def D_inverse(self) -> np.ndarray:
        """⁰D⁻¹ [1/(kg m²)]."""
        return inverse_small(self.D)

    @cached_property
    def generalized_jacobian(self) -> np.ndarray:
        """S of eq (7): ⁰J12 − ⁰J11 ⁰D⁻¹ ⁰D_q (m×N)."""
        return self.J12 - self.J11 @ (self.D_inverse @ self.Dq)

    def regularised(self, damping: float = 0.0) -> tuple[float, np.ndarray]:
        """(r, r·S⁺) of :func:`regularised_inverse`, computed once per damping: the rates and the DS event at one
        state share it."""
        cache = self.__dict__.setdefault("_regularised", {})  # a frozen dataclass: its __dict__, as cached_property
        if damping not in cache:
            cache[damping] = regularised_inverse(self.generalized_jacobian, damping)
        return cache[damping]


class MomentumModel:
    """Evaluates the momentum terms of a :class:`FreeFloatingRobot` (one Pinocchio data, not thread-safe)."""

    def __init__(self, robot: FreeFloatingRobot, orientation_task: bool = False) -> None:
        self.robot = robot
        self.orientation_task = orientation_task
        self.model = robot.model
        self.data = robot.model.createData()
        self.dof = robot.dof
        # Rows of h and columns of ω0 kept, rows of ṙ_E kept (slices: cheaper than index lists).
        if robot.planar:
            self.h_rows, self.w_cols, self.v_rows = slice(2, 3), slice(2, 3), slice(0, 2)
        else:
            self.h_rows, self.w_cols, self.v_rows = slice(0, 3), slice(0, 3), slice(0, 3)
        task = 2 if robot.planar else 3
        self.task_rows = task + ((1 if robot.planar else 3) if orientation_task else 0)
        self._q = robot.pinocchio_configuration(np.zeros(self.dof), IDENTITY_QUATERNION)
        # The same rows, as index lists into Pinocchio's 6-row Jacobian and centroidal map (for :meth:`terms`).
        self._w_start = 2 if robot.planar else 0
        self._h_row_slice = slice(3 + self._w_start, 6)
        self._w_row_slice = self._h_row_slice
        self._linear_rows = self.v_rows
        self._task_rows = np.r_[self.v_rows, self._w_row_slice]
        self._inverse_mass = 1.0 / robot.total_mass

    # -- eqs (1), (2) ---------------------------------------------------------------------------------------
    def full_terms(self, joint_angles: np.ndarray) -> MomentumTerms:
        """The spatial (3-row) D, Dq, J11, J12 and the end-effector position relative to the CM."""
        q = self._q
        q[ARM_Q] = joint_angles
        model, data = self.model, self.data
        Ag = pin.computeCentroidalMap(model, data, q)  # also fills data.J and data.oMi
        pin.updateFramePlacements(model, data)
        J_full = pin.getFrameJacobian(model, data, self.robot.ee_frame_id, pin.LOCAL_WORLD_ALIGNED)
        J_ee = J_full[:3]
        placement = data.oMf[self.robot.ee_frame_id]
        ee = placement.translation - data.com[0]  # the centroidal map computed the CM
        lin, ang = Ag[:3], Ag[3:]
        # Zero linear momentum: v0 = −lin[:, :3]⁻¹ lin[:, 3:] [ω0; q̇]; at identity attitude lin[:, :3] = M I.
        v0_map = -self._inverse_mass * lin[:, 3:]
        J_rel = J_ee[:, 3:] + J_ee[:, :3] @ v0_map  # end-effector velocity relative to the fixed CM
        return MomentumTerms(
            D=ang[:, BASE_ANGULAR_V].copy(),
            Dq=ang[:, ARM_V].copy(),
            J11=J_rel[:, :3],
            J12=J_rel[:, 3:],
            ee=ee.copy(),
            Jw12=J_full[3:, ARM_V].copy(),
            ee_rotation=placement.rotation.copy(),
        )

    def terms(self, joint_angles: np.ndarray, positions: bool = True) -> MomentumTerms:
        """The terms on the system's task space: spatial as they are, planar sliced (see module doc).

        Without ``positions`` the end-effector's position and orientation are not read (the rates and the measures
        do not need them): ``ee`` is then :data:`NO_POSITION` and ``ee_rotation`` None.

        The same numbers as :meth:`full_terms` sliced to the task rows and stacked with the orientation rows, in
        fewer numpy calls (this runs at every evaluation of the follower's right-hand side): at the identity
        attitude the end-effector Jacobian's base-linear columns are exactly I (so the product with them is
        dropped) and its angular rows are exactly [0, I, Jw12] (so a pose task's rows are read off it).
        """
        q = self._q
        q[ARM_Q] = joint_angles
        model, data = self.model, self.data
        Ag = pin.computeCentroidalMap(model, data, q)  # also fills data.J and data.oMi
        J = pin.getFrameJacobian(model, data, self.robot.ee_frame_id, pin.LOCAL_WORLD_ALIGNED)
        # J_rel = J_E + J_E,v v0_map with J_E,v = I: the end-effector's velocity relative to the fixed CM.
        linear = self._linear_rows
        if self.orientation_task:
            J_task = J[self._task_rows, 3:]  # a copy (index list): its linear rows are corrected in place
            J_task[: linear.stop] -= self._inverse_mass * Ag[linear, 3:]
        else:
            J_task = J[linear, 3:] - self._inverse_mass * Ag[linear, 3:]
        k = self._w_start
        placement = pin.updateFramePlacement(model, data, self.robot.ee_frame_id) if positions else None
        return MomentumTerms(
            D=Ag[self._h_row_slice, 3 + k : 6],
            Dq=Ag[self._h_row_slice, 6:],
            J11=J_task[:, k:3],
            J12=J_task[:, 3:],
            ee=placement.translation - data.com[0] if placement is not None else NO_POSITION,
            Jw12=J[self._w_row_slice, 6:],
            ee_rotation=placement.rotation.copy() if placement is not None else None,
        )

    def task_velocity_in_base(
        self, R0: np.ndarray, ee_velocity: np.ndarray, ee_angular_velocity: np.ndarray | None = None
    ) -> np.ndarray:
        """The task's right-hand side R0ᵀ ṙ_E (and R0ᵀ ω_E for a pose task), sliced to the task rows."""
        linear = R0.T @ (
            ee_velocity if ee_velocity.size == 3 else np.concatenate([ee_velocity, np.zeros(3 - ee_velocity.size)])
        )
        if not self.orientation_task:
            return linear[self.v_rows]
        angular = R0.T @ (np.zeros(3) if ee_angular_velocity is None else ee_angular_velocity)
        return np.concatenate([linear[self.v_rows], angular[self.w_cols]])

    def end_effector_position(self, joint_angles: np.ndarray) -> np.ndarray:
        """r_E [m] relative to the CM, in the base frame (3 entries)."""
        q = self._q
        q[ARM_Q] = joint_angles
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacement(self.model, self.data, self.robot.ee_frame_id)
        com = pin.centerOfMass(self.model, self.data, q, False)
        return self.data.oMf[self.robot.ee_frame_id].translation - com

    def end_effector_position_and_jacobian(self, joint_angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(r_E, ∂r_E/∂q) in one kinematics pass (for inverse kinematics)."""
        q = self._q
        q[ARM_Q] = joint_angles
        J_com = pin.jacobianCenterOfMass(self.model, self.data, q, False)  # also runs forward kinematics
        pin.updateFramePlacement(self.model, self.data, self.robot.ee_frame_id)
        J_ee = pin.getFrameJacobian(self.model, self.data, self.robot.ee_frame_id, pin.LOCAL_WORLD_ALIGNED)[:3]
        position = self.data.oMf[self.robot.ee_frame_id].translation - self.data.com[0]
        return position, J_ee[:, ARM_V] - J_com[:, ARM_V]

    def end_effector_jacobian(self, joint_angles: np.ndarray) -> np.ndarray:
        """∂r_E/∂q (3×N) with the base held still (the kinematic Jacobian used by inverse kinematics)."""
        q = self._q
        q[ARM_Q] = joint_angles
        J_com = pin.jacobianCenterOfMass(self.model, self.data, q, False)
        pin.updateFramePlacement(self.model, self.data, self.robot.ee_frame_id)
        J_ee = pin.getFrameJacobian(self.model, self.data, self.robot.ee_frame_id, pin.LOCAL_WORLD_ALIGNED)[:3]
        return J_ee[:, ARM_V] - J_com[:, ARM_V]

    # -- measures ---------------------------------------------------------------------------------------------
    def measure(self, name: str, joint_angles: np.ndarray, terms: MomentumTerms | None = None) -> float:
        return singularity_measure(self, name, joint_angles, terms)


@dataclass(frozen=True)
class Rates:
    """Eq (8): the base angular velocity ``omega`` [rad/s] (3, base frame) and joint rates ``qdot`` [rad/s]."""

    omega: np.ndarray
    qdot: np.ndarray


def scaled_rates(
    mm: MomentumModel,
    terms: MomentumTerms,
    R0: np.ndarray,
    h_cm: np.ndarray,
    ee_velocity: np.ndarray,
    damping: float = 0.0,
    ee_angular_velocity: np.ndarray | None = None,
) -> tuple[float, np.ndarray, np.ndarray]:
    """Eq (8) multiplied by the regulariser r of :func:`regularised_inverse`: (r, r·q̇, r·⁰ω0).

    ω0 = D⁻¹ (R0ᵀ h − Dq q̇) and S q̇ = R0ᵀ ṙ_E − J11 D⁻¹ R0ᵀ h, which is eq (8) rearranged.
    """
    b_h = (R0.T @ h_cm)[mm.h_rows] if np.any(h_cm) else None
    b_v = mm.task_velocity_in_base(R0, ee_velocity, ee_angular_velocity)
    r, r_qdot, r_omega_kept = scaled_rates_in_base(terms, b_v, b_h, damping)
    r_omega = np.zeros(3)
    r_omega[mm.w_cols] = r_omega_kept
    return r, r_qdot, r_omega


def scaled_rates_in_base(
    terms: MomentumTerms, task_velocity: np.ndarray, base_momentum: np.ndarray | None, damping: float = 0.0
) -> tuple[float, np.ndarray, np.ndarray]:
    """:func:`scaled_rates` from the task's right-hand side already in the base frame, b_v = R0ᵀ ṙ_E (task rows),
    and b_h = R0ᵀ h (the kept rows; None for h = 0): (r, r·q̇, r·⁰ω0 on the kept columns only).

    With h = 0 the terms in D⁻¹ b_h vanish exactly (b_v − J11·0 = b_v, r·0 − x = −x), so they are skipped: the same
    numbers, in fewer numpy calls.
    """
    r, r_S_inverse = terms.regularised(damping)
    if base_momentum is None:
        r_qdot = r_S_inverse @ task_velocity
        return r, r_qdot, -(terms.D_inverse @ (terms.Dq @ r_qdot))
    D_inv_bh = terms.D_inverse @ base_momentum
    r_qdot = r_S_inverse @ (task_velocity - terms.J11 @ D_inv_bh)
    return r, r_qdot, r * D_inv_bh - terms.D_inverse @ (terms.Dq @ r_qdot)


def solve_rates(
    mm: MomentumModel,
    terms: MomentumTerms,
    R0: np.ndarray,
    h_cm: np.ndarray,
    ee_velocity: np.ndarray,
    damping: float = 0.0,
    ee_angular_velocity: np.ndarray | None = None,
) -> Rates:
    """Eq (8): ⁰ω0 and q̇ [rad/s] from h_CM (inertial, [N m s]) and ṙ_E (inertial, [m/s]); ω_E [rad/s] for a
    pose task. A square S is solved exactly; a wide S by its minimum-norm solution, or damped least squares
    when ``damping`` > 0 (see :func:`regularised_inverse`)."""
    r, r_qdot, r_omega = scaled_rates(mm, terms, R0, h_cm, ee_velocity, damping, ee_angular_velocity)
    return Rates(omega=r_omega / r, qdot=r_qdot / r)


def singularity_measure(
    mm: MomentumModel, name: str, joint_angles: np.ndarray, terms: MomentumTerms | None = None
) -> float:
    """A scalar that vanishes at a dynamic singularity: the registered measure ``name`` (see :mod:`ffsr_pin.model.measures`).

    - ``augmented``: det A (eq 5); for a planar system the paper's S(q1, q2) of eq (12).
    - ``generalized_jacobian``: det S (eqs 6–7).
    - ``in_plane``: the paper's S of Example 2 (eq 34).
    - ``manipulability``: sqrt(det(S Sᵀ)) ≥ 0, for arms that are not square.
    """
    return get_measure(name).value(mm, joint_angles, terms)
