"""Faults of ``ffsr capture``, ``ffsr report``'s capture section and the berthing, found by a hostile review.

Each test fails on the tree before its fix: the report's capture from the user's attitude, the berthing's pointing
cones, and bad values, outputs and signals of the capture commands (one line, status 2, no traceback, nothing
half-written).
"""

from __future__ import annotations

import json
import re

import numpy as np
import pinocchio as pin
import pytest
from capture_cases import PLANAR, write

from ffsr_pin.capture.berthing import berth
from ffsr_pin.cli import main
from ffsr_pin.config.path import PathConfig
from ffsr_pin.model.pointing import KeepIn, KeepOut
from tests.test_braking import LIMIT, capture
from tests.test_capture_berth import relative_positions

QUICK = {"capture__window": [5.0, 8.0], "capture__samples": 4}


def run(capsys, *argv) -> tuple[int, str, str]:
    try:
        status = main([str(a) for a in argv])
    except SystemExit as done:  # argparse's refusal of a flag's value
        status = int(done.code)
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def one_line(status: int, out: str, err: str, *words: str) -> None:
    """The contract for bad input: status 2, nothing on stdout, one line on stderr naming ``words``."""
    assert status == 2 and out == "" and err.count("\n") == 1 and "Traceback" not in err, (status, out, err)
    for word in words:
        assert word in err, err


# -- the report's capture from the user's attitude ----------------------------------------------------------------


def test_the_report_s_capture_starts_from_the_attitude_of_from_theta0(capsys, tmp_path):
    """``ffsr report --from-theta0`` plans its mission from that attitude; its capture section must too, as
    ``ffsr capture --from-theta0`` does (reorient first, the window scanned again from there)."""
    config = write(tmp_path, PLANAR, capture__window=[12.0, 16.0], capture__samples=4)
    page = tmp_path / "report.html"
    flags = ["--from-theta0", "200", "--attitudes", "4"]
    status, out, err = run(
        capsys, "report", config, "--html", page, "--samples", "16", "--no-animation", *flags, "--json"
    )
    assert status == 0, err
    report = json.loads(out)["capture"]
    status, out, err = run(capsys, "capture", config, *flags, "--no-progress", "--json")
    assert status == 0, err
    capture = json.loads(out)
    assert report["reorient"] == capture["reorient"]
    assert report["reorient"]["from"]["theta0_deg"] % 360.0 == pytest.approx(200.0, abs=1e-9)
    assert report["capture_time"] == capture["capture_time"] > capture["reorient"]["duration"]
    assert report["attitude"] == capture["attitude"]
    text = page.read_text(encoding="utf-8")
    assert "From the given attitude (θ0 = 200.00°), the arm first turns the base" in text
    assert "reorientation first" in text  # the best table's row


def test_the_report_s_capture_says_why_its_reorientation_is_refused(tmp_path):
    """A reorientation the planner refuses (a start outside a keep-in cone) is said in the capture section, as the
    mission section says its own, not a failure of the whole report after its scan."""
    from ffsr_pin.config import load_config
    from ffsr_pin.problem import Problem
    from ffsr_pin.report.capture import capture_section, run_capture_study

    cone = [{"name": "antenna", "body_axis": [1, 0], "toward": [1, 0], "within_deg": 179}]
    config = write(tmp_path, PLANAR, pointing=cone, capture__window=[12.0, 16.0], capture__samples=4)
    problem = Problem.from_config(load_config(config))
    study = run_capture_study(problem, 4, animation=False, from_attitude=(180.0, None))
    assert study.run is None and study.error.startswith("the reorientation first: "), study.error
    assert "antenna" in study.error
    assert "No capture: the reorientation first" in capture_section(study, config.name).body


# -- the berthing's pointing cones ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def braked():
    """A braked planar stack (tests/test_braking.py) and an arc of its base frame from where the braking ends."""
    _, after = capture(True)
    braking = after.braking
    q0, v0 = braking.configurations[-1], braking.velocities[-1]
    start = relative_positions(after.stack, q0[None])[0][:2]
    points = [list(map(float, p)) for p in (start, start + [-0.1, -0.05], start + [-0.25, 0.0])]
    return after, q0, v0, PathConfig(points=points, type="arc", duration=8.0)


