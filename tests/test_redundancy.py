"""Redundancy resolution of a redundant arm: the ``redundancy:`` section, the start on the self-motion manifold
(follow/ik/redundant.py) and the null-space climb along the path (follow/nullspace.py)."""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest
import yaml

from ffsr_pin.analysis.classify import classify, classify_chunk, scan_problem, start_states
from ffsr_pin.config import RedundancyConfig, load_config
from ffsr_pin.dynamics import joint_torques
from ffsr_pin.follow.ik import redundant
from ffsr_pin.follow.nullspace import NullSpaceClimb, gradient_configurations, log_gradient
from ffsr_pin.model.so3 import so3_grid
from ffsr_pin.problem import Problem


def with_redundancy(config, **keys):
    return dataclasses.replace(config, redundancy=dataclasses.replace(config.redundancy, **keys))


@pytest.fixture(scope="module")
def ur5_config(root):
    return load_config(root / "configs" / "ur5_spacecraft.yaml")


@pytest.fixture(scope="module")
def ur5(ur5_config):
    return Problem.from_config(ur5_config)


@pytest.fixture(scope="module")
def ur5_plain(ur5_config):
    """The UR5 as before the section: the multi-start search's first solution, minimum-norm rates."""
    return Problem.from_config(with_redundancy(ur5_config, start="first", null_space="none"))


# -- the section --------------------------------------------------------------------------------------------


def test_defaults_climb_for_a_redundant_arm_and_change_nothing_for_a_square_one(ur5, root):
    assert ur5.config.redundancy == RedundancyConfig("max_measure", "climb", 0.5)
    assert redundant.applies(ur5) and ur5.follower.climb == NullSpaceClimb(0.5)
    example2 = Problem.from_config(load_config(root / "configs" / "example2.yaml"))
    assert not redundant.is_redundant(example2) and example2.follower.climb is None


@pytest.mark.parametrize(
    "section, message",
    [
        ({"start": "best"}, "redundancy.start 'best' is unknown; choose one of max_measure, nearest, first"),
        ({"null_space": "up"}, "redundancy.null_space 'up' is unknown; choose one of climb, none"),
        ({"gain": 0}, "redundancy.gain must be > 0"),
        ({"gain": "fast"}, "redundancy.gain must be a number"),
        ({"climb": True}, "unknown key redundancy.climb; known keys of 'redundancy': gain, null_space, start"),
        ({"start": "nearest"}, "redundancy.start nearest needs initial.q"),
    ],
)
def test_a_bad_section_is_one_line_and_exit_2(section, message, root, tmp_path, capsys):
    from ffsr_pin.cli import main

    bad = tmp_path / "bad.yaml"
    data = yaml.safe_load((root / "configs" / "ur5_spacecraft.yaml").read_text())
    data["redundancy"] = section
    bad.write_text(yaml.safe_dump(data))
    assert main(["follow", str(bad)]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "Traceback" not in captured.err
    assert captured.err.count("\n") == 1 and message in captured.err and str(bad) in captured.err


def test_the_console_script_refuses_a_bad_section_in_one_line(root, tmp_path):
    data = yaml.safe_load((root / "configs" / "ur5_spacecraft.yaml").read_text())
    data["redundancy"] = {"start": "best"}
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(data))
    run = subprocess.run(
        [sys.executable, "-m", "ffsr_pin", "scan", str(bad)], capture_output=True, text=True, timeout=120
    )
    assert run.returncode == 2 and run.stdout == "" and run.stderr.count("\n") == 1
    assert "redundancy.start 'best' is unknown" in run.stderr


# -- the null-space term ----------------------------------------------------------------------------------


