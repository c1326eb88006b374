"""The faults of issue 31's review (the causes outside reorient and mission), each at the boundary where the user
meets it. Every test here failed on the tree the issue was filed against.

Subprocesses get a timeout. A permission failure needs a user other than root: those tests run the command as
``nobody`` through ``setpriv`` (and are skipped where it is missing or where the tests do not run as root).
"""

from __future__ import annotations

import errno
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
from test_bad_input import fails_cleanly
from test_faults import ENV, EXAMPLE1

REPO = Path(__file__).resolve().parents[1]

# -- output names: a folder or a device is refused before a suffix is added ----------------------------------


@pytest.mark.parametrize(
    "argv, flag",
    [
        (["plan", str(EXAMPLE1), "--plot"], "--plot"),
        (["torques", str(EXAMPLE1), "--csv"], "--csv"),
        (["viz", str(EXAMPLE1), "--html"], "--html"),
        (["search", str(EXAMPLE1), "--theta0", "10", "--yaml"], "--yaml"),
        (["info", str(EXAMPLE1), "--urdf"], "--urdf"),
    ],
)
def test_an_existing_folder_as_output_name_is_refused(capsys, tmp_path, argv, flag):
    folder = tmp_path / "out"
    folder.mkdir()
    fails_cleanly(capsys, [*argv, str(folder)], flag, "is a folder")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no out.png, out.csv, ... beside it


def test_a_folder_name_with_a_trailing_slash_is_refused(capsys, tmp_path):
    fails_cleanly(capsys, ["info", str(EXAMPLE1), "--urdf", f"{tmp_path}/out/"], "--urdf", "not a folder")
    fails_cleanly(capsys, ["plan", str(EXAMPLE1), "--plot", f"{tmp_path}/"], "--plot", "not a folder")
    assert list(tmp_path.iterdir()) == []


def test_a_device_as_output_name_is_refused_not_suffixed(capsys):
    fails_cleanly(capsys, ["info", str(EXAMPLE1), "--urdf", "/dev/full"], "--urdf /dev/full", "device")
    assert not os.path.lexists("/dev/full.urdf")


def test_a_dangling_symlink_as_output_name_is_refused_before_the_run(capsys, tmp_path):
    link = tmp_path / "fig.png"
    link.symlink_to(tmp_path / "nowhere.png")
    fails_cleanly(capsys, ["plan", str(EXAMPLE1), "--plot", str(link)], "--plot", "symbolic link", "--force")
    assert not (tmp_path / "nowhere.png").exists()


# -- an output folder that cannot be written is said before the computation, once -----------------------------


def _as_nobody() -> list[str]:
    if os.geteuid() != 0 or shutil.which("setpriv") is None:
        pytest.skip("needs root and setpriv to run the command as another user")
    return ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]


def test_an_unwritable_output_folder_is_refused_before_the_computation():
    prefix = _as_nobody()
    top = Path(tempfile.mkdtemp(prefix="ffsr-ro-"))
    try:
        os.chmod(top, 0o755)
        folder = top / "ro"
        folder.mkdir(mode=0o555)
        os.chmod(folder, 0o555)
        commands = [
            ["plan", str(EXAMPLE1), "--plot", str(folder / "fig.png")],
            ["search", str(EXAMPLE1), "--theta0", "150", "--evaluations", "100000", "--yaml", str(folder / "p")],
        ]
        processes = [
            subprocess.Popen(
                [*prefix, sys.executable, "-m", "ffsr_pin", *argv],
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                env=ENV,
                cwd=top,
            )
            for argv in commands
        ]
        for process in processes:
            _, err = process.communicate(timeout=120)
            lines = err.decode().strip().splitlines()
            assert process.returncode == 2, err
            assert len(lines) == 1 and "cannot be written (permission denied)" in lines[0], err
        assert list(folder.iterdir()) == []
    finally:
        os.chmod(top / "ro", 0o755)
        shutil.rmtree(top)


