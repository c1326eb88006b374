"""Inverse kinematics with the CM fixed: every branch, branch conditions, and out-of-reach errors."""

from __future__ import annotations

import numpy as np
import pytest

from ffsr_pin.errors import ConfigError, UnreachableError
from ffsr_pin.follow.ik.per_sample import BranchCondition, select_branch
from ffsr_pin.model import attitude as att


def test_example1_has_two_branches_and_the_papers_is_q2_positive(example1):
    quat = att.planar_quaternion(np.radians(10))
    solutions = example1.branches_at(quat)
    assert len(solutions) == 2
    assert sorted(np.sign([s.joint_angles[1] for s in solutions])) == [-1, 1]
    chosen = example1.start_joint_angles(quat)
    assert chosen[1] > 0
    ee = example1.follower.ee_inertial(chosen, quat)
    assert ee[:2] == pytest.approx([2.0, 0.0], abs=1e-9)


def test_example2_has_four_solutions_and_the_papers_branch(example2):
    """paper-facts.md: two postures × two labellings; the paper's branch at eps0 is ≈ [1.1266, −0.1515, −1.5631]."""
    quat = att.check_quaternion([0.2, 0.5, 0.3, -0.7874])
    solutions = example2.branches_at(quat)
    assert len(solutions) == 4
    chosen = example2.start_joint_angles(quat)
    assert chosen == pytest.approx([1.1266, -0.1515, -1.5631], abs=2e-4)
    # The relabelling (q1 + π, π − q2, −q3) of a solution is a solution too.
    for s in solutions:
        q1, q2, q3 = s.joint_angles
        twin = np.array([q1 + np.pi, np.pi - q2, -q3])
        assert any(
            np.allclose(np.mod(twin - o.joint_angles + np.pi, 2 * np.pi) - np.pi, 0, atol=1e-7) for o in solutions
        )


# Attitudes of Example 2 at which undamped-step Gauss-Newton (every step taken, even uphill) wandered at a
# residual of metres and found only 3 of the 4 solutions; the backtracking descent finds all 4.
WANDERING_ATTITUDES = [
    [-0.4499258036871752, -0.27613999097187897, -0.849070822143391, 0.019804432515124135],
    [0.8147155901873326, -0.32839755239375096, 0.3567422957415771, 0.31800705828099035],
    [-0.5299812688197458, -0.6171410039551029, 0.5792907430430557, 0.05175974267830641],
    [-0.6478637703435162, -0.6023830247556649, -0.0759555652247784, 0.4600412793151116],
    [-0.20121131828694033, -0.7974368984162519, -0.4481928265564707, 0.35033068472633305],
]


def test_every_example2_solution_is_found_where_gauss_newton_used_to_wander(example2):
    """Each point of Example 2 has its solutions in twin pairs, so 4, never 3; an independent solver (scipy's
    fsolve from 64 starts) finds none that the multi-start descent misses, and the batched IK picks the same branch."""
    from scipy.optimize import fsolve

    from ffsr_pin.follow.ik.start import batch_start_joint_angles

    mm = example2.follower.mm
    quats = np.array([att.check_quaternion(q) for q in WANDERING_ATTITUDES])
    starts = np.random.default_rng(3).uniform(-np.pi, np.pi, (64, 3))
    for quat in quats:
        solutions = [s.joint_angles for s in example2.branches_at(quat)]
        assert len(solutions) == 4
        target = att.rotation_matrix(quat).T @ example2.path.start
        for start in starts:
            q, _, ok, _ = fsolve(lambda q: mm.end_effector_position(q) - target, start, full_output=True)
            if ok == 1 and np.linalg.norm(mm.end_effector_position(q) - target) < 1e-9:
                assert any(np.max(np.abs(np.mod(q - s + np.pi, 2 * np.pi) - np.pi)) < 1e-6 for s in solutions)
    batched = batch_start_joint_angles(example2, quats)
    for quat, q in zip(quats, batched):
        assert q is not None and q == pytest.approx(example2.start_joint_angles(quat), abs=1e-9)


