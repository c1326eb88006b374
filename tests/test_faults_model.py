"""Faults of issue 24 in the model, the reach, the follower's budget, the branch conditions and ``plan:``.

Each test failed before its fix. Every case is a user error: one clear message naming the file, key, link or
joint, never a traceback or a silent difference.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_bad_input import EXAMPLE1, EXAMPLE2, config_file, fails_cleanly, robot_config, two_link_urdf

from ffsr_pin.errors import RobotError
from ffsr_pin.model.robot import robot_from_urdf_text


def refused(text: str, *expected: str) -> str:
    with pytest.raises(RobotError) as caught:
        robot_from_urdf_text(text, "tip")
    message = str(caught.value)
    assert "\n" not in message
    for part in expected:
        assert part in message, message
    return message


# -- 1. the URDF's numbers are read as urdfdom reads them ---------------------------------------------------


@pytest.mark.parametrize("mass", ["4_0", "٤٠", "４０", " 40 ", "40\n"])
def test_a_number_urdfdom_reads_as_zero_is_refused(mass):
    refused(two_link_urdf(mass=mass), "'l1'", "<mass>", "ASCII")


@pytest.mark.parametrize("xyz", ["1_0 0 0", "1 0 ٠", "1,0,0"])
def test_an_origin_urdfdom_cannot_read_is_refused(xyz):
    text = two_link_urdf().replace('<origin xyz="1 0 0"/><axis', f'<origin xyz="{xyz}"/><axis')
    refused(text, "joint 'j2'", "<origin>")


def test_character_references_load_what_the_check_read():
    """lxml and urdfdom's TinyXML both resolve ``&#52;&#48;`` to 40: the check and the model agree on it."""
    robot = robot_from_urdf_text(two_link_urdf(mass="&#52;&#48;"), "tip")
    assert robot.model.inertias[2].mass == pytest.approx(40.0)


def test_what_pinocchio_loaded_is_compared_with_what_was_read():
    from ffsr_pin.model.urdf_check import check_loaded, check_urdf_text

    read = check_urdf_text(two_link_urdf(mass=2.0), "a.urdf")
    other = robot_from_urdf_text(two_link_urdf(mass=1.0), "tip").model
    with pytest.raises(RobotError, match="joint 'j1'.*link 'l1'.*mass 1 kg, not the 2 kg"):
        check_loaded(read, other, "a.urdf")
    moved = robot_from_urdf_text(
        two_link_urdf().replace('<origin xyz="1 0 0"/><axis', '<origin xyz="2 0 0"/><axis'), "tip"
    ).model
    with pytest.raises(RobotError, match="joint 'j2' was loaded by Pinocchio at"):
        check_loaded(check_urdf_text(two_link_urdf(), "a.urdf"), moved, "a.urdf")
    check_loaded(read, robot_from_urdf_text(two_link_urdf(mass=2.0), "tip").model, "a.urdf")


# -- 2. absurd magnitudes ---------------------------------------------------------------------------------


def test_an_absurd_mass_is_refused():
    refused(two_link_urdf(mass="1e308"), "'l1'", "1e308", "±1e+09 kg")


def test_an_absurd_inertia_is_refused():
    refused(two_link_urdf(ixx="1e300"), "'l1'", "ixx='1e300'", "kg m²")


def test_an_absurd_origin_is_refused():
    text = two_link_urdf().replace('<origin xyz="1 0 0"/><axis', '<origin xyz="1e200 0 0"/><axis')
    refused(text, "joint 'j2'", "1e200", "±10000 m")


# -- 3. joints that are not a tree ------------------------------------------------------------------------


def test_a_link_with_two_parent_joints_is_not_a_tree():
    text = two_link_urdf().replace(
        "</robot>",
        '<joint name="j3" type="revolute"><parent link="base"/><child link="l2"/><axis xyz="0 0 1"/>'
        '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint></robot>',
    )
    refused(text, "not form a tree", "link 'l2'", "'j2'", "'j3'")


