"""Joint torques of eq (3), their forward-dynamics replay, and non-zero angular momentum.

Motions: Example 2 from the paper's initial attitude [0.0431, −0.3657, −0.3598, −0.8573] with t_fin = 200 s
(configs/example2.yaml), and Example 1 from θ0 = 10° with the configuration's t_fin = 10 s (the paper gives no
duration for Example 1; 10 s is a brisk motion with torques of tens of N m, so it tests the replay harder
than a slow one). Example 1 is also run with h_CM = [0, 0, 0.5] N m s.

Momentum scales (what "drift < 1e-8 of its scale" means): for linear momentum, the largest over the motion of
Σ m_i |v_i| over the bodies; for angular momentum, the largest Σ |h_i| (each body's angular momentum about the
CM), and at least |h_CM|. These are the sizes of the terms whose sum must stay at 0 or h_CM.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml
from scipy.interpolate import CubicSpline

from ffsr_pin.cli import main
from ffsr_pin.config import parse_config
from ffsr_pin.dynamics import (
    DEFAULT_SAMPLES,
    constrained_acceleration,
    joint_torques,
    plan_trajectory,
    rate_derivative,
    rates_in_time,
    reduced_dynamics,
    space_model,
)
from ffsr_pin.errors import DynamicSingularityError, InputValueError
from ffsr_pin.model import attitude as att
from ffsr_pin.problem import Problem

ROOT = Path(__file__).resolve().parents[1]
PAPER_INITIAL_ATTITUDE = [0.0431, -0.3657, -0.3598, -0.8573]
SAMPLES = DEFAULT_SAMPLES  # 801: the energy check below is a spline quadrature, error ∝ (t_fin/SAMPLES)⁴


def problem_variant(name: str, momentum=None, duration=None) -> Problem:
    """A configuration from configs/NAME.yaml with its momentum or duration changed."""
    path = ROOT / "configs" / f"{name}.yaml"
    raw = yaml.safe_load(path.read_text())
    if momentum is not None:
        raw["momentum"] = list(momentum)
    if duration is not None:
        raw["path"]["duration"] = duration
    return Problem.from_config(parse_config(raw, f"{path} (variant)", path.parent))


def torques_from(problem: Problem, theta0_deg=None, quaternion=None, samples: int = SAMPLES):
    quat = problem.attitude(theta0_deg, quaternion)
    return joint_torques(problem.follower, problem.start_joint_angles(quat), quat, samples=samples)


@pytest.fixture(scope="module")
def problems(example1, example2):
    return {
        "example2": example2,
        "example1": example1,
        "example1_h": problem_variant("example1", momentum=[0.0, 0.0, 0.5]),
    }


@pytest.fixture(scope="module")
def motions(problems):
    return {
        "example2": torques_from(problems["example2"], quaternion=PAPER_INITIAL_ATTITUDE),
        "example1": torques_from(problems["example1"], theta0_deg=10.0),
        "example1_h": torques_from(problems["example1_h"], theta0_deg=10.0),
    }


ALL = ["example2", "example1", "example1_h"]


def test_motions_are_the_paper_ones(motions):
    ex2 = motions["example2"]
    assert ex2.duration == 200.0
    assert np.allclose(ex2.follow.start.joint_angles, [-0.9399, 1.4066, -2.2316], atol=2e-4)
    assert motions["example1"].duration == 10.0
    assert np.degrees(motions["example1"].follow.start.theta0) == pytest.approx(10.0)
    assert np.allclose(motions["example1_h"].h_cm, [0.0, 0.0, 0.5])


@pytest.mark.parametrize("name", ALL)
def test_base_wrench_is_negligible(motions, name):
    result = motions[name]
    assert result.base_wrench_max < 1e-6 * float(np.max(result.max_abs_torque))


@pytest.mark.parametrize("name", ALL)
def test_rnea_agrees_with_reduced_form_of_eq3(motions, problems, name):
    result = motions[name]
    scale = float(np.max(result.max_abs_torque))
    assert result.reduced_form_difference < 1e-9 * scale
    # H is the reduced inertia: symmetric positive definite, and not the fixed-base block M_qq.
    model = space_model(problems[name].robot.model)
    k = result.trajectory.times.size // 2
    q, v = result.trajectory.configurations[k], result.trajectory.velocities[k]
    H, _ = reduced_dynamics(model, q, v)
    assert np.allclose(H, H.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(H) > 0)
    M = pin.crba(model, model.createData(), q)
    assert np.max(np.abs(np.triu(M)[6:, 6:] - np.triu(H))) > 1e-3 * np.max(np.abs(H))


@pytest.mark.parametrize("name", ALL)
def test_replay_stays_on_the_path(motions, name):
    replay = motions[name].replay
    assert replay.max_path_error < 1e-3
    assert replay.max_tracking_error < 1e-3  # and on time, not only on the line
    assert motions[name].path_error_max < 1e-8  # the plan itself


@pytest.mark.parametrize("name", ALL)
def test_momentum_drift_in_replay_and_plan(motions, name):
    result = motions[name]
    assert result.linear_momentum_scale > 1e-3 and result.angular_momentum_scale > 1e-3
    assert result.replay.linear_momentum_drift < 1e-8 * result.linear_momentum_scale
    assert result.replay.angular_momentum_drift < 1e-8 * result.angular_momentum_scale
    assert result.planned_linear_momentum_drift < 1e-8 * result.linear_momentum_scale
    assert result.planned_angular_momentum_drift < 1e-8 * result.angular_momentum_scale


@pytest.mark.parametrize("name", ALL)
def test_accelerations_are_the_time_derivative_of_the_eq8_rates(motions, problems, name):
    """q̈ and the base angular acceleration against a central difference of the rate function along the motion."""
    follower = problems[name].follower
    tr = motions[name].trajectory
    n = tr.joint_angles.shape[1]
    delta = 1e-4 * motions[name].duration
    q_scale = np.max(np.abs(tr.joint_accelerations))
    w_scale = np.max(np.abs(tr.accelerations[:, 3:6]))
    for k in np.linspace(5, tr.times.size - 6, 7).astype(int):
        t, q, quat = tr.times[k], tr.joint_angles[k], tr.quaternions[k]
        ydot = np.concatenate([tr.joint_rates[k], att.quaternion_rate(quat, tr.base_angular_velocity[k])])
        y = np.concatenate([q, quat])
        plus = rates_in_time(follower, t + delta, *np.split(y + delta * ydot, [n]))
        minus = rates_in_time(follower, t - delta, *np.split(y - delta * ydot, [n]))
        qddot = (plus[0] - minus[0]) / (2 * delta)
        wdot = (plus[1] - minus[1]) / (2 * delta)
        assert np.max(np.abs(qddot - tr.joint_accelerations[k])) < 1e-5 * q_scale
        assert np.max(np.abs(wdot - tr.accelerations[k, 3:6])) < 1e-5 * w_scale


@pytest.mark.parametrize("name", ["example2", "example1_h"])
def test_redundant_arm_route_matches_the_constraint_solve(motions, problems, name):
    """For redundant arms q̈ comes from rate_derivative and the base acceleration from momentum alone;
    on these square arms both must give the exact constrained acceleration."""
    problem, tr = problems[name], motions[name].trajectory
    model = space_model(problem.robot.model)
    data = model.createData()
    scale = np.max(np.abs(tr.accelerations))
    for k in np.linspace(3, tr.times.size - 4, 5).astype(int):
        qddot = rate_derivative(problem.follower, tr.times[k], tr.joint_angles[k], tr.quaternions[k])
        assert np.max(np.abs(qddot - tr.joint_accelerations[k])) < 1e-7 * scale
        a = constrained_acceleration(
            model,
            data,
            problem.robot.ee_frame_id,
            tr.configurations[k],
            tr.velocities[k],
            np.zeros(3),
            [],
            joint_accelerations=tr.joint_accelerations[k],
        )
        assert np.max(np.abs(a - tr.accelerations[k])) < 1e-9 * scale


@pytest.mark.parametrize("name", ALL)
def test_torque_power_is_the_rate_of_kinetic_energy(motions, problems, name):
    """No external force or base actuator: T(t) − T(0) = ∫ τ·q̇ dt (an energy check independent of RNEA)."""
    result = motions[name]
    model = space_model(problems[name].robot.model)
    data = model.createData()
    tr = result.trajectory
    energy = np.array([pin.computeKineticEnergy(model, data, q, v) for q, v in zip(tr.configurations, tr.velocities)])
    power = np.sum(result.torques * tr.joint_rates, axis=1)
    work = CubicSpline(tr.times, power).antiderivative()(tr.times)
    assert np.max(energy) > 0
    assert np.max(np.abs(work - (energy - energy[0]))) < 1e-5 * np.max(energy)


@pytest.mark.parametrize("name", ["example2", "example1"])
def test_rest_to_rest_torques_vanish_at_both_ends(motions, name):
    torques = motions[name].torques
    assert np.max(np.abs(torques[[0, -1]])) < 1e-9 * np.max(np.abs(torques))


def test_example2_torques_are_small_and_smooth(motions):
    """The paper (Fig. 10f): 'the required torques are small and smooth'. Small: well under 1 N m."""
    result = motions["example2"]
    assert np.max(result.max_abs_torque) < 1.0
    # Smooth: the torque splines on half the samples predict the others closely.
    t, tau = result.trajectory.times, result.torques
    coarse = CubicSpline(t[::2], tau[::2], axis=0)(t[1::2])
    assert np.max(np.abs(coarse - tau[1::2])) < 1e-3 * np.max(np.abs(tau))


def test_nonzero_momentum_follows_path_and_conserves_it(motions, problems):
    result = motions["example1_h"]
    assert result.follow.reached
    assert np.linalg.norm(result.trajectory.ee[-1, :2] - [-1.0, 1.5]) < 1e-8
    # The base spins at t = 0 although the arm is at rest: h_CM = D ω0 there.
    assert abs(result.trajectory.base_angular_velocity[0, 2]) > 1e-4
    model = space_model(problems["example1_h"].robot.model)
    data = model.createData()
    for q, v in zip(result.trajectory.configurations[::50], result.trajectory.velocities[::50]):
        h = pin.computeCentroidalMomentum(model, data, q, v)
        assert np.allclose(h.angular, [0.0, 0.0, 0.5], atol=1e-10)
        assert np.allclose(h.linear, 0.0, atol=1e-10)


def test_configuration_path_depends_on_timing_only_with_momentum():
    ends = {}
    for h in (0.0, 0.5):
        for duration in (10.0, 20.0):
            problem = problem_variant("example1", momentum=[0.0, 0.0, h], duration=duration)
            quat = problem.attitude(10.0)
            tr = plan_trajectory(problem.follower, problem.start_joint_angles(quat), quat, samples=101)
            assert np.linalg.norm(tr.ee[-1, :2] - [-1.0, 1.5]) < 1e-8
            ends[h, duration] = np.concatenate(
                [tr.joint_angles[-1], [np.unwrap([0.0, att.planar_angle(tr.quaternions[-1])])[-1]]]
            )
    assert np.max(np.abs(ends[0.0, 10.0] - ends[0.0, 20.0])) < 1e-7
    assert np.max(np.abs(ends[0.5, 10.0] - ends[0.5, 20.0])) > 1e-2


def test_motion_through_a_singularity_is_refused(example1):
    with pytest.raises(DynamicSingularityError, match="dynamic singularity at \\[0.725"):
        torques_from(example1, theta0_deg=150.0, samples=51)


def test_csv_has_the_whole_trajectory_and_refuses_to_overwrite(motions, tmp_path):
    from ffsr_pin.cli.output import write_text

    result = motions["example2"]
    path = write_text(tmp_path / "ex2.csv", result.write_csv, force=False)
    with path.open() as handle:
        rows = list(csv.reader(handle))
    header, body = rows[0], np.array(rows[1:], dtype=float)
    assert header[0] == "time_s" and header[-3:] == ["ee_x_m", "ee_y_m", "ee_z_m"]
    assert body.shape == (result.trajectory.times.size, 1 + 3 * 3 + 4 + 3 + 3 + 3)
    assert np.array_equal(body[:, header.index("tau2_Nm")], result.torques[:, 1])
    assert np.array_equal(body[:, header.index("n")], result.trajectory.quaternions[:, 3])
    with pytest.raises(InputValueError, match="--force"):
        write_text(path, result.write_csv, force=False)
    write_text(path, result.write_csv, force=True)
    assert list(csv.reader(path.open())) == rows


def test_plot_draws_the_torques(motions, tmp_path):
    from ffsr_pin.plots.dynamics import save_torque_figure, torque_figure

    result = motions["example1"]
    fig = torque_figure(result)
    lines = fig.axes[2].get_lines()
    assert np.array_equal(lines[0].get_ydata(), result.torques[:, 0])
    path = save_torque_figure(result, tmp_path / "t.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_torques_example2_json(capsys):
    status = main(["torques", str(ROOT / "configs/example2.yaml"), "--json", "--samples", "201"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    out = json.loads(captured.out)
    assert len(out["max_abs_torque"]) == 3 and 0.0 < max(out["max_abs_torque"]) < 1.0
    assert out["base_wrench_max"] < 1e-6 * max(out["max_abs_torque"])
    assert out["replay_max_error"] < 1e-3
    assert np.allclose(out["start"]["quaternion"], PAPER_INITIAL_ATTITUDE, atol=1e-4)
    assert len(out["trajectory"]["tau"]) == 201


def test_cli_torques_singular_motion_exits_2(capsys):
    status = main(["torques", str(ROOT / "configs/example1.yaml"), "--theta0", "150", "--json"])
    captured = capsys.readouterr()
    assert status == 2 and captured.out == ""
    assert "dynamic singularity" in captured.err and "--theta0" in captured.err