def test_a_read_only_file_system_is_said_once(capsys, tmp_path, monkeypatch):
    import ffsr_pin.cli.output as output

    def read_only(*args, **kwargs):
        raise OSError(errno.EROFS, "Read-only file system")

    monkeypatch.setattr(output.tempfile, "mkstemp", read_only)
    message = fails_cleanly(capsys, ["plan", str(EXAMPLE1), "--plot", str(tmp_path / "fig.png")], "--plot")
    assert "read-only file system" in message and message.lower().count("read-only file system") == 1
    # and a write that fails so anyway (the folder became read-only during the run) is said once too
    from ffsr_pin.cli import _os_error

    assert _os_error(OSError(errno.EROFS, "Read-only file system", "x.png")) == 1
    assert capsys.readouterr().err.lower().count("read-only file system") == 1


# -- names: escaped in tables and headers, and a file name that is not UTF-8 --------------------------------------

HOSTILE_NAME = "ant\x00nna\x1b[31m\nred\u202eevil"


def test_names_with_control_and_bidi_characters_are_escaped_in_tables(capsys, tmp_path):
    from test_bad_input import config_file

    from ffsr_pin.cli import main

    config = config_file(
        tmp_path,
        EXAMPLE1,
        pointing=[{"name": HOSTILE_NAME, "body_axis": [1, 0, 0], "toward": [1, 0, 0], "within_deg": 179}],
    )
    assert main(["follow", str(config), "--theta0", "10"]) == 0
    out = capsys.readouterr().out
    assert not any(ch in out for ch in "\x00\x1b\u202e")
    assert "ant\\x00nna\\x1b[31m\\nred\\u202eevil" in out  # as a figure's label shows it: every character there
    assert main(["follow", str(config), "--theta0", "10", "--json"]) == 0
    import json

    assert json.loads(capsys.readouterr().out)["pointing"][0]["name"] == HOSTILE_NAME  # JSON keeps the name exact


def test_a_newline_in_the_config_name_cannot_inject_yaml_into_the_search_output(tmp_path):
    import yaml
    from test_bad_input import config_file

    from ffsr_pin.cli import main

    config = config_file(tmp_path, EXAMPLE1, name="a\nmomentum: [0, 0, 9]\n#.yaml")
    out = tmp_path / "found.yaml"
    argv = ["search", str(config), "--theta0", "150", "--evaluations", "4", "--population", "4", "--no-progress"]
    assert main([*argv, "--yaml", str(out)]) == 0
    text = out.read_text()
    assert text.splitlines()[0].startswith("# a\\nmomentum")
    assert yaml.safe_load(text)["momentum"] == yaml.safe_load(config.read_text())["momentum"]


