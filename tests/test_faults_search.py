"""Faults of a hostile review of ``ffsr search``, ``ffsr reorient`` / ``ffsr mission`` (their time budget) and
``ffsr info --urdf``: each case is one clear line with exit status 2 (or a bounded answer), never a traceback, an
internal error or a run that does not end.
"""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from test_bad_input import fails_cleanly

from tests.faults_support import EXAMPLE1

REPO = EXAMPLE1.parents[1]


def _config(tmp_path, source=EXAMPLE1, name: str = "c.yaml", **sections) -> str:
    """``source`` with whole sections replaced (``momentum=[0, 0, 0.5]``), its robot's URDF made absolute."""
    data = yaml.safe_load(source.read_text())
    if "robot" in data and "urdf" in data["robot"]:
        data["robot"]["urdf"] = str((source.parent / data["robot"]["urdf"]).resolve())
    for key, value in sections.items():
        if isinstance(value, dict) and isinstance(data.get(key), dict):
            data[key].update(value)
        else:
            data[key] = value
    target = tmp_path / name
    target.write_text(yaml.safe_dump(data, sort_keys=False))
    return str(target)


# -- ffsr search ------------------------------------------------------------------------------------------------


def test_a_pose_task_is_refused_before_the_workers_start(capsys):
    # was: each worker's initializer raised, printed its traceback, and the parent said "internal error: BrokenProcessPool"
    fails_cleanly(
        capsys,
        [
            "search",
            str(REPO / "configs/ur5_spacecraft_pose.yaml"),
            "--evaluations",
            "4",
            "--workers",
            "0",
            "--no-progress",
        ],
        "ur5_spacecraft_pose.yaml",
        "path.orientation",
        "remove it",
    )


def test_damped_least_squares_are_refused_with_the_key(capsys, tmp_path):
    config = _config(tmp_path, singularity={"damping": 0.1})
    fails_cleanly(
        capsys,
        ["search", config, "--evaluations", "4", "--workers", "0", "--no-progress"],
        "singularity.damping 0.1",
        "set it to 0",
    )


# -- ffsr reorient / mission: the manoeuvre's duration under h_CM ≠ 0 ---------------------------------------------


@pytest.mark.parametrize("flags", [["--duration", "1e12"], ["--max-rate", "1e-12"], ["--max-torque", "1e-12"]])
def test_a_manoeuvre_that_spins_the_base_for_ever_is_refused_up_front(capsys, tmp_path, flags):
    # was: with h_CM ≠ 0, solve_ivp integrated eq (9) over 1e13 s (3e9 turns of the base) and never ended, past the
    # search's 240 s budget
    config = _config(tmp_path, momentum=[0.0, 0.0, 0.5])
    fails_cleanly(
        capsys,
        ["reorient", config, "--to-theta0", "60", "--no-progress", *flags],
        "too long under h_CM",
        "turns",
        "--duration",
    )


def test_an_accurate_integration_has_a_bounded_cost(example1, monkeypatch):
    from ffsr_pin.errors import ManoeuvreNotFound
    from ffsr_pin.manoeuvre import attitude
    from ffsr_pin.manoeuvre.trajectory import JointTrajectory

    q = example1.start_joint_angles(example1.attitude(None, None))
    joints = JointTrajectory.make(q, q + 0.5, np.zeros((q.size, 2)), 10.0)
    monkeypatch.setattr(attitude, "ATTITUDE_EVALUATIONS", 20)
    with pytest.raises(ManoeuvreNotFound, match="needed more than 20 evaluations"):
        attitude.integrate_attitude(
            example1.follower, joints, np.array([0.0, 0.0, 0.0, 1.0]), np.array([0.0, 0.0, 0.5])
        )


@pytest.fixture(scope="module")
def study1():
    import ffsr_pin

    return ffsr_pin.load(EXAMPLE1)


@pytest.mark.parametrize("duration", [1e3, 1e12])
def test_a_slow_reorientation_then_the_path_replays_on_the_path(study1, duration):
    # was: one torque spline across the join overshot the slow phase's torques a hundredfold (replay 0.46 m off the
    # path at 1000 s, 3.7 m at 1e4 s), and the path phase integrated at t ≈ 1e6 s or more never ended or failed
    # ("Required step size is less than spacing between numbers")
    mission = study1.mission(from_theta0_deg=150.0, to_theta0_deg=10.0, duration=duration, samples=201)
    assert mission.join_time == pytest.approx(duration)
    assert mission.replay.max_path_error <= 1e-3  # [m], the bound of a 10 s mission (test_mission.py)
    assert mission.replay.angular_momentum_drift <= 1e-9 * mission.angular_momentum_scale


def test_a_replay_has_a_bounded_cost(study1, monkeypatch):
    from ffsr_pin.dynamics import forward
    from ffsr_pin.errors import FfsrError

    monkeypatch.setattr(forward, "REPLAY_EVALUATIONS", 10)
    with pytest.raises(FfsrError, match="more than 10 ABA evaluations"):
        study1.torques(samples=51)


def test_the_table_says_none_where_nothing_was_followed(capsys):
    # was "min |augmented| nan, margin +nan": the table printed the NaN that the JSON turns into null
    from ffsr_pin.cli import main

    assert (
        main(
            ["search", str(EXAMPLE1), "--population", "10000", "--evaluations", "1", "--workers", "1", "--no-progress"]
        )
        == 0
    )
    table = capsys.readouterr().out
    assert "not admissible (out_of_reach), min |augmented| none, margin none" in table and "nan" not in table


# -- the flags that name the samples or the outputs -----------------------------------------------------------------


def test_mission_names_the_samples_the_user_gave(capsys):
    # was "--samples 800000 is too many ... give at most 631898" for --samples 400000 (two phases of 400000 each)
    message = fails_cleanly(
        capsys,
        ["mission", str(EXAMPLE1), "--from-theta0", "150", "--samples", str(10**9)],
        f"--samples {10**9} is too many",
    )
    from ffsr_pin.bounds import TORQUE_BYTES_PER_SAMPLE, memory_for_results

    most = int(message.rsplit("give at most ", 1)[1])
    assert most == memory_for_results() // (2 * TORQUE_BYTES_PER_SAMPLE)  # samples per phase: both phases fit


def test_the_api_mission_names_the_samples_the_user_gave(study1):
    from ffsr_pin.errors import FfsrError

    with pytest.raises(FfsrError, match=f"samples {10**9} is too many"):
        study1.mission(from_theta0_deg=150.0, samples=10**9)


@pytest.mark.parametrize("source", [EXAMPLE1, REPO / "robots/planar_2dof.urdf"])
def test_info_refuses_force_without_urdf(capsys, source):
    # was: accepted and ignored (every other command refuses a --force that overwrites nothing)
    fails_cleanly(capsys, ["info", str(source), "--force"], "--force is not used without --urdf")
