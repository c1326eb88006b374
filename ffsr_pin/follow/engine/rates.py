"""Eq (8) for a batch of K configurations at once: the momentum terms, S and the rates (the measures over the
stacked terms are the registry's, :meth:`~ffsr_pin.model.measures.base.Measure.batched_value`).

The per-configuration work is three Pinocchio calls (``computeCentroidalMap``, which also fills ``data.J``,
``updateFramePlacement`` and ``getFrameJacobian`` in ``LOCAL_WORLD_ALIGNED``): Pinocchio stays the only source
of ⁰D, ⁰Dq, ⁰J11 and ⁰J12 (eqs 1–2). Everything after it is stacked numpy over the batch, with closed forms for
the 1×1 … 3×3 matrices (:mod:`ffsr_pin.model.batched_linalg`):

    S = ⁰J12 − ⁰J11 ⁰D⁻¹ ⁰Dq                                   (eq 7)
    r S⁺ = adj S (square), Sᵀ adj(S Sᵀ) (wide);  r = det S, det(S Sᵀ)
    damped least squares (λ > 0, reference [7]): r = 1, r S⁺ = Sᵀ (S Sᵀ + λ² I)⁻¹
    r q̇ = r S⁺ (R0ᵀ ṙ_E − J11 D⁻¹ R0ᵀ h),  r ω0 = r D⁻¹ R0ᵀ h − D⁻¹ Dq (r q̇)      (eq 8 × r)
    ε̇ = ½ (ε× + n I) ω0,  ṅ = −½ εᵀ ω0                          (eq 9)

A 6-D (pose) task stacks the end-effector's angular velocity ω_E = ω0 + Jw12 q̇ under the linear rows, as
:meth:`~ffsr_pin.model.momentum.MomentumModel.terms` does: ⁰J11 gains I, ⁰J12 gains Jw12 (the angular rows of the
same frame Jacobian), S is 6×N (3×N in the plane) and the right-hand side R0ᵀ (ṙ_E, ω_E).

The pass puts the base at the origin with identity attitude. There the end-effector's linear velocity moves one
for one with the free-flyer's translational velocity (Pinocchio's free flyer takes it in the base's frame, here the
world's): the block J[:, :3, :3] of the ``LOCAL_WORLD_ALIGNED`` Jacobian is exactly I, so eq (2)'s term in v0 is
added as it is, not as a stacked product (one BLAS call per 3×3 matrix; tests/test_engine.py checks the block is I
to the bit).

The conventions are those of :mod:`ffsr_pin.model.momentum` (base frame, planar slices); tests check every output
against it at random configurations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ffsr_pin.model.batched_linalg import det_and_adjugate, det_batch, einsum, inverse_batch
from ffsr_pin.model.measures import get_measure
from ffsr_pin.model.momentum import MomentumModel
from ffsr_pin.model.pinocchio_pass import PinocchioPass

_PRODUCTS = np.array(
    [
        [5, 10, -1.0, -1.0],  # R00 = 1 − 2 (y y + z z)
        [1, 11, 1.0, -1.0],  # R01 = 2 (x y − z w)
        [2, 7, 1.0, 1.0],  # R02 = 2 (x z + y w)
        [1, 11, 1.0, 1.0],  # R10 = 2 (x y + z w)
        [0, 10, -1.0, -1.0],  # R11 = 1 − 2 (x x + z z)
        [6, 3, 1.0, -1.0],  # R12 = 2 (y z − x w)
        [2, 7, 1.0, -1.0],  # R20 = 2 (x z − y w)
        [6, 3, 1.0, 1.0],  # R21 = 2 (y z + x w)
        [0, 5, -1.0, -1.0],  # R22 = 1 − 2 (x x + y y)
    ]
)
"""Each entry of R0 (row-major) as 2 (s_a P_a + s_b P_b) (+ 1 on the diagonal), P the flat 4×4 products of
[x, y, z, w]: the terms of :func:`ffsr_pin.model.attitude.rotation_matrix`, gathered in one step. A sign ±1 is
exact and (−u) + 1 is 1 − u, so every entry is the same number as written out term by term (signed zeros too)."""
_FIRST, _SECOND = _PRODUCTS[:, 0].astype(int), _PRODUCTS[:, 1].astype(int)
_FIRST_SIGN, _SECOND_SIGN = _PRODUCTS[:, 2], _PRODUCTS[:, 3]
_FACTOR_PAIRS = np.array([_FIRST // 4, _SECOND // 4, _FIRST % 4, _SECOND % 4]).reshape(2, 18)
"""(2, 18): the factors of P_a and P_b, indices into [x, y, z, w] (P's flat index i·4 + j is the product of factors i
and j), as [first factors of P_a | of P_b] over [second factors of P_a | of P_b]: one gather, one product for all 18."""
_PAIR_SIGNS = np.concatenate([_FIRST_SIGN, _SECOND_SIGN])


def rotation_matrices(quaternions: np.ndarray) -> np.ndarray:
    """R0 (K, 3, 3) of Euler parameters [e1, e2, e3, n] (K, 4), normalised first (see :func:`ffsr_pin.model.attitude.rotation_matrix`)."""
    q = quaternions / np.sqrt(einsum("ki,ki->k", quaternions, quaternions))[:, None]
    # One gather (K, 2, 18), not the 16 products of each row. A fancy index (not ``take``): R's layout follows it,
    # and the einsums over R sum by their operands' layout (R0ᵀ ṙ_E, the pointing margins).
    factors = q[:, _FACTOR_PAIRS]
    signed = (factors[:, 0] * factors[:, 1]) * _PAIR_SIGNS  # s_a P_a of the 9 entries, then s_b P_b
    R = 2.0 * (signed[:, :9] + signed[:, 9:])
    R[:, ::4] += 1.0  # the diagonal, flat 0, 4, 8
    return R.reshape(-1, 3, 3)


_RATE_FIRST = ([1, 2, 0, 0], [2, 0, 1, 0])  # e2 w3, e3 w1, e1 w2, e1 w1
_RATE_SECOND = ([2, 0, 1, 1], [1, 2, 0, 1])  # e3 w2, e1 w3, e2 w1, e2 w2
_RATE_THIRD = ([3, 3, 3, 2], [0, 1, 2, 2])  # n w1, n w2, n w3, e3 w3
_RATE_Q = np.array([_RATE_FIRST[0], _RATE_SECOND[0], _RATE_THIRD[0]])  # (3, 4): the quaternion factors, gathered
_RATE_W = np.array([_RATE_FIRST[1], _RATE_SECOND[1], _RATE_THIRD[1]])  # (3, 4): the ω factors
_RATE_SIGNS = np.array([-1.0, -1.0, -1.0, 1.0])
_RATE_HALVES = np.array([0.5, 0.5, 0.5, -0.5])


def quaternion_rates(quaternions: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Eq (9) for a batch: (K, 4) rates of [e1, e2, e3, n] for base angular velocities ⁰ω0 (K, 3) [rad/s].

        ė1 = ½ (e2 ω3 − e3 ω2 + n ω1),  ė2 = ½ (e3 ω1 − e1 ω3 + n ω2),  ė3 = ½ (e1 ω2 − e2 ω1 + n ω3),
        ṅ = −½ (e1 ω1 + e2 ω2 + e3 ω3),

    the four rows at once from three gathered products (a sign ±1 is exact, so each is the number written out)."""
    products = quaternions.take(_RATE_Q, axis=1) * omega.take(_RATE_W, axis=1)  # (K, 3, 4): the three terms
    return _RATE_HALVES * ((products[:, 0] + _RATE_SIGNS * products[:, 1]) + products[:, 2])


