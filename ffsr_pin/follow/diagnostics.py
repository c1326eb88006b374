"""What a follow is checked by, independently of its integration: the momentum it keeps, the joint limits, the
end-effector's orientation error and the base's pointing margins.

- momentum drift: the largest |h − h_CM| [N m s] along a result, from Pinocchio's own centroidal momentum
  (``computeCentroidalMomentum``) at the integrated rates: eq (8) assumes it constant, so this checks the
  integration against an independent formulation;
- joint-limit violation: the largest excursion [rad] beyond the URDF's limits;
- orientation error: the angle [rad] between the end-effector's orientation and the 6-D task's;
- pointing margins [deg] of :mod:`ffsr_pin.model.pointing`, at any attitudes.

:class:`FollowDiagnostics` is a part of :class:`~ffsr_pin.follow.accurate.PathFollower`: it reads the
follower's ``robot``, ``mm``, ``h_cm``, ``timed``, ``pointing`` and its rates.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ffsr_pin.follow.results import FollowResult
from ffsr_pin.follow.stop import StopReason
from ffsr_pin.model import attitude as att
from ffsr_pin.model.pointing import margins_deg
from ffsr_pin.model.robot import base_linear_velocity, beyond_joint_limits
from ffsr_pin.paths.orientation import OrientationProfile


class FollowDiagnostics:
    """The checks of the module docstring, as methods of the follower."""

    # Set or defined by the class this is a part of (PathFollower); declared here for the type checker.
    pointing: Any
    robot: Any
    mm: Any
    timed: Any
    h_cm: Any
    ee_rotation_inertial: Callable[..., Any]
    scaled_rates: Callable[..., Any]

    def pointing_margins(self, quaternions: np.ndarray) -> np.ndarray:
        """Margins [deg] (..., C) of the pointing constraints at attitudes [e1, e2, e3, n] (..., 4), normalised first."""
        quaternions = np.asarray(quaternions, dtype=float)
        if not self.pointing:
            return np.zeros(quaternions.shape[:-1] + (0,))
        flat = quaternions.reshape(-1, 4)
        rotations = np.array([att.rotation_matrix(att.normalised(e)) for e in flat]).reshape(
            quaternions.shape[:-1] + (3, 3)
        )
        return margins_deg(self.pointing, rotations)

    def orientation_errors(
        self, orientation: OrientationProfile, fractions: np.ndarray, joint_angles: np.ndarray, quaternions: np.ndarray
    ) -> np.ndarray:
        """Angle [rad] between the end-effector's orientation and the task's, along a result."""
        import pinocchio as pin

        errors = []
        for fraction, q, quat in zip(fractions, joint_angles, quaternions):
            actual = self.ee_rotation_inertial(q, quat)
            errors.append(np.linalg.norm(pin.log3(actual @ orientation.rotation(fraction).T)))
        return np.array(errors)

    def joint_limit_violation(self, joint_angles: np.ndarray) -> float:
        """Largest excursion [rad] of the motion beyond the URDF's joint limits (0 when it stays inside).

        An admissible motion must stay inside them: a real arm cannot follow the path otherwise.
        """
        return float(max(0.0, np.max(beyond_joint_limits(self.robot.model, joint_angles))))

    def momentum_drift(self, result: FollowResult) -> float:
        """Largest |h − h_CM| [N m s] along the result, from Pinocchio's own centroidal momentum."""
        import pinocchio as pin

        model, data = self.robot.model, self.mm.data
        worst = 0.0
        stride = max(1, len(result.fractions) // 50)
        for k in sorted(set(range(0, len(result.fractions), stride)) | {len(result.fractions) - 1}):
            q_arm, quat = result.joint_angles[k], result.quaternions[k]
            p = result.times[k] if self.timed else result.fractions[k]
            r, r_qdot, r_omega = self.scaled_rates(p, q_arm, quat, orientation=result.orientation)
            if result.stop_reason == StopReason.SINGULARITY and k == len(result.fractions) - 1:
                continue  # the rates are unbounded at the DS itself
            qdot, omega = r_qdot / r, r_omega / r
            q = self.robot.pinocchio_configuration(q_arm, quat)
            q[:3] = self.robot.base_position_for_fixed_cm(q_arm, quat)
            v = np.concatenate([np.zeros(3), omega, qdot])
            v[:3] = base_linear_velocity(model, data, q, v)
            h = np.array(pin.computeCentroidalMomentum(model, data, q, v).angular)
            h_expected = self.h_cm if self.timed else np.zeros(3)
            if self.robot.planar:
                h, h_expected = h[2:], h_expected[2:]
            worst = max(worst, float(np.linalg.norm(h - h_expected)))
        return worst
