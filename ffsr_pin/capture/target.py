"""The target of a capture: a rigid body in torque-free motion, and its grasp frame.

Aghili (IEEE T-RO 28(3), 2012) plans a capture on a prediction of the target's motion; this module is that
prediction, for a body on which no force or moment acts (a client satellite, debris):

- its centre of mass moves uniformly, r(t) = r0 + v0 t, in the inertial frame [m];
- its attitude follows Euler's equations in the body frame (I ω̇ + ω × I ω = 0), with the Euler parameters
  ``[e1, e2, e3, n]`` driven by the body rates through eq (9) of the paper (:func:`ffsr_pin.model.attitude.quaternion_rate`).

An asymmetric body nutates; a spin near its intermediate principal axis is unstable and flips. The attitude is
integrated once on [0, horizon] with scipy's DOP853 at the accurate follower's tolerances
(:data:`ffsr_pin.follow.accurate.ACCURATE`), and read back from the dense output. Its body angular momentum
magnitude |I ω| and kinetic energy ½ ωᵀ I ω are invariants of the exact motion; tests check them, and the
attitude against an independent integration in the inertial frame (ω = I_world⁻¹ h, h constant).

The grasp frame is fixed in the body: ``grasp_position`` [m] and ``grasp_rotation`` (grasp → body).
:meth:`TargetMotion.grasp` gives its inertial pose, velocity, acceleration, angular velocity and angular
acceleration at a time, which is what an approach must meet (same position and velocity; for a pose task, the
same orientation and angular velocity).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ffsr_pin.model import attitude as att

HORIZON_SLACK = 1e-9
"""A time this far [s] outside [0, horizon] is clipped onto it; further is refused."""


@dataclass(frozen=True)
class TargetSpec:
    """The YAML ``target:`` section, parsed and checked (by :mod:`ffsr_pin.config.target`).

    Attributes:
        name: the target's name (its body and frames in a model are named after it).
        mass: [kg].
        inertia: (3, 3) about the CM, in the body frame [kg m²].
        position: CM at t = 0, inertial frame [m].
        quaternion: attitude at t = 0, ``[e1, e2, e3, n]`` (body → inertial).
        velocity: CM velocity, inertial frame [m/s].
        angular_velocity: body rates at t = 0 [rad/s].
        grasp_position: grasp frame origin in the body frame [m].
        grasp_rotation: (3, 3) grasp frame → body frame.
        visual: a mesh for meshcat, or None (a box of the same inertia).
    """

    name: str
    mass: float
    inertia: np.ndarray
    position: np.ndarray
    quaternion: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray
    grasp_position: np.ndarray
    grasp_rotation: np.ndarray
    visual: Path | None = None

    def box_size(self) -> np.ndarray:
        """Edge lengths [m] of the uniform box with the same principal moments (for a visual), along the principal
        axes: I_x = m (b² + c²)/12 and so on, so a² = 6 (I_y + I_z − I_x)/m (clipped at 0 for an inertia that
        breaks the triangle inequality)."""
        moments = np.linalg.eigvalsh(self.inertia)
        total = moments.sum()
        squares = 6.0 * (total - 2.0 * moments) / self.mass
        return np.sqrt(np.clip(squares, 1e-6, None))


@dataclass(frozen=True)
class GraspState:
    """The grasp frame at one instant, all in the inertial frame.

    Attributes:
        position: origin [m].
        velocity: [m/s].
        rotation: (3, 3) grasp frame → inertial frame.
        angular_velocity: [rad/s].
        acceleration: [m/s²] (an approach that meets it smoothly matches it).
        angular_acceleration: [rad/s²].
    """

    position: np.ndarray
    velocity: np.ndarray
    rotation: np.ndarray
    angular_velocity: np.ndarray
    acceleration: np.ndarray
    angular_acceleration: np.ndarray


@dataclass(frozen=True)
class TargetState:
    """The body at one or many instants (a leading axis per time for an array of times).

    Attributes:
        position: CM, inertial [m]; velocity: CM, inertial [m/s];
        quaternion: ``[e1, e2, e3, n]`` body → inertial; angular_velocity: body rates [rad/s].
    """

    position: np.ndarray
    velocity: np.ndarray
    quaternion: np.ndarray
    angular_velocity: np.ndarray

    def rotation(self) -> np.ndarray:
        """R (3, 3) body → inertial (for a single instant)."""
        return att.rotation_matrix(self.quaternion)


PLANAR_TOLERANCE = 1e-12
"""An out-of-plane component below this (relative) counts as zero for a planar robot's target."""