def test_the_climb_term_is_in_the_null_space_bounded_and_raises_the_measure(ur5):
    """At random postures: S q̇_N = 0 (the end-effector does not move), |q̇_N| < β |q̇_T|, and the measure grows
    along q̇_N, by a central difference of the measure (independent of the climb's forward differences)."""
    follower, climb = ur5.follower, ur5.follower.climb
    rng = np.random.default_rng(3)
    for q in rng.uniform(-np.pi, np.pi, size=(6, 6)):
        terms = follower.mm.terms(q)
        S = terms.generalized_jacobian
        measures = [
            follower.measure_object.value(follower.mm, p, follower.mm.terms(p))
            for p in gradient_configurations(q[None])
        ]
        r_qdot = rng.normal(size=6)
        term = climb.scaled_rates(S[None], np.array([2.0]), r_qdot[None], log_gradient(np.array(measures), 1))[0]
        assert np.linalg.norm(S @ term) < 1e-12 * np.linalg.norm(term)
        assert 0.0 < np.linalg.norm(term) < climb.gain * np.linalg.norm(r_qdot)
        step = 1e-5 * term / np.linalg.norm(term)
        rise = follower.measure(q + step) - follower.measure(q - step)
        assert rise > 0.0


def test_climb_follows_the_path_and_conserves_momentum(ur5, ur5_plain):
    quat = ur5.attitude()
    q0 = ur5_plain.start_joint_angles(quat)
    climbed, plain = ur5.follower.follow(q0, quat), ur5_plain.follower.follow(q0, quat)
    assert climbed.reached and climbed.path_error_max < 1e-6 and climbed.momentum_drift < 1e-9
    assert np.max(np.abs(climbed.end.joint_angles - plain.end.joint_angles)) > 0.05  # the self-motion moved
    assert climbed.min_abs_measure > plain.min_abs_measure


def test_torques_with_climb_replay_by_forward_dynamics(ur5, ur5_plain):
    """The torques come from the climbed q(t) (its own q̈): the ABA replay of them stays on the path, and momentum
    is conserved to 1e-9 of its scale."""
    quat = ur5.attitude()
    q0 = ur5_plain.start_joint_angles(quat)  # the first solution, where the climb has a way to go
    climbed = joint_torques(ur5.follower, q0, quat, samples=201)
    plain = joint_torques(ur5_plain.follower, q0, quat, samples=201)
    # The arm is at rest at both ends of the quintic law, so q̈ and the torques vanish there (q̈ is taken one-sided at
    # the rest points: a central difference across one gave 1.5e-5 N m, and the replay drifted by 1 µm).
    assert np.max(np.abs(climbed.torques[[0, -1]])) <= 1e-7 * np.max(
        np.abs(climbed.torques)
    )  # 5e-9 measured, 6e-4 before
    assert climbed.replay.max_path_error < 1e-8 and climbed.path_error_max < 1e-6
    assert climbed.planned_angular_momentum_drift < 1e-9 * climbed.angular_momentum_scale
    assert climbed.planned_linear_momentum_drift < 1e-9 * climbed.linear_momentum_scale
    assert np.max(np.abs(climbed.torques - plain.torques)) > 0.05 * np.max(np.abs(plain.torques))


# -- the start on the self-motion manifold ------------------------------------------------------------------


def test_max_measure_start_is_on_target_and_beats_the_first_solution(ur5, ur5_plain):
    quats = so3_grid(32)
    batched, _ = start_states(scan_problem(ur5), quats)
    first, _ = start_states(scan_problem(ur5_plain), quats)
    reachable = [k for k, q in enumerate(batched) if q is not None]
    assert len(reachable) > 5 and reachable == [k for k, q in enumerate(first) if q is not None]
    targets = redundant.base_targets(ur5, quats[reachable])
    better = []
    for i, k in enumerate(reachable):
        position = ur5.follower.mm.end_effector_position(batched[k])
        assert np.linalg.norm(position - targets[i]) < 1e-9
        better.append(ur5.follower.measure(batched[k]) / ur5.follower.measure(first[k]))
    # A local climb: another part of the manifold may hold a higher maximum, which the first solution can land on.
    assert np.median(better) > 1.2 and np.mean(np.array(better) >= 1.0) > 0.8
    k = reachable[0]  # the per-sample start is the batched one
    assert np.allclose(ur5.start_joint_angles(quats[k]), batched[k], atol=1e-9)


