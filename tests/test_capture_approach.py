"""The approach of a capture (ffsr_pin.paths.moving, ffsr_pin.intercept.approach / window / plan / timeline)."""

from __future__ import annotations

import pickle

import numpy as np
import pinocchio as pin
import pytest
from capture_cases import PLANAR, SPATIAL, write
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from ffsr_pin.errors import InputValueError
from ffsr_pin.model import attitude as att
from ffsr_pin.paths.moving import BatchedMovingPaths, MovingPath
from ffsr_pin.paths.orientation.moving import MovingOrientationTask, left_jacobians


def random_knots(rng, count=4, d=3):
    times = np.concatenate([[0.0], np.cumsum(rng.uniform(0.5, 2.0, count))])
    V, A = rng.normal(size=(count + 1, d)), rng.normal(size=(count + 1, d))
    V[0] = A[0] = 0.0  # from rest
    return times, rng.normal(size=(count + 1, d)), V, A


def test_moving_path_takes_its_knot_values_and_its_derivatives_are_consistent():
    rng = np.random.default_rng(3)
    times, P, V, A = random_knots(rng)
    path = MovingPath(times, P, V, A)
    for k, t in enumerate(times):  # x, ẋ, ẍ exactly at every knot
        np.testing.assert_allclose(path.motion(t), P[k], atol=1e-12)
        np.testing.assert_allclose(path.motion(t, 1), V[k], atol=1e-12)
        np.testing.assert_allclose(path.motion(t, 2), A[k], atol=1e-11)
    sigma, e = np.linspace(0.03, 0.97, 11), 1e-6  # p′ and p″ against central differences of p and p′
    np.testing.assert_allclose(
        (path.position(sigma + e) - path.position(sigma - e)) / (2 * e), path.tangent(sigma), atol=1e-7
    )
    np.testing.assert_allclose(
        (path.tangent(sigma + e) - path.tangent(sigma - e)) / (2 * e),
        path.second_derivative(sigma),
        atol=1e-5 * path.duration**2,
    )
    t = sigma * path.duration  # under the linear time law, ṙ_E = p′ σ̇ and r̈_E = p″ σ̇² are the motion's own
    np.testing.assert_allclose(path.velocity(t), path.motion(t, 1), atol=1e-12)
    np.testing.assert_allclose(path.acceleration(t), path.motion(t, 2), atol=1e-10)
    for s in sigma:  # the followers' scalar calls agree with the vectorised ones
        np.testing.assert_allclose(path.tangent(float(s)), path.tangent(np.array([s]))[0], atol=1e-12)
    np.testing.assert_allclose(pickle.loads(pickle.dumps(path)).position(sigma), path.position(sigma))


def test_batched_moving_paths_are_their_single_paths():
    rng = np.random.default_rng(5)
    knots = [random_knots(rng) for _ in range(3)]
    batch = BatchedMovingPaths(*(np.array([k[i] for k in knots]) for i in range(4)))
    sigma = rng.uniform(0.0, 1.0, 30)
    rows = rng.integers(0, 3, 30)
    for method in ("position", "tangent", "second_derivative"):
        expected = np.array([getattr(batch.path(b), method)(s) for s, b in zip(sigma, rows)])
        np.testing.assert_allclose(getattr(batch, method)(sigma, rows), expected, atol=1e-12)
    np.testing.assert_allclose(batch.time(np.ones(3), np.arange(3)), [k[0][-1] for k in knots])


def test_the_time_law_inverts_for_every_sample_of_a_batch():
    """t(σ) inverts σ(t) in a batch whose rows converge at different Newton steps (a converged row once moved on to
    a bisection midpoint when another row was still iterating), and σ̇ at σ (peak rates) is σ̇ at t(σ)."""
    rng = np.random.default_rng(0)
    times, positions = np.tile([0.0, 3.0], (4, 1)), rng.normal(size=(4, 2, 3))
    velocities, accelerations = rng.normal(size=(4, 2, 3)), np.zeros((4, 2, 3))
    velocities[:, 0] = 0.0
    batch = BatchedMovingPaths(times, positions, velocities, accelerations)
    assert np.ptp(batch.beta) > 0.5  # rows with different time laws
    sigma, rows = rng.uniform(0.0, 1.0, 10), rng.integers(0, 4, 10)  # two rows met the glitch here
    t = batch.time(sigma, rows)
    np.testing.assert_allclose(batch.fraction(t, rows), sigma, atol=1e-13)
    np.testing.assert_allclose(batch.rate_at_fraction(sigma, rows), batch.rate(t, rows), rtol=1e-8)