def planar_problem(spec: TargetSpec) -> str | None:
    """Why ``spec`` cannot be a planar robot's target (it must move in the plane z = 0 and spin about z only),
    naming the key of ``target:`` and the fix; None when it can."""
    scale = max(1.0, float(np.abs(spec.position).max()))
    size = float(np.abs(spec.inertia).max())
    checks = [
        ("target.position[2]", spec.position[2], scale, "the CM must lie in the plane z = 0"),
        ("target.velocity[2]", spec.velocity[2], 1.0, "the CM must move in the plane"),
        ("target.angular_velocity_deg_s[0]", np.degrees(spec.angular_velocity[0]), 1.0, "it may spin about z only"),
        ("target.angular_velocity_deg_s[1]", np.degrees(spec.angular_velocity[1]), 1.0, "it may spin about z only"),
        ("target.quaternion[0]", spec.quaternion[0], 1.0, "its attitude may turn about z only"),
        ("target.quaternion[1]", spec.quaternion[1], 1.0, "its attitude may turn about z only"),
        ("target.inertia ixz", spec.inertia[0, 2], size, "z must be a principal axis"),
        ("target.inertia iyz", spec.inertia[1, 2], size, "z must be a principal axis"),
        ("target.grasp.position[2]", spec.grasp_position[2], scale, "the grasp must lie in the plane"),
    ]
    for key, value, unit, why in checks:
        if abs(value) > PLANAR_TOLERANCE * unit:
            return f"{key} is {value:g}, but the robot is planar: {why}; set it to 0"
    if abs(spec.grasp_rotation[2, 2] - 1.0) > 1e-9:
        return "target.grasp.rpy turns the grasp frame out of the plane, but the robot is planar; give roll and pitch 0"
    return None


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b of two 3-vectors (numpy's ``cross`` costs ten times as much on one pair)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def euler_rates(inertia: np.ndarray, inertia_inverse: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Euler's torque-free equations: ω̇ = I⁻¹ (−ω × I ω) [rad/s²], body frame."""
    return inertia_inverse @ (-cross(omega, inertia @ omega))


class TargetMotion:
    """The torque-free motion of a :class:`TargetSpec`, integrated once on [0, ``horizon``] [s].

    Args:
        spec: the target.
        horizon: the last time asked for [s] (the capture window's end plus any tracking and braking).
        rtol, atol: scipy's tolerances (default: the accurate follower's).
    """

    def __init__(self, spec: TargetSpec, horizon: float, rtol: float | None = None, atol: float | None = None):
        from scipy.integrate import solve_ivp

        from ffsr_pin.follow.accurate import ACCURATE

        if not np.isfinite(horizon) or horizon <= 0.0:
            raise ValueError(f"the target's horizon must be a positive time [s], got {horizon}")
        self.spec = spec
        self.horizon = float(horizon)
        self.inertia = np.asarray(spec.inertia, dtype=float)
        self.inertia_inverse = np.linalg.inv(self.inertia)
        tolerances = {
            "rtol": ACCURATE["rtol"] if rtol is None else rtol,
            "atol": ACCURATE["atol"] if atol is None else atol,
        }

        def rates(_t: float, y: np.ndarray) -> np.ndarray:
            quaternion, omega = y[:4], y[4:]
            return np.concatenate(
                [att.quaternion_rate(quaternion, omega), euler_rates(self.inertia, self.inertia_inverse, omega)]
            )

        y0 = np.concatenate([att.normalised(np.asarray(spec.quaternion, dtype=float)), spec.angular_velocity])
        solution = solve_ivp(rates, (0.0, self.horizon), y0, method="DOP853", dense_output=True, **tolerances)
        if not solution.success:  # pragma: no cover - DOP853 on a smooth bounded system
            raise RuntimeError(f"the target's attitude integration failed: {solution.message}")
        self._dense = solution.sol

    def _times(self, t: float | np.ndarray) -> np.ndarray:
        times = np.asarray(t, dtype=float)
        low, high = (float(times), float(times)) if times.ndim == 0 else (times.min(), times.max())
        if not (-HORIZON_SLACK <= low and high <= self.horizon + HORIZON_SLACK):  # also refuses NaN
            raise ValueError(f"the target's motion is known on [0, {self.horizon:g}] s; asked at {t}")
        return np.clip(times, 0.0, self.horizon)

    def state(self, t: float | np.ndarray) -> TargetState:
        """CM position and velocity, quaternion (normalised) and body rates at ``t`` [s] (a scalar or an array)."""
        times = self._times(t)
        y = self._dense(times)  # (7,) or (7, N)
        quaternion = y[:4] / np.linalg.norm(y[:4], axis=0)
        omega = y[4:]
        if times.ndim == 0:
            return TargetState(
                self.spec.position + self.spec.velocity * float(times), self.spec.velocity.copy(), quaternion, omega
            )
        position = self.spec.position[None, :] + times[:, None] * self.spec.velocity[None, :]
        velocity = np.repeat(self.spec.velocity[None, :], times.size, axis=0)
        return TargetState(position, velocity, quaternion.T, omega.T)

    def body_acceleration(self, t: float) -> np.ndarray:
        """ω̇ [rad/s²] in the body frame at ``t`` (Euler's equations)."""
        omega = self.state(float(t)).angular_velocity
        return euler_rates(self.inertia, self.inertia_inverse, omega)

    def grasp(self, t: float) -> GraspState:
        """The grasp frame at ``t`` [s]: with R the body's rotation, c = R p_g (grasp offset in the inertial frame),
        ω = R ω_b and α = R ω̇_b: position r + c, velocity v + ω × c, acceleration α × c + ω × (ω × c),
        rotation R R_g, angular velocity ω and angular acceleration α."""
        body = self.state(float(t))
        R = att.rotation_matrix(body.quaternion)
        offset = R @ self.spec.grasp_position
        omega = R @ body.angular_velocity
        alpha = R @ euler_rates(self.inertia, self.inertia_inverse, body.angular_velocity)
        return GraspState(
            position=body.position + offset,
            velocity=body.velocity + cross(omega, offset),
            rotation=R @ self.spec.grasp_rotation,
            angular_velocity=omega,
            acceleration=cross(alpha, offset) + cross(omega, cross(omega, offset)),
            angular_acceleration=alpha,
        )

    def grasp_positions(self, t: np.ndarray) -> np.ndarray:
        """Grasp origins [m], (N, 3), at the times ``t`` [s] (for a closest-approach search over a window)."""
        body = self.state(np.asarray(t, dtype=float).reshape(-1))
        import pinocchio as pin

        rotations = [pin.Quaternion(q).toRotationMatrix() for q in body.quaternion]
        return body.position + np.einsum("nij,j->ni", np.array(rotations), self.spec.grasp_position)

    def momentum(self, t: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Linear momentum m v [kg m/s] and angular momentum about the inertial origin [N m s], both inertial:
        r × m v + R I ω_b (constant along the exact motion)."""
        body = self.state(float(t))
        R = att.rotation_matrix(body.quaternion)
        linear = self.spec.mass * body.velocity
        return linear, cross(body.position, linear) + R @ (self.inertia @ body.angular_velocity)


__all__ = ["GraspState", "TargetMotion", "TargetSpec", "TargetState", "euler_rates", "planar_problem"]
