"""Issue 31's faults of reorient and mission, one test per cause; each failed on the tree before its fix.

- a mission under momentum ended its reorientation at rest while the path starts moving (its replay 0.47 m off);
- a verdict said ADMISSIBLE while the run's own replay left the path (``--duration 1e-6``: 1.56 m);
- a reorientation that met a loose tolerance ended 4.7 mm off the path start, and a tight tolerance failed;
- the default target could be an inadmissible start; ``--max-rate 1e-300`` implied an unbounded duration;
- a start outside a cone was told to set ``--to-…``; a cone near the target was blamed on h_CM = 0.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

import ffsr_pin
from ffsr_pin.cli import main

PAPER_START = [0.2, 0.5, 0.3, -0.7874]
"""Example 2's attitude from which the path meets the DS (eps0, n0 of the paper)."""


def run(capsys, *argv) -> tuple[int, str, str]:
    try:
        status = main(list(argv))
    except SystemExit as exit_:
        status = exit_.code
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def one_line_error(capsys, *argv) -> str:
    status, out, err = run(capsys, *argv, "--no-progress")
    lines = err.strip().splitlines()
    assert status == 2 and out == "" and len(lines) == 1 and lines[0].startswith("ffsr: error:"), err
    return lines[0]


def variant(root, name: str, **changes) -> dict:
    """configs/``name`` with top-level keys replaced, loadable from anywhere (its URDF made absolute)."""
    raw = yaml.safe_load((root / "configs" / name).read_text())
    raw["robot"]["urdf"] = str((root / "configs" / raw["robot"]["urdf"]).resolve())
    raw.update(changes)
    return raw


def written(tmp_path, raw: dict) -> str:
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(raw))
    return str(path)


# -- the mission under momentum: the reorientation ends in the path's start state, rates included ---------------


@pytest.fixture(scope="module")
def spinning_mission(root):
    study = ffsr_pin.load(variant(root, "example1.yaml", momentum=[0.0, 0.0, 5.0]))
    return study.mission(from_theta0_deg=150.0, to_theta0_deg=300.0)


def test_under_momentum_the_path_starts_moving_and_the_reorientation_ends_so(spinning_mission):
    # was: the reorientation ended at rest (q̇ = q̈ = 0) while the path starts with the joint rates that hold the
    # end-effector at A as the base keeps turning; the mission's own ABA replay ended 0.47 m off the path
    path_start = spinning_mission.path.trajectory
    assert np.max(np.abs(path_start.joint_rates[0])) > 1e-3  # the path does start moving: the test means something
    jumps = spinning_mission.jumps
    rate_scale = float(np.max(np.abs(spinning_mission.trajectory.joint_rates)))
    torque_scale = float(np.max(np.abs(spinning_mission.torques)))
    assert jumps.q <= 1e-9 and jumps.attitude_deg <= 1e-9
    assert jumps.qdot <= 1e-9 * rate_scale
    assert jumps.tau <= 1e-7 * torque_scale
    # the joined timeline has no jump either: its neighbours of the join differ by one step's worth
    k = spinning_mission.reorient.trajectory.times.size - 1
    steps = np.abs(np.diff(spinning_mission.torques[k - 2 : k + 3], axis=0))
    assert np.max(steps) <= 0.05 * torque_scale


def test_under_momentum_the_mission_replay_follows_the_path(spinning_mission):
    replay = spinning_mission.replay
    assert replay.max_path_error <= 1e-3  # [m]
    assert replay.angular_momentum_drift <= 1e-8 * spinning_mission.angular_momentum_scale
    assert spinning_mission.admissible and spinning_mission.to_json()["admissible"]


# -- no verdict contradicts the run's own replay -------------------------------------------------------------------


def test_a_mission_whose_replay_leaves_the_path_is_not_admissible(capsys, root, tmp_path):
    # was: `mission --duration 1e-6` printed ADMISSIBLE with 1e16 N m and a replay 1.56 m off the path. The URDF's
    # <limit effort velocity> now refuse that manoeuvre before its replay, so the arm here declares none (0: not
    # bounded, ffsr_pin.model.actuators), and the replay is what judges it.
    urdf = (
        (root / "robots/planar_2dof.urdf")
        .read_text()
        .replace('effort="1000.0" velocity="100.0"', 'effort="0" velocity="0"')
    )
    (tmp_path / "free.urdf").write_text(urdf)
    config = yaml.safe_load((root / "configs/example1.yaml").read_text())
    config["robot"]["urdf"] = str(tmp_path / "free.urdf")
    (tmp_path / "free.yaml").write_text(yaml.safe_dump(config))
    status, out, _ = run(
        capsys,
        "mission",
        str(tmp_path / "free.yaml"),
        "--from-theta0",
        "150",
        "--to-theta0",
        "355.7031",  # the plan's recommended start (given: no plan to wait for)
        "--duration",
        "1e-6",
        "--samples",
        "401",
        "--json",
        "--no-progress",
    )
    assert status == 0
    payload = json.loads(out)
    assert payload["path"]["admissible"]  # the path alone is admissible ...
    assert payload["replay_max_error"] > payload["replay_tolerance"] == 1e-3  # ... but the replay does not fly it
    assert payload["admissible"] is False