def test_a_report_on_a_file_name_that_is_not_utf8(capsys, tmp_path):
    from test_bad_input import config_file

    from ffsr_pin.cli import main

    name = os.fsdecode(b"bad\xff.yaml")
    config = config_file(tmp_path, EXAMPLE1, name=name)
    page = tmp_path / "r.html"
    status = main(["report", str(config), "--html", str(page), "--samples", "8", "--no-animation"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    assert "bad\\xff.yaml" in page.read_text(encoding="utf-8")


# -- flags checked before the work they would be used in ---------------------------------------------------------


@pytest.mark.parametrize(
    "config, flags, words",
    [
        ("example2.yaml", ["--from-theta0", "10"], ("theta0 applies to planar systems", "--from-quat")),
        ("example1.yaml", ["--from-quat", "1", "1", "1", "1"], ("norm 2", "--from-theta0")),
    ],
)
def test_report_checks_the_mission_start_before_the_scan(capsys, tmp_path, monkeypatch, config, flags, words):
    import ffsr_pin.analysis.scan as scan

    def no_scan(*args, **kwargs):
        raise AssertionError("the scan ran before the mission's start was checked")

    monkeypatch.setattr(scan, "scan_theta0", no_scan)
    monkeypatch.setattr(scan, "scan_attitudes", no_scan)
    page = tmp_path / "r.html"
    fails_cleanly(capsys, ["report", str(REPO / "configs" / config), "--html", str(page), *flags], *words)
    assert not page.exists()


@pytest.mark.parametrize("samples", ["19999", "500"])
def test_a_long_scan_is_estimated_whatever_its_sample_count(capsys, monkeypatch, samples):
    """A slow attitude (many pointing cones, many spans) makes a long scan of few samples: stand-in timings say
    1 s per attitude, and the scan must then ask for --yes instead of starting."""
    import ffsr_pin.analysis.scan as scan
    import ffsr_pin.cli.scan as cli_scan

    def no_scan(*args, **kwargs):
        raise AssertionError("the scan started without an estimate")

    monkeypatch.setattr(cli_scan, "seconds_per_sample", lambda *args, **kwargs: 5.0)
    monkeypatch.setattr(scan, "scan_grid", no_scan)
    fails_cleanly(capsys, ["scan", str(EXAMPLE1), "--samples", samples, "--workers", "1"], "this scan", "--yes")


def test_a_long_plan_is_estimated_whatever_its_follow_count(capsys, monkeypatch):
    import ffsr_pin.cli.scan as cli_scan
    import ffsr_pin.planners as planners

    def no_plan(*args, **kwargs):
        raise AssertionError("the plan started without an estimate")

    monkeypatch.setattr(cli_scan, "seconds_per_sample", lambda *args, **kwargs: 10.0)
    monkeypatch.setattr(planners, "plan", no_plan)
    fails_cleanly(capsys, ["plan", str(EXAMPLE1)], "this plan", "--yes")


def test_the_estimate_times_one_attitude_when_that_shows_the_run_is_short(example1, monkeypatch):
    import ffsr_pin.analysis.classify as classify
    from ffsr_pin.cli.scan import PROBES, seconds_per_sample

    calls = []
    real = classify.classify
    monkeypatch.setattr(classify, "classify", lambda *args, **kwargs: calls.append(1) or real(*args, **kwargs))
    seconds_per_sample(example1, 360, enough=1e9)
    assert len(calls) == 1
    seconds_per_sample(example1, 360, enough=0.0)
    assert len(calls) == 1 + PROBES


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
    from ffsr_pin.campaign.store import CaseSummary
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


def test_a_cone_name_is_escaped_in_the_plans_table(capsys, tmp_path):
    from test_bad_input import config_file

    from ffsr_pin.cli import main

    cone = {"name": "ant\x1b[31m\u202eenna", "body_axis": [1, 0, 0], "toward": [1, 0, 0], "within_deg": 179}
    config = config_file(tmp_path, EXAMPLE1, pointing=[cone], plan={"edge_samples": 36})
    assert main(["plan", str(config)]) == 0
    out = capsys.readouterr().out
    assert "ant\\x1b[31m\\u202eenna" in out and "\x1b" not in out and "\u202e" not in out


def test_the_written_file_is_announced_with_its_name_escaped(capsys, tmp_path):
    from ffsr_pin.cli.output import announce

    path = tmp_path / "fig\x1b[2J\u202e.png"
    path.write_bytes(b"x")
    announce(path)
    err = capsys.readouterr().err
    assert "fig\\x1b[2J\\u202e.png" in err and "\x1b" not in err


def test_an_engine_scan_is_estimated_on_the_engine(example1, monkeypatch):
    """The per-sample follower is several times slower per attitude than the batched engine: a scan by the engine
    is timed on the engine, a larger chunk only when the first one does not show the scan short."""
    import ffsr_pin.analysis.classify as classify
    from ffsr_pin.cli.scan import ENGINE_PROBES, seconds_per_sample

    chunks, singles = [], []
    real_chunk, real_single = classify.classify_chunk, classify.classify
    monkeypatch.setattr(classify, "classify_chunk", lambda p, q, *a, **k: chunks.append(len(q)) or real_chunk(p, q))
    monkeypatch.setattr(classify, "classify", lambda *a, **k: singles.append(1) or real_single(*a, **k))
    seconds_per_sample(example1, 360, enough=1e9, engine=True)
    assert chunks == [ENGINE_PROBES[0]] and not singles
    seconds_per_sample(example1, 360, enough=0.0, engine=True)
    assert chunks == [ENGINE_PROBES[0], *ENGINE_PROBES] and not singles


def test_a_figure_titled_with_a_file_name_that_is_not_utf8_is_drawn(capsys, tmp_path):
    from test_bad_input import config_file

    from ffsr_pin.cli import main
    from ffsr_pin.plots import plain

    config = config_file(tmp_path, EXAMPLE1, name=os.fsdecode(b"bad\xff.yaml"))
    assert main(["torques", str(config), "--plot", str(tmp_path / "t.png")]) == 0, capsys.readouterr().err
    assert (tmp_path / "t.png").stat().st_size > 0
    assert plain("two\nlines \x1b$x$") == "two\nlines \\x1b\\$x\\$"  # a title's own line breaks stay