def test_a_cycle_of_joints_is_not_a_tree():
    text = two_link_urdf().replace('<parent link="base"/><child link="l1"/>', '<parent link="l2"/><child link="l1"/>')
    refused(text, "not form a tree", "link 'l1'")


def test_a_loop_through_the_cli_is_one_line(capsys, tmp_path):
    text = two_link_urdf().replace('<parent link="base"/><child link="l1"/>', '<parent link="l2"/><child link="l1"/>')
    fails_cleanly(capsys, ["info", str(robot_config(tmp_path, text))], "not form a tree")


# -- 6. branch conditions are evaluated on floats, with bounded operations --------------------------------


def run_ffsr(*args, timeout: float = 60, memory: int = 2 * 2**30) -> tuple[int, str]:
    """``ffsr args`` in a child process with a memory limit, killed (and failed) when it outlasts ``timeout``."""
    import os
    import resource
    import subprocess
    import sys

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (memory, memory))

    process = subprocess.Popen(
        [sys.executable, "-m", "ffsr_pin", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        preexec_fn=limit,
        start_new_session=True,
        env=dict(os.environ),
    )
    try:
        _, err = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, 9)
        process.communicate()
        pytest.fail(f"ffsr {' '.join(map(str, args))} did not finish within {timeout} s")
    return process.returncode, err.decode()


def test_a_power_tower_in_a_branch_condition_ends(tmp_path):
    """9**9**9**9 is +inf in float64, at once (as a Python int it never ends)."""
    config = config_file(tmp_path, EXAMPLE1, initial__branch=["9**9**9**9 > 0", "q2 > 0"])
    status, err = run_ffsr("follow", config, "--json")
    assert status == 0, err


@pytest.mark.parametrize(
    "condition, expected",
    [
        ("'a' * 10**10 > q1", "not a number"),
        ("q2 > 'a'", "not a number"),
    ],
)
def test_a_hostile_branch_condition_ends_with_one_line(tmp_path, condition, expected):
    config = config_file(tmp_path, EXAMPLE1, initial__branch=condition)
    status, err = run_ffsr("follow", config)
    assert status == 2 and "Traceback" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and expected in lines[0] and str(config) in lines[0], err


def test_a_branch_condition_divides_with_float_semantics():
    from ffsr_pin.follow.ik.per_sample import BranchCondition

    assert BranchCondition.parse("1 / (q1 - q1) > 0", 2).holds(np.array([0.5, 1.0]))  # +inf
    assert not BranchCondition.parse("0 / (q1 - q1) > 0", 2).holds(np.array([0.5, 1.0]))  # nan
    assert BranchCondition.parse("not q1 > 1 and q2 ** 2 < 2", 2).holds(np.array([0.5, 1.0]))


# -- 4. the reach is checked between the points of a path, not at samples -------------------------------


def _polyline_through_the_hole() -> list[list[float]]:
    """400 chords of a circle of radius 1.9 m (each 0.6 m from the CM at its nearest) and one short segment, between
    points 137 and 138, that passes 0.49 m from the CM: inside the hole of a reach of 0.5…2 m for 0.2 m only,
    less than the 0.72 m between 2001 samples of the 1440-m path."""
    a = np.arctan2(0.85, 1.7)
    before = [[1.9 * np.cos(-a - 2.5 * k), 1.9 * np.sin(-a - 2.5 * k)] for k in range(136, -1, -1)]
    after = [[1.9 * np.cos(a + 2.5 * k), 1.9 * np.sin(a + 2.5 * k)] for k in range(263)]
    return before + [[0.49, -0.4], [0.49, 0.2]] + after


def test_a_polyline_that_dips_through_the_hole_between_samples_is_refused():
    from ffsr_pin.errors import OutOfReachError
    from ffsr_pin.model.reach import Reach, check_path_in_reach
    from ffsr_pin.paths import Polyline

    points = _polyline_through_the_hole()
    names = [f"path.points[{i}]" for i in range(len(points))]
    with pytest.raises(OutOfReachError, match=r"between path.points\[137\] and path.points\[138\].*0.49, 0.0\]"):
        check_path_in_reach(Polyline(points), Reach(0.5, 2.0), names)