def test_batched_moving_paths_go_on_smoothly_past_their_end_and_the_single_path_stops():
    """Past σ = 1 (t = duration) the batched motion is its last span's polynomials (the engine's overshooting last
    step sees no kink): p′ goes on with the slope p″ it has at the end; the single path is held at its end."""
    rng = np.random.default_rng(13)
    for count in (1, 3):  # the approach alone, and with tracking spans
        knots = random_knots(rng, count=count)
        batch = BatchedMovingPaths(*(k[None] for k in knots))
        path, row, e = batch.path(0), np.zeros(1, dtype=int), 1e-6
        end, curve = batch.tangent(np.ones(1), row)[0], batch.second_derivative(np.ones(1), row)[0]
        beyond = batch.tangent(np.array([1.0 + e]), row)[0]
        assert np.linalg.norm(curve) > 1.0  # a kink would show: the slope past the end would be 0, not p″
        np.testing.assert_allclose((beyond - end) / e, curve, atol=1e-3 * np.linalg.norm(curve))
        np.testing.assert_allclose(path.tangent(np.array([1.0 + e]))[0], end, atol=1e-12)
        T = batch.durations[0]
        assert batch.fraction(np.array([T * 1.01]), row)[0] > 1.0 == path.time_law.fraction(np.array([T * 1.01]))[0]
        np.testing.assert_allclose(path.motion(np.array([T * 1.01]))[0], knots[1][-1], atol=1e-12)


def test_the_first_span_is_the_minimum_jerk_curve_through_its_end_data():
    """The free start data (P′(0), P″(0)) of the approach's first span minimise ∫₀¹ |P‴(u)|² du (Flash & Hogan's
    criterion): checked against scipy's minimiser of that integral, computed by numpy's polynomial calculus on a
    quintic built from its six power coefficients; and a straight approach at an even pace is the line."""
    from numpy.polynomial import polynomial as poly
    from scipy.optimize import minimize

    rng = np.random.default_rng(11)
    times, P, V, A = random_knots(rng, count=1)  # no tracking: one span, from rest to a moving end
    path = MovingPath(times, P, V, A)
    beta = float(path._batch.beta[0])
    end_slope, end_curve = times[1] * V[1] / beta, times[1] ** 2 * A[1] / beta**2

    def quintic(start_data, axis):  # the power coefficients of the quintic with these six end data
        a1, a2 = start_data[:3], start_data[3:]
        a0, p1, v1, c1 = P[0, axis], P[1, axis], end_slope[axis], end_curve[axis]
        lhs = np.array([[1, 1, 1], [3, 4, 5], [6, 12, 20]], dtype=float)  # u³, u⁴, u⁵ rows at u = 1
        rhs = np.array([p1 - a0 - a1[axis] - a2[axis] / 2, v1 - a1[axis] - a2[axis], c1 - a2[axis]])
        return np.concatenate([[a0, a1[axis], a2[axis] / 2], np.linalg.solve(lhs, rhs)])

    def jerk(start_data):
        total = 0.0
        for axis in range(3):
            third = poly.polyder(quintic(start_data, axis), 3)
            total += np.diff(poly.polyval([0.0, 1.0], poly.polyint(poly.polymul(third, third))))[0]
        return total

    best = minimize(jerk, rng.normal(size=6), method="BFGS", options={"gtol": 1e-12})
    ds = path.waypoint_fractions[1]  # σ = Δσ_0 u on the first span: P′ = Δσ_0 p′, P″ = Δσ_0² p″
    np.testing.assert_allclose(path.tangent(0.0) * ds, best.x[:3], atol=1e-6)
    np.testing.assert_allclose(path.second_derivative(0.0) * ds**2, best.x[3:], atol=1e-6)
    assert np.linalg.norm(best.x[:3] - (P[1] - P[0])) > 0.1  # not the chord: the test could fail

    chord = np.array([0.3, -0.2, 0.1])  # a straight approach that ends as fast as it goes on average
    line = MovingPath([0.0, 2.0], [np.zeros(3), chord], [np.zeros(3), chord / 2.0], np.zeros((2, 3)))
    sigma = np.linspace(0.0, 1.0, 7)
    np.testing.assert_allclose(line.tangent(sigma), np.tile(chord, (7, 1)), atol=1e-12)
    np.testing.assert_allclose(line.position(sigma), np.outer(sigma, chord), atol=1e-12)