# -- the terms of eqs (1), (2), (5), (7) for a batch ----------------------------------------------------------


def pose_rows(J11: np.ndarray, J12: np.ndarray, Jw12: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """⁰J11 and ⁰J12 (K, m, ·) of a pose task: the rows of ω_E = ω0 + Jw12 q̇ stacked under the linear ones
    (``Jw12`` (K, k, N): the angular rows kept, k = 3, or 1 in the plane)."""
    K, k = Jw12.shape[0], Jw12.shape[1]
    identity = np.broadcast_to(np.eye(k), (K, k, k))
    return np.concatenate([J11, identity], axis=1), np.concatenate([J12, Jw12], axis=1)


def task_angular_rows(R0T: np.ndarray, ee_angular_velocity: np.ndarray | None, w_cols: slice) -> np.ndarray:
    """The angular rows R0ᵀ ω_E (K, k) of a pose task's right-hand side (ω_E (K, 3) inertial; None: zero)."""
    if ee_angular_velocity is None:
        return np.zeros((R0T.shape[0], 3))[:, w_cols]
    return einsum("kij,kj->ki", R0T, ee_angular_velocity)[:, w_cols]


@dataclass
class BatchTerms:
    """:class:`~ffsr_pin.model.momentum.MomentumTerms` stacked over K configurations (task-space slices).

    ``D`` (K, k, k), ``Dq`` (K, k, N), ``J11`` (K, m, k), ``J12`` (K, m, N), ``ee`` (K, 3) [m] relative to the
    CM in the base frame (None unless asked for); ``full_*`` keep the spatial 3-row blocks (the ``in_plane`` measure's
    :func:`~ffsr_pin.model.measures.in_plane.in_plane_blocks` needs them).
    """

    joint_angles: np.ndarray
    D: np.ndarray
    Dq: np.ndarray
    J11: np.ndarray
    J12: np.ndarray
    ee: np.ndarray | None
    full_D: np.ndarray
    full_Dq: np.ndarray
    full_J11: np.ndarray
    full_J12: np.ndarray

    def __post_init__(self) -> None:
        self.D_inverse = inverse_batch(self.D)
        self.D_inverse_Dq = self.D_inverse @ self.Dq
        self.S = self.J12 - self.J11 @ self.D_inverse_Dq
        self.r: np.ndarray | None = None
        """r of eq (8), with ``r_pinv`` r·S⁺: None until :meth:`regularised` computes them."""
        self.r_pinv: np.ndarray | None = None

    def select(self, rows: np.ndarray) -> BatchTerms:
        """The terms of some rows of the batch."""
        out = object.__new__(BatchTerms)
        for name, value in vars(self).items():
            setattr(out, name, None if value is None else value[rows])
        return out

    def regulariser_value(self, damping: float = 0.0) -> np.ndarray:
        """r alone (the DS event's, at the measure's samples), without r·S⁺ unless :meth:`regularised` made it."""
        if self.r is not None:
            return self.r
        return BatchModel.regulariser_value(self.S, damping)

    def regularised(self, damping: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(r, r·S⁺) of :meth:`BatchModel.regulariser` at each configuration, computed once per batch (a follow
        asks with one damping only)."""
        if self.r is None or self.r_pinv is None:
            self.r, self.r_pinv = BatchModel.regulariser(self.S, damping)
        return self.r, self.r_pinv

    @property
    def augmented(self) -> np.ndarray:
        """A of eq (5), (K, k + m, k + N)."""
        return np.concatenate(
            [np.concatenate([self.D, self.Dq], axis=2), np.concatenate([self.J11, self.J12], axis=2)], axis=1
        )


class BatchModel:
    """Evaluates the momentum terms of a robot for K configurations at once (one Pinocchio data of its own).

    It mirrors :class:`~ffsr_pin.model.momentum.MomentumModel` (a position or a pose task) and uses its row and
    column slices; ``damping`` λ ≥ 0 (on the scale of S's singular values) is the damped least squares of
    eq (8) (0: none).
    """

    def __init__(self, mm: MomentumModel, damping: float = 0.0) -> None:
        self.mm = mm
        self.damping = float(damping)
        self.robot = mm.robot
        self.model = mm.robot.model
        self.data = self.model.createData()
        self.dof = mm.dof
        self.frame_id = mm.robot.ee_frame_id
        self._q = mm.robot.pinocchio_configuration(np.zeros(self.dof), np.array([0.0, 0.0, 0.0, 1.0]))
        self._inverse_mass = 1.0 / mm.robot.total_mass
        self.lower = self.model.lowerPositionLimit[7:].copy()
        self.upper = self.model.upperPositionLimit[7:].copy()
        self.passes = 0
        """Configurations through :meth:`_pinocchio_pass` so far (what the benchmarks count per attitude)."""

    def _pinocchio_pass(self, Q: np.ndarray, *, positions: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """The centroidal map Ag (K, 6, nv), the end-effector Jacobian (K, 6, nv) in ``LOCAL_WORLD_ALIGNED`` and,
        with ``positions``, its position (K, 3) [m] (else None), at identity base attitude: the engine's only
        per-configuration loop.

        Either Pinocchio's calls in a compiled loop or the Python loop, bit for bit the same numbers (see
        :mod:`ffsr_pin.model.pinocchio_pass`; built at the first pass, so that a model whose ``data`` is
        replaced after construction is passed with it)."""
        self.passes += Q.shape[0]
        configurations = self._configurations(Q.shape[0])
        configurations[:, 7:] = Q
        runner = vars(self).get("_runner")
        if runner is None or runner.data is not self.data:
            runner = self._runner = PinocchioPass(self.model, self.data, self.frame_id)
        return runner(configurations, positions)

    def _configurations(self, rows: int) -> np.ndarray:
        """``rows`` rows of Pinocchio configurations, the base at rest at the origin with identity attitude: the
        first rows of one buffer, filled with the base once (it grows when a batch has more; the pass only reads
        it, and only the joints' columns are written). Like the Pinocchio data, it is this model's own: a thread
        uses a model of its own (as section V's thread does, planners/spatial.py)."""
        buffer = vars(self).get("_buffer")
        if buffer is None or buffer.shape[0] < rows:
            buffer = self._buffer = np.empty((max(rows, 64), self._q.size))
            buffer[:] = self._q
        return buffer[:rows]

    def centroidal_maps(self, joint_angles: np.ndarray) -> np.ndarray:
        """Pinocchio's centroidal map Ag (K, 6, nv) at each row of ``joint_angles`` (K, N), the base at rest at the
        origin with identity attitude: the pass's first output (its Jacobians are not needed here), for eq (1)'s
        momentum terms alone (the manoeuvre's batched eq 9)."""
        return self._pinocchio_pass(np.asarray(joint_angles, dtype=float).reshape(-1, self.dof), positions=False)[0]

    def positions_and_jacobians(self, joint_angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """r_E relative to the CM (K, 3) [m] and ∂r_E/∂q (K, 3, N), base frame, base held still: what inverse
        kinematics needs, without S and D⁻¹ (the ⁰J12 of :meth:`terms`)."""
        Q = np.asarray(joint_angles, dtype=float).reshape(-1, self.dof)
        Ag, J, ee = self._pinocchio_pass(Q, positions=True)
        lin = Ag[:, :3]
        ee -= self.centre_of_mass(lin)
        return ee, J[:, :3, 6:] - self._inverse_mass * lin[:, :, 6:]  # J[:, :3, :3] = I (module doc)

    def terms(self, joint_angles: np.ndarray, *, positions: bool = False) -> BatchTerms:
        """The terms at each row of ``joint_angles`` (K, N): one Pinocchio pass per configuration, the rest stacked.
        ``positions``: also r_E relative to the CM (``ee``; None otherwise, which eq 8 does not need)."""
        Q = np.asarray(joint_angles, dtype=float).reshape(-1, self.dof)
        Ag, J, ee = self._pinocchio_pass(Q, positions=positions)
        lin, ang = Ag[:, :3], Ag[:, 3:]
        if ee is not None:
            ee -= self.centre_of_mass(lin)
        v0_map = -self._inverse_mass * lin[:, :, 3:]  # zero linear momentum (see MomentumModel.full_terms)
        J_rel = J[:, :3, 3:] + v0_map  # + J[:, :3, :3] @ v0_map, with that block I (see the module doc)
        full_D, full_Dq, full_J11, full_J12 = ang[:, :, 3:6], ang[:, :, 6:], J_rel[:, :, :3], J_rel[:, :, 3:]
        mm = self.mm
        if self.robot.planar:
            h, w, v = mm.h_rows, mm.w_cols, mm.v_rows
            D, Dq, J11, J12 = full_D[:, h, w], full_Dq[:, h], full_J11[:, v, w], full_J12[:, v]
        else:
            D, Dq, J11, J12 = full_D, full_Dq, full_J11, full_J12
        if mm.orientation_task:
            J11, J12 = pose_rows(J11, J12, J[:, 3:, 6:][:, mm.w_cols])
        return BatchTerms(Q, D, Dq, J11, J12, ee, full_D, full_Dq, full_J11, full_J12)

    def centre_of_mass(self, linear_rows: np.ndarray) -> np.ndarray:
        """The CM c [m] (K, 3) from the linear rows of the centroidal map at identity base attitude.

        Linear momentum is M (v0 + ω0 × c), so the ω0 columns are −M [c×]; reading c off them is cheaper
        than asking Pinocchio for ``data.com`` once more per configuration.
        """
        c = np.empty((linear_rows.shape[0], 3))
        c[:, 0], c[:, 1], c[:, 2] = linear_rows[:, 2, 4], linear_rows[:, 0, 5], linear_rows[:, 1, 3]
        return c * (-self._inverse_mass)

    # -- measures (the registry of ffsr_pin.model.measures) ------------------------------------------------
    def measure(self, name: str, terms: BatchTerms) -> np.ndarray:
        """The registered singularity measure ``name`` at each configuration of the batch (K,): its
        :meth:`~ffsr_pin.model.measures.base.Measure.batched_value`."""
        return get_measure(name).batched_value(self.mm, terms)

    # -- eq (8) ---------------------------------------------------------------------------------------------
    @staticmethod
    def regulariser_value(S: np.ndarray, damping: float = 0.0) -> np.ndarray:
        """r of :meth:`regulariser` alone, the same numbers (det S or det(S Sᵀ) without the adjugate; 1 damped)."""
        if damping > 0.0:
            return np.ones(S.shape[0])
        return det_batch(S if S.shape[1] == S.shape[2] else S @ np.swapaxes(S, 1, 2))

    @staticmethod
    def regulariser(S: np.ndarray, damping: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(r, r·S⁺) for each S of the batch (see :func:`ffsr_pin.model.linalg.regularised_inverse`): with ``damping`` λ > 0, r = 1 and
        the damped least squares Sᵀ (S Sᵀ + λ² I)⁻¹ (reference [7])."""
        if damping > 0.0:
            St = np.swapaxes(S, 1, 2)
            return np.ones(S.shape[0]), St @ inverse_batch(S @ St + damping**2 * np.eye(S.shape[1]))
        if S.shape[1] == S.shape[2]:
            return det_and_adjugate(S)
        det, adjugate = det_and_adjugate(S @ np.swapaxes(S, 1, 2))
        return det, np.swapaxes(S, 1, 2) @ adjugate

    def scaled_rates(
        self,
        terms: BatchTerms,
        quaternions: np.ndarray,
        h_cm: np.ndarray,
        ee_velocity: np.ndarray,
        ee_angular_velocity: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Eq (8) × r for the batch: (r (K,), r·q̇ (K, N), r·⁰ω0 (K, 3)).

        ``h_cm`` (3,) [N m s] inertial; ``ee_velocity`` (K, 3) [m per unit of the independent variable] inertial;
        ``ee_angular_velocity`` (K, 3) [rad per unit of it] inertial, ω_E of a pose task (None: zero).
        """
        mm = self.mm
        R0T = np.swapaxes(rotation_matrices(quaternions), 1, 2)
        b_v = einsum("kij,kj->ki", R0T, ee_velocity)[:, mm.v_rows]
        if mm.orientation_task:
            b_v = np.concatenate([b_v, task_angular_rows(R0T, ee_angular_velocity, mm.w_cols)], axis=1)
        r, rS = terms.regularised(self.damping)
        K = r.size
        h_zero = not h_cm.any()
        if mm.w_cols == slice(0, 3) and h_zero:  # spatial, h = 0: every row of r ω0 at once
            r_qdot = einsum("kij,kj->ki", rS, b_v)
            return r, r_qdot, -einsum("kij,kj->ki", terms.D_inverse_Dq, r_qdot)
        r_omega = np.zeros((K, 3))
        if not h_zero:
            b_h = einsum("kij,j->ki", R0T, h_cm)[:, mm.h_rows]  # (not R0T @ h_cm: its sums depend on the row's place)
            Dinv_bh = einsum("kij,kj->ki", terms.D_inverse, b_h)
            rhs = b_v - einsum("kij,kj->ki", terms.J11, Dinv_bh)
            r_qdot = einsum("kij,kj->ki", rS, rhs)
            r_omega[:, mm.w_cols] = r[:, None] * Dinv_bh - einsum("kij,kj->ki", terms.D_inverse_Dq, r_qdot)
        else:
            r_qdot = einsum("kij,kj->ki", rS, b_v)
            r_omega[:, mm.w_cols] = -einsum("kij,kj->ki", terms.D_inverse_Dq, r_qdot)
        return r, r_qdot, r_omega