def test_a_curve_is_checked_between_its_samples():
    """A spline through the hole is refused naming its span; an arc that runs 1 mm inside the shell is accepted
    (its refinement ends)."""
    from ffsr_pin.errors import OutOfReachError
    from ffsr_pin.model.reach import Reach, check_path_in_reach
    from ffsr_pin.paths import Arc, Spline

    reach = Reach(0.5, 2.0)
    along = [[1.999 * np.cos(t), 1.999 * np.sin(t)] for t in (-1.0, 0.2, 1.0)]
    check_path_in_reach(Arc(along), reach, ["a", "b", "c"])
    spline = Spline(_polyline_through_the_hole())
    with pytest.raises(OutOfReachError, match="the spline leaves the arm's reach between"):
        check_path_in_reach(spline, reach, [f"path.points[{i}]" for i in range(401)])


def test_the_sampled_shell_lies_inside_the_reach_and_settles_only_what_it_holds(example1, example2):
    """The sampled radii's shell lies inside the polished reach; a point between the two is accepted (by the
    polished reach), and one beyond the reach is refused with the polished radii, as before the shortcut."""
    from ffsr_pin.errors import OutOfReachError
    from ffsr_pin.model.reach import arm_reach, check_path_in_arm_reach, sampled_reach
    from ffsr_pin.paths import Line

    for problem in (example1, example2):
        mm = problem.follower.mm
        inner, outer = sampled_reach(mm), arm_reach(mm)
        assert outer.inner <= inner.inner < inner.outer <= outer.outer
        assert inner.outer < outer.outer - 1e-4  # the samples miss the farthest point: the fallback is exercised
        start = np.asarray(problem.path.start, dtype=float)
        unit = start / np.linalg.norm(start)
        between = Line(0.5 * (inner.outer + outer.outer) * unit, 0.5 * (inner.inner + inner.outer) * unit)
        check_path_in_arm_reach(between, mm, ["A", "B"])
        beyond = Line((outer.outer + 0.01) * unit, 0.5 * (inner.inner + inner.outer) * unit)
        with pytest.raises(OutOfReachError, match=f"the arm's reach of {outer.inner:.4g}…{outer.outer:.4g} m"):
            check_path_in_arm_reach(beyond, mm, ["A", "B"])


