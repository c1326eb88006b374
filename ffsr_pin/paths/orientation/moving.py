"""The orientation of a pose task on a moving path: from rest at the start orientation to the grasp frame's
orientation and angular velocity at the capture time T (Aghili 2012: meet the grasp frame with zero relative
motion), then the grasp frame's own while tracking it.

On each span [t_k, t_{k+1}] of the path's knots (:mod:`ffsr_pin.paths.moving`) the orientation is

    R_E(t) = exp([φ(τ)]) R_k,      τ = (t − t_k) / h,

with φ a quintic Hermite in time (the basis of :func:`~ffsr_pin.paths.moving.hermite_basis`) from φ = 0 with
φ̇ = ω_k, φ̈ = α_k (zero at the start, which is at rest) to φ_{k+1} = log(R_{k+1} R_kᵀ) with
φ̇ = J_l(φ_{k+1})⁻¹ ω_{k+1} and φ̈ = J_l(φ_{k+1})⁻¹ α_{k+1}. The inertial angular velocity of R_E is

    ω_E = J_l(φ) φ̇,      J_l(φ) = exp([φ]) J_r(φ)      (J_r: Pinocchio's ``Jexp3``),

so R_E and ω_E take the grasp frame's values exactly at every knot; the angular acceleration does too up to the
term J̇_l φ̇, which is left out (ω_E is continuous, its rate of change nearly so). The follower asks for ω_E per
unit σ: ω_E · t_m, since σ = t / t_m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ffsr_pin.paths.moving import hermite_basis
from ffsr_pin.paths.orientation.base import OrientationProfile


def left_jacobian(phi: np.ndarray) -> np.ndarray:
    """J_l(φ) (3×3): ω = J_l(φ) φ̇ for R = exp([φ]) (inertial angular velocity)."""
    return pin.exp3(phi) @ pin.Jexp3(phi)


@dataclass(frozen=True)
class MovingOrientationTask:
    """The grasp frame's orientation to meet: at the knot times ``times`` (m + 1,) [s] after the start, rotations
    (m, 3, 3) (grasp → inertial), angular velocities and accelerations (m, 3) [rad/s, rad/s²] of knots 1 … m."""

    times: np.ndarray
    rotations: np.ndarray
    angular_velocities: np.ndarray
    angular_accelerations: np.ndarray
    mode: str = "moving"

    def profile(self, start_rotation: np.ndarray, start_fraction: float = 0.0, to: str = "end") -> MovingOrientation:
        """The profile from the end-effector's orientation at the start (at rest)."""
        return MovingOrientation(self, np.asarray(start_rotation, dtype=float))


class MovingOrientation(OrientationProfile):
    """R_E(σ) and ω_E per unit σ of a :class:`MovingOrientationTask` anchored at the start orientation."""

    def __init__(self, task: MovingOrientationTask, start_rotation: np.ndarray) -> None:
        self.times = np.asarray(task.times, dtype=float)
        self.duration = float(self.times[-1])
        self.frames = np.concatenate([start_rotation[None], np.asarray(task.rotations, dtype=float)])
        omega = np.concatenate([np.zeros((1, 3)), np.asarray(task.angular_velocities, dtype=float)])
        alpha = np.concatenate([np.zeros((1, 3)), np.asarray(task.angular_accelerations, dtype=float)])
        spans = []
        for k in range(self.times.size - 1):
            h = self.times[k + 1] - self.times[k]
            phi = pin.log3(self.frames[k + 1] @ self.frames[k].T)
            inverse = np.linalg.inv(left_jacobian(phi))
            spans.append(
                np.array(
                    [
                        np.zeros(3),
                        h * omega[k],
                        h**2 * alpha[k],
                        h**2 * inverse @ alpha[k + 1],
                        h * inverse @ omega[k + 1],
                        phi,
                    ]
                )
            )
        self.spans = np.array(spans)  # (m, 6, 3): the Hermite data of φ on each span, in the basis's order

    def _phi(self, sigma: float, order: int) -> tuple[int, np.ndarray]:
        t = float(np.clip(sigma, 0.0, 1.0)) * self.duration
        k = int(np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, self.times.size - 2))
        h = self.times[k + 1] - self.times[k]
        basis = hermite_basis(np.array([(t - self.times[k]) / h]), order)[0] / h**order
        return k, basis @ self.spans[k]

    def rotation(self, sigma: float) -> np.ndarray:
        k, phi = self._phi(sigma, 0)
        return pin.exp3(phi) @ self.frames[k]

    def angular_rate(self, sigma: float) -> np.ndarray:
        _, phi = self._phi(sigma, 0)
        _, rate = self._phi(sigma, 1)
        return left_jacobian(phi) @ rate * self.duration

    @property
    def breakpoints(self) -> np.ndarray:
        return np.empty(0)  # ω_E is continuous at the knots