def test_a_torques_run_whose_replay_leaves_the_path_is_not_admissible(example1):
    from ffsr_pin.dynamics import joint_torques

    result = joint_torques(example1.follower, *_start(example1), samples=51)
    assert result.admissible and result.to_json(trajectory=False)["admissible"]
    result.replay.max_path_error = 2e-3  # [m]: what a replay that leaves the path reports
    assert not result.admissible and result.to_json(trajectory=False)["admissible"] is False


def _start(problem):
    quaternion = problem.attitude(None, None)
    return problem.start_joint_angles(quaternion), quaternion


# -- reorientation: the end state is the path's start, and the tolerance never makes the search worse ---------------


def test_a_loose_tolerance_still_ends_on_the_path_start(root):
    # was: the search stopped 0.27° off the configuration's own initial attitude, within the default 1°, with the
    # joints at the IK of the *target*: the end-effector 4.7 mm from A, refused by the path follower ("joint angles")
    study = ffsr_pin.load(root / "configs/example2.yaml")
    target = study.problem.attitude(None, None)
    result = study.reorient(from_quaternion=PAPER_START, to_quaternion=target, samples=51)
    assert result.attitude_error_deg <= result.tolerance_deg
    start = study.problem.path.position(0.0)
    assert np.linalg.norm(result.end_ee - start) <= 1e-6  # [m]
    assert result.then.reached


def test_a_tight_tolerance_does_not_make_the_search_worse(root):
    # was: --tolerance-deg 1e-6 failed ("ends 0.000641° off") while the default tolerance ends 1e-8° off
    study = ffsr_pin.load(root / "configs/example1.yaml")
    result = study.reorient(from_theta0_deg=150.0, to_theta0_deg=10.0, tolerance_deg=1e-6, samples=51)
    assert result.attitude_error_deg <= 1e-6


def test_the_default_target_is_refused_when_no_start_is_admissible(capsys, root, tmp_path):
    # was: with S0 = −80 on Example 2 the plan's recommended start is marked inadmissible, and reorient flew a
    # 200 s manoeuvre to it anyway
    raw = variant(root, "example2.yaml")
    raw["singularity"]["margin"] = -80.0
    line = one_line_error(capsys, "reorient", written(tmp_path, raw), "--from-quat", *map(str, PAPER_START))
    assert "no admissible start exists" in line and "80" in line and "--to-quat" in line


def test_a_rate_bound_that_implies_an_endless_manoeuvre_is_refused(capsys, root):
    # was: --max-rate 1e-300 passed the flag's range and asked for a manoeuvre of 1e301 s
    line = one_line_error(
        capsys,
        "reorient",
        str(root / "configs/example1.yaml"),
        "--from-theta0",
        "150",
        "--to-theta0",
        "10",
        "--max-rate",
        "1e-300",
    )
    assert "beyond the longest duration" in line and "--max-rate" in line


# -- messages that name the cause ----------------------------------------------------------------------------------


def _cone(root, centre_deg: float, within_deg: float) -> dict:
    c = np.radians(centre_deg)
    pointing = [
        {
            "name": "antenna",
            "body_axis": [1, 0],
            "toward": [float(np.cos(c)), float(np.sin(c))],
            "within_deg": within_deg,
        }
    ]
    return variant(root, "example1.yaml", pointing=pointing)


def test_a_start_outside_a_cone_is_told_to_set_the_start(capsys, root, tmp_path):
    # was: "... set it with --to-theta0 DEG or --to-quat ...", the flags of the target
    config = written(tmp_path, _cone(root, 135.0, 35.0))
    line = one_line_error(capsys, "reorient", config, "--from-theta0", "60", "--to-theta0", "120")
    assert "start attitude" in line and "--from-theta0" in line and "--to-theta0" not in line
    line = one_line_error(capsys, "reorient", config, "--from-theta0", "150", "--to-theta0", "60")
    assert "target attitude" in line and "--to-theta0" in line


def test_a_target_near_a_cone_edge_is_not_blamed_on_momentum(root):
    # was: with h_CM = 0 and a target 0.1° inside the cone's edge, "a manoeuvre of 10 s is too long under
    # h_CM = [0, 0, 0] ... give a shorter duration": a polish step of 1e7 rad (the held cone margin, collinear with
    # the attitude error) could not be integrated, and that stopped the search
    study = ffsr_pin.load(_cone(root, 135.0, 20.0))
    result = study.reorient(from_theta0_deg=150.0, to_theta0_deg=115.1, samples=51)
    assert result.attitude_error_deg <= result.tolerance_deg
    assert result.pointing[0].min_margin_deg >= 0.0