def test_an_approach_with_a_free_end_acceleration_is_the_zero_jerk_parabola():
    """Without tracking the end acceleration is free (NaN): the path is the parabola through A tangent to ẋ_1 at
    x_1 (p″ constant, so zero jerk), it meets x_1 and ẋ_1 exactly, and the knot's acceleration it records is the
    motion's own at T (so the path rebuilt from its recorded knots, as a pickle does, is the same)."""
    start, end, velocity = np.array([0.1, 0.0, 0.2]), np.array([0.4, 0.5, 0.1]), np.array([-0.03, -0.02, 0.01])
    path = MovingPath([0.0, 12.0], [start, end], [np.zeros(3), velocity], [np.zeros(3), np.full(3, np.nan)])
    sigma = np.linspace(0.0, 1.0, 9)
    np.testing.assert_allclose(path.second_derivative(sigma), np.tile(path.second_derivative(0.5), (9, 1)), atol=1e-12)
    assert np.linalg.norm(path.second_derivative(0.5)) > 0.1  # a curve, not the line: the test could fail
    np.testing.assert_allclose(path.motion(12.0), end, atol=1e-12)
    np.testing.assert_allclose(path.motion(12.0, 1), velocity, atol=1e-12)
    recorded = path._batch.accelerations[0, 1]
    np.testing.assert_allclose(path.motion(12.0, 2), recorded, atol=1e-12)
    again = pickle.loads(pickle.dumps(path))
    np.testing.assert_allclose(again.position(sigma), path.position(sigma), atol=1e-12)
    with pytest.raises(InputValueError, match="only the end acceleration of a one-span path"):
        MovingPath(
            [0.0, 1.0, 2.0],
            [start, end, end],
            [np.zeros(3), velocity, velocity],
            [np.zeros(3)] + [np.full(3, np.nan)] * 2,
        )


def test_orientation_meets_the_grasp_frame_and_its_angular_velocity():
    rng = np.random.default_rng(7)
    times, P, V, A = random_knots(rng, count=3)
    path = MovingPath(times, P, V, A)
    law = path.time_law  # the position's time law, which the orientation shares
    rotations = Rotation.random(3, random_state=8).as_matrix()
    omegas, alphas = rng.normal(size=(3, 3)), rng.normal(size=(3, 3))
    start = Rotation.random(random_state=9).as_matrix()
    task = MovingOrientationTask(times, path.waypoint_fractions, float(path._batch.beta[0]), rotations, omegas, alphas)
    profile = task.profile(start)

    def omega(t):  # ω_E [rad/s] = ω_E per unit σ times σ̇
        return profile.angular_rate(float(law.fraction(t))) * float(law.rate(t))

    np.testing.assert_allclose(profile.rotation(0.0), start, atol=1e-12)
    np.testing.assert_allclose(omega(0.0), 0.0, atol=1e-12)  # from rest
    for k, t in enumerate(times[1:]):
        np.testing.assert_allclose(profile.rotation(float(law.fraction(t))), rotations[k], atol=1e-10)
        np.testing.assert_allclose(omega(t), omegas[k], atol=1e-9)
    e = 1e-6  # ω_E per unit σ against the finite difference of R_E (inertial frame: dR/dσ = [ω×] R)
    for s in (0.1, 0.45, 0.7, 0.95):
        finite = pin.log3(profile.rotation(s + e) @ profile.rotation(s - e).T) / (2 * e)
        np.testing.assert_allclose(profile.angular_rate(s), finite, atol=1e-6 * max(1.0, np.linalg.norm(finite)))
    # the engine's batched form: the same ω_E per unit σ, each sample its own start, J_l in closed form
    starts = Rotation.random(2, random_state=10).as_matrix()
    batched = task.batched_rates(np.array([start, starts[1]]))
    sigma, rows = np.array([0.0, 0.1, 0.45, 0.7, 0.95, 1.0, 0.3]), np.array([0, 0, 0, 0, 0, 0, 1])
    expected = [profile.angular_rate(x) for x in sigma[:-1]] + [task.profile(starts[1]).angular_rate(0.3)]
    np.testing.assert_allclose(batched.at(sigma, rows), expected, atol=1e-12)
    phi = np.concatenate([rng.normal(size=(4, 3)), 1e-7 * rng.normal(size=(1, 3)), np.zeros((1, 3))])
    for row, jacobian in zip(phi, left_jacobians(phi)):
        np.testing.assert_allclose(jacobian, pin.exp3(row) @ pin.Jexp3(row), atol=1e-14)