def test_a_path_inside_the_sampled_shell_loads_no_optimiser():
    """Example 2's problem is built, its reach checked, without scipy.optimize (about 0.4 s of imports)."""
    import subprocess
    import sys

    code = (
        "import sys; from ffsr_pin.config import load_config; from ffsr_pin.problem import Problem; "
        f"Problem.from_config(load_config({str(EXAMPLE2)!r})); print('scipy.optimize' in sys.modules)"
    )
    done = subprocess.run([sys.executable, "-W", "ignore", "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "False"


# -- 5. the follower's budget grows with the path's spans ------------------------------------------------


def _polyline_problem(tmp_path, count: int):
    from ffsr_pin.config import load_config
    from ffsr_pin.problem import Problem

    t = np.linspace(0.0, 1.0, count)
    points = (np.array([2.0, 0.0]) + t[:, None] * np.array([-3.0, 1.5])).tolist()
    config = config_file(tmp_path, EXAMPLE1, path={"type": "polyline", "points": points, "duration": 10.0})
    return Problem.from_config(load_config(config))


def test_a_path_of_many_spans_gets_a_budget_for_each(tmp_path, monkeypatch):
    """With a base budget of 2000 evaluations (50 000 in use) the 120 spans of this polyline need more than it:
    the budget grows by EVALUATIONS_PER_SPAN per span, so it is reached."""
    from ffsr_pin.follow import budgets

    problem = _polyline_problem(tmp_path, 121)
    monkeypatch.setattr(budgets, "MAX_EVALUATIONS", 2000)
    result = problem.follow_from_attitude(problem.attitude(10.0))
    assert result.reached, result.stop_reason


def test_a_path_out_of_budget_says_so_rather_than_a_singularity(tmp_path, monkeypatch):
    from ffsr_pin.errors import IntegrationStalled
    from ffsr_pin.follow import budgets

    problem = _polyline_problem(tmp_path, 121)
    monkeypatch.setattr(budgets, "MAX_EVALUATIONS", 2000)
    monkeypatch.setattr(budgets, "EVALUATIONS_PER_SPAN", 0)
    with pytest.raises(IntegrationStalled) as caught:
        problem.follow_from_attitude(problem.attitude(10.0))
    message = str(caught.value)
    assert "120 spans" in message and "waypoints" in message and "singularity" not in message, message


def test_the_engine_scales_its_step_budget_with_the_spans(tmp_path, monkeypatch):
    from ffsr_pin.follow import budgets
    from ffsr_pin.follow.engine.integrator import BatchFollower

    problem = _polyline_problem(tmp_path, 121)
    monkeypatch.setattr(budgets, "MAX_EVALUATIONS", 2000)
    engine = BatchFollower(problem.follower)
    assert engine.max_steps == (2000 + budgets.EVALUATIONS_PER_SPAN * 119) // 6


def test_both_followers_name_an_exhausted_budget_as_such(tmp_path, monkeypatch):
    """Out of budget while still advancing along a path of many spans: stop reason ``budget`` for the batched
    engine and for the per-sample classification alike, not ``stalled`` (which reads as creeping towards a DS)."""
    from ffsr_pin.analysis.classify import classify, classify_chunk, scan_problem
    from ffsr_pin.follow import budgets

    monkeypatch.setattr(budgets, "MAX_EVALUATIONS", 300)
    monkeypatch.setattr(budgets, "EVALUATIONS_PER_SPAN", 0)
    problem = scan_problem(_polyline_problem(tmp_path, 121))
    quaternion = problem.attitude(10.0)
    assert classify(problem, quaternion).stop_reason == "budget"
    assert classify_chunk(problem, quaternion[None, :])[0].stop_reason == "budget"


# -- 7. plan: settings are bounded, and a long plan asks for --yes ----------------------------------------


@pytest.mark.parametrize(
    "key, value, expected",
    [
        ("samples", 10**12, "plan.samples"),
        ("edge_samples", 10**15, "plan.edge_samples"),
        ("starts", 10**13, "plan.starts"),
        ("evaluations", 10**9, "plan.evaluations"),
    ],
)
def test_plan_settings_are_bounded(tmp_path, key, value, expected):
    config = config_file(tmp_path, EXAMPLE2, **{f"plan__{key}": value})
    status, err = run_ffsr("plan", config, timeout=90)
    lines = err.strip().splitlines()
    assert status == 2 and "Traceback" not in err and len(lines) == 1, err
    assert expected in lines[0] and str(config) in lines[0] and "at most" in lines[0], err


def test_the_plan_grid_is_bounded_by_memory(monkeypatch, tmp_path):
    from ffsr_pin import bounds
    from ffsr_pin.config import load_config
    from ffsr_pin.errors import ConfigError

    monkeypatch.setattr(bounds, "memory_for_results", lambda: 4_000 * 1_000)  # room for 1000 results
    config = config_file(
        tmp_path, EXAMPLE2, plan__q1=[0.1 * i for i in range(40)], plan__q2=[0.1 * i for i in range(30)]
    )
    with pytest.raises(ConfigError, match=r"plan.q1 × plan.q2 grid of 1200 is too many.*give at most 1000"):
        load_config(config)


def test_a_plan_estimated_longer_than_ten_minutes_needs_yes(tmp_path):
    """100 starts × 100 000 steps of the robust start's search: days, refused at once with the estimate."""
    config = config_file(tmp_path, EXAMPLE2, plan__starts=100, plan__evaluations=100_000)
    status, err = run_ffsr("plan", config, timeout=90)
    lines = err.strip().splitlines()
    assert status == 2 and "Traceback" not in err and len(lines) == 1, err
    assert "would take about" in lines[0] and "--yes" in lines[0] and "plan.starts" in lines[0], err