def _base_x_angles(stack, configurations: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """angle(R0·x, d) [deg] at each configuration, R0 from Pinocchio's placement of the base joint."""
    data = stack.model.createData()
    out = []
    for q in configurations:
        pin.forwardKinematics(stack.model, data, q)
        axis = data.oMi[1].rotation[:, 0]
        out.append(np.degrees(np.arctan2(np.linalg.norm(np.cross(axis, direction)), axis @ direction)))
    return np.array(out)


def test_the_berthing_checks_the_pointing_cones_along_its_motion(braked):
    """The stack turns during the berthing (h ≠ 0). A keep-in cone about the base's x axis at the start, twice as
    wide as the turn, is kept; one half as wide is broken, the berthing then inadmissible (``pointing``). Each
    cone's smallest margin is limit − the largest angle, from Pinocchio's base placements."""
    after, q0, v0, path = braked
    plain = berth(after.stack, q0, v0, path, 0.0, max_torque=LIMIT, check=False)
    assert plain.pointing == [] and plain.to_json()["pointing"] == []
    start = pin.Quaternion(*np.roll(q0[3:7], 1)).toRotationMatrix()[:, 0]  # (w, x, y, z) for Eigen
    angles = _base_x_angles(after.stack, plain.motion.configurations, start)
    turn = float(angles.max())
    assert turn > 1.0, turn  # the stack turns enough to tell the two cones apart
    axis = np.array([1.0, 0.0, 0.0])
    wide = KeepIn("wide", axis, start, 2.0 * turn)
    narrow = KeepIn("narrow", axis, start, 0.5 * turn)
    away = KeepOut("away", axis, -start, 90.0)  # the axis stays > 90° from −x0: kept
    checked = berth(after.stack, q0, v0, path, 0.0, max_torque=LIMIT, check=False, pointing=(wide, narrow, away))
    assert plain.stop_reason == "reached" and checked.stop_reason == "pointing" and not checked.admissible
    margins = {p["name"]: p for p in checked.to_json()["pointing"]}
    assert margins["wide"]["min_margin_deg"] == pytest.approx(2.0 * turn - turn, abs=1e-6)
    assert margins["narrow"]["min_margin_deg"] == pytest.approx(0.5 * turn - turn, abs=1e-6)
    assert margins["away"]["min_margin_deg"] == pytest.approx(90.0 - turn, abs=1e-6)
    k = int(np.argmax(angles))
    assert margins["narrow"]["fraction_at_min"] == pytest.approx(plain.motion.times[k] / plain.duration)
    kept = berth(after.stack, q0, v0, path, 0.0, max_torque=LIMIT, check=False, pointing=(wide, away))
    assert kept.stop_reason == "reached" and kept.admissible


def test_capture_reports_the_berthing_s_cones(capsys, tmp_path):
    """``ffsr capture`` passes the configuration's cones to the berthing: its JSON's ``berth.pointing`` has each
    cone's smallest margin, and the table says it."""
    section = {"path": {"start": "braking", "end": [1.5, 1.0], "duration": 6.0}}
    cone = [{"name": "tracker", "body_axis": [1, 0], "away_from": [-1, 0], "beyond_deg": 1}]
    config = write(tmp_path, PLANAR, pointing=cone, capture__berth=section, **QUICK)
    flags = ["--theta0", "60", "--samples", "101", "--no-progress"]
    status, out, err = run(capsys, "capture", config, *flags, "--json")
    assert status == 0, err
    payload = json.loads(out)
    if payload["capture_time"] is None:
        pytest.fail(f"no capture to berth after: {payload['approach']['stop_reason']}")
    for phase in ("berth", "after"):  # the braking's too
        cones = payload[phase]["pointing"]
        assert [c["name"] for c in cones] == ["tracker"] and 0.0 <= cones[0]["fraction_at_min"] <= 1.0
        assert cones[0]["min_margin_deg"] <= 179.0
    status, out, err = run(capsys, "capture", config, *flags)
    assert status == 0 and "tracker along the berthing: smallest margin" in out, err
    assert "tracker along the braking: smallest margin" in out


def test_the_braking_s_cone_margins_are_those_of_the_base_placements(braked):
    """pointing_along on the braking: limit − the largest angle of the base's x axis from its start direction."""
    from ffsr_pin.capture.braking import pointing_along

    after = braked[0]
    braking = after.braking
    start = pin.Quaternion(*np.roll(braking.configurations[0, 3:7], 1)).toRotationMatrix()[:, 0]
    angles = _base_x_angles(after.stack, braking.configurations, start)
    assert angles.max() > 1e-3, angles.max()  # the stack turns while it brakes
    (margin,) = pointing_along([KeepIn("antenna", np.array([1.0, 0.0, 0.0]), start, 10.0)], braking)
    assert margin.min_margin_deg == pytest.approx(10.0 - angles.max(), abs=1e-9)
    assert margin.fraction_at_min == pytest.approx(braking.times[int(np.argmax(angles))] / braking.times[-1])


# -- the deprecated alias of the dynamics ----------------------------------------------------------------------


def test_the_old_dynamics_module_warns_and_nothing_of_ours_imports_it():
    """``ffsr_pin.analysis.dynamics`` (0.1.0's documented home of ``joint_torques``) still gives the package's
    names, with a DeprecationWarning; no module, script or test of the project imports it any more."""
    import re
    import subprocess
    import sys
    from pathlib import Path

    import ffsr_pin.dynamics as dynamics

    code = (
        "import warnings, ffsr_pin.dynamics as d\n"
        "with warnings.catch_warnings(record=True) as caught:\n"
        "    warnings.simplefilter('always')\n"
        "    import ffsr_pin.analysis.dynamics as old\n"
        "print(sorted(old.__all__) == sorted(d.__all__), old.joint_torques is d.joint_torques)\n"
        "print([str(w.message) for w in caught if w.category is DeprecationWarning])\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    same, warned = done.stdout.splitlines()
    assert same == "True True" and "import ffsr_pin.dynamics instead" in warned, done.stdout
    assert "joint_torques" in dynamics.__all__
    root = Path(__file__).resolve().parents[1]
    pattern = re.compile(
        r"^\s*(from\s+ffsr_pin\.analysis\.dynamics\s+import|import\s+ffsr_pin\.analysis\.dynamics)", re.M
    )
    here = Path(__file__).resolve()
    users = [
        str(f.relative_to(root))
        for folder in ("ffsr_pin", "scripts", "tests")
        for f in (root / folder).rglob("*.py")
        if f.resolve() != here and pattern.search(f.read_text(encoding="utf-8"))
    ]
    assert users == []


# -- bad values of the capture section ---------------------------------------------------------------------------

BRAKING = "braking"
BERTH_END = [1.5, 1.0]


def _berth(**path) -> dict:
    return {"path": {"start": BRAKING, "end": BERTH_END, "duration": 6.0, **path}}


@pytest.mark.parametrize(
    "capture, words",
    [
        # every time of the section is bounded before anything is integrated (1e9 s ran for hours)
        ({"window": [5.0, 1e9]}, ("capture.window's T_max is 1000000000.0 s", "at most 1000 s")),
        ({"track_s": 1e9}, ("capture.track_s is 1000000000.0 s", "at most 1000 s")),
        ({"braking_s": 1e4}, ("capture.braking_s is 10000.0 s", "at most 1000 s")),
        ({"berth": _berth(duration=1e9)}, ("capture.berth.path.duration is 1000000000.0 s", "at most 1000 s")),
        ({"window": [1e-9, 2e-9]}, ("T_min = 1e-09 s", "T_min ≥ 0.001 s")),
        # the value as written, not as :g printed it
        ({"track_s": -1.23456789}, ("capture.track_s must be 0 or more seconds, got -1.23456789",)),
        ({"window": [5.0000002, 5.0000001]}, ("capture.window [5.0000002, 5.0000001] s is empty",)),
        ({"braking_s": "-1e-3"}, ("capture.braking_s must be a positive number of seconds, got -1e-3",)),
        # the berthing's start 'braking' stands in for a point: an error names the key the user got wrong
        ({"berth": _berth(end="far")}, ("capture.berth.path.end must be a list of 2 or 3 numbers, got 'far'",)),
        ({"berth": _berth(end=[float("nan"), 1.0])}, ("capture.berth.path.end[0] is .nan",)),
        (
            {"berth": {"path": {"type": "polyline", "points": [BRAKING, BRAKING], "duration": 5.0}}},
            ("capture.berth.path.points[1] must be a list of 2 or 3 numbers, got 'braking'",),
        ),
        (
            {"berth": {"path": {"type": "polyline", "points": [BRAKING], "duration": 5.0}}},
            ("capture.berth.path needs at least 2 points, got 1",),
        ),
        ({"berth": _berth(end=[1.0, 1.0, 0.0])}, ("points of 3 coordinates; this arm's base-frame task has 2",)),
    ],
)
def test_a_bad_capture_value_is_one_line_naming_it(capsys, tmp_path, capture, words):
    config = write(tmp_path, PLANAR, capture={"window": [5.0, 8.0], "samples": 4, **capture})
    status, out, err = run(capsys, "capture", config, "--theta0", "60", "--samples", "101", "--no-progress")
    one_line(status, out, err, *words)


def test_a_target_that_would_turn_too_often_is_refused_before_its_prediction(capsys, tmp_path):
    """Its attitude's integration grows with its turns: 1e4 deg/s over a 1000-s window is 3e4 turns, refused at
    once; the bound is |I ω0| / I_min over the horizon (window end + track_s + 60 s)."""
    config = write(tmp_path, PLANAR, target__angular_velocity_deg_s=[0.0, 0.0, 1e4], capture={"window": [5.0, 1000.0]})
    status, out, err = run(capsys, "capture", config, "--theta0", "60", "--no-progress")
    one_line(
        status, out, err, "the target would turn up to 2.944e+04 times in the 1060 s", "target.angular_velocity_deg_s"
    )


@pytest.mark.parametrize("command", ["capture", "report"])
def test_from_quat_echoes_what_was_typed(capsys, tmp_path, command):
    """``--from-quat 1e400 0 0 1`` was read as inf and echoed as ``[inf, 0.0, 0.0, 1.0]``."""
    config = write(tmp_path, PLANAR, **QUICK)
    outputs = ["--html", tmp_path / "r.html"] if command == "report" else ["--no-progress"]
    status, out, err = run(capsys, command, config, *outputs, "--from-quat", "1e400", "0", "0", "1")
    one_line(status, out, err, "--from-quat must be a finite number", "got 1e400")


def test_a_capture_its_own_replay_leaves_is_not_called_admissible(capsys, tmp_path):
    """A 300-s braking (ordinary keys) replays 1.9 mm off the plan through ABA, open-loop: the JSON says the replay
    does not hold, the table says so, and the report's capture is not admissible (it was, whatever the replay)."""
    from types import SimpleNamespace

    from ffsr_pin.report.capture import CaptureStudy, capture_json

    config = write(tmp_path, PLANAR, capture={"window": [5.0, 8.0], "samples": 4, "braking_s": 300.0})
    flags = ["--theta0", "60", "--samples", "101", "--no-progress"]
    status, out, err = run(capsys, "capture", config, *flags, "--json")
    assert status == 0, err
    payload = json.loads(out)
    assert payload["replay_max_error"] > payload["replay_tolerance"] == 1e-3
    assert payload["replay_holds"] is False and payload["approach"]["admissible"]
    assert capture_json(CaptureStudy(run=SimpleNamespace(payload=payload)))["admissible"] is False
    held = dict(payload, replay_max_error=1e-6, replay_holds=True)
    assert capture_json(CaptureStudy(run=SimpleNamespace(payload=held)))["admissible"] is True
    status, out, err = run(capsys, "capture", config, *flags)
    assert status == 0 and "verdict     NOT AS PLANNED: the replay leaves the plan by more than 0.001 m" in out, err


@pytest.mark.parametrize("command", ["capture", "report"])
def test_a_window_of_days_needs_yes(capsys, tmp_path, command):
    """4096 capture times × 4096 attitudes (both within their bounds) started at once, for a day or more; the
    window is timed on a probe first, as a scan is, and refused without --yes."""
    config = write(tmp_path, PLANAR, capture={"window": [5.0, 8.0], "samples": 4096})
    outputs = ["--html", tmp_path / "r.html", "--samples", "8"] if command == "report" else ["--no-progress"]
    status, out, err = run(capsys, command, config, *outputs, "--attitudes", "4096")
    one_line(status, out, err, "the capture window of 16777216 (T, attitude) pairs would take about", "--yes")
    assert not (tmp_path / "r.html").exists()


def test_a_ctrl_c_while_the_outputs_are_made_leaves_none_of_them(capsys, tmp_path, monkeypatch):
    """The CSV was written, then the figure, then the page was rendered: a Ctrl-C during the page's seconds left a
    run that exited 130 with its CSV and figure on disk. Everything is rendered first now."""
    import ffsr_pin.intercept.scene as scene

    def interrupted(*_args, **_kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(scene, "capture_scene_html", interrupted)
    config = write(tmp_path, PLANAR, **QUICK)
    outputs = {"csv": tmp_path / "t.csv", "plot": tmp_path / "t.png", "html": tmp_path / "t.html"}
    flags = [x for key, path in outputs.items() for x in (f"--{key}", path)]
    status, out, err = run(capsys, "capture", config, "--theta0", "60", "--samples", "101", "--no-progress", *flags)
    assert status == 130 and "Traceback" not in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["capture.yaml"]


def test_outputs_a_run_without_a_capture_cannot_have_are_said_not_written(capsys, tmp_path):
    """No (T, attitude) works (a verdict, status 0): there is no timeline for --csv or --html, which were skipped
    without a word; the figure of the window is still written."""
    config = write(tmp_path, PLANAR, singularity__margin=500.0, capture={"window": [15.0, 16.0], "samples": 2})
    csv, page, plot = tmp_path / "t.csv", tmp_path / "t.html", tmp_path / "t.png"
    flags = ["--csv", csv, "--html", page, "--plot", plot, "--json"]
    status, out, err = run(capsys, "capture", config, "--theta0", "60", "--samples", "101", "--no-progress", *flags)
    assert status == 0 and json.loads(out)["capture_time"] is None, err
    assert f"no timeline: --csv {csv} and --html {page} not written" in err
    assert plot.exists() and not csv.exists() and not page.exists()


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    import ffsr_pin

    return ffsr_pin.load(write(tmp_path_factory.mktemp("api"), PLANAR, **QUICK))


@pytest.mark.parametrize(
    "arguments, words",
    [
        ({"attitudes": 0}, "attitudes must be an integer from 1 to 4096"),  # an IndexError
        ({"attitudes": "x"}, "attitudes must be an integer from 1 to 4096"),  # a TypeError
        ({"attitudes": 10**9}, "attitudes must be an integer from 1 to 4096"),  # ran unbounded
        ({"samples": 10**9}, "samples must be an integer from 3 to 100000"),
        ({"max_rate": -1.0}, "max_rate must be a positive number"),
        ({"max_torque": float("nan")}, "max_torque must be a positive number"),
        ({"from_theta0_deg": "a"}, "from_theta0_deg must be a finite number"),
        ({"from_quaternion": [1, 0, 0]}, "from_quaternion must be 4 finite numbers"),
    ],
)
def test_the_api_s_capture_takes_the_command_s_bounds(study, arguments, words):
    from ffsr_pin.errors import InputValueError

    with pytest.raises(InputValueError, match=re.escape(words)):
        study.capture(**arguments)


def test_the_report_refuses_a_bad_capture_key_before_timing_its_scan(capsys, tmp_path, monkeypatch):
    """The capture: section was first read after the scan's timing probe (8.5 s for a one-line refusal)."""
    import ffsr_pin.cli.scan as scan

    def probe(*_args, **_kwargs):
        raise AssertionError("the scan was timed before the capture section was read")

    monkeypatch.setattr(scan, "refuse_long_scan", probe)
    config = write(tmp_path, PLANAR, capture={"window": [5.0, 8.0], "samples": 4, "windwo": 1})
    status, out, err = run(capsys, "report", config, "--html", tmp_path / "r.html", "--samples", "8")
    one_line(status, out, err, "unknown key capture.windwo")


def test_a_capture_section_that_is_not_a_mapping_is_refused_by_the_report(capsys, tmp_path):
    """``capture: [1, 2]`` beside a target left the page without its capture section, status 0."""
    config = write(tmp_path, PLANAR, capture=[1, 2])
    status, out, err = run(capsys, "report", config, "--html", tmp_path / "r.html", "--samples", "8")
    one_line(status, out, err, "'capture' must be a mapping of keys, got [1, 2]")


def test_a_bad_start_attitude_of_capture_names_its_flag(capsys, tmp_path):
    """``--from-quat 1 1 1 1`` was refused without naming the flag (and only once the window was set up)."""
    config = write(tmp_path, PLANAR, **QUICK)
    status, out, err = run(capsys, "capture", config, "--from-quat", "1", "1", "1", "1", "--no-progress")
    one_line(status, out, err, "the start attitude: ", "has norm 2", "--from-theta0 DEG or --from-quat")