def independent_grasp(target, t: float) -> tuple[np.ndarray, np.ndarray]:
    """(position [m], velocity [m/s]) of the grasp point at t, from R(t) integrated in the inertial frame with
    scipy: Ṙ = [ω×] R, ω = R I⁻¹ Rᵀ h, h constant (no Euler's equations, no quaternion)."""
    R0 = Rotation.from_quat(target.quaternion).as_matrix()
    h = R0 @ target.inertia @ target.angular_velocity
    inverse = np.linalg.inv(target.inertia)

    def rates(_t, y):
        R = y.reshape(3, 3)
        return (att.skew(R @ inverse @ R.T @ h) @ R).reshape(-1)

    R = solve_ivp(rates, (0.0, t), R0.reshape(-1), method="Radau", rtol=1e-12, atol=1e-13).y[:, -1].reshape(3, 3)
    offset = R @ target.grasp_position
    omega = R @ inverse @ R.T @ h
    return target.position + target.velocity * t + offset, target.velocity + np.cross(omega, offset)


def end_effector_velocity(robot, trajectory) -> tuple[np.ndarray, np.ndarray]:
    """(position, velocity) of the end-effector at the trajectory's last sample, from Pinocchio's kinematics."""
    from ffsr_pin.dynamics import space_model

    model = space_model(robot.model)
    data = model.createData()
    q, v = trajectory.configurations[-1], trajectory.velocities[-1]
    pin.forwardKinematics(model, data, q, v)
    pin.updateFramePlacements(model, data)
    velocity = pin.getFrameVelocity(model, data, robot.ee_frame_id, pin.LOCAL_WORLD_ALIGNED).linear
    return data.oMf[robot.ee_frame_id].translation.copy(), velocity.copy()


def plan_one(tmp_path, base, T, quaternion=None, **changes):
    from ffsr_pin.config import load_config
    from ffsr_pin.intercept.plan import plan_capture
    from ffsr_pin.problem import Problem

    changes = {"capture__window": [T, T + 1.0], "capture__samples": 1, **changes}  # the window's one T is T_min
    config = load_config(write(tmp_path, base, **changes))
    problem = Problem.from_config(config)
    quaternion = problem.attitude() if quaternion is None else quaternion
    return plan_capture(problem, quaternions=quaternion[None], samples=201)


@pytest.mark.parametrize(
    "base, T, track",
    [(PLANAR, 6.0, 0.0), (SPATIAL, 8.0, 0.0), (SPATIAL, 8.0, 0.6)],
    ids=["planar", "spatial-intermediate-axis", "spatial-tracking"],
)
def test_the_end_effector_meets_the_grasp_point_with_zero_relative_velocity(tmp_path, base, T, track):
    plan = plan_one(tmp_path, base, T, capture__track_s=track)
    assert plan.best is not None and plan.best.capture_time == T
    assert plan.torques.follow.reached
    target = plan.setup.problem.config.target
    position, velocity = end_effector_velocity(plan.setup.problem.robot, plan.torques.trajectory)
    expected_position, expected_velocity = independent_grasp(target, T + track)
    d = 2 if plan.setup.problem.robot.planar else 3
    assert np.linalg.norm(position[:d] - expected_position[:d]) <= 1e-6
    assert np.linalg.norm(velocity[:d] - expected_velocity[:d]) <= 1e-6
    assert np.linalg.norm(expected_velocity[:d]) > 1e-2  # the grasp point moves: the test could fail
    if track:  # and it tracked the grasp point: halfway through the tracking too
        t = T + track / 2
        trajectory = plan.torques.trajectory
        k = int(np.argmin(np.abs(trajectory.times - t)))
        np.testing.assert_allclose(trajectory.ee[k], independent_grasp(target, trajectory.times[k])[0], atol=1e-6)


