"""Real arms on a spacecraft base: redundant (wide S) integrations, postures, joint limits, plan fallback."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ffsr_pin.analysis.classify import classify, scan_problem
from ffsr_pin.config import RedundancyConfig, load_config
from ffsr_pin.model import attitude as att
from ffsr_pin.problem import Problem


@pytest.fixture(scope="module")
def ur5(root):
    return Problem.from_config(load_config(root / "configs" / "ur5_spacecraft.yaml"))


@pytest.fixture(scope="module")
def panda(root):
    return Problem.from_config(load_config(root / "configs" / "panda_spacecraft.yaml"))


def test_wide_S_run_into_a_singularity_stops_instead_of_creeping(ur5):
    """With minimum-norm rates the manipulability can fall towards 0 only asymptotically; the follower stops
    when it is down to 1 % of its start value and says where (this start used to run for ever)."""
    quat = att.check_quaternion([-0.72731, 0.33704, -0.59771, 0.01270])
    result = ur5.follow_from_attitude(quat)
    assert result.stop_reason == "singularity" and not result.reached
    assert 0.1 < result.stop_fraction < 0.5
    start_w = result.measures[0]
    assert result.measures[-1] <= 0.0101 * start_w
    assert result.min_abs_measure > 0.0  # a wide S never crosses zero: report the smallest value reached
    assert result.path_error_max < 1e-6


def test_start_inside_the_margin_is_classified_at_once(ur5):
    fast = scan_problem(ur5.config)
    quat = att.check_quaternion([-0.72731, 0.33704, -0.59771, 0.01270])
    q0 = fast.start_joint_angles(quat)
    wide = dataclasses.replace(fast.config, singularity=dataclasses.replace(fast.config.singularity, margin=10.0))
    strict = scan_problem(wide)
    sample = classify(strict, quat)
    assert sample.stop_reason == "margin" and sample.stop_fraction == 0.0 and not sample.admissible
    assert sample.min_abs_measure == pytest.approx(strict.follower.measure(q0), rel=1e-9)


def test_posture_picks_the_nearest_solution_and_limits_are_respected(panda):
    quat = panda.attitude()
    solutions = panda.branches_at(quat)
    lower = panda.robot.model.lowerPositionLimit[7:]
    upper = panda.robot.model.upperPositionLimit[7:]
    assert len(solutions) > 1
    for s in solutions:
        assert np.all(s.joint_angles >= lower - 1e-9) and np.all(s.joint_angles <= upper + 1e-9)
    target = solutions[-1].joint_angles + 0.05
    config = dataclasses.replace(
        panda.config,
        initial=dataclasses.replace(panda.config.initial, q=list(target)),
        redundancy=RedundancyConfig(start="first"),
    )  # the multi-start search's nearest
    posed = dataclasses.replace(panda, config=config)
    chosen = posed.start_joint_angles(quat)
    others = [np.linalg.norm(s.joint_angles - target) for s in posed.branches_at(quat, posture=target)]
    assert np.linalg.norm(chosen - target) == pytest.approx(min(others))


def test_plan_says_the_tangency_method_does_not_apply_and_recommends_a_start(ur5):
    from ffsr_pin.config import PlanConfig
    from ffsr_pin.planners.spatial import plan_spatial

    quick = PlanConfig(samples=24, starts=1, evaluations=8)
    problem = dataclasses.replace(ur5, config=dataclasses.replace(ur5.config, plan=quick))
    plan = plan_spatial(problem).to_json()
    assert plan["method"] == "scan and optimisation" and "6 joints" in plan["note"]
    assert plan["solutions"] == []
    best = plan["recommended"]
    assert best["admissible"] and best["min_abs_measure"] >= ur5.config.singularity.margin


@pytest.mark.parametrize("name", ["ur5_spacecraft", "panda_spacecraft", "ur5_spacecraft_pose"])
def test_every_command_runs_on_the_mounted_arms(name, root, tmp_path, capsys):
    """info, follow, scan, torques and viz --html end to end on each arm-on-a-spacecraft configuration."""
    import json

    from ffsr_pin.cli import main

    config = str(root / "configs" / f"{name}.yaml")
    assert main(["info", config, "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["dof"] in (6, 7) and not info["planar"]
    assert main(["follow", config, "--json"]) == 0
    follow = json.loads(capsys.readouterr().out)
    assert follow["reached"] and follow["path_error_max"] < 1e-6
    assert main(["scan", config, "--samples", "8", "--no-progress", "--json"]) == 0
    scan = json.loads(capsys.readouterr().out)
    assert scan["samples"] == 8 and len(scan["results"]) == 8
    assert main(["torques", config, "--json", "--samples", "201", "--no-trajectory"]) == 0
    torques = json.loads(capsys.readouterr().out)
    assert len(torques["max_abs_torque"]) == info["dof"]
    assert torques["base_wrench_max"] < 1e-6 * max(torques["max_abs_torque"])
    assert torques["replay_max_error"] < 1e-3
    page = tmp_path / f"{name}.html"
    assert main(["viz", config, "--html", str(page)]) == 0
    capsys.readouterr()
    assert page.stat().st_size > 1_000_000  # the arm's meshes are embedded: the page is self-contained


def test_a_motion_beyond_the_joint_limits_is_not_admissible(panda):
    """Without a posture the Panda's first IK solution (``redundancy.start: first``, minimum-norm rates) carries
    joint 1 past its limit along the path."""
    no_posture = dataclasses.replace(
        panda.config,
        initial=dataclasses.replace(panda.config.initial, q=None),
        redundancy=RedundancyConfig(start="first", null_space="none"),
    )
    problem = Problem.from_config(no_posture)
    result = problem.follow_from_attitude(problem.attitude())
    assert result.reached and result.joint_limit_violation > 0.1 and not result.admissible
    posed = panda.follow_from_attitude(panda.attitude())  # configs/panda_spacecraft.yaml: the ready posture
    assert posed.admissible and posed.joint_limit_violation == 0.0