def _random_attitudes(problem, count: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    if problem.robot.planar:
        return np.array([att.planar_quaternion(t) for t in rng.uniform(-np.pi, np.pi, count)])
    quats = rng.normal(size=(count, 4))
    return quats / np.linalg.norm(quats, axis=1)[:, None]


@pytest.mark.parametrize("name, bound", [("example1", 2), ("example2", 4)])
def test_no_point_has_more_solutions_than_the_virtual_manipulator_allows(name, bound, request, monkeypatch):
    """The search stops once it has isolated_solution_bound solutions (2R planar: 2, 3R: 4). 200 starts without
    that stop find no more than the bound anywhere, and the stopping search finds the same solutions."""
    import ffsr_pin.follow.ik.per_sample as ik

    problem = request.getfixturevalue(name)
    mm = problem.follower.mm
    assert ik.isolated_solution_bound(problem.robot) == bound
    point = np.r_[problem.path.start, mm.end_effector_position(np.zeros(mm.dof))[2:3]][:3]
    targets = [att.rotation_matrix(q).T @ point for q in _random_attitudes(problem, 24, 9)]
    stopping = [ik.solve_ik(mm, t)[0] for t in targets]
    monkeypatch.setattr(ik, "isolated_solution_bound", lambda robot: None)
    counts = []
    for target, found in zip(targets, stopping):
        exhaustive = ik.solve_ik(mm, target, starts=200)[0]
        counts.append(len(exhaustive))
        assert len(exhaustive) <= bound
        assert len(found) == len(exhaustive)
        np.testing.assert_allclose([s.joint_angles for s in found], [s.joint_angles for s in exhaustive], atol=1e-9)
    assert max(counts) == bound  # the bound is reached somewhere, so the stop was exercised


def test_a_root_outside_tight_joint_limits_counts_and_the_search_stops_early(example2, root, monkeypatch):
    """Example 2 with joints limited to ±1.6 rad: roots outside the limits count towards the bound (they are
    roots of p(q) = target) but are not returned; the stopping search returns what 200 starts return, with
    fewer evaluations of p(q)."""
    import ffsr_pin.follow.ik.per_sample as ik
    from ffsr_pin.model.momentum import MomentumModel
    from ffsr_pin.model.robot import robot_from_urdf_text

    text = (
        (root / "robots" / "spatial_3dof.urdf")
        .read_text()
        .replace('lower="-100.0"', 'lower="-1.6"')
        .replace('upper="100.0"', 'upper="1.6"')
    )
    assert 'lower="-1.6' in text
    mm = MomentumModel(robot_from_urdf_text(text, "ee"))
    evaluations = [0]
    evaluate = mm.end_effector_position_and_jacobian

    def counted(q):
        evaluations[0] += 1
        return evaluate(q)

    monkeypatch.setattr(mm, "end_effector_position_and_jacobian", counted)
    targets = [att.rotation_matrix(q).T @ example2.path.start for q in _random_attitudes(example2, 16, 12)]
    stopping = [ik.solve_ik(mm, t)[0] for t in targets]
    stopping_evaluations = evaluations[0]
    monkeypatch.setattr(ik, "isolated_solution_bound", lambda robot: None)
    evaluations[0] = 0
    exhaustive = [ik.solve_ik(mm, t)[0] for t in targets]
    assert evaluations[0] > 1.2 * stopping_evaluations
    assert sum(len(found) for found in exhaustive) < 4 * len(targets)  # the limits removed some roots
    for found, reference in zip(stopping, exhaustive):
        assert len(found) == len(reference)
        np.testing.assert_allclose([s.joint_angles for s in found], [s.joint_angles for s in reference], atol=1e-9)


# A 3-joint tree (joint 3 rides on link 1 beside joint 2, the end-effector on link 2), random geometry, and a
# point with six roots: no single chain's map, so no bound of four.
TREE_LINKS = {
    "base": ("-0.0355 0.1391 -0.2820", 3),
    "l1": ("0.1580 -0.3227 0.3121", 1),
    "l2": ("-0.3234 -0.0856 -0.4519", 1),
    "l3": ("-0.5864 0.8315 0.4923", 20),
}  # CM [m], mass [kg]
TREE_JOINTS = [
    ("j1", "base", "l1", "-0.1205 -0.2611 -0.5681", "-0.3937 -0.0309 -0.0841"),  # origin [m], axis
    ("j2", "l1", "l2", "-0.0469 -0.5609 -0.0331", "-0.0387 1.2906 1.8667"),
    ("j3", "l1", "l3", "-0.0411 -0.2299 -0.0195", "-0.6076 -0.7424 -0.0587"),
]


def _tree_urdf() -> str:
    links = [
        f'<link name="{name}"><inertial><origin xyz="{cm}"/><mass value="{mass}"/>'
        '<inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        for name, (cm, mass) in TREE_LINKS.items()
    ]
    joints = [
        f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{origin}"/><axis xyz="{axis}"/><limit lower="-3.1416" upper="3.1416" effort="1" velocity="1"/></joint>'
        for name, parent, child, origin, axis in TREE_JOINTS
    ]
    ee = '<link name="ee"/><joint name="f" type="fixed"><parent link="l2"/><child link="ee"/><origin xyz="-0.8346 0.4849 -0.0831"/></joint>'
    return '<robot name="tree">' + "".join(links + joints) + ee + "</robot>"


TREE_TARGET = [-0.8272055278498412, -0.11867759585476467, 0.8865051494127265]


def test_a_branching_arm_has_no_bound_and_keeps_all_its_roots():
    import ffsr_pin.follow.ik.per_sample as ik
    from ffsr_pin.model.momentum import MomentumModel
    from ffsr_pin.model.robot import robot_from_urdf_text

    robot = robot_from_urdf_text(_tree_urdf(), "ee", planar=False)
    assert not robot.serial_arm and ik.isolated_solution_bound(robot) is None
    solutions, _ = ik.solve_ik(MomentumModel(robot), np.array(TREE_TARGET))
    assert len(solutions) == 6


def test_a_serial_arm_is_recognised(example1, example2):
    assert example1.robot.serial_arm and example2.robot.serial_arm


@pytest.mark.parametrize("name", ["example1", "example2"])
def test_the_batched_search_stops_at_the_bound_with_the_same_branches(name, request, monkeypatch):
    import ffsr_pin.follow.ik.batched as batched_ik
    import ffsr_pin.follow.ik.start as ik_start

    problem = request.getfixturevalue(name)
    quats = np.vstack(
        [
            _random_attitudes(problem, 160, 4),
            [att.check_quaternion(q) for q in WANDERING_ATTITUDES] if name == "example2" else np.empty((0, 4)),
        ]
    )
    stopping, reasons = ik_start.batch_start_joint_angles(problem, quats, with_reasons=True)
    monkeypatch.setattr(batched_ik, "isolated_solution_bound", lambda robot: None)
    exhaustive, exhaustive_reasons = ik_start.batch_start_joint_angles(problem, quats, with_reasons=True)
    assert reasons == exhaustive_reasons and sum(q is not None for q in stopping) > len(quats) // 4
    for q, reference in zip(stopping, exhaustive):
        assert (q is None) == (reference is None)
        if q is not None:
            np.testing.assert_allclose(q, reference, atol=1e-9)


def test_sign_of_S_in_alone_does_not_pick_one_solution(example2):
    """At the paper's initial attitude two solutions have q3 < 0 and S_in < 0; the +u condition separates them."""
    quat = att.check_quaternion([0.0431, -0.3657, -0.3598, -0.8573])
    solutions = example2.branches_at(quat)
    negative = [
        s for s in solutions if s.joint_angles[2] < 0 and example2.follower.mm.measure("in_plane", s.joint_angles) < 0
    ]
    assert len(negative) == 2
    assert example2.start_joint_angles(quat) == pytest.approx([-0.9399, 1.4067, -2.2317], abs=2e-4)


def test_out_of_reach_says_by_how_much(example1):
    import dataclasses

    from ffsr_pin.problem import Problem

    config = dataclasses.replace(
        example1.config, path=dataclasses.replace(example1.config.path, points=[[3.5, 0.0], example1.config.path.end])
    )
    with pytest.raises(ConfigError) as refused:  # the path is refused when the problem is built ...
        Problem.from_config(config)
    far = Problem.from_config(config, check_reach=False)
    with pytest.raises(UnreachableError) as error:  # ... and the IK at A, asked anyway, says the same distance
        far.start_joint_angles(att.planar_quaternion(0.0))
    # Reach is a + b + c = 3.181 m, so (3.5, 0) is 0.319 m out.
    assert "out of reach by 0.319" in str(error.value) and "out of reach by 0.319" in str(refused.value)


def test_branch_conditions_are_parsed_safely():
    assert BranchCondition.parse("q2 > 0", 2).holds(np.array([0.0, 0.5]))
    assert not BranchCondition.parse("cos(q2) + cos(q2 + q3) > 0", 3).holds(np.array([0.0, 3.0, 0.0]))
    for bad in ("__import__('os')", "q9 > 0", "q2 +", "q2"):
        with pytest.raises(ConfigError, match="initial.branch"):
            BranchCondition.parse(bad, 3)


def test_a_condition_holds_on_every_row_at_once_as_on_each_row():
    """holds_at (the batched IK's) gives holds (one row at a time) on every row, for each kind of node."""
    rows = np.random.default_rng(4).uniform(-4, 4, (200, 3))
    rows[:3] = [[0.0, 0.0, 0.0], [np.pi, -np.pi, 1e300], [-1.0, 1.0, -0.0]]
    for text in (
        "q3 < 0",
        "cos(q2) + cos(q2 + q3) > 0",
        "-1 < q1 <= q2 < 2",
        "q1 > 0 and not q2 > 0 or abs(q3) < 1",
        "not (q1 / q2 > 1)",
        "q1 ** 2 + tan(q2) >= sin(q3) * pi",
        "q3 * 9**9**9 > 0",
        "q1 != q2",
    ):
        condition = BranchCondition.parse(text, 3)
        assert condition.holds_at(rows).tolist() == [condition.holds(row) for row in rows], text


def test_select_branch_explains_no_match(example1):
    quat = att.planar_quaternion(0.0)
    with pytest.raises(UnreachableError, match="no inverse-kinematics branch satisfies q2 > 5"):
        select_branch(example1.branches_at(quat), [BranchCondition.parse("q2 > 5", 2)], "path.start")
