"""After the grasp (ffsr_pin.capture.after, braking, locked): the stack's rotation, the torques, the ABA replay."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from ffsr_pin.capture.after import grasp_and_brake, replay_capture
from ffsr_pin.capture.braking import BrakingPlanner, braking_profile
from ffsr_pin.capture.locked import locked_inertia
from ffsr_pin.capture.replay import aba_replay
from ffsr_pin.capture.target import TargetMotion, TargetSpec, TargetState
from ffsr_pin.dynamics import reduced_dynamics
from ffsr_pin.model import attitude as att
from ffsr_pin.model.robot import ARM_Q, ARM_V
from tests.test_contact import make_spec, meeting_state, planar_robot, ur5_robot

LIMIT = 5.0
"""[N m] on every joint."""


def capture(planar: bool, grasp: str = "weld"):
    """grasp_and_brake on a chaser meeting a tumbling target at T = 0 (the target's spec is its state then)."""
    robot = planar_robot() if planar else ur5_robot()
    spec = make_spec(planar)
    two, q, v = meeting_state(robot, spec, seed=3)
    R = att.rotation_matrix(q[two.target_q][3:7])
    spec = TargetSpec(
        name=spec.name,
        mass=spec.mass,
        inertia=spec.inertia,
        position=q[two.target_q][:3],
        quaternion=q[two.target_q][3:7],
        velocity=R @ v[two.target_v][:3],
        angular_velocity=v[two.target_v][3:],
        grasp_position=spec.grasp_position,
        grasp_rotation=spec.grasp_rotation,
    )
    measure = "augmented" if planar else "manipulability"
    after = grasp_and_brake(
        robot, TargetMotion(spec, 1.0), 0.0, q[two.chaser_q], v[two.chaser_v], LIMIT, grasp=grasp, measure=measure
    )
    return robot, after


@pytest.fixture(scope="module", params=[True, False], ids=["planar", "ur5"])
def captured(request):
    return capture(request.param)


def test_after_braking_the_stack_turns_at_the_locked_inertia_inverse_times_h(captured):
    _, after = captured
    braking, model = after.braking, after.stack.model
    q, v = braking.configurations[-1], braking.velocities[-1]
    assert np.abs(v[ARM_V]).max() < 1e-12  # the joints are at rest
    data = model.createData()
    pin.ccrba(model, data, q, v)
    I_locked = data.Ig.inertia
    h = data.hg.angular
    omega = np.linalg.solve(I_locked, h)
    base_rate = att.rotation_matrix(q[3:7]) @ v[3:6]  # the rigid stack turns with its base
    scale = np.linalg.norm(omega)
    assert scale > 1e-4
    assert np.linalg.norm(base_rate - omega) < 1e-9 * scale
    assert np.linalg.norm(braking.stack_angular_velocity - omega) < 1e-9 * scale
    assert np.allclose(locked_inertia(model, q), I_locked, rtol=0, atol=1e-9 * np.abs(I_locked).max())
    assert np.allclose(h, braking.momentum.angular, atol=1e-10 * np.linalg.norm(h))
    report = after.to_json()["after"]
    assert np.allclose(report["stack_angular_velocity_deg_s"], np.degrees(omega), atol=1e-9)
    assert np.allclose(report["base_angular_velocity_deg_s"], np.degrees(omega), atol=1e-9)


def test_the_stack_carries_the_momentum_the_contact_left(captured):
    _, after = captured
    momentum = after.braking.momentum
    p, h_origin = after.contact.momentum_after
    data = after.stack.model.createData()
    pin.centerOfMass(after.stack.model, data, after.braking.configurations[0])
    scale = np.linalg.norm(h_origin) + np.linalg.norm(p)
    assert np.linalg.norm(momentum.linear - p) < 1e-10 * scale
    assert np.linalg.norm(momentum.angular + np.cross(data.com[0], momentum.linear) - h_origin) < 1e-10 * scale


def test_braking_torques_are_eq3_within_the_limit_and_the_shortest(captured):
    _, after = captured
    braking, stack = after.braking, after.stack
    assert braking.reason == "" and braking.duration > 0
    assert braking.max_abs_torque.max() <= LIMIT * (1 + 1e-9)
    assert braking.max_abs_torque.max() > 0.99 * LIMIT
    assert braking.base_wrench_max < 1e-9 * LIMIT
    data = stack.model.createData()
    for k in range(0, braking.times.size, 40):
        q, v, a = braking.configurations[k], braking.velocities[k], braking.accelerations[k]
        H, c_h = reduced_dynamics(stack.model, q, v, data)
        assert np.allclose(H @ a[ARM_V] + c_h, braking.torques[k], atol=1e-9 * LIMIT)
    planner = BrakingPlanner(stack, braking.configurations[0], braking.velocities[0])
    assert planner.peak_torque(0.99 * braking.duration) > LIMIT
    assert np.isfinite(braking.measure).all() and braking.min_abs_measure > 0


def test_braking_replayed_through_aba_on_the_stack_stays_within_1_mm(captured):
    _, after = captured
    braking, stack = after.braking, after.stack
    dof = stack.dof
    qs, vs = aba_replay(
        stack.model,
        braking.configurations[0],
        braking.velocities[0],
        braking.times,
        braking.torques,
        np.arange(6, 6 + dof),
    )
    data = stack.model.createData()
    ee = []
    for q in qs:
        pin.framesForwardKinematics(stack.model, data, q)
        ee.append(data.oMf[stack.ee_frame_id].translation.copy())
    error = np.linalg.norm(np.array(ee) - braking.ee, axis=1).max()
    print(
        f"ABA replay of the braking: end-effector within {error:.3g} m, joints {np.abs(qs[:, ARM_Q] - braking.configurations[:, ARM_Q]).max():.3g} rad"
    )
    assert error < 1e-3
    assert np.abs(vs[-1, ARM_V]).max() < 1e-4


def test_a_point_grasp_closes_with_a_weld_and_conserves_momentum():
    _, after = capture(False, "point")
    assert after.closing is not None
    p0, h0 = after.contact.momentum_before
    p1, h1 = after.closing.momentum_after
    scale = np.linalg.norm(p0) + np.linalg.norm(h0)
    assert np.linalg.norm(p1 - p0) < 1e-9 * scale and np.linalg.norm(h1 - h0) < 1e-9 * scale
    assert np.abs(after.closing.relative_velocity[:3]).max() < 1e-12  # the point contact left no linear slip
    assert "closing_impulse" in after.to_json()["contact"]


def test_braking_profile_goes_from_the_rates_to_rest_smoothly():
    u = np.linspace(0, 1, 1001)
    s, S, ds = braking_profile(u)
    assert s[0] == 1 and abs(s[-1]) < 1e-15 and abs(S[-1] - 0.5) < 1e-15
    assert np.allclose(np.gradient(S, u), s, atol=1e-5) and np.allclose(np.gradient(s, u), ds, atol=1e-4)
    assert abs(ds[0]) < 1e-15 and abs(ds[-1]) < 1e-12


def reversed_spec(spec: TargetSpec, state) -> TargetSpec:
    """A spec whose motion from t = 0 runs ``state``'s backwards: torque-free motion is reversible (v → −v, ω → −ω)."""
    return TargetSpec(
        name=spec.name,
        mass=spec.mass,
        inertia=spec.inertia,
        position=state.position,
        quaternion=state.quaternion,
        velocity=-state.velocity,
        angular_velocity=-state.angular_velocity,
        grasp_position=spec.grasp_position,
        grasp_rotation=spec.grasp_rotation,
    )


@pytest.mark.parametrize("planar", [True, False], ids=["planar", "ur5"])
def test_a_whole_capture_replayed_through_aba_meets_the_grasp_and_brakes_within_1_mm(planar):
    """A chaser drifting for 2 s (zero torques: its plan is its own ABA drift) meets a target placed so that its grasp
    frame is on the end-effector at T = 2 s; the whole timeline replayed on the two-body model and then the stack
    meets the grasp point within 1e-6 m (the target's torque-free ABA motion agrees with TargetMotion) and brakes
    within 1 mm of the plan."""
    robot = planar_robot() if planar else ur5_robot()
    spec = make_spec(planar)
    T = 2.0
    two, q_meet, v_meet = meeting_state(robot, spec, seed=3)
    times = np.linspace(0.0, T, 81)
    zeros = np.zeros((times.size, robot.dof))
    joints = np.arange(6, 6 + robot.dof)
    # the chaser's start: its meeting state run backwards for T under no torque (ABA is reversible too)
    chaser_q_meet, chaser_v_meet = q_meet[two.chaser_q], v_meet[two.chaser_v]
    back_q, back_v = aba_replay(robot.model, chaser_q_meet, -chaser_v_meet, times, zeros, joints)
    chaser_q0, chaser_v0 = back_q[-1], -back_v[-1]
    forward_q, forward_v = aba_replay(robot.model, chaser_q0, chaser_v0, times, zeros, joints)
    assert np.abs(forward_q[-1] - chaser_q_meet).max() < 1e-9
    # the target's spec at t = 0 from its meeting state, by the reversed motion
    R = att.rotation_matrix(q_meet[two.target_q][3:7])
    meeting = TargetState(
        q_meet[two.target_q][:3], R @ v_meet[two.target_v][:3], q_meet[two.target_q][3:7], v_meet[two.target_v][3:]
    )
    back = TargetMotion(reversed_spec(spec, meeting), T).state(T)
    motion = TargetMotion(reversed_spec(spec, back), T + 1.0)
    assert (
        np.linalg.norm(motion.grasp(T).position - TargetMotion(reversed_spec(spec, meeting), T).grasp(0.0).position)
        < 1e-9
    )
    after = grasp_and_brake(
        robot, motion, T, forward_q[-1], forward_v[-1], LIMIT, measure="augmented" if planar else "manipulability"
    )
    replayed = replay_capture(after, times, zeros, chaser_q0, chaser_v0, motion)
    print(
        f"whole capture through ABA: meets the grasp within {replayed.meeting_offset:.3g} m, brakes within {replayed.braking_error:.3g} m"
    )
    assert replayed.meeting_offset < 1e-6
    assert replayed.braking_error < 1e-3
    target = motion.state(T)
    assert np.linalg.norm(replayed.approach[-1][two.target_q][:3] - target.position) < 1e-9
    assert att.same_attitude_distance(replayed.approach[-1][two.target_q][3:7], target.quaternion) < 1e-8


def test_a_limit_below_the_post_impact_loads_is_a_verdict_not_an_error(captured):
    """τ(0) = c_h(q₀, v₀) whatever the duration (q̈(0) = 0): a limit below it is met by no braking."""
    _, after = captured
    braking = after.braking
    from ffsr_pin.capture.braking import brake

    H, c_h = reduced_dynamics(after.stack.model, braking.configurations[0], braking.velocities[0])
    assert np.allclose(braking.torques[0], c_h, atol=1e-12 * LIMIT)
    limit = 0.5 * np.abs(c_h).max()
    verdict = brake(after.stack, braking.configurations[0], braking.velocities[0], limit, measure=braking.measure_name)
    assert verdict.duration is None and "whatever the duration" in verdict.reason
    assert verdict.to_json()["within_torque_limit"] is False and verdict.to_json()["braking_duration"] is None