def test_a_costly_integration_without_momentum_does_not_name_it(example1, monkeypatch):
    from ffsr_pin.errors import ManoeuvreNotFound
    from ffsr_pin.manoeuvre import attitude
    from ffsr_pin.manoeuvre.trajectory import JointTrajectory

    q = example1.start_joint_angles(example1.attitude(None, None))
    joints = JointTrajectory.make(q, q + 0.5, np.zeros((q.size, 2)), 10.0)
    monkeypatch.setattr(attitude, "ATTITUDE_EVALUATIONS", 20)
    with pytest.raises(ManoeuvreNotFound) as raised:
        attitude.integrate_attitude(example1.follower, joints, np.array([0.0, 0.0, 0.0, 1.0]), np.zeros(3))
    assert "needed more than 20 evaluations" in str(raised.value) and "h_CM" not in str(raised.value)


# -- what a manoeuvre costs (issue 30: `effort`) ---------------------------------------------------------------------


def test_the_effort_is_the_integral_of_the_rates_and_torques(root):
    from ffsr_pin.manoeuvre.motion import sample_motion

    study = ffsr_pin.load(root / "configs/example1.yaml")
    result = study.reorient(from_theta0_deg=150.0, to_theta0_deg=10.0, samples=201)
    effort = result.to_json()["effort"]
    # independently: the joint polynomial's rates and a finer RNEA sampling of the same manoeuvre
    times = np.linspace(0.0, result.duration, 20001)
    travel = np.sum(np.trapezoid(np.abs(result.joints.velocity(times)), times, axis=0))
    assert effort["joint_travel_rad"] == pytest.approx(travel, rel=1e-3)
    assert effort["joint_travel_rad"] >= np.sum(np.abs(result.end_q - result.from_q))
    fine, torques, _, _ = sample_motion(
        study.problem.follower, result.joints, result.from_quaternion, result.h_cm, 2001
    )
    assert effort["torque_squared_integral"] == pytest.approx(
        np.sum(np.trapezoid(torques**2, fine.times, axis=0)), rel=1e-3
    )


def test_a_manoeuvre_sampled_on_two_processes_is_the_one_sampled_on_one(example2, monkeypatch, request):
    """sample_motion's later half in a forked child (two cores): the same trajectory, torques, wrench and drift,
    bit for bit, as the whole in this process; the child was forked and sent its share (this process computed
    only its own)."""
    from test_call_beside import ran_in_a_fresh_process

    if ran_in_a_fresh_process(request):  # threads run here (an earlier test's): the fork is tested where none do
        return
    import ffsr_pin.manoeuvre.motion as motion
    import ffsr_pin.processes
    from ffsr_pin.manoeuvre.trajectory import JointTrajectory

    q = example2.start_joint_angles(example2.attitude(None, None))
    joints = JointTrajectory.make(q, q + np.array([0.6, -0.4, 0.3]), np.zeros((q.size, 2)), 10.0)
    start, h_cm = np.array([0.0, 0.0, 0.0, 1.0]), np.array([0.0, 0.02, -0.01])
    made: list = []
    original, states = ffsr_pin.processes.CallBeside, motion._states_and_forces
    here: list[int] = []

    def recorded(*call, **options):
        made.append(original(*call, **options))
        return made[-1]

    def counted(*args, **options):
        here.append(args[2].shape[0])  # the rows computed in this process (the child's count stays there)
        return states(*args, **options)

    monkeypatch.setattr(ffsr_pin.processes, "CallBeside", recorded)
    monkeypatch.setattr(motion, "_states_and_forces", counted)
    samples = motion.SPLIT_SAMPLES + 1
    outcomes = []
    for cores in (1, 2):
        monkeypatch.setattr(ffsr_pin.processes, "available_cores", lambda cores=cores: cores)
        outcomes.append(motion.sample_motion(example2.follower, joints, start, h_cm, samples))
    assert [m.forked for m in made] == [True] and here == [samples, samples // 2]
    (one, torques_one, wrench_one, drift_one), (two, torques_two, wrench_two, drift_two) = outcomes
    for name in (
        "times",
        "quaternions",
        "base_angular_velocity",
        "ee",
        "configurations",
        "velocities",
        "accelerations",
    ):
        assert np.array_equal(getattr(one, name), getattr(two, name)), name
    assert np.array_equal(torques_one, torques_two)
    assert (wrench_one, drift_one) == (wrench_two, drift_two) and drift_one > 0.0
