"""The orientation of a pose task on a moving path: from rest at the start orientation to the grasp frame's
orientation and angular velocity at the capture time T (Aghili 2012: meet the grasp frame with zero relative
motion), then the grasp frame's own while tracking it.

On each span k of the path's knots (:mod:`ffsr_pin.paths.moving`), in the span's parameter u ∈ [0, 1] (the same
u as the position's, under the same time law), the orientation is

    R_E = exp([φ(u)]) R_k,

with φ a quintic Hermite in u (the basis of :func:`~ffsr_pin.paths.moving.hermite_basis`) to φ_{k+1} =
log(R_{k+1} R_kᵀ) with φ′ = J_l(φ_{k+1})⁻¹ ω_{k+1} / u̇ and φ″ = J_l(φ_{k+1})⁻¹ α_{k+1} / u̇² (u̇ = β / h_0 at the
first span's end, 1 / h on a tracking span; ü = 0 at every span's end). It starts from φ = 0 with φ′ = h ω_k and φ″ = h² α_k on a tracking span;
on the first, whose time law starts at rest, along its chord: φ′ = φ_1, φ″ = 0. The inertial angular velocity is

    ω_E = J_l(φ) φ̇,      J_l(φ) = exp([φ]) J_r(φ)      (J_r: Pinocchio's ``Jexp3``),

so R_E and ω_E take the grasp frame's values exactly at every knot; the angular acceleration does too up to the
term J̇_l φ̇, which is left out (zero at a span's start, where φ = 0). The follower asks for ω_E per unit σ:
J_l(φ) φ′(u) / Δσ_k, since σ = σ_k + Δσ_k u.

The batched engine follows K such tasks at once, each sample its own (its T's grasp frame, its start orientation):
:class:`BatchedMovingOrientation` evaluates their ω_E per unit σ at each stage's σ, with the closed form
J_l(φ) = I + (1 − cos θ)/θ² [φ]× + (θ − sin θ)/θ³ [φ]×² (θ = |φ|; the left Jacobian of SO(3), checked against
Pinocchio's ``exp3 · Jexp3`` in the tests). Past σ = 1 it goes on along the last span, as the moving path does.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pinocchio as pin

from ffsr_pin.errors import ConfigError
from ffsr_pin.paths.moving import hermite_basis
from ffsr_pin.paths.orientation.base import OrientationProfile, OrientationTask


def left_jacobian(phi: np.ndarray) -> np.ndarray:
    """J_l(φ) (3×3): ω = J_l(φ) φ̇ for R = exp([φ]) (inertial angular velocity)."""
    return pin.exp3(phi) @ pin.Jexp3(phi)


def left_jacobians(phi: np.ndarray) -> np.ndarray:
    """J_l(φ) (M, 3, 3) of rotation vectors φ (M, 3), in closed form (module doc; its series below θ = 1e-4)."""
    phi = np.asarray(phi, dtype=float)
    theta2 = np.einsum("mi,mi->m", phi, phi)
    theta = np.sqrt(theta2)
    small = theta < 1e-4
    safe = np.where(small, 1.0, theta)
    a = np.where(small, 0.5 - theta2 / 24.0, (1.0 - np.cos(safe)) / safe**2)
    b = np.where(small, 1.0 / 6.0 - theta2 / 120.0, (safe - np.sin(safe)) / safe**3)
    cross = np.zeros((phi.shape[0], 3, 3))
    cross[:, 0, 1], cross[:, 0, 2], cross[:, 1, 2] = -phi[:, 2], phi[:, 1], -phi[:, 0]
    cross -= cross.transpose(0, 2, 1)
    return np.eye(3) + a[:, None, None] * cross + b[:, None, None] * (cross @ cross)


@dataclass(frozen=True)
class MovingOrientationTask:
    """The grasp frame's orientation to meet: at the path's knot times ``times`` (m + 1,) [s], with its knot fractions
    ``fractions`` and first span's end rate ``beta`` (:class:`~ffsr_pin.paths.moving.BatchedMovingPaths`), rotations
    (m, 3, 3) (grasp → inertial), angular velocities and accelerations (m, 3) [rad/s, rad/s²] of knots 1 … m."""

    times: np.ndarray
    fractions: np.ndarray
    beta: float
    rotations: np.ndarray
    angular_velocities: np.ndarray
    angular_accelerations: np.ndarray
    mode: str = "moving"

    @property
    def kind(self) -> type[MovingOrientation]:
        """The profile class, as an :class:`~ffsr_pin.paths.orientation.base.OrientationTask`'s ``kind`` (the
        engine reads its ``piecewise_constant``)."""
        return MovingOrientation

    @property
    def knots(self) -> np.ndarray:
        """The fractions σ where ω_E may jump: 0 and 1 only (it is continuous at the path's knots)."""
        return np.array([0.0, 1.0])

    def profile(self, start_rotation: np.ndarray, start_fraction: float = 0.0, to: str = "end") -> MovingOrientation:
        """The profile from the end-effector's orientation at the start (at rest)."""
        return MovingOrientation(self, np.asarray(start_rotation, dtype=float))

    def batched_rates(self, start_rotations: np.ndarray) -> BatchedMovingOrientation:
        """The batched engine's ω_E of K samples on this task, from their start orientations (K, 3, 3)."""
        return BatchedMovingOrientation([self.profile(R) for R in start_rotations])


class MovingOrientation(OrientationProfile):
    """R_E(σ) and ω_E per unit σ of a :class:`MovingOrientationTask` anchored at the start orientation.

    Not a ``path.orientation`` mode of the configuration (it is not in the registry): a capture's approach builds
    it from the grasp frame's motion (:meth:`MovingOrientationTask.profile`). Its ω_E is not piecewise constant:
    the batched engine takes :meth:`MovingOrientationTask.batched_rates` instead of tabulating it."""

    mode: ClassVar[str] = "moving"
    piecewise_constant: ClassVar[bool] = False

    @classmethod
    def configure(cls, end_rotation, waypoint_rotations, waypoint_fractions) -> OrientationTask:
        raise ConfigError("the moving orientation of a capture's approach is built from the target, not configured")

    @classmethod
    def anchored(cls, task, start_rotation, start_fraction, to) -> OrientationProfile:
        raise ConfigError("the moving orientation of a capture's approach is anchored by MovingOrientationTask.profile")

    def __init__(self, task: MovingOrientationTask, start_rotation: np.ndarray) -> None:
        times = np.asarray(task.times, dtype=float)
        self.fractions = np.asarray(task.fractions, dtype=float)
        self.frames = np.concatenate([start_rotation[None], np.asarray(task.rotations, dtype=float)])
        omega = np.concatenate([np.zeros((1, 3)), np.asarray(task.angular_velocities, dtype=float)])
        alpha = np.concatenate([np.zeros((1, 3)), np.asarray(task.angular_accelerations, dtype=float)])
        spans = []
        for k in range(times.size - 1):
            h = times[k + 1] - times[k]
            h_end = h / task.beta if k == 0 else h  # 1 / u̇ at the span's end
            phi = pin.log3(self.frames[k + 1] @ self.frames[k].T)
            inverse = np.linalg.inv(left_jacobian(phi))
            slope, curve = (phi, np.zeros(3)) if k == 0 else (h * omega[k], h**2 * alpha[k])
            spans.append(
                np.array(
                    [np.zeros(3), slope, curve, h_end**2 * inverse @ alpha[k + 1], h_end * inverse @ omega[k + 1], phi]
                )
            )
        self.spans = np.array(spans)  # (m, 6, 3): the Hermite data of φ on each span, in the basis's order

    def _phi(self, sigma: float) -> tuple[int, np.ndarray, np.ndarray, float]:
        """(span k, φ(u), φ′(u), Δσ_k) at σ."""
        s = float(np.clip(sigma, 0.0, 1.0))
        k = int(np.clip(np.searchsorted(self.fractions, s, side="right") - 1, 0, self.fractions.size - 2))
        ds = self.fractions[k + 1] - self.fractions[k]
        u = np.array([(s - self.fractions[k]) / ds])
        return k, hermite_basis(u, 0)[0] @ self.spans[k], hermite_basis(u, 1)[0] @ self.spans[k], ds

    def rotation(self, sigma: float) -> np.ndarray:
        k, phi, _, _ = self._phi(sigma)
        return pin.exp3(phi) @ self.frames[k]

    def angular_rate(self, sigma: float) -> np.ndarray:
        _, phi, slope, ds = self._phi(sigma)
        return left_jacobian(phi) @ slope / ds

    @property
    def breakpoints(self) -> np.ndarray:
        return np.empty(0)  # ω_E is continuous at the knots


class BatchedMovingOrientation:
    """ω_E per unit σ of K :class:`MovingOrientation` profiles (each sample its own), for the batched engine:
    ``at(σ, rows)`` at any σ (``varying``: the engine evaluates it at each stage's σ, not once per span)."""

    varying = True

    def __init__(self, profiles: list[MovingOrientation]) -> None:
        self.fractions = np.array([p.fractions for p in profiles])  # (K, m + 1)
        self.spans = np.array([p.spans for p in profiles])  # (K, m, 6, 3)

    def at(self, sigma: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """ω_E (M, 3) per unit σ of the samples ``rows`` (M,) at fractions σ (M,)."""
        sigma = np.maximum(np.asarray(sigma, dtype=float).reshape(-1), 0.0)
        fractions = self.fractions[rows]
        k = np.clip(np.sum(fractions <= sigma[:, None], axis=1) - 1, 0, fractions.shape[1] - 2)
        m = np.arange(sigma.size)
        ds = fractions[m, k + 1] - fractions[m, k]
        u = (sigma - fractions[m, k]) / ds
        data = self.spans[rows, k]  # (M, 6, 3)
        phi = np.einsum("mi,mid->md", hermite_basis(u, 0), data)
        slope = np.einsum("mi,mid->md", hermite_basis(u, 1), data)
        return np.einsum("mij,mj->mi", left_jacobians(phi), slope) / ds[:, None]