def test_engine_verdict_agrees_with_the_accurate_follower_at_every_T_of_a_64_point_window(tmp_path):
    from ffsr_pin.config import load_config
    from ffsr_pin.intercept.plan import capture_setup
    from ffsr_pin.intercept.window import classify_window
    from ffsr_pin.problem import Problem

    problem = Problem.from_config(load_config(write(tmp_path, PLANAR)))
    setup = capture_setup(problem)
    assert setup.times.size == 64
    quaternion = problem.attitude()[None]
    engine = classify_window(problem, setup.approach, setup.times, quaternion)
    follower = classify_window(problem, setup.approach, setup.times, quaternion, engine=False)
    verdicts = np.array([s.admissible for s in engine.samples])
    assert 0 < verdicts.sum() < verdicts.size  # both verdicts occur in this window
    np.testing.assert_array_equal(verdicts, [s.admissible for s in follower.samples])
    for a, b in zip(engine.samples, follower.samples):
        assert a.stop_reason == b.stop_reason
        if a.admissible:  # sampled minima at scan tolerances (3 points a step and a parabola's vertex, against 12)
            assert a.min_abs_measure == pytest.approx(b.min_abs_measure, rel=5e-3)
            # peaks: the engine's over its stage evaluations (on or beside its motion), the follower's over its
            # samples (which under-estimate), two integrations at scan tolerances, of a rate that peaks sharply
            for engine_peak, sampled_peak in (
                (a.base_rate_deg_s, b.base_rate_deg_s),
                (a.max_joint_rate, b.max_joint_rate),
            ):
                assert sampled_peak * 0.97 <= engine_peak <= sampled_peak * 1.03


def test_the_whole_timeline_replays_through_aba_within_a_millimetre(tmp_path):
    from ffsr_pin.capture.timeline import capture_timeline, replay_timeline
    from ffsr_pin.intercept.plan import after_grasp

    plan = plan_one(tmp_path, PLANAR, 6.0)
    after = after_grasp(plan, samples=201)
    assert replay_timeline(plan, after) < 1e-3
    timeline = capture_timeline(plan, after)
    at_grasp = np.flatnonzero(timeline.times == plan.grasp_time)
    assert at_grasp.size == 2  # before and after the impulse
    np.testing.assert_allclose(timeline.q[at_grasp[0]], timeline.q[at_grasp[1]], atol=1e-12)
    np.testing.assert_allclose(timeline.qdot[-1], 0.0, atol=1e-9)  # it ends with the joints at rest
    assert np.all(np.diff(timeline.times) >= 0.0)
    momentum = after.contact.momentum_before[1], after.contact.momentum_after[1]
    np.testing.assert_allclose(momentum[0], momentum[1], atol=1e-9 * max(1.0, np.linalg.norm(momentum[0])))


def test_a_pose_task_meets_the_grasp_frame_and_its_angular_velocity(tmp_path, root):
    """xArm7 (configs/xarm7_capture.yaml, path.orientation hold: a pose task): at the grasp the end-effector frame
    is the grasp frame, turning with it (the window in the engine, the plan's approach by the accurate follower)."""
    import yaml

    from ffsr_pin.config import parse_config
    from ffsr_pin.dynamics import space_model
    from ffsr_pin.intercept.plan import plan_capture
    from ffsr_pin.problem import Problem

    data = yaml.safe_load((root / "configs" / "xarm7_capture.yaml").read_text())
    data["capture"].update(window=[24.0, 25.0], samples=1)
    problem = Problem.from_config(parse_config(data, "xarm7_capture.yaml", root / "configs"))
    plan = plan_capture(problem, quaternions=problem.attitude()[None], samples=101)
    assert plan.setup.settings.task == "pose" and plan.best is not None and plan.torques.follow.reached
    model = space_model(problem.robot.model)
    d = model.createData()
    trajectory = plan.torques.trajectory
    pin.forwardKinematics(model, d, trajectory.configurations[-1], trajectory.velocities[-1])
    pin.updateFramePlacements(model, d)
    frame = problem.robot.ee_frame_id
    grasp = plan.setup.motion.grasp(24.0)
    assert np.linalg.norm(pin.log3(d.oMf[frame].rotation @ grasp.rotation.T)) < 1e-6
    velocity = pin.getFrameVelocity(model, d, frame, pin.LOCAL_WORLD_ALIGNED)
    assert np.linalg.norm(velocity.angular - grasp.angular_velocity) < 1e-6
    assert np.linalg.norm(velocity.linear - grasp.velocity) < 1e-6
    assert np.linalg.norm(grasp.angular_velocity) > 1e-2  # the grasp frame turns: the test could fail


