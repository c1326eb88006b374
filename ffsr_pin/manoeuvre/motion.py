"""The sampled state of an arm-only manoeuvre, its joint torques by RNEA, and the duration that its limits ask for.

The free-floating state at each time: base position for the CM at the origin, base linear velocity for zero linear
momentum, base angular velocity of eq (1), base acceleration from momentum conservation given q̈
(:func:`~ffsr_pin.dynamics.state.constrained_acceleration`); then RNEA
(:func:`~ffsr_pin.dynamics.inverse.inverse_dynamics`). With zero momentum rates scale as 1/T and torques (gravity
off) as 1/T², which gives the shortest duration within the limits (:meth:`~ffsr_pin.model.actuators.ActuatorLimits.duration_for`).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ffsr_pin.bounds import MAX_POSITIVE
from ffsr_pin.dynamics.inverse import generalized_forces
from ffsr_pin.dynamics.state import Trajectory, constrained_acceleration, space_model
from ffsr_pin.errors import ManoeuvreNotFound
from ffsr_pin.follow.accurate import PathFollower
from ffsr_pin.manoeuvre.attitude import base_angular_velocity, integrate_attitude
from ffsr_pin.manoeuvre.trajectory import JointTrajectory
from ffsr_pin.model import attitude as att
from ffsr_pin.model.robot import ARM_V, base_linear_velocity

SPLIT_SAMPLES = 200
"""From this many time samples on, the second half of them is computed in a forked child (where two cores are
available): the samples are independent. The reorientation follows its path beside the sampling too
(:func:`~ffsr_pin.manoeuvre.planner.then_follow`, 30-50 ms for the examples), so on two cores the three share them
for that while: measured in ``ffsr reorient`` on Example 1, the sampling took 0.127 s against about 0.2 s in one
process."""


def sample_motion(
    follower: PathFollower,
    joints: JointTrajectory,
    quaternion: np.ndarray,
    h_cm: np.ndarray,
    samples: int,
    solution=None,
) -> tuple[Trajectory, np.ndarray, float, float]:
    """(trajectory, joint torques K×N, largest base wrench, momentum drift) of the manoeuvre on ``samples`` times;
    ``solution``: the dense accurate integration of eq (9) along ``joints`` from ``quaternion``, if already made.

    The free-floating state at each time (:func:`free_floating_states`), then RNEA
    (:func:`~ffsr_pin.dynamics.inverse.inverse_dynamics`). From :data:`SPLIT_SAMPLES` samples on, with two cores,
    the later half of the states and torques are computed in a forked child
    (:class:`~ffsr_pin.processes.CallBeside`): the same calls on the same numbers, so the same arrays.
    """
    from ffsr_pin.processes import CallBeside, available_cores

    if solution is None:
        solution = integrate_attitude(follower, joints, quaternion, h_cm, dense=True)
    times = np.linspace(0.0, joints.duration, samples)
    qs, qdots, qddots = joints.position(times), joints.velocity(times), joints.acceleration(times)
    quats = solution.sol(times).T
    quats /= np.linalg.norm(quats, axis=1)[:, None]
    model = space_model(follower.robot.model)
    half = samples // 2 if samples >= SPLIT_SAMPLES and available_cores() > 1 else samples
    share = (model, follower)
    if half < samples:
        # from the sample before the child's share, its outputs dropped: Pinocchio's data then holds what it held
        # there in one process (a few of its values carry over, at 1e-19), so the numbers are the same bit for bit
        before = half - 1
        later = (*share, qs[before:], qdots[before:], qddots[before:], quats[before:], h_cm, 1)
        with CallBeside(_states_and_forces, *later) as beside:
            parts = [_states_and_forces(*share, qs[:half], qdots[:half], qddots[:half], quats[:half], h_cm)]
            parts.append(beside.result())
    else:
        parts = [_states_and_forces(*share, qs, qdots, qddots, quats, h_cm)]
    omegas, ee, configurations, velocities, accelerations, drifts, forces = (np.concatenate(c) for c in zip(*parts))
    drift = float(np.max(drifts, initial=0.0))
    trajectory = Trajectory(
        times=times,
        fractions=times / joints.duration,
        joint_angles=qs,
        joint_rates=qdots,
        joint_accelerations=qddots,
        quaternions=quats,
        base_angular_velocity=omegas,
        ee=ee,
        configurations=configurations,
        velocities=velocities,
        accelerations=accelerations,
    )
    return trajectory, forces[:, ARM_V].copy(), float(np.max(np.abs(forces[:, :6]))), drift


def free_floating_states(
    model: pin.Model,
    follower: PathFollower,
    qs: np.ndarray,
    qdots: np.ndarray,
    qddots: np.ndarray,
    quats: np.ndarray,
    h_cm: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(⁰ω0 (K, 3) [rad/s], r_E (K, 3) [m] inertial, configurations (K, nq), velocities (K, nv), accelerations
    (K, nv), momentum drift (K,) [N m s]) at the joint states ``qs``, ``qdots``, ``qddots`` (K, N) and unit attitudes
    ``quats`` (K, 4) of a manoeuvre with momentum ``h_cm``, on ``model`` (gravity off).

    The free-floating state at each time: base position for the CM at the origin, base linear velocity for zero
    linear momentum, base angular velocity of eq (1), base acceleration from momentum conservation given q̈
    (:func:`~ffsr_pin.dynamics.state.constrained_acceleration`); the drift is the distance of the angular momentum
    about the CM from ``h_cm`` at each sample."""
    robot = follower.robot
    data = model.createData()
    samples = qs.shape[0]
    omegas, ee = np.empty((samples, 3)), np.empty((samples, 3))
    configurations, velocities, accelerations = (
        np.empty((samples, model.nq)),
        np.empty((samples, model.nv)),
        np.empty((samples, model.nv)),
    )
    expected = np.asarray(h_cm, dtype=float)
    drift = np.empty(samples)
    for k in range(samples):
        omegas[k] = base_angular_velocity(follower, qs[k], qdots[k], att.rotation_matrix(quats[k]), h_cm)
        q = robot.pinocchio_configuration(qs[k], quats[k], robot.base_position_for_fixed_cm(qs[k], quats[k]))
        v = np.concatenate([np.zeros(3), omegas[k], qdots[k]])
        v[:3] = base_linear_velocity(model, data, q, v)  # zero linear momentum
        accelerations[k] = constrained_acceleration(model, data, robot.ee_frame_id, q, v, np.zeros(3), [], qddots[k])
        configurations[k], velocities[k] = q, v
        ee[k] = follower.ee_inertial(qs[k], quats[k])
        h = np.array(pin.computeCentroidalMomentum(model, data, q, v).angular)
        drift[k] = float(np.linalg.norm(h[2:] - expected[2:]) if robot.planar else np.linalg.norm(h - expected))
    return omegas, ee, configurations, velocities, accelerations, drift


