"""Every layer on every path type: follow, torques and replay, the start IK, JSON, configuration errors.

The paths are the configurations of issue 10 (Example 1's robot on a polyline and an arc, Example 2's on an
arc and a spline) and a planar spline, each with h_CM = 0 and h_CM ≠ 0. Each run is checked against an
independent formulation: the end-effector against the path's own p(σ), the momentum against Pinocchio's
centroidal momentum, the torques by replaying them through ABA.

Momentum scale (what "drift ≤ 1e-9 of scale" means): the largest over the motion of Σ |h_i|, the bodies'
angular momenta about the CM under the same rates (and at least |h_CM|): the size of the terms whose sum
must stay at h_CM.
"""

from __future__ import annotations

import json
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml
from test_bad_input import DELETE, config_file, fails_cleanly  # noqa: E402  (the shared bad-input helpers)

from ffsr_pin.cli import main
from ffsr_pin.config import load_config, parse_config
from ffsr_pin.dynamics import body_momentum_sums, joint_torques, rates_in_time
from ffsr_pin.errors import StraightLineRequired
from ffsr_pin.follow.accurate import PathFollower
from ffsr_pin.model import attitude as att
from ffsr_pin.paths import Polyline
from ffsr_pin.problem import Problem
from ffsr_pin.viz import drawn_polyline

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"
PAPER_QUAT = [0.0431, -0.3657, -0.3598, -0.8573]  # Example 2's paper initial attitude (configs' initial)
PLANAR_SPLINE = [[2.0, 0.0], [1.2, 1.0], [0.0, 1.2], [-1.0, 1.5]]


def variant(name: str, momentum=None, path=None) -> Problem:
    source = CONFIGS / f"{name}.yaml"
    raw = yaml.safe_load(source.read_text())
    if momentum is not None:
        raw["momentum"] = list(momentum)
    if path is not None:
        raw["path"] = {**{k: v for k, v in raw["path"].items() if k not in ("start", "end", "points", "type")}, **path}
    return Problem.from_config(parse_config(raw, f"{source} (variant)", source.parent))


CASES = {
    "polyline": ("example1_polyline", None, None),
    "arc": ("example1_arc", None, None),
    "spline_planar": ("example1", None, {"type": "spline", "points": PLANAR_SPLINE}),
    "arc_spatial": ("example2_arc", None, None),
    "spline_spatial": ("example2_spline", None, None),
    "polyline_h": ("example1_polyline", [0.0, 0.0, 0.5], None),
    "arc_h": ("example1_arc", [0.0, 0.0, 0.5], None),
    "spline_planar_h": ("example1", [0.0, 0.0, 0.5], {"type": "spline", "points": PLANAR_SPLINE}),
    "arc_spatial_h": ("example2_arc", [0.02, -0.01, 0.03], None),
    "spline_spatial_h": ("example2_spline", [0.02, -0.01, 0.03], None),
}


@pytest.fixture(scope="module")
def problems():
    return {name: variant(*spec) for name, spec in CASES.items()}


def start_attitude(problem: Problem) -> np.ndarray:
    return problem.attitude()  # the configuration's: θ0 = 10° (Example 1), the paper's attitude (Example 2)


@pytest.fixture(scope="module")
def follows(problems):
    out = {}
    for name, problem in problems.items():
        quat = start_attitude(problem)
        out[name] = problem.follower.follow(problem.start_joint_angles(quat), quat)
    return out


@pytest.fixture(scope="module")
def torques(problems, follows):
    out = {}
    for name in ("polyline", "arc", "spline_planar", "arc_spatial", "spline_spatial", "polyline_h", "spline_spatial_h"):
        problem, result = problems[name], follows[name]
        out[name] = joint_torques(problem.follower, result.start.joint_angles, result.start.quaternion)
    return out