def test_a_pose_task_window_in_the_engine_agrees_with_the_accurate_follower(root):
    """xArm7 (a pose task, a 7-joint arm with the null-space climb): the engine follows each pair's moving
    orientation in its batched form; verdicts, stop reasons, min |measure|, end states and peak rates agree with
    the per-sample follower at 4 capture times."""
    import yaml

    from ffsr_pin.config import parse_config
    from ffsr_pin.follow.engine import supports
    from ffsr_pin.intercept.plan import capture_setup
    from ffsr_pin.intercept.window import classify_window
    from ffsr_pin.problem import Problem

    data = yaml.safe_load((root / "configs" / "xarm7_capture.yaml").read_text())
    data["capture"].update(samples=4)
    problem = Problem.from_config(parse_config(data, "xarm7_capture.yaml", root / "configs"))
    setup = capture_setup(problem)
    assert setup.settings.task == "pose"
    quaternion = problem.attitude()[None]
    engine = classify_window(problem, setup.approach, setup.times, quaternion)
    follower = classify_window(problem, setup.approach, setup.times, quaternion, engine=False)
    assert all(s.admissible for s in follower.samples)  # a window that reaches the grasp at each T
    for a, b in zip(engine.samples, follower.samples):
        assert (a.admissible, a.stop_reason) == (b.admissible, b.stop_reason)
        assert a.min_abs_measure == pytest.approx(b.min_abs_measure, rel=1e-3)
        np.testing.assert_allclose(a.end_joint_angles, b.end_joint_angles, atol=1e-4)
        assert att.same_attitude_distance(a.end_quaternion, b.end_quaternion) < 1e-5
        for engine_peak, sampled_peak in ((a.base_rate_deg_s, b.base_rate_deg_s), (a.max_joint_rate, b.max_joint_rate)):
            assert sampled_peak * 0.97 <= engine_peak <= sampled_peak * 1.03
    from ffsr_pin.intercept.approach import approach_problem

    first = approach_problem(
        problem, setup.approach, setup.approach.path(np.asarray(problem.config.path.start), 30.0), 30.0
    )
    assert first.follower.orientation == "moving" and supports(first.follower)


def test_with_angular_momentum_the_engine_follows_in_time_and_agrees(tmp_path):
    """h_CM ≠ 0: the followers integrate in time through the moving path's time law (the engine one T at a time,
    each batch of one duration); verdicts and end states agree with the per-sample follower."""
    from ffsr_pin.config import load_config
    from ffsr_pin.intercept.plan import capture_setup
    from ffsr_pin.intercept.window import classify_window
    from ffsr_pin.problem import Problem

    config = write(tmp_path, PLANAR, momentum=[0.0, 0.0, 3.0], capture__samples=8)
    problem = Problem.from_config(load_config(config))
    assert problem.follower.timed
    setup = capture_setup(problem)
    quaternion = problem.attitude()[None]
    engine = classify_window(problem, setup.approach, setup.times, quaternion)
    follower = classify_window(problem, setup.approach, setup.times, quaternion, engine=False)
    assert [s.admissible for s in engine.samples] == [s.admissible for s in follower.samples]
    assert any(s.admissible for s in engine.samples)
    for a, b in zip(engine.samples, follower.samples):
        assert a.stop_reason == b.stop_reason
        if a.admissible:
            np.testing.assert_allclose(a.end_joint_angles, b.end_joint_angles, atol=1e-4)
    admissible_T = next(s.capture_time for s in engine.samples if s.admissible)
    plan = plan_one(tmp_path, PLANAR, admissible_T, momentum=[0.0, 0.0, 3.0])
    position, velocity = end_effector_velocity(plan.setup.problem.robot, plan.torques.trajectory)
    expected_position, expected_velocity = independent_grasp(plan.setup.problem.config.target, admissible_T)
    assert np.linalg.norm(position[:2] - expected_position[:2]) <= 1e-6
    assert np.linalg.norm(velocity[:2] - expected_velocity[:2]) <= 1e-6