def test_nearest_start_is_nearer_than_the_multi_start_choice(ur5_config):
    posture = [0.3, -1.2, 1.5, -1.0, -1.5, 0.2]
    config = dataclasses.replace(ur5_config, initial=dataclasses.replace(ur5_config.initial, q=posture))
    nearest = Problem.from_config(with_redundancy(config, start="nearest"))
    first = Problem.from_config(with_redundancy(config, start="first"))
    quat = nearest.attitude()
    q_near, q_first = nearest.start_joint_angles(quat), first.start_joint_angles(quat)
    assert np.linalg.norm(q_near - posture) <= np.linalg.norm(q_first - posture) + 1e-9


# -- the engine against the follower ------------------------------------------------------------------------


def test_engine_and_follower_classify_alike_with_climb(ur5_config):
    """64 reachable UR5 attitudes at S0 = 0.03: the batched engine and the per-sample follower agree, but for a
    start whose smallest measure (the accurate follower's, followed through the margin) lies within 1 % of S0."""
    raised = dataclasses.replace(ur5_config, singularity=dataclasses.replace(ur5_config.singularity, margin=0.03))
    problem = scan_problem(raised)
    accurate = Problem.from_config(raised)
    quats = so3_grid(256)
    joints, _ = start_states(problem, quats)
    quats = quats[[k for k, q in enumerate(joints) if q is not None][:64]]
    batched = classify_chunk(problem, quats)
    assert len(quats) == 64 and 0 < sum(s.admissible for s in batched) < 64
    for b, quat in zip(batched, quats):
        a = classify(problem, quat)
        if a.admissible != b.admissible:  # a near miss: followed through the margin (a sample stopped there has
            # min |measure| = S0 by construction), the accurate follower's smallest measure is within 1 % of S0
            through = classify(accurate, quat, stop_at_margin=False)
            assert abs(through.min_abs_measure - 0.03) < 3e-4, (a, b, through)
        elif a.stop_reason == b.stop_reason == "reached":
            assert a.min_abs_measure == pytest.approx(b.min_abs_measure, rel=1e-3)


# -- campaigns ------------------------------------------------------------------------------------------------


def test_a_campaign_axis_varies_the_redundancy(root, tmp_path):
    from ffsr_pin.campaign import load_campaign

    campaign = tmp_path / "campaign.yaml"
    campaign.write_text(
        yaml.safe_dump(
            {
                "configuration": str(root / "configs" / "ur5_spacecraft.yaml"),
                "samples": 8,
                "axes": {"redundancy.start": ["max_measure", "first"], "redundancy.null_space": ["climb", "none"]},
            }
        )
    )
    cases = load_campaign(campaign).cases
    chosen = [(c.config().redundancy.start, c.config().redundancy.null_space) for c in cases]
    assert chosen == [("max_measure", "climb"), ("max_measure", "none"), ("first", "climb"), ("first", "none")]
    assert len({c.key for c in cases}) == 4 and cases[3].name == "redundancy.start=first, redundancy.null_space=none"
    problem = Problem.from_config(cases[3].config(), urdf_text=cases[3].urdf_text)
    assert problem.follower.climb is None and not redundant.applies(problem)


def test_a_start_beyond_the_shoulders_reach_is_one_clear_line(root, capsys):
    from ffsr_pin.cli import main

    assert main(["follow", str(root / "configs" / "ur5_spacecraft.yaml"), "--quat", "1", "0", "0", "0"]) == 2
    err = capsys.readouterr().err
    assert (
        err.count("\n") == 1
        and "out of reach at this attitude" in err
        and "beyond the arm's reach from its shoulder" in err
    )


def test_the_xarm7_follows_its_arc_with_the_climb(root):
    problem = Problem.from_config(load_config(root / "configs" / "xarm7_spacecraft.yaml"))
    assert problem.robot.dof == 7 and type(problem.path).__name__ == "Arc" and problem.follower.climb is not None
    result = problem.follow_from_attitude(problem.attitude())
    assert result.admissible and result.path_error_max < 1e-6 and result.momentum_drift < 1e-9
    assert result.min_abs_measure > 5 * problem.config.singularity.margin