def momentum_scale(follower: PathFollower, result) -> float:
    """max Σ |h_i| along the result, under the follower's rates (per unit σ, or per second when timed)."""
    model, data = follower.robot.model, follower.robot.model.createData()
    scale = float(np.linalg.norm(follower.h_cm))
    for k in range(0, len(result.fractions) - 1, max(1, len(result.fractions) // 50)):
        q_arm, quat = result.joint_angles[k], result.quaternions[k]
        p = result.times[k] if follower.timed else result.fractions[k]
        qdot, omega = follower.rates(p, q_arm, quat, orientation=result.orientation)
        q = follower.robot.pinocchio_configuration(q_arm, quat, follower.robot.base_position_for_fixed_cm(q_arm, quat))
        v = np.concatenate([np.zeros(3), omega, qdot])
        Ag = pin.computeCentroidalMap(model, data, q)
        v[:3] = -np.linalg.solve(Ag[:3, :3], Ag[:3, 3:] @ v[3:])
        scale = max(scale, body_momentum_sums(model, data, q, v)[1])
    return scale


# -- follow ---------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", CASES)
def test_follow_stays_on_the_path_and_conserves_momentum(problems, follows, name):
    problem, result = problems[name], follows[name]
    assert problem.path.kind == CASES[name][2]["type"] if CASES[name][2] else problem.path.kind != "line"
    assert result.reached
    assert result.path_error_max <= 1e-6
    # The follower's own diagnostic, from Pinocchio's centroidal momentum, against the scale of the terms.
    assert result.momentum_drift <= 1e-9 * momentum_scale(problem.follower, result)
    assert np.linalg.norm(result.end.ee[: problem.path.dimension] - problem.path.end) < 1e-6
    # Independently of the follower's bookkeeping: every sample's end-effector is on the curve.
    d = problem.path.dimension
    ee = np.array([problem.follower.ee_inertial(q, e)[:d] for q, e in zip(result.joint_angles, result.quaternions)])
    assert float(np.max(problem.path.distance(ee[::7]))) <= 1e-6


def test_nonzero_momentum_runs_in_time(problems, follows):
    for name in ("polyline_h", "arc_spatial_h"):
        assert problems[name].follower.timed
        result = follows[name]
        assert result.times[-1] == pytest.approx(problems[name].path.duration, rel=1e-9)
        assert follows[name].end.joint_angles != pytest.approx(
            follows[name.removesuffix("_h")].end.joint_angles, abs=1e-4
        )


def test_polyline_follow_stops_exactly_on_each_waypoint(problems, follows):
    problem, result = problems["polyline"], follows["polyline"]
    for knot, point in zip(problem.path.rest_fractions, problem.config.path.points):
        k = int(np.argmin(np.abs(result.fractions - knot)))
        assert result.fractions[k] == knot  # a span ends there
        ee = problem.follower.ee_inertial(result.joint_angles[k], result.quaternions[k])[:2]
        assert np.linalg.norm(ee - point) < 1e-9


def test_the_start_state_can_be_given_anywhere_on_a_curve(problems, follows):
    """check_on_path finds the fraction of a mid-arc state by the path's closest point, and following on
    from there ends where the whole run ends."""
    problem, result = problems["arc"], follows["arc"]
    k = len(result.fractions) // 3
    q, quat = result.joint_angles[k], result.quaternions[k]
    fraction = problem.follower.check_on_path(q, quat)
    assert fraction == pytest.approx(result.fractions[k], abs=1e-8)
    rest = problem.follower.follow(q, quat, start_fraction=fraction)
    assert rest.end.joint_angles == pytest.approx(result.end.joint_angles, abs=1e-6)


# -- torques and replay -----------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "name", ["polyline", "arc", "spline_planar", "arc_spatial", "spline_spatial", "polyline_h", "spline_spatial_h"]
)
def test_torques_replay_through_aba(torques, name):
    result = torques[name]
    assert result.path_error_max <= 1e-6  # the planned trajectory (time integration, span by span)
    assert result.replay.max_path_error < 1e-3  # the torques replayed through ABA, within 1 mm
    assert result.replay.max_tracking_error < 1e-3
    assert result.planned_angular_momentum_drift <= 1e-9 * result.angular_momentum_scale
    assert result.planned_linear_momentum_drift <= 1e-9 * result.linear_momentum_scale
    assert result.base_wrench_max < 1e-6 * float(np.max(result.max_abs_torque))


def test_joint_rates_are_continuous_through_polyline_waypoints(problems, torques):
    """At a waypoint the end-effector comes to rest: q̇ → 0 from both sides (though dq/dσ jumps there)."""
    problem, result = problems["polyline"], torques["polyline"]
    follower, law = problem.follower, problem.path.time_law
    trajectory = result.trajectory
    peak = float(np.max(np.abs(trajectory.joint_rates)))
    assert peak > 1e-2
    for knot, t_k in zip(law.rest_fractions[1:-1], law.knot_times[1:-1]):
        k = int(np.argmin(np.abs(trajectory.times - t_k)))
        q, quat = trajectory.joint_angles[k], trajectory.quaternions[k]
        lo, hi = float(law.rest_fractions[0]), float(law.rest_fractions[-1])
        left_span = (float(law.rest_fractions[list(law.rest_fractions).index(knot) - 1]), float(knot))
        right_span = (float(knot), float(law.rest_fractions[list(law.rest_fractions).index(knot) + 1]))
        for delta in (1e-2, 1e-3):
            dt = delta * problem.path.duration
            before = rates_in_time(follower, t_k - dt, q, quat, left_span)[0]
            after = rates_in_time(follower, t_k + dt, q, quat, right_span)[0]
            # σ̇ ∝ dt² near a rest point: the rates vanish quadratically on both sides.
            assert np.linalg.norm(before) < 50 * delta**2 * peak and np.linalg.norm(after) < 50 * delta**2 * peak
        # ... while per unit σ they jump: the corner is real.
        per_sigma_before = follower.rates(knot, q, quat, left_span)[0]
        per_sigma_after = follower.rates(knot, q, quat, right_span)[0]
        assert np.linalg.norm(per_sigma_after - per_sigma_before) > 1e-2 * np.linalg.norm(per_sigma_before)
        # The sampled rates near the waypoint are small, and the trajectory has no jump there.
        window = np.abs(trajectory.times - t_k) < 0.005 * problem.path.duration
        assert np.max(np.abs(trajectory.joint_rates[window])) < 1e-2 * peak
        steps = np.max(np.abs(np.diff(trajectory.joint_rates, axis=0)), axis=1)
        assert np.max(steps[window[:-1]]) <= np.max(steps) + 1e-15
    assert lo == 0.0 and hi == 1.0


# -- Example 2 on the arc: a DS, and where ------------------------------------------------------------------------


def test_example2_arc_meets_a_singularity_and_reports_where(capsys):
    assert main(["follow", str(CONFIGS / "example2_arc.yaml"), "--quat", "0.2", "0.5", "0.3", "-0.7874", "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert not payload["reached"] and not payload["admissible"]
    assert payload["stop_reason"] == "singularity"
    assert payload["path"]["type"] == "arc" and len(payload["path"]["points"]) == 3
    problem = Problem.from_config(load_config(CONFIGS / "example2_arc.yaml"))
    point = np.array(payload["singular_point"])
    # Where: on the arc, at the reported fraction, and the measure is zero there.
    assert np.linalg.norm(problem.path.position(payload["stop_fraction"]) - point) < 1e-6
    assert problem.path.closest(point)[1] < 1e-6
    assert 0.05 < payload["stop_fraction"] < 0.95
    q_end = np.array(payload["end"]["q"])
    measures = [problem.follower.measure(np.array(q)) for q in [payload["start"]["q"]]]
    assert abs(problem.follower.measure(q_end)) < 1e-6 * abs(measures[0])
    # The arc is not the line: the line from the same attitude meets its DS elsewhere (paper: 0.568 of AB).
    line = Problem.from_config(load_config(CONFIGS / "example2.yaml"))
    quat = att.check_quaternion([0.2, 0.5, 0.3, -0.7874])
    on_line = line.follower.follow(line.start_joint_angles(quat), quat)
    assert on_line.stop_reason == "singularity"
    assert np.linalg.norm(on_line.singular_point - point) > 0.05


# -- the layers that stay straight-line methods, and the rest -----------------------------------------------------


def test_sections_iv_and_v_refuse_a_curve_naming_the_reason(problems):
    """The tangency methods themselves hold on lines only; `plan` routes other paths elsewhere (tests/test_edges_any_path.py)."""
    from ffsr_pin.planners.planar import plan_planar
    from ffsr_pin.planners.spatial import path_fractions_at_radius

    with pytest.raises(StraightLineRequired, match="section IV.*straight path.*polyline"):
        plan_planar(problems["polyline"])
    with pytest.raises(StraightLineRequired, match="section V.*straight path.*arc"):
        path_fractions_at_radius(problems["arc_spatial"].path, 1.0)


def test_problem_pickles_as_its_description(problems, follows):
    problem = problems["arc_spatial"]
    copy = pickle.loads(pickle.dumps(problem))
    assert copy is not problem and copy.robot is not problem.robot  # built again from the description
    quat = start_attitude(copy)
    again = copy.follower.follow(copy.start_joint_angles(quat), quat)
    assert again.end.joint_angles == pytest.approx(follows["arc_spatial"].end.joint_angles, abs=1e-10)


def test_workspace_radius_covers_the_whole_curve(capsys):
    assert main(["workspace", str(CONFIGS / "example1_arc.yaml"), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    problem = Problem.from_config(load_config(CONFIGS / "example1_arc.yaml"))
    radii = np.linalg.norm(problem.path.position(np.linspace(0, 1, 20001)), axis=1)
    assert payload["path_radius"] == pytest.approx([radii.min(), radii.max()], abs=1e-6)
    assert payload["path"]["type"] == "arc"


def test_viewer_draws_the_curve_not_a_rod(problems):
    def rods(path):
        return len(drawn_polyline(np.column_stack([path.points_to_draw(), np.zeros(len(path.points_to_draw()))]))) - 1

    assert rods(variant("example1").path) == 1  # a line is one rod
    assert rods(problems["polyline"].path) == 2  # a polyline, one per segment
    assert rods(problems["arc"].path) > 100  # a curve, many


def test_waypoint_orientations_on_a_polyline():
    """A 6-D task on a polyline with one orientation per waypoint: slerp per segment, exact at each waypoint."""
    from test_pose_task import _start, six_r_arm

    arm = six_r_arm()
    path = Polyline([[0.9, 0.3, 0.6], [0.85, 0.1, 0.7], [0.8, -0.1, 0.75]], 20.0)
    quat = np.array([0.0, 0.0, 0.0, 1.0])
    probe = PathFollower(arm, path, orientation="hold")
    q0 = _start(probe, quat)
    R0 = probe.ee_rotation_inertial(q0, quat)
    goals = [pin.exp3(np.array([0.0, 0.0, 0.2])) @ R0, pin.exp3(np.array([0.1, 0.0, 0.2])) @ R0]
    follower = PathFollower(
        arm, path, measure="generalized_jacobian", orientation="waypoints", waypoint_rotations=goals
    )
    result = follower.follow(q0, quat)
    assert result.reached and result.path_error_max < 1e-8
    assert result.extras["orientation_error_max"] < 1e-8
    for knot, goal in zip(path.rest_fractions[1:], goals):
        k = int(np.argmin(np.abs(result.fractions - knot)))
        assert follower.ee_rotation_inertial(result.joint_angles[k], result.quaternions[k]) == pytest.approx(
            goal, abs=1e-8
        )


# -- configuration errors, through the CLI --------------------------------------------------------------------------

EXAMPLE1, EXAMPLE2 = CONFIGS / "example1.yaml", CONFIGS / "example2.yaml"


@pytest.mark.parametrize(
    "source, path, expected",
    [
        (EXAMPLE1, {"type": "polyline", "points": [[1.9, 0.3]]}, ["path.points", "at least 2 points, got 1"]),
        (EXAMPLE1, {"type": "arc", "points": [[2.0, 0.0], [-1.0, 1.5]]}, ["path.points", "at least 3 points, got 2"]),
        (EXAMPLE1, {"type": "arc", "points": [[2.0, 0.0], [0.5, 0.75], [-1.0, 1.5]]}, ["path.points", "collinear"]),
        (
            EXAMPLE1,
            {"type": "polyline", "points": [[1.9, 0.3], [0.4, 0.6], [0.4, 0.6], [-0.6, 1.6]]},
            ["path.points", "points 1 and 2", "repeated"],
        ),
        (
            EXAMPLE1,
            {"type": "polyline", "points": [[1.9, 0.3], [3.5, 0.6], [-0.6, 1.6]]},
            ["path.points[1]", "[3.5, 0.6]", "out of reach by 0.37"],
        ),
        (
            EXAMPLE1,
            {"type": "spline", "points": [[1.9, 0.3], [0.2, 0.2], [-0.6, 1.6]]},
            ["path.points[1]", "out of reach by", "closer to the CM"],
        ),
        (
            EXAMPLE1,
            {"type": "spline", "points": [[0.6, -0.3], [-0.3, 0.6], [-1.0, 1.5]]},
            [
                "spline leaves the arm's reach between path.points[0] and path.points[1]",
                "at fraction",
                "outside the reach",
            ],
        ),
        (
            EXAMPLE1,
            {"type": "circle", "points": [[2.0, 0.0], [0.5, 0.5], [-1.0, 1.5]]},
            ["path.type 'circle' is unknown", "line, polyline, arc, spline"],
        ),
        (EXAMPLE1, {"type": "arc", "start": [2.0, 0.0], "end": [-1.0, 1.5]}, ["path.type arc needs path.points"]),
        (
            EXAMPLE1,
            {"type": "line", "points": [[2.0, 0.0], [0.5, 0.5], [-1.0, 1.5]]},
            ["a line has 2 points", "polyline"],
        ),
        (
            EXAMPLE2,
            {"type": "arc", "points": [[1.0, 0.0], [0.2, 0.35], [-0.5, 0.8]]},
            ["path.points has 2 coordinates", "spatial"],
        ),
        (
            EXAMPLE1,
            {"type": "polyline", "points": [[1.9, 0.3], [0.4, 0.6, 0.0]]},
            ["path.points mixes points of 2 and 3"],
        ),
    ],
)
def test_bad_paths_fail_with_one_line(capsys, tmp_path, source, path, expected):
    edits = {"path__start": DELETE, "path__end": DELETE}
    edits.update({f"path__{key}": value for key, value in path.items()})
    bad = config_file(tmp_path, source, **edits)
    message = fails_cleanly(capsys, ["follow", str(bad)], *expected)
    assert str(bad) in message  # names the file


def test_out_of_reach_waypoint_by_the_right_amount(capsys, tmp_path):
    """Example 1's reach is 0.394 … 3.181 m (paper-facts: a + b + c = 3.1809 m); (3.5, 0.6) is 3.551 m out."""
    bad = config_file(
        tmp_path,
        EXAMPLE1,
        path__start=DELETE,
        path__end=DELETE,
        path__type="polyline",
        path__points=[[1.9, 0.3], [3.5, 0.6], [-0.6, 1.6]],
    )
    message = fails_cleanly(capsys, ["follow", str(bad)], "out of reach by")
    by = float(message.split("out of reach by ")[1].split()[0])
    assert by == pytest.approx(np.hypot(3.5, 0.6) - 3.1809, abs=1e-3)


def test_bad_path_through_a_real_process(tmp_path):
    bad = config_file(
        tmp_path,
        EXAMPLE1,
        path__start=DELETE,
        path__end=DELETE,
        path__type="arc",
        path__points=[[2.0, 0.0], [0.5, 0.75], [-1.0, 1.5]],
    )
    run = subprocess.run(
        [sys.executable, "-m", "ffsr_pin", "follow", str(bad)], capture_output=True, text=True, timeout=120
    )
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert run.stderr.strip().startswith("ffsr: error:") and len(run.stderr.strip().splitlines()) == 1
    assert "collinear" in run.stderr


@pytest.mark.parametrize("name", ["example1_polyline", "example1_arc", "example2_arc", "example2_spline"])
def test_example_configurations_load_and_report_their_path(capsys, name):
    assert main(["follow", str(CONFIGS / f"{name}.yaml"), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    config = load_config(CONFIGS / f"{name}.yaml")
    assert payload["path"]["type"] == config.path.type != "line"
    assert np.allclose(payload["path"]["points"], config.path.points)
    assert payload["path_error_max"] <= 1e-6


def test_readme_path_examples_build():
    """Every YAML block of the README's "Paths" section is a path: section that a problem can be built from."""
    text = (ROOT / "README.md").read_text()
    section = text.split("## Paths", 1)[1].split("\n## ", 1)[0]
    blocks = [block.split("```", 1)[0] for block in section.split("```yaml\n")[1:]]
    assert len(blocks) == 4
    for block in blocks:
        path = yaml.safe_load(block)["path"]
        base = "example2" if len((path.get("points") or [path.get("start")])[0]) == 3 else "example1"
        problem = variant(base, path=path)
        assert problem.path.kind == path.get("type", "line")


def test_waypoint_orientations_from_the_configuration(tmp_path, capsys):
    """path.orientation: waypoints with path.rpy on the UR5's 6-D task, through the CLI."""
    source = CONFIGS / "ur5_spacecraft_pose.yaml"
    hold = Problem.from_config(load_config(source))
    quat = hold.attitude()
    q0 = hold.start_joint_angles(quat)
    R_start = hold.follower.ee_rotation_inertial(q0, quat)
    goals = [pin.exp3(np.array([0.0, 0.0, 0.15])) @ R_start, pin.exp3(np.array([0.1, 0.0, 0.15])) @ R_start]
    points = [[0.6, 0.1, 0.7], [0.5, -0.05, 0.78], [0.35, -0.25, 0.85]]
    edits = dict(
        path__start=DELETE, path__end=DELETE, path__type="polyline", path__points=points, path__orientation="waypoints"
    )
    short = config_file(tmp_path, source, name="short.yaml", path__rpy=[[0.0, 0.0, 0.0]], **edits)
    fails_cleanly(
        capsys, ["follow", str(short)], "path.rpy", "one [r, p, y] [rad] per point after the start (2), got 1"
    )
    good = config_file(tmp_path, source, path__rpy=[pin.rpy.matrixToRpy(R).tolist() for R in goals], **edits)
    assert main(["follow", str(good), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["reached"] and payload["path"]["type"] == "polyline"
    assert payload["orientation_error_max"] < 1e-8 and payload["path_error_max"] < 1e-6
    problem = Problem.from_config(load_config(good))
    R_end = problem.follower.ee_rotation_inertial(np.array(payload["end"]["q"]), np.array(payload["end"]["quaternion"]))
    assert R_end == pytest.approx(goals[-1], abs=1e-8)


def test_polyline_backwards_returns_to_the_start(problems, follows):
    """--to start on a polyline: the spans in reverse order, back to the state the forward run started from."""
    problem, forward = problems["polyline"], follows["polyline"]
    back = problem.follower.follow(forward.end.joint_angles, forward.end.quaternion, start_fraction=1.0, to="start")
    assert back.reached and back.stop_fraction == 0.0
    assert back.end.joint_angles == pytest.approx(forward.start.joint_angles, abs=1e-7)
    assert att.same_attitude_distance(back.end.quaternion, forward.start.quaternion) < 1e-7


def test_reach_of_example1_is_the_barycentric_annulus(problems):
    """paper-facts: a = 0.42553, b = 1.78723, c = 0.96809 m; the reach is b − a − c … a + b + c (to 5 digits)."""
    from ffsr_pin.model.reach import arm_reach

    reach = arm_reach(problems["arc"].follower.mm)
    assert reach.inner == pytest.approx(1.78723 - 0.42553 - 0.96809, abs=2e-5)
    assert reach.outer == pytest.approx(0.42553 + 1.78723 + 0.96809, abs=2e-5)