def _states_and_forces(model, follower, qs, qdots, qddots, quats, h_cm, skip: int = 0) -> tuple:
    """:func:`free_floating_states` and, last, their generalized forces by RNEA (K, nv), for one share of the
    samples, less its first ``skip`` (computed for the state they leave in Pinocchio's data only)."""
    omegas, ee, configurations, velocities, accelerations, drift = free_floating_states(
        model, follower, qs, qdots, qddots, quats, h_cm
    )
    forces = generalized_forces(model, configurations, velocities, accelerations)
    arrays = (omegas, ee, configurations, velocities, accelerations)
    return (*(x[skip:] for x in arrays), drift[skip:], forces[skip:])


def peaks(
    follower: PathFollower, joints: JointTrajectory, quaternion: np.ndarray, h_cm: np.ndarray, samples: int
) -> tuple[np.ndarray, np.ndarray]:
    """Each joint's largest |q̇_i| [rad/s] and largest |τ_i| [N m] along the manoeuvre (n,) each)."""
    trajectory, torques, _, _ = sample_motion(follower, joints, quaternion, h_cm, samples)
    return joint_peaks(trajectory, torques)


def joint_peaks(trajectory: Trajectory, torques: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each joint's largest |q̇_i| [rad/s] and |τ_i| [N m] over a sampled motion (n,) each)."""
    return np.max(np.abs(trajectory.joint_rates), axis=0), np.max(np.abs(torques), axis=0)


def check_implied_duration(longest: float) -> None:
    """Refuse (:class:`ManoeuvreNotFound`, option ``limits``) a duration [s] that the limits ask for beyond the range
    a duration may be given in (:data:`~ffsr_pin.bounds.MAX_POSITIVE`): a rate limit of 1e-300 rad/s would ask for 1e301 s."""
    if not longest <= MAX_POSITIVE:
        raise ManoeuvreNotFound(
            f"the limits ask for a manoeuvre of {longest:.3g} s (its rates scale as 1/T and its torques as 1/T²), "
            f"beyond the longest duration that can be given ({MAX_POSITIVE:g} s); raise the max rate or max torque",
            option="limits",
        )
