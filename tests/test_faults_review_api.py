"""The faults of issue 31's review (the causes outside reorient and mission), second part: configuration values,
the Python API's bounds, the URDF export, the robustness radius and a redundant arm's workspace shells. Every test
here failed on the tree the issue was filed against. The first part is tests/test_faults_review.py.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from test_bad_input import fails_cleanly

from tests.faults_support import EXAMPLE1

REPO = Path(__file__).resolve().parents[1]


# -- configuration values -----------------------------------------------------------------------------------------


def test_load_takes_numpy_numbers_as_numbers():
    import numpy as np
    import yaml

    import ffsr_pin

    data = yaml.safe_load(EXAMPLE1.read_text())
    data["robot"]["urdf"] = str(REPO / "robots" / "planar_2dof.urdf")
    data["initial"]["theta0_deg"] = np.int64(90)
    data["singularity"]["margin"] = np.float32(0.5)
    data["scan"] = {"samples": np.int64(36)}
    config = ffsr_pin.load(data).config
    assert config.initial.theta0_deg == 90.0 and config.singularity.margin == 0.5
    assert config.scan.samples == 36 and type(config.scan.samples) is int
    data["scan"] = {"samples": np.bool_(True)}
    with pytest.raises(Exception, match="scan.samples must be a positive integer"):
        ffsr_pin.load(data)


def test_a_number_out_of_range_is_echoed_as_written(capsys, tmp_path):
    from test_bad_input import config_file

    config = config_file(tmp_path, EXAMPLE1, path__duration="1e400")
    fails_cleanly(capsys, ["follow", str(config)], "path.duration is 1e400")


def test_redundancy_gain_without_a_climb_is_refused(capsys, tmp_path):
    from test_bad_input import config_file

    ur5 = REPO / "configs" / "ur5_spacecraft.yaml"
    config = config_file(tmp_path, ur5, redundancy={"null_space": "none", "gain": 0.3})
    fails_cleanly(capsys, ["info", str(config)], "redundancy.gain", "null_space: none")


@pytest.mark.parametrize(
    "argv, typed",
    [
        (["follow", str(EXAMPLE1), "--theta0", "1e400"], "got 1e400"),
        (["scan", str(EXAMPLE1), "--samples", "1e3"], "got 1e3"),
    ],
)
def test_a_flag_out_of_range_is_echoed_as_typed(capsys, argv, typed):
    message = fails_cleanly(capsys, argv, typed)
    assert "got inf" not in message


# -- the Python API takes the commands' bounds -----------------------------------------------------------------


@pytest.fixture(scope="module")
def study1():
    import ffsr_pin

    return ffsr_pin.load(EXAMPLE1)


def _settings(**fields):
    from ffsr_pin.planners.search import SearchSettings

    return SearchSettings(**fields)


@pytest.mark.parametrize(
    "call, words",
    [
        (lambda s: s.reorient(samples=10**9), ("samples", "too many")),  # was a raw MemoryError
        (lambda s: s.reorient(samples=2), ("samples must be an integer ≥ 3",)),
        (lambda s: s.reorient(from_theta0_deg=1e300), ("from_theta0_deg must be a finite number from", "1e+300")),
        (lambda s: s.reorient(to_theta0_deg="ten"), ("to_theta0_deg must be a finite number",)),
        (lambda s: s.reorient(from_theta0_deg=True), ("from_theta0_deg must be a finite number",)),
        (lambda s: s.reorient(from_quaternion="abcd"), ("from_quaternion must be 4 finite numbers",)),
        (lambda s: s.reorient(from_q=["a", 1.0]), ("from_q must be 2 finite numbers",)),
        (lambda s: s.reorient(tolerance_deg="1"), ("tolerance_deg must be a positive number",)),
        (lambda s: s.reorient(max_rate=False), ("max_rate must be a positive number",)),
        (lambda s: s.reorient(max_torque=-1.0), ("max_torque must be a positive number",)),
        (lambda s: s.reorient(duration=float("inf")), ("duration must be a positive number",)),
        (lambda s: s.mission(samples=2.5), ("samples must be an integer ≥ 3",)),
        (lambda s: s.mission(from_theta0_deg="150"), ("from_theta0_deg must be a finite number",)),
        (lambda s: s.mission(from_theta0_deg=150.0, duration="5"), ("duration must be a positive number",)),
        (
            lambda s: s.search(theta0_deg=150.0, settings=_settings(seed=0)),
            ("settings.seed must be an integer from 1",),
        ),
        (
            lambda s: s.search(settings=_settings(waypoints="2")),
            ("settings.waypoints must be an integer from 1 to 12",),
        ),
        (lambda s: s.search(settings=_settings(waypoints=13)), ("settings.waypoints",)),
        (lambda s: s.search(settings=_settings(evaluations=2.0)), ("settings.evaluations must be an integer",)),
        (lambda s: s.search(settings=_settings(clearance="0.1")), ("settings.clearance must be a finite number",)),
        (lambda s: s.search(settings=_settings(max_length_ratio=None)), ("settings.max_length_ratio",)),
        (lambda s: s.search(settings=_settings(population=True)), ("settings.population",)),
        (lambda s: s.search(settings=_settings(workers=-1)), ("settings.workers",)),
        (lambda s: s.search(settings=_settings(kind=["spline"])), ("settings.kind must be one of",)),
        (lambda s: s.search(settings="fast"), ("settings must be a SearchSettings",)),
        (lambda s: s.search(any_attitude="yes"), ("any_attitude must be True or False",)),
    ],
)
def test_the_api_takes_the_commands_bounds(study1, call, words):
    from ffsr_pin.errors import FfsrError

    with pytest.raises(FfsrError) as raised:
        call(study1)
    for word in words:
        assert word in str(raised.value)


@pytest.mark.parametrize(
    "flag, bound",
    [
        ("--tolerance-deg", "TOLERANCE_DEG"),
        ("--max-rate", "MAX_RATE"),
        ("--max-torque", "MAX_TORQUE"),
        ("--duration", "DURATION_S"),
        ("--samples", "TORQUE_SAMPLES"),
        ("--from-theta0", "ANGLE_DEG"),
    ],
)
def test_the_reorient_flags_and_the_api_refuse_alike(capsys, flag, bound):
    """The CLI's flag and the API's argument say one requirement: a bound changed in one place is changed in both."""
    from ffsr_pin import bounds
    from ffsr_pin.cli import main

    with pytest.raises(SystemExit):
        main(["reorient", str(EXAMPLE1), flag, "1e300" if bound == "ANGLE_DEG" else "0"])
    assert getattr(bounds, bound).requirement() in capsys.readouterr().err


def test_the_search_bounds_are_the_planners(capsys):
    from ffsr_pin import bounds
    from ffsr_pin.planners.search import MAX_WAYPOINTS

    assert bounds.SEARCH_WAYPOINTS.high == MAX_WAYPOINTS


def test_a_campaign_case_error_names_its_case_once(capsys, tmp_path):
    campaign = tmp_path / "camp.yaml"
    campaign.write_text(
        f"configuration: {REPO / 'configs' / 'example2.yaml'}\nsamples: 16\nchunk: 16\naxes:\n  pointing:\n"
        "    - [{name: antenna, body_axis: [0, 0, 1], toward: [0, 0, 1], within_deg: 500}]\n"
    )
    message = fails_cleanly(capsys, ["campaign", str(campaign), "--db", str(tmp_path / "c.sqlite")], "within_deg")
    assert message.count("case 'pointing=antenna'") == 1, message


# -- the URDF export names only meshes that exist ---------------------------------------------------------------


@pytest.mark.parametrize("mesh", ["meshes/missing.stl", "/nonexistent/folder/missing.stl"])
def test_info_urdf_refuses_a_mesh_that_does_not_exist(capsys, tmp_path, mesh):
    from test_bad_input import config_file

    urdf = (REPO / "robots" / "planar_2dof.urdf").read_text()
    urdf = urdf.replace('<box size="1.0 1.0 0.2"/>', f'<mesh filename="{mesh}"/>', 1)
    (tmp_path / "robot.urdf").write_text(urdf)
    config = config_file(tmp_path, EXAMPLE1, robot__urdf=str(tmp_path / "robot.urdf"))
    target = tmp_path / "out.urdf"
    fails_cleanly(capsys, ["info", str(config), "--urdf", str(target)], "link 'base'", "missing.stl", "not found")
    assert not target.exists()


# -- the robustness radius is said to be sampled, wherever it is given ----------------------------------------------


def _says_sampled(payload: dict, directions: int) -> None:
    method = payload["robustness_method"]
    assert method["certified"] is False and method["directions"] == directions
    assert "not a guarantee" in method["statement"]


def test_the_robustness_radius_is_said_to_be_sampled_in_every_json(capsys, tmp_path):
    import json

    from ffsr_pin.analysis.robustness import DIRECTIONS
    from ffsr_pin.campaign.summary import CaseSummary
    from ffsr_pin.cli import main

    assert main(["scan", str(EXAMPLE1), "--samples", "36", "--no-progress", "--json"]) == 0
    scan = json.loads(capsys.readouterr().out)
    _says_sampled(scan, 2)
    assert scan["robustness_method"]["shells"] == scan["robustness_shells"] >= 1
    assert main(["plan", str(EXAMPLE1), "--json"]) == 0
    _says_sampled(json.loads(capsys.readouterr().out)["recommended"], 2)
    row = CaseSummary(0, "c", {}, 8, 8, 1, 1, 0.5, [0.0, 0.0, 0.0, 1.0], None, 1.0, 12.5)
    _says_sampled(row.to_json(), DIRECTIONS)
    assert CaseSummary(0, "c", {}, 8, 8, 1, 1, 0.0, None, None, None, None).to_json()["robustness_method"] is None


# -- a redundant arm's shells are named by what holds in them ------------------------------------------------------


@pytest.fixture(scope="module")
def ur5_outer():
    """The UR5 on its spacecraft with a short path at 1.424 m from the CM, near full extension, and its shells
    (on a coarse grid: the shells' names, not their ends, are tested)."""
    import yaml

    from ffsr_pin.analysis import workspace_spatial
    from ffsr_pin.config import parse_config
    from ffsr_pin.problem import Problem

    data = yaml.safe_load((REPO / "configs" / "ur5_spacecraft.yaml").read_text())
    u = 1.424 / 2**0.5
    data["path"].update(start=[u, 0.0, u], end=[u, 0.01, u])
    problem = Problem.from_config(parse_config(data, "ur5_outer", REPO / "configs"))
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(workspace_spatial, "GRID_LINES", 128)
        return problem, workspace_spatial.spatial_workspace(problem)


def test_a_shell_inside_the_margin_is_not_called_the_piw(ur5_outer):
    problem, workspace = ur5_outer
    level = workspace.level
    (outer,) = [shell for shell in workspace.inside_margin if shell[1] == workspace.reach[1]]
    assert all(b < outer[0] or a > outer[1] for a, b in workspace.piw)
    payload = workspace.to_json()
    assert outer in payload["inside_margin"] and "no start attitude is admissible" in payload["statement"]
    assert "inside the margin" in workspace.table() and "lies in the PIW" not in workspace.table()
    # independently: the largest manipulability at that radius (SLSQP from several postures) is below the margin
    from scipy.optimize import minimize

    from ffsr_pin.model.reach import halton_joint_angles, joint_box

    mm, lower, upper = problem.follower.mm, *joint_box(problem.robot)
    target = 0.5 * (outer[0] + outer[1])
    radius = lambda q: float(np.linalg.norm(mm.end_effector_position(np.asarray(q))))
    best = 0.0
    for q0 in lower + (upper - lower) * (0.5 + halton_joint_angles(problem.robot.dof, 6) / (2.0 * np.pi)):
        fit = minimize(
            lambda q: -problem.follower.measure(np.asarray(q)),
            q0,
            method="SLSQP",
            bounds=list(zip(lower, upper)),
            constraints=[{"type": "eq", "fun": lambda q: radius(q) - target}],
            options={"maxiter": 300},
        )
        if abs(radius(fit.x) - target) < 1e-6:
            best = max(best, problem.follower.measure(fit.x))
    assert 0.0 < best < level


def test_the_search_never_seeds_a_waypoint_inside_the_margin(ur5_outer, monkeypatch):
    from ffsr_pin.analysis import workspace_spatial
    from ffsr_pin.planners.search import piw_waypoints

    problem, workspace = ur5_outer
    monkeypatch.setattr(workspace_spatial, "spatial_workspace", lambda _problem: workspace)
    line = np.array([problem.path.position(np.array([s]))[0] for s in (0.3, 0.6)])
    moved = piw_waypoints(problem, line)
    for point in moved:
        r = float(np.linalg.norm(point))
        assert not any(a <= r <= b for a, b in workspace.inside_margin)
        assert any(a <= r <= b for a, b in workspace.piw)
    # with no PIW at all, a waypoint is still moved out of the shells inside the margin
    import dataclasses

    no_piw = dataclasses.replace(workspace, piw=[])
    monkeypatch.setattr(workspace_spatial, "spatial_workspace", lambda _problem: no_piw)
    for point in piw_waypoints(problem, line):
        assert not any(a <= float(np.linalg.norm(point)) <= b for a, b in workspace.inside_margin)
